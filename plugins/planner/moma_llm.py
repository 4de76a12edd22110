"""``planner=moma_llm``: an LLM chooses each object-centric action from a prompt of the scene
graph, and the planning loop keeps it grounded (paper Sec. IV-C, METHOD.md "Planning loop").

Per decision: encode the scene (``prompt_encoder``), ask the LLM (``llm``; with a GBNF
grammar of this graph's names for backends that can constrain decoding), parse the reply
without evaluating it and match it to the graph (``action_parser``). Re-planning:

* nothing ran (the last action was invalid, or infeasible before it started): no new
  information, so the same conversation goes on with a note on what went wrong;
* a skill ran and failed (or succeeded): the new scene is encoded afresh, with the outcome
  in the action history.

The episode ends as a failure after ``max_failures_without_change`` failures in a row with
no state change, when the LLM issues the same command ``repeat_limit`` times in a row (a
reply loop: same action, same target, same point), or at the high-level step cap. ``done()`` is handed to the skills, which decide
success from what was seen; the planner never ends an episode as a success by itself.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Optional, Sequence

from momallm_pipeline.config import StageConfig
from momallm_pipeline.data import STOP, Action, EpisodeSpec, SceneGraph, SkillResult, StepRecord
from momallm_pipeline.hookspecs import StageImpl, hookimpl
from momallm_pipeline.errors import UserError


PLANNER_VERSION = "moma_llm-1"


@dataclass
class MomaLLMConfig(StageConfig):
    """``max_failures_without_change``: failures in a row, none changing the world or map,
    that end the episode (5 in the paper). ``repeat_limit``: the same command (same target
    and point) this many times in a row ends it (a reply loop; skills report motion as a
    state change, so this rule cannot wait for "no change"). ``max_high_level_steps``:
    decision cap; empty means ``task.max_high_level_steps``. ``continue_conversation``:
    answer an infeasible command inside the same conversation (off: always a fresh query;
    an ablation). ``grammar``: pass a GBNF grammar of the current graph's names (backends
    that cannot constrain ignore it). ``grammar_text_chars``: length bound of the Analysis
    and Reasoning lines under the grammar (characters; 0: the grammar admits the command line
    alone, which halves a small local model's decoding time). ``explore_skip_radius`` (m): explore
    passes over frontiers this close to the robot, or to where an explore failed before,
    while the room has others."""

    impl: str = "moma_llm"
    max_failures_without_change: int = 5
    repeat_limit: int = 3
    max_high_level_steps: Optional[int] = None
    continue_conversation: bool = True
    grammar: bool = True
    grammar_text_chars: int = 120
    explore_skip_radius: float = 0.5


def nothing_ran(result: SkillResult) -> bool:
    """True when an action changed nothing because it could not start: an invalid argument,
    or a failure before any low-level step."""
    if result.status == "invalid_argument":
        return True
    return result.status == "failure" and result.low_level_steps == 0 and not result.state_changed


def _accepts_template(llm) -> bool:
    """Whether the backend takes the optional ``template`` keyword (the prompt-template version
    for its cache key); third-party backends written before it existed do not."""
    import inspect

    try:
        params = inspect.signature(llm.complete).parameters
    except (TypeError, ValueError):
        return False
    return "template" in params or any(p.kind is p.VAR_KEYWORD for p in params.values())


def _command_key(action: Action) -> tuple:
    """What makes two commands the same: the call, its target and its point (a frontier's
    point moves as it is explored, so repeated productive explores are not a loop)."""
    point = None if action.point is None else (round(action.point[0], 1), round(action.point[1], 1))
    return (action.name, action.target_id, point, action.call())


class MomaLLMPlanner:
    stops_when_target_seen = False

    def __init__(self, config, context) -> None:
        from momallm_pipeline_plugins.common.scene_text import DistanceBins

        self.config = config
        self.encoder = context.stage("prompt_encoder")
        self.llm = context.stage("llm")
        cap = config.max_high_level_steps
        if cap is None:
            cap = context.root_config.task.max_high_level_steps
        self.max_steps = int(cap)
        self.max_fails = int(config.max_failures_without_change)
        self.repeat_limit = int(config.repeat_limit)
        if self.max_steps < 1 or self.max_fails < 1 or self.repeat_limit < 2:
            raise UserError("planner: max_high_level_steps and max_failures_without_change must be >= 1 "
                             f"and repeat_limit >= 2 (got {self.max_steps}, {self.max_fails}, {self.repeat_limit})")
        self.bins = getattr(self.encoder, "bins", None) or DistanceBins()
        self.template = f"{getattr(self.encoder, 'version', type(self.encoder).__name__)}+{PLANNER_VERSION}"
        self._pass_template = _accepts_template(self.llm)
        self.episode: EpisodeSpec | None = None
        self._reset_state()

    def _reset_state(self) -> None:
        self._seen = 0
        self._fails = 0
        self._recent: list[tuple] = []
        self._conversation: list[dict[str, str]] | None = None
        self._infeasible = 0
        self._calls = 0
        self._prompt_tokens = 0
        self._completion_tokens = 0
        self._cost = 0.0
        self._stop_reason: str | None = None
        self._chosen: dict[str, Any] | None = None
        self._failed_explores: list[tuple[float, float]] = []

    # -- the protocol ------------------------------------------------------------------
    def reset(self, episode: EpisodeSpec, rng) -> None:
        self.episode = episode
        self._reset_state()

    def episode_extra(self) -> dict[str, Any]:
        return {
            "infeasible_actions_llm": self._infeasible,
            "llm_calls": self._calls,
            "llm_prompt_tokens": self._prompt_tokens,
            "llm_completion_tokens": self._completion_tokens,
            "llm_cost": round(self._cost, 6),
            "planner_stop_reason": self._stop_reason,
            "chosen_object": self._chosen,
        }

    def plan(self, scene_graph: SceneGraph, history: Sequence[StepRecord]) -> Action:
        if self.episode is None:
            raise RuntimeError("planner moma_llm: plan() before reset()")
        self._observe(history)
        reason = self._stop_condition(history)
        if reason is not None:
            self._stop_reason = reason
            return Action(name=STOP, raw=reason)
        messages = self._messages(scene_graph, history)
        grammar = self._grammar(scene_graph)
        tag = f"episode {self.episode.episode_id} step {len(history) + 1} planner"
        extra = {"template": self.template} if self._pass_template else {}
        reply = self.llm.complete(messages, grammar=grammar, tag=tag, **extra)
        self._calls += 1
        self._prompt_tokens += reply.prompt_tokens
        self._completion_tokens += reply.completion_tokens
        self._cost += reply.cost
        self._conversation = list(messages) + [{"role": "assistant", "content": reply.text}]

        from momallm_pipeline_plugins.planner.action_parser import parse_action

        action = parse_action(reply.text, scene_graph, self.bins, float(self.config.explore_skip_radius),
                              self._failed_explores)
        if action.invalid_reason is not None:
            self._infeasible += 1
        if action.name == "done":
            self._chosen = self._chosen_object(action, scene_graph, history)
        return action

    # -- loop rules --------------------------------------------------------------------
    def _observe(self, history: Sequence[StepRecord]) -> None:
        """Fold the steps not seen yet into the failure and repetition counters."""
        for rec in list(history)[self._seen:]:
            if rec.result.ok or rec.result.state_changed:
                self._fails = 0
            else:
                self._fails += 1
            if nothing_ran(rec.result) and rec.action.invalid_reason is None:
                self._infeasible += 1  # infeasible as found by the skill (planner-found ones counted already)
            self._recent.append(_command_key(rec.action))
            if rec.action.name == "explore" and rec.result.status == "failure" and rec.action.point is not None:
                self._failed_explores.append(rec.action.point)
        self._recent = self._recent[-self.repeat_limit:]
        self._seen = len(history)

    def _stop_condition(self, history: Sequence[StepRecord]) -> str | None:
        if len(history) >= self.max_steps:
            return f"high-level step cap reached ({self.max_steps} decisions)"
        if self._fails >= self.max_fails:
            return f"{self._fails} failures in a row without a state change"
        recent = self._recent
        if len(recent) >= self.repeat_limit and len(set(recent)) == 1:
            return f"the LLM repeated {recent[-1][3]} {len(recent)} times in a row"
        return None

    def _messages(self, sg: SceneGraph, history: Sequence[StepRecord]) -> list[dict[str, str]]:
        from momallm_pipeline_plugins.prompt_encoder.prompt_parts import infeasible_feedback

        last = history[-1] if history else None
        if (last is not None and self.config.continue_conversation and self._conversation is not None
                and nothing_ran(last.result)):
            reason = last.result.reason or last.action.invalid_reason or ""
            note = infeasible_feedback(last.action.call(), last.result.status, reason)
            return self._conversation + [{"role": "user", "content": note}]
        return self.encoder.encode(sg, self.episode, history)

    def _grammar(self, sg: SceneGraph) -> str | None:
        if not self.config.grammar:
            return None
        from momallm_pipeline_plugins.planner.grammar import build_grammar

        return build_grammar(sg, text_chars=int(self.config.grammar_text_chars),
                             fuzzy=self.episode.query is not None)

    def _chosen_object(self, action: Action, sg: SceneGraph, history: Sequence[StepRecord]) -> dict[str, Any] | None:
        """Which object done() settles on: the one it names, else the last one driven to."""
        from momallm_pipeline_plugins.common.scene_text import category_name, room_name

        target, source = action.target_id, "named in done()"
        if target is None or target not in sg.objects:
            target, source = None, "last object navigated to"
            for rec in reversed(list(history)):
                if rec.action.name in ("navigate", "go_to_and_open") and rec.result.ok and rec.action.target_id in sg.objects:
                    target = rec.action.target_id
                    break
        if target is None:
            return None
        obj = sg.objects[target]
        accepted = {category_name(c) for c in self.episode.accepted_categories}
        return {"instance_id": obj.instance_id, "category": obj.category,
                "room": room_name(sg.rooms[obj.room_id].label) if obj.room_id in sg.rooms else None,
                "source": source, "satisfies_request": category_name(obj.category) in accepted}


@hookimpl
def momallm_planners():
    return [StageImpl(name="moma_llm", factory=MomaLLMPlanner, schema=MomaLLMConfig,
                      description="MoMa-LLM: an LLM picks object-centric actions from the scene-graph prompt")]

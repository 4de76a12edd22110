"""The MoMa-LLM planning loop with a scripted LLM: re-planning cases, stop rules, accounting."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
from omegaconf import OmegaConf

import language_scenes as L
from momallm_pipeline.data import STOP, EpisodeSpec, Pose2D
from momallm_pipeline.hookspecs import LLMReply
from momallm_pipeline_plugins.planner.moma_llm import MomaLLMConfig, MomaLLMPlanner
from momallm_pipeline_plugins.prompt_encoder.structured import StructuredConfig, StructuredPromptEncoder


class ScriptedLLM:
    """Answers with the scripted commands in turn and remembers every request."""

    def __init__(self, commands):
        self.commands = list(commands)
        self.requests: list[dict] = []

    def complete(self, messages, *, grammar=None, tag="", template=""):
        self.requests.append({"messages": [dict(m) for m in messages], "grammar": grammar, "tag": tag,
                              "template": template})
        command = self.commands[min(len(self.requests), len(self.commands)) - 1]
        return LLMReply(text=f"Analysis: a\nReasoning: r\nCommand: {command}", model="scripted",
                        prompt_tokens=100, completion_tokens=10, cost=0.001)


def planner(commands, episode=None, **overrides):
    llm = ScriptedLLM(commands)
    encoder = StructuredPromptEncoder(OmegaConf.structured(StructuredConfig()))
    stages = {"llm": llm, "prompt_encoder": encoder}
    ctx = SimpleNamespace(stage=stages.__getitem__, root_config=OmegaConf.create({"task": {"max_high_level_steps": 50}}),
                          hooks=None, run_dir=None)
    cfg = OmegaConf.merge(OmegaConf.structured(MomaLLMConfig()), overrides)
    p = MomaLLMPlanner(cfg, ctx)
    p.reset(episode or L.episode(), np.random.default_rng(0))
    return p, llm


def run(p, results, sg=None):
    """Drive the planner like the runner: plan, then record the given outcome per step."""
    sg = sg or L.apartment()
    history, actions = [], []
    for k, outcome in enumerate(results):
        action = p.plan(sg, history)
        actions.append(action)
        if action.name == STOP:
            break
        status, steps, changed = outcome
        if action.invalid_reason:
            status, steps, changed = "invalid_argument", 0, False
        history.append(L.record(k, action, status, action.invalid_reason or "", steps, changed))
    return actions, history


def test_invalid_command_continues_the_same_conversation():
    p, llm = planner(["navigate(kitchen, sofa)", "navigate(living room, sofa)"])
    actions, _ = run(p, [("success", 10, True)] * 2)
    assert actions[0].invalid_reason and actions[1].target_id == 30
    first, second = llm.requests[0]["messages"], llm.requests[1]["messages"]
    assert second[:2] == first and second[2]["role"] == "assistant"
    assert second[2]["content"].endswith("Command: navigate(kitchen, sofa)")
    assert second[3]["role"] == "user"
    assert second[3]["content"].startswith("The command navigate(kitchen, sofa) was not executed: invalid argument "
                                           "(no 'sofa' in kitchen; it is in: living room)")


def test_a_skill_that_ran_and_failed_gets_a_fresh_query_with_the_failure_in_history():
    p, llm = planner(["explore(kitchen)", "explore(hallway)"])
    run(p, [("failure", 25, True), ("success", 10, True)])
    second = llm.requests[1]["messages"]
    assert len(second) == 2  # a new conversation: system + user
    assert "Previous actions (oldest first): explore(kitchen) - failure." in second[1]["content"]


def test_skill_side_infeasible_failures_also_continue_the_conversation_and_count():
    p, llm = planner(["go_to_and_open(bedroom-1, wardrobe)", "explore(hallway)"])
    run(p, [("failure", 0, False), ("success", 10, True)])
    assert len(llm.requests[1]["messages"]) == 4
    assert "was not executed: failure" in llm.requests[1]["messages"][3]["content"]
    assert p.episode_extra()["infeasible_actions_llm"] == 1


def test_five_failures_without_state_change_end_the_episode():
    bad = ["navigate(kitchen, sofa)", "explore(bedroom-1)", "close(kitchen, fridge)", "fly(kitchen)", "navigate(garage, car)"]
    p, llm = planner(bad + ["explore(hallway)"])
    actions, history = run(p, [("success", 10, True)] * 10)
    assert actions[-1].name == STOP and len(history) == 5
    assert actions[-1].raw == "5 failures in a row without a state change"
    extra = p.episode_extra()
    assert extra["infeasible_actions_llm"] == 5 and extra["llm_calls"] == 5
    assert extra["planner_stop_reason"] == actions[-1].raw


def test_a_state_change_resets_the_failure_count():
    script = ["fly(a)", "fly(b)", "fly(c)", "fly(d)", "explore(hallway)", "fly(e)", "fly(f)", "explore(living room)"]
    p, _ = planner(script)
    actions, _ = run(p, [("success", 10, True)] * 8)
    assert STOP not in [a.name for a in actions]


def test_repeating_the_same_command_ends_the_episode():
    p, llm = planner(["navigate(kitchen, oven)"])
    actions, history = run(p, [("success", 1, True)] * 10)  # skills call motion a state change
    assert len(history) == 3 and actions[-1].name == STOP
    assert actions[-1].raw == "the LLM repeated navigate(kitchen, oven) 3 times in a row"


def test_exploring_one_room_again_and_again_is_not_a_loop_while_its_frontier_moves():
    sgs = []
    for k in range(6):
        sg = L.apartment()
        sg.frontiers[3] = L.FrontierNode(3, "leading_out", 0, (0.0, -0.8 - 0.5 * k), size=7)
        sgs.append(sg)
    p, _ = planner(["explore(hallway)"], max_high_level_steps=6)
    history = []
    for k, sg in enumerate(sgs):
        action = p.plan(sg, history)
        assert action.name == "explore" and action.target_id == 3
        history.append(L.record(k, action, "success", "", 30, True))
    assert p.plan(sgs[-1], history).raw == "high-level step cap reached (6 decisions)"


def test_the_step_cap_comes_from_the_task_by_default():
    p, _ = planner(["explore(hallway)"])
    assert p.max_steps == 50


def test_done_is_left_to_the_skills_and_records_the_chosen_object():
    fuzzy = EpisodeSpec(episode_id="f1", scene="handmade", target="apple", seed=0, start=Pose2D(1.0, 0.2),
                        accepted=("apple", "banana"), query="Find me some fruit.")
    p, llm = planner(["navigate(kitchen, dining table)", "done(kitchen, apple)"], episode=fuzzy)
    actions, _ = run(p, [("success", 10, True)] * 2)
    assert actions[-1].name == "done" and actions[-1].target_id == 26
    assert p.stops_when_target_seen is False
    assert p.episode_extra()["chosen_object"] == {"instance_id": 26, "category": "apple", "room": "kitchen",
                                                  "source": "named in done()", "satisfies_request": True}
    assert 'done(" navigate-args ")' in llm.requests[-1]["grammar"]  # fuzzy: done may name the object

    p, _ = planner(["navigate(kitchen, dining table)", "done()"], episode=fuzzy)
    run(p, [("success", 10, True)] * 2)
    chosen = p.episode_extra()["chosen_object"]
    assert chosen["instance_id"] == 25 and chosen["source"] == "last object navigated to"
    assert chosen["satisfies_request"] is False


def test_requests_carry_tag_template_and_a_grammar_of_the_current_graph():
    p, llm = planner(["explore(hallway)"])
    run(p, [("success", 10, True)] * 2)
    req = llm.requests[1]
    assert req["tag"] == "episode e0 step 2 planner"
    assert req["template"].startswith("structured-1/") and req["template"].endswith("+moma_llm-1")
    assert '"explore(" (' in req["grammar"] and '"closed shoe cabinet"' in req["grammar"]
    extra = p.episode_extra()
    assert (extra["llm_calls"], extra["llm_prompt_tokens"], extra["llm_completion_tokens"]) == (2, 200, 20)
    p2, llm2 = planner(["explore(hallway)"], grammar=False)
    run(p2, [("success", 10, True)])
    assert llm2.requests[0]["grammar"] is None


def test_reset_clears_episode_state():
    p, _ = planner(["fly(x)"])
    run(p, [("success", 10, True)] * 2)
    assert p.episode_extra()["infeasible_actions_llm"] == 2
    p.reset(L.episode(), np.random.default_rng(1))
    assert p.episode_extra()["infeasible_actions_llm"] == 0 and p.episode_extra()["llm_calls"] == 0


def test_backends_without_the_template_keyword_still_work():
    class OldBackend(ScriptedLLM):
        def complete(self, messages, *, grammar=None, tag=""):
            return super().complete(messages, grammar=grammar, tag=tag)

    llm = OldBackend(["explore(hallway)"])
    encoder = StructuredPromptEncoder(OmegaConf.structured(StructuredConfig()))
    ctx = SimpleNamespace(stage={"llm": llm, "prompt_encoder": encoder}.__getitem__,
                          root_config=OmegaConf.create({"task": {"max_high_level_steps": 50}}), hooks=None, run_dir=None)
    p = MomaLLMPlanner(OmegaConf.structured(MomaLLMConfig()), ctx)
    p.reset(L.episode(), np.random.default_rng(0))
    assert p.plan(L.apartment(), []).name == "explore"


def test_bad_loop_settings_are_refused():
    with pytest.raises(ValueError, match="repeat_limit >= 2"):
        planner(["done()"], repeat_limit=1)


def test_a_failed_explore_sends_the_next_explore_of_that_room_elsewhere():
    sg = L.apartment()
    sg.frontiers.append(L.FrontierNode(9, "leading_out", 2, (0.0, 1.5), size=3))
    p, _ = planner(["explore(living room)"])
    first = p.plan(sg, [])
    assert first.target_id == 9
    history = [L.record(0, first, "failure", "no path to the frontier", 0, False)]
    assert p.plan(sg, history).target_id == 0

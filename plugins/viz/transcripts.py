"""Per-episode LLM transcripts: ``transcript_<episode_id>.md`` in the run directory.

A lifecycle plugin. For every high-level step it writes each LLM call of the step (the
prompt messages, the reply, tokens and latency; calls of any stage, e.g. the room
classifier's too), then the parsed action and its outcome; at the end, the episode's result
and, for fuzzy search, the object the planner chose. A conversation that continues after an
infeasible command shows only its new messages, and a system message already shown is
referred to by its step. Text is appended as it happens, so a killed
run keeps what was written, and secrets are removed. ``output.transcripts=false`` turns
it off.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from momallm_pipeline.hookspecs import hookimpl

from momallm_pipeline_plugins.common.redaction import redact

#: run_dir -> whether transcripts are wanted (set at run start; default on).
_ENABLED: dict[str, bool] = {}


@dataclass
class _Episode:
    path: Path
    steps_done: int = 0
    step_open: bool = False
    last_messages: list[dict[str, str]] = field(default_factory=list)
    systems: dict[str, int] = field(default_factory=dict)  # system text -> step it was first shown


#: The episode being written (a process runs one episode at a time).
_ACTIVE: dict[str, _Episode] = {}


def _fence(text: str) -> str:
    longest = max((len(m) for m in re.findall(r"`+", text)), default=0)
    ticks = "`" * max(3, longest + 1)
    return f"{ticks}text\n{text}\n{ticks}\n"


def _write(ep: _Episode, text: str) -> None:
    with open(ep.path, "a", encoding="utf-8") as fh:
        fh.write(redact(text))


def _open_step(ep: _Episode) -> None:
    if not ep.step_open:
        _write(ep, f"\n## Step {ep.steps_done + 1}\n")
        ep.step_open = True


@hookimpl
def momallm_run_start(config, run_dir):
    output = config.get("output") if hasattr(config, "get") else None
    _ENABLED[str(run_dir)] = bool(output.get("transcripts", True)) if output is not None else True


@hookimpl
def momallm_episode_start(episode, run_dir):
    _ACTIVE.pop("current", None)
    if not _ENABLED.get(str(run_dir), True):
        return
    path = Path(run_dir) / f"transcript_{episode.episode_id}.md"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("", encoding="utf-8")
    ep = _Episode(path)
    _ACTIVE["current"] = ep
    lines = [f"# Transcript of episode {episode.episode_id}\n",
             f"- scene: {episode.scene}", f"- task: {episode.instruction}", f"- seed: {episode.seed}"]
    if episode.query is not None:
        lines.append(f"- accepted categories: {', '.join(episode.accepted_categories)}")
    _write(ep, "\n".join(lines) + "\n")


@hookimpl
def momallm_llm_call(tag, messages, reply, backend):
    ep = _ACTIVE.get("current")
    if ep is None:
        return
    _open_step(ep)
    msgs = [{"role": str(m["role"]), "content": str(m.get("content") or "")} for m in messages]
    prev = ep.last_messages
    continued = bool(prev) and len(msgs) > len(prev) and msgs[:len(prev)] == prev
    new = msgs[len(prev):] if continued else msgs
    parts = [f"\n### LLM call: {tag or 'untagged'}\n",
             f"{backend} / {reply.model}: {reply.prompt_tokens} prompt + {reply.completion_tokens} completion "
             f"tokens, {reply.latency:.2f} s{', from the cache' if reply.cached else ''}"
             f"{', conversation continued' if continued else ''}\n"]
    for m in new:
        if m["role"] == "system" and m["content"] in ep.systems:
            parts.append(f"\n**system**: as shown in step {ep.systems[m['content']]}\n")
            continue
        if m["role"] == "system":
            ep.systems[m["content"]] = ep.steps_done + 1
        parts.append(f"\n**{m['role']}**\n\n{_fence(m['content'])}")
    parts.append(f"\n**reply**\n\n{_fence(reply.text)}")
    _write(ep, "".join(parts))
    ep.last_messages = msgs + [{"role": "assistant", "content": reply.text}]


def _describe_action(action) -> str:
    text = f"`{action.call()}`"
    if action.target_id is not None:
        what = "frontier" if action.name == "explore" else "object"
        text += f" -> {what} {action.target_id}"
    if action.point is not None:
        text += f" at ({action.point[0]:.2f}, {action.point[1]:.2f})"
    if action.invalid_reason:
        text += f"\n\nnot executable: {action.invalid_reason}"
    return text


@hookimpl
def momallm_step_end(episode, record):
    ep = _ACTIVE.get("current")
    if ep is None:
        return
    _open_step(ep)
    r = record.result
    changed = "state changed" if r.state_changed else "no state change"
    _write(ep, f"\n### Action\n\n{_describe_action(record.action)}\n\n### Outcome\n\n"
               f"{r.status}: {r.reason or '-'} ({r.low_level_steps} low-level steps, {r.distance:.2f} m, "
               f"{changed})\n")
    ep.steps_done += 1
    ep.step_open = False


def _chosen_text(chosen: Any) -> str | None:
    if not isinstance(chosen, dict):
        return None
    room = f" in {chosen['room']}" if chosen.get("room") else ""
    verdict = "satisfies the request" if chosen.get("satisfies_request") else "does not satisfy the request"
    return (f"- chosen object: {chosen.get('category')} (object {chosen.get('instance_id')}{room}, "
            f"{chosen.get('source')}; {verdict})")


@hookimpl
def momallm_episode_end(episode, result, run_dir):
    ep = _ACTIVE.pop("current", None)
    if ep is None:
        return
    lines = ["\n## Result\n", f"- success: {result.success}", f"- termination: {result.termination}",
             f"- high-level steps: {result.high_level_steps}, low-level steps: {result.low_level_steps}",
             f"- distance travelled: {result.distance_traveled:.2f} m, interactions: {result.object_interactions}",
             f"- infeasible actions: {result.infeasible_actions}"]
    extra = result.extra or {}
    chosen = _chosen_text(extra.get("chosen_object"))
    if chosen:
        lines.append(chosen)
    if "llm_calls" in extra:
        lines.append(f"- LLM calls: {extra['llm_calls']} ({extra.get('llm_prompt_tokens', 0)} prompt + "
                     f"{extra.get('llm_completion_tokens', 0)} completion tokens)")
    _write(ep, "\n".join(lines) + "\n")

"""The parts both prompt encoders share: the system message, the action history and the rules.

The structured and the JSON encoder differ only in how they describe the scene, so that
the ablation measures the scene encoding and nothing else.
"""

from __future__ import annotations

from typing import Sequence

from momallm_pipeline.data import EpisodeSpec, SceneGraph, StepRecord
from momallm_pipeline.errors import UserError

from momallm_pipeline_plugins.common.scene_text import realigned_call

#: Bump when the wording below changes: it is part of the LLM cache key.
PARTS_VERSION = "parts-1"

OUTCOME_WORDS = {"success": "success", "failure": "failure", "invalid_argument": "invalid argument"}


def is_fuzzy(episode: EpisodeSpec) -> bool:
    return episode.query is not None


def goal_text(episode: EpisodeSpec) -> str:
    """What is searched for, as the rules refer to it: ``a mug`` or ``an object that
    satisfies the request``."""
    if is_fuzzy(episode):
        return "an object that satisfies the request"
    from momallm_pipeline_plugins.common.scene_text import category_name, inflector

    return inflector().a(category_name(episode.target))


def system_message(episode: EpisodeSpec) -> str:
    if is_fuzzy(episode):
        task = f'Request: "{episode.query}" Find an object in the apartment that satisfies it.'
        done_line = ("done(room_name, object_name): finish, naming the object you chose. Call it as soon "
                     "as an object that satisfies the request has been seen.")
    else:
        goal = goal_text(episode)
        task = f"Task: find {goal}."
        done_line = f"done(): finish. Call it as soon as {goal} has been seen."
    return "\n".join([
        "You control a mobile robot with an arm in an apartment it has never seen before.",
        task,
        "You know the apartment only from the scene description you are given, which grows as "
        "you explore. Things may be stored inside closed containers, and rooms may lie behind "
        "closed doors.",
        "Commands:",
        "1. navigate(room_name, object_name): drive to an object in a room.",
        "2. go_to_and_open(room_name, object_name): drive to a closed door or container and open it.",
        "3. close(room_name, object_name): close an opened door or container.",
        "4. explore(room_name): drive into the unexplored space in or next to a room.",
        f"5. {done_line}",
        "Answer with exactly three lines:",
        "Analysis: <what is known and where the target could be>",
        "Reasoning: <why the next command is the best one>",
        "Command: <one command>",
    ])


def history_length(config) -> int:
    """h, the number of past actions in the prompt, checked once for both encoders."""
    length = int(config.history_length)
    if length < 0:
        raise UserError(f"prompt_encoder.history_length must be >= 0, got {length}")
    return length


def history_text(sg: SceneGraph, history: Sequence[StepRecord], length: int) -> str:
    """The last ``length`` actions with their outcomes, re-aligned to the current rooms."""
    recent = list(history)[-length:] if length > 0 else []
    if not recent:
        return "Previous actions: none."
    items = [f"{realigned_call(r.action, sg)} - {OUTCOME_WORDS.get(r.result.status, r.result.status)}"
             for r in recent]
    return "Previous actions (oldest first): " + "; ".join(items) + "."


def question_and_rules(episode: EpisodeSpec) -> str:
    goal = goal_text(episode)
    done_rule = ("call done(room_name, object_name) as soon as an object that satisfies the request "
                 "has been seen" if is_fuzzy(episode) else f"call done() as soon as {goal} has been seen")
    return "\n".join([
        f"Which command brings you closest to finding {goal}? If it cannot be in a known room or "
        "container, open doors or explore.",
        "Rules: give exactly one command; use room and object names exactly as written above; "
        f"explore only rooms that have unexplored space; {done_rule}; an action that keeps failing "
        "is probably impossible, so choose another one.",
    ])


def infeasible_feedback(call: str, status: str, reason: str) -> str:
    """The follow-up message when a command could not even start (the conversation goes on)."""
    why = f" ({reason})" if reason else ""
    outcome = OUTCOME_WORDS.get(status, status)
    return (f"The command {call} was not executed: {outcome}{why}. Nothing has changed. "
            "Choose another command and answer in the same three-line format.")

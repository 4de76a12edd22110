"""A GBNF grammar, built per decision, that admits only well-formed replies naming this
scene graph's rooms and objects.

Backends that decode under a grammar (llama.cpp) can then only produce a command that the
action parser resolves; others ignore the grammar. Object names are offered both with the
state folded in (as the structured prompt writes them) and bare (as the JSON prompt does).
"""

from __future__ import annotations

from momallm_pipeline.data import SceneGraph
from momallm_pipeline.errors import UserError

from momallm_pipeline_plugins.common import scene_text as st


def literal(text: str) -> str:
    """A GBNF string literal."""
    escaped = text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n")
    return f'"{escaped}"'


def _alternatives(names: list[str]) -> str:
    return " | ".join(literal(n) for n in names)


def _object_names(objs) -> list[str]:
    names: set[str] = set()
    for o in objs:
        names.add(st.object_name(o))
        names.add(st.category_name(o.category))
    return sorted(names)


def build_grammar(sg: SceneGraph, *, text_chars: int = 120, fuzzy: bool = False) -> str:
    """The grammar of one decision. ``text_chars`` bounds the Analysis and Reasoning lines
    (so a small model cannot ramble past its token budget before the command); 0 leaves
    them out and admits the command line alone (fewer tokens to decode, for small local
    models). ``fuzzy`` lets ``done`` name the chosen object."""
    if text_chars < 0:
        raise UserError(f"grammar text_chars must be >= 0, got {text_chars}")
    rules: list[str] = []
    by_action: dict[str, list[str]] = {"navigate": [], "go_to_and_open": [], "close": []}
    explore_rooms: list[str] = []
    for k, rid in enumerate(sorted(sg.rooms)):
        room = st.room_name(sg.rooms[rid].label)
        objs = sg.objects_in(rid)
        selections = {
            "navigate": objs,
            "go_to_and_open": [o for o in objs if o.state != "open" and (o.openable or o.state == "closed")],
            "close": [o for o in objs if o.state == "open"],
        }
        for action, chosen in selections.items():
            names = _object_names(chosen)
            if names:
                rule = f"{action.replace('_', '-')}-r{k}"
                rules.append(f"{rule} ::= {literal(room + ', ')} ({_alternatives(names)})")
                by_action[action].append(rule)
        if sg.frontiers_in(rid):
            explore_rooms.append(room)
    commands = ['"done()"']
    if fuzzy and by_action["navigate"]:
        commands.append('"done(" navigate-args ")"')
    for action, alts in by_action.items():
        if alts:
            arg_rule = f"{action.replace('_', '-')}-args"
            rules.append(f"{arg_rule} ::= " + " | ".join(alts))
            commands.append(f'"{action}(" {arg_rule} ")"')
    if explore_rooms:
        commands.append(f'"explore(" ({_alternatives(explore_rooms)}) ")"')
    if text_chars > 0:
        head = ['root ::= "Analysis: " text "\\nReasoning: " text "\\nCommand: " command',
                f"text ::= [^\\n]{{1,{int(text_chars)}}}"]
    else:
        head = ['root ::= "Command: " command']
    head.append("command ::= " + " | ".join(commands))
    return "\n".join(head + rules) + "\n"

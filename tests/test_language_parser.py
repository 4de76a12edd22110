"""Reply parsing and grounding: examples, property tests, and the per-decision grammar."""

from __future__ import annotations

import re

import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as hs

import language_scenes as L
from momallm_pipeline.data import ACTION_NAMES, STOP
from momallm_pipeline_plugins.planner.action_parser import INVALID, extract_call, parse_action
from momallm_pipeline_plugins.planner.grammar import build_grammar

SG = L.apartment()


def cmd(text: str):
    return parse_action(f"Analysis: a\nReasoning: b\nCommand: {text}", SG)


@pytest.mark.parametrize("written, name, target", [
    ("navigate(kitchen, dining table)", "navigate", 25),
    ('navigate(Kitchen, "Dining-Table")', "navigate", 25),
    ("navigate(kitchen, dining_tables)", "navigate", 25),
    ("navigate(the kitchen, table)", "navigate", 25),  # head noun of the room's only table
    ("go_to_and_open(kitchen, 3 closed cabinets)", "go_to_and_open", 21),  # nearest of three
    ("`go_to_and_open('kitchen', 'closed cabinet')`", "go_to_and_open", 21),
    ("goToAndOpen(kitchen, fridge)", "go_to_and_open", 20),
    ("close(living_room, opened dresser)", "close", 32),
    ("close(hallway, door)", "close", 100),  # the open one, though closed doors are nearer
    ("go_to_and_open(hallway, door)", "go_to_and_open", 101),  # the nearest closed one
    ("navigate(bedroom, bed)", "navigate", 40),  # "bedroom" = bedroom-1 or -2: nearest bed
    ("navigate(Bedroom 2, bed)", "navigate", 50),
    ("navigate(bedroom-1, chairs)", "navigate", 43),  # the nearer chair
    ('navigate(room_name="kitchen", object_name="oven")', "navigate", 24),
    ("navigate(kitchen, object:22)", "navigate", 22),
    ("explore(living room (near))", "explore", 0),
    ("explore(very close hallway)", "explore", 3),
    ("explore(kitchen)", "explore", 1),  # no leading-out frontier: the within-room one
    ("done()", "done", None),
    ("done(kitchen, apple)", "done", 26),
])
def test_valid_commands_resolve_to_the_right_instance(written, name, target):
    action = cmd(written)
    assert action.invalid_reason is None, action.invalid_reason
    assert (action.name, action.target_id) == (name, target)
    if target is not None:
        assert action.point is not None


@pytest.mark.parametrize("written, name, reason", [
    ("navigate(kitchen, sofa)", "navigate", "no 'sofa' in kitchen; it is in: living room"),
    ("navigate(garage, car)", "navigate", "no room named 'garage'; rooms are: hallway, kitchen, living room, bedroom-1, bedroom-2"),
    ("navigate(kitchen)", "navigate", "navigate takes 2 arguments (room_name, object_name), got 1"),
    ("go_to_and_open(living room, dresser)", "go_to_and_open", "the dresser is already open"),
    ("close(kitchen, fridge)", "close", "the fridge is already closed"),
    ("explore(bedroom-1)", "explore", "bedroom-1 has no unexplored space"),
    ("fly(kitchen)", INVALID, "unknown command 'fly'"),
    ("stop()", INVALID, "unknown command 'stop'"),
])
def test_invalid_commands_say_why(written, name, reason):
    action = cmd(written)
    assert action.name == name
    assert action.invalid_reason is not None and action.invalid_reason.startswith(reason)
    assert action.call() == written  # invalid calls are recorded as written


def test_command_line_wins_over_calls_in_the_reasoning():
    reply = "Analysis: navigate(kitchen, fridge) looks good\nReasoning: but first\nCommand: explore(hallway)"
    assert parse_action(reply, SG).name == "explore"
    reply = "I could navigate(kitchen, fridge), or better explore(hallway)."
    assert parse_action(reply, SG).name == "explore"  # no Command line: the last call
    assert parse_action("**Command:** navigate(kitchen, oven)", SG).target_id == 24
    assert extract_call("no call here") is None


def test_no_command_is_invalid_not_a_crash():
    for reply in ("", "   ", "I do not know.", "Command:", "Command: ()"):
        action = parse_action(reply, SG)
        assert action.name == INVALID and action.invalid_reason


# -- properties ---------------------------------------------------------------------------
@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(hs.text(max_size=300))
def test_parser_never_crashes_and_never_stops_on_arbitrary_text(text):
    action = parse_action(text, SG)
    assert action.name in ACTION_NAMES or action.name == INVALID
    assert action.name != STOP
    if action.name != "done" and action.invalid_reason is None:
        assert action.target_id is not None


@settings(max_examples=200, deadline=None)
@given(hs.lists(hs.sampled_from(["navigate", "go_to_and_open", "close", "explore", "done", "(", ")", ",",
                                 "kitchen", "cabinet", "Command:", "\n", " ", '"', "object:", "22", "-"]),
                max_size=40))
def test_parser_never_crashes_on_command_like_noise(tokens):
    action = parse_action("".join(tokens), SG)
    assert action.name in ACTION_NAMES or action.name == INVALID


def _graph_words() -> set[str]:
    words = set()
    for text in [r.label for r in SG.rooms.values()] + [o.category for o in SG.objects.values()]:
        words.update(re.split(r"[\s_\-]+", text.lower()))
    return words


_WORDS = _graph_words() | {"room", "object", "obj", "instance", "id", "frontier", "the", "a", "an"}
_name = hs.text(alphabet="abcdefghijklmnopqrstuvwxyzXYZ -_'", min_size=1, max_size=24)


def _foreign(name: str) -> bool:
    """No word of the name (in any singular/plural form) is a word of the graph's names."""
    from momallm_pipeline_plugins.common.scene_text import singular

    words = [w for w in re.split(r"[\s_\-']+", name.lower()) if w]
    return bool(words) and not any(w in _WORDS or singular(w) in _WORDS or w + "s" in _WORDS for w in words)


@settings(max_examples=200, deadline=None)
@given(_name)
def test_every_object_name_not_in_the_graph_is_invalid(name):
    assume(_foreign(name))
    for action_name in ("navigate", "go_to_and_open", "close"):
        for room in ("kitchen", "living room", "bedroom-2"):
            action = cmd(f"{action_name}({room}, {name})")
            assert action.invalid_reason is not None, (action_name, room, name)
            assert action.target_id is None


@settings(max_examples=200, deadline=None)
@given(_name)
def test_every_room_name_not_in_the_graph_is_invalid(name):
    assume(_foreign(name))
    assert cmd(f"explore({name})").invalid_reason is not None
    assert cmd(f"navigate({name}, fridge)").invalid_reason is not None


# -- grammar ------------------------------------------------------------------------------
def test_grammar_names_only_this_graphs_rooms_and_objects():
    g = build_grammar(SG)
    assert 'navigate-r1 ::= "kitchen, " (' in g
    assert '"closed cabinet"' in g and '"dining table"' in g
    assert "garage" not in g and "mug" not in g
    # go_to_and_open offers closed or openable things only; close offers open things only
    open_rule = next(line for line in g.splitlines() if line.startswith("go-to-and-open-r1 ::="))
    assert "cabinet" in open_rule and "table" not in open_rule and "apple" not in open_rule
    assert not any(line.startswith("go-to-and-open-r2 ") for line in g.splitlines())  # all open in there
    close_rule = next(line for line in g.splitlines() if line.startswith("close-r2 ::="))
    assert "dresser" in close_rule
    explore = next(line for line in g.splitlines() if line.startswith("command ::=")).split('"explore(" (')[1]
    assert "bedroom-1" not in explore and "kitchen" in explore and "living room" in explore


def test_grammar_compiles_in_llama_cpp():
    from llama_cpp import LlamaGrammar

    for sg in (L.apartment(), L.start_scene()):
        for fuzzy in (False, True):
            LlamaGrammar.from_string(build_grammar(sg, fuzzy=fuzzy), verbose=False)


def test_explore_passes_over_a_frontier_the_robot_stands_on():
    from momallm_pipeline.data import FrontierNode, Pose2D, RobotState

    sg = L.apartment()
    sg.robot = RobotState(Pose2D(0.0, 5.3), 2)  # on the living room's leading-out frontier 0
    sg.frontiers.append(FrontierNode(9, "leading_out", 2, (0.0, 1.5), size=3))
    assert parse_action("Command: explore(living room)", sg).target_id == 9
    assert parse_action("Command: explore(living room)", sg, explore_skip_radius=0.0).target_id == 0
    sg.frontiers = [f for f in sg.frontiers if f.frontier_id != 9]
    assert parse_action("Command: explore(living room)", sg).target_id == 0  # the only one: still taken


def _expand(grammar: str, symbol: str = "root") -> list[str]:
    """Every string a literal-only GBNF grammar (as build_grammar writes with text_chars=0)
    admits: rules of quoted literals, rule names, parentheses and |."""
    rules = dict(line.split(" ::= ", 1) for line in grammar.strip().splitlines())
    tokens_of = lambda body: re.findall(r'"(?:[^"\\]|\\.)*"|[()|]|[A-Za-z0-9-]+', body)  # noqa: E731

    def alternatives(tokens, k):
        """Parse alternatives from tokens[k:], up to a closing parenthesis: (strings, next k)."""
        out, seq = [], [""]
        while k < len(tokens) and tokens[k] != ")":
            t = tokens[k]
            if t == "|":
                out += seq
                seq, k = [""], k + 1
                continue
            if t == "(":
                part, k = alternatives(tokens, k + 1)
                k += 1
            elif t.startswith('"'):
                part, k = [t[1:-1].replace('\\"', '"').replace("\\\\", "\\")], k + 1
            else:
                part, k = expand(t), k + 1
            seq = [a + b for a in seq for b in part]
        return out + seq, k

    def expand(name):
        return alternatives(tokens_of(rules[name]), 0)[0]

    return expand(symbol)


@pytest.mark.parametrize("scene, fuzzy", [(L.apartment, False), (L.apartment, True), (L.start_scene, False),
                                          (lambda: L.resegmented(L.apartment()), False)])
def test_every_command_the_grammar_admits_resolves_to_a_valid_action(scene, fuzzy):
    sg = scene()
    replies = _expand(build_grammar(sg, text_chars=0, fuzzy=fuzzy))
    assert len(replies) > 10 and all(r.startswith("Command: ") for r in replies)
    for reply in replies:
        action = parse_action(reply, sg)
        assert action.invalid_reason is None, (reply, action.invalid_reason)
        assert action.name in ACTION_NAMES
        if action.name not in ("done",):
            assert action.target_id is not None


def test_explore_passes_over_frontiers_where_an_explore_failed():
    from momallm_pipeline.data import FrontierNode

    sg = L.apartment()
    sg.frontiers.append(FrontierNode(9, "leading_out", 2, (0.0, 1.5), size=3))
    assert parse_action("Command: explore(living room)", sg).target_id == 9  # the nearer one
    assert parse_action("Command: explore(living room)", sg, failed_explores=[(0.1, 1.4)]).target_id == 0
    both = [(0.0, 1.5), (0.0, 5.5)]
    assert parse_action("Command: explore(living room)", sg, failed_explores=both).target_id == 9  # none left: nearest

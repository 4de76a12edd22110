"""Room classifiers: embedding (offline MiniLM), LLM (cached, parsed, unique), oracle."""

from __future__ import annotations

from pathlib import Path

import networkx as nx
import pytest
from omegaconf import OmegaConf

from momallm_pipeline.data import GridFrame, GroundTruth, NavGraph, Pose2D, RobotState, Room, SceneGraph, SceneObject
from momallm_pipeline.hookspecs import LLMReply, StageContext
from momallm_pipeline_plugins.common.room_labels import clean_label, make_unique
from momallm_pipeline_plugins.room_classifier.embedding import EmbeddingClassifierConfig, EmbeddingRoomClassifier
from momallm_pipeline_plugins.room_classifier.ground_truth import (
    GroundTruthClassifierConfig,
    GroundTruthRoomClassifier,
)
from momallm_pipeline_plugins.room_classifier.llm import (
    LLMClassifierConfig,
    LLMRoomClassifier,
    parse_reply,
    reply_grammar,
)

FRAME = GridFrame(origin=(0.0, 0.0), cell_size=0.1, shape=(100, 100))


def scene(rooms: dict[int, list[str]], centres: dict[int, tuple[float, float]] | None = None) -> SceneGraph:
    """Rooms with the given object categories; each room has two graph nodes at its centre."""
    g = nx.Graph()
    room_objs, objects, oid = {}, {}, 1
    for rid, cats in rooms.items():
        cx, cy = (centres or {}).get(rid, (rid * 4.0 + 2.0, 2.0))
        g.add_node(2 * rid, pos=(cx - 0.2, cy), cell=(0, 0))
        g.add_node(2 * rid + 1, pos=(cx + 0.2, cy), cell=(0, 0))
        g.add_edge(2 * rid, 2 * rid + 1, length=0.4)
        room_objs[rid] = Room(rid, f"room-{rid}", [2 * rid, 2 * rid + 1], (cx, cy))
        for c in cats:
            objects[oid] = SceneObject(oid, c, "object", rid, (cx, cy, 0.5))
            oid += 1
    return SceneGraph(rooms=room_objs, objects=objects, doors={}, frontiers=[],
                      robot=RobotState(Pose2D(0, 0), None), nav_graph=NavGraph(g, FRAME))


# ---------------------------------------------------------------------------- labels
def test_labels_are_cleaned_and_made_unique():
    assert clean_label("  Living_Room. ") == "living room"
    assert clean_label("**!!**") == "room"
    assert clean_label("a very long name that goes on and on and on forever") == "a very long name that goes on"
    assert make_unique({3: "bedroom", 1: "bedroom", 2: "kitchen"}) == {1: "bedroom-1", 2: "kitchen", 3: "bedroom-2"}
    # A generated name never takes another room's label.
    assert make_unique({1: "bedroom", 2: "bedroom", 3: "bedroom-1"}) == {1: "bedroom-2", 2: "bedroom-3", 3: "bedroom-1"}


# ------------------------------------------------------------------------- embedding
@pytest.fixture(scope="module")
def embedding():
    return EmbeddingRoomClassifier(OmegaConf.structured(EmbeddingClassifierConfig()))


def test_embedding_labels_obvious_rooms(embedding):
    sg = scene({0: ["stove", "fridge"], 1: ["toilet", "sink"], 2: ["bed", "nightstand"],
                3: ["sofa", "coffee_table"], 4: []})
    assert dict(embedding.classify(sg)) == {0: "kitchen", 1: "bathroom", 2: "bedroom", 3: "living room",
                                             4: "corridor"}


def test_embedding_makes_duplicates_unique_and_caches(embedding):
    sg = scene({0: ["bed"], 1: ["toilet"], 2: ["bed", "wardrobe"]})
    assert dict(embedding.classify(sg)) == {0: "bedroom-1", 1: "bathroom", 2: "bedroom-2"}
    n = len(embedding._cache)
    embedding.classify(sg)
    assert len(embedding._cache) == n


def test_embedding_ignores_doors_by_default(embedding):
    sg = scene({0: ["toilet", "sink"]})
    sg.objects[99] = SceneObject(99, "door", "door", 0, (0, 0, 0), state="closed")
    assert embedding.label_for(["toilet", "sink"]) == embedding.classify(sg)[0] == "bathroom"


def test_embedding_config_is_checked():
    with pytest.raises(ValueError, match="room_types"):
        EmbeddingRoomClassifier(OmegaConf.structured(EmbeddingClassifierConfig(room_types=[])))


# ------------------------------------------------------------------------------- llm
class FakeLLM:
    """Recorded replies, one per call, with the messages it was asked."""

    def __init__(self, replies):
        self.replies = list(replies)
        self.asked = []

    def complete(self, messages, *, grammar=None, tag="", **_):
        self.asked.append({"messages": messages, "grammar": grammar, "tag": tag})
        return LLMReply(text=self.replies.pop(0), model="fake")


def llm_classifier(fake, **cfg):
    ctx = StageContext(root_config=OmegaConf.create({}), run_dir=Path("."), hooks=None,
                       stage=lambda name: {"llm": fake}[name])
    return LLMRoomClassifier(OmegaConf.structured(LLMClassifierConfig(**cfg)), ctx)


def test_llm_classifier_names_rooms_and_makes_them_unique():
    fake = FakeLLM(["Room 1: Bedroom\nRoom 2: bedroom.\nRoom 3: Kitchen"])
    clf = llm_classifier(fake)
    clf.reset(type("E", (), {"episode_id": "e7"})())
    labels = clf.classify(scene({0: ["bed"], 1: ["bed", "lamp", "lamp"], 2: ["stove"]}))
    assert dict(labels) == {0: "bedroom-1", 1: "bedroom-2", 2: "kitchen"}
    (call,) = fake.asked
    user = call["messages"][-1]["content"]
    assert "Room 2: [2 lamps, bed]" in user and "Room 3: [stove]" in user
    assert call["tag"] == "episode e7 room_classifier"
    assert call["grammar"] is not None and 'line3 ::= "Room 3: "' in call["grammar"]


def test_llm_classifier_unchanged_prompt_makes_no_call():
    fake = FakeLLM(["Room 1: kitchen\nRoom 2: bathroom", "Room 1: kitchen\nRoom 2: office\nRoom 3: hallway"])
    clf = llm_classifier(fake)
    sg = scene({0: ["stove"], 1: ["toilet"]})
    first = clf.classify(sg)
    assert clf.classify(sg) == first and clf.classify(scene({5: ["stove"], 9: ["toilet"]})) == {5: "kitchen", 9: "bathroom"}
    assert len(fake.asked) == 1, "same object lists -> same prompt -> cached, even with new room ids"
    assert dict(clf.classify(scene({0: ["stove"], 1: ["desk"], 2: []}))) == {0: "kitchen", 1: "office", 2: "hallway"}
    assert len(fake.asked) == 2


def test_llm_reply_is_parsed_not_evaluated():
    text = "Sure! Here you go:\n**Room 2**: Living room\nroom 1 - __import__('os')\nRoom 9: attic\nRoom 2: garage"
    assert parse_reply(text, 3) == {2: "Living room", 1: "__import__('os')"}
    fake = FakeLLM([text])
    labels = llm_classifier(fake).classify(scene({0: ["x"], 1: ["y"], 2: ["z"]}))
    assert labels == {0: "import os", 1: "living room", 2: "room"}


def test_llm_grammar_shape():
    g = reply_grammar(2)
    assert g.splitlines()[0] == "root ::= line1 line2"
    assert 'line2 ::= "Room 2: " name "\\n"' in g
    assert "word ::= [A-Za-z] [A-Za-z']*" in g, "capitals allowed, or 'Kitchen' comes out as 'itchen'"
    assert llm_classifier(FakeLLM([]), use_grammar=False).use_grammar is False


# ---------------------------------------------------------------------------- oracle
def test_ground_truth_classifier_takes_the_majority_type():
    gt = GroundTruth(room_types={10: "living_room", 11: "bathroom"},
                     room_polygons={10: [(0, 0), (4, 0), (4, 4), (0, 4)], 11: [(4, 0), (8, 0), (8, 4), (4, 4)]},
                     object_room={}, object_container={}, object_category={}, target_instances=[],
                     shortest_path_length=0.0)
    ctx = StageContext(root_config=OmegaConf.create({}), run_dir=Path("."), hooks=None,
                       stage=lambda n: None, ground_truth=lambda: gt)
    clf = GroundTruthRoomClassifier(OmegaConf.structured(GroundTruthClassifierConfig()), ctx)
    sg = scene({0: [], 1: [], 2: [], 3: []}, centres={0: (2, 2), 1: (6, 2), 2: (3, 1), 3: (20, 20)})
    assert dict(clf.classify(sg)) == {0: "living room-1", 1: "bathroom", 2: "living room-2", 3: "room"}
    with pytest.raises(ValueError, match="ground truth"):
        GroundTruthRoomClassifier(OmegaConf.structured(GroundTruthClassifierConfig()),
                                  StageContext(OmegaConf.create({}), Path("."), None, lambda n: None))

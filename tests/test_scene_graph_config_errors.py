"""Bad config values and task files of the simulator and scene-graph stages are UserErrors:
the CLI prints them as one ``momallm: error: ...`` line naming the key, not a traceback."""

from __future__ import annotations

import subprocess
import sys

import pytest
from omegaconf import OmegaConf

from momallm_pipeline.errors import UserError
from momallm_pipeline_plugins.graph_builder.voronoi import VoronoiConfig, VoronoiGraphBuilder
from momallm_pipeline_plugins.room_classifier.embedding import EmbeddingClassifierConfig, EmbeddingRoomClassifier
from momallm_pipeline_plugins.room_classifier.llm import LLMClassifierConfig, LLMRoomClassifier
from momallm_pipeline_plugins.room_segmenter.door_density import DoorDensityConfig, DoorDensitySegmenter
from momallm_pipeline_plugins.simulator.episodes import task_episodes
from momallm_pipeline_plugins.simulator.scene_sets import resolve_scene


def _cfg(schema, **values):
    return OmegaConf.merge(OmegaConf.structured(schema), values)


@pytest.mark.parametrize(("factory", "schema", "values", "key"), [
    (VoronoiGraphBuilder, VoronoiConfig, {"skeleton": "voronoi"}, "graph_builder.skeleton"),
    (VoronoiGraphBuilder, VoronoiConfig, {"node_spacing": 0.0}, "graph_builder.node_spacing"),
    (DoorDensitySegmenter, DoorDensityConfig, {"object_assignment": "closest"}, "room_segmenter.object_assignment"),
    (DoorDensitySegmenter, DoorDensityConfig, {"door_sigma": -0.1}, "room_segmenter.door_sigma"),
    (EmbeddingRoomClassifier, EmbeddingClassifierConfig, {"temperature": 0.0}, "room_classifier.temperature"),
    (LLMRoomClassifier, LLMClassifierConfig, {"max_objects": 0}, "room_classifier.max_objects"),
])
def test_stage_config_errors_name_the_key(factory, schema, values, key):
    with pytest.raises(UserError, match=rf"^{key}: "):
        factory(_cfg(schema, **values), None)


def test_task_errors_are_user_errors(tmp_path):
    with pytest.raises(UserError, match=r"^task\.scene_set: unknown scene set 'bogus'"):
        resolve_scene("bogus", "apartment_1")
    missing = tmp_path / "nope.jsonl"
    with pytest.raises(UserError, match=r"^task\.episodes_file '.*nope\.jsonl': .*No such file"):
        task_episodes(None, OmegaConf.create({"episodes_file": str(missing)}), 0)
    bad = tmp_path / "bad.jsonl"
    bad.write_text('{"episode_id": "a"}\n')
    with pytest.raises(UserError, match=r"^task\.episodes_file '.*bad\.jsonl': .*bad\.jsonl:1: bad episode record"):
        task_episodes(None, OmegaConf.create({"episodes_file": str(bad)}), 0)


def test_cli_prints_one_line_for_a_bad_simulator_value(tmp_path):
    proc = subprocess.run(
        [sys.executable, "-c", "from momallm_pipeline.cli import main; main()",
         "simulator.width=4", f"hydra.run.dir={tmp_path}"],
        capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert proc.returncode == 2, proc.stderr
    assert "Traceback" not in proc.stderr
    assert proc.stderr.strip().splitlines()[-1] == "momallm: error: simulator.width: expected 8..4096 pixels, got 4"

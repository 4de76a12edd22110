"""End to end: an episode recorded with llm.cache.mode=record is reproduced exactly, with an
identical episodes.jsonl, by replay_strict (no model needed) and by llm=replay.

The whole pipeline runs (pybullet apartment, mapper, scene graph, planner=moma_llm with the
embedded Gemma model, skills) on a tiny budget: one episode of three decisions.
"""

from __future__ import annotations

import json

import pytest
from hydra import compose, initialize_config_module

from momallm_pipeline.config import store_schemas
from momallm_pipeline.plugins import get_host
from momallm_pipeline.runner import run


@pytest.fixture(scope="module")
def host():
    h = get_host()
    store_schemas(h)
    return h


def run_once(host, run_dir, *overrides):
    base = ["planner=moma_llm", "task.episodes_per_scene=1", "task.max_high_level_steps=3",
            "output.episode_figures=false", "output.progress=off"]
    with initialize_config_module("momallm_pipeline_conf", version_base="1.3"):
        cfg = compose("config", overrides=base + list(overrides))
    run(cfg, run_dir, host)
    return (run_dir / "episodes.jsonl").read_text()


def test_record_then_replay_strict_reproduces_episodes_jsonl(host, tmp_path):
    cassette = tmp_path / "cassette.jsonl"
    recorded = run_once(host, tmp_path / "record", "llm.cache.mode=record", f"llm.cache.path={cassette}")
    record = json.loads(recorded)
    assert record["llm_calls"] >= 1 and record["high_level_steps"] >= 1
    assert len(cassette.read_text().splitlines()) >= record["llm_calls"]  # planner calls, maybe room labels too

    replayed = run_once(host, tmp_path / "replay", "llm.cache.mode=replay_strict", f"llm.cache.path={cassette}")
    assert replayed == recorded

    via_replay = json.loads(run_once(host, tmp_path / "replay_backend", "llm=replay", f"llm.cache.path={cassette}"))
    assert via_replay.pop("stages")["llm"] == "replay"
    record.pop("stages")
    assert via_replay == record
    transcript = (tmp_path / "replay" / f"transcript_{record['episode_id']}.md").read_text()
    assert "from the cache" in transcript

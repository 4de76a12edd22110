"""End to end: `momallm planner=greedy` / `planner=random` through the real runner and every
built-in stage, on a small procedural apartment (2 episodes each, short budgets)."""

from __future__ import annotations

import json

import pytest
from hydra import compose, initialize_config_module

from momallm_pipeline.cli import _load_host
from momallm_pipeline.data import ACTION_NAMES
from momallm_pipeline.outputs import EPISODES_FILE, SUMMARY_FILE, read_records
from momallm_pipeline.runner import run

RECORD_KEYS = {"episode_id", "scene", "target", "seed", "success", "spl", "low_level_steps", "high_level_steps",
               "distance_traveled", "object_interactions", "infeasible_actions", "shortest_path_length",
               "termination", "actions", "trajectory", "diagnostics"}
LOOK_AROUND_STEPS = 36


@pytest.mark.parametrize("planner", ["greedy", "random"])
def test_baseline_runs_two_episodes_and_writes_valid_records(planner, tmp_path):
    host = _load_host()
    with initialize_config_module(config_module="momallm_pipeline_conf", version_base="1.3"):
        cfg = compose("config", overrides=[f"planner={planner}", "task.episodes_per_scene=2",
                                           "task.max_high_level_steps=6", "output.progress=off"])
    summary = run(cfg, tmp_path, host)
    records = read_records(tmp_path / EPISODES_FILE)
    assert len(records) == 2 and summary["episodes"] == 2
    on_disk = json.loads((tmp_path / SUMMARY_FILE).read_text())
    for key in ("success_rate", "spl", "auc_e", "object_interactions", "distance_traveled", "episodes"):
        assert key in on_disk
    for r in records:
        assert RECORD_KEYS <= set(r), RECORD_KEYS - set(r)
        assert r["stages"]["planner"] == planner and r["stages"]["skills"] == "default"
        assert r["high_level_steps"] == len(r["actions"]) <= 6
        assert r["low_level_steps"] == LOOK_AROUND_STEPS + sum(a["low_level_steps"] for a in r["actions"])
        for a in r["actions"]:
            assert a["result"] in ("success", "failure", "invalid_argument")
            assert a["call"].split("(")[0] in ACTION_NAMES and a["reason"] is not None
        assert len(r["trajectory"]) >= 1
        if r["distance_traveled"] > 0:
            assert len(r["trajectory"]) >= 2
        attempts = [a for a in r["actions"] if a["call"].startswith(("go_to_and_open", "close"))
                    and (a["result"] == "success" or a["reason"].startswith(("could not open", "could not close")))]
        assert r["object_interactions"] == len(attempts)  # every open/close tried once in reach
        if r["success"]:
            assert r["termination"] in ("target_seen", "done") and r["spl"] > 0
        assert (tmp_path / f"episode_{r['episode_id']}.png").stat().st_size > 10_000

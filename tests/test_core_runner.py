"""The runner on the test-only line world: records, resume after a crash, interruption."""

from __future__ import annotations

import json

import pytest
from hydra import compose, initialize_config_module
from hydra.errors import ConfigCompositionException

from fakeworld import LineWorldPlugin, overrides, write_conf
from momallm_pipeline.config import store_schemas
from momallm_pipeline.errors import UserError
from momallm_pipeline.outputs import EPISODES_FILE, SUMMARY_FILE, read_records
from momallm_pipeline.plugins import LoadedPlugin, PluginHost
from momallm_pipeline.runner import run


@pytest.fixture
def host():
    h = PluginHost()
    h.register(LineWorldPlugin(), LoadedPlugin("test_line", "tests", "0", "fakeworld"))
    h.check()
    store_schemas(h)
    return h


@pytest.fixture
def conf_root(tmp_path):
    return write_conf(tmp_path / "conf")


def make_cfg(conf_root, *extra):
    with initialize_config_module(config_module="momallm_pipeline_conf", version_base="1.3"):
        return compose("config", overrides=overrides(conf_root, *extra))


def test_run_writes_records_and_summary(host, conf_root, tmp_path):
    cfg = make_cfg(conf_root, "simulator.episodes=2", "simulator.rooms=3")
    summary = run(cfg, tmp_path / "run", host)
    records = read_records(tmp_path / "run" / EPISODES_FILE)
    assert [r["episode_id"] for r in records] == ["line-0", "line-1"]
    first = records[0]
    # Two walks of one room each reach the last room; the look-around costs 36 steps.
    assert first["success"] is True and first["termination"] == "target_seen"
    assert first["high_level_steps"] == 2
    assert first["low_level_steps"] == 36 + 2 * 40
    assert first["distance_traveled"] == pytest.approx(8.0)
    assert first["spl"] == pytest.approx(1.0)  # shortest path is also 8 m
    assert first["actions"][0] == {"call": "explore(hall-1)", "result": "success", "reason": "",
                                   "low_level_steps": 40}
    assert first["walk_planner"] is True  # planner's episode_extra is merged
    assert first["trajectory"][0] == [0.0, 0.0] and first["trajectory"][-1] == [8.0, 0.0]
    assert summary["success_rate"] == 100.0 and summary["episodes"] == 2
    on_disk = json.loads((tmp_path / "run" / SUMMARY_FILE).read_text())
    assert on_disk["success_rate"] == 100.0 and on_disk["interrupted"] is False
    plugins = json.loads((tmp_path / "run" / "plugins.json").read_text())
    assert plugins["stages"]["planner"] == {"impl": "test_line", "plugin": "test_line",
                                            "distribution": "tests", "version": "0"}
    assert (tmp_path / "run" / "efficiency_curve.png").stat().st_size > 1000
    graph = json.loads((tmp_path / "run" / "scene_graph_line-0.json").read_text())
    assert {n["type"] for n in graph["nodes"]} >= {"room", "object", "robot"}


def test_high_level_cap_ends_episode_as_failure(host, conf_root, tmp_path):
    cfg = make_cfg(conf_root, "simulator.episodes=1", "simulator.rooms=6", "task.max_high_level_steps=2")
    run(cfg, tmp_path / "run", host)
    (record,) = read_records(tmp_path / "run" / EPISODES_FILE)
    assert record["success"] is False and record["termination"] == "high_level_budget"
    assert record["high_level_steps"] == 2 and record["spl"] == 0.0


def test_resume_skips_finished_episodes_after_a_crash(host, conf_root, tmp_path):
    run_dir = tmp_path / "run"
    cfg = make_cfg(conf_root, "simulator.episodes=5", "simulator.crash_at_episode=2")
    with pytest.raises(RuntimeError, match="simulated crash"):
        run(cfg, run_dir, host)
    assert [r["episode_id"] for r in read_records(run_dir / EPISODES_FILE)] == ["line-0", "line-1"]
    assert json.loads((run_dir / SUMMARY_FILE).read_text())["episodes"] == 2

    # A torn half-record from a kill mid-write must not break the resume.
    with open(run_dir / EPISODES_FILE, "a") as fh:
        fh.write('{"episode_id": "line-2", "succ')
    cfg = make_cfg(conf_root, "simulator.episodes=5")
    from momallm_pipeline.runner import StageSet

    seen = {}
    original = StageSet.__getitem__

    def spy(self, group):
        stage = original(self, group)
        if group == "simulator":
            seen["sim"] = stage
        return stage

    StageSet.__getitem__ = spy
    try:
        summary = run(cfg, run_dir, host)
    finally:
        StageSet.__getitem__ = original
    assert seen["sim"].resets == ["line-2", "line-3", "line-4"]  # finished ones were skipped
    ids = [r["episode_id"] for r in read_records(run_dir / EPISODES_FILE)]
    assert ids == [f"line-{k}" for k in range(5)]
    assert summary["episodes"] == 5


def test_sigterm_keeps_finished_episodes(host, conf_root, tmp_path):
    run_dir = tmp_path / "run"
    cfg = make_cfg(conf_root, "simulator.episodes=4", "simulator.interrupt_at_episode=1")
    with pytest.raises(KeyboardInterrupt):
        run(cfg, run_dir, host)
    assert [r["episode_id"] for r in read_records(run_dir / EPISODES_FILE)] == ["line-0"]
    summary = json.loads((run_dir / SUMMARY_FILE).read_text())
    assert summary["interrupted"] is True and summary["episodes"] == 1


def test_unknown_config_key_is_refused(host, conf_root, tmp_path):
    with pytest.raises(ConfigCompositionException, match="planner.bogus"):
        make_cfg(conf_root, "planner.bogus=1")
    with pytest.raises(ConfigCompositionException, match="rooms"):
        make_cfg(conf_root, "simulator.rooms=many")  # wrong type
    with pytest.raises(ConfigCompositionException, match="not_a_key"):
        make_cfg(conf_root, "not_a_key=3")
    # `+key=` opens struct mode in Hydra; the runner still refuses keys no schema declares.
    with pytest.raises(UserError, match=r"config simulator has unknown key\(s\) bogus; LineWorldConfig declares"):
        run(make_cfg(conf_root, "+simulator.bogus=1"), tmp_path / "a", host)
    with pytest.raises(UserError, match=r"config root has unknown key\(s\) not_a_key"):
        run(make_cfg(conf_root, "+not_a_key=3"), tmp_path / "b", host)
    assert not (tmp_path / "a" / "episodes.jsonl").exists()


def test_same_seed_same_episodes(host, conf_root, tmp_path):
    a = run(make_cfg(conf_root, "simulator.episodes=2", "seed=7"), tmp_path / "a", host)
    b = run(make_cfg(conf_root, "simulator.episodes=2", "seed=7"), tmp_path / "b", host)
    ra = read_records(tmp_path / "a" / EPISODES_FILE)
    rb = read_records(tmp_path / "b" / EPISODES_FILE)
    assert [r["seed"] for r in ra] == [r["seed"] for r in rb]
    c = read_records_for_seed(host, conf_root, tmp_path, 8)
    assert [r["seed"] for r in c] != [r["seed"] for r in ra]
    assert a["success_rate"] == b["success_rate"]


def read_records_for_seed(host, conf_root, tmp_path, seed):
    run(make_cfg(conf_root, "simulator.episodes=2", f"seed={seed}"), tmp_path / f"s{seed}", host)
    return read_records(tmp_path / f"s{seed}" / EPISODES_FILE)


def test_per_step_scene_graphs_are_optional(host, conf_root, tmp_path):
    run(make_cfg(conf_root, "simulator.episodes=1", "output.step_scene_graphs=true"), tmp_path / "run", host)
    steps = sorted(p.name for p in (tmp_path / "run" / "scene_graphs").iterdir())
    assert steps == ["line-0_000.json", "line-0_001.json"]
    run(make_cfg(conf_root, "simulator.episodes=1"), tmp_path / "quiet", host)
    assert not (tmp_path / "quiet" / "scene_graphs").exists()


def test_progress_is_live_only_on_a_terminal(capsys):
    from types import SimpleNamespace

    from momallm_pipeline.progress import RunProgress

    assert RunProgress.from_config("auto").live is False  # pytest captures: not a terminal
    assert RunProgress.from_config("off").live is False
    with pytest.raises(ValueError, match="output.progress must be auto, on or off"):
        RunProgress.from_config("loud")
    with RunProgress.from_config("on") as progress:
        progress.start(total=2, done=0)
        progress.step("e0", 1, "explore(hall-1)")
        progress.episode_done(SimpleNamespace(episode_id="e0", success=True, termination="target_seen",
                                              high_level_steps=1, low_level_steps=40, distance_traveled=4.0))
    err = capsys.readouterr()
    assert "episode e0 (1/2): success" in err.out + err.err


def test_resume_refuses_a_run_dir_of_another_task(host, conf_root, tmp_path):
    run_dir = tmp_path / "run"
    run(make_cfg(conf_root, "simulator.episodes=3"), run_dir, host)
    with pytest.raises(UserError, match=r"holds 2 episode\(s\) this task does not plan \(e.g. 'line-1'\)"):
        run(make_cfg(conf_root, "simulator.episodes=1"), run_dir, host)
    assert len(read_records(run_dir / EPISODES_FILE)) == 3  # nothing lost


def test_malformed_record_in_the_middle_is_a_clear_error(tmp_path):
    from momallm_pipeline.outputs import EpisodeLog

    (tmp_path / EPISODES_FILE).write_text('{"episode_id": "a"}\nnot json\n{"episode_id": "b"}\n')
    with pytest.raises(UserError, match=r"episodes.jsonl:2: malformed episode record"):
        EpisodeLog(tmp_path)

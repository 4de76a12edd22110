"""momallm-report and the sweep callback on synthetic run and multirun dirs."""

from __future__ import annotations

import csv
import json
import logging
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
from omegaconf import OmegaConf

from momallm_pipeline import report
from momallm_pipeline.callbacks import ReportCallback


def ep(eid, success, steps, shortest=4.0, traveled=8.0, interactions=1, infeasible=0):
    return {"episode_id": eid, "scene": "apt", "target": "mug", "seed": 0, "success": success,
            "spl": 0.0, "low_level_steps": steps, "high_level_steps": 2, "distance_traveled": traveled,
            "object_interactions": interactions, "infeasible_actions": infeasible,
            "shortest_path_length": shortest if success else None, "termination": "done",
            "actions": [], "trajectory": [[0.0, 0.0]], "diagnostics": {}}


def write_job(job_dir: Path, records, overrides=None, tail: str = "") -> Path:
    job_dir.mkdir(parents=True)
    text = "".join(json.dumps(r) + "\n" for r in records) + tail
    (job_dir / "episodes.jsonl").write_text(text)
    if overrides is not None:
        (job_dir / ".hydra").mkdir()
        (job_dir / ".hydra" / "overrides.yaml").write_text("".join(f"- {o}\n" for o in overrides))
    return job_dir


# Four jobs of `momallm -m planner=greedy,random seed=0,1 task.episodes_per_scene=2`.
# greedy: seed 0 -> 2 successes (1000, 3000 steps); seed 1 -> 1 success (2000) + 1 failure.
# random: seed 0 -> 2 failures; seed 1 -> 1 success at 4000 + 1 failure.
JOBS = {
    ("greedy", 0): [ep("a", True, 1000), ep("b", True, 3000, traveled=16.0)],
    ("greedy", 1): [ep("a", True, 2000), ep("b", False, 9000)],
    ("random", 0): [ep("a", False, 7000, interactions=5), ep("b", False, 6000, interactions=3)],
    ("random", 1): [ep("a", True, 4000, traveled=4.0), ep("b", False, 8000)],
}


@pytest.fixture
def sweep(tmp_path):
    root = tmp_path / "multirun"
    for n, ((planner, seed), recs) in enumerate(JOBS.items()):
        write_job(root / str(n), recs, [f"planner={planner}", f"seed={seed}", "task.episodes_per_scene=2"])
    (root / "multirun.yaml").write_text("hydra: {}\n")
    return root


def read_csv(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def test_sweep_variants_are_the_differing_overrides(sweep, capsys):
    assert report.main([str(sweep)]) == 0
    rows = read_csv(sweep / "results.csv")
    assert [r["variant"] for r in rows] == ["planner=greedy, seed=0", "planner=greedy, seed=1",
                                            "planner=random, seed=0", "planner=random, seed=1"]
    assert list(rows[0]) == ["variant", "SR", "SPL", "AUC-E", "Interactions", "Distance", "Infeasible",
                             "N", "planner", "seed", "jobs"]
    g0 = rows[0]
    assert float(g0["SR"]) == 100.0 and int(g0["N"]) == 2
    assert float(g0["SPL"]) == pytest.approx(100 * (0.5 + 0.25) / 2)
    assert float(g0["AUC-E"]) == pytest.approx(100 * (4000 + 2000) / (2 * 5000))
    assert float(g0["Distance"]) == pytest.approx(12.0)
    assert (g0["planner"], g0["seed"]) == ("greedy", "0")
    assert float(rows[2]["SR"]) == 0.0 and float(rows[2]["Interactions"]) == pytest.approx(4.0)
    md = (sweep / "results.md").read_text()
    assert "| Model/variant | SR | SPL | AUC-E | Interactions | Distance | Infeasible | N |" in md
    assert "| planner=greedy, seed=0 | 100.0 | 37.5 | 60.0 | 1.0 | 12.0 | 0.00 | 2 |" in md
    assert "Variants differ by: `planner`, `seed`" in md
    assert "planner=greedy, seed=0: SR 100.0" in capsys.readouterr().out


def test_ignore_seed_pools_jobs(sweep, tmp_path):
    out = tmp_path / "report"
    assert report.main([str(sweep), "--ignore", "seed", "--out", str(out), "--budget", "4000"]) == 0
    rows = read_csv(out / "results.csv")
    assert [r["variant"] for r in rows] == ["planner=greedy", "planner=random"]
    greedy, rand = rows
    assert int(greedy["N"]) == 4 and float(greedy["SR"]) == pytest.approx(75.0)
    # Budget 4000: greedy successes at 1000, 3000, 2000 -> (3000 + 1000 + 2000) / (4 * 4000).
    assert float(greedy["AUC-E"]) == pytest.approx(37.5)
    # random's only success takes exactly 4000 steps: it counts at b = 4000 but adds no area.
    assert float(rand["SR"]) == pytest.approx(25.0) and float(rand["AUC-E"]) == 0.0
    assert greedy["jobs"] == f"{sweep / '0'}; {sweep / '1'}"
    assert not (sweep / "results.md").exists()


def test_png_is_written(sweep):
    report.main([str(sweep)])
    png = sweep / "efficiency_curve.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    import matplotlib.image

    img = matplotlib.image.imread(png)
    assert img.shape[0] > 300 and img.shape[1] > 600
    assert img[..., :3].std() > 0.05  # not a blank canvas


def test_plot_records_for_a_single_run(tmp_path):
    report.plot_records([ep("a", True, 100), ep("b", False, 900)], tmp_path / "curve.png", budget=1000)
    assert (tmp_path / "curve.png").read_bytes()[:4] == b"\x89PNG"


def test_truncated_last_line_is_skipped_with_a_warning(tmp_path, capsys):
    run = write_job(tmp_path / "run", [ep("a", True, 1000), ep("b", False, 5000)],
                    tail='{"episode_id": "c", "success": tr')
    assert report.main([str(run)]) == 0
    err = capsys.readouterr().err
    assert f"warning: {run / 'episodes.jsonl'}:3: truncated last line skipped" in err
    (row,) = read_csv(run / "results.csv")
    assert int(row["N"]) == 2 and float(row["SR"]) == 50.0
    assert row["variant"] == "run"  # one plain run: named after its dir


def test_malformed_lines_name_file_and_line(tmp_path, capsys):
    run = write_job(tmp_path / "bad", [ep("a", True, 10)], tail="{oops\n" + json.dumps(ep("c", True, 5)) + "\n")
    assert report.main([str(run)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"momallm-report: error: {run / 'episodes.jsonl'}:2: not valid JSON")
    assert "\n" not in err

    rec = ep("m", True, 10)
    del rec["distance_traveled"]
    run2 = write_job(tmp_path / "bad2", [ep("a", True, 10), rec])
    with pytest.raises(report.ReportError, match=r"bad2/episodes.jsonl:2: malformed episode record: "
                                                 r"missing key 'distance_traveled'"):
        report.build_report([run2])


def test_dirs_without_episodes_fail_clearly(tmp_path):
    (tmp_path / "empty").mkdir()
    with pytest.raises(report.ReportError, match=r"empty: no episodes.jsonl in it or in its job subdirs"):
        report.build_report([tmp_path / "empty"])
    write_job(tmp_path / "blank", [])
    with pytest.raises(report.ReportError, match="blank: no finished episodes"):
        report.build_report([tmp_path / "blank"])
    with pytest.raises(report.ReportError, match="not a directory"):
        report.build_report([tmp_path / "missing"])


def test_several_plain_runs_are_separate_variants_and_failed_jobs_skipped(tmp_path):
    a = write_job(tmp_path / "runA", [ep("a", True, 100)])
    b = write_job(tmp_path / "runB", [ep("a", False, 100)])
    sweep = tmp_path / "sweep"
    write_job(sweep / "0", [ep("a", True, 100)], ["planner=greedy"])
    (sweep / "1" / ".hydra").mkdir(parents=True)
    (sweep / "1" / ".hydra" / "overrides.yaml").write_text("- planner=random\n")
    rep = report.build_report([a, b, sweep], out=tmp_path / "out")
    assert [v.label for v in rep.variants] == [
        f"run_dir={a}, planner=(default)", f"run_dir={b}, planner=(default)",
        "run_dir=(default), planner=greedy"]
    assert any("1: job has no episodes.jsonl" in w for w in rep.warnings)


def test_callback_reports_the_sweep(sweep):
    cfg = OmegaConf.create({"hydra": {"sweep": {"dir": str(sweep)}}, "metrics": {"budget": 4000}})
    ReportCallback(ignore=["seed"]).on_multirun_end(config=cfg, config_name="config")
    md = (sweep / "results.md").read_text()
    assert "AUC-E budget: 4000 low-level steps" in md
    assert "| planner=greedy | 75.0 |" in md and (sweep / "efficiency_curve.png").is_file()


def test_callback_logs_instead_of_raising(tmp_path, caplog):
    (tmp_path / "sweep").mkdir()
    cfg = OmegaConf.create({"hydra": {"sweep": {"dir": str(tmp_path / "sweep")}}})
    with caplog.at_level(logging.ERROR, logger="momallm_pipeline.callbacks"):
        ReportCallback().on_multirun_end(config=cfg)
    assert "no sweep report" in caplog.text and "no episodes.jsonl" in caplog.text


def test_callback_in_a_real_hydra_multirun(tmp_path):
    """A real sweep whose dir name holds microseconds: the callback must see the same dir."""
    (tmp_path / "app.py").write_text(textwrap.dedent("""
        import json, hydra
        from hydra.core.hydra_config import HydraConfig
        from pathlib import Path

        @hydra.main(version_base="1.3", config_path=None, config_name="cfg")
        def main(cfg):
            out = Path(HydraConfig.get().runtime.output_dir)
            rec = {"episode_id": "e", "success": cfg.planner == "greedy", "low_level_steps": 100,
                   "shortest_path_length": 1.0, "distance_traveled": 2.0,
                   "object_interactions": 0, "infeasible_actions": 0}
            (out / "episodes.jsonl").write_text(json.dumps(rec) + "\\n")

        from hydra.core.config_store import ConfigStore
        ConfigStore.instance().store(name="cfg", node={
            "planner": "greedy",
            "hydra": {"sweep": {"dir": "multirun/${now:%H-%M-%S-%f}"},
                      "callbacks": {"report": {"_target_": "momallm_pipeline.callbacks.ReportCallback"}}}})
        main()
    """))
    proc = subprocess.run([sys.executable, "app.py", "-m", "planner=greedy,random"], cwd=tmp_path,
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    (sweep_dir,) = (tmp_path / "multirun").iterdir()
    rows = read_csv(sweep_dir / "results.csv")
    assert [(r["variant"], float(r["SR"])) for r in rows] == [("planner=greedy", 100.0), ("planner=random", 0.0)]

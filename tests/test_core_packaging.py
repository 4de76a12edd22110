"""A plain (non-editable) wheel install works from any directory, and a third-party stage
package installed beside it is selected by an override.

The fresh venv gets the wheel and the example package with ``--no-deps``; the already
installed dependencies are made visible through a ``.pth`` line (not the editable install
of this checkout, whose finder lives in a ``.pth`` file that such a line does not run).
"""

from __future__ import annotations

import os
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "momallm-example-planner"


def sh(*args, cwd, env=None, check=True):
    proc = subprocess.run([str(a) for a in args], cwd=cwd, env=env, capture_output=True, text=True, timeout=600)
    if check and proc.returncode != 0:
        raise AssertionError(f"{args} failed ({proc.returncode}):\n{proc.stdout}\n{proc.stderr}")
    return proc


@pytest.fixture(scope="module")
def fresh_venv(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("pkg")
    wheels = tmp / "wheels"
    for project in (ROOT, EXAMPLE):
        sh(sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "--no-build-isolation",
           "-w", wheels, project, cwd=tmp)
    venv = tmp / "venv"
    sh(sys.executable, "-m", "venv", "--without-pip", venv, cwd=tmp)
    purelib = Path(sh(venv / "bin" / "python", "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])",
                      cwd=tmp).stdout.strip())
    (purelib / "zz_deps.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    sh(sys.executable, "-m", "pip", "--python", venv / "bin" / "python", "install", "-q", "--no-deps",
       *sorted(wheels.glob("*.whl")), cwd=tmp)
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    env["PATH"] = f"{venv / 'bin'}:{env['PATH']}"
    return venv, tmp, env


def test_wheel_contains_plugins_and_conf_under_their_package_names(fresh_venv):
    venv, tmp, env = fresh_venv
    out = sh(venv / "bin" / "python", "-c",
             "import momallm_pipeline_plugins, momallm_pipeline_conf, momallm_pipeline;"
             "print(momallm_pipeline_plugins.__file__); print(momallm_pipeline_conf.__file__)",
             cwd=tmp, env=env).stdout
    assert str(ROOT) not in out and "site-packages" in out


def test_cli_help_cfg_and_plugins_after_plain_install(fresh_venv):
    venv, tmp, env = fresh_venv
    help_text = sh(venv / "bin" / "momallm", "--help", cwd=tmp, env=env).stdout
    assert "== Configuration groups ==" in help_text
    planner_line = next(line for line in help_text.splitlines() if line.startswith("planner: "))
    assert {"greedy", "moma_llm", "random", "explore_first"} <= set(planner_line[9:].split(", "))
    assert "_schema" not in help_text
    job = sh(venv / "bin" / "momallm", "--cfg", "job", cwd=tmp, env=env).stdout
    assert "impl: voxel_bev" in job and "seed: 0" in job
    listing = sh(venv / "bin" / "momallm-plugins", cwd=tmp, env=env).stdout
    assert "momallm-pipeline" in listing and "greedy" in listing


def test_example_package_planner_is_selected_by_override(fresh_venv):
    venv, tmp, env = fresh_venv
    job = sh(venv / "bin" / "momallm", "planner=explore_first", "planner.prefer_leading_out=false",
             "--cfg", "job", cwd=tmp, env=env).stdout
    assert "impl: explore_first" in job and "prefer_leading_out: false" in job
    listing = sh(venv / "bin" / "momallm-plugins", cwd=tmp, env=env).stdout
    assert "explore_first" in listing and "momallm-example-planner" in listing
    wrong = sh(venv / "bin" / "momallm", "planner=explore_first", "planner.bogus=1", "--cfg", "job",
               cwd=tmp, env=env, check=False)
    assert wrong.returncode != 0 and "bogus" in wrong.stderr
    # Blocking the plugin removes both its stage and its config files.
    blocked = sh(venv / "bin" / "momallm", "planner=explore_first", "--cfg", "job", cwd=tmp,
                 env={**env, "MOMALLM_BLOCK_PLUGINS": "explore_first"}, check=False)
    assert blocked.returncode != 0 and "explore_first" in blocked.stderr


def test_example_planner_runs_an_episode_from_the_plain_install(fresh_venv):
    import json

    venv, tmp, env = fresh_venv
    run_dir = tmp / "explore_first_run"
    sh(venv / "bin" / "momallm", "planner=explore_first", "task.max_episodes=1", "task.max_high_level_steps=4",
       "output.episode_figures=false", f"hydra.run.dir={run_dir}", cwd=tmp, env=env)
    (record,) = [json.loads(line) for line in (run_dir / "episodes.jsonl").read_text().splitlines()]
    assert record["stages"]["planner"] == "explore_first"
    assert 1 <= record["high_level_steps"] <= 4 and record["low_level_steps"] > 0
    plugins = json.loads((run_dir / "plugins.json").read_text())
    assert plugins["stages"]["planner"]["distribution"] == "momallm-example-planner"

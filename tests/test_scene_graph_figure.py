"""The scene-graph figure and its per-step observer."""

from __future__ import annotations

from pathlib import Path

import matplotlib.image as mpimg
from omegaconf import OmegaConf
from scene_synth import apartment

from momallm_pipeline.data import Action, EpisodeSpec, Pose2D, SkillResult, StepRecord
from momallm_pipeline_plugins.graph_builder.voronoi import build_voronoi_graph
from momallm_pipeline_plugins.room_segmenter.door_density import DoorDensityConfig, DoorDensitySegmenter
from momallm_pipeline_plugins.viz import scene_graph_figure as fig


def small_scene():
    apt = apartment({0: (4, 4, 54, 64), 1: (56, 4, 110, 64)}, (114, 68))
    apt.add_door(0, 1, 34)
    apt.add_door(0, 1, 10, is_open=False)
    apt.add_object(1, (20, 20), (30, 30), room=0, category="sofa")
    apt.occupancy[80:90, 30:40] = 0  # an unexplored patch: a within-room frontier
    ms = apt.map_state()
    return DoorDensitySegmenter(OmegaConf.structured(DoorDensityConfig())).segment(ms, build_voronoi_graph(ms))


def test_draw_scene_graph_writes_a_png(tmp_path):
    out = fig.draw_scene_graph(small_scene(), tmp_path / "sub" / "sg.png", title="two rooms")
    image = mpimg.imread(out)
    assert image.ndim == 3 and image.shape[0] > 300 and image.shape[1] > 300
    assert image[..., :3].std() > 0.05, "something is drawn"


def record(step: int) -> StepRecord:
    return StepRecord(step=step, action=Action("explore", room="room-0"), result=SkillResult("success"),
                      low_level_steps_total=10, distance_total=1.0, robot_pose=Pose2D(0, 0))


def test_step_figures_only_when_asked(tmp_path):
    sg = small_scene()
    episode = EpisodeSpec("e1", "s", "mug", 0, Pose2D(0, 0))
    off, on = tmp_path / "off", tmp_path / "on"
    fig.momallm_run_start(config=OmegaConf.create({"output": {"step_figures": False}}), run_dir=off)
    fig.momallm_step_end(episode=episode, record=record(0), scene_graph=sg, run_dir=off)
    assert not (off / "step_figures").exists()
    fig.momallm_run_start(config=OmegaConf.create({"output": {"step_figures": True}}), run_dir=on)
    fig.momallm_step_end(episode=episode, record=record(3), scene_graph=sg, run_dir=on)
    assert [p.name for p in (on / "step_figures").iterdir()] == ["e1_003.png"]


def test_plugin_is_registered_under_its_entry_point():
    from momallm_pipeline.plugins import get_host

    host = get_host()
    assert "viz.scene_graph_figure" in host.loaded
    assert Path(fig.__file__).name == "scene_graph_figure.py"

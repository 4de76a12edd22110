"""``simulator=pybullet``: interactive apartments rendered headless with pybullet.

This module only declares the config schema and the stage entry; pybullet itself is
imported by :mod:`.bullet_backend` when the simulator is built, so listing plugins stays
cheap. See :mod:`.camera` for the exact camera convention.
"""

from __future__ import annotations

from dataclasses import dataclass

from momallm_pipeline.config import StageConfig
from momallm_pipeline.hookspecs import StageImpl, hookimpl


@dataclass
class PybulletConfig(StageConfig):
    """Camera, robot, interaction and ground-truth settings. Metres, degrees."""

    impl: str = "pybullet"
    renderer: str = "tiny"  # tiny | egl | auto (auto: EGL only on a hardware GL driver)
    width: int = 128  # image width, pixels
    height: int = 128  # image height, pixels
    vfov_deg: float = 120.0  # vertical field of view
    near: float = 0.05  # near render plane and smallest valid depth, m
    depth_far: float = 5.0  # depth beyond this is invalid (0), m
    render_far: float = 30.0  # far render plane (RGB shows geometry up to here), m
    camera_height: float = 1.1  # optical centre above the floor, m
    camera_pitch_deg: float = -10.0  # negative looks down
    segment_beyond_far: bool = False  # keep segmentation where depth is invalid
    robot_radius: float = 0.25  # base radius, m
    robot_height: float = 1.3  # base collision height, m
    reach_distance: float = 1.8  # max base-centre to door-leaf / front distance to open or close, m
    facing_tolerance_deg: float = 60.0  # max heading error towards what is opened or closed
    door_open_angle_deg: float = 90.0  # open limit of doors (room doors and cabinet doors)
    drawer_extension: float = 0.9  # open drawers slide out this share of their inner depth
    layout_seed: int = 0  # seed of the layout generator (fixed so episode seeds keep the scene)
    occupancy_cell: float = 0.075  # ground-truth BEV cell size, m
    occupancy_zmin: float = 0.05  # ground-truth occupancy height band above the floor: lower end, m
    occupancy_zmax: float = 1.0  # upper end, m (mapper=voxel_bev's band; must stay below the 2.05 m lintels)
    approach_radius: float = 1.0  # a target counts as reached within this distance, m
    max_start_draws: int = 400  # start-pose draws per wanted episode before giving up


def _factory(config, context):
    from .bullet_backend import PybulletSimulator

    return PybulletSimulator(config, context)


@hookimpl
def momallm_simulators():
    return [StageImpl(name="pybullet", factory=_factory, schema=PybulletConfig,
                      description="headless pybullet apartments: doors, cabinets, drawers; RGB-D + segmentation")]

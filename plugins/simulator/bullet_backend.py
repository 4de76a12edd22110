"""The pybullet simulator backend (``simulator=pybullet``): the SimulatorBackend protocol.

One DIRECT pybullet client per simulator. The world of the last scene is kept: when the
next episode is in the same scene, ``reset`` closes everything and moves the robot
instead of rebuilding.
"""

from __future__ import annotations

import logging
import math
from dataclasses import fields
from typing import Any, Mapping

import numpy as np

from momallm_pipeline.data import (
    EpisodeSpec,
    GridFrame,
    GroundTruth,
    InstanceInfo,
    Observation,
    Pose2D,
)
from momallm_pipeline.errors import UserError

from . import camera as cam
from . import ground_truth as gt
from .articulation import Reach, access_problem, move_parts, open_targets
from .bullet_world import BulletWorld, Instance, vocabulary
from .episodes import layout_digest, load_layout, scene_key, task_episodes
from .pybullet import PybulletConfig
from .robot import KinematicBase

log = logging.getLogger(__name__)


def _config(config: Any) -> PybulletConfig:
    """A validated PybulletConfig from a DictConfig, mapping or dataclass."""
    if isinstance(config, PybulletConfig):
        cfg = config
    else:
        src = config if config is not None else {}
        names = [f.name for f in fields(PybulletConfig)]
        cfg = PybulletConfig(**{n: src[n] for n in names if n in src})
    checks = [
        ("renderer", cfg.renderer in ("tiny", "egl", "auto"), "tiny, egl or auto"),
        ("width", 8 <= cfg.width <= 4096, "8..4096 pixels"),
        ("height", 8 <= cfg.height <= 4096, "8..4096 pixels"),
        ("vfov_deg", 10 <= cfg.vfov_deg <= 170, "10..170 degrees"),
        ("depth_far", 0 < cfg.near < cfg.depth_far <= cfg.render_far, "near < depth_far <= render_far"),
        ("robot_radius", 0.05 <= cfg.robot_radius <= 1.0, "0.05..1 m"),
        ("reach_distance", cfg.reach_distance > 0, "> 0 m"),
        ("facing_tolerance_deg", 0 < cfg.facing_tolerance_deg <= 180, "0..180 degrees"),
        ("door_open_angle_deg", 10 <= cfg.door_open_angle_deg <= 120, "10..120 degrees"),
        ("drawer_extension", 0 < cfg.drawer_extension <= 1.0, "0..1"),
        ("occupancy_cell", 0.01 <= cfg.occupancy_cell <= 0.5, "0.01..0.5 m"),
        ("occupancy_zmax", 0 <= cfg.occupancy_zmin < cfg.occupancy_zmax, "occupancy_zmin < occupancy_zmax"),
        ("approach_radius", cfg.approach_radius > 0, "> 0 m"),
    ]
    for name, ok, want in checks:
        if not ok:
            raise UserError(f"simulator.{name}: expected {want}, got {getattr(cfg, name)!r}")
    return cfg


class PybulletSimulator:
    """Headless interactive apartment. See :mod:`.camera` for the camera convention."""

    def __init__(self, config: Any = None, context: Any = None) -> None:
        import pybullet as pb

        self.cfg = _config(config)
        self.context = context
        self.pb = pb
        self.camera = cam.CameraSpec(width=int(self.cfg.width), height=int(self.cfg.height),
                                     vfov_deg=float(self.cfg.vfov_deg), near=float(self.cfg.near),
                                     far=float(self.cfg.depth_far), render_far=float(self.cfg.render_far),
                                     mount_height=float(self.cfg.camera_height),
                                     pitch_deg=float(self.cfg.camera_pitch_deg))
        self.camera.validate()
        self.renderer, why = cam.choose_renderer(str(self.cfg.renderer))
        log.info("pybullet renderer: %s (%s)", self.renderer, why)
        self.client = pb.connect(pb.DIRECT)
        if self.renderer == "egl":
            cam.load_egl(self.client)
        self.intrinsics = cam.intrinsics(self.camera, self.renderer)
        self.reach = Reach(distance=float(self.cfg.reach_distance), facing_deg=float(self.cfg.facing_tolerance_deg))
        self.layout_seed = int(self.cfg.layout_seed)
        self._vocabulary = vocabulary()
        self.world: BulletWorld | None = None
        self.robot: KinematicBase | None = None
        self._key: str | None = None
        self._digest = ""
        self._nav: tuple[GridFrame, np.ndarray] | None = None
        self._episode: EpisodeSpec | None = None
        self._gt_static: dict[str, Any] | None = None

    # -- scenes ---------------------------------------------------------------------------
    def load_scene(self, payload: Mapping[str, Any]) -> None:
        """Build the payload's scene, or reuse it (all closed) when it is already built."""
        key = scene_key(payload)
        want = payload.get("layout_digest")
        if key == self._key and self.world is not None:
            self._check_digest(payload, want, self._digest)
            self.world.close_all()
            return
        layout = load_layout(payload)
        digest = layout_digest(layout)
        self._check_digest(payload, want, digest)
        self.pb.resetSimulation(physicsClientId=self.client)
        self.world = BulletWorld(self.client, layout, categories=self._vocabulary,
                                 door_open_angle=math.radians(self.cfg.door_open_angle_deg),
                                 drawer_extension=float(self.cfg.drawer_extension))
        self.robot = KinematicBase(self.client, radius=float(self.cfg.robot_radius), height=float(self.cfg.robot_height))
        self._key, self._digest = key, digest
        self._nav = None

    @staticmethod
    def _check_digest(payload: Mapping[str, Any], want: str | None, have: str) -> None:
        if want and want != have:
            raise UserError(f"scene {payload.get('name')!r}: the layout generated now (digest {have}) differs from "
                             f"the one the episode was sampled on ({want}); sample the episodes again")

    def _need_world(self) -> BulletWorld:
        if self.world is None:
            raise RuntimeError("simulator: no scene loaded; call reset(episode) first")
        return self.world

    def nav_map(self) -> tuple[GridFrame, np.ndarray]:
        """(frame, traversable cells) of the scene with door leaves removed and every
        container closed, obstacles inflated by the robot radius (computed once a scene)."""
        if self._nav is None:
            world = self._need_world()
            saved = world.articulation_state()
            world.close_all()
            frame = gt.default_frame(world.layout, self.cfg.occupancy_cell)
            occ = gt.occupancy_grid(world.layout, world.boxes(skip_doors=True), frame,
                                    self.cfg.occupancy_zmin, self.cfg.occupancy_zmax)
            for iid, values in saved.items():
                world.set_joint(iid, list(values))
            self._nav = (frame, gt.traversable(occ, frame, self.cfg.robot_radius))
        return self._nav

    def path_field(self, pose: Pose2D) -> tuple[np.ndarray, float]:
        frame, trav = self.nav_map()
        return gt.path_cost_field(trav, frame, (pose.x, pose.y))

    def approach_mask(self, inst: Instance) -> np.ndarray:
        """Cells from which ``inst`` counts as reached: within ``approach_radius`` of it and
        inside its room (so nothing is reached through a wall)."""
        frame, _ = self.nav_map()
        region = None
        if inst.kind != "door":
            r = self.world.layout.room(inst.room_id)
            region = (r.xmin, r.ymin, r.xmax, r.ymax)
        return gt.approach_mask(frame, inst.center[:2], self.cfg.approach_radius, region)

    def approach_length(self, field: tuple[np.ndarray, float], inst: Instance) -> float:
        """Shortest path (m) from the field's start to a cell that reaches ``inst``."""
        values, snap = field
        return gt.approach_length(values, self.approach_mask(inst)) + snap

    def visible_categories(self, pose: Pose2D) -> set[str]:
        """Categories with at least one pixel in a frame rendered from ``pose``."""
        instance = self._segment(pose)[0]
        world = self._need_world()
        return {world.instances[int(i)].category for i in np.unique(instance) if i >= 0}

    # -- protocol ----------------------------------------------------------------------
    def episodes(self, task: Any, seed: int) -> list[EpisodeSpec]:
        return task_episodes(self, task, int(seed))

    def reset(self, episode: EpisodeSpec) -> None:
        if not episode.scene_payload:
            raise UserError(f"episode {episode.episode_id}: empty scene_payload; the pybullet simulator needs "
                             "{scene_set, name, split, layout_seed}")
        self.load_scene(episode.scene_payload)
        if not self.set_robot_pose(episode.start, check_collision=True):
            raise UserError(f"episode {episode.episode_id}: start pose {episode.start} collides with the scene "
                             f"{episode.scene}")
        self._episode = episode
        self._gt_static = None

    def _segment(self, pose: Pose2D):
        world = self._need_world()
        c2w = cam.camera_to_world(pose, self.camera)
        raw = cam.render(self.client, self.camera, c2w, self.renderer)
        instance, semantic = world.lookup(raw.body)
        if not self.cfg.segment_beyond_far:
            invalid = raw.depth <= 0.0
            instance[invalid] = -1
            semantic[invalid] = -1
        return instance, semantic, raw, c2w

    def observe(self) -> Observation:
        world = self._need_world()
        pose = self.robot.pose
        instance, semantic, raw, c2w = self._segment(pose)
        infos = {}
        for iid in np.unique(instance):
            if iid < 0:
                continue
            inst = world.instances[int(iid)]
            infos[int(iid)] = InstanceInfo(instance_id=int(iid), category=inst.category, kind=inst.kind,
                                           openable=inst.openable, is_open=inst.is_open if inst.openable else None)
        return Observation(rgb=raw.rgb, depth=raw.depth, instance=instance, semantic=semantic,
                           categories=world.categories, camera_to_world=c2w, intrinsics=self.intrinsics,
                           robot_pose=pose, instances=infos)

    def robot_pose(self) -> Pose2D:
        if self.robot is None:
            raise RuntimeError("simulator: no scene loaded; call reset(episode) first")
        return self.robot.pose

    def set_robot_pose(self, pose: Pose2D, check_collision: bool = True) -> bool:
        world = self._need_world()
        if check_collision and self.robot.colliding(pose, world.boxes(), world.floor_uids):
            return False
        self.robot.place(pose)
        return True

    def blocking_bodies(self, pose: Pose2D) -> list[str]:
        """What the base would collide with at ``pose`` (names), for diagnostics."""
        world = self._need_world()
        uids = self.robot.colliding(pose, world.boxes(), world.floor_uids)
        names = {i.uid: f"{i.category} {i.iid}" for i in world.instances.values()}
        return [names.get(u, "wall" if u in world.wall_uids else f"body {u}") for u in uids]

    def _operable(self, instance_id: int, want_open: bool) -> tuple[Instance | None, str]:
        world = self._need_world()
        inst = world.instances.get(int(instance_id))
        if inst is None:
            return None, f"no instance {instance_id} in this scene"
        name = f"{inst.category} {inst.iid}"
        if not inst.openable:
            return None, f"not openable: {name} has no door or drawer"
        if want_open and inst.is_open:
            return None, f"{name} is already open"
        if not want_open and not inst.is_open:
            return None, f"{name} is already closed"
        problem = access_problem(world, self.robot.pose, inst, self.reach)
        if problem:
            return None, problem
        return inst, name

    def open(self, instance_id: int) -> tuple[bool, str]:
        inst, msg = self._operable(instance_id, want_open=True)
        if inst is None:
            return False, msg
        blockers = []
        for target in open_targets(self.world, inst, self.robot.pose):
            blocker = move_parts(self.world, inst, self.robot, target)
            if blocker is None:
                return True, f"opened {msg}"
            blockers.append(blocker)
        return False, f"blocked: opening {msg} would hit {blockers[0]}"

    def close(self, instance_id: int) -> tuple[bool, str]:
        inst, msg = self._operable(instance_id, want_open=False)
        if inst is None:
            return False, msg
        blocker = move_parts(self.world, inst, self.robot, [0.0] * len(inst.parts))
        if blocker is not None:
            return False, f"blocked: closing {msg} would hit {blocker}"
        return True, f"closed {msg}"

    def true_occupancy(self, frame: GridFrame | None = None) -> tuple[np.ndarray, GridFrame]:
        """The true BEV (0 off the floor, 1 free, 2 occupied) in the current articulation
        state, on ``frame`` (default: the scene's 7.5 cm grid). Returns (grid, frame)."""
        world = self._need_world()
        frame = frame or gt.default_frame(world.layout, self.cfg.occupancy_cell)
        occ = gt.occupancy_grid(world.layout, world.boxes(), frame, self.cfg.occupancy_zmin, self.cfg.occupancy_zmax)
        return occ, frame

    def ground_truth(self) -> GroundTruth:
        world = self._need_world()
        if self._episode is None:
            raise RuntimeError("simulator: ground_truth() needs reset(episode) first")
        if self._gt_static is None:
            self._gt_static = self._static_truth(self._episode)
        occ, frame = self.true_occupancy()
        s = self._gt_static
        return GroundTruth(room_types=dict(s["room_types"]), room_polygons=dict(s["room_polygons"]),
                           object_room=dict(s["object_room"]), object_container=dict(s["object_container"]),
                           object_category=dict(s["object_category"]), target_instances=list(s["targets"]),
                           shortest_path_length=s["shortest"], occupancy=occ, frame=frame,
                           object_position=dict(s["position"]))

    def _static_truth(self, episode: EpisodeSpec) -> dict[str, Any]:
        world = self.world
        lay = world.layout
        object_room, container, category = {}, {}, {}
        for iid, inst in world.instances.items():
            category[iid] = inst.category
            if inst.kind == "door":
                rooms = [r for r in inst.door.rooms if r >= 0]
                if rooms:
                    object_room[iid] = rooms[0]
            else:
                object_room[iid] = inst.room_id
            if inst.container is not None:
                container[iid] = inst.container
        accepted = set(episode.accepted_categories)
        targets = sorted(i for i, inst in world.instances.items() if inst.kind == "object" and inst.category in accepted)
        field = self.path_field(episode.start)
        lengths = [self.approach_length(field, world.instances[i]) for i in targets]
        shortest = min([v for v in lengths if math.isfinite(v)], default=math.inf)
        return {"room_types": {r.room_id: r.room_type for r in lay.rooms},
                "room_polygons": {r.room_id: [tuple(p) for p in r.polygon()] for r in lay.rooms},
                "object_room": object_room, "object_container": container, "object_category": category,
                "targets": targets, "shortest": float(shortest),
                "position": {iid: tuple(float(v) for v in inst.center) for iid, inst in world.instances.items()}}

    def shutdown(self) -> None:
        if self.client is not None and self.pb.isConnected(self.client):
            self.pb.disconnect(self.client)
        self.client = None
        self.world = None

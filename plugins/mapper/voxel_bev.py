"""``mapper=voxel_bev``: posed RGB-D frames with instance labels -> voxels -> a three-state BEV.

Rules (METHOD.md "Mapping"), with the choices this implementation makes:

- **Occupied**: a BEV cell whose voxel column holds a voxel between ``floor_tolerance`` and
  ``band_top`` metres above the floor (the top voxel of that band labels the cell).
- **Free**: not occupied, and its floor was observed: a depth point within
  ``floor_tolerance`` of z = 0, or a camera ray that crossed the column lower than
  ``free_ray_height`` on its way to a hit (nothing taller can stand there), or the robot
  stood on it (``robot_radius``).
- **Unexplored**: neither.
- Dynamic objects: :meth:`forget_instance` deletes the instance's voxels and the floor
  evidence of every column the instance ever occupied, so an opened door leaves the map and
  its old and new places are unexplored until seen again (a door that was just closed
  must not stay "free" where the camera has not looked since).
- Seen instances: more than ``min_pixels`` valid-depth pixels in one frame, or at least
  ``min_pixels_small`` for kinds in ``small_kinds`` (graspable objects). Each keeps the
  closest camera (x, y) it was seen from.
- Each frame touches only the columns its points, rays and the robot fall in; only those
  cells are recomputed. The grid grows by ``grow_margin`` when a frame leaves it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from momallm_pipeline.config import StageConfig
from momallm_pipeline.data import (
    OCCUPIED,
    UNEXPLORED,
    EpisodeSpec,
    MapState,
    Observation,
    Pose2D,
    SeenObject,
)
from momallm_pipeline.hookspecs import StageImpl, hookimpl

from .backproject import backproject, low_ray_samples
from .bev_grid import BevGrid
from .voxel_store import NZ, NO_VOXEL, Z_OFFSET, VoxelStore, pack, pack_columns, unpack_columns


@dataclass
class VoxelBEVConfig(StageConfig):
    """Voxel-to-BEV mapping parameters (metres unless noted)."""

    impl: str = "voxel_bev"
    voxel_size: float = 0.075  # voxel edge and BEV cell size
    floor_tolerance: float = 0.05  # points lower than this are floor
    band_top: float = 1.0  # voxels up to this height make a cell occupied
    max_height: float = 2.5  # points above are not stored
    max_depth: float = 5.0  # depth beyond is ignored (also capped by the camera's far plane)
    free_ray_height: float = 0.15  # a ray crossing a column below this height frees its floor
    min_pixels: int = 50  # an instance is seen with more pixels than this in one frame ...
    min_pixels_small: int = 1  # ... or at least this many, for the kinds below
    small_kinds: list[str] = field(default_factory=lambda: ["object"])
    robot_radius: float = 0.25  # cells under the robot base are free
    initial_extent: float = 16.0  # side of the initial square grid around the start
    grow_margin: float = 4.0  # added beyond a column that falls outside the grid
    frontier_min_size: int = 5  # cells; smaller frontier clusters are dropped


@dataclass
class _Track:
    """What the mapper remembers of one instance across frames."""

    category: str
    kind: str
    openable: bool
    is_open: bool | None
    seen: bool = False
    max_pixels: int = 0
    viewpoint: tuple[float, float] = (0.0, 0.0)
    viewpoint_distance: float = float("inf")
    point_sum: np.ndarray = field(default_factory=lambda: np.zeros(3))
    point_count: int = 0


class VoxelBEVMapper:
    """Persistent voxel map + incrementally maintained BEV grid (see module docstring)."""

    def __init__(self, config, context=None) -> None:
        self.cfg = config
        self.voxel_size = float(config.voxel_size)
        if self.voxel_size <= 0:
            raise ValueError(f"mapper.voxel_size must be positive, got {self.voxel_size}")
        vs = self.voxel_size
        self._iz_band = (0, int(np.ceil(config.band_top / vs)) - 1)
        self._iz_max = min(int(np.floor(config.max_height / vs)), NZ - Z_OFFSET - 1)
        self._small_kinds = set(config.small_kinds)
        self._state: MapState | None = None
        self.frames = 0
        self.reset(None)

    # -- protocol -----------------------------------------------------------------------
    def reset(self, episode: EpisodeSpec | None) -> None:
        start = episode.start if episode is not None else Pose2D(0.0, 0.0, 0.0)
        self.store = VoxelStore(self.voxel_size)
        self.grid = BevGrid(self.voxel_size, start.xy, self.cfg.initial_extent, self.cfg.grow_margin)
        self.tracks: dict[int, _Track] = {}
        self._columns: dict[int, np.ndarray] = {}  # instance -> column keys it ever had voxels in
        self.robot_pose = start
        self.frames = 0
        self._mark_robot(start)
        self._state = None

    def update(self, observation: Observation) -> MapState:
        self._integrate(observation)
        return self.state

    def forget_instance(self, instance_id: int) -> None:
        cols = self.store.remove_label(int(instance_id))
        history = self._columns.get(int(instance_id))
        if history is not None:
            cols = np.union1d(cols, history)
        if cols.size:
            ci, cj = self._cells_of_columns(cols)
            inside = (ci >= 0) & (cj >= 0) & (ci < self.grid.shape[0]) & (cj < self.grid.shape[1])
            self.grid.floor_seen[ci[inside], cj[inside]] = False
            self._refresh_columns(cols)
        track = self.tracks.get(int(instance_id))
        if track is not None:
            track.point_sum = np.zeros(3)
            track.point_count = 0
        self._state = None

    @property
    def state(self) -> MapState:
        if self._state is None:
            self._state = self._build_state()
        return self._state

    # -- integration ----------------------------------------------------------------------
    def _integrate(self, obs: Observation) -> None:
        cfg = self.cfg
        vs = self.voxel_size
        self.robot_pose = obs.robot_pose
        max_depth = min(float(cfg.max_depth), float(obs.intrinsics.far))
        points, inst, _ = backproject(obs, max_depth)
        z = points[:, 2]
        is_floor = np.abs(z) < cfg.floor_tolerance
        is_obst = (z >= cfg.floor_tolerance) & (z < (self._iz_max + 1) * vs)

        cam = obs.camera_position
        carve_xy = low_ray_samples(cam, points[is_floor | (z < cfg.free_ray_height)],
                                   cfg.free_ray_height, step=vs / 2)
        floor_ij = self.grid.voxel_index(np.concatenate([points[is_floor, :2], carve_xy]))
        obst_pts = points[is_obst]
        obst_vox = np.floor(obst_pts / vs).astype(np.int64)
        self.grid.ensure(np.concatenate([floor_ij, obst_vox[:, :2]]))

        # Floor evidence.
        floor_cols = np.unique(pack_columns(floor_ij[:, 0], floor_ij[:, 1]))
        fi, fj = self._cells_of_columns(floor_cols)
        self.grid.floor_seen[fi, fj] = True

        # Obstacle voxels -> store -> top voxel of every touched column.
        keys = pack(obst_vox[:, 0], obst_vox[:, 1], obst_vox[:, 2])
        touched = self.store.insert(keys, inst[is_obst])
        self._remember_columns(keys, inst[is_obst], obs)
        self._refresh_columns(touched, also=(fi, fj))
        self._mark_robot(obs.robot_pose)
        self._track_instances(obs, points, inst)
        self.frames += 1
        self._state = None

    def _remember_columns(self, keys: np.ndarray, labels: np.ndarray, obs: Observation) -> None:
        """Record the columns of articulated instances (only those can move)."""
        movable = [iid for iid, info in obs.instances.items() if info.openable]
        if not movable:
            return
        mask = np.isin(labels, movable)
        if not mask.any():
            return
        cols, lab = keys[mask] // NZ, labels[mask]
        for iid in np.unique(lab).tolist():
            new = np.unique(cols[lab == iid])
            old = self._columns.get(iid)
            self._columns[iid] = new if old is None else np.union1d(old, new)

    def _cells_of_columns(self, cols: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        ix, iy = unpack_columns(cols)
        return self.grid.cells(np.stack([ix, iy], axis=-1))

    def _refresh_columns(self, cols: np.ndarray, also: tuple[np.ndarray, np.ndarray] | None = None) -> None:
        """Re-read the band top of ``cols`` from the store, then recompute their cells."""
        ci, cj = self._cells_of_columns(cols)
        inside = (ci >= 0) & (cj >= 0) & (ci < self.grid.shape[0]) & (cj < self.grid.shape[1])
        cols, ci, cj = cols[inside], ci[inside], cj[inside]
        _, label = self.store.column_top(cols, *self._iz_band)
        self.grid.top_label[ci, cj] = label
        if also is not None:
            ci = np.concatenate([ci, also[0]])
            cj = np.concatenate([cj, also[1]])
        self.grid.refresh(ci, cj)

    def _mark_robot(self, pose: Pose2D) -> None:
        """The robot stands on free floor: mark the cells under its base."""
        r = float(self.cfg.robot_radius)
        vs = self.voxel_size
        n = int(np.ceil(r / vs))
        offs = np.arange(-n, n + 1)
        gx, gy = np.meshgrid(offs, offs, indexing="ij")
        centre = self.grid.voxel_index(np.array(pose.xy))
        cells_xy = (centre + np.stack([gx.ravel(), gy.ravel()], axis=-1) + 0.5) * vs
        keep = np.linalg.norm(cells_xy - np.array(pose.xy), axis=1) <= r
        ij = centre + np.stack([gx.ravel(), gy.ravel()], axis=-1)[keep]
        self.grid.ensure(ij)
        ci, cj = self.grid.cells(ij)
        self.grid.floor_seen[ci, cj] = True
        self.grid.refresh(ci, cj)

    def _track_instances(self, obs: Observation, points: np.ndarray, inst: np.ndarray) -> None:
        """Pixel counts, point centroids and viewpoints of the instances in this frame."""
        if not obs.instances:
            return
        known = np.isin(inst, np.fromiter(obs.instances.keys(), dtype=np.int64))
        if not known.any():
            return
        ids, inverse, counts = np.unique(inst[known], return_inverse=True, return_counts=True)
        pts = points[known]
        sums = np.stack([np.bincount(inverse, weights=pts[:, d], minlength=ids.size) for d in range(3)], axis=-1)
        cam_xy = obs.camera_position[:2]
        for iid, count, psum in zip(ids.tolist(), counts.tolist(), sums):
            info = obs.instances[iid]
            track = self.tracks.get(iid)
            if track is None:
                track = self.tracks[iid] = _Track(info.category, info.kind, info.openable, info.is_open)
            track.is_open = info.is_open
            track.openable = info.openable
            track.point_sum = track.point_sum + psum
            track.point_count += count
            track.max_pixels = max(track.max_pixels, count)
            need = self.cfg.min_pixels_small if info.kind in self._small_kinds else self.cfg.min_pixels + 1
            if count >= need:
                track.seen = True
                dist = float(np.linalg.norm(psum[:2] / count - cam_xy))
                if dist < track.viewpoint_distance:
                    track.viewpoint_distance = dist
                    track.viewpoint = (float(cam_xy[0]), float(cam_xy[1]))

    # -- state ------------------------------------------------------------------------------
    def _build_state(self) -> MapState:
        from momallm_pipeline_plugins.common.frontiers import detect_frontiers

        grid = self.grid
        occ = grid.occupancy.copy()
        frame = grid.frame
        footprints = self._footprints()
        objects: dict[int, SeenObject] = {}
        for iid, t in self.tracks.items():
            if not t.seen:
                continue
            fp = footprints.get(iid, np.zeros((0, 2), dtype=int))
            if t.point_count:
                pos = t.point_sum / t.point_count
            elif len(fp):  # forgotten and not re-seen yet: fall back to its footprint
                pos = np.append(frame.to_world(fp).mean(axis=0), 0.0)
            else:
                pos = np.append(np.asarray(t.viewpoint), 0.0)
            objects[iid] = SeenObject(
                instance_id=iid, category=t.category, kind=t.kind,  # type: ignore[arg-type]
                position=(float(pos[0]), float(pos[1]), float(pos[2])),
                viewpoint=t.viewpoint, viewpoint_distance=t.viewpoint_distance,
                openable=t.openable, is_open=t.is_open, max_pixels=t.max_pixels, footprint=fp)
        explored = float(np.count_nonzero(occ != UNEXPLORED)) * frame.cell_size ** 2
        return MapState(occupancy=occ, frame=frame, objects=objects, robot_pose=self.robot_pose,
                        frontiers=detect_frontiers(occ, frame, int(self.cfg.frontier_min_size)),
                        explored_area=explored, voxels=self.store)

    def _footprints(self) -> dict[int, np.ndarray]:
        """BEV cells per instance label of the column's top voxel."""
        ci, cj = np.nonzero((self.grid.top_label >= 0) & (self.grid.occupancy == OCCUPIED))
        labels = self.grid.top_label[ci, cj]
        order = np.argsort(labels, kind="stable")
        labels, cells = labels[order], np.stack([ci[order], cj[order]], axis=-1)
        uniq, starts = np.unique(labels, return_index=True)
        ends = np.append(starts[1:], labels.size)
        return {int(u): cells[s:e] for u, s, e in zip(uniq, starts, ends)}


@hookimpl
def momallm_mappers():
    return [StageImpl(name="voxel_bev", factory=VoxelBEVMapper, schema=VoxelBEVConfig,
                      description="posed RGB-D + instances -> sparse voxels -> 3-state BEV, incremental")]


__all__ = ["VoxelBEVConfig", "VoxelBEVMapper", "NO_VOXEL"]

"""Per-episode figure ``episode_<id>.png``: what the robot mapped, where it drove, what it
did where, and where the target really was.

A lifecycle plugin: ``momallm_run_start`` reads ``output.episode_figures``;
``momallm_step_end`` remembers where each action ended; ``momallm_episode_end`` draws.
Target locations come from ground truth: the figure is evaluation, never planner input.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from momallm_pipeline.data import UNEXPLORED
from momallm_pipeline.hookspecs import hookimpl

#: run_dir -> whether figures are wanted (set at run start; default on).
_ENABLED: dict[str, bool] = {}
#: episode id -> [(step, call, status, end (x, y), target (x, y) or None)]
_STEPS: dict[str, list[tuple[int, str, str, tuple[float, float], tuple[float, float] | None]]] = {}

STATUS_COLOURS = {"success": "#1a9850", "failure": "#d73027", "invalid_argument": "#fdae61"}


@hookimpl
def momallm_run_start(config, run_dir):
    output = config.get("output") if config is not None else None
    _ENABLED[str(run_dir)] = bool(output.get("episode_figures", True)) if output is not None else True


@hookimpl
def momallm_step_end(episode, record, run_dir):
    if not _ENABLED.get(str(run_dir), True):
        return
    pose = record.robot_pose
    point = record.action.point
    _STEPS.setdefault(episode.episode_id, []).append(
        (record.step, record.action.call(), record.result.status, (pose.x, pose.y),
         None if point is None else (float(point[0]), float(point[1]))))


@hookimpl
def momallm_episode_end(episode, result, scene_graph, map_state, ground_truth, run_dir):
    steps = _STEPS.pop(episode.episode_id, [])
    if not _ENABLED.get(str(run_dir), True) or map_state is None:
        return
    draw_episode(Path(run_dir) / f"episode_{episode.episode_id}.png", episode, result, map_state,
                 ground_truth, steps)


def target_locations(ground_truth, map_state, accepted) -> np.ndarray:
    """World (x, y) of the target instances: ground-truth positions when the simulator gives
    them, else the mapped positions of seen target instances."""
    pts: list[tuple[float, float]] = []
    if ground_truth is not None:
        positions = getattr(ground_truth, "object_position", None) or {}
        for iid in ground_truth.target_instances:
            if iid in positions:
                pts.append((float(positions[iid][0]), float(positions[iid][1])))
    if not pts:
        pts = [o.position[:2] for o in map_state.objects.values() if o.category in accepted]
    return np.asarray(pts, dtype=float).reshape(-1, 2)


def _bounds(map_state, traj: np.ndarray, targets: np.ndarray, margin: float = 0.5) -> tuple[np.ndarray, np.ndarray]:
    """World box of what matters: the explored cells, the path and the targets (the whole
    grid when there is none of them)."""
    frame = map_state.frame
    cells = np.argwhere(map_state.occupancy != UNEXPLORED)
    pts = [frame.to_world(cells)] if len(cells) else []
    pts += [p for p in (traj, targets) if len(p)]
    if not pts:
        lo = np.asarray(frame.origin, dtype=float)
        return lo, lo + np.asarray(frame.shape) * frame.cell_size
    allp = np.concatenate(pts)
    return allp.min(axis=0) - margin, allp.max(axis=0) + margin


MAP_HEIGHT_IN = 7.0  # inches of the map panel; its width follows the cropped map's aspect
TEXT_WIDTH_IN = 4.3  # inches of the action list beside it


def draw_episode(path: Path, episode, result, map_state, ground_truth, steps: list[Any]) -> Path:
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt
    from matplotlib.colors import ListedColormap

    frame = map_state.frame
    nx, ny = frame.shape
    x0, y0 = frame.origin
    extent = (x0, x0 + nx * frame.cell_size, y0, y0 + ny * frame.cell_size)
    traj = np.asarray(result.trajectory, dtype=float).reshape(-1, 2)
    accepted = set(episode.accepted_categories)
    targets = target_locations(ground_truth, map_state, accepted)
    lo, hi = _bounds(map_state, traj, targets)
    # The figure takes the cropped map's shape, so the map fills its panel instead of
    # floating in white margins (a wide flat in a fixed-size figure used a third of it).
    map_w = float(np.clip(MAP_HEIGHT_IN * (hi[0] - lo[0]) / max(hi[1] - lo[1], 1e-6), 3.5, 16.0))
    fig, (ax, side) = plt.subplots(1, 2, figsize=(map_w + TEXT_WIDTH_IN, MAP_HEIGHT_IN + 0.6),
                                   gridspec_kw={"width_ratios": [map_w, TEXT_WIDTH_IN]})
    cmap = ListedColormap(["#d9d9d9", "#ffffff", "#252525"])  # unexplored, free, occupied
    ax.imshow(map_state.occupancy.T, origin="lower", extent=extent, cmap=cmap, vmin=0, vmax=2,
              interpolation="nearest")

    for o in map_state.objects.values():
        colour = "#e31a1c" if o.category in accepted else ("#6a3d9a" if o.kind == "door" else "#1f78b4")
        ax.plot(o.position[0], o.position[1], "s", ms=3, color=colour, alpha=0.7)

    if len(traj):
        ax.plot(traj[:, 0], traj[:, 1], "-", color="#3182bd", lw=1.6, label="robot path")
        ax.plot(traj[0, 0], traj[0, 1], "o", ms=9, mfc="none", mec="#3182bd", mew=2, label="start")

    if len(targets):
        ax.plot(targets[:, 0], targets[:, 1], "*", ms=18, color="#e31a1c", mec="k", label=f"{episode.target} (true)")

    lines = []
    placed: list[tuple[float, float]] = []
    for n, (step, call, status, end, point) in enumerate(steps, 1):
        colour = STATUS_COLOURS.get(status, "k")
        if point is not None:
            ax.plot([end[0], point[0]], [end[1], point[1]], ":", color=colour, lw=1)
        # Actions that end where an earlier one did are fanned out so each number stays legible.
        same = sum(1 for p in placed if np.hypot(p[0] - end[0], p[1] - end[1]) < 0.2)
        placed.append(end)
        at = (end[0] + 0.22 * same, end[1] + 0.22 * same)
        ax.plot(at[0], at[1], "o", ms=13, color=colour, mec="k", alpha=0.85)
        ax.annotate(str(n), at, ha="center", va="center", fontsize=7, color="k", weight="bold")
        lines.append(f"{n:>2}. {call}  [{status}]")
    if not steps:  # steps were not recorded (e.g. figure drawn outside a run): use the record
        lines = [f"{n:>2}. {a['call']}  [{a['result']}]" for n, a in enumerate(result.actions, 1)]

    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    outcome = "SUCCESS" if result.success else "FAILURE"
    fig.suptitle(f"{episode.episode_id}: {episode.instruction} in {episode.scene}: {outcome} "
                 f"({result.termination})", fontsize=11, color="#1a9850" if result.success else "#d73027")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_aspect("equal")
    ax.legend(loc="upper right", fontsize=7, framealpha=0.8)
    side.axis("off")
    shortest = result.shortest_path_length
    shortest_txt = f"{shortest:.1f} m" if isinstance(shortest, (int, float)) and np.isfinite(shortest) else "unknown"
    summary = (f"low-level steps: {result.low_level_steps}\nhigh-level steps: {result.high_level_steps}\n"
               f"distance: {result.distance_traveled:.1f} m (shortest {shortest_txt})\n"
               f"SPL: {result.spl:.2f}   interactions: {result.object_interactions}\n\n")
    shown = lines[:40] + ([f"... {len(lines) - 40} more"] if len(lines) > 40 else [])
    side.text(0.0, 1.0, summary + "\n".join(shown), va="top", ha="left", family="monospace", fontsize=7.5,
              transform=side.transAxes)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110, bbox_inches="tight", pad_inches=0.15)
    plt.close(fig)
    return path

"""The scene graph drawn like the paper's Fig. 2, and a per-step figure observer.

:func:`draw_scene_graph` shows the BEV map, the Voronoi graph coloured by room with its
cut edges, objects linked to their rooms, doors (closed ones as room objects, open ones
linking two rooms), frontiers by kind, the robot and the room labels.

As a lifecycle plugin it writes ``step_figures/<episode_id>_<step>.png`` after every
high-level step when the run config says ``output.step_figures: true`` (off by default:
a figure costs about a second, too much for sweeps).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from momallm_pipeline.hookspecs import hookimpl

#: run_dir -> whether step figures are wanted (read at run start; default off).
_ENABLED: dict[str, bool] = {}

MAP_COLOURS = ("#d9d9d9", "#ffffff", "#4d4d4d")  # unexplored, free, occupied
FRONTIER_STYLE = {"leading_out": dict(marker="^", color="#e66101", label="frontier: leading out"),
                  "within_room": dict(marker="o", color="#5e3c99", label="frontier: within room")}


def _room_colour(room_id: int | None):
    import matplotlib

    if room_id is None or room_id < 0:
        return (0.6, 0.6, 0.6, 1.0)
    return matplotlib.colormaps["tab20"](room_id % 20)


def draw_scene_graph(scene_graph, path: str | Path, title: str | None = None, dpi: int = 110) -> Path:
    """Write a PNG of ``scene_graph`` to ``path`` and return the path."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt
    from matplotlib.colors import ListedColormap
    from matplotlib.lines import Line2D

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig, ax = plt.subplots(figsize=(8, 8))
    ms, ng = scene_graph.map_state, scene_graph.nav_graph
    pts: list[np.ndarray] = []
    if ms is not None:
        f = ms.frame
        extent = (f.origin[0], f.origin[0] + f.shape[0] * f.cell_size,
                  f.origin[1], f.origin[1] + f.shape[1] * f.cell_size)
        ax.imshow(ms.occupancy.T, origin="lower", extent=extent, cmap=ListedColormap(MAP_COLOURS),
                  vmin=0, vmax=2, interpolation="nearest")
        explored = np.argwhere(ms.occupancy != 0)
        if len(explored):
            pts.append(f.to_world(explored[[0, -1]]))
            pts.append(f.to_world(np.array([explored.min(0), explored.max(0)])))
    node_room = scene_graph.node_room
    if ng is not None and ng.graph.number_of_nodes():
        g = ng.graph
        cut = {frozenset(e) for e in scene_graph.cut_edges}
        for a, b in g.edges:
            p = np.array([g.nodes[a]["pos"], g.nodes[b]["pos"]])
            if frozenset((a, b)) in cut:
                ax.plot(p[:, 0], p[:, 1], color="#d7191c", lw=1.6, ls=(0, (2, 1.5)), zorder=3)
            else:
                ra, rb = node_room.get(a), node_room.get(b)
                colour = _room_colour(ra if ra == rb else None)
                ax.plot(p[:, 0], p[:, 1], color=colour, lw=1.4, zorder=2)
        nodes, pos = ng.positions()
        ax.scatter(pos[:, 0], pos[:, 1], s=6, c=[_room_colour(node_room.get(n)) for n in nodes], zorder=3)
        pts.append(pos)
    centroid = {rid: r.centroid for rid, r in scene_graph.rooms.items()}
    for o in scene_graph.objects.values():
        x, y = o.position[:2]
        c = _room_colour(o.room_id)
        if o.room_id in centroid:
            cx, cy = centroid[o.room_id]
            ax.plot([x, cx], [y, cy], color=c, lw=0.5, alpha=0.6, zorder=4)
        marker = "s" if o.kind == "door" else ("D" if o.kind in ("receptacle", "furniture") else "o")
        ax.scatter([x], [y], s=22 if o.kind != "object" else 12, marker=marker, color=c,
                   edgecolors="black", linewidths=0.4, zorder=5)
    for d in scene_graph.doors.values():
        if d.state == "closed":
            continue  # drawn above as an object of its room
        x, y = d.position
        for rid in d.rooms:
            if rid in centroid:
                ax.plot([x, centroid[rid][0]], [y, centroid[rid][1]], color="#1a9641", lw=1.0, ls=":", zorder=4)
        ax.scatter([x], [y], s=50, marker="*", color="#1a9641", edgecolors="black", linewidths=0.4, zorder=6)
    for fr in scene_graph.frontiers:
        style = FRONTIER_STYLE.get(fr.kind, FRONTIER_STYLE["within_room"])
        ax.scatter([fr.point[0]], [fr.point[1]], s=45, marker=style["marker"], color=style["color"],
                   edgecolors="black", linewidths=0.5, zorder=11)  # above the room labels
        if fr.room_id in centroid:
            cx, cy = centroid[fr.room_id]
            ax.plot([fr.point[0], cx], [fr.point[1], cy], color=style["color"], lw=0.6, ls="--", zorder=4)
    pose = scene_graph.robot.pose
    ax.annotate("", xy=(pose.x + 0.45 * np.cos(pose.yaw), pose.y + 0.45 * np.sin(pose.yaw)),
                xytext=(pose.x, pose.y), arrowprops=dict(arrowstyle="-|>", color="#ca0020", lw=2), zorder=10)
    ax.scatter([pose.x], [pose.y], s=60, color="#ca0020", edgecolors="black", zorder=10)
    pts.append(np.array([[pose.x, pose.y]]))
    for rid, r in scene_graph.rooms.items():
        mark = " *" if r.has_unexplored else ""
        ax.text(r.centroid[0], r.centroid[1], r.label + mark, ha="center", va="center", fontsize=8, zorder=9,
                bbox=dict(boxstyle="round,pad=0.2", fc=_room_colour(rid), ec="black", lw=0.5, alpha=0.9))
    if pts:
        allp = np.concatenate([p.reshape(-1, 2) for p in pts])
        lo, hi = allp.min(axis=0) - 0.8, allp.max(axis=0) + 0.8
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1], hi[1])
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    legend = [Line2D([], [], color="#1f77b4", lw=1.4, label="Voronoi graph (colour = room)"),
              Line2D([], [], color="#d7191c", lw=1.6, ls=(0, (2, 1.5)), label="cut edge (door)"),
              Line2D([], [], marker="o", ls="", color="#888888", markeredgecolor="black", label="object (line: its room)"),
              Line2D([], [], marker="s", ls="", color="#888888", markeredgecolor="black", label="closed door"),
              Line2D([], [], marker="*", ls="", color="#1a9641", markersize=10, label="open door (links rooms)"),
              *[Line2D([], [], marker=s["marker"], ls="", color=s["color"], markeredgecolor="black", label=s["label"])
                for s in FRONTIER_STYLE.values()],
              Line2D([], [], marker="o", ls="", color="#ca0020", markeredgecolor="black", label="robot")]
    ax.legend(handles=legend, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7, frameon=False)
    ax.set_title(title or f"{len(scene_graph.rooms)} rooms, {len(scene_graph.objects)} objects, "
                          f"{len(scene_graph.frontiers)} frontiers ( * = unexplored space inside)", fontsize=9)
    fig.savefig(path, dpi=dpi, bbox_inches="tight")
    plt.close(fig)
    return path


@hookimpl
def momallm_run_start(config, run_dir):
    output = config.get("output") if config is not None else None
    _ENABLED[str(run_dir)] = bool(output.get("step_figures", False)) if output is not None else False


@hookimpl
def momallm_step_end(episode, record, scene_graph, run_dir):
    if not _ENABLED.get(str(run_dir), False) or scene_graph is None:
        return
    out = Path(run_dir) / "step_figures" / f"{episode.episode_id}_{record.step:03d}.png"
    draw_scene_graph(scene_graph, out, title=f"{episode.episode_id} step {record.step}: {record.action.call()} "
                                              f"-> {record.result.status}")

"""A top-down picture of a layout, for papers and for checking what a spec produces.

Rooms are filled by type and labelled; walls are solid; each door is drawn open with
its swing arc (architectural convention); furniture footprints carry their category,
containers show their front as a thick edge; small objects are dots (filled: on a
surface, ringed: inside a closed container). An episode adds the start pose, the target
instances and the ground-truth shortest path.
"""

from __future__ import annotations

import math
import textwrap
from typing import Sequence

import numpy as np

from .layout import Layout
from .palette import category_rgb, shade

ROOM_COLOURS = {
    "kitchen": "#f6d6a8", "living_room": "#cfe3c1", "dining_room": "#f3e3b5", "bedroom": "#cdd9f0",
    "childs_room": "#e5d1ef", "bathroom": "#bfe6e8", "corridor": "#e6e2da", "closet": "#e1d7cb",
    "storage_room": "#ddd5c7", "utility_room": "#d3dde0", "pantry_room": "#efdcc0", "private_office": "#d9e7d2",
    "playroom": "#f6d2d7", "television_room": "#d6d3ee", "exercise_room": "#d2ecd9", "garage": "#d6d6d6",
    "entryway": "#ebe1cf", "staircase": "#dcd6cf", "empty_room": "#eeeeee",
}


def _room_colour(room_type: str):
    return ROOM_COLOURS.get(room_type) or shade(category_rgb(room_type), 1.35)


def _rect(ax, x0, y0, x1, y1, **kw):
    from matplotlib.patches import Rectangle

    ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, **kw))


def _box_polygon(centre, half, yaw) -> np.ndarray:
    c, s = math.cos(yaw), math.sin(yaw)
    corners = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]]) * np.asarray(half[:2])
    return corners @ np.array([[c, s], [-s, c]]) + np.asarray(centre[:2])


def _label(category: str) -> str:
    return category.replace("_", " ")


def draw_layout(layout: Layout, out_path: str, *, title: str | None = None, start=None,
                targets: Sequence[tuple[float, float]] = (), target_label: str | None = None,
                path: np.ndarray | None = None, dpi: int = 200) -> None:
    """Write the top-down figure of ``layout`` to ``out_path`` (PNG)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D
    from matplotlib.patches import Arc, Circle, FancyArrow, Polygon

    xmin, ymin, xmax, ymax = layout.bounds
    w, h = xmax - xmin, ymax - ymin
    scale = 11.0 / max(w, h)
    fig, ax = plt.subplots(figsize=(max(w * scale, 5.0) + 0.4, h * scale + 1.3))
    ax.set_facecolor("white")

    for r in layout.rooms:
        _rect(ax, r.xmin, r.ymin, r.xmax, r.ymax, facecolor=_room_colour(r.room_type), edgecolor="none", zorder=1)
    for d in layout.doors:  # the opening's floor, under the walls' ends
        t = max((wl.thickness for wl in layout.walls), default=0.1)
        hx, hy = (d.width / 2, t / 2) if d.wall_axis == "x" else (t / 2, d.width / 2)
        _rect(ax, d.center[0] - hx, d.center[1] - hy, d.center[0] + hx, d.center[1] + hy,
              facecolor="#f2efe9", edgecolor="none", zorder=1)

    for f in layout.furniture:
        x0, y0, x1, y1 = f.footprint()
        rgb = category_rgb(f.category)
        _rect(ax, x0, y0, x1, y1, facecolor=shade(rgb, 1.25) + (0.85,), edgecolor=shade(rgb, 0.6),
              linewidth=0.6, zorder=3)
        if f.articulation is not None:  # front edge: where doors / drawers are
            fw, fd, _ = f.size
            a, b = f.to_world(-fw / 2, -fd / 2), f.to_world(fw / 2, -fd / 2)
            ax.plot([a[0], b[0]], [a[1], b[1]], color=shade(rgb, 0.45), linewidth=2.2, solid_capstyle="butt", zorder=4)

    for wl in layout.walls:
        (x0, y0), (x1, y1) = wl.start, wl.end
        yaw = math.atan2(y1 - y0, x1 - x0)
        poly = _box_polygon(((x0 + x1) / 2, (y0 + y1) / 2), (wl.length / 2, wl.thickness / 2), yaw)
        ax.add_patch(Polygon(poly, closed=True, facecolor="#3b3b3b", edgecolor="#3b3b3b", linewidth=0.3, zorder=7))

    door_rgb = category_rgb("door")
    for d in layout.doors:
        hx, hy = d.hinge_point()
        sign = 1.0 if d.hinge == "min" else -1.0
        e = np.array([sign, 0.0]) if d.wall_axis == "x" else np.array([0.0, sign])
        n = np.array([0.0, 1.0]) if d.wall_axis == "x" else np.array([1.0, 0.0])
        into = next((r for r in layout.rooms if r.room_id == d.swing_into), None)
        if into is not None and np.dot(np.asarray(into.center) - np.asarray(d.center), n) < 0:
            n = -n
        leaf_end = np.array([hx, hy]) + n * d.width
        ax.plot([hx, leaf_end[0]], [hy, leaf_end[1]], color=door_rgb, linewidth=1.6, zorder=8, solid_capstyle="butt")
        a0 = math.degrees(math.atan2(e[1], e[0]))
        a1 = math.degrees(math.atan2(n[1], n[0]))
        lo, hi = (a0, a1) if (a1 - a0) % 360 <= 180 else (a1, a0)
        ax.add_patch(Arc((hx, hy), 2 * d.width, 2 * d.width, theta1=lo, theta2=hi, color=door_rgb,
                         linewidth=0.6, linestyle=(0, (3, 2)), zorder=8))

    for o in layout.objects:
        rgb = category_rgb(o.category)
        inside = o.relation == "inside"
        ax.add_patch(Circle(o.position[:2], 0.055, facecolor="white" if inside else rgb,
                            edgecolor=shade(rgb, 0.55), linewidth=0.9 if inside else 0.4, zorder=10))

    if path is not None and len(path) > 1:
        ax.plot(path[:, 0], path[:, 1], color="#c0392b", linewidth=1.1, linestyle=(0, (4, 2)), zorder=11)
    for tx, ty in targets:
        ax.plot(tx, ty, marker="*", markersize=13, markerfacecolor="#f1c40f", markeredgecolor="#7d5a00",
                markeredgewidth=0.8, zorder=12, linestyle="none")
    if start is not None:
        ax.add_patch(Circle((start.x, start.y), 0.25, facecolor="#2e86de", edgecolor="#123a63", linewidth=0.8,
                            alpha=0.9, zorder=12))
        ax.add_patch(FancyArrow(start.x, start.y, 0.45 * math.cos(start.yaw), 0.45 * math.sin(start.yaw),
                                width=0.05, head_width=0.18, head_length=0.14, color="#123a63", zorder=13))

    handles = [
        Line2D([], [], marker="o", linestyle="none", markerfacecolor="#888888", markeredgecolor="#444444",
               markersize=5, label="object on a surface"),
        Line2D([], [], marker="o", linestyle="none", markerfacecolor="white", markeredgecolor="#444444",
               markersize=5, label="object inside a container"),
        Line2D([], [], color="#555555", linewidth=2.2, label="container front (doors / drawers)"),
        Line2D([], [], color=door_rgb, linewidth=1.4, label="door (closed at start), swing"),
    ]
    if start is not None:
        handles.append(Line2D([], [], marker="o", linestyle="none", markerfacecolor="#2e86de",
                              markeredgecolor="#123a63", markersize=8, label="robot start"))
    if targets:
        handles.append(Line2D([], [], marker="*", linestyle="none", markerfacecolor="#f1c40f",
                              markeredgecolor="#7d5a00", markersize=11,
                              label=f"target: {_label(target_label)}" if target_label else "target"))
    if path is not None and len(path) > 1:
        handles.append(Line2D([], [], color="#c0392b", linestyle=(0, (4, 2)), label="shortest path (doors open)"))
    ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.04), ncol=min(4, len(handles)),
              fontsize=7, frameon=False, handletextpad=0.4, columnspacing=1.2)

    ax.set_xlim(xmin - 0.2, xmax + 0.2)
    ax.set_ylim(ymin - 0.2, ymax + 0.2)
    ax.set_aspect("equal")
    ax.tick_params(labelsize=7)
    ax.set_xlabel("x (m)", fontsize=7)
    ax.set_ylabel("y (m)", fontsize=7)
    for s in ax.spines.values():
        s.set_visible(False)
    if title:
        ax.set_title(title, fontsize=10)
    fig.tight_layout()
    # labels last: their size is measured on the final axes
    renderer = fig.canvas.get_renderer()
    for f in layout.furniture:
        _fit_label(ax, renderer, f.footprint(), _label(f.category))
    rects = [f.footprint() for f in layout.furniture]
    for r in layout.rooms:
        _room_label(ax, renderer, r, rects)
    fig.savefig(out_path, dpi=dpi)
    plt.close(fig)


from matplotlib import patheffects as _pe  # noqa: E402  (matplotlib is a dependency; Agg is set on use)

_HALO = _pe.withStroke(linewidth=1.4, foreground=(1, 1, 1, 0.7))


def _extent(ax, renderer, text) -> tuple[float, float]:
    """Width and height of a text artist in data units."""
    bb = text.get_window_extent(renderer=renderer).transformed(ax.transData.inverted())
    return bb.width, bb.height


def _fit_label(ax, renderer, rect, label: str, largest: float = 5.5, smallest: float = 2.6) -> None:
    """The largest font (down to ``smallest``) at which ``label``, wrapped or turned 90 deg,
    fits inside ``rect``; no label when nothing fits."""
    x0, y0, x1, y1 = rect
    w, h = (x1 - x0) * 0.92, (y1 - y0) * 0.92
    words = label.split()
    layouts = ["\n".join(textwrap.wrap(label, n)) for n in sorted({max(len(wd) for wd in words), len(label)})]
    rotations = (90, 0) if h > w * 1.3 else (0, 90)
    size = largest
    while size >= smallest:
        for rot in rotations:
            for text in layouts:
                t = ax.text((x0 + x1) / 2, (y0 + y1) / 2, text, ha="center", va="center", fontsize=size,
                            rotation=rot, color="#1e1e1e", zorder=10.5, linespacing=0.9,
                            path_effects=[_HALO])
                tw, th = _extent(ax, renderer, t)
                if tw <= w and th <= h:
                    return
                t.remove()
        size -= 0.4


def _room_label(ax, renderer, room, rects) -> None:
    """The room type, bold, where its box overlaps furniture least (ties: nearest the centre)."""
    t = ax.text(0, 0, _label(room.room_type), ha="center", va="center", fontsize=7.5, fontweight="bold",
                color="#1a1a1a", zorder=9,
                bbox=dict(boxstyle="round,pad=0.18", facecolor="white", edgecolor="none", alpha=0.8))
    tw, th = _extent(ax, renderer, t)
    tw, th = tw + 0.1, th + 0.1
    best = None
    xs = np.linspace(room.xmin + tw / 2, room.xmax - tw / 2, 9) if room.width > tw else [room.center[0]]
    ys = np.linspace(room.ymin + th / 2, room.ymax - th / 2, 9) if room.depth > th else [room.center[1]]
    for x in xs:
        for y in ys:
            overlap = sum(max(0.0, min(x + tw / 2, r[2]) - max(x - tw / 2, r[0])) *
                          max(0.0, min(y + th / 2, r[3]) - max(y - th / 2, r[1])) for r in rects)
            score = (round(overlap, 3), math.hypot(x - room.center[0], y - room.center[1]))
            if best is None or score < best[0]:
                best = (score, x, y)
    t.set_position((best[1], best[2]))

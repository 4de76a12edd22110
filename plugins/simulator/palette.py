"""Category colours shared by the renderer and the top-down scene figure.

Structure (floor, walls, doors) has fixed muted colours; every other category gets a
stable colour derived from a CRC of its name, so the same category looks the same in
every scene, run and figure without a hand-kept table.
"""

from __future__ import annotations

import colorsys
import zlib

FIXED: dict[str, tuple[float, float, float]] = {
    "floor": (0.78, 0.72, 0.62),
    "wall": (0.93, 0.92, 0.88),
    "door": (0.55, 0.36, 0.20),
}


def category_rgb(category: str) -> tuple[float, float, float]:
    """An RGB triple in [0, 1] for ``category`` (deterministic across processes)."""
    if category in FIXED:
        return FIXED[category]
    h = zlib.crc32(category.encode("utf-8"))
    hue = (h & 0xFFFF) / 0xFFFF
    sat = 0.45 + 0.4 * ((h >> 16) & 0xFF) / 0xFF
    val = 0.55 + 0.4 * ((h >> 24) & 0xFF) / 0xFF
    return colorsys.hsv_to_rgb(hue, sat, val)


def category_rgba(category: str, alpha: float = 1.0) -> tuple[float, float, float, float]:
    r, g, b = category_rgb(category)
    return (r, g, b, alpha)


def shade(rgb: tuple[float, float, float], factor: float) -> tuple[float, float, float]:
    """``rgb`` darkened (factor < 1) or lightened (factor > 1), clipped to [0, 1]."""
    return tuple(min(1.0, max(0.0, c * factor)) for c in rgb)  # type: ignore[return-value]

"""Colours, line widths and sizes shared by the live view, video frames and figures.

One palette for every view, so a ship is the same colour in the window, in a video and in a
thesis-style figure (Fig. 4.2.4-4.2.6: own ship blue, target ships red). Colours are RGB tuples
in 0-255; :func:`mpl` converts one to a matplotlib colour. This module imports nothing optional.
"""

from __future__ import annotations

RGB = tuple[int, int, int]

OWN_SHIP: RGB = (0, 82, 204)
"""Own ship hull, trajectory and trail (blue)."""
TARGET_SHIP: RGB = (214, 31, 31)
"""Target-ship hulls and trajectories (red)."""
OBSTACLE: RGB = (128, 128, 128)
"""Static circular obstacles (fill)."""
OBSTACLE_EDGE: RGB = (80, 80, 80)
LAND: RGB = (222, 206, 160)
"""Land polygons (fill)."""
LAND_EDGE: RGB = (150, 130, 90)
SEA: RGB = (244, 248, 252)
"""Live-view background."""
GRID: RGB = (222, 230, 240)
PATH: RGB = (60, 60, 60)
"""Reference path."""
CLOSEST_POINT: RGB = (0, 0, 0)
"""Closest point on the path."""
LOOKAHEAD_POINT: RGB = (0, 150, 70)
"""Look-ahead point on the path (green)."""
TEXT: RGB = (20, 20, 20)
PANEL: RGB = (255, 255, 255)
PANEL_ALPHA: int = 215
"""Opacity of the text-panel background (0-255)."""
COLREG_ALERT: RGB = (190, 90, 0)
"""Text colour of an active COLREG encounter."""

CLOSENESS_STOPS: tuple[tuple[float, RGB], ...] = (
    (0.0, (60, 170, 90)),
    (0.5, (235, 200, 40)),
    (1.0, (215, 40, 40)),
)
"""Colour ramp of sector closeness ``c = 1 - d/S_r`` (0 = free, green; 1 = touching, red)."""
RAY_ALPHA_FREE: int = 28
"""Opacity of rays with no return (0-255)."""
RAY_ALPHA_HIT: int = 150
"""Opacity of rays with a return (0-255)."""

MIN_OWN_SHIP_PX: float = 22.0
"""The own ship (12.55 m) is drawn at least this long [px] in the live view (not to scale)."""
MIN_TARGET_SHIP_PX: float = 10.0
"""Target ships are drawn at least this long [px] in the live view."""

# Figures (matplotlib), in points.
FIG_OWN_LINESTYLE = (0, (5, 3))
"""Own-ship trajectory: dashed (thesis Fig. 4.2.4)."""
FIG_LINEWIDTH: float = 1.4
FIG_OUTLINE_PAST = (0, (1.2, 1.2))
"""Hull outlines 100 steps earlier: dotted (thesis Fig. 4.2.4)."""


def closeness_colour(c: float) -> RGB:
    """Colour of closeness ``c`` in [0, 1] on :data:`CLOSENESS_STOPS` (linear interpolation)."""
    c = min(max(float(c), 0.0), 1.0)
    for (c0, a), (c1, b) in zip(CLOSENESS_STOPS, CLOSENESS_STOPS[1:]):
        if c <= c1:
            w = 0.0 if c1 == c0 else (c - c0) / (c1 - c0)
            return tuple(int(round(a[i] + w * (b[i] - a[i]))) for i in range(3))  # type: ignore
    return CLOSENESS_STOPS[-1][1]


def mpl(rgb: RGB, alpha: float | None = None):
    """Matplotlib colour ``(r, g, b[, a])`` in [0, 1] from an RGB tuple in 0-255."""
    c = tuple(v / 255.0 for v in rgb)
    return c if alpha is None else (*c, alpha)

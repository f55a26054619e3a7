"""The world: own ship, reference path, static obstacles and traffic; collision queries.

Collision is a geometric test of the own-ship hull polygon against obstacle geometry (circles,
target-ship hulls, land polygons). It never uses the sensors.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import shapely

from colav.dynamics.cybership2 import VesselState
from colav.geometry import body_to_world, ship_outline
from colav.world.obstacles import StaticCircles, StaticPolygons, TargetShips
from colav.world.path import Path


@dataclass
class World:
    """Mutable simulation world. Scenario builders create it; the env advances it."""

    path: Path
    own: VesselState
    hull_length: float
    hull_beam: float
    circles: StaticCircles = field(default_factory=StaticCircles.empty)
    ships: TargetShips = field(default_factory=TargetShips.empty)
    polygons: StaticPolygons = field(default_factory=StaticPolygons)
    time: float = 0.0

    def __post_init__(self):
        self._outline = ship_outline(self.hull_length, self.hull_beam)
        self._hull_radius = float(np.max(np.hypot(self._outline[:, 0], self._outline[:, 1])))
        self.ships.set_time(self.time)

    # -- geometry ---------------------------------------------------------------------------
    def own_hull(self, state: VesselState | None = None) -> np.ndarray:
        """Own-ship hull vertices ``(5, 2)`` in the world frame."""
        s = state or self.own
        return body_to_world(s.psi, self._outline) + np.array([s.x, s.y])

    def ship_segments(self, within: float | None = None):
        """Target-ship hull edges ``(a, b, owner velocity, owner index)``.

        With ``within`` only ships whose bounding circle comes within that distance of the own
        ship are returned (range culling).
        """
        return self.ships.segments(self.own.x, self.own.y, within)

    # -- collision ----------------------------------------------------------------------------
    def collision(self) -> bool:
        """True if the own-ship hull overlaps any obstacle (exact polygon/circle geometry)."""
        x, y = self.own.x, self.own.y
        hull = None
        c = self.circles
        if len(c):
            d = np.hypot(c.centers[:, 0] - x, c.centers[:, 1] - y)
            cand = np.flatnonzero(d < c.radii + self._hull_radius)
            if cand.size:
                hull = self.own_hull()
                if np.any(_circle_polygon_overlap(c.centers[cand], c.radii[cand], hull)):
                    return True
        s = self.ships
        if len(s):
            d = np.hypot(s.position[:, 0] - x, s.position[:, 1] - y)
            cand = np.flatnonzero(d < s.radius + self._hull_radius)
            if cand.size:
                hull = self.own_hull() if hull is None else hull
                hp = shapely.Polygon(hull)
                if np.any(shapely.intersects(hp, shapely.polygons(s.vertices[cand]))):
                    return True
        # Land: the exact polygon test runs only when an edge comes within the hull radius. The
        # own ship starts in water and moves less than a hull length per step, so it cannot
        # reach the inside of land without first coming that close to an edge.
        if len(self.polygons) and self.polygons.near_hull(x, y, self._hull_radius):
            hull = self.own_hull() if hull is None else hull
            if self.polygons.intersects(shapely.Polygon(hull)):
                return True
        return False

    def min_obstacle_distance(self) -> float:
        """Distance [m] from the own-ship centre to the nearest obstacle boundary (inf if none)."""
        x, y = self.own.x, self.own.y
        best = math.inf
        if len(self.circles):
            c = self.circles
            best = min(best, float(np.min(np.hypot(c.centers[:, 0] - x,
                                                   c.centers[:, 1] - y) - c.radii)))
        if len(self.ships):
            a, b, _, _ = self.ship_segments()
            best = min(best, float(np.min(_point_segment_distance(x, y, a, b))))
        if len(self.polygons):
            idx = self.polygons.edges_near(x, y, 5000.0)
            if idx.size:
                best = min(best, float(np.min(_point_segment_distance(
                    x, y, self.polygons.a[idx], self.polygons.b[idx]))))
        return max(best, 0.0)


def _point_segment_distance(x, y, a, b):
    ex, ey = b[:, 0] - a[:, 0], b[:, 1] - a[:, 1]
    px, py = x - a[:, 0], y - a[:, 1]
    den = np.maximum(ex * ex + ey * ey, 1e-12)
    w = np.clip((px * ex + py * ey) / den, 0.0, 1.0)
    return np.hypot(px - w * ex, py - w * ey)


def _circle_polygon_overlap(centers: np.ndarray, radii: np.ndarray, poly: np.ndarray):
    """Vectorised circle-vs-convex-polygon overlap test. ``poly`` is ``(m, 2)`` (any winding)."""
    a = poly
    b = np.roll(poly, -1, axis=0)
    ex, ey = (b - a)[:, 0], (b - a)[:, 1]               # (m,)
    px = centers[:, 0:1] - a[None, :, 0]                # (k, m)
    py = centers[:, 1:2] - a[None, :, 1]
    den = np.maximum(ex * ex + ey * ey, 1e-12)
    w = np.clip((px * ex + py * ey) / den, 0.0, 1.0)
    dist = np.hypot(px - w * ex, py - w * ey).min(axis=1)
    cross = ex * py - ey * px                           # sign per edge
    inside = np.all(cross >= 0, axis=1) | np.all(cross <= 0, axis=1)
    return inside | (dist <= radii)

"""Obstacles and traffic: static circles, static polygons and target ships.

Everything is stored as numpy arrays so that sensing and collision checks are vectorised. World
frame: x north, y east (m); courses clockwise from north (rad).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import shapely

from colav.geometry import ship_outline


@dataclass(frozen=True)
class StaticCircles:
    """Static circular obstacles (islands, buoys, skerries)."""

    centers: np.ndarray
    """Centres ``(k, 2)`` [m]."""
    radii: np.ndarray
    """Radii ``(k,)`` [m]."""

    def __post_init__(self):
        c = np.asarray(self.centers, float).reshape(-1, 2)
        r = np.asarray(self.radii, float).reshape(-1)
        if len(c) != len(r):
            raise ValueError("centers and radii lengths differ")
        if not (np.all(np.isfinite(c)) and np.all(np.isfinite(r)) and np.all(r > 0)):
            raise ValueError("circle centres must be finite and radii positive")
        object.__setattr__(self, "centers", c)
        object.__setattr__(self, "radii", r)

    def __len__(self) -> int:
        return len(self.radii)

    @classmethod
    def empty(cls) -> StaticCircles:
        return cls(np.zeros((0, 2)), np.zeros(0))


class StaticPolygons:
    """Static polygons (land, piers) as edge arrays with an STRtree spatial index over edges.

    Args:
        polygons: iterable of shapely Polygons/MultiPolygons or ``(n, 2)`` vertex arrays. Each is
            validated: an invalid polygon raises ``ValueError`` naming its index and the reason.
    """

    def __init__(self, polygons=()):
        geoms = []
        for i, p in enumerate(polygons):
            g = p if isinstance(p, shapely.Geometry) else shapely.Polygon(np.asarray(p, float))
            if g.is_empty:
                continue
            if not g.is_valid:
                raise ValueError(f"polygon {i} is invalid: {shapely.is_valid_reason(g)}")
            if g.geom_type not in ("Polygon", "MultiPolygon"):
                raise ValueError(f"polygon {i} is a {g.geom_type}, expected Polygon")
            geoms.append(g)
        self.geometries = np.array(geoms, dtype=object)
        starts, ends = [], []
        for g in geoms:
            parts = g.geoms if g.geom_type == "MultiPolygon" else [g]
            for part in parts:
                for ring in [part.exterior, *part.interiors]:
                    xy = np.asarray(ring.coords, float)
                    starts.append(xy[:-1])
                    ends.append(xy[1:])
        if starts:
            self.a = np.concatenate(starts)
            self.b = np.concatenate(ends)
        else:
            self.a = self.b = np.zeros((0, 2))
        self.edge_tree = shapely.STRtree(shapely.linestrings(
            np.stack([self.a, self.b], axis=1))) if len(self.a) else None
        self.poly_tree = shapely.STRtree(self.geometries) if geoms else None

    def __len__(self) -> int:
        return len(self.geometries)

    def __getstate__(self):
        # shapely STRtrees do not pickle: drop them and rebuild them on unpickling.
        state = self.__dict__.copy()
        state["edge_tree"] = state["poly_tree"] = None
        return state

    def __setstate__(self, state):
        self.__dict__.update(state)
        if len(self.a):
            self.edge_tree = shapely.STRtree(shapely.linestrings(np.stack([self.a, self.b], 1)))
        if len(self.geometries):
            self.poly_tree = shapely.STRtree(self.geometries)

    def edges_near(self, x: float, y: float, radius: float) -> np.ndarray:
        """Indices of edges whose bounding box meets the square of half-size ``radius``."""
        if self.edge_tree is None:
            return np.zeros(0, dtype=np.intp)
        return self.edge_tree.query(shapely.box(x - radius, y - radius, x + radius, y + radius))

    def intersects(self, polygon: shapely.Geometry) -> bool:
        """Whether ``polygon`` touches any static polygon (uses the polygon index)."""
        if self.poly_tree is None:
            return False
        return len(self.poly_tree.query(polygon, predicate="intersects")) > 0

    def contains_points(self, xy: np.ndarray) -> np.ndarray:
        """Boolean mask of points ``(n, 2)`` that lie on land (inside or on a polygon)."""
        if self.poly_tree is None:
            return np.zeros(len(xy), bool)
        pts = shapely.points(np.asarray(xy, float))
        idx = self.poly_tree.query(pts, predicate="intersects")
        mask = np.zeros(len(xy), bool)
        mask[idx[0]] = True
        return mask


class TargetShips:
    """Target ships (TS) with hull polygons, driven by constant velocity or timed waypoint tracks.

    Constant-velocity ship ``k``: ``p_k(t) = p0_k + v_k t``. A waypoint ship follows its track
    ``(times, xy)`` by linear interpolation in time (no teleporting); before the first time and
    after the last it holds position with zero velocity.

    Args:
        positions: initial positions ``(n, 2)`` [m].
        courses: courses ``(n,)`` [rad], clockwise from north.
        speeds: speeds ``(n,)`` [m/s].
        lengths, beams: hull dimensions ``(n,)`` [m].
        tracks: optional list with one entry per ship: ``None`` (constant velocity) or a tuple
            ``(times[s], xy[m])`` of a timed track; a tracked ship ignores its position, course
            and speed arguments.
    """

    def __init__(self, positions, courses, speeds, lengths, beams, tracks=None):
        self.p0 = np.asarray(positions, float).reshape(-1, 2)
        n = len(self.p0)
        self.course0 = np.asarray(courses, float).reshape(n)
        self.speed0 = np.asarray(speeds, float).reshape(n)
        self.lengths = np.asarray(lengths, float).reshape(n)
        self.beams = np.asarray(beams, float).reshape(n)
        for name in ("p0", "course0", "speed0", "lengths", "beams"):
            if not np.all(np.isfinite(getattr(self, name))):
                raise ValueError(f"target ship {name} contain NaN or inf")
        if np.any(self.lengths <= 0) or np.any(self.beams <= 0):
            raise ValueError("target ship lengths and beams must be positive")
        self.tracks = list(tracks) if tracks is not None else [None] * n
        if len(self.tracks) != n:
            raise ValueError("tracks must have one entry per ship")
        for k, tr in enumerate(self.tracks):
            if tr is not None:
                t, xy = np.asarray(tr[0], float), np.asarray(tr[1], float)
                if t.ndim != 1 or xy.shape != (len(t), 2) or len(t) < 2 or np.any(np.diff(t) <= 0):
                    raise ValueError(f"track of ship {k} must be increasing times (m,) and xy (m, 2)")
                self.tracks[k] = (t, xy)
        self.tracked = np.array([tr is not None for tr in self.tracks], bool)
        self.v0 = np.stack([self.speed0 * np.cos(self.course0),
                            self.speed0 * np.sin(self.course0)], axis=-1).reshape(n, 2)
        template = ship_outline(1.0, 1.0)  # (5, 2), scaled per ship below
        self._body = template[None, :, :] * np.stack([self.lengths, self.beams], -1)[:, None, :]
        self.n_vertices = template.shape[0]
        self.radius = 0.5 * np.hypot(self.lengths, self.beams)
        self._rotated = None
        self.set_time(0.0)

    def __len__(self) -> int:
        return len(self.p0)

    @classmethod
    def empty(cls) -> TargetShips:
        z = np.zeros(0)
        return cls(np.zeros((0, 2)), z, z, z, z)

    def set_time(self, t: float) -> None:
        """Move all ships to simulation time ``t`` [s] (idempotent, no accumulated error)."""
        self.time = t
        self.position = self.p0 + self.v0 * t
        self.velocity = self.v0.copy()
        self.heading = self.course0.copy()
        for k in np.flatnonzero(self.tracked):
            times, xy = self.tracks[k]
            tc = min(max(t, times[0]), times[-1])
            j = min(int(np.searchsorted(times, tc, side="right")) - 1, len(times) - 2)
            w = (tc - times[j]) / (times[j + 1] - times[j])
            seg = xy[j + 1] - xy[j]
            self.position[k] = xy[j] + w * seg
            self.heading[k] = math.atan2(seg[1], seg[0])
            moving = times[0] <= t <= times[-1]
            self.velocity[k] = seg / (times[j + 1] - times[j]) if moving else 0.0
        self._vertices = None

    @property
    def vertices(self) -> np.ndarray:
        """Hull vertices ``(n, 5, 2)`` in the world frame at the current time."""
        if self._vertices is None:
            if self._rotated is None or np.any(self.tracked):
                c, s = np.cos(self.heading)[:, None], np.sin(self.heading)[:, None]
                bx, by = self._body[..., 0], self._body[..., 1]
                self._rotated = np.stack([c * bx - s * by, s * bx + c * by], -1)
            self._vertices = self._rotated + self.position[:, None, :]
        return self._vertices

    def polygon(self, k: int) -> shapely.Polygon:
        return shapely.Polygon(self.vertices[k])

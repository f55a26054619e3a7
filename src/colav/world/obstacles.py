"""Obstacles and traffic: static circles, static polygons and target ships.

Everything is stored as numpy arrays so that sensing and collision checks are vectorised. World
frame: x north, y east (m); courses clockwise from north (rad).
"""

from __future__ import annotations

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

    Rings are oriented so that land lies to the left of every edge (exterior counter-clockwise,
    holes clockwise, in the (x, y) plane). An observer in the water is therefore on the right
    of every edge that faces it; edges facing away (the far side of an island) can never be the
    first return of a ray and are culled by :meth:`edges_facing`.

    ``edges_near`` caches its STRtree query: it queries a square ``margin`` larger than asked
    and answers later calls from that superset while it still covers the requested square, so
    a ship moving 10 m per step queries the tree about once every 25 steps. Callers filter by
    exact distance anyway (ray casting, collision), so the superset changes no result.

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
                part = shapely.geometry.polygon.orient(part, sign=1.0)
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
        state.pop("_cache", None)
        return state

    def __setstate__(self, state):
        self.__dict__.update(state)
        if len(self.a):
            self.edge_tree = shapely.STRtree(shapely.linestrings(np.stack([self.a, self.b], 1)))
        if len(self.geometries):
            self.poly_tree = shapely.STRtree(self.geometries)

    query_margin = 250.0
    """Extra half-size of the cached edge query [m]."""

    def edges_near(self, x: float, y: float, radius: float) -> np.ndarray:
        """Indices of (at least) the edges whose bounding box meets the square of half-size
        ``radius`` around (x, y). May include farther edges (cached superset)."""
        if self.edge_tree is None:
            return np.zeros(0, dtype=np.intp)
        c = getattr(self, "_cache", None)
        if c is not None and abs(x - c[0]) + radius <= c[2] and abs(y - c[1]) + radius <= c[2]:
            return c[3]
        half = radius + self.query_margin
        idx = np.sort(self.edge_tree.query(shapely.box(x - half, y - half, x + half, y + half)))
        self._cache = (x, y, half, idx)
        return idx

    def edges_facing(self, x: float, y: float, idx: np.ndarray) -> np.ndarray:
        """The subset of edge indices ``idx`` whose water side faces the point (x, y)."""
        a, b = self.a[idx], self.b[idx]
        cross = (b[:, 0] - a[:, 0]) * (y - a[:, 1]) - (b[:, 1] - a[:, 1]) * (x - a[:, 0])
        return idx[cross <= 0.0]

    def near_hull(self, x: float, y: float, radius: float) -> bool:
        """Whether any edge comes within ``radius`` of (x, y) (exact, via the cached query)."""
        idx = self.edges_near(x, y, radius)
        if idx.size == 0:
            return False
        a, b = self.a[idx], self.b[idx]
        ex, ey = b[:, 0] - a[:, 0], b[:, 1] - a[:, 1]
        px, py = x - a[:, 0], y - a[:, 1]
        w = np.clip((px * ex + py * ey) / np.maximum(ex * ex + ey * ey, 1e-12), 0.0, 1.0)
        return bool(np.min((px - w * ex) ** 2 + (py - w * ey) ** 2) <= radius * radius)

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
                if (t.ndim != 1 or xy.shape != (len(t), 2) or len(t) < 2
                        or np.any(np.diff(t) <= 0)):
                    raise ValueError(f"track of ship {k} must be increasing times (m,) and "
                                     "xy (m, 2)")
                self.tracks[k] = (t, xy)
        self.tracked = np.array([tr is not None for tr in self.tracks], bool)
        self._index_tracks()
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

    def _index_tracks(self) -> None:
        """Concatenate all tracks into one time-sorted table so that ``set_time`` interpolates
        every tracked ship with one ``searchsorted``: ship r's times are shifted by r * span."""
        self._tk = np.flatnonzero(self.tracked)
        if self._tk.size == 0:
            return
        trs = [self.tracks[k] for k in self._tk]
        lo = min(float(tr[0][0]) for tr in trs)
        hi = max(float(tr[0][-1]) for tr in trs)
        self._span = (hi - lo) + 1.0
        self._t_first = np.array([tr[0][0] for tr in trs])
        self._t_last = np.array([tr[0][-1] for tr in trs])
        self._offset = np.arange(len(trs)) * self._span - lo
        self._T = np.concatenate([tr[0] + off for tr, off in zip(trs, self._offset)])
        self._XY = np.concatenate([tr[1] for tr in trs])
        sizes = np.array([len(tr[0]) for tr in trs])
        self._first = np.concatenate([[0], np.cumsum(sizes)[:-1]])
        self._last_seg = self._first + sizes - 2

    def set_time(self, t: float) -> None:
        """Move all ships to simulation time ``t`` [s] (idempotent, no accumulated error)."""
        self.time = t
        self.position = self.p0 + self.v0 * t
        self.velocity = self.v0.copy()
        self.heading = self.course0.copy()
        if self._tk.size:
            tc = np.clip(t, self._t_first, self._t_last)
            q = tc + self._offset
            g = np.searchsorted(self._T, q, side="right") - 1
            g = np.clip(g, self._first, self._last_seg)
            dt = self._T[g + 1] - self._T[g]
            seg = self._XY[g + 1] - self._XY[g]
            w = (q - self._T[g]) / dt
            k = self._tk
            self.position[k] = self._XY[g] + w[:, None] * seg
            self.heading[k] = np.arctan2(seg[:, 1], seg[:, 0])
            moving = (self._t_first <= t) & (t <= self._t_last)
            self.velocity[k] = np.where(moving[:, None], seg / dt[:, None], 0.0)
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

    def segments(self, x: float, y: float, within: float | None = None):
        """Hull edges ``(a, b, owner velocity, owner index)`` seen from (x, y).

        With ``within`` only ships whose bounding circle comes within that distance of (x, y)
        are returned (range culling). :meth:`colav.world.world.World.ship_segments` calls it
        (collision distances and tests); the sensing gathers hull edges from the batched
        core's arrays instead (:meth:`colav.sim.batch.BatchSim.sense`, the same culling).
        """
        v = self.vertices
        if within is not None:
            d = np.hypot(self.position[:, 0] - x, self.position[:, 1] - y)
            idx = np.flatnonzero(d - self.radius < within)
            v = v[idx]
        else:
            idx = np.arange(len(self))
        m = v.shape[1]
        a = v.reshape(-1, 2)
        b = v[:, _next_vertex(m), :].reshape(-1, 2)
        owner = np.repeat(idx, m)
        return a, b, self.velocity[owner], owner

    @classmethod
    def at_state(cls, position, velocity, heading, lengths, beams) -> TargetShips:
        """Ships frozen at one recorded state (positions ``(n, 2)``, velocities over ground
        ``(n, 2)``, headings ``(n,)``): what the replay senses. Their hulls are computed by the
        same arithmetic as the live ships' (:attr:`vertices`)."""
        n = len(np.asarray(lengths).reshape(-1))
        ships = cls(position, heading, np.zeros(n), lengths, beams)
        ships.set_time(0.0)
        ships.position = np.array(position, float).reshape(n, 2)
        ships.heading = np.array(heading, float).reshape(n)
        ships.velocity = np.array(velocity, float).reshape(n, 2)
        ships._vertices = None
        return ships

    def polygon(self, k: int) -> shapely.Polygon:
        return shapely.Polygon(self.vertices[k])


_NEXT_VERTEX: dict[int, np.ndarray] = {}


def _next_vertex(m: int) -> np.ndarray:
    """Index of each hull vertex's successor (``roll(arange(m), -1)``), computed once per m:
    ``np.roll`` on the step's hot path cost ~25 us a step."""
    nxt = _NEXT_VERTEX.get(m)
    if nxt is None:
        nxt = _NEXT_VERTEX[m] = np.roll(np.arange(m), -1)
    return nxt

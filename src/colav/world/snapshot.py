r"""Frozen, read-only views of the world at one instant (what renderers and viewers read).

A :class:`WorldSnapshot` holds plain numpy arrays (marked read-only) and plain Python values;
it keeps no reference to the env, the world or the sensors, so a renderer that draws from it
cannot reach into env internals, and the snapshot stays valid after the env moves on.

Frame: world x north, y east [m]; headings clockwise from north [rad]; ray bearings are
body-frame, positive to starboard. Every field is documented below with its shape and unit.

Two builders:

* :func:`take_snapshot` from live objects (a :class:`~colav.world.world.World` plus the env's
  latest sensor scan, sector pooling, navigation features and reward terms). ``ColavEnv.snapshot``
  calls it.
* :func:`snapshot_from_arrays` from plain arrays (used by :mod:`colav.plotting.video` to replay an
  :class:`~colav.evaluation.records.EpisodeRecord`).

This module imports only numpy and shapely (no gymnasium, no pygame), so it is part of the core.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

import numpy as np
import shapely

from colav.geometry import body_to_world, ship_outline


def _ro(a, dtype=float, shape=None) -> np.ndarray:
    """A read-only copy of ``a`` as a float (or ``dtype``) array, reshaped if asked."""
    out = np.array(a, dtype=dtype, copy=True)
    if shape is not None:
        out = out.reshape(shape)
    out.flags.writeable = False
    return out


@dataclass(frozen=True, eq=False)
class WorldSnapshot:
    """The world at one instant, frozen. Arrays are read-only copies."""

    time: float
    """Simulation time [s]."""
    own_pose: np.ndarray
    """Own ship ``(3,)``: x north [m], y east [m], heading psi [rad]."""
    own_velocity: np.ndarray
    """Own ship body velocity ``(3,)``: surge u [m/s], sway v [m/s], yaw rate r [rad/s]."""
    own_hull: np.ndarray
    """Own-ship hull vertices ``(5, 2)`` in the world frame [m] (true size)."""
    ship_hulls: np.ndarray
    """Target-ship hull vertices ``(n, 5, 2)`` in the world frame [m]."""
    ship_positions: np.ndarray
    """Target-ship centres ``(n, 2)`` [m]."""
    ship_velocities: np.ndarray
    """Target-ship velocities over ground ``(n, 2)`` (north, east) [m/s]."""
    circles: np.ndarray
    """Static circles ``(k, 3)``: x, y, radius [m]."""
    land: tuple = ()
    """Land near the own ship: tuple of exterior rings, each ``(m, 2)`` [m], clipped to a square
    around the own ship (empty when the world has no land)."""
    land_holes: tuple = ()
    """Interior rings (lakes, water inside land) of the clipped land, each ``(m, 2)`` [m]."""
    path: np.ndarray = field(default_factory=lambda: _ro(np.zeros((0, 2))))
    """Reference path sampled along its length ``(M, 2)`` [m]."""
    closest_point: np.ndarray | None = None
    """Closest point on the path ``(2,)`` [m] (None if unknown)."""
    lookahead_point: np.ndarray | None = None
    """Look-ahead point on the path ``(2,)`` [m] (None if unknown)."""
    sensor_range: float = 0.0
    """Rangefinder range S_r [m] (0 if there is no scan)."""
    ray_angles: np.ndarray = field(default_factory=lambda: _ro(np.zeros(0)))
    """Body-frame ray bearings ``(N,)`` [rad], positive to starboard (empty if no scan)."""
    ray_distances: np.ndarray = field(default_factory=lambda: _ro(np.zeros(0)))
    """Distance of each ray's nearest return ``(N,)`` [m]; ``sensor_range`` = no return."""
    ray_sector: np.ndarray = field(default_factory=lambda: _ro(np.zeros(0, int), int))
    """Sector index of each ray ``(N,)`` (0 just port of astern, clockwise)."""
    sector_distance: np.ndarray = field(default_factory=lambda: _ro(np.zeros(0)))
    """Feasibility-pooled distance per sector ``(D,)`` [m]."""
    sector_closeness: np.ndarray = field(default_factory=lambda: _ro(np.zeros(0)))
    """Sector closeness ``clip(1 - d_k / S_r, 0, 1)`` ``(D,)`` [-] (the observation feature)."""
    speed: float = 0.0
    """Own-ship speed over ground ``hypot(u, v)`` [m/s]."""
    cross_track_error: float = float("nan")
    """Signed cross-track error [m], + = starboard of the path (nan if unknown)."""
    progress: float = float("nan")
    """Path progress in [0, 1] (nan if unknown)."""
    reward_terms: Mapping[str, float] = field(default_factory=lambda: MappingProxyType({}))
    """Reward terms of the latest step (read-only mapping; includes ``total`` and ``lam``)."""
    lam: float = float("nan")
    """Weighting lambda of the latest reward (nan if unknown)."""
    colreg: Mapping[str, Any] | None = None
    """COLREG encounter information from the env's latest ``info["colreg"]`` (read-only mapping),
    or None when the env reports none."""
    own_length: float = 0.0
    """Own hull length [m]."""
    own_beam: float = 0.0
    """Own hull beam [m]."""
    attribution: str = ""
    """Credit line of the map data (drawn on the map when not empty)."""

    @property
    def n_ships(self) -> int:
        return int(self.ship_hulls.shape[0])

    @property
    def own_xy(self) -> np.ndarray:
        return self.own_pose[:2]


def _freeze(v):
    if isinstance(v, Mapping):
        return MappingProxyType({str(k): _freeze(x) for k, x in v.items()})
    if isinstance(v, list | tuple):
        return tuple(_freeze(x) for x in v)
    if isinstance(v, np.ndarray):
        return _ro(v, dtype=v.dtype)
    return v


def _freeze_mapping(m) -> Mapping | None:
    """A read-only deep copy of ``m`` (mappings -> mappingproxy, lists -> tuples)."""
    if m is None:
        return None
    if not isinstance(m, Mapping):
        return MappingProxyType({"value": _freeze(m)})
    return _freeze(m)


def map_attribution(region: str | None) -> str:
    """Credit line of the shipped coast data for region ``region`` ("" if none or unknown).

    Looked up lazily in ``colav.data.coast.ATTRIBUTION`` (the coast data's licence requires it on
    every map figure and video)."""
    if not region:
        return ""
    try:
        import importlib

        return str(getattr(importlib.import_module("colav.data.coast"), "ATTRIBUTION", ""))
    except ImportError:
        return ""


def clip_land(geometries, x: float, y: float, radius: float) -> tuple[tuple, tuple]:
    """Exterior and interior rings of ``geometries`` (shapely polygons) within a square of
    half-size ``radius`` [m] around (x, y), as tuples of read-only ``(m, 2)`` arrays."""
    if geometries is None or len(geometries) == 0:
        return (), ()
    box = shapely.box(x - radius, y - radius, x + radius, y + radius)
    geoms = np.asarray(geometries, dtype=object)
    near = shapely.intersects(geoms, box)
    ext, holes = [], []
    for g in geoms[near]:
        c = shapely.intersection(g, box)
        parts = getattr(c, "geoms", [c])
        for p in parts:
            if p.geom_type != "Polygon" or p.is_empty:
                continue
            ext.append(_ro(np.asarray(p.exterior.coords)))
            holes.extend(_ro(np.asarray(r.coords)) for r in p.interiors)
    return tuple(ext), tuple(holes)


def _path_samples(path, spacing: float = 10.0) -> np.ndarray:
    s = np.linspace(0.0, path.length, max(2, int(path.length / spacing) + 1))
    return path.positions(s)


def take_snapshot(world, *, nav=None, lookahead: float | None = None, scan=None,
                  ray_angles=None, sector_index=None, sector_distance=None,
                  sensor_range: float | None = None, reward_terms=None, colreg=None,
                  land_radius: float = 4000.0, attribution: str = "") -> WorldSnapshot:
    """Freeze ``world`` (a :class:`~colav.world.world.World`) and the latest sensing/navigation.

    Args:
        nav: :class:`~colav.guidance.path_following.NavFeatures` (``s``, ``cross_track_error``,
            ``progress``), or None.
        lookahead: look-ahead distance Delta_LA [m] for the look-ahead point.
        scan: :class:`~colav.sensing.rangefinder.RayScan` (``distance`` per ray), or None.
        ray_angles: body-frame bearings ``(N,)`` [rad] of the rays.
        sector_index: sector of each ray ``(N,)``.
        sector_distance: pooled distance per sector ``(D,)`` [m].
        sensor_range: S_r [m].
        reward_terms: mapping of reward-term names to values (``lam`` is read from it).
        colreg: the env's ``info["colreg"]`` (any mapping), or None.
        land_radius: land is clipped to a square of this half-size around the own ship [m].
        attribution: credit line of the map data (see :func:`map_attribution`).
    """
    o = world.own
    ships = world.ships
    n = len(ships)
    c = world.circles
    circles = np.column_stack([c.centers, c.radii]) if len(c) else np.zeros((0, 3))
    land, holes = ((), ())
    if len(world.polygons):
        land, holes = clip_land(world.polygons.geometries, o.x, o.y, land_radius)
    closest = look = None
    cte = progress = float("nan")
    if nav is not None:
        closest = _ro(world.path.position(nav.s))
        if lookahead is not None:
            look = _ro(world.path.position(min(world.path.length, nav.s + lookahead)))
        cte, progress = float(nav.cross_track_error), float(nav.progress)
    terms = dict(reward_terms or {})
    sr = float(sensor_range or 0.0)
    sd = np.zeros(0) if sector_distance is None else np.asarray(sector_distance, float)
    closeness = np.clip(1.0 - sd / sr, 0.0, 1.0) if sr > 0 else np.zeros(len(sd))
    return WorldSnapshot(
        time=float(world.time),
        own_pose=_ro([o.x, o.y, o.psi]),
        own_velocity=_ro([o.u, o.v, o.r]),
        own_hull=_ro(world.own_hull()),
        ship_hulls=_ro(ships.vertices if n else np.zeros((0, 5, 2))),
        ship_positions=_ro(ships.position if n else np.zeros((0, 2))),
        ship_velocities=_ro(ships.velocity if n else np.zeros((0, 2))),
        circles=_ro(circles),
        land=land, land_holes=holes,
        path=_ro(_path_samples(world.path)),
        closest_point=closest, lookahead_point=look,
        sensor_range=sr,
        ray_angles=_ro(np.zeros(0) if ray_angles is None else ray_angles),
        ray_distances=_ro(np.zeros(0) if scan is None else scan.distance),
        ray_sector=_ro(np.zeros(0, int) if sector_index is None else sector_index, int),
        sector_distance=_ro(sd), sector_closeness=_ro(closeness),
        speed=float(math.hypot(o.u, o.v)), cross_track_error=cte, progress=progress,
        reward_terms=MappingProxyType({k: float(v) for k, v in terms.items()}),
        lam=float(terms.get("lam", float("nan"))),
        colreg=_freeze_mapping(colreg),
        own_length=float(world.hull_length), own_beam=float(world.hull_beam),
        attribution=str(attribution or "") if len(world.polygons) else "",
    )


def hull_vertices(x, y, heading, length, beam) -> np.ndarray:
    """Hull polygons ``(n, 5, 2)`` of ships at centres ``(n,)`` x/y with headings/lengths/beams."""
    x, y, h = (np.atleast_1d(np.asarray(v, float)) for v in (x, y, heading))
    L, B = np.atleast_1d(np.asarray(length, float)), np.atleast_1d(np.asarray(beam, float))
    out = np.empty((len(x), 5, 2))
    for k in range(len(x)):
        out[k] = body_to_world(float(h[k]), ship_outline(float(L[k]), float(B[k])))
        out[k] += (x[k], y[k])
    return out


def snapshot_from_arrays(*, time: float, own: np.ndarray, own_length: float, own_beam: float,
                         ship_pos=None, ship_vel=None, ship_heading=None, ship_length=None,
                         ship_beam=None, circles=None, land=(), land_holes=(), path=None,
                         closest_point=None, lookahead_point=None, sensor_range: float = 0.0,
                         ray_angles=None, ray_distances=None, ray_sector=None,
                         sector_distance=None, cross_track_error=float("nan"),
                         progress=float("nan"), reward_terms=None, colreg=None,
                         attribution: str = "") -> WorldSnapshot:
    """A snapshot from plain arrays (e.g. one sample of a recorded episode).

    ``own`` is ``(6,)``: x, y, psi, u, v, r. Ship arrays follow
    :class:`~colav.evaluation.records.EpisodeRecord` (positions ``(n, 2)``, headings ``(n,)``).
    """
    own = np.asarray(own, float)
    n = 0 if ship_pos is None else len(ship_pos)
    hulls = (hull_vertices(ship_pos[:, 0], ship_pos[:, 1], ship_heading, ship_length, ship_beam)
             if n else np.zeros((0, 5, 2)))
    own_hull = hull_vertices(own[0], own[1], own[2], own_length, own_beam)[0]
    sd = np.zeros(0) if sector_distance is None else np.asarray(sector_distance, float)
    sr = float(sensor_range)
    terms = dict(reward_terms or {})
    return WorldSnapshot(
        time=float(time), own_pose=_ro(own[:3]), own_velocity=_ro(own[3:6]),
        own_hull=_ro(own_hull), ship_hulls=_ro(hulls),
        ship_positions=_ro(ship_pos if n else np.zeros((0, 2))),
        ship_velocities=_ro(ship_vel if n else np.zeros((0, 2))),
        circles=_ro(np.zeros((0, 3)) if circles is None else circles, shape=(-1, 3)),
        land=tuple(_ro(r) for r in land), land_holes=tuple(_ro(r) for r in land_holes),
        path=_ro(np.zeros((0, 2)) if path is None else path, shape=(-1, 2)),
        closest_point=None if closest_point is None else _ro(closest_point),
        lookahead_point=None if lookahead_point is None else _ro(lookahead_point),
        sensor_range=sr,
        ray_angles=_ro(np.zeros(0) if ray_angles is None else ray_angles),
        ray_distances=_ro(np.zeros(0) if ray_distances is None else ray_distances),
        ray_sector=_ro(np.zeros(0, int) if ray_sector is None else ray_sector, int),
        sector_distance=_ro(sd),
        sector_closeness=_ro(np.clip(1.0 - sd / sr, 0.0, 1.0) if sr > 0 else np.zeros(len(sd))),
        speed=float(math.hypot(own[3], own[4])), cross_track_error=float(cross_track_error),
        progress=float(progress),
        reward_terms=MappingProxyType({k: float(v) for k, v in terms.items()}),
        lam=float(terms.get("lam", float("nan"))), colreg=_freeze_mapping(colreg),
        own_length=float(own_length), own_beam=float(own_beam), attribution=str(attribution),
    )

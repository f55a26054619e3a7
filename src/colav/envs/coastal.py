r"""Real-coastline scenarios (thesis §4.1.3) and the real-encounter AIS replay.

Trondheim, Ørland-Agdenes, Froan
    Land: OpenStreetMap land polygons (© OpenStreetMap contributors, ODbL), see
    :mod:`colav.data.coast`. Own-ship path: the thesis waypoints (``thesis_frame.json``), smoothed
    by :class:`~colav.world.path.Path` like the training paths, checked to keep ``path_clearance``
    from land; where the thesis path did not, waypoints were inserted (``ADJUSTED_PATHS``,
    documented in ``docs/scenarios-real-world.md``).

    **The traffic is synthetic.** No AIS for these waters may be shipped, so every episode draws
    target ships from the env RNG on traffic lanes that follow the water (routed through the sea
    with a clearance larger than the largest ship's half length, see
    :func:`colav.data.coast.water_route`). Vessel classes (length, beam, speed, lanes) are set
    from public knowledge of the area (sources in ``docs/scenarios-real-world.md``). Ships keep to
    the starboard side of their lane (COLREG Rule 9), sail at constant speed along timed
    waypoint tracks, and ferries shuttle between their quays.

Göteborg replay
    The Danish Maritime Authority sample (STENA JUTLANDICA and TANKSKAR, 2017-07-05): real AIS,
    treated as open water (no coastline, see the AIS PROVENANCE). The own ship follows the path
    one of the two ships sailed; the other is replayed from its AIS track in simulation time.
    Contains data from the Danish Maritime Authority that is used in accordance with the
    conditions for the use of Danish public data.

Every scenario has ``name``, ``map_name`` (shipped region or None), ``synthetic_traffic`` and
``traffic_note`` (the caveat shown on figures and tables).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, replace

import numpy as np

from colav.config import check_bool, check_choice, check_interval, check_range, override
from colav.dynamics.cybership2 import VesselState
from colav.envs.scenarios import MAX_OBJECTS
from colav.registration import entries
from colav.world.obstacles import TargetShips
from colav.world.path import Path
from colav.world.world import World

SYNTHETIC_NOTE = ("synthetic traffic: target ships are drawn from a traffic model, not real AIS "
                  "(no AIS for these waters may be shipped)")
"""Caveat printed on every figure and table of the coastline scenarios."""
OSM_ATTRIBUTION = "© OpenStreetMap contributors (ODbL)"


@dataclass(frozen=True)
class VesselClass:
    """One kind of target ship in a traffic model."""

    name: str
    """Label, e.g. "Hurtigruten" [-]."""
    lanes: tuple
    """Names of the lanes it sails [-]."""
    weight: float
    """Relative frequency among the area's ships [-]."""
    length: tuple
    """Uniform range of length overall [m]."""
    beam_ratio: tuple
    """Uniform range of beam / length [-]."""
    speed: tuple
    """Uniform range of speed through the water [m/s]."""
    shuttle: bool = False
    """Ferry: turns round at the end of its lane (after ``dwell`` s) and sails back."""
    dwell: float = 300.0
    """Time at the quay before a ferry returns [s]."""


@dataclass(frozen=True)
class Lane:
    """A traffic lane: via points (region-local x north, y east [km]) routed through water."""

    name: str
    via: tuple
    """(north_km, east_km) via points; each leg is routed through the water."""
    clearance: float
    """Minimum distance of the lane centre line from land [m]."""
    width: float
    """Ships keep up to this far to starboard of the centre line [m]."""


# -- own-ship paths (UTM 33N easting/northing, m) --------------------------------------------------
# Thesis waypoints (thesis_frame.json); ADJUSTED where the smoothed path came within the
# clearance of land. Inserted waypoints are marked (computed with colav.data.coast.water_route,
# clearance 50 m, from the region's OSM land; see docs/scenarios-real-world.md).
THESIS_PATHS = {
    "froan": ((209800, 7108900), (208100, 7107800), (206800, 7106800), (209400, 7105300),
              (210600, 7107300), (211050, 7107900)),
    "agdenes": ((240800, 7060800), (242270, 7060800), (241170, 7068400), (239170, 7068900),
                (231970, 7066700)),
    "trondheim": ((269250, 7042340), (263090, 7055940)),
}
ADJUSTED_PATHS = {
    "froan": ((209800, 7108900), (209100, 7108660),  # inserted: clears the islet NE of leg 1
              (208100, 7107800), (206800, 7106800),
              (207440, 7106780), (208260, 7106240), (209140, 7106000),  # inserted: leg 3 detour
              (209400, 7105300), (210600, 7107300), (211050, 7107900)),
    "agdenes": THESIS_PATHS["agdenes"],
    "trondheim": THESIS_PATHS["trondheim"],
}


@functools.lru_cache(maxsize=None)
def _region(name):
    from colav.data.coast import load_region

    return load_region(name)


@functools.lru_cache(maxsize=None)
def _own_path(region_name: str, adjusted: bool = True) -> Path:
    reg = _region(region_name)
    table = ADJUSTED_PATHS if adjusted else THESIS_PATHS
    en = np.array(table[region_name], float)
    return Path(reg.frame.from_utm(en[:, 0], en[:, 1]))


LANE_FILE = "traffic_lanes.json"
"""Routed lane centre lines, computed by :func:`route_lanes` and shipped (see docs)."""


def route_lanes(region_name: str, lanes: tuple) -> dict:
    """Route every lane's via points through the water (slow: seconds; done offline)."""
    from colav.data.coast import water_route

    reg = _region(region_name)
    out = {}
    for lane in lanes:
        via = np.array(lane.via, float) * 1000.0
        pts = [via[0]]
        for k, b in enumerate(via[1:]):
            cell = float(np.clip(lane.clearance / 3.0, 15.0, 100.0))
            r = water_route(reg, pts[-1], b, lane.clearance, cell=cell,
                            margin=max(3000.0, 8 * lane.clearance))
            if k == 0:
                pts = [r[0]]  # the first via point may have been snapped off the land
            elif np.hypot(*(r[0] - pts[-1])) > 1e-6:
                raise ValueError(f"{region_name}: lane {lane.name}: via point {k} not in water")
            pts.extend(r[1:])
        out[lane.name] = _dedupe(np.array(pts))
    return out


def _lane_key(lane) -> str:
    return repr((lane.via, lane.clearance))


def write_lane_file(path=None) -> str:
    """Recompute the lane centre lines of all areas and write them as JSON (maintainers)."""
    import json

    from colav.data.locations import PACKAGE_FILES

    doc = {"_about": "Traffic-lane centre lines (x north, y east [m] from the region's SW "
                     "corner) routed through OSM water by colav.envs.coastal.route_lanes. "
                     "Project data derived from OpenStreetMap (ODbL).", "regions": {}}
    for cls in (TrondheimScenario, OrlandAgdenesScenario, FroanScenario):
        lines = route_lanes(cls.map_name, cls.lanes)
        doc["regions"][cls.map_name] = {
            lane.name: {"key": _lane_key(lane), "xy": np.round(lines[lane.name], 1).tolist()}
            for lane in cls.lanes}
    path = path or PACKAGE_FILES / LANE_FILE
    with open(path, "w", encoding="utf-8") as fh:
        json.dump(doc, fh, separators=(",", ":"))
    return str(path)


@functools.lru_cache(maxsize=None)
def _lane_file():
    import json

    from colav.data.locations import data_file

    with open(data_file(LANE_FILE), encoding="utf-8") as fh:
        return json.load(fh)["regions"]


@functools.lru_cache(maxsize=None)
def _lane_geometry(region_name: str, lanes: tuple, max_half_length: float):
    """Centre lines (shipped, or routed if the lane changed) and checked starboard offsets."""
    from colav.data.coast import polyline_clearance

    reg = _region(region_name)
    try:
        shipped = _lane_file().get(region_name, {})
    except FileNotFoundError:
        shipped = {}
    out = {}
    for lane in lanes:
        rec = shipped.get(lane.name)
        if rec is not None and rec["key"] == _lane_key(lane):
            centre = np.array(rec["xy"], float)
        else:
            centre = route_lanes(region_name, (lane,))[lane.name]
        # Starboard offsets for each direction, checked exactly against land.
        offsets = {}
        for direction in (1, -1):
            line = centre if direction == 1 else centre[::-1]
            good = []
            for d in np.linspace(0.0, lane.width, 5):
                cand = _offset_starboard(line, d)
                if polyline_clearance(reg, cand) >= max_half_length + 10.0:
                    good.append(cand)
            if not good:
                raise ValueError(f"{region_name}: lane {lane.name} leaves no room for ships of "
                                 f"half length {max_half_length} m (centre line clearance "
                                 f"{polyline_clearance(reg, centre):.0f} m)")
            offsets[direction] = tuple(good)
        out[lane.name] = (centre, offsets)
    return out


def _dedupe(xy):
    keep = np.r_[True, np.hypot(*np.diff(xy, axis=0).T) > 1.0]
    return xy[keep]


def _offset_starboard(line, d):
    """Polyline shifted ``d`` metres to starboard (right, looking along it) by vertex bisectors."""
    if d == 0.0:
        return line.copy()
    t = np.diff(line, axis=0)
    t /= np.hypot(t[:, 0], t[:, 1])[:, None]
    # starboard normal of a direction (cos a, sin a) in the x-north/y-east frame: (-sin a, cos a)
    n = np.column_stack([-t[:, 1], t[:, 0]])
    nv = np.vstack([n[:1], n[:-1] + n[1:], n[-1:]])
    nv /= np.maximum(np.hypot(nv[:, 0], nv[:, 1]), 1e-9)[:, None]
    cosh = np.ones(len(line))
    cosh[1:-1] = np.maximum(np.einsum("ij,ij->i", nv[1:-1], n[:-1]), 0.5)
    return line + d * nv / cosh[:, None]


def _timed_track(line, s0, speed, horizon, shuttle, dwell):
    """Track ``(times, xy)`` along polyline from arc length ``s0`` at ``speed`` up to
    ``horizon``."""
    seg = np.hypot(*np.diff(line, axis=0).T)
    cum = np.r_[0.0, np.cumsum(seg)]
    L = cum[-1]
    s0 = min(max(s0, 0.0), L - 1.0)
    k = int(np.searchsorted(cum, s0, side="right")) - 1
    w = (s0 - cum[k]) / seg[k]
    p0 = line[k] + w * (line[k + 1] - line[k])
    xy = [p0, *line[k + 1:]]
    d = np.r_[0.0, np.cumsum(np.hypot(*np.diff(np.array(xy), axis=0).T))]
    times = list(d / speed)
    pts = list(xy)
    back = line[::-1]
    fwd = line
    leg = 1
    while shuttle and times[-1] < horizon:
        path = back if leg % 2 else fwd
        t_quay = times[-1] + dwell
        # hold at the quay: repeat the last point a little later (tiny move to keep times strictly
        # increasing and the track polyline unchanged)
        times.append(t_quay)
        pts.append(pts[-1] + 1e-3 * (path[1] - path[0]) / np.hypot(*(path[1] - path[0])))
        dd = np.r_[0.0, np.cumsum(np.hypot(*np.diff(path, axis=0).T))]
        for p, s in zip(path[1:], dd[1:]):
            pts.append(p)
            times.append(t_quay + s / speed)
        leg += 1
    return np.array(times), np.array(pts)


@dataclass(frozen=True)
class CoastalConfig:
    """Options of the coastline scenarios (Trondheim, Ørland-Agdenes, Froan; the env's
    ``scenario_options``)."""

    traffic: bool = True
    """Draw synthetic target ships (False: the coastline only) [-]. Source: colav choice."""
    n_ships: tuple[int, int] | None = None
    """Uniform integer range (low, high) of the number of target ships per episode [-]; an int
    n means (n, n); None: the area's ``n_ships``. Source: the area's traffic model
    (docs/scenarios-real-world.md)."""
    adjusted_path: bool = True
    """Use the own-ship path with the waypoints inserted where the thesis path came within the
    clearance of land (False: the thesis waypoints) [-]. Source: docs/scenarios-real-world.md."""
    start_jitter: float = 15.0
    """The own ship starts U(-a, a) to the side of the path start [m]. Source: colav choice."""
    heading_jitter_deg: float = 10.0
    """The initial heading is the path angle + U(-a, a) [deg]. Source: colav choice."""
    own_nominal_speed: float = 8.0
    """Own-ship speed used to time the aimed ships' meetings [m/s]. Source: colav choice (80 %
    of U_max, as the training sea)."""
    min_start_distance: float = 1000.0
    """Minimum initial distance of a target ship from the own ship [m]. Source: colav choice (as
    the training sea)."""
    horizon: float | None = None
    """Time the target-ship tracks cover [s]; None: max(max_episode_steps, 4000) x step_dt.
    Source: colav choice (ferries shuttle until then)."""

    def __post_init__(self):
        own = "CoastalConfig"
        check_bool(own, "traffic", self.traffic)
        if isinstance(self.n_ships, int) and not isinstance(self.n_ships, bool):
            object.__setattr__(self, "n_ships", (self.n_ships, self.n_ships))
        check_interval(own, "n_ships", self.n_ships, 0, MAX_OBJECTS, integer=True,
                       optional=True)
        if self.n_ships is not None:
            object.__setattr__(self, "n_ships", tuple(self.n_ships))
        check_bool(own, "adjusted_path", self.adjusted_path)
        check_range(own, "start_jitter", self.start_jitter, 0.0, 1000.0, unit="m")
        check_range(own, "heading_jitter_deg", self.heading_jitter_deg, 0.0, 180.0, unit="deg")
        check_range(own, "own_nominal_speed", self.own_nominal_speed, 0.0, 50.0, low_open=True,
                    unit="m/s")
        check_range(own, "min_start_distance", self.min_start_distance, 0.0, unit="m")
        check_range(own, "horizon", self.horizon, 0.0, 1e6, low_open=True, unit="s",
                    optional=True)


class CoastalScenario:
    """Base of the three thesis areas: real coastline, thesis path, synthetic traffic.

    Options: the fields of :class:`CoastalConfig` (strict keys); ``config`` holds them with
    ``n_ships`` and ``horizon`` resolved.
    """

    name = "coastal"
    config_class = CoastalConfig
    uses_traffic = False
    max_episode_steps = 3000
    """Default step limit [-] (per area: Trondheim 3000, Ørland-Agdenes 4000, Froan 2500)."""
    map_name: str = ""
    synthetic_traffic = True
    traffic_note = SYNTHETIC_NOTE
    lanes: tuple = ()
    classes: tuple = ()
    n_ships: tuple = (0, 0)
    """Uniform integer range of the number of target ships per episode [-]."""
    path_clearance: float = 100.0
    """Clearance the own-ship path keeps from land [m] (checked by the tests)."""
    aimed_fraction: float = 0.5
    """Share of ships timed to reach the own-ship path when the own ship does [-]."""

    def __init__(self, env_config=None, **options):
        cfg = override(CoastalConfig(), options)
        if cfg.n_ships is None:
            cfg = replace(cfg, n_ships=tuple(self.n_ships))
        if cfg.horizon is None:
            steps = getattr(env_config, "max_episode_steps", None) or self.max_episode_steps
            dt = env_config.step_dt if env_config is not None else 1.0
            cfg = replace(cfg, horizon=float(max(steps, 4000) * dt))
        self.config = cfg
        self.traffic = cfg.traffic
        self.n_range = cfg.n_ships
        self.adjusted_path = adjusted_path = cfg.adjusted_path
        self.start_jitter = float(cfg.start_jitter)
        self.heading_jitter = math.radians(cfg.heading_jitter_deg)
        self.own_nominal_speed = float(cfg.own_nominal_speed)
        self.min_start_distance = float(cfg.min_start_distance)
        self.horizon = float(cfg.horizon)
        self.region = _region(self.map_name)
        self.path = _own_path(self.map_name, adjusted_path)
        self.max_half_length = max((c.length[1] for c in self.classes), default=0.0) / 2.0
        self._lanes = (_lane_geometry(self.map_name, self.lanes, self.max_half_length)
                       if self.traffic and self.lanes else {})
        self._crossings = {name: self._lane_crossing(c) for name, (c, _) in self._lanes.items()}

    # -- geometry helpers --------------------------------------------------------------------------
    def _lane_crossing(self, centre):
        """(arc length on lane, arc length on own path) of their closest approach."""
        seg = np.hypot(*np.diff(centre, axis=0).T)
        cum = np.r_[0.0, np.cumsum(seg)]
        s_lane = np.linspace(0.0, cum[-1], max(2, int(cum[-1] / 25.0)))
        lane_pts = np.column_stack([np.interp(s_lane, cum, centre[:, 0]),
                                    np.interp(s_lane, cum, centre[:, 1])])
        s_path = np.linspace(0.0, self.path.length, max(2, int(self.path.length / 25.0)))
        path_pts = self.path.positions(s_path)
        d2 = ((lane_pts[:, None, :] - path_pts[None, :, :]) ** 2).sum(-1)
        i, j = np.unravel_index(np.argmin(d2), d2.shape)
        return float(s_lane[i]), float(s_path[j]), float(math.sqrt(d2[i, j]))

    # -- build -------------------------------------------------------------------------------------
    def build(self, rng: np.random.Generator, cfg) -> World:
        path = self.path
        sx, sy = path.start
        a0 = path.angle(0.0)
        lat = rng.uniform(-self.start_jitter, self.start_jitter)
        x0, y0 = sx - math.sin(a0) * lat, sy + math.cos(a0) * lat
        psi0 = a0 + rng.uniform(-self.heading_jitter, self.heading_jitter)
        psi0 = (psi0 + math.pi) % (2 * math.pi) - math.pi
        own = VesselState(x0, y0, psi0, 0.0, 0.0, 0.0)
        ships = self._traffic(rng, x0, y0) if self.traffic else TargetShips.empty()
        return World(path=path, own=own, hull_length=cfg.vessel.hull_length,
                     hull_beam=cfg.vessel.hull_beam, polygons=self.region.land, ships=ships)

    def _traffic(self, rng, x0, y0) -> TargetShips:
        lo, hi = self.n_range
        n = int(rng.integers(lo, hi + 1)) if hi > 0 else 0
        weights = np.array([c.weight for c in self.classes], float)
        weights /= weights.sum()
        lengths, beams, tracks = [], [], []
        tries = 0
        while len(tracks) < n and tries < 20 * max(n, 1):
            tries += 1
            cls = self.classes[int(rng.choice(len(self.classes), p=weights))]
            lane = cls.lanes[int(rng.integers(len(cls.lanes)))]
            direction = 1 if rng.uniform() < 0.5 else -1
            speed = rng.uniform(*cls.speed)
            L = rng.uniform(*cls.length)
            B = L * rng.uniform(*cls.beam_ratio)
            centre, offsets = self._lanes[lane]
            opts = offsets[direction]
            line = opts[int(rng.integers(len(opts)))]
            total = float(np.sum(np.hypot(*np.diff(line, axis=0).T)))
            s_cross_lane, s_cross_path, _ = self._crossings[lane]
            if direction == -1:
                s_cross_lane = total - s_cross_lane
            if rng.uniform() < self.aimed_fraction:
                t_meet = s_cross_path / self.own_nominal_speed
                s0 = s_cross_lane - speed * t_meet + rng.normal(0.0, 500.0)
            else:
                s0 = rng.uniform(0.0, total)
            s0 = min(max(s0, 0.0), total - 1.0)
            times, xy = _timed_track(line, s0, speed, self.horizon, cls.shuttle, cls.dwell)
            if len(times) < 2:
                continue
            if math.hypot(xy[0, 0] - x0, xy[0, 1] - y0) < self.min_start_distance:
                continue
            tracks.append((times, xy))
            lengths.append(L)
            beams.append(B)
        k = len(tracks)
        if k == 0:
            return TargetShips.empty()
        return TargetShips(np.array([t[1][0] for t in tracks]), np.zeros(k), np.zeros(k),
                           lengths, beams, tracks=tracks)


# -- the three thesis areas ------------------------------------------------------------------------
# Lane via points are (north_km, east_km) from the region's SW corner (see the region maps in
# docs/scenarios-real-world.md); place names are approximate.

class TrondheimScenario(CoastalScenario):
    """Trondheim: 14.9 km crossing of the fjord from the Trondheim waterfront to Vanvikan.

    Synthetic traffic: mostly larger vessels crossing the own-ship path along the fjord
    (Hurtigruten, cargo/tankers to Trondheim, Orkanger and the inner-fjord ports), the Flakk-Rørvik
    car ferry and fast passenger catamarans (Trondheim-Brekstad, Trondheim-Vanvikan).
    """

    name = "trondheim"
    max_episode_steps = 3000
    map_name = "trondheim"
    path_clearance = 60.0
    n_ships = (6, 10)
    lanes = (
        Lane("outer-fjord_trondheim", ((21.5, 0.3), (18.0, 9.0), (13.5, 19.0), (10.0, 25.5)),
             300.0, 300.0),
        Lane("outer-fjord_inner-fjord", ((21.0, 0.3), (17.5, 12.0), (15.5, 25.0), (21.5, 39.7)),
             400.0, 400.0),
        Lane("trondheim_inner-fjord", ((10.0, 25.5), (11.5, 33.0), (13.0, 39.7)), 300.0, 300.0),
        Lane("orkanger_outer-fjord", ((0.5, 6.5), (12.0, 6.5), (21.5, 0.3)), 300.0, 200.0),
        Lane("flakk_rorvik", ((10.9, 16.0), (17.6, 14.0)), 150.0, 100.0),
        Lane("trondheim_brekstad", ((9.6, 25.0), (16.0, 12.0), (22.5, 0.3)), 200.0, 200.0),
        Lane("trondheim_vanvikan", ((9.4, 25.2), (21.6, 18.5)), 150.0, 100.0),
    )
    classes = (
        VesselClass("Hurtigruten coastal express", ("outer-fjord_trondheim",), 1.0,
                    (120.0, 140.0), (0.16, 0.18), (6.0, 8.0)),
        VesselClass("cargo ship / tanker", ("outer-fjord_trondheim", "outer-fjord_inner-fjord",
                                            "trondheim_inner-fjord", "orkanger_outer-fjord"),
                    4.0, (70.0, 150.0), (0.14, 0.17), (5.0, 7.0)),
        VesselClass("car ferry Flakk-Rørvik", ("flakk_rorvik",), 1.5, (90.0, 110.0),
                    (0.17, 0.2), (5.5, 6.5), shuttle=True, dwell=420.0),
        VesselClass("fast passenger catamaran", ("trondheim_brekstad", "trondheim_vanvikan"),
                    1.0, (25.0, 35.0), (0.28, 0.33), (12.0, 15.0), shuttle=True, dwell=600.0),
    )


class OrlandAgdenesScenario(CoastalScenario):
    """Ørland-Agdenes: the narrow entrance of the Trondheimsfjord, two-way traffic.

    Synthetic traffic: two-way traffic through the entrance (Hurtigruten, cargo ships, fishing
    vessels, fast passenger catamarans), some of it overtaking (a slower ship with a faster one
    astern on the same lane), and the Brekstad-Valset car ferry crossing the mouth.
    """

    name = "orland_agdenes"
    max_episode_steps = 4000
    map_name = "agdenes"
    path_clearance = 100.0
    n_ships = (6, 10)
    overtaking_probability = 0.6
    lanes = (
        Lane("sea_fjord", ((16.0, 0.3), (15.6, 6.0), (16.1, 12.5), (14.6, 15.9), (10.0, 17.7),
                           (5.0, 18.8), (0.3, 19.5)), 400.0, 350.0),
        Lane("sea_stjornfjord", ((16.0, 0.3), (15.5, 7.0), (17.0, 14.0), (20.0, 21.0),
                                 (22.0, 24.7)), 300.0, 200.0),
        Lane("brekstad_valset", ((18.5, 10.5), (14.6, 14.4)), 150.0, 100.0),
    )
    classes = (
        VesselClass("Hurtigruten coastal express", ("sea_fjord",), 1.0, (120.0, 140.0),
                    (0.16, 0.18), (6.5, 8.0)),
        VesselClass("cargo ship / tanker", ("sea_fjord",), 3.0, (70.0, 150.0), (0.14, 0.17),
                    (5.0, 7.0)),
        VesselClass("fishing vessel", ("sea_fjord", "sea_stjornfjord"), 2.0, (15.0, 40.0),
                    (0.22, 0.28), (3.5, 5.0)),
        VesselClass("fast passenger catamaran", ("sea_fjord",), 0.7, (25.0, 35.0),
                    (0.28, 0.33), (12.0, 15.0)),
        VesselClass("car ferry Brekstad-Valset", ("brekstad_valset",), 1.0, (75.0, 100.0),
                    (0.17, 0.2), (5.0, 6.0), shuttle=True, dwell=600.0),
    )

    def _traffic(self, rng, x0, y0) -> TargetShips:
        base = super()._traffic(rng, x0, y0)
        if rng.uniform() >= self.overtaking_probability:
            return base
        # An overtaking pair on the main lane: slow ship ahead, faster one 1-2 km astern.
        centre, offsets = self._lanes["sea_fjord"]
        direction = 1 if rng.uniform() < 0.5 else -1
        line = offsets[direction][0]
        total = float(np.sum(np.hypot(*np.diff(line, axis=0).T)))
        s_lane, s_path, _ = self._crossings["sea_fjord"]
        if direction == -1:
            s_lane = total - s_lane
        v_slow, v_fast = rng.uniform(3.5, 5.0), rng.uniform(6.5, 8.0)
        t_meet = s_path / self.own_nominal_speed
        s_slow = min(max(s_lane - v_slow * t_meet + rng.normal(0, 300), 0.0), total - 1.0)
        s_fast = max(s_slow - rng.uniform(1000.0, 2000.0), 0.0)
        pos, L, B, tracks = [], [], [], []
        for s0, v, (l_lo, l_hi), br in ((s_slow, v_slow, (20.0, 40.0), 0.25),
                                        (s_fast, v_fast, (90.0, 140.0), 0.16)):
            times, xy = _timed_track(line, s0, v, self.horizon, False, 0.0)
            if len(times) < 2 or math.hypot(xy[0, 0] - x0, xy[0, 1] - y0) < self.min_start_distance:
                return base
            length = rng.uniform(l_lo, l_hi)
            pos.append(xy[0])
            L.append(length)
            B.append(length * br)
            tracks.append((times, xy))
        k0 = len(base)
        return TargetShips(np.vstack([base.p0, pos]), np.zeros(k0 + 2), np.zeros(k0 + 2),
                           np.r_[base.lengths, L], np.r_[base.beams, B],
                           tracks=list(base.tracks) + tracks)


class FroanScenario(CoastalScenario):
    """Froan: the island maze of the Froan/Sørburøy archipelago, light small-vessel traffic.

    Synthetic traffic: a few small vessels (coastal fishing boats, leisure boats, the local
    passenger boat) on leads between the islands, of similar size and speed to the own ship.
    """

    name = "froan"
    max_episode_steps = 2500
    map_name = "froan"
    path_clearance = 30.0
    n_ships = (2, 4)
    lanes = (
        Lane("se-lead_nw-sea", ((9.0, 19.0), (10.3, 14.6), (12.0, 12.4), (15.0, 10.0)),
             40.0, 20.0),
        Lane("inshore-lead", ((6.0, 8.0), (9.5, 13.0), (11.0, 17.0), (15.0, 21.0)),
             50.0, 30.0),
        Lane("sorburoy_ne", ((13.1, 16.3), (14.5, 18.5), (17.0, 21.5)), 40.0, 20.0),
        Lane("sorburoy_sw", ((14.1, 15.2), (12.2, 10.5), (10.0, 7.0)), 40.0, 20.0),
    )
    classes = (
        VesselClass("coastal fishing boat", ("se-lead_nw-sea", "inshore-lead", "sorburoy_ne",
                                             "sorburoy_sw"), 3.0, (8.0, 15.0), (0.3, 0.36),
                    (3.0, 5.0)),
        VesselClass("leisure motor boat", ("se-lead_nw-sea", "inshore-lead", "sorburoy_ne"),
                    2.0, (6.0, 12.0), (0.3, 0.36), (6.0, 10.0)),
        VesselClass("local passenger boat", ("inshore-lead", "sorburoy_sw"), 1.0,
                    (15.0, 25.0), (0.25, 0.3), (7.0, 10.0), shuttle=True, dwell=600.0),
    )


# -- the Göteborg real-encounter replay ------------------------------------------------------------
@dataclass(frozen=True)
class ReplayConfig:
    """Options of :class:`GoteborgReplayScenario` (the env's ``scenario_options``)."""

    own: str = "ferry"
    """Which of the two ships the own ship replaces [-]: "ferry" (STENA JUTLANDICA) or "tanker"
    (TANKSKAR); the other is replayed from its AIS track. Source: DMA AIS sample."""
    align: str = "nominal"
    """Replay clock [-]: "nominal" (the real closest approach happens when an own ship at
    ``own_nominal_speed`` gets there) or "real" (the AIS clock). Source: colav choice."""
    own_nominal_speed: float = 8.0
    """Own-ship speed that times the nominal alignment [m/s]. Source: colav choice (80 % of
    U_max)."""
    time_jitter: float = 30.0
    """The replay is shifted by U(-a, a) each episode [s]. Source: colav choice."""
    start_jitter: float = 15.0
    """The own ship starts U(-a, a) to the side of the path start [m]. Source: colav choice."""
    heading_jitter_deg: float = 10.0
    """The initial heading is the path angle + U(-a, a) [deg]. Source: colav choice."""

    def __post_init__(self):
        own = "ReplayConfig"
        check_choice(own, "own", self.own, ("ferry", "tanker"))
        check_choice(own, "align", self.align, ("nominal", "real"))
        check_range(own, "own_nominal_speed", self.own_nominal_speed, 0.0, 50.0, low_open=True,
                    unit="m/s")
        check_range(own, "time_jitter", self.time_jitter, 0.0, 3600.0, unit="s")
        check_range(own, "start_jitter", self.start_jitter, 0.0, 1000.0, unit="m")
        check_range(own, "heading_jitter_deg", self.heading_jitter_deg, 0.0, 180.0, unit="deg")


class GoteborgReplayScenario:
    """Real close-quarters crossing from DMA AIS (Göta älv, Göteborg, 2017-07-05), open water.

    The own ship follows the path sailed by ``own`` (``"ferry"``: STENA JUTLANDICA, default, or
    ``"tanker"``: TANKSKAR); the other ship is replayed from its AIS track. With
    ``align="nominal"`` the replay clock is shifted so that the real closest approach happens when
    an own ship at ``own_nominal_speed`` along the path reaches the real ship's position at that
    moment (the own ship starts at rest and is faster than the ferry); ``align="real"`` keeps the
    AIS clock. ``time_jitter`` [s] shifts the replay uniformly at random each episode. Options:
    the fields of :class:`ReplayConfig` (strict keys).
    """

    name = "goteborg_replay"
    map_name = None
    synthetic_traffic = False
    traffic_note = ("real AIS replay (Danish Maritime Authority data, Göta älv 2017-07-05), "
                    "treated as open water")
    MMSI = {"ferry": 265410000, "tanker": 265550210}
    config_class = ReplayConfig
    uses_traffic = False
    max_episode_steps = 1500
    """Default step limit [-]."""

    def __init__(self, env_config=None, **options):
        cfg = override(ReplayConfig(), options)
        self.config = cfg
        self.own_name, self.align = cfg.own, cfg.align
        self.own_nominal_speed = float(cfg.own_nominal_speed)
        self.time_jitter = float(cfg.time_jitter)
        self.start_jitter = float(cfg.start_jitter)
        self.heading_jitter = math.radians(cfg.heading_jitter_deg)
        self.path, self.other, self.t0, self.cpa = _replay_data(cfg.own, cfg.align,
                                                                 cfg.own_nominal_speed)

    def build(self, rng: np.random.Generator, cfg) -> World:
        path = self.path
        sx, sy = path.start
        a0 = path.angle(0.0)
        lat = rng.uniform(-self.start_jitter, self.start_jitter)
        psi0 = a0 + rng.uniform(-self.heading_jitter, self.heading_jitter)
        psi0 = (psi0 + math.pi) % (2 * math.pi) - math.pi
        own = VesselState(sx - math.sin(a0) * lat, sy + math.cos(a0) * lat, psi0, 0.0, 0.0, 0.0)
        shift = rng.uniform(-self.time_jitter, self.time_jitter)
        from colav.data.ais import replay_ships

        ships = replay_ships([self.other], self.t0 + shift, default_length=self.other_length)
        return World(path=path, own=own, hull_length=cfg.vessel.hull_length,
                     hull_beam=cfg.vessel.hull_beam, ships=ships)

    @property
    def other_length(self) -> float:
        # No length column in the sample: public particulars, STENA JUTLANDICA 183.7 m
        # (IMO 9125944); TANKSKAR, a small coastal tanker, taken as 75 m (assumption).
        return 183.7 if self.own_name == "tanker" else 75.0


@functools.lru_cache(maxsize=None)
def _replay_data(own: str, align: str, nominal: float):
    from colav.data.ais import clean_tracks, load_ais, sample_file

    rep = load_ais(sample_file("dma"))
    tracks = {tr.mmsi: tr for tr in clean_tracks(rep, max_gap_s=120.0)}
    mine = tracks[GoteborgReplayScenario.MMSI[own]]
    other_id = [m for m in GoteborgReplayScenario.MMSI.values() if m != mine.mmsi][0]
    other = tracks[other_id]
    # Own path: the real track thinned to >= 60 m spacing (AIS jitter would make PCHIP wiggle).
    pts = [mine.xy[0]]
    for p in mine.xy[1:]:
        if np.hypot(*(p - pts[-1])) >= 60.0:
            pts.append(p)
    if np.hypot(*(mine.xy[-1] - pts[-1])) > 1.0:
        pts[-1] = mine.xy[-1]
    path = Path(np.array(pts))
    # Real CPA between the two ships (both interpolated on a common 1 s clock).
    t_lo, t_hi = max(mine.t[0], other.t[0]), min(mine.t[-1], other.t[-1])
    tt = np.arange(t_lo, t_hi, 1.0)
    d = np.hypot(*(mine.position_at(tt) - other.position_at(tt)).T)
    k = int(np.argmin(d))
    t_cpa, d_cpa = float(tt[k]), float(d[k])
    if align == "real":
        t0 = float(mine.t[0])
    else:
        s_cpa = path.closest(*mine.position_at(t_cpa))
        t0 = t_cpa - s_cpa / nominal
    return path, other, t0, {"t_utc": t_cpa, "distance": d_cpa}


SCENARIO_CLASSES = {e.scenario: e.scenario_class for e in entries("coastal", "replay")}
"""Real-world scenario classes by name (``colav evaluate --scenario``; a view of
:data:`colav.registration.REGISTRY`)."""
ENV_OF = {e.scenario: e.env_id for e in entries("coastal", "replay")}
"""Registered env id of each real-world scenario (a view of the registry)."""

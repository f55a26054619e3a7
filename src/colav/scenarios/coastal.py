r"""Real-coastline scenarios (thesis §4.1.3): Trondheim, Ørland-Agdenes, Froan.

Land: OpenStreetMap land polygons (© OpenStreetMap contributors, ODbL), see
:mod:`colav.data.coast`. Own-ship path: the thesis waypoints (``thesis_frame.json``), smoothed by
:class:`~colav.world.path.Path` like the training paths, checked to keep ``path_clearance`` from
land; where the thesis path did not, waypoints were inserted (``ADJUSTED_PATHS``, documented in
``docs/scenarios-real-world.md``).

**The traffic is synthetic.** No AIS for these waters may be shipped, so every episode draws
target ships from the env RNG on traffic lanes that follow the water (routed through the sea with
a clearance larger than the largest ship's half length, :mod:`colav.scenarios.lanes`). The
traffic model of each area (ship counts, lanes, vessel classes: length, beam, speed, lanes) is
data, ``coastal_traffic.json`` (:mod:`colav.data.traffic`), set from public knowledge of the area
(sources in ``docs/scenarios-real-world.md``). Ships keep to the starboard side of their lane
(COLREG Rule 9), sail at constant speed along timed waypoint tracks, and ferries shuttle between
their quays.

Every scenario has ``name``, ``map_name`` (shipped region), ``synthetic_traffic`` and
``traffic_note`` (the caveat shown on figures and tables).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, replace

import numpy as np

from colav.baselines.traffic import check_behaviours, plan_traffic, planner_factory
from colav.config import ConfigError, check_bool, check_interval, check_range, override
from colav.data.traffic import load_traffic_model
from colav.dynamics.cybership2 import VesselState
from colav.scenarios.lanes import _lane_geometry, _region, _timed_track
from colav.scenarios.random_sea import MAX_OBJECTS
from colav.world.obstacles import TargetShips
from colav.world.path import Path
from colav.world.world import World

SYNTHETIC_NOTE = ("synthetic traffic: target ships are drawn from a traffic model, not real AIS "
                  "(no AIS for these waters may be shipped)")
"""Caveat printed on every figure and table of the coastline scenarios."""
OSM_ATTRIBUTION = "© OpenStreetMap contributors (ODbL)"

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


@functools.cache
def _own_path(region_name: str, adjusted: bool = True) -> Path:
    reg = _region(region_name)
    table = ADJUSTED_PATHS if adjusted else THESIS_PATHS
    en = np.array(table[region_name], float)
    return Path(reg.frame.from_utm(en[:, 0], en[:, 1]))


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
    ts_behaviour: str | tuple[str, ...] = "none"
    """Target-ship behaviour [-]: "none" (the synthetic ships sail their timed lane tracks),
    or a planner steering each ship from its own bridge along its track, seeing the other
    vessels and the area's land (:class:`colav.baselines.traffic.PlannedTargetShips`):
    "rules", "sbmpc", "vo" or a "module:Class" planner; one name for every ship, or a list
    with one name per ship in the order drawn, as long as the most ships an episode can have
    (an episode with fewer uses the first entries). Source: colav choice (issue [2.5])."""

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
        object.__setattr__(self, "ts_behaviour",
                           check_behaviours(own, "ts_behaviour", self.ts_behaviour))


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
    path_clearance: float = 100.0
    """Clearance the own-ship path keeps from land [m] (checked by the tests)."""
    aimed_fraction: float = 0.5
    """Share of ships timed to reach the own-ship path when the own ship does [-]."""

    def __init__(self, env_config=None, **options):
        model = load_traffic_model(self.map_name)
        self.traffic_model = model
        """The area's :class:`~colav.data.traffic.TrafficModel` (``coastal_traffic.json``)."""
        self.lanes, self.classes = model.lanes, model.classes
        self.n_ships = model.n_ships
        """Uniform integer range of the number of target ships per episode [-]."""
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
        self.last_params: dict = {}
        self.ts_behaviours = self._check_behaviours(cfg.ts_behaviour)

    @property
    def max_ships(self) -> int:
        """The most target ships an episode can have [-]."""
        return int(self.n_range[1]) if self.traffic and self.lanes else 0

    def _check_behaviours(self, tb) -> list[str] | None:
        """``ts_behaviour`` as one name per possible ship (None: every ship scripted)."""
        names = [tb] if isinstance(tb, str) else list(tb)
        if all(b == "none" for b in names):
            return None
        n = self.max_ships
        if n == 0:
            raise ConfigError(f"CoastalConfig.ts_behaviour {tb!r} needs target ships, but "
                              f"{self.name} has none here (traffic=False, n_ships (0, 0) or no "
                              "lanes)")
        if not isinstance(tb, str) and len(tb) != n:
            raise ConfigError(f"CoastalConfig.ts_behaviour lists {len(tb)} behaviours; "
                              f"{self.name} episodes have up to {n} target ships: give one "
                              f"name, or exactly {n} (in the order drawn; an episode with "
                              "fewer ships uses the first)")
        for k, b in enumerate(names):
            if b != "none":
                planner_factory(b, k)  # a missing planner is an error now, not at reset
        return [tb] * n if isinstance(tb, str) else list(tb)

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
        world = World(path=path, own=own, hull_length=cfg.vessel.hull_length,
                      hull_beam=cfg.vessel.hull_beam, polygons=self.region.land, ships=ships)
        self.last_params = {}
        if self.ts_behaviours is not None and len(ships):
            # no random draw: the same seed gives the same traffic, now steered by planners
            # whose picture includes the area's land (world.polygons)
            names = self.ts_behaviours[:len(ships)]
            plan_traffic(world, names)
            self.last_params = {"ts_behaviour": names}
        return world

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
# Their traffic models (ship counts, lanes, vessel classes) are in coastal_traffic.json: lane via
# points are (north_km, east_km) from the region's SW corner (see the region maps in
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

    @property
    def max_ships(self) -> int:
        """The most target ships an episode can have: the lane traffic and the overtaking
        pair [-]."""
        base = super().max_ships
        pair = self.traffic_model.overtaking_pair
        return base + 2 if self.traffic and pair and pair.get("probability", 0) > 0 else base

    def _traffic(self, rng, x0, y0) -> TargetShips:
        base = super()._traffic(rng, x0, y0)
        pair = self.traffic_model.overtaking_pair
        if rng.uniform() >= pair["probability"]:
            return base
        # An overtaking pair on the main lane: slow ship ahead, faster one 1-2 km astern.
        slow, fast = pair["slow"], pair["fast"]
        centre, offsets = self._lanes[pair["lane"]]
        direction = 1 if rng.uniform() < 0.5 else -1
        line = offsets[direction][0]
        total = float(np.sum(np.hypot(*np.diff(line, axis=0).T)))
        s_lane, s_path, _ = self._crossings[pair["lane"]]
        if direction == -1:
            s_lane = total - s_lane
        v_slow, v_fast = rng.uniform(*slow["speed"]), rng.uniform(*fast["speed"])
        t_meet = s_path / self.own_nominal_speed
        s_slow = min(max(s_lane - v_slow * t_meet + rng.normal(0, pair["position_sd"]), 0.0),
                     total - 1.0)
        s_fast = max(s_slow - rng.uniform(*pair["gap"]), 0.0)
        pos, L, B, tracks = [], [], [], []
        for s0, v, (l_lo, l_hi), br in ((s_slow, v_slow, slow["length"], slow["beam_ratio"]),
                                        (s_fast, v_fast, fast["length"], fast["beam_ratio"])):
            times, xy = _timed_track(line, s0, v, self.horizon, False, 0.0)
            if (len(times) < 2
                    or math.hypot(xy[0, 0] - x0, xy[0, 1] - y0) < self.min_start_distance):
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

r"""The scenario that runs a geometric benchmark case (:class:`colav.suites.cases.Case`).

``gym.make("colav/Suite-v0", scenario_options={"suite": "imazu", "case": "imazu-05"})`` (or
``ColavEnv(scenario="suite_case", ...)``) is the thesis env (dynamics, sensor, observation,
reward) on that case, so every policy runs on it unchanged.

Placement of the ``meet_time`` targets (the standard sets are defined by bearing, aspect, speed
ratio and a common or per-target meeting time, not by a range):

1. each target's course gets ``U(-course_variation, +course_variation)`` from the env RNG
   (its meeting point and time are kept, so it stays on a collision course);
2. with own speed ``U`` along ``c`` from ``p_0`` and target velocity ``v``, the target meets
   the own ship at ``M = p_0 + U c t_m`` and starts at ``M - v t_m`` (plus ``cpa_offset``
   across its track). Every ``t_m`` of the case is multiplied by one factor chosen so that the
   nearest target's hull starts just outside the sensor range: centre range
   ``start_range + target radius`` (``start_range`` default 1550 m, 50 m beyond the
   1500 m sensor), times ``U(1, 1 + range_variation)`` per episode;
3. the whole scene is rotated by ``heading`` about the own start (the outcome must not depend
   on it; the benchmark reports the spread);
4. ``ts_behaviour`` (one name or one per target) lets the targets give way by the rules from
   their own bridges (``"rules"``, ``"sbmpc"``, ``"vo"``:
   :class:`colav.baselines.traffic.PlannedTargetShips`); ``"none"`` (default) keeps the
   case's scripted motion.

The own ship starts at speed ``U`` (default: the vessel's full-thrust speed, 10 m/s) on a
straight path through the latest meeting point and ``after_meeting`` beyond it.
``last_params`` records everything an episode drew, so a single episode can be replayed.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from colav.baselines.traffic import check_behaviours, per_ship, plan_traffic, planner_factory
from colav.colregs.cpa import cpa, straight_line_clearance
from colav.config import ConfigError, check_range, override
from colav.dynamics.cybership2 import VesselModel, VesselState
from colav.geometry import wrap_angle
from colav.sensing.rangefinder import SENSOR_RANGE
from colav.world.obstacles import StaticCircles, StaticPolygons, TargetShips
from colav.world.path import Path
from colav.world.world import World

START_MARGIN = 50.0
"""Default distance [m] by which the nearest target hull starts outside the sensor range."""


@dataclass(frozen=True)
class CaseConfig:
    """Options of :class:`CaseScenario` (the env's ``scenario_options``)."""

    suite: str = "imazu"
    """Suite name (:func:`colav.suites.suite_names`) [-]. Source: colav."""
    case: str = "imazu-01"
    """Case id in that suite [-]. Source: the suite file."""
    heading: float = 0.0
    """Rotation of the whole scene about the own-ship start [deg], + clockwise. Source: colav
    choice (issue [2.4]: every suite at several headings)."""
    course_variation: float = 0.0
    """Half-width of the uniform per-episode variation of each meet-time target's course,
    about its meeting point [deg]. Source: colav choice (0: the source geometry)."""
    range_variation: float = 0.0
    """Per-episode factor U(1, 1 + a) on the meeting times (all start ranges) [-]. Source:
    colav choice."""
    start_range: float = SENSOR_RANGE + START_MARGIN
    """The nearest meet-time target's hull starts this far from the own ship [m]. Source: the
    1500 m sensor range (thesis §4.1.1) + :data:`START_MARGIN`."""
    own_speed: float | None = None
    """Own start speed [m/s]; None: the case's, else the full-thrust speed. Source: colav
    choice."""
    ts_behaviour: str | tuple[str, ...] = "none"
    """Target-ship behaviour [-]: one name for every target or a list, one per target in the
    case's order: "none" (the case's scripted motion), "rules", "sbmpc", "vo" or a
    "module:Class" planner (:class:`colav.baselines.traffic.PlannedTargetShips`). Source:
    colav choice (issue [2.5])."""

    def __post_init__(self):
        own = "CaseConfig"
        object.__setattr__(self, "ts_behaviour",
                           check_behaviours(own, "ts_behaviour", self.ts_behaviour))
        check_range(own, "heading", self.heading, -360.0, 360.0, unit="deg")
        check_range(own, "course_variation", self.course_variation, 0.0, 90.0, unit="deg")
        check_range(own, "range_variation", self.range_variation, 0.0, 10.0)
        check_range(own, "start_range", self.start_range, 0.0, 1e5, low_open=True, unit="m")
        check_range(own, "own_speed", self.own_speed, 0.0, 50.0, low_open=True, unit="m/s",
                    optional=True)


@functools.lru_cache(maxsize=None)
def _find_case(suite: str, case: str):
    from colav.suites import load_suite

    for c in load_suite(suite):
        if c.id == case:
            return c
    ids = [c.id for c in load_suite(suite)]
    raise ConfigError(f"suite {suite!r} has no case {case!r}; valid: {', '.join(ids)}")


def _rot(h: float):
    c, s = math.cos(h), math.sin(h)
    return lambda x, y: (c * x - s * y, s * x + c * y)


class CaseScenario:
    """One geometric case of a benchmark suite (see the module docstring).

    ``CaseScenario(env_config, suite=..., case=..., **options)`` with the fields of
    :class:`CaseConfig`; or ``CaseScenario.of(case, env_config, **options)`` for a
    :class:`~colav.suites.cases.Case` object that is not in a suite file (imported scenarios).
    """

    config_class = CaseConfig
    uses_traffic = False
    max_episode_steps = 3000
    """Fallback step limit [-]; a case's own limit (explicit, or 1.5 x its nominal time + 60 s)
    is set on the env by :func:`colav.suites.make_case_env`."""

    def __init__(self, env_config=None, case_object=None, **options):
        self.config = override(CaseConfig(), options)
        self.case = case_object if case_object is not None else _find_case(self.config.suite,
                                                                            self.config.case)
        if self.case.scenario is not None:
            raise ConfigError(f"case {self.case.key} runs the scenario {self.case.scenario!r}; "
                              "make its env with colav.suites.make_case_env")
        self.name = f"case_{self.case.suite}_{self.case.id}"
        self.synthetic_traffic = self.case.synthetic_traffic
        self.map_name = None
        self.last_params: dict = {}
        self._polygons = StaticPolygons(self.case.polygons) if self.case.polygons else None
        n = len(self.case.targets)
        tb = self.config.ts_behaviour
        if not isinstance(tb, str) and len(tb) != n:
            raise ConfigError(f"CaseConfig.ts_behaviour lists {len(tb)} behaviours; case "
                              f"{self.case.key} has {n} target ships")
        self.ts_behaviours = per_ship(tb, n)
        for k, b in enumerate(self.ts_behaviours):
            if b != "none":
                planner_factory(b, k)  # a missing planner is an error now, not at reset

    @classmethod
    def of(cls, case, env_config=None, **options) -> CaseScenario:
        return cls(env_config, case_object=case, **{"suite": case.suite, "case": case.id,
                                                    **options})

    def own_speed(self, cfg) -> float:
        if self.config.own_speed is not None:
            return float(self.config.own_speed)
        if self.case.own.speed is not None:
            return float(self.case.own.speed)
        return VesselModel(cfg.vessel).top_speed

    def nominal_duration(self, cfg) -> float:
        """Time to sail the reference path at the start speed [s] (rotation/variation free)."""
        path = self._geometry(np.random.default_rng(0), cfg, vary=False)[1]
        return path.length / self.own_speed(cfg)

    def _geometry(self, rng, cfg, vary: bool = True):
        case, cf = self.case, self.config
        U = self.own_speed(cfg)
        o = case.own
        c0 = math.radians(o.course)
        d = np.array([math.cos(c0), math.sin(c0)])
        p0 = np.array([o.x, o.y])
        meet = [t for t in case.targets if t.placement == "meet"]
        dc = [rng.uniform(-cf.course_variation, cf.course_variation) if vary else 0.0
              for _ in meet]
        # the time scale: the nearest meet-time target's hull starts at start_range
        scale = 1.0
        rel = []
        for t, dd in zip(meet, dc):
            V = t.speed if t.speed is not None else t.speed_ratio * U
            psi = math.radians(t.course + dd)
            v = V * np.array([math.cos(psi), math.sin(psi)])
            rel.append((t, psi, V, v))
        if meet:
            need = [(cf.start_range + 0.5 * math.hypot(t.length, t.beam))
                    / max(float(np.hypot(*(U * d - v))) * t.meet_time, 1e-9)
                    for t, psi, V, v in rel]
            scale = max(need)
            if vary and cf.range_variation > 0:
                scale *= rng.uniform(1.0, 1.0 + cf.range_variation)
        pos, course, speed, length, beam, tracks, names = [], [], [], [], [], [], []
        mi = 0
        t_last = 0.0
        for t in case.targets:
            if t.placement == "meet":
                _, psi, V, v = rel[mi]
                mi += 1
                tm = t.meet_time * scale
                t_last = max(t_last, tm)
                m = p0 + U * d * tm
                start = m - v * tm + t.cpa_offset * np.array([-math.sin(psi), math.cos(psi)])
                pos.append(start)
                course.append(psi)
                speed.append(V)
                tracks.append(None)
            elif t.placement == "position":
                pos.append(np.array([t.x, t.y]))
                course.append(math.radians(t.course))
                speed.append(t.speed if t.speed is not None else t.speed_ratio * U)
                tracks.append(None)
            else:
                tr = np.asarray(t.track, float)
                pos.append(tr[0, 1:])
                course.append(0.0)
                speed.append(0.0)
                tracks.append((tr[:, 0], tr[:, 1:]))
                t_last = max(t_last, float(tr[-1, 0]))
            length.append(t.length)
            beam.append(t.beam)
            names.append(t.name)
        if o.path is not None:
            wp = np.asarray(o.path, float)
        else:
            L = max(U * t_last, 1.0) + o.after_meeting
            wp = np.array([p0, p0 + L * d])
        return U, Path(wp), p0, c0, pos, course, speed, length, beam, tracks, scale, dc

    def build(self, rng: np.random.Generator, cfg) -> World:
        case, cf = self.case, self.config
        (U, path, p0, c0, pos, course, speed, length, beam, tracks, scale,
         dc) = self._geometry(rng, cfg)
        h = math.radians(cf.heading)
        R = _rot(h)

        def rp(p):  # rotate about the own start
            x, y = R(p[0] - p0[0], p[1] - p0[1])
            return np.array([x + p0[0], y + p0[1]])

        if h != 0.0:
            path = Path(np.array([rp(q) for q in path.waypoints]))
            pos = [rp(q) for q in pos]
            course = [c + h for c in course]
            tracks = [None if tr is None else (tr[0], np.array([rp(q) for q in tr[1]]))
                      for tr in tracks]
        psi0 = wrap_angle(c0 + h)
        own = VesselState(float(p0[0]), float(p0[1]), psi0, U, 0.0, 0.0)
        n = len(pos)
        ships = (TargetShips(np.array(pos).reshape(n, 2), course, speed, length, beam,
                             tracks=tracks) if n else TargetShips.empty())
        circles = StaticCircles.empty()
        if case.circles:
            cc = np.array(case.circles, float)
            centres = np.array([rp(q) for q in cc[:, :2]])
            circles = StaticCircles(centres, cc[:, 2])
        polygons = StaticPolygons()
        if case.polygons:
            polygons = (self._polygons if h == 0.0 else
                        StaticPolygons([np.array([rp(q) for q in poly]) for poly in case.polygons]))
        world = World(path=path, own=own, hull_length=cfg.vessel.hull_length,
                      hull_beam=cfg.vessel.hull_beam, circles=circles, ships=ships,
                      polygons=polygons)
        if n:
            plan_traffic(world, self.ts_behaviours)
        ov = np.array([U * math.cos(psi0), U * math.sin(psi0)])
        per = []
        for k in range(n):
            if tracks[k] is not None:
                per.append({"placement": "track"})
                continue
            tv = speed[k] * np.array([math.cos(course[k]), math.sin(course[k])])
            rel = pos[k] - p0
            tcpa, dcpa = cpa(rel, tv - ov)
            clear = straight_line_clearance(np.zeros(2), ov, psi0, cfg.vessel.hull_length,
                                            cfg.vessel.hull_beam, rel, tv, course[k], length[k],
                                            beam[k])
            bearing = math.degrees(wrap_angle(math.atan2(rel[1], rel[0]) - psi0))
            per.append({"bearing": bearing, "range": float(np.hypot(*rel)),
                        "course": math.degrees(wrap_angle(course[k] - psi0)),
                        "speed": float(speed[k]), "tcpa_no_action": float(tcpa),
                        "dcpa_no_action": float(dcpa), "clearance_no_action": float(clear)})
        self.last_params = {
            "suite": case.suite, "case": case.id, "heading": cf.heading, "time_scale": scale,
            "course_deltas": [float(v) for v in dc], "own_speed": U,
            "path_length": path.length, "targets": per,
            "dcpa_no_action": min((p["dcpa_no_action"] for p in per if "dcpa_no_action" in p),
                                  default=math.inf),
            "clearance_no_action": min((p["clearance_no_action"] for p in per
                                        if "clearance_no_action" in p), default=math.inf),
        }
        if any(b != "none" for b in self.ts_behaviours):
            self.last_params["ts_behaviour"] = list(self.ts_behaviours)
        return world

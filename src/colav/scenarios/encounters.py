r"""COLREG encounter scenarios (thesis §4.1.2, Table 4.1.1), as data.

Each scenario is one :class:`EncounterSpec`; :class:`EncounterScenario` builds its world on the
training env's dynamics, sensors and observation (it is the same :class:`ColavEnv` with another
scenario), so a trained agent runs unchanged.

Geometry (path frame: the own ship (OS) starts at the origin on a straight path, heading along
it at its full-thrust speed ``U`` = 10 m/s):

* the TS starts at ``start_range`` on relative bearing ``bearing`` (+ starboard) with course
  ``course`` relative to the path (+ clockwise);
* **placed by bearing and meeting point**: the TS is given the speed that brings it to the point
  where its track meets the path at the same time as the OS (constant bearing, DCPA = 0 with no
  action). From ``p0 = t_m (U d - V c)`` (``d`` path direction, ``c`` TS course): ``V t_m =
  -p0_y / sin(course)`` and ``t_m = (p0_x + V t_m cos(course)) / U``. Where the TS sails along
  the path (head-on, overtaking, overtaken) the speed ``ts_speed`` is given instead and
  ``t_m = p0_x / (U - V cos(course))``;
* the path runs from the OS start past the meeting point by ``after_meeting``;
* per episode, the bearing and the course get ``U(-bearing_variation, +bearing_variation)`` and
  ``U(-course_variation, +course_variation)`` (default 5 deg, thesis §4.2.2) from the env RNG;
  1 deg for overtaking and overtaken, where the relative speed is only 4-6 m/s so an angle
  error acts 2-3 times longer; range and TS speed keep their default-geometry values
  (optionally the speed is varied by
  ``U(-speed_variation, +speed_variation)`` relative), so a varied episode need not be a real
  collision risk any more; the scenario records the no-action DCPA in ``last_params``.

Default scenarios (U = 10 m/s, start range 1500 m, TS 200 m x 32 m):

======================  =========  ==========  =========  ==============  ==========  =======
scenario                bearing    TS course   TS speed   meeting point   t meeting   path
======================  =========  ==========  =========  ==============  ==========  =======
``head_on``             0          180         5.00       1000 m          100 s       3000 m
``crossing_starboard``  +30        -90         5.77*      1299 m          130 s       3299 m
``crossing_port``       -50        +70         8.85*      1382 m          138 s       3382 m
``overtaking``          0          0           4.00       2500 m          250 s       4500 m
``overtaken``           180        0           14.00      3750 m          375 s       5750 m
======================  =========  ==========  =========  ==============  ==========  =======

(* derived from the collision-course geometry.) The thesis angles (CCW convention) are
crossing from starboard -30/90 and from port 50/-70; in colav's clockwise convention these are
+30/-90 and -50/+70.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from colav.baselines.traffic import check_behaviours, plan_traffic, planner_factory
from colav.colregs import encounters as enc
from colav.colregs.cpa import cpa, straight_line_clearance
from colav.colregs.presets import get_preset
from colav.config import ConfigError, check_bool, check_choice, check_range, override
from colav.dynamics.cybership2 import VesselModel, VesselState
from colav.geometry import wrap_angle
from colav.registration import entries
from colav.sensing.rangefinder import SENSOR_RANGE
from colav.world.obstacles import TargetShips
from colav.world.path import Path
from colav.world.world import World

MIN_START_RANGE = SENSOR_RANGE
"""The TS starts at least this far from the OS [m]: the default sensor range
(:data:`colav.sensing.rangefinder.SENSOR_RANGE`), so that the agent first sees the TS at the
same range in every encounter."""


@dataclass(frozen=True)
class EncounterSpec:
    """One single-target-ship encounter. Angles in degrees, distances in m, speeds in m/s."""

    name: str
    situation: str
    """The own ship's COLREG situation at the default geometry (colav.colregs.encounters)."""
    bearing: float
    """Initial relative bearing of the TS from the OS, + starboard [deg]."""
    course: float
    """TS course relative to the OS path, + clockwise [deg]."""
    ts_speed: float | None = None
    """TS speed [m/s]; ``None`` = derived from the collision-course geometry."""
    start_range: float = MIN_START_RANGE
    """Initial centre distance [m] (>= MIN_START_RANGE = the 1500 m sensor range; the
    predecessor's 150 units). The TS hull is then inside the sensor range from the first
    step."""
    ts_length: float = 200.0
    """TS length [m]: large, as in the thesis (its 600 m x 300 m boxes were "for visual
    clarity"; 200 m is the largest training-traffic length)."""
    ts_beam: float = 32.0
    """TS beam [m] (L/B = 6.25, a merchant hull)."""
    after_meeting: float = 2000.0
    """Path length beyond the meeting point [m]."""
    variation: float = 5.0
    """Default half-width of the uniform bearing and course variation [deg] (thesis: 5)."""
    description: str = ""


SPECS: dict[str, EncounterSpec] = {
    "head_on": EncounterSpec(
        "head_on", enc.HEAD_ON, 0.0, 180.0, ts_speed=5.0,
        description="TS dead ahead on a reciprocal course (rule 14; thesis Table 4.1.1 0/0)"),
    "crossing_starboard": EncounterSpec(
        "crossing_starboard", enc.CROSSING_GIVE_WAY, 30.0, -90.0,
        description="TS 30 deg to starboard crossing to port; OS gives way (rule 15; thesis "
                    "-30/90 CCW)"),
    "crossing_port": EncounterSpec(
        "crossing_port", enc.CROSSING_STAND_ON, -50.0, 70.0,
        description="TS 50 deg to port crossing to starboard; OS stands on under rule 17, the "
                    "thesis makes it give way (thesis 50/-70 CCW)"),
    "overtaking": EncounterSpec(
        "overtaking", enc.OVERTAKING, 0.0, 0.0, ts_speed=4.0, variation=1.0,
        description="OS overtakes a slower TS dead ahead on the same course (rule 13)"),
    "overtaken": EncounterSpec(
        "overtaken", enc.OVERTAKEN, 180.0, 0.0, ts_speed=14.0, variation=1.0,
        description="a faster TS overtakes the OS from dead astern; OS stands on (rule 17)"),
}

ENV_IDS = {e.scenario: e.env_id for e in entries("encounter")}
"""Registered env id of each encounter name (a view of :data:`colav.registration.REGISTRY`)."""


def meeting_geometry(bearing_deg: float, course_deg: float, start_range: float,
                     own_speed: float, ts_speed: float | None = None):
    """``(ts_speed, t_meet, meeting_distance)`` of the collision course (see module docstring)."""
    b, c = math.radians(bearing_deg), math.radians(course_deg)
    px, py = start_range * math.cos(b), start_range * math.sin(b)
    U = float(own_speed)
    if abs(math.sin(c)) > 1e-9:
        if ts_speed is not None:
            raise ValueError("ts_speed is fixed by the bearing and course of a crossing TS; "
                             "leave it None")
        w = -py / math.sin(c)
        t_m = (px + w * math.cos(c)) / U
        V = w / t_m if t_m > 0 else -1.0
    else:
        if abs(math.sin(b)) > 1e-9:
            raise ValueError("a TS sailing parallel to the path must start on it (bearing 0/180)")
        if ts_speed is None:
            raise ValueError("ts_speed is required when the TS sails along the path")
        V = float(ts_speed)
        den = U - V * math.cos(c)
        t_m = px / den if abs(den) > 1e-9 else -1.0
    if not (t_m > 0 and V > 0):
        raise ValueError(f"no collision course for bearing {bearing_deg} and course {course_deg}")
    return V, t_m, U * t_m


class ReactiveTargetShips(TargetShips):
    """Target ships with a simple COLREG rule-based behaviour (option ``ts_behaviour="colreg"``).

    Each ship judges the situation *from its own bridge* when the OS comes within
    ``detect_range`` (the OS bearing from the TS is ``alpha``, the TS bearing from the OS ``beta``)
    and latches it. As give-way vessel (head-on, crossing with the OS on its starboard side,
    overtaking) it alters ``turn_deg`` to starboard once the range is below ``act_range`` and
    the no-action DCPA below ``safe_distance``; as stand-on vessel it keeps course and speed
    until close quarters (``close_quarters``), then alters to starboard (rule 17(b)/(c)). When the
    range opens (TCPA < 0) it returns to its original course. Course changes are rate limited
    (``turn_rate``); the speed is constant. The ship needs the world (for the OS state), so
    ``set_time`` moves forward step by step (Euler) and must be called with increasing times.
    """

    def __init__(self, *args, preset=None, turn_deg: float = 30.0, turn_rate: float = 1.0,
                 act_range: float = 1200.0, safe_distance: float = 500.0,
                 detect_range: float = SENSOR_RANGE, close_quarters: float = 300.0, **kw):
        self.world = None
        self.judge_preset = get_preset(preset)
        # Own-bridge detection at the 1.5 km sensor range and close quarters at 300 m (30 s at
        # 10 m/s): the ranges of the thesis sensor and the original colav preset, fixed here so
        # that the traffic does not change when the judge's latch range does.
        self.detect_range, self.close_quarters = float(detect_range), float(close_quarters)
        self.turn_deg, self.turn_rate = float(turn_deg), float(turn_rate)
        self.act_range, self.safe_distance = float(act_range), float(safe_distance)
        super().__init__(*args, **kw)

    def _reset_state(self):
        n = len(self.p0)
        self.position = self.p0.copy()
        self.heading = self.course0.copy()
        self.velocity = self.v0.copy()
        self.target_course = self.course0.copy()
        self.role = [None] * n
        self.mode = ["keep"] * n
        self.time = 0.0

    def set_time(self, t: float) -> None:
        if t <= 0.0 or not hasattr(self, "role"):
            self._reset_state()
        elif t < self.time - 1e-9:
            raise ValueError("ReactiveTargetShips can only move forward in time")
        elif t > self.time:
            self._advance(t - self.time)
            self.time = t
        self._rotated = None
        self._vertices = None

    def _advance(self, dt: float) -> None:
        p = self.judge_preset
        own = None if self.world is None else self.world.own
        for k in range(len(self.p0)):
            if own is not None:
                rel = self.position[k] - np.array([own.x, own.y])
                rng = float(np.hypot(*rel))
                ov = np.array(own.velocity)
                tcpa, dcpa = cpa(rel, self.velocity[k] - ov, future=False)
                if self.role[k] is None and rng <= self.detect_range:
                    beta, alpha = enc.bearings(rel, own.psi, self.heading[k])
                    # From the TS's bridge: the OS is at bearing alpha, the TS at beta from it.
                    self.role[k] = enc.classify(float(alpha), float(beta), self.speed0[k],
                                                own.speed, p)
                risk = tcpa > 0 and dcpa < self.safe_distance
                turn = math.radians(self.turn_deg)
                if self.mode[k] == "keep" and self.role[k] is not None and risk:
                    give_way = self.role[k] in enc.GIVE_WAY and rng <= self.act_range
                    close = self.role[k] in enc.STAND_ON and rng <= self.close_quarters
                    if give_way or close:
                        self.mode[k] = "avoid"
                        self.target_course[k] = self.course0[k] + turn
                if self.mode[k] == "avoid" and tcpa < 0:
                    self.mode[k] = "resume"
                    self.target_course[k] = self.course0[k]
            err = wrap_angle(self.target_course[k] - self.heading[k])
            step = math.radians(self.turn_rate) * dt
            h_new = self.heading[k] + min(max(err, -step), step)
            h_mid = 0.5 * (self.heading[k] + h_new)
            self.position[k] = self.position[k] + self.speed0[k] * dt * np.array(
                [math.cos(h_mid), math.sin(h_mid)])
            self.heading[k] = wrap_angle(h_new)
            self.velocity[k] = self.speed0[k] * np.array([math.cos(h_new), math.sin(h_new)])


@dataclass(frozen=True)
class EncounterConfig:
    """Options of :class:`EncounterScenario` (the env's ``scenario_options``). Geometry fields
    left None take the encounter's :class:`EncounterSpec` value; the scenario's ``config``
    holds them resolved."""

    encounter: str = "head_on"
    """Encounter name, a key of :data:`SPECS` [-]. Source: thesis Table 4.1.1. Fixed by the
    scenario names ``head_on``, ``crossing_starboard``, ... (and so by the env ids)."""
    bearing: float | None = None
    """Initial relative bearing of the TS, + starboard [deg]; None: the spec's. Source: thesis
    Table 4.1.1 via :data:`SPECS`."""
    course: float | None = None
    """TS course relative to the path, + clockwise [deg]; None: the spec's. Source: thesis
    Table 4.1.1 via :data:`SPECS`."""
    ts_speed: float | None = None
    """TS speed [m/s]; None: the spec's, which for a crossing TS is None = derived from the
    collision-course geometry. Source: :data:`SPECS`."""
    start_range: float | None = None
    """Initial centre distance [m], at least :data:`MIN_START_RANGE`; None: the spec's.
    Source: :data:`SPECS` (the sensor range)."""
    ts_length: float | None = None
    """TS length [m]; None: the spec's (200 m). Source: :data:`SPECS`."""
    ts_beam: float | None = None
    """TS beam [m]; None: the spec's (32 m). Source: :data:`SPECS`."""
    after_meeting: float | None = None
    """Path length beyond the meeting point [m]; None: the spec's (2000 m). Source:
    :data:`SPECS`."""
    bearing_variation: float | None = None
    """Half-width of the uniform per-episode bearing variation [deg]; None: the spec's
    ``variation`` (5 deg, 1 deg for overtaking/overtaken). Source: thesis §4.2.2."""
    course_variation: float | None = None
    """Half-width of the uniform per-episode course variation [deg]; None: as
    ``bearing_variation``. Source: thesis §4.2.2."""
    speed_variation: float = 0.0
    """Half-width of the uniform relative TS speed variation [-], below 1. Source: colav
    choice (0: the thesis keeps the speed)."""
    path_angle: float = 0.0
    """Rotation of the whole scene about the OS start [deg]. Source: colav choice (the
    curriculum draws it uniformly)."""
    mirror: bool = False
    """Swap port and starboard (negate bearing and course) [-]. Source: colav choice."""
    ts_behaviour: str | tuple[str, ...] = "none"
    """TS behaviour [-]: "none" (constant velocity, the thesis assumption), "colreg"
    (:class:`ReactiveTargetShips`, the simple 30 deg rule), or a planner steering the TS from
    its own bridge (:class:`colav.baselines.traffic.PlannedTargetShips`): "rules", "sbmpc",
    "vo" or a "module:Class" planner; a per-ship list of one name is accepted (and stored as
    that name). Source: colav choice (issue [2.5])."""
    own_speed: float | None = None
    """Own-ship start speed U [m/s]; None: the vessel model's full-thrust top speed (10 m/s).
    Source: colav choice (the TS is placed on a collision course for this speed)."""

    def __post_init__(self):
        own = "EncounterConfig"
        check_choice(own, "encounter", self.encounter, SPECS)
        check_range(own, "bearing", self.bearing, -180.0, 180.0, unit="deg", optional=True)
        check_range(own, "course", self.course, -180.0, 180.0, unit="deg", optional=True)
        check_range(own, "ts_speed", self.ts_speed, 0.0, 50.0, low_open=True, unit="m/s",
                    optional=True)
        check_range(own, "start_range", self.start_range, MIN_START_RANGE, 1e5, unit="m",
                    optional=True)
        for name in ("ts_length", "ts_beam", "after_meeting"):
            check_range(own, name, getattr(self, name), 0.0, 1e5, low_open=True, unit="m",
                        optional=True)
        for name in ("bearing_variation", "course_variation"):
            check_range(own, name, getattr(self, name), 0.0, 180.0, unit="deg", optional=True)
        check_range(own, "speed_variation", self.speed_variation, 0.0, 1.0, high_open=True)
        check_range(own, "path_angle", self.path_angle, -360.0, 360.0, unit="deg")
        check_bool(own, "mirror", self.mirror)
        tb = self.ts_behaviour
        if not isinstance(tb, str) and isinstance(tb, list | tuple) and len(tb) != 1:
            raise ConfigError(f"{own}.ts_behaviour lists {len(tb)} behaviours; an encounter has "
                              f"one target ship (give one name, or a list of one)")
        tb = check_behaviours(own, "ts_behaviour", tb, n=1, extra=("colreg",))
        object.__setattr__(self, "ts_behaviour", tb if isinstance(tb, str) else tb[0])
        check_range(own, "own_speed", self.own_speed, 0.0, 50.0, low_open=True, unit="m/s",
                    optional=True)

    def resolved(self) -> EncounterConfig:
        """This config with every None geometry field replaced by its spec value (own_speed
        stays None when it follows the vessel model)."""
        sp = SPECS[self.encounter]
        fill = {f: getattr(sp, f) for f in _SPEC_FIELDS if getattr(self, f) is None}
        for f in ("bearing_variation", "course_variation"):
            if getattr(self, f) is None:
                fill[f] = sp.variation
        return replace(self, **fill)


_SPEC_FIELDS = ("bearing", "course", "ts_speed", "start_range", "ts_length", "ts_beam",
                "after_meeting")
"""EncounterConfig fields that override the :class:`EncounterSpec`."""


class EncounterScenario:
    """Single-target-ship COLREG encounter (``EncounterScenario(env_config, encounter=...)``).

    Options (all via the env's ``scenario_options``, strict): the fields of
    :class:`EncounterConfig` -- ``encounter`` (a :data:`SPECS` name), the geometry
    ``bearing``, ``course``, ``ts_speed``, ``start_range``, ``ts_length``, ``ts_beam``,
    ``after_meeting`` (default: the spec's), ``bearing_variation`` / ``course_variation``
    [deg] (default: the spec's ``variation``, 5 deg; 1 deg for overtaking/overtaken),
    ``speed_variation`` (relative, default 0), ``path_angle`` [deg] (rotates the whole scene
    about the OS start), ``mirror`` (swap port and starboard), ``ts_behaviour`` (``"none"``:
    constant velocity, the thesis assumption; ``"colreg"``: :class:`ReactiveTargetShips`;
    ``"rules"``, ``"sbmpc"``, ``"vo"``, ``"module:Class"``: a planner on the TS's own bridge,
    :class:`colav.baselines.traffic.PlannedTargetShips`), ``own_speed`` [m/s] (None =
    full-thrust top speed). The own ship starts at speed U on the path.
    """

    synthetic_traffic = True
    map_name = None
    config_class = EncounterConfig
    uses_traffic = False
    max_episode_steps = 1500
    """Default step limit [-]: 4-6 times the time to the meeting point (100-375 s)."""

    def __init__(self, env_config=None, encounter: str | None = None, **options):
        if encounter is not None:
            options["encounter"] = encounter
        cfg = override(EncounterConfig(), options).resolved()
        self.config = cfg
        self.spec = replace(SPECS[cfg.encounter], **{f: getattr(cfg, f) for f in _SPEC_FIELDS})
        self.bearing_variation = float(cfg.bearing_variation)
        self.course_variation = float(cfg.course_variation)
        self.speed_variation = float(cfg.speed_variation)
        self.path_angle, self.mirror = float(cfg.path_angle), bool(cfg.mirror)
        self.ts_behaviour = cfg.ts_behaviour
        if self.ts_behaviour not in ("none", "colreg"):
            planner_factory(self.ts_behaviour, 0)  # a missing planner is an error now
        self.own_speed = cfg.own_speed
        self.name = f"encounter_{self.spec.name}" + ("_mirrored" if self.mirror else "")
        self.last_params: dict = {}
        if env_config is not None:  # an impossible geometry is an error now, not at reset
            try:
                meeting_geometry(self.spec.bearing, self.spec.course, self.spec.start_range,
                                 self._own_speed(env_config), self.spec.ts_speed)
            except ValueError as e:
                raise ConfigError(f"EncounterConfig: {e}") from None

    def _own_speed(self, cfg) -> float:
        if self.own_speed is not None:
            return float(self.own_speed)
        return VesselModel(cfg.vessel).top_speed

    def build(self, rng: np.random.Generator, cfg) -> World:
        sp = self.spec
        U = self._own_speed(cfg)
        V0, t_m, D = meeting_geometry(sp.bearing, sp.course, sp.start_range, U, sp.ts_speed)
        db = rng.uniform(-self.bearing_variation, self.bearing_variation)
        dc = rng.uniform(-self.course_variation, self.course_variation)
        dv = rng.uniform(-self.speed_variation, self.speed_variation)
        sgn = -1.0 if self.mirror else 1.0
        bearing, course = sgn * (sp.bearing + db), sgn * (sp.course + dc)
        V = V0 * (1.0 + dv)
        rot = math.radians(self.path_angle)
        b, c = math.radians(bearing) + rot, math.radians(course) + rot
        p0 = np.array([sp.start_range * math.cos(b), sp.start_range * math.sin(b)])
        L_path = D + sp.after_meeting
        path = Path([[0.0, 0.0], [L_path * math.cos(rot), L_path * math.sin(rot)]])
        own = VesselState(0.0, 0.0, wrap_angle(rot), U, 0.0, 0.0)
        args = ([p0], [c], [V], [sp.ts_length], [sp.ts_beam])
        ships = ReactiveTargetShips(*args) if self.ts_behaviour == "colreg" else TargetShips(*args)
        world = World(path=path, own=own, hull_length=cfg.vessel.hull_length,
                      hull_beam=cfg.vessel.hull_beam, ships=ships)
        if isinstance(ships, ReactiveTargetShips):
            ships.world = world
        elif self.ts_behaviour != "none":
            plan_traffic(world, self.ts_behaviour)
        ov = np.array([U * math.cos(rot), U * math.sin(rot)])
        tv = V * np.array([math.cos(c), math.sin(c)])
        tcpa, dcpa = cpa(p0, tv - ov)
        clear = straight_line_clearance(np.zeros(2), ov, rot, cfg.vessel.hull_length,
                                        cfg.vessel.hull_beam, p0, tv, c, sp.ts_length, sp.ts_beam)
        self.last_params = {
            "encounter": sp.name, "mirror": self.mirror, "path_angle": self.path_angle,
            "bearing": bearing, "course": course, "ts_speed": V, "own_speed": U,
            "start_range": sp.start_range, "meeting_distance": D, "meeting_time": t_m,
            "dcpa_no_action": float(dcpa), "tcpa_no_action": float(tcpa),
            "clearance_no_action": clear, "ts_behaviour": self.ts_behaviour,
        }
        return world

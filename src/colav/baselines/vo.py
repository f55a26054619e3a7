r"""Velocity obstacles with COLREG constraints (Kuwata et al. 2014) as a colav planner.

Y. Kuwata, M. T. Wolf, D. Zarzhitsky, T. L. Huntsberger, "Safe maritime autonomous navigation
with COLREGS, using velocity obstacles", IEEE J. Oceanic Eng. 39(1), 110-119, 2014. The
structure and the defaults follow the public port in colav-simulator
(https://github.com/NTNU-TTO/SFI-AutoShip-COLAV-simulator, ``kuwata_vo.py``, T. Tengesdal;
summarised in colav's standard-suites reference §3), with the defects of that port fixed and
not copied:

* the VO test uses the **relative** velocity ``v - v_TS`` (the port tests the absolute
  candidate velocity, i.e. the target's current footprint as a static obstacle);
* crossing labels from the target's bearing **from the own ship** (a target on the own
  starboard side is the give-way crossing; the port swaps them);
* candidate velocities built from the candidate speed on both axes, angles in one unit
  (radians inside, degrees only in :class:`VOConfig`).

Per plan (every ``replan_interval`` seconds of :class:`VOPolicy`):

1. **Relevant ships** (within ``detect_range``, on AIS): the no-action CPA of the current own
   velocity, of the guidance velocity ``v_g`` or -- during an avoidance -- of ``v_ref`` (2.)
   lies within ``t_max`` with a hull-to-hull DCPA of at most ``d_min`` (so that an overtaken
   ship stays relevant until it is abeam, not only while the own ship heads for it). A
   relevant ship within ``act_range`` is **active** (stand-on ships: 5.) and stays active
   until it is **past** (TCPA <= 0 on the current velocity and on ``v_ref``) and the guidance
   leads clear of it (a straight line on the live LOS course says little about a return to
   the path). None active: follow the guidance (:data:`~colav.baselines.base.KEEP`, the
   live LOS), unless that turns to port of the course kept for a port-side crosser (5.).
2. **Nominal velocity and candidates**: ``v_ref`` = the guidance speed on the course the
   guidance gave when the avoidance began (kept until no ship is active: the live LOS turns
   back to the path as soon as the own ship leaves it and would pull the choice to port);
   candidate courses ``chi_ref + k * heading_step`` within ``+-heading_range``, speeds
   ``0 .. U_g`` (``speed_count`` values).
3. **Situation**, set when the ship first comes within ``detect_range`` (the judge's latch
   range) from the own heading then: Kuwata's labels (``classifier="kuwata"``, in colav's
   names) -- static (speed below ``min_target_speed``), head-on (courses within
   ``head_on_width / 2`` of reciprocal), overtaken (the ship abaft the own beam, bearing
   beyond ``overtaking_angle``), overtaking (the own ship abaft the ship's beam), else
   crossing give-way (the ship on the own starboard side) or crossing stand-on -- or the
   judge's classifier (``classifier="colav"``). **Hysteresis**: the label is kept while the
   ship stays within ``detect_range`` and ``label_memory`` seconds after (a crossing ship
   that has crossed ahead stays a crossing ship, and the own avoidance relabels nothing).
4. **VO**: a candidate is inside ship ``i``'s velocity obstacle when the own centre, moving
   with the relative velocity ``v - v_i`` for ``t_max``, comes within ``R_i`` of the ship's
   centreline (a capsule along its course over its length ``L_i`` with radius
   ``R_i = safety_buffer + B_i / 2 + L_OS / 2``: both hull sizes and the buffer).
5. **COLREG constraints** (Kuwata): with ``p = p_OS - p_i``, ``v = v - v_i``, a candidate is
   in ``V3`` (moving away) if ``p . v > 0``, else in ``V1`` when ``p_N v_E - p_E v_N > 0``
   (the ship would pass on the own starboard side: a port pass of a head-on ship, crossing
   ahead of a starboard crosser). ``V1`` costs ``colregs_cost`` for head-on, crossing
   give-way and overtaking ships. Stand-on ships (crossing stand-on, overtaken) get no
   constraint and **no VO** until the give-way vessel can be seen not to act (rule
   17(a)(ii): range ``<= stand_on_range`` with a no-action hull DCPA below
   ``stand_on_dcpa``) or the own ship is already giving way to another ship. **Rule 17(c)**:
   while a crossing stand-on ship that was a risk of collision when first seen still
   approaches (on the current or the guidance velocity, or its range has not opened
   :data:`FLOOR_OPEN` beyond its smallest), every candidate to port of the course kept for it
   (the own heading when it was first seen, or the course held before an avoidance then in
   progress) costs ``port_cost``, and the return to the guidance waits on that course.
6. **Readily apparent** (rule 8(b); colav's addition, ``apparent_cost = 0`` is Kuwata's
   method): while the own ship gives way and its course over ground has not yet turned
   ``apparent_course`` from ``chi_ref`` (or its speed fallen to half) in this avoidance, a
   candidate whose course differs less than ``apparent_course`` from ``chi_ref``
   and whose speed is above ``(1 - apparent_speed) U_g`` costs ``apparent_cost`` (once made,
   the ship may run parallel on ``chi_ref`` without being pushed back out).
7. Choose ``argmin`` of ``vo_cost * (#VOs hit) + colregs/port/apparent costs +
   (v_ref - v)^T Q (v_ref - v) / U_g^2``, ``Q = weight * diag(along_weight, 1)`` in the frame
   of ``v_ref`` (``along_weight = 1`` is Kuwata's identity; colav's 3 prefers a course
   alteration to a speed change, rule 8(c)); ties go to the faster candidate, then the
   smaller alteration, then starboard. The command is absolute (course, speed).

Land (``Traffic.land``) is not used: colav-simulator's grounding check is commented out, and
the suites this planner is benchmarked on are open water.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from colav.baselines.base import KEEP, Command, PlannerPolicy, ShipState, Traffic
from colav.colregs import encounters as enc
from colav.colregs.presets import get_preset
from colav.config import ConfigError, check_choice, check_range
from colav.geometry import cpa as geometry_cpa
from colav.geometry import wrap_angle
from colav.sensing.rangefinder import SENSOR_RANGE

STATIC = "static"
"""Label of a ship slower than :attr:`VOConfig.min_target_speed` (VO only, no COLREG)."""

KUWATA_LABELS = {enc.HEAD_ON: "HO", enc.CROSSING_GIVE_WAY: "CR_SS",
                 enc.CROSSING_STAND_ON: "CR_PS", enc.OVERTAKING: "OT_ing",
                 enc.OVERTAKEN: "OT_en", STATIC: "static", enc.NONE: "none"}
"""colav situation name -> the label of the colav-simulator port (CR_SS: the target on the own
starboard side, after the fix of its swapped crossing labels)."""


@dataclass(frozen=True)
class VOConfig:
    """Parameters of :class:`VOPlanner` (degrees, metres, seconds)."""

    heading_range: float = 120.0
    """Candidate courses span the guidance course +- this [deg]. Source: colav-simulator
    ``VOParams.heading_set_limits`` [-120, 120] deg; Autosea ``asv_ctrl_vo`` +-120 deg
    (reference §3)."""
    heading_step: float = 2.5
    """Spacing of the candidate courses [deg]. Source: colav-simulator ``VOParams`` 2.5 deg."""
    speed_count: int = 11
    """Number of candidate speeds, evenly from 0 to the guidance speed [-]. Source: colav
    choice (1 m/s at 10 m/s; colav-simulator's 0.5 m/s spacing is added to the current speed,
    the brief asks for 0 .. the guidance speed; 11 keeps the half speed of rule 8(b))."""
    t_max: float = 750.0
    """VO horizon and relevance TCPA limit [s]. Source: colav-simulator ``t_max`` 60 s scaled:
    the 1.5 km sensor range at 2 m/s, the slowest closing speed of DNV's overtaking encounters
    (speed ratio 0.8 at 10 m/s), so every ship that can close within the sensor counts."""
    d_min: float = 351.0
    """Relevance: hull-to-hull no-action DCPA at most this [m]. Source: the judge's rule-7
    risk gate ``r_risk`` = 28 own lengths (``colav.colregs.presets.colav_preset``), so every
    ship the judge holds to be a risk of collision is constrained (colav-simulator: 20 m for
    its 10 m boat)."""
    safety_buffer: float = 200.0
    """Buffer radius of the VO capsule beyond both hulls [m]. Source: the judge's preferred
    passing distance ``r_pref`` = 16 own lengths (colav preset; colav-simulator 15 m for its
    10 m boat)."""
    detect_range: float = 3000.0
    """Ships within this centre range (on AIS) are labelled once relevant; farther ones are
    ignored [m]. Source: the judge's latch range ``r_stage2`` = 300 s x U (colav preset), so
    that the course a stand-on vessel keeps (rule 17(c)) is the judge's."""
    act_range: float = SENSOR_RANGE
    """A relevant ship enters the VO only within this centre range [m]. Source: thesis sensor
    range 1500 m (``colav.sensing.rangefinder.SENSOR_RANGE``; the judge's ``r_early``: an
    action begun there is not late)."""
    vo_cost: float = 1000.0
    """Cost of a candidate inside one ship's VO [-]. Source: colav-simulator
    ``vo_violation_cost`` 1000."""
    colregs_cost: float = 100.0
    """Cost of a V1 candidate for a give-way ship [-]. Source: colav-simulator
    ``colregs_violation_cost`` 100."""
    weight: float = 1.0
    """Cost of a cross-guidance deviation equal to the guidance speed (the deviation is
    measured in units of ``U_g``, so no cost depends on the speed) [-]. Source: colav-simulator
    ``Q`` = identity; normalised so that its cost order (a VO hit 1000 > a COLREG violation
    100 > any deviation) holds at every speed: the largest deviation, full reverse, costs
    ``4 (along_weight + 0) weight`` = 12, where colav-simulator's (m/s)^2 reach 400 at 10 m/s
    and would let a port turn beat a long starboard detour."""
    along_weight: float = 3.0
    """Factor on the cost of the along-guidance part of the deviation (``Q`` = weight x
    diag(along_weight, 1) in the guidance frame; 1 = colav-simulator's identity) [-].
    Source: rule 8(c), alteration of course alone may be the most effective action: with 3 a
    30 deg turn (cost 0.30) is preferred to halving the speed (0.75)."""
    head_on_width: float = 30.0
    """Head-on: courses within half this of reciprocal [deg]. Source: colav-simulator
    ``head_on_width`` 30 deg."""
    overtaking_angle: float = 112.5
    """Overtaking: the overtaken ship sees the other beyond this bearing [deg]. Source: COLREG
    rule 13(b), 22.5 deg abaft the beam (colav-simulator: 112 deg)."""
    label_memory: float = 30.0
    """Hysteresis: a ship keeps its label while within ``detect_range`` and this long after [s].
    Source: colav choice (Kuwata's hysteresis on the situation; colav-simulator re-labels
    every ``t_colregs_update_interval`` 1 s / 20 s, which turns a crossing ship that has
    crossed ahead into an overtaking one)."""
    classifier: str = "kuwata"
    """Situation labels: ``"kuwata"`` (the course-difference and bearing sectors of the
    colav-simulator port, fixed) or ``"colav"`` (the judge's
    :func:`colav.colregs.encounters.classify` with the colav preset: head-on only within 13
    deg of both bearings; ``none`` gets no COLREG term) [-]. Source: reference §3 /
    docs/colregs.md."""
    min_target_speed: float = 0.25
    """Ships slower than this are static obstacles (VO, no COLREG) [m/s]. Source: psbmpc and
    Autosea obstacle speed test 0.25 m/s (reference §2.3)."""
    stand_on_range: float = 1000.0
    """A stand-on ship enters the VO once within this range [m] ... Source: rule 17(a)(ii);
    the judge's ``r_stage3`` = 100 s x U (colav preset)."""
    stand_on_dcpa: float = 200.0
    """... with a no-action hull DCPA below this (the give-way vessel has not acted) [m].
    Source: rule 17(a)(ii); the judge's ``r_pref`` (colav preset)."""
    port_cost: float = 100.0
    """Cost of a port alteration towards a crossing stand-on ship once it is in the VO [-].
    Source: rule 17(c); the magnitude of ``colregs_cost``."""
    apparent_course: float = 30.0
    """A give-way alteration of course of at least this is readily apparent [deg]. Source:
    rule 8(b); Woerner 2016 / the judge's ``course_app`` 30 deg."""
    apparent_speed: float = 0.5
    """... and so is a speed reduction by at least this fraction [-]. Source: rule 8(b); the
    judge's ``speed_app_rel`` (halve the speed)."""
    apparent_cost: float = 1.0
    """Cost of a give-way candidate that is not readily apparent [-]; 0 = Kuwata's method.
    Source: colav choice: above the deviation cost of a 45 deg turn (0.76; 30 deg: 0.30), so
    an apparent alteration that clears the VOs is preferred to a smaller one; far below a
    COLREG violation."""

    def __post_init__(self):
        own = "VOConfig"
        check_range(own, "heading_range", self.heading_range, 0.0, 180.0, unit="deg")
        check_range(own, "heading_step", self.heading_step, 0.0, 90.0, low_open=True,
                    unit="deg")
        check_range(own, "speed_count", self.speed_count, 1, 1000, integer=True)
        for name in ("t_max", "detect_range", "act_range"):
            check_range(own, name, getattr(self, name), 0.0, 1e6, low_open=True,
                        unit="s" if name == "t_max" else "m")
        for name in ("d_min", "safety_buffer", "stand_on_range", "stand_on_dcpa"):
            check_range(own, name, getattr(self, name), 0.0, 1e6, unit="m")
        for name in ("vo_cost", "colregs_cost", "weight", "along_weight", "port_cost",
                     "apparent_cost"):
            check_range(own, name, getattr(self, name), 0.0, 1e9)
        check_range(own, "label_memory", self.label_memory, 0.0, 1e6, unit="s")
        for name in ("head_on_width", "apparent_course"):
            check_range(own, name, getattr(self, name), 0.0, 180.0, unit="deg")
        check_range(own, "overtaking_angle", self.overtaking_angle, 90.0, 180.0, unit="deg")
        check_choice(own, "classifier", self.classifier, ("kuwata", "colav"))
        check_range(own, "min_target_speed", self.min_target_speed, 0.0, 50.0, unit="m/s")
        check_range(own, "apparent_speed", self.apparent_speed, 0.0, 1.0)
        if self.speed_count < 2 and self.apparent_cost > 0:
            raise ConfigError("VOConfig.speed_count must be >= 2 when apparent_cost > 0")


# -- geometry --------------------------------------------------------------------------------
def _cross(a, b):
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def in_velocity_obstacle(rel, w, axis, half_length, radius, horizon):
    """VO membership: does the own centre, at ``rel = p_OS - p_TS`` ``(k, 2)`` and moving with
    the relative velocities ``w = v - v_TS`` ``(n, k, 2)`` for ``horizon`` seconds, come within
    ``radius`` ``(k,)`` of the target centreline (``+-half_length`` ``(k,)`` along the unit
    ``axis`` ``(k, 2)``)? Returns ``(n, k)`` bool.

    In the target's frame (x along its axis) the centreline is ``|x| <= a, y = 0``; the own
    track is the segment ``P0 -> P1 = P0 + w T``. Two plane segments that do not cross are
    closest at an endpoint of one of them, so the distance is 0 where the track crosses the
    centreline, else the least of ``P0`` and ``P1`` to the centreline and of its two ends to
    the track. Where the own ship is already inside ``radius``, the radius is cut to 0.9 of
    the current distance, so the VO still holds every velocity that closes in."""
    rel, w = np.asarray(rel, float), np.asarray(w, float)
    a = np.asarray(half_length, float)
    ca, sa = axis[:, 0], axis[:, 1]
    x0, y0 = ca * rel[:, 0] + sa * rel[:, 1], ca * rel[:, 1] - sa * rel[:, 0]
    dx = (ca * w[..., 0] + sa * w[..., 1]) * horizon
    dy = (ca * w[..., 1] - sa * w[..., 0]) * horizon
    now = np.hypot(np.maximum(np.abs(x0) - a, 0.0), y0)
    r = np.where(now <= radius, 0.9 * now, radius)
    x1, y1 = x0 + dx, y0 + dy
    d = np.minimum(now, np.hypot(np.maximum(np.abs(x1) - a, 0.0), y1))
    dd = dx * dx + dy * dy
    inv = 1.0 / np.where(dd > 0.0, dd, 1.0)
    for end in (-a, a):                                  # the centreline's ends to the track
        s = np.clip(((end - x0) * dx - y0 * dy) * inv, 0.0, 1.0)
        d = np.minimum(d, np.hypot(x0 + s * dx - end, y0 + s * dy))
    sign_change = y0 * y1 < 0.0
    xc = x0 - y0 * dx / np.where(sign_change, dy, 1.0)
    d = np.where(sign_change & (np.abs(xc) <= a), 0.0, d)
    return d <= r


def passing_side(rel, w):
    """Kuwata's sets: ``(V3, V1)`` for ``rel = p_OS - p_TS`` and relative velocities
    ``w = v - v_TS`` (broadcast ``(..., 2)``): V3 moving away (``p . v > 0``), V1 not moving
    away and ``p_N v_E - p_E v_N > 0`` (the target would pass on the own starboard side)."""
    v3 = np.sum(rel * w, axis=-1) > 0.0
    return v3, ~v3 & (_cross(rel, w) > 0.0)


def hull_cpa(rel_ts, v_rel, half_lengths):
    """``(tcpa, hull dcpa)`` for ``rel_ts = p_TS - p_OS`` and ``v_rel = v_TS - v_OS``: the CPA
    of :func:`colav.geometry.cpa` with the two half lengths taken off the centre DCPA (the
    judge's predicted passing distance)."""
    tcpa, dcpa, _ = geometry_cpa(rel_ts, v_rel)
    return tcpa, np.abs(dcpa) - half_lengths


# -- situation --------------------------------------------------------------------------------
def kuwata_situation(beta: float, alpha: float, dpsi: float, ts_speed: float,
                     cfg: VOConfig) -> str:
    """The label of a ship (step 3 of the module docstring) from ``beta`` (its bearing from
    the own ship), ``alpha`` (the own ship's bearing from it) and ``dpsi`` (its course minus
    the own course), all in degrees + starboard, and its speed [m/s]."""
    if ts_speed < cfg.min_target_speed:
        return STATIC
    if abs(dpsi) > 180.0 - 0.5 * cfg.head_on_width:
        return enc.HEAD_ON
    if abs(beta) > cfg.overtaking_angle:
        return enc.OVERTAKEN
    if abs(alpha) > cfg.overtaking_angle:
        return enc.OVERTAKING
    return enc.CROSSING_GIVE_WAY if beta > 0.0 else enc.CROSSING_STAND_ON


# -- the planner ------------------------------------------------------------------------------
FLOOR_TOL = math.radians(2.0)
"""The guidance may stray this far to port of a stand-on vessel's kept course before the
planner holds that course [rad]: the judge's smallest detectable course change
``course_md`` 2 deg (the LOS corrects by fractions of a degree on a straight path)."""

FLOOR_OPEN = 50.0
"""A port-side crosser holds the kept course until it no longer approaches and its range has
opened this far beyond its smallest (a ship running alongside has no clear CPA) [m]. Source:
``TurnAndReturn.open_margin`` (:mod:`colav.policies.scripted`)."""


@dataclass
class _Seen:
    """What a planner remembers of one ship (by index)."""

    label: str
    kept: float
    """Own course to keep for it [rad]: the heading when first seen, or the course held before
    an avoidance then in progress."""
    risky: bool
    """A risk of collision (rule 7) when first seen."""
    seen: float = 0.0
    closest: float = math.inf
    extremis: bool = False
    engaged: bool = False
    """Active in an avoidance and not yet past."""


class VOPlanner:
    """Kuwata's COLREG velocity obstacles (see the module docstring); deterministic, numpy."""

    name = "vo"

    def __init__(self, config: VOConfig | None = None):
        self.config = config or VOConfig()
        c = self.config
        n = int(math.floor(c.heading_range / c.heading_step + 1e-9))
        k = np.arange(1, n + 1, dtype=float)
        # 0, +s, -s, +2s, -2s, ...: among equal costs the smaller alteration, then starboard
        order = np.concatenate([[0.0], np.stack([k, -k], 1).reshape(-1)]) * c.heading_step
        self.offsets = np.radians(order)
        self.fractions = np.linspace(1.0, 0.0, c.speed_count) if c.speed_count > 1 \
            else np.ones(1)
        self._preset = get_preset("colav")
        self.reset()

    def reset(self) -> None:
        self._ships: dict[int, _Seen] = {}     # by ship index
        self._avoid_course: float | None = None
        self._apparent = False                  # an apparent give-way action was made

    def candidates(self, guidance_course: float, guidance_speed: float):
        """``(course (n,), speed (n,), velocity (n, 2))``: speeds slowest last, and at each
        speed the offsets in the order 0, +step, -step, ..."""
        f, o = np.meshgrid(self.fractions, self.offsets, indexing="ij")
        course = guidance_course + o.reshape(-1)
        speed = guidance_speed * f.reshape(-1)
        vel = speed[:, None] * np.stack([np.cos(course), np.sin(course)], -1)
        return course, speed, vel

    def plan(self, t: float, own: ShipState, traffic: Traffic, guidance_course: float,
             guidance_speed: float) -> Command:
        c = self.config
        for i in [i for i, sh in self._ships.items() if t - sh.seen > c.label_memory]:
            del self._ships[i]       # not seen for label_memory seconds: forget it
        if not len(traffic):
            return KEEP
        rel_ts = traffic.position - own.position           # p_TS - p_OS
        rng = np.hypot(rel_ts[:, 0], rel_ts[:, 1])
        seen = rng <= c.detect_range
        if not seen.any():
            self._avoid_course = None
            return KEEP
        idx = np.flatnonzero(seen)
        rel_ts, rng = rel_ts[idx], rng[idx]
        v_ts = traffic.velocity[idx]
        length, beam = traffic.length[idx], traffic.beam[idx]
        half = 0.5 * (own.length + length)
        v_own = own.velocity
        v_ref = guidance_speed * np.array([math.cos(guidance_course),
                                           math.sin(guidance_course)])
        t_cur, d_cur = hull_cpa(rel_ts, v_ts - v_own, half)
        t_ref, d_ref = hull_cpa(rel_ts, v_ts - v_ref, half)
        risk_cur = (t_cur > 0.0) & (t_cur <= c.t_max) & (d_cur <= c.d_min)
        risk_ref = (t_ref > 0.0) & (t_ref <= c.t_max) & (d_ref <= c.d_min)
        relevant = risk_cur | risk_ref

        # situation labels with hysteresis: set from the own heading when a ship first comes
        # within detect_range (the judge's latch), kept while it stays there and after
        psi_own = own.heading if own.heading is not None else own.course
        ts_speed = np.hypot(v_ts[:, 0], v_ts[:, 1])
        ts_course = np.arctan2(v_ts[:, 1], v_ts[:, 0])
        beta, alpha = enc.bearings(rel_ts, psi_own, ts_course)
        held = psi_own if self._avoid_course is None else self._avoid_course
        t_held, d_held = hull_cpa(rel_ts, v_ts - guidance_speed * np.array(
            [math.cos(held), math.sin(held)]), half)
        risk_held = (t_held > 0.0) & (t_held <= c.t_max) & (d_held <= c.d_min)
        if self._avoid_course is not None:   # during an avoidance: until clear of its course
            relevant = relevant | risk_held
        labels, ships = [], []
        for j, i in enumerate(idx):
            sh = self._ships.get(int(i))
            if sh is None:            # first seen: label, course to keep, rule 7
                if c.classifier == "colav" and ts_speed[j] >= c.min_target_speed:
                    lab = enc.classify(float(beta[j]), float(alpha[j]), own.speed,
                                       float(ts_speed[j]), self._preset)
                else:
                    lab = kuwata_situation(
                        math.degrees(beta[j]), math.degrees(alpha[j]),
                        math.degrees(wrap_angle(ts_course[j] - psi_own)), float(ts_speed[j]),
                        c)
                sh = self._ships[int(i)] = _Seen(lab, kept=held,
                                                 risky=bool(relevant[j] or risk_held[j]))
            sh.seen, sh.closest = t, min(sh.closest, float(rng[j]))
            if sh.engaged and t_cur[j] <= 0.0 and t_held[j] <= 0.0 and not risk_ref[j]:
                sh.engaged = False    # past (on the current and the held course) and clear
            ships.append(sh)
            labels.append(sh.label if relevant[j] or sh.engaged else None)
        give_way = np.array([lab in enc.GIVE_WAY for lab in labels], bool)
        stand_on = np.array([lab in enc.STAND_ON for lab in labels], bool)
        for j, sh in enumerate(ships):   # rule 17(a)(ii): the give-way vessel is seen not to act
            if stand_on[j] and rng[j] <= c.stand_on_range and risk_cur[j] \
                    and d_cur[j] < c.stand_on_dcpa:
                sh.extremis = True
        extremis = np.array([sh.extremis for sh in ships], bool)
        near = rng <= c.act_range
        acting = (give_way & near).any()
        engaged = np.array([sh.engaged for sh in ships], bool)
        active = (relevant & near & (~stand_on | extremis | acting)) | engaged
        for j in np.flatnonzero(active):
            ships[j].engaged = True
        # rule 17(c): no course to port of the one held when a port-side crosser that was a
        # risk then was first seen, while it still approaches (the course a stand-on vessel
        # keeps; the judge's reference course and rule-7 gate)
        floors = [sh.kept for j, sh in enumerate(ships)
                  if sh.label == enc.CROSSING_STAND_ON and sh.risky
                  and (t_cur[j] > 0.0 or t_ref[j] > 0.0 or rng[j] < sh.closest + FLOOR_OPEN)]
        info = {"labels": self._label_info(idx, labels)}
        if not active.any():
            self._avoid_course = None
            lowest = max((wrap_angle(f - guidance_course) for f in floors), default=0.0)
            if lowest > FLOOR_TOL:   # the guidance turns to port of it: keep that course
                return Command(float(wrap_angle(guidance_course + lowest)), guidance_speed,
                               relative=False, info=info)
            return Command(0.0, 1.0, info=info)
        if self._avoid_course is None:   # the course held when the encounter began
            self._avoid_course = float(guidance_course)
            self._apparent = False
        chi_n = self._avoid_course
        u_n = np.array([math.cos(chi_n), math.sin(chi_n)])
        v_nom = guidance_speed * u_n

        course, speed, vel = self.candidates(chi_n, guidance_speed)
        a = np.flatnonzero(active)
        rel = -rel_ts[a]                                    # p_OS - p_TS
        w = vel[:, None, :] - v_ts[a][None]                  # (n, k, 2)
        axis = np.stack([np.cos(ts_course[a]), np.sin(ts_course[a])], -1)
        radius = c.safety_buffer + 0.5 * beam[a] + 0.5 * own.length
        inside = in_velocity_obstacle(rel, w, axis, 0.5 * length[a], radius, c.t_max)
        _, v1 = passing_side(rel[None], w)
        cost = c.vo_cost * inside.sum(1)
        cost = cost + c.colregs_cost * (v1 & give_way[a][None]).sum(1)
        for f in floors:
            cost = cost + c.port_cost * (wrap_angle(course - f) < -1e-9)
        a_chi = math.radians(c.apparent_course) - math.radians(1.0)   # 1 deg of controller lag
        a_u = (1.0 - c.apparent_speed) * guidance_speed + 1e-9
        self._apparent = self._apparent or bool(   # made: the own course or speed shows it
            acting and (abs(wrap_angle(own.course - chi_n)) >= a_chi or own.speed <= a_u))
        apparent = (np.abs(wrap_angle(course - chi_n)) >= a_chi) | (speed <= a_u)
        if acting and not self._apparent:     # rule 8(b), until an apparent action is made
            cost = cost + c.apparent_cost * ~apparent
        dev = (vel - v_nom) / max(guidance_speed, 1e-6)
        along, cross = dev @ u_n, _cross(u_n, dev)
        cost = cost + c.weight * (c.along_weight * along * along + cross * cross)
        best = int(np.argmin(cost))
        info.update(cost=float(cost[best]), vo_hits=int(inside[best].sum()),
                    active=[int(idx[j]) for j in a])
        return Command(float(wrap_angle(course[best])), float(speed[best]), relative=False,
                       info=info)

    @staticmethod
    def _label_info(idx, labels) -> dict:
        return {int(i): KUWATA_LABELS[lab] for i, lab in zip(idx, labels) if lab is not None}


class VOPolicy(PlannerPolicy):
    """The VO planner as an own-ship policy (``--policy colav.baselines.vo:VOPolicy``): LOS on
    the env path, a new plan every second (colav-simulator ``planning_frequency`` 1 Hz),
    :class:`~colav.baselines.base.CourseSpeedController` on the real dynamics."""

    def __init__(self, config: VOConfig | None = None, replan_interval: float = 1.0):
        super().__init__(VOPlanner(config), replan_interval=replan_interval, name="vo")

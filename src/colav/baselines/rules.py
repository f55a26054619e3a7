r"""A COLREG rule state machine: the simple reference planner and cheap rule-following traffic.

It generalises :class:`colav.scenarios.encounters.ReactiveTargetShips` (a fixed 30 deg turn
for one ship) to any number of vessels, a computed alteration and rule 17 as the judge reads
it (docs/colregs.md). Per vessel, from the planner's own bridge:

1. **Role.** When a vessel first comes within ``detect_range`` (on AIS) its situation is
   classified from this bridge by :func:`colav.colregs.encounters.classify` with the
   thresholds of the judge's preset ``preset`` (the own ship's heading, the vessel's course
   over ground) and **latched** for the episode, with the own course at that moment (the
   course a stand-on vessel keeps; during an alteration for another vessel, the course held
   before it) and whether it is a risk of collision then (rule 7, on the current, the
   guidance or that course's velocity).
2. **Give-way** (head-on, crossing with the other on the starboard side, overtaking; rules 13,
   14, 15, 16): once the no-action passing distance (both keep course and speed; hull to hull)
   is below ``risk_distance`` with ``0 < TCPA <= t_max`` (rule 7) and the vessel is within
   ``act_range``, the planner's ship **alters to
   starboard** by the least offset from the course it was holding that opens the predicted
   hull-to-hull passing distance of every approaching vessel to ``safe_distance`` -- at least
   ``min_alteration`` (rule 8(b), readily apparent) and at most ``max_alteration``; a
   head-on vessel must pass port to port and a starboard crosser astern (rule 15). Where no
   starboard turn at full speed clears, the speed is cut (``speed_factors``; halving is
   readily apparent, rule 8(e)). The alteration is **held** (never reduced or sped up; it
   grows where a vessel manoeuvres) until the course held before it passes every vessel
   outside ``risk_distance``: then the vessel runs **parallel** on that course (an overtaker
   keeps its lateral offset) until every vessel it acts for is **past and clear**: TCPA < 0
   on the current and on the held course (the vessel is abaft the beam, the range opening)
   and the guidance no longer leads into a risk of collision with it (within
   ``risk_distance``, the threshold that started the duty, so that the two tests cannot
   alternate); then the guidance is resumed.
3. **Stand-on** (crossing with the other on the port side, being overtaken; rule 17): keep
   course and speed (the guidance) until the give-way vessel can be seen not to act --
   within ``stand_on_range`` with a predicted hull-to-hull passing distance below
   ``stand_on_dcpa`` (17(a)(ii), the judge's reading) -- then act as in 2., which only ever
   turns to starboard. **Rule 17(c)**: while a crossing vessel on the port side that was a
   risk of collision when its role was latched still approaches (on the current or the
   guidance velocity, or its range has not yet opened :data:`FLOOR_OPEN` beyond its
   smallest), no course to port of the one held
   when its role was latched is commanded -- neither by an alteration nor by the return to
   the guidance (which then waits on that course until the vessel is past). A vessel of role
   ``none`` with a risk as in 17(a)(ii) is treated as a stand-on one (rule 2, good
   seamanship).
4. **Several vessels**: every vessel with a duty is avoided at once by one starboard
   alteration (give-way duties dominate: the turn a stand-on vessel would not make alone is
   made for the give-way one, which the judge excuses), and no alteration may lead within
   ``safe_distance`` of any approaching vessel.

Deterministic (no randomness); numpy only. The commands are absolute (course, speed).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from colav.baselines.base import KEEP, Command, PlannerPolicy, ShipState, Traffic
from colav.baselines.vo import FLOOR_OPEN, FLOOR_TOL, hull_cpa, passing_side
from colav.colregs import encounters as enc
from colav.colregs.presets import get_preset
from colav.config import ConfigError, check_range
from colav.geometry import wrap_angle
from colav.sensing.rangefinder import SENSOR_RANGE

WATCH, AVOID = "watch", "avoid"
"""Per-vessel modes: no duty now / an alteration is held for it."""

@dataclass(frozen=True)
class RulesConfig:
    """Parameters of :class:`RulesPlanner` (degrees, metres, seconds)."""

    detect_range: float = 3000.0
    """A vessel's role is latched when it first comes within this centre range (on AIS) [m].
    Source: the judge's latch range ``r_stage2`` = 300 s x U (colav preset), so that the role
    and the course a stand-on vessel must keep (rule 17(c) below) are the judge's."""
    act_range: float = SENSOR_RANGE
    """A give-way action begins only once the vessel is within this centre range [m]. Source:
    thesis sensor range 1500 m (``ReactiveTargetShips.detect_range``; the judge's
    ``r_early``: an action begun there is not late)."""
    risk_distance: float = 351.0
    """Rule 7: a give-way duty arises when the no-action hull-to-hull passing distance is below
    this [m]. Source: the judge's risk gate ``r_risk`` = 28 own lengths (colav preset)."""
    t_max: float = 1200.0
    """... and the no-action TCPA is in (0, t_max] [s]. Source: the judge's ``t_risk``."""
    safe_distance: float = 250.0
    """The alteration opens the predicted hull-to-hull passing distance to this [m]. Source:
    the judge's preferred passing distance ``r_pref`` (200 m) plus 50 m for the predicted
    straight-line pass the turn itself delays (colav choice)."""
    min_alteration: float = 30.0
    """Smallest course alteration of a give-way action [deg]. Source: rule 8(b), readily
    apparent; Woerner 2016 / the judge's ``course_app`` 30 deg."""
    max_alteration: float = 90.0
    """Largest course alteration [deg]. Source: the largest SB-MPC course offset, 90 deg
    (Johansen et al. 2016; reference §2.2)."""
    alteration_step: float = 2.0
    """Resolution of the computed alteration [deg]. Source: colav choice."""
    speed_factors: tuple = (1.0, 0.5, 0.25, 0.0)
    """Speeds tried, as factors on the guidance speed, fastest first [-]. Source: the SB-MPC
    speed factors {1, 0.5, 0} (reference §2.2) and a quarter speed."""
    stand_on_range: float = 1000.0
    """A stand-on vessel acts once within this range ... [m]. Source: rule 17(a)(ii); the
    judge's ``r_stage3`` = 100 s x U (colav preset)."""
    stand_on_dcpa: float = 200.0
    """... with the predicted hull-to-hull passing distance below this (the give-way vessel
    has not acted) [m]. Source: rule 17(a)(ii); the judge's ``r_pref`` (colav preset)."""
    preset: str = "colav"
    """Judge preset whose classification thresholds assign the roles [-]. Source:
    :mod:`colav.colregs.presets`."""

    def __post_init__(self):
        own = "RulesConfig"
        for name in ("detect_range", "act_range", "safe_distance", "t_max"):
            check_range(own, name, getattr(self, name), 0.0, 1e6, low_open=True,
                        unit="s" if name == "t_max" else "m")
        for name in ("risk_distance", "stand_on_range", "stand_on_dcpa"):
            check_range(own, name, getattr(self, name), 0.0, 1e6, unit="m")
        check_range(own, "min_alteration", self.min_alteration, 0.0, 180.0, unit="deg")
        check_range(own, "max_alteration", self.max_alteration, self.min_alteration, 180.0,
                    unit="deg")
        check_range(own, "alteration_step", self.alteration_step, 0.0, 90.0, low_open=True,
                    unit="deg")
        f = self.speed_factors
        if not (isinstance(f, tuple | list) and len(f) and all(
                isinstance(x, int | float) and 0.0 <= x <= 1.0 for x in f)
                and list(f) == sorted(f, reverse=True) and f[0] == 1.0):
            raise ConfigError("RulesConfig.speed_factors must be factors in [0, 1], fastest "
                              f"first and starting at 1.0 [-], got {f!r}")
        get_preset(self.preset)


def crosses_ahead(rel_ts, w, ts_course):
    """Would the own ship, at ``rel_ts = p_TS - p_OS`` ``(..., 2)`` and moving with the
    relative velocity ``w = v_OS - v_TS``, cross the other vessel's course line ahead of its
    centre in the future? (Own position in the other's frame ``r(t) = -rel_ts + w t``; the
    line is crossed at ``t* = -(r0 x u) / (w x u)``, ahead when ``r(t*) . u > 0``.)"""
    u = np.stack([np.cos(ts_course), np.sin(ts_course)], -1)
    r0 = -np.asarray(rel_ts, float)
    cr = r0[..., 0] * u[..., 1] - r0[..., 1] * u[..., 0]
    cw = w[..., 0] * u[..., 1] - w[..., 1] * u[..., 0]
    moving = np.abs(cw) > 1e-9
    t_star = np.where(moving, -cr / np.where(moving, cw, 1.0), -1.0)
    along = np.sum((r0 + w * t_star[..., None]) * u, axis=-1)
    return moving & (t_star > 0.0) & (along > 0.0)


class RulesPlanner:
    """The COLREG rule state machine of the module docstring."""

    name = "rules"

    def __init__(self, config: RulesConfig | None = None):
        self.config = c = config or RulesConfig()
        self.preset = get_preset(c.preset)
        n = int(math.floor((c.max_alteration + 1e-9) / c.alteration_step))
        deltas = np.arange(n + 1) * c.alteration_step
        if deltas[-1] < c.max_alteration - 1e-9:
            deltas = np.append(deltas, c.max_alteration)
        f, d = np.meshgrid(np.asarray(c.speed_factors, float), np.radians(deltas),
                           indexing="ij")
        self.factors, self.deltas = f.reshape(-1), d.reshape(-1)   # fastest, smallest first
        # the stand-on order: least velocity change |v - v_held|^2 (Kuwata's identity Q): half
        # speed (0.25) just before a 30 deg turn (0.27), a stop (1) with a 60 deg one
        dev = ((1.0 - self.factors * np.cos(self.deltas)) ** 2
               + (self.factors * np.sin(self.deltas)) ** 2)
        self.stand_on_order = np.argsort(dev, kind="stable")
        self.reset()

    def reset(self) -> None:
        self.roles: list = []
        self.modes: list = []
        self.kept: list = []                   # own course when the role was latched [rad]
        self.risky: list = []                  # rule 7 held when the role was latched
        self.closest: list = []                # smallest centre range so far [m]
        self._course: float | None = None      # the course held when the alteration began
        self._delta, self._factor = 0.0, 1.0

    def _resize(self, k: int) -> None:
        if len(self.roles) != k:
            self.roles, self.modes = [None] * k, [WATCH] * k
            self.kept, self.risky, self.closest = [0.0] * k, [False] * k, [math.inf] * k

    def plan(self, t: float, own: ShipState, traffic: Traffic, guidance_course: float,
             guidance_speed: float) -> Command:
        c = self.config
        k = len(traffic)
        self._resize(k)
        if not k:
            return self._resume()
        rel_ts = traffic.position - own.position            # p_TS - p_OS
        rng = np.hypot(rel_ts[:, 0], rel_ts[:, 1])
        v_ts = traffic.velocity
        ts_speed = np.hypot(v_ts[:, 0], v_ts[:, 1])
        ts_course = traffic.heading
        half = 0.5 * (own.length + traffic.length)

        def unit(chi):
            return np.array([math.cos(chi), math.sin(chi)])

        tc_ref, dh_ref = hull_cpa(rel_ts, v_ts - guidance_speed * unit(guidance_course), half)
        tc_cur, dh_cur = hull_cpa(rel_ts, v_ts - own.velocity, half)
        held_course = guidance_course if self._course is None else self._course
        tc_org, _ = hull_cpa(rel_ts, v_ts - guidance_speed * unit(held_course), half)
        psi = own.heading if own.heading is not None else own.course
        beta, alpha = enc.bearings(rel_ts, psi, ts_course)
        clear = max(c.risk_distance, c.safe_distance)
        for i in range(k):
            if self.roles[i] is None and rng[i] <= c.detect_range:
                self.roles[i] = enc.classify(float(beta[i]), float(alpha[i]), own.speed,
                                             float(ts_speed[i]), self.preset)
                # latched during an alteration for another vessel: the course held before it
                # (where the judge's latch moves back to) is the one to keep
                self.kept[i] = own.course if self._course is None else self._course
                tk, dk = hull_cpa(rel_ts[i], v_ts[i] - guidance_speed * unit(self.kept[i]),
                                  half[i])
                self.risky[i] = bool(any(0.0 < tt <= c.t_max and dd < c.risk_distance
                                         for tt, dd in ((tc_cur[i], dh_cur[i]),
                                                        (tc_ref[i], dh_ref[i]), (tk, dk))))
            role = self.roles[i]
            if role is None:
                continue
            if self.modes[i] == WATCH:
                if role in enc.GIVE_WAY:     # rules 7, 16
                    duty = (rng[i] <= c.act_range and 0.0 < tc_ref[i] <= c.t_max
                            and dh_ref[i] < c.risk_distance)
                else:                        # rule 17(a)(ii): the give-way vessel fails
                    duty = (rng[i] <= c.stand_on_range and tc_cur[i] > 0.0
                            and dh_cur[i] < c.stand_on_dcpa)
                if duty:
                    self.modes[i] = AVOID
            elif (tc_cur[i] <= 0.0 and tc_org[i] <= 0.0
                  and not (tc_ref[i] > 0.0 and dh_ref[i] < clear)):
                self.modes[i] = WATCH        # past and clear
        avoid = np.array([m == AVOID for m in self.modes], bool)
        # rule 17(c): no port turn while a port-side crosser that was a risk of collision when
        # its role was latched still approaches -- no course to port of the one held then (the
        # judge's reference course and rule-7 gate)
        self.closest = [min(a, float(b)) for a, b in zip(self.closest, rng)]
        floors = [self.kept[i] for i in range(k) if self.roles[i] == enc.CROSSING_STAND_ON
                  and self.risky[i] and rng[i] <= c.detect_range
                  and ((tc_cur[i] > 0.0 or tc_ref[i] > 0.0)
                       or rng[i] < self.closest[i] + FLOOR_OPEN)]
        floor = (guidance_course + max(wrap_angle(f - guidance_course) for f in floors)
                 if floors else None)
        if not avoid.any():
            keep = self._resume()
            if floor is not None and wrap_angle(guidance_course - floor) < -FLOOR_TOL:
                return Command(float(wrap_angle(floor)), guidance_speed, relative=False,
                               info={**keep.info, "floor": True})
            return keep
        if self._course is None:
            self._course = float(own.course)     # the course it is on
            self._delta, self._factor = 0.0, 1.0

        # candidate alterations: starboard only, from the course held; index 0 = that course
        chi = self._course + self.deltas
        vel = (self.factors * guidance_speed)[:, None] * np.stack([np.cos(chi), np.sin(chi)],
                                                                  -1)
        near = ((rng <= c.detect_range) & (tc_cur > 0.0)) | avoid
        j = np.flatnonzero(near)
        w_ts = v_ts[j][None] - vel[:, None, :]              # v_TS - v_OS (m, n, 2)
        tc, dh = hull_cpa(rel_ts[j][None], w_ts, half[j][None])
        side = np.ones(tc.shape, bool)
        roles = [self.roles[i] for i in j]
        duty = avoid[j]
        crossing = duty & np.array([r == enc.CROSSING_GIVE_WAY for r in roles], bool)
        if crossing.any():       # rule 15: astern of a starboard crosser
            side &= ~(crossing[None] & crosses_ahead(rel_ts[j][None], -w_ts,
                                                     ts_course[j][None]))
        head_on = duty & np.array([r == enc.HEAD_ON for r in roles], bool)
        if head_on.any():        # rule 14: port to port
            _, v1 = passing_side(-rel_ts[j][None], -w_ts)
            side &= ~(head_on[None] & v1)
        clears = (side & ((tc <= 0.0) | (dh >= c.safe_distance))).all(axis=1)
        allowed = np.ones(len(chi), bool) if floor is None \
            else wrap_angle(chi - floor) >= -1e-9
        if not allowed.any():
            allowed[:] = True
        altered = self._delta > 0.0 or self._factor < 1.0
        if altered and allowed[0] and (side[0] & ((tc[0] <= 0.0) | (dh[0] >= clear))).all():
            pick = 0             # the course held clears them all: run parallel to it
        else:
            gives_way = any(self.roles[i] in enc.GIVE_WAY for i in np.flatnonzero(avoid))
            pick = self._choose(clears & allowed, tc, dh, allowed, gives_way)
            self._delta, self._factor = float(self.deltas[pick]), float(self.factors[pick])
        info = {"roles": list(self.roles), "modes": list(self.modes),
                "alteration": math.degrees(self._delta), "speed_factor": self._factor,
                "parallel": pick == 0, "clears": bool(clears[pick])}
        return Command(float(wrap_angle(chi[pick])), float(self.factors[pick]) * guidance_speed,
                       relative=False, info=info)

    def _choose(self, clears, tc, dh, allowed, gives_way: bool) -> int:
        """The least action that is held (no smaller alteration, no higher speed than the one
        held), readily apparent and clears; else held and clearing; else the held, apparent
        one with the largest worst passing distance. Least: giving way, the fastest, then the
        smallest alteration (a starboard turn before a speed change, rule 8(c)); standing on
        only (17(b): the action that best aids), the least change of velocity
        (:attr:`stand_on_order`: a speed reduction, which lets a port-side crosser pass ahead,
        before a large turn away from it, which sends the vessel off alongside it)."""
        c = self.config
        held = ((self.deltas >= self._delta - 1e-9) & (self.factors <= self._factor + 1e-9)
                & allowed)
        apparent = ((self.deltas >= math.radians(c.min_alteration) - 1e-9)
                    | (self.factors <= 0.5 + 1e-9))
        order = np.arange(len(self.deltas)) if gives_way else self.stand_on_order
        for mask in (held & apparent & clears, held & clears):
            hits = order[mask[order]]
            if hits.size:
                return int(hits[0])
        margin = np.where(tc <= 0.0, np.inf, dh).min(axis=1)
        return int(np.argmax(np.where(held & apparent, margin, -np.inf)))

    def _resume(self) -> Command:
        self._course = None
        self._delta, self._factor = 0.0, 1.0
        return Command(KEEP.course, KEEP.speed, info={"roles": list(self.roles),
                                                      "modes": list(self.modes)})


class RulesPolicy(PlannerPolicy):
    """The rule state machine as an own-ship policy (``--policy
    colav.baselines.rules:RulesPolicy``): LOS on the env path, a new plan every second,
    :class:`~colav.baselines.base.CourseSpeedController` on the real dynamics."""

    def __init__(self, config: RulesConfig | None = None, replan_interval: float = 1.0):
        super().__init__(RulesPlanner(config), replan_interval=replan_interval, name="rules")

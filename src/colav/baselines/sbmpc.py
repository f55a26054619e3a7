r"""Scenario-based MPC (SB-MPC): Johansen, Perez & Cristofaro (2016), "Ship collision avoidance
and COLREGS compliance using simulation-based control behavior selection with predictive
hazard assessment", IEEE T-ITS 17(12):3407-3422, with the cost terms as the NTNU
implementation psbmpc writes them (https://github.com/ntnu-itk-autonomous-ship-lab/psbmpc,
MIT: ``psbmpc_lib/include/cpu/mpc_cost_cpu.hpp``, ``src/sbmpc.cpp``,
``src/sbmpc_parameters.cpp``; facts only, no code taken).

Every planning step evaluates a finite set of **control behaviours** ``k = (P_k, chi_k)``: a
course offset ``chi_k`` added to the live LOS course and a factor ``P_k`` on the guidance
speed (13 offsets -90..90 deg x {1, 0.5, 0} = 39 by default). For each behaviour the own ship is
predicted **closed loop**, as :class:`~colav.baselines.base.PlannerPolicy` executes it: the LOS
course towards the route point ``lookahead`` metres ahead of the predicted position's
projection, plus the offset, through a first-order course response limited to the
full-helm turn rate and the controller's speed response (:func:`predict_own`). Targets move
on straight lines at their present velocity. The cost

.. math::

    H(k) = \max_i \max_t \big[C_i R_i + \kappa \mu_i + \kappa_{TC} \tau_i\big]
           + G(k) + f(k) + g(k; k_{last})

(:meth:`SBMPCPlanner.evaluate`) has the collision risk ``R = (d_safe/d)^q / t^p`` inside
``d_safe`` (``d`` the centre distance less half of both lengths), its weight
``C = K_coll |v_OS - v_i|^2`` (the relative speed floored: a colav choice), the COLREG
indicator ``mu`` (a head-on or crossing ship on the own ship's starboard side within
``d_close``, the own ship not being overtaken), the
transitional indicator ``tau`` (passing side switched against the situation at ``t0``), the
grounding cost ``G`` on the scenario's land polygons, the deviation cost ``f`` and the
change cost ``g`` (hysteresis on the previous choice). The behaviour of least cost is held
until the next plan (every 5 s).

Frame: x north, y east [m]; courses clockwise from north; bearings + starboard; offsets +
starboard.

Deliberate departures from the published codes (reference notes §2.3):

* the hull-reduced distance is ``max(|p_i - p| - (L + L_i)/2, d_floor)``; psbmpc takes the
  absolute value, so overlapping hulls would read as growing apart again;
* "own ship on the target's starboard side" at ``t0`` is the wrapped bearing test (psbmpc
  compares raw ``atan2`` values there);
* the planner is active while any target within ``d_relevant`` is not yet passed, or land is
  within reach (psbmpc lets the *last* obstacle's passed flag override the range test);
* colav-sim's defects (angles converted twice, the head-on test that can never hold, unsigned
  sector tests) are not copied: the thresholds are degrees converted once.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

import numpy as np

from colav import kernels
from colav.baselines.base import Command, PlannerPolicy, ShipState, Traffic
from colav.config import ConfigError, check_range

TWO_PI = 2.0 * math.pi


@dataclass(frozen=True)
class SBMPCConfig:
    """Parameters of :class:`SBMPCPlanner`. Distances are hull-reduced (centre distance less
    half of both lengths) unless said otherwise; angles in degrees."""

    # -- control behaviours -----------------------------------------------------------------
    course_offsets: tuple[float, ...] = (-90.0, -75.0, -60.0, -45.0, -30.0, -15.0, 0.0, 15.0,
                                         30.0, 45.0, 60.0, 75.0, 90.0)
    """Course offsets chi added to the LOS course [deg], + starboard. Source: psbmpc
    ``SBMPC_Parameters`` (maneuver 1), colav-sim and Autosea (the same 13)."""
    speed_factors: tuple[float, ...] = (1.0, 0.5, 0.0)
    """Factors P on the guidance speed [-]. Source: psbmpc (``u_offsets`` {1, 0.5, 0}), the
    paper's "nominal speed to full reverse" range less the reverse colav's thruster lacks."""
    horizon: float = 150.0
    """Prediction horizon T [s]. Source: colav-sim (``SBMPC.__init__``: 150 s); at our 10 m/s
    the own ship covers the 1.5 km sensor range in it."""
    dt: float = 2.5
    """Sample interval of the cost [s]. Source: colav-sim (DT 2.5 s: 60 samples)."""
    substeps: int = 2
    """Integration steps of the own-ship prediction per sample [-] (1.25 s each, about the
    env's 1 s control step). Source: colav choice (psbmpc integrates at 0.5 s, ERK1; 5
    substeps fit the dynamics no better than 2, docs/baselines.md)."""

    # -- own-ship prediction (what PlannerPolicy executes) ----------------------------------
    lookahead: float = 150.0
    """LOS look-ahead distance along the route [m]. Source: colav
    (``PlannerPolicy.lookahead``; Autosea's LOS uses 145 m). Must equal the executing
    policy's."""
    course_time_constant: float = 7.0
    """Heading error per unit of commanded turn rate, r_cmd = (chi_ref - psi) / T [s]. Source:
    colav, fitted to PlannerPolicy with CourseSpeedController on the CyberShip II dynamics
    (offsets -90..90 deg, speed factors 1 and 0.5; position within 17 m over 150 s,
    tests/test_baselines_sbmpc.py; psbmpc's kinematic model: T_chi 0.92 s for milliAmpere)."""
    rate_time_constant: float = 0.5
    """Time constant of the course rate's first-order lag behind its command [s]. Source:
    colav, fitted as ``course_time_constant``."""
    turning_radius: float = 90.3
    """Smallest turning radius; the course rate is limited to U / radius [m]. Source: colav,
    the full-helm steady turn of CyberShip II x10 (docs/dynamics.md)."""
    sideslip_time: float = 1.0
    """The course over ground lags the heading by ``sideslip_time * r`` in a turn [s]. Source:
    colav, fitted as ``course_time_constant``."""
    surge_time_constant: float = 12.9
    """Surge time constant of the reduced model, m_11 / -X_u [s]. Source: docs/dynamics.md."""
    top_speed: float = 10.0
    """Full-thrust speed [m/s]. Source: docs/dynamics.md (reduced model)."""
    speed_gain: float = 0.5
    """Controller surge command per m/s of speed error [s/m]. Source: colav,
    ``ControllerConfig.speed_gain`` (the prediction models the controller)."""

    # -- collision risk ----------------------------------------------------------------------
    d_safe: float = 200.0
    """Safety distance of the risk term R (hull-reduced) [m]. Source: colav choice: the judge's
    preferred passing distance r_pref = 16 L (docs/colregs.md §2.9); psbmpc's 50 m is 10
    lengths of its 5 m boat."""
    d_close: float = 1000.0
    """Range within which the COLREG indicator applies (hull-reduced) [m]. Source: psbmpc
    (d_close 1000 m), equal to the judge's r_stage3 (100 s of own-ship travel)."""
    d_relevant: float = 3000.0
    """Targets within this range are in the cost, and one of them not yet passed activates the
    planner (hull-reduced) [m]. Source: colav choice: the judge's latch range r_stage2
    (psbmpc's d_do_relevant 1500 m is its sensor range; colav's targets start just outside
    the 1.5 km sensor)."""
    d_floor: float = 1.0
    """Smallest hull-reduced distance used in R [m]. Source: colav choice (keeps R finite)."""
    p: float = 1.0
    """Time exponent of R [-]. Source: psbmpc, colav-sim, Autosea (all 1)."""
    q: float = 4.0
    """Distance exponent of R [-]. Source: psbmpc, colav-sim, Autosea (all 4)."""
    k_coll: float = 0.2
    """Collision cost weight K_coll, C = K_coll max(|v_OS - v_i|, v_floor)^2 [s^2/m^2].
    Source: psbmpc (own-ship tuning 0.2)."""
    min_relative_speed: float = 10.0
    """v_floor: the relative speed in C is at least this [m/s]. Source: colav choice (psbmpc:
    none, 0): C ~ |v_OS - v_i|^2 makes a slow overtaking pass almost free, while a contact
    or a near miss counts the same at any speed; tuned on the random suite
    (docs/baselines.md §2.6)."""

    # -- COLREG and transitional indicators --------------------------------------------------
    phi_ah: float = 68.5
    """"Ahead" half-angle about the own velocity [deg]. Source: psbmpc, colav-sim, Autosea."""
    phi_ot: float = 68.5
    """Overtaking: velocities within this angle [deg]. Source: psbmpc, colav-sim, Autosea."""
    phi_ho: float = 22.5
    """Head-on: velocities within this angle of reciprocal [deg]. Source: psbmpc, colav-sim,
    Autosea."""
    phi_cr: float = 68.5
    """Crossing: velocities more than this angle apart [deg]. Source: psbmpc, colav-sim,
    Autosea."""
    passed_angle: float = 112.5
    """A ship is passed when the line of sight lies more than this angle from a velocity
    (22.5 deg abaft the beam) [deg]. Source: psbmpc (``is_passed``)."""
    min_speed: float = 0.25
    """Speed below which a vessel takes no part in the situation tests [m/s]. Source:
    psbmpc."""
    kappa: float = 10.0
    """Weight of the COLREG indicator mu [-]. Source: psbmpc, colav-sim (10)."""
    kappa_tc: float = 20.0
    """Weight of the transitional indicator tau [-]. Source: psbmpc (kappa_TC 20)."""

    # -- deviation and change (hysteresis) ---------------------------------------------------
    k_u: float = 5.0
    """Speed deviation weight, K_u |1 - P| [-]. Source: colav tuning on the random suite
    (docs/baselines.md §2.6), between psbmpc's 15 and colav-sim's 2.5: with 15 a give-way
    ship near the starboard beam was crossed ahead of rather than slowed for."""
    k_du: float = 2.5
    """Speed change weight, K_du |P - P_last| [-]. Source: colav tuning as ``k_u``
    (psbmpc 6, colav-sim 2)."""
    k_chi_starboard: float = 1.3
    """Course deviation weight for a starboard offset, K chi^2 (chi in rad) [1/rad^2]. Source:
    psbmpc (K_chi_strb)."""
    k_chi_port: float = 1.6
    """Course deviation weight for a port (or zero) offset [1/rad^2]. Source: psbmpc
    (K_chi_port)."""
    k_dchi_starboard: float = 0.9
    """Course change weight, K (chi - chi_last)^2, when the new offset is to starboard
    [1/rad^2]. Source: psbmpc (K_dchi_strb)."""
    k_dchi_port: float = 1.2
    """Course change weight when the new offset is to port or zero [1/rad^2]. Source: psbmpc
    (K_dchi_port)."""

    # -- grounding ------------------------------------------------------------------------------
    g_1: float = 100.0
    """Grounding cost scale G_1 [-]. Source: psbmpc (G_1 100; no wind term, G_2 = 0)."""
    g_3: float = 0.05
    """Grounding cost decay with distance beyond d_land_safe [1/m]. Source: colav choice:
    psbmpc's G_3 0.25 1/m scaled by our 2.5x length and 4x speed to a 20 m decay."""
    g_4: float = 0.01
    """Grounding cost decay with prediction time [1/s]. Source: psbmpc (G_4 0.01)."""
    d_land_safe: float = 50.0
    """Safety distance to land: own-ship centre to the shore less half the own length [m].
    Source: colav choice (4 L; psbmpc uses its d_safe, 50 m)."""
    land_step: int = 2
    """Grounding evaluated at every ``land_step``-th sample [-]. Source: psbmpc
    (p_step_grounding 2)."""

    # -- COLREG roles (colav extension, docs/baselines.md §2.9) ---------------------------------
    colreg_roles: bool = True
    """The COLREG role layer (:class:`RoleState`): roles latched per target from this bridge,
    give-way behaviours restricted (no port turn in head-on and crossing, not ahead of a
    starboard crosser, readily apparent, held until past and clear), stand-on ships keeping
    course and speed until rule 17(a)(ii), no port turn towards a port crosser (17(c)).
    False: the published-cost SB-MPC above, bit for bit. Source: colav extension of Johansen
    et al. 2016; precedents: Hagen, Kufoalor, Brekke, Johansen 2018 (ICRA, "MPC-based
    collision avoidance strategy for existing marine vessel guidance systems": transitional
    costs that keep a manoeuvre being executed, the tau term above) and Eriksen, Bitar,
    Breivik, Lekkas 2019 (arXiv:1907.00198, "Hybrid collision avoidance for ASVs compliant
    with COLREGs rules 8 and 13-17": a state machine classifying each vessel that sets the
    MPC's COLREG constraints); the thresholds are the judge's (colav preset,
    docs/colregs.md)."""
    role_preset: str = "colav"
    """Judge preset whose classification thresholds assign the roles [-]. Source:
    :mod:`colav.colregs.presets` (as ``RulesConfig.preset``)."""
    role_range: float = 3000.0
    """A target's role is latched when it first comes within this centre range [m]. Source:
    the judge's latch range r_stage2 (``RulesConfig.detect_range``)."""
    act_range: float = 1500.0
    """A give-way duty forces an action once the target is within this centre range [m].
    Source: the judge's r_early (an action begun there is not late; ``RulesConfig.act_range``,
    the 1.5 km sensor range)."""
    risk_distance: float = 351.0
    """Rule 7: a risk of collision is a no-action hull-to-hull passing distance below this [m]
    ... Source: the judge's r_risk = 28 L (``RulesConfig.risk_distance``)."""
    t_max: float = 1200.0
    """... with the no-action TCPA in (0, t_max] [s]. Source: the judge's t_risk."""
    min_alteration: float = 32.0
    """A give-way behaviour is readily apparent when its predicted course turns at least this
    far from the course at the plan (or ``P <= apparent_speed``) [deg]. Source: rule 8(b); the
    judge's course_app 30 deg plus 2 deg for the prediction's error (a 30 deg LOS offset
    turns the own ship only 23 deg at its peak, 45 deg 34 deg: the LOS takes back part of
    it, docs/baselines.md §2.9)."""
    apparent_speed: float = 0.5
    """A speed factor at or below this is a readily apparent speed change [-]. Source: the
    judge's speed_app_rel 0.5 (rule 8(b), 8(e))."""
    stand_on_range: float = 1000.0
    """A stand-on ship keeps course and speed until the give-way ship is within this centre
    range ... [m]. Source: rule 17(a)(ii), the judge's r_stage3."""
    stand_on_dcpa: float = 200.0
    """... with a predicted hull-to-hull passing distance below this (it is not acting) [m].
    Source: rule 17(a)(ii), the judge's r_pref."""
    close_quarters: float = 300.0
    """Inside this centre range any action is allowed (17(b)), and a port turn towards a port
    crosser no longer breaks 17(c) [m]. Source: the judge's r_stage4."""
    floor_tolerance: float = 3.0
    """17(c): a behaviour whose predicted course goes more than this to port of the course
    held when a risky port crosser's role was latched, while it approaches outside close
    quarters, breaks the rule [deg]. Source: colav choice, below the judge's port-turn limit
    of 5 deg."""
    kappa_role: float = 1000.0
    """Cost added per role constraint a behaviour breaks [-]. Source: colav choice: above the
    other terms of any pass outside the near-miss distance (72 for a 100 m pass 10 s ahead,
    §2.3; the deviation and change terms are below 15), below the risk term of an imminent
    collision (C R >= 3200 at 10 m hull to hull 10 s ahead), so safety still wins."""

    def __post_init__(self):
        own = "SBMPCConfig"
        for name in ("course_offsets", "speed_factors"):
            v = getattr(self, name)
            if not isinstance(v, tuple | list) or not v:
                raise ConfigError(f"{own}.{name} must be a non-empty tuple, got {v!r}")
            object.__setattr__(self, name, tuple(float(x) for x in v))
            lo, hi, unit = (-180.0, 180.0, "deg") if name == "course_offsets" else (0.0, 1.0, "-")
            for k, x in enumerate(getattr(self, name)):
                check_range(own, f"{name}[{k}]", x, lo, hi, unit=unit)
            if len(set(getattr(self, name))) != len(v):
                raise ConfigError(f"{own}.{name} has repeated values: {v!r}")
        check_range(own, "horizon", self.horizon, 0.0, 3600.0, low_open=True, unit="s")
        check_range(own, "dt", self.dt, 0.0, self.horizon, low_open=True, unit="s")
        check_range(own, "substeps", self.substeps, 1, 100, integer=True)
        check_range(own, "lookahead", self.lookahead, 0.0, 1e4, low_open=True, unit="m")
        check_range(own, "course_time_constant", self.course_time_constant, 0.0, 600.0,
                    low_open=True, unit="s")
        check_range(own, "rate_time_constant", self.rate_time_constant, 0.0, 600.0,
                    low_open=True, unit="s")
        check_range(own, "turning_radius", self.turning_radius, 0.0, 1e4, low_open=True,
                    unit="m")
        check_range(own, "sideslip_time", self.sideslip_time, 0.0, 600.0, unit="s")
        check_range(own, "surge_time_constant", self.surge_time_constant, 0.0, 600.0,
                    low_open=True, unit="s")
        check_range(own, "top_speed", self.top_speed, 0.0, 100.0, low_open=True, unit="m/s")
        check_range(own, "speed_gain", self.speed_gain, 0.0, 100.0, unit="s/m")
        check_range(own, "d_safe", self.d_safe, 0.0, 1e5, low_open=True, unit="m")
        check_range(own, "d_close", self.d_close, 0.0, 1e5, unit="m")
        check_range(own, "d_relevant", self.d_relevant, 0.0, 1e6, low_open=True, unit="m")
        check_range(own, "d_floor", self.d_floor, 0.0, self.d_safe, low_open=True, unit="m")
        check_range(own, "p", self.p, 0.0, 10.0)
        check_range(own, "q", self.q, 0.0, 20.0)
        check_range(own, "k_coll", self.k_coll, 0.0, 1e6, unit="s^2/m^2")
        check_range(own, "min_relative_speed", self.min_relative_speed, 0.0, 100.0,
                    unit="m/s")
        for name in ("phi_ah", "phi_ot", "phi_ho", "phi_cr", "passed_angle"):
            check_range(own, name, getattr(self, name), 0.0, 180.0, unit="deg")
        check_range(own, "min_speed", self.min_speed, 0.0, 100.0, unit="m/s")
        for name in ("kappa", "kappa_tc", "k_u", "k_du", "k_chi_starboard", "k_chi_port",
                     "k_dchi_starboard", "k_dchi_port", "g_1", "g_3", "g_4"):
            check_range(own, name, getattr(self, name), 0.0, 1e6)
        check_range(own, "d_land_safe", self.d_land_safe, 0.0, 1e5, unit="m")
        check_range(own, "land_step", self.land_step, 1, 1000, integer=True)
        if not isinstance(self.colreg_roles, bool):
            raise ConfigError(f"{own}.colreg_roles must be True or False, got "
                              f"{self.colreg_roles!r}")
        from colav.colregs.presets import get_preset

        try:
            get_preset(self.role_preset)
        except (KeyError, ValueError) as e:
            raise ConfigError(f"{own}.role_preset: {e}") from None
        for name in ("role_range", "act_range", "stand_on_range"):
            check_range(own, name, getattr(self, name), 0.0, 1e6, low_open=True, unit="m")
        for name in ("risk_distance", "stand_on_dcpa", "close_quarters"):
            check_range(own, name, getattr(self, name), 0.0, 1e6, unit="m")
        check_range(own, "t_max", self.t_max, 0.0, 1e6, low_open=True, unit="s")
        check_range(own, "min_alteration", self.min_alteration, 0.0, 180.0, unit="deg")
        check_range(own, "floor_tolerance", self.floor_tolerance, 0.0, 180.0, unit="deg")
        check_range(own, "apparent_speed", self.apparent_speed, 0.0, 1.0)
        check_range(own, "kappa_role", self.kappa_role, 0.0, 1e9)

    @property
    def n_samples(self) -> int:
        """Cost samples over the horizon, at ``dt, 2 dt, ..., T``."""
        return max(1, int(round(self.horizon / self.dt)))


def behaviours(config: SBMPCConfig) -> tuple[np.ndarray, np.ndarray]:
    """The control behaviours ``(P (B,), chi [rad] (B,))`` in the tie-break order of the
    argmin: the smallest ``|chi|`` first, starboard before port, and for each offset the
    speed factors from the highest. ``np.argmin`` takes the first of equal costs, so an exact
    tie goes to the least deviation, to starboard, at the higher speed."""
    chis = sorted(config.course_offsets, key=lambda c: (abs(c), c < 0))
    speeds = sorted(config.speed_factors, reverse=True)
    pairs = [(p, math.radians(c)) for c in chis for p in speeds]
    return (np.array([p for p, _ in pairs]), np.array([c for _, c in pairs]))


# -- the route the LOS follows ------------------------------------------------------------------
@dataclass(frozen=True)
class Route:
    """A uniformly sampled route (the guidance path near the ship): point ``j`` lies at arc
    length ``s0 + j ds``; beyond either end the route is held at its end point (as
    :meth:`colav.world.path.Path.position` clamps)."""

    s0: float
    """Arc length of the first point [m]."""
    ds: float
    """Spacing [m]."""
    xy: np.ndarray
    """Points ``(n, 2)`` [m], ``n >= 2``."""
    tangents: np.ndarray = field(init=False, repr=False, compare=False)
    """Unit tangents ``(n, 2)`` of the segments from each point (set from ``xy``)."""

    def __post_init__(self):
        xy = np.ascontiguousarray(self.xy, dtype=float)
        if xy.ndim != 2 or xy.shape[0] < 2 or xy.shape[1] != 2 or not np.isfinite(xy).all():
            raise ValueError(f"a route needs finite points (n >= 2, 2), got shape {xy.shape}")
        if not (math.isfinite(self.ds) and self.ds > 0):
            raise ValueError(f"route spacing must be positive, got {self.ds!r}")
        d = np.diff(xy, axis=0)
        n = np.hypot(d[:, 0], d[:, 1])
        good = n > 1e-9
        if not good.any():
            raise ValueError("a route needs two distinct points")
        # a degenerate segment (the route held at an end) takes the last good one's tangent
        idx = np.maximum.accumulate(np.where(good, np.arange(len(n)), -1))
        idx[idx < 0] = int(np.flatnonzero(good)[0])
        t = d[idx] / n[idx, None]
        object.__setattr__(self, "xy", xy)
        object.__setattr__(self, "tangents", np.ascontiguousarray(np.vstack([t, t[-1:]])))

    @classmethod
    def straight(cls, x: float, y: float, course: float, behind: float = 200.0,
                 ahead: float = 1e5) -> Route:
        """A straight leg through (x, y) along ``course`` [rad]: what a ship that holds a
        course steers by (the guidance course is then the leg's direction). Built without
        the general validation (one per plan of every planned ship)."""
        if not (behind >= 0.0 and ahead >= 0.0 and behind + ahead > 0.0):
            raise ValueError(f"a straight route needs behind, ahead >= 0, not both 0, got "
                             f"{behind!r}, {ahead!r}")
        c, s = math.cos(course), math.sin(course)
        route = object.__new__(cls)
        for name, value in (("s0", -float(behind)), ("ds", float(behind + ahead)),
                            ("xy", np.array([[x - behind * c, y - behind * s],
                                             [x + ahead * c, y + ahead * s]])),
                            ("tangents", np.array([[c, s], [c, s]]))):
            object.__setattr__(route, name, value)
        return route

    @classmethod
    def of_path(cls, path, s: float, length: float, behind: float = 100.0,
                ds: float = 10.0) -> Route:
        """The part ``[s - behind, s + length]`` of a :class:`colav.world.path.Path`, sampled
        every ``ds`` metres (clamped at the path's ends, as the path is)."""
        lo = s - behind
        n = max(2, int(math.ceil((length + behind) / ds)) + 1)
        return cls(lo, ds, path.positions(lo + ds * np.arange(n)))

    def project(self, x: float, y: float) -> float:
        """Arc length of the route point nearest to (x, y) (nearest sample, then one
        projection step on its segment's tangent)."""
        j = int(np.argmin((self.xy[:, 0] - x) ** 2 + (self.xy[:, 1] - y) ** 2))
        t = self.tangents[j]
        return float(self.s0 + j * self.ds + (x - self.xy[j, 0]) * t[0]
                     + (y - self.xy[j, 1]) * t[1])

    def at(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Points and unit tangents at arc lengths ``s`` (numpy reference of the kernel)."""
        xy, tg = self.xy, self.tangents
        f = np.clip((s - self.s0) / self.ds, 0.0, len(xy) - 1.0)
        i = np.minimum(f.astype(np.intp), len(xy) - 2)
        w = f - i
        px = xy[i, 0] + w * (xy[i + 1, 0] - xy[i, 0])
        py = xy[i, 1] + w * (xy[i + 1, 1] - xy[i, 1])
        return px, py, tg[i, 0], tg[i, 1]


# -- own-ship prediction -------------------------------------------------------------------------
def _speed_step(u, u_ref, k_s, top, decay):
    """The controller's surge command for a speed reference and the first-order surge response
    over one step (``decay = exp(-h / T_surge)``): ``a = 1`` at or above the top speed, else
    ``clip(u_ref / top + k_s (u_ref - u), 0, 1)``; ``u -> top a``."""
    a = np.where(u_ref >= top - 1e-9, 1.0, np.clip(u_ref / top + k_s * (u_ref - u), 0.0, 1.0))
    return top * a + (u - top * a) * decay


def predict_own_numpy(route: Route, x0: float, y0: float, psi0: float, r0: float, u0: float,
                      s_start: float, chi_m: np.ndarray, u_ref: np.ndarray,
                      config: SBMPCConfig):
    """Closed-loop prediction of the own ship for every behaviour (numpy reference of
    :func:`predict_own`). Returns ``x, y, chi, u``, each ``(B, N)`` at ``dt, 2 dt, ...``."""
    c = config
    b = len(chi_m)
    n, m = c.n_samples, c.substeps
    h = c.dt / m
    a_r = 1.0 - math.exp(-h / c.rate_time_constant)
    decay = math.exp(-h / c.surge_time_constant)
    x, y = np.full(b, float(x0)), np.full(b, float(y0))
    psi, u, s = np.full(b, float(psi0)), np.full(b, float(u0)), np.full(b, float(s_start))
    r = np.full(b, float(r0))
    out = np.empty((4, b, n))
    for k in range(n):
        for _ in range(m):
            px, py, tx, ty = route.at(s)
            s = s + (x - px) * tx + (y - py) * ty
            lx, ly, _, _ = route.at(s + c.lookahead)
            ref = np.arctan2(ly - y, lx - x) + chi_m
            err = (ref - psi + math.pi) % TWO_PI - math.pi
            rmax = u / c.turning_radius
            r_new = r + a_r * (np.clip(err / c.course_time_constant, -rmax, rmax) - r)
            u_new = _speed_step(u, u_ref, c.speed_gain, c.top_speed, decay)
            um = 0.5 * (u + u_new)
            cm = psi + 0.25 * h * (r + r_new) - 0.5 * c.sideslip_time * (r + r_new)
            x = x + h * um * np.cos(cm)
            y = y + h * um * np.sin(cm)
            psi, r, u = psi + 0.5 * h * (r + r_new), r_new, u_new
        out[0, :, k], out[1, :, k], out[3, :, k] = x, y, u
        out[2, :, k] = psi - c.sideslip_time * r
    return out[0], out[1], out[2], out[3]


def _predict_kernel(rxy, rtg, rs0, rds, x0, y0, psi0, r0, u0, s_start, chi_m, u_ref, n, m, h,
                    lookahead, t_chi, a_r, radius, t_beta, k_s, top, decay, out):
    nr = rxy.shape[0]
    for j in range(chi_m.shape[0]):
        x, y, psi, r, u, s = x0, y0, psi0, r0, u0, s_start
        for k in range(n):
            for _ in range(m):
                px = py = 0.0
                for which in range(2):
                    q = s if which == 0 else s + lookahead
                    f = min(max((q - rs0) / rds, 0.0), nr - 1.0)
                    i = min(int(f), nr - 2)
                    w = f - i
                    px = rxy[i, 0] + w * (rxy[i + 1, 0] - rxy[i, 0])
                    py = rxy[i, 1] + w * (rxy[i + 1, 1] - rxy[i, 1])
                    if which == 0:
                        s = s + (x - px) * rtg[i, 0] + (y - py) * rtg[i, 1]
                err = math.atan2(py - y, px - x) + chi_m[j] - psi
                while err >= math.pi:
                    err -= 2.0 * math.pi
                while err < -math.pi:
                    err += 2.0 * math.pi
                rmax = u / radius
                r_new = r + a_r * (min(max(err / t_chi, -rmax), rmax) - r)
                if u_ref[j] >= top - 1e-9:
                    a = 1.0
                else:
                    a = min(max(u_ref[j] / top + k_s * (u_ref[j] - u), 0.0), 1.0)
                u_new = top * a + (u - top * a) * decay
                um = 0.5 * (u + u_new)
                cm = psi + 0.25 * h * (r + r_new) - 0.5 * t_beta * (r + r_new)
                x = x + h * um * math.cos(cm)
                y = y + h * um * math.sin(cm)
                psi, r, u = psi + 0.5 * h * (r + r_new), r_new, u_new
            out[0, j, k], out[1, j, k], out[3, j, k] = x, y, u
            out[2, j, k] = psi - t_beta * r


_predict_compiled = kernels._jit(_predict_kernel)


def predict_own(route: Route, x0: float, y0: float, psi0: float, r0: float, u0: float,
                s_start: float, chi_m: np.ndarray, u_ref: np.ndarray, config: SBMPCConfig):
    """Closed-loop prediction of the own ship for every behaviour: ``x, y, chi, u``, each
    ``(B, N)`` at the sample times ``dt, 2 dt, ..., T`` (``chi`` the course over ground).

    The model is what :class:`PlannerPolicy` executes through :class:`CourseSpeedController`
    on CyberShip II, reduced to kinematics: each behaviour follows the LOS course towards the
    route point ``lookahead`` ahead of its projection (tracked by one Newton step per
    integration step) plus its offset ``chi_m``; the heading turns at the rate ``r``, which
    follows ``clip((chi_ref - psi) / course_time_constant, +-U / turning_radius)`` with the
    lag ``rate_time_constant``; the course over ground lags the heading by the sideslip
    ``sideslip_time * r``; the speed follows the controller's surge command on the reduced
    model's first-order surge (:func:`_speed_step`). Integration: ``substeps`` steps per
    sample, trapezoidal heading and speed. Start: position, heading ``psi0``, yaw rate ``r0``
    and speed ``u0``. Compiled with numba where colav's kernels are (:mod:`colav.kernels`);
    :func:`predict_own_numpy` is the reference.
    """
    if not kernels.ENABLED:
        return predict_own_numpy(route, x0, y0, psi0, r0, u0, s_start, chi_m, u_ref, config)
    c = config
    n, m = c.n_samples, c.substeps
    h = c.dt / m
    out = np.empty((4, len(chi_m), n))
    _predict_compiled(route.xy, route.tangents, float(route.s0), float(route.ds), float(x0),
                      float(y0), float(psi0), float(r0), float(u0), float(s_start),
                      np.asarray(chi_m, float), np.asarray(u_ref, float), n, m, h,
                      float(c.lookahead), float(c.course_time_constant),
                      1.0 - math.exp(-h / c.rate_time_constant), float(c.turning_radius),
                      float(c.sideslip_time), float(c.speed_gain), float(c.top_speed),
                      math.exp(-h / c.surge_time_constant), out)
    return out[0], out[1], out[2], out[3]


# -- the cost ------------------------------------------------------------------------------------
FLAG_NAMES = ("ahead", "starboard", "own_starboard", "overtaking", "overtaken", "passed",
              "head_on", "crossing")
"""The situation flags of every target at ``t0`` (:func:`initial_flags`)."""


def _pair_tests(vax, vay, sa, psi_a, vbx, vby, sb, dx, dy, dist, c: SBMPCConfig) -> dict:
    """psbmpc's situation tests of own ship A (velocity ``vax, vay``, speed ``sa``, course
    ``psi_a``) against ship B (``vbx, vby``, ``sb``), broadcasting arrays; ``dx, dy`` the line
    of sight A -> B, ``dist`` its length. Returns the booleans ``ahead`` (B within ``phi_ah``
    of A's velocity), ``a_overtaken``, ``b_overtaken`` (velocities within ``phi_ot``, the
    faster one overtaking), ``b_starboard`` (B on A's starboard side), ``head_on`` (velocities
    within ``phi_ho`` of reciprocal, both under way, B ahead), ``crossing_course`` (velocities
    more than ``phi_cr`` apart, both under way, not head-on) and ``behind_a`` / ``behind_b``
    (the line of sight more than ``passed_angle`` from A's / B's velocity: passed)."""
    dot = vax * vbx + vay * vby
    ab = sa * sb
    way = (sa > c.min_speed) & (sb > c.min_speed)
    along_a = vax * dx + vay * dy
    ahead = along_a > math.cos(math.radians(c.phi_ah)) * sa * dist
    similar = dot > math.cos(math.radians(c.phi_ot)) * ab
    head_on = (dot < -math.cos(math.radians(c.phi_ho)) * ab) & way & ahead
    cos_pass = math.cos(math.radians(c.passed_angle))
    return {
        "ahead": ahead,
        "a_overtaken": similar & (sa < sb) & (sa > c.min_speed),
        "b_overtaken": similar & (sb < sa) & (sb > c.min_speed),
        "b_starboard": np.cos(psi_a) * dy - np.sin(psi_a) * dx > 0.0,
        "head_on": head_on,
        "crossing_course": (dot < math.cos(math.radians(c.phi_cr)) * ab) & way & ~head_on,
        "behind_a": along_a < cos_pass * sa * dist,
        "behind_b": -(vbx * dx + vby * dy) < cos_pass * sb * dist,
    }


def initial_flags(own: ShipState, traffic: Traffic, c: SBMPCConfig) -> dict:
    """The situation of every target at ``t0`` (psbmpc's transitional variables), arrays
    ``(k,)``: ``d`` the hull-reduced distance [m] and the booleans of :data:`FLAG_NAMES`:
    ``ahead`` (AH_0), ``starboard`` (S_0: the target on the own ship's starboard side),
    ``own_starboard`` (S_i,0: the own ship on the target's starboard side), ``overtaking``
    (O_0: the own ship overtakes a close, slower target ahead), ``overtaken`` (Q_0: a close,
    faster target not ahead overtakes the own ship), ``passed`` (IP_0), ``head_on`` (H_0) and
    ``crossing`` (X_0: crossing courses, not head-on, not passed)."""
    dx = traffic.position[:, 0] - own.x
    dy = traffic.position[:, 1] - own.y
    dist = np.hypot(dx, dy)
    vax, vay = own.velocity
    vbx, vby = traffic.velocity[:, 0], traffic.velocity[:, 1]
    sb = np.hypot(vbx, vby)
    d = dist - 0.5 * (own.length + traffic.length)
    close = d <= c.d_close
    t = _pair_tests(vax, vay, abs(own.speed), own.course, vbx, vby, sb, dx, dy, dist, c)
    psi_b = np.arctan2(vby, vbx)
    overtaking = t["b_overtaken"] & close & t["ahead"]
    overtaken = t["a_overtaken"] & close & ~t["ahead"]
    passed = (((t["behind_a"] & ~overtaken) | (t["behind_b"] & ~overtaking))
              & (d > c.d_safe))
    return {
        "d": d,
        "ahead": t["ahead"],
        "starboard": t["b_starboard"],
        "own_starboard": np.cos(psi_b) * -dy - np.sin(psi_b) * -dx > 0.0,
        "overtaking": overtaking,
        "overtaken": overtaken,
        "passed": passed,
        "head_on": t["head_on"],
        "crossing": t["crossing_course"] & ~passed,
    }


def control_costs(speed: np.ndarray, chi: np.ndarray, last: tuple[float, float],
                  c: SBMPCConfig) -> tuple[np.ndarray, np.ndarray]:
    """Deviation ``f = K_u |1 - P| + K_chi chi^2`` and change ``g = K_du |P - P_last| +
    K_dchi wrap(chi - chi_last)^2`` (psbmpc; the starboard weights where the *new* offset is
    to starboard, the port weights otherwise; angles in rad)."""
    p_last, chi_last = last
    stbd = chi > 0.0
    dchi = (chi - chi_last + math.pi) % TWO_PI - math.pi
    f = c.k_u * np.abs(1.0 - speed) + np.where(stbd, c.k_chi_starboard, c.k_chi_port) * chi ** 2
    g = (c.k_du * np.abs(speed - p_last)
         + np.where(stbd, c.k_dchi_starboard, c.k_dchi_port) * dchi ** 2)
    return f, g


def obstacle_terms(ox, oy, ochi, ou, times, chi, own_length, traffic: Traffic, flags: dict,
                   c: SBMPCConfig):
    """``R, C, mu, tau`` of every behaviour, target and sample, ``(B, K, N)``: the predicted
    own states ``ox, oy, ochi, ou`` ``(B, N)`` at ``times`` ``(N,)`` [s] against the targets'
    straight-line predictions; ``chi`` ``(B,)`` the behaviours' nominal offsets [rad] (the X
    term of tau), ``flags`` from :func:`initial_flags`. The numpy reference of
    :func:`obstacle_costs`."""
    tp = (traffic.position[None, :, None, :]
          + traffic.velocity[None, :, None, :] * times[None, None, :, None])
    dx = tp[..., 0] - ox[:, None, :]
    dy = tp[..., 1] - oy[:, None, :]
    dist = np.sqrt(dx * dx + dy * dy)
    d = np.maximum(dist - 0.5 * (own_length + traffic.length[None, :, None]), c.d_floor)
    ca, sa_ = np.cos(ochi)[:, None, :], np.sin(ochi)[:, None, :]
    u = ou[:, None, :]
    vax, vay = u * ca, u * sa_
    vbx = traffic.velocity[None, :, None, 0]
    vby = traffic.velocity[None, :, None, 1]
    sb = np.sqrt(vbx * vbx + vby * vby)
    risk = np.where(d <= c.d_safe, (c.d_safe / d) ** c.q / times ** c.p, 0.0)
    weight = c.k_coll * np.maximum((vax - vbx) ** 2 + (vay - vby) ** 2,
                                   c.min_relative_speed ** 2)
    t = _pair_tests(vax, vay, np.abs(u), ochi[:, None, :], vbx, vby, sb, dx, dy, dist, c)
    passed = (((t["behind_a"] & ~t["a_overtaken"]) | (t["behind_b"] & ~t["b_overtaken"]))
              & (d > c.d_safe))
    crossing = t["crossing_course"] & ~passed
    stbd = t["b_starboard"]
    mu = (d <= c.d_close) & stbd & (t["head_on"] | (crossing & ~t["a_overtaken"]))
    psi_b = np.arctan2(vby, vbx)
    own_stbd = np.cos(psi_b) * -dy - np.sin(psi_b) * -dx > 0.0
    f = {k: flags[k][None, :, None] for k in FLAG_NAMES}
    x_tc = f["crossing"] & f["starboard"] & stbd & (chi < 0.0)[:, None, None]
    tau = ((f["overtaking"] & (stbd != f["starboard"]))
           | (f["overtaken"] & (own_stbd != f["own_starboard"]))
           | x_tc
           | (f["head_on"] & ~f["starboard"] & stbd & ~x_tc))
    return risk, weight, mu, tau


def _obstacle_kernel(ox, oy, ca, sa, ou, tp, chi, tx, ty, tvx, tvy, tlen, flags, own_length,
                     prm, out):
    d_safe, d_close, d_floor, q, k_coll = prm[0], prm[1], prm[2], prm[3], prm[4]
    cos_ah, cos_ot, cos_ho, cos_cr, cos_pass = prm[5], prm[6], prm[7], prm[8], prm[9]
    v_min, kappa, kappa_tc, v2_floor = prm[10], prm[11], prm[12], prm[13]
    far = max(d_safe, d_close)
    nb, nt = ox.shape
    for i in range(tx.shape[0]):
        vbx, vby = tvx[i], tvy[i]
        sb = math.sqrt(vbx * vbx + vby * vby)
        psi_b = math.atan2(vby, vbx)
        cb, snb = math.cos(psi_b), math.sin(psi_b)
        half = 0.5 * (own_length + tlen[i])
        s0, si0 = flags[i, 1], flags[i, 2]
        o0, q0, h0, x0 = flags[i, 3], flags[i, 4], flags[i, 6], flags[i, 7]
        for b in range(nb):
            worst = 0.0
            port = chi[b] < 0.0
            for n in range(nt):
                dx = tx[i] + vbx * tp[n, 0] - ox[b, n]
                dy = ty[i] + vby * tp[n, 0] - oy[b, n]
                stbd = ca[b, n] * dy - sa[b, n] * dx > 0.0
                own_stbd = cb * -dy - snb * -dx > 0.0
                x_tc = x0 and s0 and stbd and port
                cost = 0.0
                if ((o0 and stbd != s0) or (q0 and own_stbd != si0) or x_tc
                        or (h0 and not s0 and stbd and not x_tc)):
                    cost = kappa_tc
                dist = math.sqrt(dx * dx + dy * dy)
                d = max(dist - half, d_floor)
                if d <= far:
                    u = ou[b, n]
                    vax, vay = u * ca[b, n], u * sa[b, n]
                    if d <= d_safe:
                        r = d_safe / d
                        rq = r * r * r * r if q == 4.0 else r ** q
                        v2 = max((vax - vbx) ** 2 + (vay - vby) ** 2, v2_floor)
                        cost += k_coll * v2 * rq / tp[n, 1]
                    if d <= d_close and stbd:
                        s_a = abs(u)
                        dot = vax * vbx + vay * vby
                        ab = s_a * sb
                        way = s_a > v_min and sb > v_min
                        along_a = vax * dx + vay * dy
                        ahead = along_a > cos_ah * s_a * dist
                        similar = dot > cos_ot * ab
                        head_on = dot < -cos_ho * ab and way and ahead
                        a_ot = similar and s_a < sb and s_a > v_min
                        b_ot = similar and sb < s_a and sb > v_min
                        behind_a = along_a < cos_pass * s_a * dist
                        behind_b = -(vbx * dx + vby * dy) < cos_pass * sb * dist
                        passed = (((behind_a and not a_ot) or (behind_b and not b_ot))
                                  and d > d_safe)
                        crossing = dot < cos_cr * ab and way and not head_on and not passed
                        if head_on or (crossing and not a_ot):
                            cost += kappa
                if cost > worst:
                    worst = cost
            out[b, i] = worst


_obstacle_compiled = kernels._jit(_obstacle_kernel)


@functools.lru_cache(maxsize=32)
def _kernel_parameters(c: SBMPCConfig) -> np.ndarray:
    return np.array([c.d_safe, c.d_close, c.d_floor, c.q, c.k_coll,
                     math.cos(math.radians(c.phi_ah)), math.cos(math.radians(c.phi_ot)),
                     math.cos(math.radians(c.phi_ho)), math.cos(math.radians(c.phi_cr)),
                     math.cos(math.radians(c.passed_angle)), c.min_speed, c.kappa,
                     c.kappa_tc, c.min_relative_speed ** 2])


def obstacle_costs(ox, oy, ochi, ou, times, chi, own_length, traffic: Traffic, flags: dict,
                   c: SBMPCConfig) -> np.ndarray:
    """``max_t (C R + kappa mu + kappa_TC tau)`` of every behaviour and target, ``(B, K)``
    (arguments as :func:`obstacle_terms`): compiled with numba where colav's kernels are,
    else from :func:`obstacle_terms`."""
    if not kernels.ENABLED:
        risk, weight, mu, tau = obstacle_terms(ox, oy, ochi, ou, times, chi, own_length,
                                               traffic, flags, c)
        return (weight * risk + c.kappa * mu + c.kappa_tc * tau).max(axis=2)
    out = np.empty((len(ox), len(traffic)))
    prm = _kernel_parameters(c)
    fl = np.stack([flags[k] for k in FLAG_NAMES], axis=1)
    tp = np.stack([times, times ** c.p], axis=1)
    _obstacle_compiled(ox, oy, np.cos(ochi), np.sin(ochi), ou, tp, np.asarray(chi, float),
                       np.ascontiguousarray(traffic.position[:, 0]),
                       np.ascontiguousarray(traffic.position[:, 1]),
                       np.ascontiguousarray(traffic.velocity[:, 0]),
                       np.ascontiguousarray(traffic.velocity[:, 1]),
                       np.asarray(traffic.length, float), fl, float(own_length), prm, out)
    return out


@dataclass
class CostTerms:
    """The cost of every behaviour (``B`` behaviours, ``K`` targets in the cost)."""

    per_target: np.ndarray
    """``max_t (C R + kappa mu + kappa_TC tau)`` per behaviour and target, ``(B, K)``."""
    grounding: np.ndarray
    """G, ``(B,)``."""
    deviation: np.ndarray
    """f, ``(B,)``."""
    change: np.ndarray
    """g, ``(B,)``."""
    roles: np.ndarray | None = None
    """The role layer's penalty, ``(B,)`` (:meth:`RoleState.penalty`; None without it)."""

    @property
    def obstacle(self) -> np.ndarray:
        """``max_i`` of :attr:`per_target`, ``(B,)`` (0 without targets)."""
        if self.per_target.shape[1] == 0:
            return np.zeros(self.per_target.shape[0])
        return self.per_target.max(axis=1)

    @property
    def total(self) -> np.ndarray:
        """H, ``(B,)`` (plus the role penalty where the role layer is on)."""
        h = self.obstacle + self.grounding + self.deviation + self.change
        return h if self.roles is None else h + self.roles


def grounding_costs(x: np.ndarray, y: np.ndarray, times: np.ndarray, land, own_length: float,
                    c: SBMPCConfig) -> np.ndarray:
    """psbmpc's grounding cost of each behaviour, ``(B,)``: the largest over every
    ``land_step``-th sample of ``G_1 exp(-G_4 t) exp(-G_3 (d - d_land_safe))`` for
    ``d >= d_land_safe``, continued linearly below (``G_1 exp(-G_4 t) (1 + G_3
    (d_land_safe - d))``), with ``d`` the distance from the predicted own-ship centre to the
    nearest land edge less half the own length (negative on land). Edges farther than where
    the cost has fallen to ``1e-3 G_1`` are not looked up (``STRtree.query_nearest`` with a
    maximum distance)."""
    import shapely

    b = x.shape[0]
    out = np.zeros(b)
    if land is None or getattr(land, "edge_tree", None) is None:
        return out
    cols = np.arange(c.land_step - 1, x.shape[1], c.land_step)
    px, py, tt = x[:, cols].ravel(), y[:, cols].ravel(), np.broadcast_to(times[cols],
                                                                         (b, len(cols))).ravel()
    reach = 0.5 * own_length + c.d_land_safe + (math.log(1e3) / c.g_3 if c.g_3 > 0 else 1e4)
    pts = shapely.points(np.stack([px, py], axis=1))
    (ip, _), dist = land.edge_tree.query_nearest(pts, max_distance=reach, return_distance=True)
    edge = np.full(len(px), np.inf)
    np.minimum.at(edge, ip, dist)
    near = np.isfinite(edge)
    if not near.any():
        return out
    inside = land.contains_points(np.stack([px[near], py[near]], axis=1))
    d = np.where(inside, -edge[near], edge[near]) - 0.5 * own_length
    scale = c.g_1 * np.exp(-c.g_4 * tt[near])
    cost = np.where(d >= c.d_land_safe, scale * np.exp(-c.g_3 * (d - c.d_land_safe)),
                    scale * (1.0 + c.g_3 * (c.d_land_safe - d)))
    per_point = np.zeros(len(px))
    per_point[near] = cost
    return per_point.reshape(b, len(cols)).max(axis=1)


# -- the COLREG role layer -------------------------------------------------------------------------
class RoleState:
    """The COLREG role layer of :class:`SBMPCPlanner` (``SBMPCConfig.colreg_roles``; a colav
    extension of Johansen et al. 2016, docs/baselines.md §2.9). Per target, by its index in
    the traffic picture (whose order is fixed for an episode):

    1. **Role.** When the target first comes within ``role_range`` (centre range), its
       situation is classified from this bridge by :func:`colav.colregs.encounters.classify`
       with the thresholds of the judge preset ``role_preset`` (this ship's heading, the
       target's course over ground) and latched, with the course to keep (the own course; the
       guidance course while an alteration is held) and whether it is a risk of collision
       then (rule 7: the no-action hull-to-hull passing distance below ``risk_distance`` with
       the TCPA in ``(0, t_max]``, on the current, the guidance or the kept course's
       velocity) -- what :class:`colav.baselines.rules.RulesPlanner` latches.
    2. **Give-way** (head-on, crossing give-way, overtaking), with a duty (begun once the
       target is within ``act_range`` with a risk latched or a risk now on the guidance
       velocity; it lasts until the target is past and clear): keeping the
       guidance and any behaviour that is not readily apparent (predicted course turn below
       ``min_alteration``, speed factor above ``apparent_speed``) break a constraint; in
       head-on and crossing so does a port offset (rules 14, 15 as the judge reads them), and
       a behaviour whose prediction crosses a starboard crosser's course line ahead of it
       (rule 15). The chosen action is **held** (no smaller offset on its side, no higher
       speed) while any duty lasts: until the target is past and clear (TCPA <= 0 on the
       current and on the guidance velocity, as ``RulesPlanner``'s current and held course;
       or beyond ``role_range``). Ending it on a guidance that merely no longer leads within
       a passing distance let an overtaker that had moved aside return to the path and pass
       late and close (random suite, §2.6 R3).
    3. **Stand-on** (crossing stand-on, being overtaken), with a risk latched or now: every
       behaviour but keeping the guidance (P = 1, chi = 0) breaks a constraint until 17(a)(ii)
       (within ``stand_on_range`` with the predicted hull-to-hull passing distance on the
       current velocities below ``stand_on_dcpa``, the judge's reading; or within
       ``close_quarters``), and not while this ship has a give-way duty (the judge excuses a
       manoeuvre made for one). **17(c):** while a crossing stand-on target that was a risk
       when latched approaches (TCPA > 0 on the current or guidance velocity, or its range
       not yet :data:`~colav.baselines.vo.FLOOR_OPEN` beyond its smallest) outside close
       quarters, a behaviour whose predicted course goes more than ``floor_tolerance`` to
       port of the course kept, at a sample where the target is predicted still approaching
       and outside close quarters, breaks a constraint.

    Each constraint broken costs ``kappa_role`` (:meth:`penalty`), large against the
    published terms of any pass outside the near-miss distance, small against an imminent
    collision: the rules shape the choice, safety still decides it.
    """

    def __init__(self, config: SBMPCConfig):
        from colav.colregs.presets import get_preset

        self.config = config
        self.preset = get_preset(config.role_preset)
        self.reset()

    def reset(self) -> None:
        self.roles: list = []          # latched situation (None: not yet within role_range)
        self.kept: list = []           # course to keep [rad]
        self.risky: list = []          # rule 7 when latched
        self.done: list = []           # past and clear
        self.triggered: list = []      # 17(a)(ii) reached
        self.acting: list = []         # a give-way duty begun (within act_range)
        self.closest: list = []        # smallest centre range so far [m]
        self.held: tuple | None = None  # (P, chi) held for the give-way duties
        self.info: dict = {}

    def _resize(self, k: int) -> None:
        if len(self.roles) != k:
            self.roles, self.kept = [None] * k, [0.0] * k
            self.risky, self.done, self.triggered = [False] * k, [False] * k, [False] * k
            self.acting = [False] * k
            self.closest = [math.inf] * k
            self.held = None

    def update(self, own: ShipState, traffic: Traffic, guidance_course: float,
               guidance_speed: float) -> None:
        """Latch new roles and update the duties from the picture at this plan."""
        from colav.baselines.vo import FLOOR_OPEN, hull_cpa
        from colav.colregs import encounters as enc

        c = self.config
        k = len(traffic)
        self._resize(k)
        if not k:
            self.held = None
            self.duty = self.stand = np.zeros(0, bool)
            self.floors = []
            return
        rel = traffic.position - own.position
        rng = np.hypot(rel[:, 0], rel[:, 1])
        v_ts = traffic.velocity
        ts_speed = np.hypot(v_ts[:, 0], v_ts[:, 1])
        half = 0.5 * (own.length + traffic.length)
        v_ref = guidance_speed * np.array([math.cos(guidance_course),
                                           math.sin(guidance_course)])
        tc_ref, dh_ref = hull_cpa(rel, v_ts - v_ref, half)
        tc_cur, dh_cur = hull_cpa(rel, v_ts - own.velocity, half)
        psi = own.heading if own.heading is not None else own.course
        beta, alpha = enc.bearings(rel, psi, traffic.heading)
        risk_ref = (tc_ref > 0.0) & (tc_ref <= c.t_max) & (dh_ref < c.risk_distance)
        risk_cur = (tc_cur > 0.0) & (tc_cur <= c.t_max) & (dh_cur < c.risk_distance)
        for i in range(k):
            if self.roles[i] is None and rng[i] <= c.role_range:
                self.roles[i] = enc.classify(float(beta[i]), float(alpha[i]), own.speed,
                                             float(ts_speed[i]), self.preset)
                self.kept[i] = float(own.course if self.held is None else guidance_course)
                vk = guidance_speed * np.array([math.cos(self.kept[i]),
                                                math.sin(self.kept[i])])
                tk, dk = hull_cpa(rel[i], v_ts[i] - vk, half[i])
                self.risky[i] = bool(risk_cur[i] or risk_ref[i]
                                     or (0.0 < tk <= c.t_max and dk < c.risk_distance))
            if self.roles[i] is None or self.done[i]:
                continue
            if (tc_cur[i] <= 0.0 and tc_ref[i] <= 0.0) or rng[i] > c.role_range:
                self.done[i] = True                                  # past and clear
            elif rng[i] <= c.close_quarters or (rng[i] <= c.stand_on_range and tc_cur[i] > 0.0
                                                 and dh_cur[i] < c.stand_on_dcpa):
                self.triggered[i] = True                             # 17(a)(ii), 17(b)
        self.closest = [min(a, float(b)) for a, b in zip(self.closest, rng)]
        roles = self.roles
        live = np.array([r is not None and not d for r, d in zip(roles, self.done)], bool)
        give = np.array([r in enc.GIVE_WAY for r in roles], bool)
        standing = np.array([r in enc.STAND_ON for r in roles], bool)
        risky = np.array(self.risky, bool)
        # a duty begins within act_range and lasts until past and clear (an alteration that
        # opens the range beyond act_range does not end it)
        self.acting = [a or bool(x) for a, x in zip(self.acting, live & give
                                                     & (risky | risk_ref)
                                                     & (rng <= c.act_range))]
        self.duty = live & np.array(self.acting, bool)
        if not self.duty.any():
            self.held = None
        self.stand = (live & standing & (risky | risk_cur) & ~np.array(self.triggered, bool)
                      & (not self.duty.any()))
        self.floors = [i for i in range(k) if roles[i] == enc.CROSSING_STAND_ON
                       and self.risky[i] and not self.done[i] and rng[i] > c.close_quarters
                       and (tc_cur[i] > 0.0 or tc_ref[i] > 0.0
                            or rng[i] < self.closest[i] + FLOOR_OPEN)]
        self.info = {"roles": list(roles), "duty": self.duty.tolist(),
                     "stand_on": self.stand.tolist(), "floors": list(self.floors),
                     "held": self.held}

    def penalty(self, own: ShipState, traffic: Traffic, speed: np.ndarray, chi: np.ndarray,
                pred: tuple, times: np.ndarray) -> np.ndarray:
        """``kappa_role`` times the number of role constraints each behaviour breaks, ``(B,)``
        (``speed``, ``chi`` the behaviours' factors and steered offsets; ``pred`` the own-ship
        predictions ``(x, y, chi, u)``, each ``(B, N)``; ``traffic`` the full picture)."""
        from colav.colregs import encounters as enc

        c = self.config
        b = len(speed)
        broken = np.zeros(b)
        if not len(self.roles):
            return broken
        keep = (speed >= 1.0) & (chi == 0.0)
        ox, oy, ochi, ou = pred
        if self.duty.any():
            duty_roles = {self.roles[i] for i in np.flatnonzero(self.duty)}
            # an overtaking ship slowed behind the other never passes it: only a course
            # alteration is its apparent action, and its speed is not held (§2.9, R2)
            by_course = duty_roles == {enc.OVERTAKING}
            turn = np.abs((ochi - own.course + math.pi) % TWO_PI - math.pi).max(axis=1)
            apparent = turn >= math.radians(c.min_alteration) - 1e-9
            if not by_course:
                apparent |= speed <= c.apparent_speed + 1e-9
            broken += ~apparent
            if duty_roles & {enc.HEAD_ON, enc.CROSSING_GIVE_WAY}:
                broken += chi < 0.0                                   # rules 14, 15
            for i in np.flatnonzero(self.duty):
                if self.roles[i] == enc.CROSSING_GIVE_WAY:
                    broken += self._crosses_ahead(traffic, i, ox, oy, times, own)
            if self.held is not None:
                p_h, chi_h = self.held
                side = math.copysign(1.0, chi_h)
                ok = (by_course | (speed <= p_h + 1e-9)) & (
                    (chi_h == 0.0) | (side * chi >= abs(chi_h) - 1e-9) | (speed == 0.0))
                broken += ~ok
        if self.stand.any():
            broken += ~keep                                           # 17(a)(i)
        for i in self.floors:                                         # 17(c)
            tx = traffic.position[i, 0] + traffic.velocity[i, 0] * times
            ty = traffic.position[i, 1] + traffic.velocity[i, 1] * times
            rx, ry = tx[None] - ox, ty[None] - oy
            wx = traffic.velocity[i, 0] - ou * np.cos(ochi)
            wy = traffic.velocity[i, 1] - ou * np.sin(ochi)
            near = (rx * wx + ry * wy < 0.0) & (rx * rx + ry * ry > c.close_quarters ** 2)
            port = (ochi - self.kept[i] + math.pi) % TWO_PI - math.pi \
                < -math.radians(c.floor_tolerance)
            broken += (near & port).any(axis=1)
        return c.kappa_role * broken

    @staticmethod
    def _crosses_ahead(traffic: Traffic, i: int, ox, oy, times, own: ShipState) -> np.ndarray:
        """Does each behaviour's prediction cross target ``i``'s course line ahead of its
        centre? (The own ship's side of the line, from ``t0`` over the samples, changes sign
        where, interpolated, it is ahead of the target's centre: the judge's "crossed ahead"
        on the target's heading line.)"""
        vx, vy = traffic.velocity[i]
        s = math.hypot(vx, vy)
        b = ox.shape[0]
        if s < 1e-9:
            return np.zeros(b, bool)
        ux, uy = vx / s, vy / s
        x0, y0 = traffic.position[i]
        rx = np.concatenate([np.full((b, 1), own.x - x0), ox - (x0 + vx * times)[None]], 1)
        ry = np.concatenate([np.full((b, 1), own.y - y0), oy - (y0 + vy * times)[None]], 1)
        lat = ux * ry - uy * rx
        along = ux * rx + uy * ry
        l0, l1 = lat[:, :-1], lat[:, 1:]
        flip = (l0 > 0.0) != (l1 > 0.0)
        w = np.where(flip, l0 / np.where(flip, l0 - l1, 1.0), 0.0)
        at = along[:, :-1] + w * (along[:, 1:] - along[:, :-1])
        return (flip & (at > 0.0)).any(axis=1)

    def chosen(self, speed: float, chi: float) -> None:
        """Record the chosen behaviour: held while a give-way duty lasts."""
        if len(self.roles) and self.duty.any():
            if self.held is not None or not (speed >= 1.0 and chi == 0.0):
                self.held = (float(speed), float(chi))
        self.info["held"] = self.held


# -- the planner ---------------------------------------------------------------------------------
class SBMPCPlanner:
    """SB-MPC (see the module docstring) as a :class:`~colav.baselines.base.Planner`.

    ``plan`` returns a relative :class:`Command` (the chosen course offset and speed factor).
    The route the LOS follows is ``route`` (a :class:`Route` or a zero-argument callable
    returning one; :class:`SBMPCPolicy` passes the env's path); without one it is the
    straight leg through the ship along the guidance course. ``yaw_rate`` [rad/s] starts
    the prediction's turn (0 if unknown). Both may also be set as attributes before
    ``plan`` (they are used for one plan and cleared).

    Inactive (no target within ``d_relevant`` that is not yet passed, no land within reach)
    it keeps the guidance and forgets its previous choice, as psbmpc does.
    ``last_evaluation`` holds the last plan's :class:`Evaluation` (None if inactive).
    """

    name = "sbmpc"

    def __init__(self, config: SBMPCConfig | None = None):
        self.config = config or SBMPCConfig()
        self.speed_factors, self.offsets = behaviours(self.config)
        self.times = self.config.dt * np.arange(1, self.config.n_samples + 1)
        # psbmpc: no offset at a standstill, so every P < 0.1 behaviour steers alike
        steer = np.stack([np.where(self.speed_factors < 0.1, 0.0, self.offsets),
                          self.speed_factors], axis=1)
        uniq, back = np.unique(steer, axis=0, return_inverse=True)
        self._steering = (uniq, back.reshape(-1))
        self._steered = np.where(self.speed_factors < 0.1, 0.0, self.offsets)
        self.roles = RoleState(self.config) if self.config.colreg_roles else None
        self.route = None
        self.yaw_rate = None
        self.last = (1.0, 0.0)
        self.last_evaluation: Evaluation | None = None

    def reset(self) -> None:
        self.last = (1.0, 0.0)
        self.last_evaluation: Evaluation | None = None
        if self.roles is not None:
            self.roles.reset()

    def _land_near(self, own: ShipState, land) -> bool:
        if land is None or not len(land):
            return False
        c = self.config
        reach = (c.top_speed * c.horizon + 0.5 * own.length + c.d_land_safe
                 + (math.log(1e3) / c.g_3 if c.g_3 > 0 else 1e4))
        return bool(land.near_hull(own.x, own.y, reach))

    def evaluate(self, own: ShipState, traffic: Traffic, guidance_course: float,
                 guidance_speed: float, route=None, yaw_rate: float = 0.0) -> Evaluation | None:
        """Every behaviour's prediction and cost against the previous choice, or None where
        the planner is inactive (see the class docstring)."""
        c = self.config
        if self.roles is not None:
            self.roles.update(own, traffic, guidance_course, guidance_speed)
        if len(traffic):
            flags = initial_flags(own, traffic, c)
            sel = flags["d"] <= c.d_relevant
            targets_active = bool(np.any(sel & ~flags["passed"]))
        else:
            flags, sel, targets_active = {}, np.zeros(0, bool), False
        land_near = self._land_near(own, traffic.land)
        duties = self.roles is not None and bool(self.roles.duty.any() or self.roles.stand.any()
                                                 or self.roles.floors)
        if not (targets_active or land_near or duties):
            return None
        if callable(route):
            route = route()
        if route is None:
            route = Route.straight(own.x, own.y, guidance_course)
        psi0 = own.course if own.heading is None else own.heading
        P, chi = self.speed_factors, self.offsets
        u, back = self._steering  # behaviours that steer alike (every P = 0) predicted once
        pred = predict_own(route, own.x, own.y, psi0, float(yaw_rate), own.speed,
                           route.project(own.x, own.y), u[:, 0], u[:, 1] * guidance_speed, c)
        own_xy = tuple(a[back] for a in pred)
        tr = Traffic(traffic.position[sel], traffic.velocity[sel], traffic.length[sel],
                     traffic.beam[sel])
        fl = {key: v[sel] for key, v in flags.items()}
        per_target = (obstacle_costs(*own_xy, self.times, chi, own.length, tr, fl, c)
                      if len(tr) else np.zeros((len(P), 0)))
        if self.roles is not None and self.roles.stand.any():
            # 17(a)(i): a stand-on ship expects the give-way ship to act; its straight-line
            # prediction is not what it must avoid until 17(a)(ii)
            per_target = np.where(self.roles.stand[sel][None, :], 0.0, per_target)
        ground = (grounding_costs(own_xy[0], own_xy[1], self.times, traffic.land, own.length,
                                  c) if land_near else np.zeros(len(P)))
        f, g = control_costs(P, chi, self.last, c)
        role = (None if self.roles is None else
                self.roles.penalty(own, traffic, P, self._steered, own_xy, self.times))
        return Evaluation(own_xy, tr, fl, np.flatnonzero(sel), CostTerms(per_target, ground,
                                                                          f, g, role))

    def plan(self, t: float, own: ShipState, traffic: Traffic, guidance_course: float,
             guidance_speed: float, route=None, yaw_rate: float | None = None) -> Command:
        route = route if route is not None else self.route
        yaw_rate = yaw_rate if yaw_rate is not None else self.yaw_rate
        self.route = self.yaw_rate = None
        ev = self.evaluate(own, traffic, guidance_course, guidance_speed, route,
                           float(yaw_rate or 0.0))
        self.last_evaluation = ev
        if ev is None:
            self.last = (1.0, 0.0)
            if self.roles is not None:
                self.roles.held = None
            return Command(0.0, 1.0, info={"active": False})
        total = ev.terms.total
        best = int(np.argmin(total))
        p_best, chi_best = float(self.speed_factors[best]), float(self.offsets[best])
        if p_best == 0.0:  # psbmpc: no course offset at a standstill
            chi_best = 0.0
        self.last = (p_best, chi_best)
        info = {"active": True, "cost": float(total[best]), "keep_cost": float(total[0])}
        if self.roles is not None:
            self.roles.chosen(p_best, chi_best)
            info["roles"] = dict(self.roles.info)
        return Command(chi_best, p_best, info=info)


@dataclass
class Evaluation:
    """One active evaluation of :meth:`SBMPCPlanner.evaluate`."""

    own: tuple
    """The own-ship predictions ``(x, y, chi, u)``, each ``(B, N)`` (:func:`predict_own`)."""
    traffic: Traffic
    """The targets in the cost (those within ``d_relevant``)."""
    flags: dict
    """Their situation at ``t0`` (:func:`initial_flags`)."""
    index: np.ndarray
    """Their indices in the traffic picture."""
    terms: CostTerms
    """The cost terms."""


class SBMPCPolicy(PlannerPolicy):
    """The SB-MPC own ship (``--policy colav.baselines.sbmpc:SBMPCPolicy``): LOS on the env's
    path, a new SB-MPC plan every 5 s (colav-sim's ``SBMPCWrapper`` period), the chosen offset
    applied to the live LOS course and the speed factor to the start speed, steered through
    :class:`~colav.baselines.base.CourseSpeedController` on the real dynamics. The planner
    predicts the same LOS on the env's path (the next ``top_speed * horizon`` metres) from
    the own ship's yaw rate."""

    def __init__(self, config: SBMPCConfig | None = None, replan_interval: float = 5.0):
        cfg = config or SBMPCConfig()
        super().__init__(SBMPCPlanner(cfg), replan_interval=replan_interval,
                         lookahead=cfg.lookahead, name="sbmpc")
        self._reach = cfg.top_speed * cfg.horizon * 1.2 + cfg.lookahead + 100.0

    def guidance_course(self, world) -> float:
        chi = super().guidance_course(world)
        path, s, reach = world.path, self._s, self._reach
        self.planner.route = lambda: Route.of_path(path, s, reach)
        self.planner.yaw_rate = float(world.own.r)
        return chi

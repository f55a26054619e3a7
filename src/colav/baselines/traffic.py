r"""Target ships steered by a classical planner: rule-following, SB-MPC and VO traffic.

:class:`PlannedTargetShips` is a :class:`~colav.world.obstacles.TargetShips` whose ships each
carry their own behaviour: ``"none"`` (the scripted motion of the base class, bit for bit:
constant velocity or the timed track), ``"rules"`` (:mod:`colav.baselines.rules`),
``"sbmpc"`` (:mod:`colav.baselines.sbmpc`), ``"vo"`` (:mod:`colav.baselines.vo`), or a
``"module:Class"`` planner spec. Every planned ship has its own planner instance and

* **sees** the other vessels as an AIS plot does, from its own bridge: a
  :class:`~colav.baselines.base.Traffic` of the own ship (position, velocity over ground and
  hull size from the world) and every other target ship, in a fixed order (own ship first,
  then the other targets by index; the order never changes during an episode, so a planner may
  keep per-vessel state by index), plus the scenario's land polygons;
* **classifies** the encounters itself (the planner judges from the bridge it is given);
* **follows its own guidance**: LOS (look-ahead :attr:`TargetShipConfig.lookahead` ship
  lengths) along its original track -- the straight line of its start course, or the legs of
  its timed track (the last leg extended) -- at its original speed (the leg speed); the
  planner's relative command (course offset, speed factor) is applied to that live guidance
  until the next plan, every :attr:`TargetShipConfig.replan_interval` seconds, as
  :class:`~colav.baselines.base.PlannerPolicy` does for the own ship;
* **moves** as a kinematic vessel (below), deterministic: the same episode gives the same
  motion bit for bit (no randomness at all; every update is in ship-index order).

Kinematic model of a 50-200 m ship (per ship, vectorised over the planned ships; exact
first-order step over each sub-step ``h`` <= :attr:`TargetShipConfig.max_substep`)::

    dchi = clip(wrap(chi_c - chi) (1 - exp(-h / T_chi)), -r_max h, +r_max h)
    dU   = clip((U_c - U) (1 - exp(-h / T_U)),           -a_max h, +a_max h)
    r_max = min(max_turn_rate, U / (tactical_diameter L / 2))
    a_max = max(U_0, 1 m/s)^2 / (2 stopping_reach L)

and the position moves along the mid-step course at the mid-step speed; the heading is the
course (no drift). ``r_max``: the steady turn of a ship that just meets IMO's turning-ability
criterion (tactical diameter <= 5 L, resolution MSC.137(76), Standards for Ship
Manoeuvrability, 2002, §5.3.1), capped at 1 deg/s (the turn rate of
:class:`colav.scenarios.encounters.ReactiveTargetShips`); ``a_max``: the mean deceleration of
a crash stop from the ship's start speed within IMO's stopping criterion (track reach <= 15 L,
MSC.137(76) §5.3.4), used for speeding up too. Both are the least a compliant ship can do:
a 150 m ship at 6 m/s turns at most 0.9 deg/s and changes speed by at most 0.5 m/s a minute,
so it avoids by course, as large ships do. Time constants (colav choice): ``T_chi`` = 30 s,
of the order of a merchant ship's first-order (Nomoto) yaw time constant (Nomoto, Taguchi,
Honda, Hirano 1957, "On the steering qualities of ships", International Shipbuilding Progress
4(35)); ``T_U`` = 60 s.

The ships need the world (the own ship) to plan, so :meth:`PlannedTargetShips.set_time` moves
forward step by step and must be called with increasing times (``t <= 0`` resets), as for
:class:`~colav.scenarios.encounters.ReactiveTargetShips`: the batched core
(:class:`colav.sim.batch.BatchSim`) keeps ``world.own`` current and calls ``set_time`` every
step for such ships. A plan at time ``t`` reads every vessel at ``t`` (the own ship already
moved there, the targets just moved there), so all ships plan on one consistent picture and
the result does not depend on the order in which they are asked.

:func:`plan_traffic` turns a built world's target ships into planned ones (what the scenarios
call), :func:`target_verdicts` judges an episode from a target ship's bridge.
"""

from __future__ import annotations

import importlib
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from colav import kernels as _kernels
from colav.baselines.base import KEEP, Command, ShipState, Traffic, planner_land
from colav.config import ConfigError, check_range
from colav.geometry import TWO_PI
from colav.kernels import _jit
from colav.world.obstacles import TargetShips

PLANNERS: dict[str, str] = {
    "rules": "colav.baselines.rules:RulesPlanner",
    "sbmpc": "colav.baselines.traffic:SBMPCTargetPlanner",
    "vo": "colav.baselines.traffic:VOTargetPlanner",
}
"""The planner of each behaviour name (``"module:Class"``). A class with a
``for_target_ship(info)`` classmethod is made by it, one per ship, from that ship's
:class:`TargetShipInfo`; any other is called with no arguments."""

BEHAVIOURS = ("none", *PLANNERS)
"""Valid target-ship behaviour names (besides ``"module:Class"`` planner specs)."""


# -- behaviour names ---------------------------------------------------------------------------
def _valid_text(extra: Sequence[str] = ()) -> str:
    return ", ".join(map(repr, (*BEHAVIOURS[:1], *extra, *BEHAVIOURS[1:]))) + \
        " or a 'module:Class' planner"


def _check_name(where: str, value: Any, extra: Sequence[str] = ()) -> None:
    ok = isinstance(value, str) and (value in BEHAVIOURS or value in extra or (
        ":" in value and all(p.strip() for p in value.split(":", 1))))
    if not ok:
        raise ConfigError(f"{where} must be one of {_valid_text(extra)}, got {value!r}")


def check_behaviour(owner: str, name: str, value: Any, extra: Sequence[str] = ()) -> None:
    """Validate one behaviour name (``owner.name`` in the error, with the valid names)."""
    _check_name(f"{owner}.{name}", value, extra)


def check_behaviours(owner: str, name: str, value: Any, n: int | None = None,
                     extra: Sequence[str] = ()) -> str | tuple[str, ...]:
    """Validate a ``ts_behaviour`` option: one behaviour name for every ship, or a per-ship
    list (``n`` entries when ``n`` is given). Returns it normalised (a list becomes a tuple);
    an error names ``owner.name``, the bad entry's ship index and the valid names. ``extra``:
    further names the caller accepts (the encounters' ``"colreg"``)."""
    if isinstance(value, str):
        _check_name(f"{owner}.{name}", value, extra)
        return value
    if not isinstance(value, list | tuple) or not value:
        raise ConfigError(f"{owner}.{name} must be a behaviour name ({_valid_text(extra)}) or "
                          f"a non-empty list of them, one per target ship; got {value!r}")
    for k, v in enumerate(value):
        _check_name(f"{owner}.{name}[{k}] (target ship {k})", v, extra)
    if n is not None and len(value) != n:
        raise ConfigError(f"{owner}.{name} lists {len(value)} behaviours for {n} target ships")
    return tuple(value)


def per_ship(value: str | Sequence[str], n: int) -> list[str]:
    """A ``ts_behaviour`` option as one name per ship."""
    if isinstance(value, str):
        return [value] * n
    if len(value) != n:
        raise ConfigError(f"ts_behaviour lists {len(value)} behaviours for {n} target ships")
    return list(value)


_FACTORIES: dict[str, Any] = {}


def planner_factory(behaviour: str, ship: int | None = None):
    """What makes a new planner for ``behaviour`` (a :data:`PLANNERS` name or a
    ``"module:Class"`` spec; :func:`make_planner` calls it); a clear error when it cannot be
    imported."""
    spec = PLANNERS.get(behaviour, behaviour)
    if spec in _FACTORIES:
        return _FACTORIES[spec]
    who = "" if ship is None else f"target ship {ship}: "
    module, _, attr = spec.partition(":")
    try:
        obj = getattr(importlib.import_module(module), attr)
    except (ImportError, AttributeError) as e:
        raise ConfigError(f"{who}behaviour {behaviour!r} needs the planner {spec}, which cannot "
                          f"be imported ({type(e).__name__}: {e})") from None
    _FACTORIES[spec] = obj
    return obj


def make_planner(behaviour: str, info: TargetShipInfo):
    """A new planner for the ship ``info`` describes: ``for_target_ship(info)`` where the
    planner class has it, else the class called with no arguments."""
    obj = planner_factory(behaviour, info.index)
    hook = getattr(obj, "for_target_ship", None)
    return hook(info) if hook is not None else obj()


@dataclass(frozen=True)
class TargetShipInfo:
    """What a planner may want to know about the target ship it steers (its kinematics and
    guidance, :class:`PlannedTargetShips`), given to ``for_target_ship(info)``."""

    index: int
    """The ship's index in the world's target ships."""
    length: float
    """Hull length [m]."""
    beam: float
    """Hull beam [m]."""
    speed: float
    """Nominal (guidance) speed at the start [m/s]."""
    lookahead: float
    """LOS look-ahead distance [m]."""
    course_time_constant: float
    """First-order course time constant [s]."""
    speed_time_constant: float
    """First-order speed time constant [s]."""
    turning_radius: float
    """Smallest turning radius at the nominal speed: max(D L / 2, U / max_turn_rate) [m]."""
    max_turn_rate: float
    """Turn-rate cap [rad/s]."""
    max_acceleration: float
    """Speed-change limit [m/s^2]."""
    replan_interval: float
    """Seconds between two plans [s]."""
    max_speed: float = math.nan
    """Highest guidance speed of any of its legs [m/s] (NaN: ``speed``)."""
    leg: Any = field(default=None, compare=False, repr=False)
    """``leg()`` -> ``(x, y, course, length)`` of the guidance leg the ship follows now (its
    start line, or the current leg of its timed track; length inf for the last)."""


class _Leg:
    """``leg()`` of :class:`TargetShipInfo` (a plain object, so the ships still pickle)."""

    def __init__(self, ships, j: int):
        self.ships, self.j = ships, j

    def __call__(self) -> tuple[float, float, float, float]:
        s, j = self.ships, self.j
        ax, ay, _, _, alpha, ln, _ = s._legs[j][s._leg[j]]
        return ax, ay, alpha, ln

    def ahead(self, reach: float, max_turn: float = math.radians(120.0)) -> np.ndarray:
        """The guidance polyline the ship follows from the start of its current leg: that leg
        and the next ones, until ``reach`` metres past the current leg's start are covered
        (the last leg extended); it ends at a vertex where the track turns by more than
        ``max_turn`` (a shuttle's quay: the ship turns back there). Points ``(m, 2)``."""
        s, j = self.ships, self.j
        legs, i = s._legs[j], int(s._leg[j])
        ax, ay, dx, dy, alpha, ln, _ = legs[i]
        pts = [(ax, ay)]
        done = 0.0
        while True:
            if not math.isfinite(ln) or done + ln >= reach:
                step = max(reach - done, 1.0)
                pts.append((ax + step * dx, ay + step * dy))
                break
            pts.append((ax + ln * dx, ay + ln * dy))
            done += ln
            i += 1
            if i >= len(legs):
                break
            nx, ny, ndx, ndy, nalpha, nln, _ = legs[i]
            turn = abs((nalpha - alpha + math.pi) % TWO_PI - math.pi)
            if turn > max_turn:
                break
            ax, ay, dx, dy, alpha, ln = nx, ny, ndx, ndy, nalpha, nln
        return np.array(pts, float)


# -- the configuration -------------------------------------------------------------------------
@dataclass(frozen=True)
class TargetShipConfig:
    """Kinematics, guidance and planning cadence of :class:`PlannedTargetShips`."""

    course_time_constant: float = 30.0
    """First-order course response time constant T_chi [s]. Source: colav choice, of the order
    of merchant ships' Nomoto yaw time constants (Nomoto et al. 1957)."""
    speed_time_constant: float = 60.0
    """First-order speed response time constant T_U [s]. Source: colav choice."""
    tactical_diameter: float = 5.0
    """Full-rudder turning diameter in ship lengths, for the turn-rate limit U / (D L / 2) [L].
    Source: IMO resolution MSC.137(76) §5.3.1 (tactical diameter <= 5 L)."""
    max_turn_rate: float = 1.0
    """Upper bound of the turn rate [deg/s]. Source: the turn rate of
    colav.scenarios.encounters.ReactiveTargetShips."""
    stopping_reach: float = 15.0
    """Crash-stop track reach in ship lengths, for the speed-change limit U0^2 / (2 S L)
    [L]. Source: IMO resolution MSC.137(76) §5.3.4 (track reach <= 15 L)."""
    lookahead: float = 5.0
    """LOS look-ahead distance along the ship's own track [L]. Source: colav choice, twice the
    IMO turning radius (2.5 L), so the return to the track does not overshoot."""
    replan_interval: float = 5.0
    """Seconds between two plans of a ship [s]. Source: colav-simulator's SB-MPC wrapper
    re-plans every >= 5 s (docs/baselines.md), as colav.baselines.base.PlannerPolicy."""
    picture_range: float | None = 3000.0
    """A ship plans only while some vessel is within this centre distance, else it keeps its
    guidance (KEEP) without asking its planner; None: always ask [m]. Source: colav choice,
    twice the 1.5 km sensor range and twice psbmpc's 1500 m activation range."""
    max_substep: float = 1.0
    """Longest integration sub-step [s]. Source: colav choice (the env step)."""

    def __post_init__(self):
        own = "TargetShipConfig"
        for name in ("course_time_constant", "speed_time_constant", "tactical_diameter",
                     "stopping_reach", "lookahead", "replan_interval", "max_substep"):
            check_range(own, name, getattr(self, name), 0.0, 1e5, low_open=True)
        check_range(own, "max_turn_rate", self.max_turn_rate, 0.0, 90.0, low_open=True,
                    unit="deg/s")
        check_range(own, "picture_range", self.picture_range, 0.0, 1e7, low_open=True,
                    unit="m", optional=True)


# -- the ships ---------------------------------------------------------------------------------
class PlannedTargetShips(TargetShips):
    """Target ships each steered by its own planner (see the module docstring).

    Args: those of :class:`~colav.world.obstacles.TargetShips`, and
        behaviours: one behaviour for every ship or one per ship: a :data:`BEHAVIOURS` name,
            a ``"module:Class"`` planner spec, or a planner object (used as it is: give each
            ship its own).
        config: :class:`TargetShipConfig` (or a mapping of its fields).
        world: the :class:`~colav.world.world.World` to read the own ship from (or call
            :meth:`attach` later).
    """

    def __init__(self, positions, courses, speeds, lengths, beams, tracks=None,
                 behaviours: Any = "none", config: TargetShipConfig | Mapping | None = None,
                 world=None):
        super().__init__(positions, courses, speeds, lengths, beams, tracks=tracks)
        n = len(self.p0)
        if config is None:
            config = TargetShipConfig()
        elif isinstance(config, Mapping):
            from colav.config import override

            config = override(TargetShipConfig(), config)
        self.config = config
        if isinstance(behaviours, str) or not isinstance(behaviours, Sequence):
            behaviours = [behaviours] * n
        if len(behaviours) != n:
            raise ConfigError(f"PlannedTargetShips: {len(behaviours)} behaviours for {n} ships")
        self.behaviour_specs: list = list(behaviours)
        """The behaviours as given (names, specs or planner objects), one per ship."""
        self.behaviours: list[str] = []
        self.planners: list = [None] * n
        for k, b in enumerate(behaviours):
            if isinstance(b, str):
                _check_name(f"target ship {k}: behaviour", b)
                if b != "none":
                    planner_factory(b, k)  # importable, or an error naming the ship
            elif not callable(getattr(b, "plan", None)):
                raise ConfigError(f"target ship {k}: a planner object needs plan(...), got {b!r}")
            self.behaviours.append(b if isinstance(b, str) else getattr(b, "name",
                                                                        type(b).__name__))
        self._pk = np.array([k for k, b in enumerate(behaviours) if not isinstance(b, str)
                             or b != "none"], np.intp)
        self._guidance()
        self._all_planned = len(self._pk) == n
        self._vbuf = np.zeros(self._body.shape)
        # ship k's picture: rows of (own ship, targets) without row k + 1
        self._rows = {int(k): np.array([0] + [j + 1 for j in range(n) if j != k], np.intp)
                      for k in self._pk}
        self._slot = {int(k): j for j, k in enumerate(self._pk)}
        self._sizes: dict = {}
        self.infos: list[TargetShipInfo] = []
        for j, k in enumerate(self._pk):
            info = self._info(j, k)
            self.infos.append(info)
            b = behaviours[k]
            self.planners[k] = make_planner(b, info) if isinstance(b, str) else b
        self.world = world
        self._reset_state()
        self.set_time(0.0)

    @classmethod
    def from_ships(cls, ships: TargetShips, behaviours: Any, config=None,
                   world=None) -> PlannedTargetShips:
        """The ships of ``ships`` (same starts, tracks and hulls) with ``behaviours``."""
        tracks = [None if tr is None else (tr[0].copy(), tr[1].copy()) for tr in ships.tracks]
        return cls(ships.p0, ships.course0, ships.speed0, ships.lengths, ships.beams, tracks,
                   behaviours=behaviours, config=config, world=world)

    def attach(self, world) -> None:
        """Read the own ship from ``world`` (a World whose ``ships`` is this object) and
        reset to its time."""
        self.world = world
        self.set_time(float(world.time))

    # -- guidance tables: one polyline of legs per planned ship ---------------------------------
    def _guidance(self) -> None:
        """Per planned ship its legs ``[(x, y, dx, dy, alpha, length, speed), ...]`` (a
        straight ship: one endless leg along its start course; a tracked ship: its track's
        legs of non-zero length, the last one endless), their padded table for the kernel
        and the ship's constants."""
        cfg = self.config
        self._legs: list[list[tuple]] = []
        self._track_info: list = []  # None, or (times, raw segment index of each leg)
        for k in self._pk:
            tr = self.tracks[k]
            if tr is None:
                c = float(self.course0[k])
                self._legs.append([(float(self.p0[k, 0]), float(self.p0[k, 1]), math.cos(c),
                                    math.sin(c), c, math.inf, float(self.speed0[k]))])
                self._track_info.append(None)
                continue
            t, xy = tr
            seg = np.diff(xy, axis=0)
            ln = np.hypot(seg[:, 0], seg[:, 1])
            idx = np.flatnonzero(ln > 1e-9)
            if not idx.size:  # a track that never moves: a ship at rest on it
                self._legs.append([(float(xy[0, 0]), float(xy[0, 1]), 1.0, 0.0, 0.0, math.inf,
                                    0.0)])
                self._track_info.append((t, np.zeros(1, np.intp)))
                continue
            legs = []
            for n_, g in enumerate(idx):
                dx, dy = float(seg[g, 0] / ln[g]), float(seg[g, 1] / ln[g])
                legs.append((float(xy[g, 0]), float(xy[g, 1]), dx, dy, math.atan2(dy, dx),
                             math.inf if n_ == len(idx) - 1 else float(ln[g]),
                             float(ln[g] / (t[g + 1] - t[g]))))
            self._legs.append(legs)
            self._track_info.append((t, idx))
        m = len(self._pk)
        nlegs = np.array([len(lg) for lg in self._legs], np.int64).reshape(m)
        self._legtab = np.zeros((m, int(nlegs.max(initial=1)), 7))
        for j, legs in enumerate(self._legs):
            self._legtab[j, :len(legs)] = legs
        # the kernel's state: one float and one int table (columns _X ... and _LEG ...), with
        # a named view of each column
        self._F = np.zeros((m, _NF))
        self._I = np.zeros((m, 3), np.int64)
        F, In = self._F, self._I
        (self._x, self._y, self._chi, self._u, self._chig, self._ug, self._cc, self._cs,
         self._lookahead, self._turn_radius, self._acc, self._crel, self._active) = F.T
        self._leg = In[:, _LEG]
        In[:, _NLEGS], In[:, _PK] = nlegs, self._pk
        L = self.lengths[self._pk].astype(float)
        F[:, _LOOK] = cfg.lookahead * L
        F[:, _RAD] = 0.5 * cfg.tactical_diameter * L
        self._max_rate = math.radians(cfg.max_turn_rate)
        top = np.array([max(lg[6] for lg in legs) for legs in self._legs]).reshape(m)
        F[:, _ACC] = np.maximum(top, 1.0) ** 2 / (2.0 * cfg.stopping_reach * L)

    def _info(self, j: int, k: int) -> TargetShipInfo:
        cfg = self.config
        u0 = self._legs[j][0][6]
        rate = self._max_rate
        return TargetShipInfo(
            index=int(k), length=float(self.lengths[k]), beam=float(self.beams[k]),
            speed=float(u0), max_speed=float(max(lg[6] for lg in self._legs[j])),
            lookahead=float(self._lookahead[j]),
            course_time_constant=cfg.course_time_constant,
            speed_time_constant=cfg.speed_time_constant,
            turning_radius=max(float(self._turn_radius[j]), u0 / rate), max_turn_rate=rate,
            max_acceleration=float(self._acc[j]), replan_interval=cfg.replan_interval,
            leg=_Leg(self, j))

    def _reset_state(self) -> None:
        m = len(self._pk)
        self.time = 0.0
        self._F[:, :_LOOK] = 0.0  # position, course, speed, guidance, command
        self._cs[:] = 1.0
        self._crel[:] = 1.0
        self._active[:] = 0.0
        self._leg[:] = 0
        self._waiting = []  # planned ships not yet started (timed tracks before their start)
        self._next = [0.0] * m
        self._cmd: list[Command] = [KEEP] * m
        self.commands: list[list] = [[] for _ in range(m)]
        for j, k in enumerate(self._pk):
            p = self.planners[k]
            if hasattr(p, "reset"):
                p.reset()
            if self._track_info[j] is None:
                self._x[j], self._y[j] = self.p0[k, 0], self.p0[k, 1]
                self._chi[j], self._u[j] = self.course0[k], self.speed0[k]
                self._active[j] = True
            else:
                self._waiting.append(j)

    def _activate(self, t: float) -> None:
        """Start the tracked ships whose first report time has come, on their track (the
        base class' interpolated position at ``t``, the course and speed of that leg)."""
        for j in list(self._waiting):
            times, idx = self._track_info[j]
            if t < times[0] - 1e-9:
                continue
            k = self._pk[j]
            xy = self.tracks[k][1]
            tc = min(max(t, float(times[0])), float(times[-1]))
            g = int(np.clip(np.searchsorted(times, tc, side="right") - 1, 0, len(times) - 2))
            w = (tc - times[g]) / (times[g + 1] - times[g])
            self._x[j] = xy[g, 0] + w * (xy[g + 1, 0] - xy[g, 0])
            self._y[j] = xy[g, 1] + w * (xy[g + 1, 1] - xy[g, 1])
            leg = int(np.clip(np.searchsorted(idx, g, side="right") - 1, 0, len(idx) - 1))
            self._leg[j] = leg
            lg = self._legs[j][leg]
            self._chi[j], self._u[j] = lg[4], lg[6]
            self._active[j] = True
            self._waiting.remove(j)

    # -- time -----------------------------------------------------------------------------------
    def set_time(self, t: float) -> None:
        if not hasattr(self, "_x"):  # the base class' constructor: scripted motion only
            super().set_time(t)
            return
        n_sub, h = 0, 0.0
        if t <= 0.0:
            self._reset_state()
        elif t < self.time - 1e-9:
            raise ValueError("PlannedTargetShips can only move forward in time (t <= 0 resets)")
        elif t > self.time:
            n_sub = max(1, int(math.ceil((t - self.time) / self.config.max_substep - 1e-9)))
            h = (t - self.time) / n_sub
        t0 = self.time
        if self._all_planned and not self._waiting:
            self.time = t  # every row is written by the kernel
        else:
            super().set_time(t)  # the scripted ships ("none") and the base arrays
        if self._pk.size:
            if self._waiting:  # sub-step by sub-step, starting tracked ships on time
                for i in range(n_sub):
                    self._activate(t0 + i * h)
                    self._kernel(1, h)
                self._activate(t)
                self._kernel(0, h)
            else:
                self._kernel(n_sub, h)
            if self.world is not None:
                self._plan(t)
        self._rotated = None
        # the kernel wrote every ship's hull unless some are scripted or not yet started
        self._vertices = self._vbuf if self._all_planned and not self._waiting else None

    def _kernel(self, n_sub: int, h: float) -> None:
        c = self.config
        f_chi = -math.expm1(-h / c.course_time_constant)
        f_u = -math.expm1(-h / c.speed_time_constant)
        _advance(n_sub, h, f_chi, f_u, self._max_rate, self._F, self._I, self._legtab,
                 self.position, self.heading, self.velocity, self._body, self._vbuf)

    @property
    def vertices(self) -> np.ndarray:
        """Hull vertices ``(n, 5, 2)`` at the current time (the base class' arithmetic, with
        no intermediate stack: headings change every step here)."""
        if self._vertices is None:
            c, s = np.cos(self.heading)[:, None], np.sin(self.heading)[:, None]
            bx, by = self._body[..., 0], self._body[..., 1]
            v = np.empty(self._body.shape)
            v[..., 0] = (c * bx - s * by) + self.position[:, 0, None]
            v[..., 1] = (s * bx + c * by) + self.position[:, 1, None]
            self._vertices = v
        return self._vertices

    # -- planning -------------------------------------------------------------------------------
    def picture(self, k: int, _all=None) -> tuple[ShipState, Traffic]:
        """Ship ``k``'s own state and its picture of the other vessels (own ship first, then
        the other target ships by index) at the current time."""
        w = self.world
        P, V = self._all_vessels() if _all is None else _all
        rows = self._rows[k]
        sizes = self._sizes.get(k)
        if sizes is None or sizes[2] is not w:
            others = rows[1:] - 1
            sizes = self._sizes[k] = (np.concatenate([[w.hull_length], self.lengths[others]]),
                                      np.concatenate([[w.hull_beam], self.beams[others]]), w)
        land = planner_land(w)
        j = self._slot[k]
        course, x, y = float(self._chi[j]), float(self._x[j]), float(self._y[j])
        me = ShipState(x, y, course, float(self._u[j]), float(self.lengths[k]),
                       float(self.beams[k]), heading=course)
        return me, Traffic(P[rows], V[rows], sizes[0], sizes[1], land)

    def _all_vessels(self) -> tuple[np.ndarray, np.ndarray]:
        """Positions and velocities ``(n + 1, 2)`` of the own ship (row 0) and the targets."""
        o = self.world.own
        P = np.empty((len(self) + 1, 2))
        V = np.empty((len(self) + 1, 2))
        P[0] = (o.x, o.y)
        V[0] = o.velocity
        P[1:] = self.position
        V[1:] = self.velocity
        return P, V

    def _plan(self, t: float) -> None:
        if not self._next or t < min(self._next) - 1e-9:
            return
        due = [j for j in range(len(self._pk))
               if self._active[j] and self._next[j] <= t + 1e-9]
        if not due:
            return
        rng = self.config.picture_range
        P, V = self._all_vessels()
        if rng is not None:  # the nearest other vessel of each ship (own ship included)
            d = np.hypot(P[:, None, 0] - P[None, :, 0], P[:, None, 1] - P[None, :, 1])
            np.fill_diagonal(d, np.inf)
            nearest = d.min(axis=1)
        for j in due:
            k = int(self._pk[j])
            self._next[j] = t + self.config.replan_interval
            if rng is not None and nearest[k + 1] > rng:
                self._set_command(j, KEEP)
                continue
            me, traffic = self.picture(k, (P, V))
            cmd = self.planners[k].plan(t, me, traffic, float(self._chig[j]),
                                        float(self._ug[j]))
            if not isinstance(cmd, Command):
                raise TypeError(f"target ship {k}: planner {self.behaviours[k]!r} returned "
                                f"{cmd!r}, not a colav.baselines.base.Command")
            self._set_command(j, cmd)
            self.commands[j].append((t, cmd))

    def _set_command(self, j: int, cmd: Command) -> None:
        self._cmd[j] = cmd
        self._cc[j], self._cs[j], self._crel[j] = cmd.course, cmd.speed, cmd.relative

    def command(self, k: int) -> Command | None:
        """The command ship ``k`` steers by now (None for a scripted ship)."""
        j = np.flatnonzero(self._pk == k)
        return self._cmd[int(j[0])] if j.size else None


# -- the compiled step ------------------------------------------------------------------------
_X, _Y, _CHI, _U, _CHIG, _UG, _CC, _CS, _LOOK, _RAD, _ACC, _CREL, _ACTIVE = range(13)
"""Columns of the kernel's float table: position, course, speed, guidance course and speed
now, command (course, speed), LOS look-ahead, turning radius, speed-change limit, command
relative (1/0), ship started (1/0)."""
_NF = 13
_LEG, _NLEGS, _PK = range(3)
"""Columns of its int table: current leg, number of legs, index among the target ships."""


REVERSAL = math.radians(170.0)
"""A planned ship whose commanded course lies more than this to port of its course turns to
starboard instead (colav choice): a turn back by about 180 deg (a ferry at its quay, where the
next leg is the reverse one) would otherwise go to the side that the rounding of wrap(+-pi)
picks, so that a rotated scene could turn the other way. Starboard: rule 2 good seamanship for
a vessel turning round, as the own ship's rules planner only ever alters to starboard."""


def _los_one(j, F, In, legtab):
    """LOS course and leg speed of planned ship ``j`` at its position, switching to the next
    leg once past the end of the current one (the last is endless)."""
    x, y = F[j, _X], F[j, _Y]
    while True:
        lg = legtab[j, In[j, _LEG]]
        rx, ry = x - lg[0], y - lg[1]
        if In[j, _LEG] >= In[j, _NLEGS] - 1 or rx * lg[2] + ry * lg[3] < lg[5]:
            break
        In[j, _LEG] += 1
    e = ry * lg[2] - rx * lg[3]  # cross-track error, + to starboard of the leg
    return lg[4] + math.atan2(-e, F[j, _LOOK]), lg[6]


def _advance_py(n_sub, h, f_chi, f_u, max_rate, F, In, legtab, pos, head, vel, body, verts):
    """``n_sub`` sub-steps of ``h`` seconds of every started planned ship (the module
    docstring's model), then its guidance now (columns ``_CHIG``, ``_UG``) and its rows of
    the base arrays ``pos``, ``head``, ``vel`` and of the hull vertices ``verts`` (``body``
    rotated and moved, as :attr:`TargetShips.vertices`)."""
    for j in range(F.shape[0]):
        if F[j, _ACTIVE] == 0.0:
            continue
        for _ in range(n_sub):
            g, w = _los_one(j, F, In, legtab)
            if F[j, _CREL] != 0.0:
                chi_c, u_c = g + F[j, _CC], F[j, _CS] * w
            else:
                chi_c, u_c = F[j, _CC], F[j, _CS]
            c0, u0 = F[j, _CHI], F[j, _U]
            lim = min(max_rate, u0 / F[j, _RAD]) * h
            err = (chi_c - c0 + math.pi) % TWO_PI - math.pi
            if err < -REVERSAL:  # turning (nearly) round: to starboard, whatever the rounding
                err += TWO_PI
            dchi = min(max(err * f_chi, -lim), lim)
            a = F[j, _ACC] * h
            du = min(max((max(u_c, 0.0) - u0) * f_u, -a), a)
            chi_m, s = c0 + 0.5 * dchi, (u0 + 0.5 * du) * h
            F[j, _X] += s * math.cos(chi_m)
            F[j, _Y] += s * math.sin(chi_m)
            F[j, _CHI] = (c0 + dchi + math.pi) % TWO_PI - math.pi
            F[j, _U] = max(u0 + du, 0.0)
        F[j, _CHIG], F[j, _UG] = _los_one(j, F, In, legtab)
        k = In[j, _PK]
        x, y, chi, u = F[j, _X], F[j, _Y], F[j, _CHI], F[j, _U]
        pos[k, 0], pos[k, 1] = x, y
        head[k] = chi
        c, sn = math.cos(chi), math.sin(chi)
        vel[k, 0], vel[k, 1] = u * c, u * sn
        for i in range(body.shape[1]):
            bx, by = body[k, i, 0], body[k, i, 1]
            verts[k, i, 0] = (c * bx - sn * by) + x
            verts[k, i, 1] = (sn * bx + c * by) + y


if _kernels.ENABLED:
    _los_one = _jit(_los_one)
    _advance = _jit(_advance_py)
else:  # pragma: no cover - numba missing or disabled
    _advance = _advance_py


# -- SB-MPC on a target ship ------------------------------------------------------------------
class SBMPCTargetPlanner:
    """:class:`colav.baselines.sbmpc.SBMPCPlanner` steering a target ship (behaviour
    ``"sbmpc"``): its own-ship prediction is set to the target's kinematics (look-ahead,
    course time constant, turning radius, speed response of :class:`TargetShipInfo`; no rate
    lag, no sideslip) and its route to the ship's current guidance leg, so that it predicts
    the motion the ship will really make. The speed: a target ship's speed follows its command
    as a first-order lag (``T_U``) with no controller in between, so the prediction has
    ``speed_gain = 0`` (SB-MPC's surge command is then ``u_ref / top_speed``, and its surge
    relaxes to ``u_ref`` with ``surge_time_constant = T_U``: the target's own law) and
    ``top_speed`` = the highest leg speed (a reference at ``top_speed`` is full thrust there,
    so a lower one would cap a faster later leg). The one difference left is the target's
    speed-change limit ``a_max``, which SB-MPC's model has no term for; it binds only for a
    speed step above ``a_max T_U`` (0.72 m/s for a 100 m ship at 6 m/s), which with the one
    speed factor happens only where a timed track changes speed. Its behaviours are the course
    offsets at the
    guidance speed only (``speed_factors = (1,)``): a ship that needs many minutes to change
    speed (the IMO stopping bound) avoids by course, and a speed factor it cannot reach in the
    encounter would be a choice it does not carry out. Where ``SBMPCPlanner`` has its own
    ``for_target_ship``, that is used instead."""

    name = "sbmpc"

    @classmethod
    def for_target_ship(cls, info: TargetShipInfo):
        from colav.baselines.sbmpc import SBMPCPlanner

        own = getattr(SBMPCPlanner, "for_target_ship", None)
        return own(info) if own is not None else cls(info)

    def __init__(self, info: TargetShipInfo):
        import dataclasses

        from colav.baselines.sbmpc import SBMPCConfig, SBMPCPlanner

        names = {f.name for f in dataclasses.fields(SBMPCConfig)}
        top = max(info.speed, info.max_speed if math.isfinite(info.max_speed) else 0.0, 0.1)
        want = {"lookahead": info.lookahead, "course_time_constant": info.course_time_constant,
                "rate_time_constant": 1e-3, "turning_radius": info.turning_radius,
                "sideslip_time": 0.0, "surge_time_constant": info.speed_time_constant,
                "top_speed": top, "speed_gain": 0.0, "speed_factors": (1.0,)}
        self.config = dataclasses.replace(SBMPCConfig(), **{k: v for k, v in want.items()
                                                            if k in names})
        self.inner = SBMPCPlanner(self.config)
        self.info = info

    def reset(self) -> None:
        self.inner.reset()

    def plan(self, t, own, traffic, guidance_course, guidance_speed):
        from colav.baselines.sbmpc import Route

        leg = self.info.leg
        if leg is not None and hasattr(self.inner, "route"):
            x, y, course, length = leg()
            if not math.isfinite(length):  # a straight ship, or the last leg of a track
                self.inner.route = Route.straight(x, y, course, behind=1.0, ahead=1e5)
            else:  # the legs ahead, as the ship's LOS will follow them
                self.inner.route = _polyline_route(Route, leg.ahead(self._reach))
        return self.inner.plan(t, own, traffic, guidance_course, guidance_speed)

    @property
    def _reach(self) -> float:
        c = self.config
        return c.top_speed * c.horizon * 1.2 + c.lookahead + 100.0

    def __getattr__(self, name):  # last_terms and the like
        if name == "inner":
            raise AttributeError(name)
        return getattr(self.inner, name)


def _polyline_route(route_cls, pts: np.ndarray, ds: float = 10.0):
    """A :class:`colav.baselines.sbmpc.Route` sampled every ``ds`` metres along the polyline
    ``pts`` (held at its end beyond it, 1 m of the first segment behind its start)."""
    seg = np.hypot(*np.diff(pts, axis=0).T)
    keep = np.r_[True, seg > 1e-9]
    pts = pts[keep]
    if len(pts) < 2:
        raise ValueError("a target ship's route needs two distinct points")
    cum = np.r_[0.0, np.cumsum(np.hypot(*np.diff(pts, axis=0).T))]
    s = np.r_[-1.0, np.arange(0.0, cum[-1], ds), cum[-1]]
    s = s[np.r_[True, np.diff(s) > 1e-9]]
    t0 = (pts[1] - pts[0]) / cum[1]
    xy = np.column_stack([np.interp(s, cum, pts[:, 0]), np.interp(s, cum, pts[:, 1])])
    xy[0] = pts[0] - t0  # 1 m behind the start, on the first segment's line
    # uniform spacing: resample once more on a grid of ds from -1 (the last point may be closer)
    n = int(math.ceil((cum[-1] + 1.0) / ds)) + 1
    g = -1.0 + ds * np.arange(n)
    gx = np.interp(g, s, xy[:, 0])
    gy = np.interp(g, s, xy[:, 1])
    return route_cls(-1.0, ds, np.column_stack([gx, gy]))


class VOTargetPlanner:
    """:class:`colav.baselines.vo.VOPlanner` steering a target ship (behaviour ``"vo"``): its
    candidate velocities are the courses at the guidance speed only (``speed_count = 1``, and
    so ``apparent_cost = 0``, the pure Kuwata cost). A velocity obstacle assumes the chosen
    velocity is reached at once; a large ship turns within a minute but changes speed over
    many (the IMO stopping bound), so a slower candidate is one it cannot carry out in the
    encounter (measured: docs/baselines.md §5). Where ``VOPlanner`` has its own
    ``for_target_ship``, that is used instead."""

    @classmethod
    def for_target_ship(cls, info: TargetShipInfo):
        import dataclasses

        from colav.baselines.vo import VOConfig, VOPlanner

        own = getattr(VOPlanner, "for_target_ship", None)
        if own is not None:
            return own(info)
        names = {f.name for f in dataclasses.fields(VOConfig)}
        want = {"speed_count": 1, "apparent_cost": 0.0}
        return VOPlanner(dataclasses.replace(VOConfig(), **{k: v for k, v in want.items()
                                                           if k in names}))


# -- scenarios' helper -------------------------------------------------------------------------
def plan_traffic(world, behaviours: Any, config=None):
    """Make ``world``'s target ships follow ``behaviours`` (one name or one per ship): a
    :class:`PlannedTargetShips` replaces them unless every ship is ``"none"``, then the world
    is returned unchanged. Returns ``world``."""
    ships = world.ships
    n = len(ships)
    names = per_ship(behaviours, n)
    if n == 0 or all(b == "none" for b in names):
        return world
    planned = PlannedTargetShips.from_ships(ships, names, config=config)
    world.ships = planned
    planned.attach(world)
    return world


def draw_behaviours(rng: np.random.Generator, n: int, share: float,
                    mix: Mapping[str, float]) -> list[str]:
    """Per-ship behaviours of mixed traffic: each of ``n`` ships is reactive with probability
    ``share``, with a behaviour drawn from ``mix`` ({name: weight}, in :data:`PLANNERS` order),
    else ``"none"``. Always draws ``2 n`` numbers from ``rng`` (one uniform, one choice per
    ship), whatever the outcome."""
    names = [k for k in PLANNERS if k in mix]
    p = np.array([float(mix[k]) for k in names])
    p = p / p.sum()
    reactive = rng.random(n) < share
    pick = rng.choice(len(names), size=n, p=p)
    return [names[int(c)] if r else "none" for r, c in zip(reactive, pick)]


def check_mix(owner: str, name: str, mix: Any) -> dict[str, float]:
    """Validate a behaviour mix {name: weight} over :data:`PLANNERS` names; returns it in the
    canonical order."""
    if not isinstance(mix, Mapping):
        raise ConfigError(f"{owner}.{name} must be a mapping {{behaviour: weight}} over "
                          f"{', '.join(map(repr, PLANNERS))}, got {mix!r}")
    bad = [k for k in mix if k not in PLANNERS]
    if bad:
        raise ConfigError(f"{owner}.{name}: unknown behaviours {bad}; valid: "
                          f"{', '.join(map(repr, PLANNERS))}")
    for k, v in mix.items():
        check_range(owner, f"{name}[{k!r}]", v, 0.0, 1e6)
    if not mix or sum(float(v) for v in mix.values()) <= 0:
        raise ConfigError(f"{owner}.{name} must have non-negative weights with a positive sum, "
                          f"got {dict(mix)!r}")
    return {k: float(mix[k]) for k in PLANNERS if k in mix}


# -- judging from a target's bridge ------------------------------------------------------------
def target_verdicts(record, k: int, preset=None, warn: bool = False) -> list:
    """The judge's verdicts of an episode seen from target ship ``k``'s bridge: ship ``k`` is
    the own ship (its recorded position, heading = course, speed over ground) and the other
    vessels are its targets -- verdict 0 is the recorded own ship, verdict ``i >= 1`` the other
    target ships in index order (:func:`colav.colregs.judge.judge_arrays`)."""
    from colav.colregs.judge import judge_arrays
    from colav.geometry import velocity_over_ground

    meta = record.meta or {}
    pos = np.asarray(record.ship_pos, float)[:, k]
    vel = np.asarray(record.ship_vel, float)[:, k]
    head = np.asarray(record.ship_heading, float)[:, k]
    T = len(record.t)
    me = np.zeros((T, 6))
    me[:, :2] = pos
    me[:, 2] = head
    me[:, 3] = np.hypot(vel[:, 0], vel[:, 1])
    own = np.asarray(record.own, float)
    ovx, ovy = velocity_over_ground(own[:, 2], own[:, 3], own[:, 4])
    n = record.ship_pos.shape[1]
    others = [j for j in range(n) if j != k]
    spos = np.concatenate([own[:, None, :2], record.ship_pos[:, others]], axis=1)
    svel = np.concatenate([np.stack([ovx, ovy], -1)[:, None], record.ship_vel[:, others]],
                          axis=1)
    shead = np.concatenate([own[:, None, 2], record.ship_heading[:, others]], axis=1)
    slen = np.concatenate([[meta.get("own_length", 12.55)], record.ship_length[others]])
    sbeam = np.concatenate([[meta.get("own_beam", 2.9)], record.ship_beam[others]])
    return judge_arrays(record.t, me, spos, svel, shead, slen, sbeam,
                        float(record.ship_length[k]), float(record.ship_beam[k]), preset,
                        warn=warn)


__all__ = ["BEHAVIOURS", "PLANNERS", "PlannedTargetShips", "SBMPCTargetPlanner",
           "TargetShipConfig", "TargetShipInfo", "VOTargetPlanner", "make_planner",
           "check_behaviour", "check_behaviours", "check_mix", "draw_behaviours", "per_ship",
           "plan_traffic", "planner_factory", "target_verdicts"]

r"""Optional COLREG passing-side term (a colav addition; **not** part of the thesis designs).

Why it exists (docs/agents.md, "what the rewards pay for"): with the thesis constants the
qualitative design pays a 35° starboard turn and a 35° port turn in head-on the same (−77
each) and pays crossing ahead of a give-way target about as well as giving way, so which side
an agent picks is an accident of training; the risk design pays the compliant manoeuvre best
but by too little to move an agent out of a "run from every ship" habit. This term makes the
reward say directly what the thesis criterion (and Rules 14, 15 and 17(c) in spirit) asks for.
It is off unless the ``colreg`` reward option is given, so ``reward="qualitative"`` and
``reward="risk"`` remain the thesis designs.

Definition (per step, for every target ship ``k``)

* **Latch.** When ship ``k`` first comes within :attr:`ColregTermConfig.latch_range` (the
  sensor range, where the agent first sees the ship) its situation is classified once, with the
  judge's rules (:func:`colav.colregs.encounters.classify`, preset ``colav``), and kept for the
  rest of the episode. Only ``head_on``, ``crossing_give_way`` and
  ``crossing_stand_on`` are penalised.
* **Head-on** (Rule 14: port to port). With the relative position :math:`p = p_{TS} - p_{OS}`
  and velocity :math:`w = v_{TS} - v_{OS}` (straight-line prediction from the current velocities)
  and :math:`t^* = -p\cdot w/|w|^2 > 0`, the TS's lateral offset at the CPA in the own ship's body
  frame is :math:`y^* = (p + w t^*)\cdot e_{stbd}` (positive to starboard). The penalty is
  :math:`\mathrm{clip}((y^* + m)/s, 0, 1)`: 0 when the TS is predicted to pass at least ``m``
  to port, 1 when it passes at least ``s - m`` to starboard, ½ on a collision course with
  ``s = 2m``. Applied while :math:`t^* > 0` and the range is within ``latch_range``.
* **Crossings** (thesis criterion: do not cross ahead of the TS). In the TS's frame (``h`` its
  course over ground, ``n`` the normal to starboard) the own ship is at along-track
  :math:`\xi = -p\cdot h` and lateral :math:`\eta = -p\cdot n`; it crosses the TS's track line
  after :math:`t_c = -\eta/\dot\eta` (if :math:`0 < t_c \le` ``horizon``), at the along-track
  position :math:`b = \xi + \dot\xi t_c` (:math:`b > 0`: ahead of the TS, the judge's
  "crossed ahead"). The penalty is :math:`\mathrm{clip}((b + m)/s, 0, 1)`: 0 when the own ship
  is predicted to pass at least ``m`` astern of the TS. Applied while the range is within
  ``crossing_range``.

The step reward gets :math:`r_{colreg} = -w_c \sum_k \mathrm{penalty}_k` added after Eq. 3.4.1
(outside the λ weighting), reported as ``reward_terms["colreg"]``; the collision step keeps
``r_coll`` alone.

The latch is the only state: it belongs to one :class:`~colav.world.world.World` and is cleared
when a transition from another world (a new episode) arrives, so the term needs no reset hook.
With a batch of env members each member's world has its own latch (kept per world object).
"""

from __future__ import annotations

import math
import weakref
from dataclasses import dataclass

from colav.colregs import encounters as enc
from colav.colregs.presets import get_preset
from colav.config import ConfigError
from colav.sensing.rangefinder import SENSOR_RANGE


@dataclass(frozen=True)
class ColregTermConfig:
    """Constants of the COLREG passing-side term (colav design, docs/rewards.md)."""

    weight: float = 1.0
    """Penalty w_c per step and ship at full violation [-]. Source: colav choice; over the
    ~100 steps of an encounter it exceeds the 10-60 return units by which the thesis rewards
    separate the two sides (docs/agents.md landscape table)."""
    latch_range: float = SENSOR_RANGE
    """Range at which a ship's situation is classified and latched [m]. Source: the sensor range
    S_r (thesis Table 3.3.2), the range at which the agent can first see the ship (the judge
    latches earlier, at its preset's r_stage2, from the recorded tracks)."""
    margin: float = 150.0
    """Passing distance m beyond which no penalty applies [m]: TS at least this far to port at the
    CPA (head-on), own ship at least this far astern of the TS (crossings). Source: colav choice,
    about one own tactical diameter (~170 m)."""
    width: float = 300.0
    """Width s of the linear ramp from penalty 0 to 1 [m]. Source: colav choice (= 2 m, so a
    collision course scores ½)."""
    crossing_range: float = SENSOR_RANGE
    """Range within which a latched crossing ship is penalised [m]. Source: colav choice, = the
    latch range (head-on ships always use the latch range). The stage-2 runs of the shipped
    agents (commit b2f87d0) had no such limit: set 1e9 to reproduce them."""
    horizon: float = 600.0
    """Longest predicted time to crossing the TS's track that still counts [s]. Source: colav
    choice: 2.5x the time to cover the latch range at the crossing scenarios' closing speed."""
    preset: str = "colav"
    """Judge threshold preset that classifies the situation [name]. Source: colav judge
    (colav.colregs.presets), so the term and the judge agree on the situation."""

    def __post_init__(self):
        for f in ("weight", "latch_range", "crossing_range", "margin", "width", "horizon"):
            v = getattr(self, f)
            if not (isinstance(v, int | float) and math.isfinite(v)):
                raise ConfigError(f"ColregTermConfig.{f} must be a finite number, got {v!r}")
        if self.weight < 0 or self.margin < 0:
            raise ConfigError("ColregTermConfig.weight and margin must be >= 0")
        if min(self.latch_range, self.crossing_range, self.width, self.horizon) <= 0:
            raise ConfigError("ColregTermConfig.latch_range, crossing_range, width and horizon "
                              "must be positive")
        try:
            get_preset(self.preset)
        except ValueError as e:
            raise ConfigError(f"ColregTermConfig.preset: {e}") from None


def _ramp(q: float, m: float, s: float) -> float:
    return min(1.0, max(0.0, (q + m) / s))


def head_on_penalty(px, py, wx, wy, psi, cfg: ColregTermConfig) -> float:
    """Rule-14 side penalty from relative position/velocity (north, east) and own heading."""
    w2 = wx * wx + wy * wy
    if w2 < 1e-12:
        return 0.0
    t = -(px * wx + py * wy) / w2
    if t <= 0.0:
        return 0.0
    cx, cy = px + wx * t, py + wy * t
    y_stbd = -math.sin(psi) * cx + math.cos(psi) * cy
    return _ramp(y_stbd, cfg.margin, cfg.width)


def crossing_penalty(px, py, vo_n, vo_e, vt_n, vt_e, cfg: ColregTermConfig) -> float:
    """Penalty for a predicted crossing of the TS's track line ahead of the TS.

    ``p`` = TS minus own position, ``vo``/``vt`` own/TS velocities over ground (north, east).
    """
    ut = math.hypot(vt_n, vt_e)
    if ut < 1e-6:
        return 0.0
    hn, he = vt_n / ut, vt_e / ut           # TS course
    nn, ne = -he, hn                        # normal to the TS's starboard
    xi, eta = -(px * hn + py * he), -(px * nn + py * ne)
    eta_dot = vo_n * nn + vo_e * ne
    if abs(eta_dot) < 1e-9:
        return 0.0
    t_c = -eta / eta_dot
    if not 0.0 < t_c <= cfg.horizon:
        return 0.0
    xi_dot = (vo_n - vt_n) * hn + (vo_e - vt_e) * he
    return _ramp(xi + xi_dot * t_c, cfg.margin, cfg.width)


class ColregTerm:
    """Callable ``term(tr, member=0) -> r_colreg <= 0`` for a
    :class:`~colav.rewards.base.Transition` of the env member ``member``.

    The latch belongs to the transition's world: one per world object (held weakly, dropped
    with the world), so the members of a batch, evaluated in any order or subset, each keep
    their own; ``member`` only names the slot whose latest world :meth:`situations` reports.
    """

    def __init__(self, cfg: ColregTermConfig):
        self.cfg = cfg
        self._preset = get_preset(cfg.preset)
        self._latches: dict[int, tuple[object, dict[int, str]]] = {}
        """id(world) -> (weak reference to the world, latched situation per ship index)."""
        self._current: dict[int, int] = {}
        """member slot -> id of the world it saw last."""

    def situations(self, member: int = 0) -> dict[int, str]:
        """Latched situation per ship index (copy) of member ``member``'s current episode."""
        entry = self._latches.get(self._current.get(member))
        return dict(entry[1]) if entry is not None else {}

    def _latch(self, world, member: int) -> dict[int, str]:
        key = id(world)
        entry = self._latches.get(key)
        if entry is None or entry[0]() is not world:
            latches = self._latches
            try:
                ref = weakref.ref(world, lambda _, k=key: latches.pop(k, None))
            except TypeError:         # a world stand-in without weak references: keep one per slot
                latches.pop(self._current.get(member), None)
                ref = (lambda w: lambda: w)(world)
            entry = latches[key] = (ref, {})
        self._current[member] = key
        return entry[1]

    def __call__(self, tr, member: int = 0) -> float:
        world = tr.world
        latched = self._latch(world, member)
        ships = world.ships
        n = len(ships)
        if n == 0:
            return 0.0
        s = tr.state
        c, sn = math.cos(s.psi), math.sin(s.psi)
        vo_n, vo_e = s.u * c - s.v * sn, s.u * sn + s.v * c
        u_os = math.hypot(vo_n, vo_e)
        cfg = self.cfg
        pos, vel = ships.position, ships.velocity
        total = 0.0
        for k in range(n):
            px, py = float(pos[k, 0] - s.x), float(pos[k, 1] - s.y)
            vt_n, vt_e = float(vel[k, 0]), float(vel[k, 1])
            rng = math.hypot(px, py)
            sit = latched.get(k)
            if sit is None:
                if rng > cfg.latch_range:
                    continue
                u_ts = math.hypot(vt_n, vt_e)
                psi_ts = math.atan2(vt_e, vt_n) if u_ts > 1e-6 else 0.0
                beta = enc.wrap(math.atan2(py, px) - s.psi)
                alpha = enc.wrap(math.atan2(-py, -px) - psi_ts)
                sit = latched[k] = enc.classify(beta, alpha, u_os, u_ts, self._preset)
            if sit == enc.HEAD_ON:
                if rng <= cfg.latch_range:
                    total += head_on_penalty(px, py, vt_n - vo_n, vt_e - vo_e, s.psi, cfg)
            elif sit in (enc.CROSSING_GIVE_WAY, enc.CROSSING_STAND_ON):
                if rng <= cfg.crossing_range:
                    total += crossing_penalty(px, py, vo_n, vo_e, vt_n, vt_e, cfg)
        return -cfg.weight * total

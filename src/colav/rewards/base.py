r"""Reward interface and the shared terms (thesis §3.4.1).

A reward design is a stateless object whose :meth:`RewardDesign.terms` maps a
:class:`Transition` (previous state, action, new state, navigation features, sensor readings,
collision flag) to named :class:`RewardTerms`. The env exposes the terms in
``info["reward_terms"]`` and feeds ``terms.lam`` (the weighting actually used) into the
observation.

Batches. :meth:`RewardDesign.terms_batch` maps a :class:`BatchTransition` of ``N`` env members
(arrays with one row per member) to :class:`BatchTerms` with one array call per operation, no
loop over members or ships (only the optional, stateful COLREG term loops over the members).
It is the one implementation: :meth:`RewardDesign.terms` is ``terms_batch`` on the one-member
batch :func:`batch_transition_from` ``(tr)``. Every reduction is per member and in the member's
own order (ray sums run over the rays in ray order, ship sums over the detected ships in index
order, both accumulated one term after the other), so member ``i`` of a batch equals that
member evaluated alone, bit for bit.

Compiled path (opt-in, ``COLAV_NUMBA_REWARDS=1`` with numba:
:data:`colav.rewards._kernels.ENABLED`): ``terms_batch`` runs the same arithmetic as compiled
per-member loops (:mod:`colav.rewards._kernels`: one call per step instead of 40-110 small
array calls) and gives the same bits; :meth:`RewardDesign.terms_batch_numpy`, the default, is
the numpy reference it mirrors. It is off by default because its ~2 s of compile time at the
first step after an install buys ~10 % of a single-env step (docs/performance.md). A design's
:attr:`RewardDesign.compiled` chooses per object: the multi-ship core (:mod:`colav.multi`),
where the numpy path was a quarter of a 16-ship step, switches it on where it gives numpy's
bits (:data:`colav.rewards._kernels.EXACT`).

Shared path-following term (Eq. 3.4.3)

.. math::
    r_{path} = \Big(\frac{u}{U_{max}}\cos\tilde\psi + \gamma_r\Big)
               \Big(\exp(-\gamma_\epsilon|\epsilon|) + \gamma_r\Big) - \gamma_r^2

With ``EnvConfig.speed_reference`` (off by default) the speed factor u / U_max becomes
:func:`speed_tracking_factor` ``1 - |u - U_ref| / U_ref`` (docs/rewards.md).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

from colav.config import ConfigError, check_range, override
from colav.rewards import _kernels


@dataclass(frozen=True)
class RewardConfig:
    """Constants shared by every reward design."""

    u_max: float = 10.0
    """U_max in the path term [m/s]. Source: thesis Table 3.3.2."""
    gamma_r: float = 1.0
    """Bias gamma_r of Eq. 3.4.3 [-]. Source: not stated in the thesis; the predecessor's code uses
    (1 + ...)(1 + ...) - 1, i.e. gamma_r = 1 (gym-auv ``gym_auv/objects/rewarder.py``,
    github.com/EivMeyer/gym-auv)."""
    gamma_e: float = 0.005
    """Cross-track scaling gamma_eps [1/m]. Source: Table 3.4.1 prints 0.5 and the caption of
    Fig. 3.4.1 0.05, both per 10 m simulator unit in the predecessor (its ``gamma_y_e`` = 5
    gives exp(-0.05 |e|) with e in 10 m units: 0.05/unit = 0.005/m; gym-auv
    ``gym_auv/objects/rewarder.py``); 0.5 per metre would make the term vanish about 6 m off
    the path."""
    r_exists: float = -1.0
    """Living penalty r_exists [-]. Source: thesis §3.4.1, Table 3.4.1."""
    r_collision: float = -10000.0
    """Collision reward r_coll [-]. Source: thesis Table 3.4.1."""
    lam: float = 0.5
    """Fixed weighting lambda of Eq. 3.4.1 for designs without a prioritisation factor [-].
    Source: the predecessor's constant lambda 0.5 (gym-auv ``gym_auv/objects/rewarder.py``,
    github.com/EivMeyer/gym-auv)."""

    def __post_init__(self):
        own = "RewardConfig"
        check_range(own, "u_max", self.u_max, 0.0, 100.0, low_open=True, unit="m/s")
        check_range(own, "gamma_r", self.gamma_r, 0.0, 100.0)
        check_range(own, "gamma_e", self.gamma_e, 0.0, 10.0, unit="1/m")
        check_range(own, "r_exists", self.r_exists, -1e6, 1e6)
        check_range(own, "r_collision", self.r_collision, -1e9, 1e9)
        check_range(own, "lam", self.lam, 0.0, 1.0)


class RewardTerms(NamedTuple):
    """Named reward terms of one step; ``total`` is the reward returned by ``step``."""

    path: float
    static: float
    dynamic: float
    existence: float
    collision: float
    lam: float
    total: float
    colreg: float = 0.0
    """The optional COLREG passing-side term (colav addition, 0 unless enabled;
    :mod:`colav.rewards.colreg_term`), already included in ``total``."""

    def as_dict(self) -> dict[str, float]:
        return self._asdict()


TERM_NAMES = tuple(k for k in RewardTerms._fields if k not in ("lam", "total"))
"""The named reward terms whose episode sums the monitor logs (``r_<term>``): every field of
:class:`RewardTerms` but the weight ``lam`` and the ``total``."""


class Transition(NamedTuple):
    """Everything a reward may look at for one step (read-only)."""

    prev_state: Any
    action: Any
    state: Any
    nav: Any
    scan: Any
    sector_distance: Any
    sector_velocity: Any
    world: Any
    collision: bool
    ray_angles: Any
    sensor_range: float


STATE_COLUMNS = ("x", "y", "psi", "u", "v", "r")
"""Columns of :attr:`BatchTransition.prev` / :attr:`BatchTransition.state` (the fields of
:class:`~colav.dynamics.cybership2.VesselState`: [m], [m], [rad], [m/s], [m/s], [rad/s])."""
COL_X, COL_Y, COL_PSI, COL_U, COL_V, COL_R = range(6)
"""Column indices of :data:`STATE_COLUMNS`."""


class BatchTransition(NamedTuple):
    """:class:`Transition` of ``N`` env members at once (read-only arrays, one row per member).

    ``scan`` is any object with the :class:`~colav.sensing.rangefinder.RayScan` fields as
    ``(N, R)`` arrays (``velocity`` ``(N, R, 2)``); its ``target`` indexes member ``i``'s ships,
    i.e. the rows ``ship_offset[i]:ship_offset[i + 1]`` of ``ship_position`` / ``ship_velocity``.
    """

    prev: np.ndarray
    """Own-ship state before the step ``(N, 6)``, columns :data:`STATE_COLUMNS`."""
    action: np.ndarray
    """Action ``(N, 2)``."""
    state: np.ndarray
    """Own-ship state after the step ``(N, 6)``, columns :data:`STATE_COLUMNS`."""
    heading_error: np.ndarray
    """Path heading error ``(N,)`` [rad]."""
    cross_track_error: np.ndarray
    """Cross-track error ``(N,)`` [m]."""
    scan: Any
    """Rangefinder scans: distance ``(N, R)`` [m], velocity ``(N, R, 2)`` [m/s], moving and
    static ``(N, R)`` bool, target ``(N, R)`` member-local ship index (-1 none)."""
    sector_distance: np.ndarray
    """Pooled sector distances ``(N, D)`` [m]."""
    sector_velocity: np.ndarray
    """Sector velocities ``(N, D, 2)`` [m/s]."""
    ship_position: np.ndarray
    """Target-ship positions ``(S, 2)`` (north, east) [m] of all members, member by member."""
    ship_velocity: np.ndarray
    """Target-ship velocities ``(S, 2)`` (north, east) [m/s], rows as ``ship_position``."""
    ship_offset: np.ndarray
    """``(N + 1,)`` intp: member ``i``'s ships are rows ``ship_offset[i]:ship_offset[i + 1]``."""
    collision: np.ndarray
    """Collision flags ``(N,)`` bool."""
    ray_angles: np.ndarray
    """Body-frame ray bearings ``(R,)`` [rad], shared by the members."""
    sensor_range: float
    """Sensor range [m]."""
    hull_length: np.ndarray
    """Own hull length ``(N,)`` [m]."""
    member_transition: Callable[[int], Transition]
    """``i -> Transition`` of member ``i`` (built on demand; used by per-member terms only)."""
    speed_reference: np.ndarray | None = None
    """Reference speeds U_ref ``(N,)`` [m/s] (``EnvConfig.speed_reference``), or None (off:
    the thesis path term). With it the path term's speed factor is
    :func:`speed_tracking_factor` instead of u / U_max."""


class _ScanRows(NamedTuple):
    """A one-member batch scan: views of a :class:`~colav.sensing.rangefinder.RayScan`."""

    distance: np.ndarray
    velocity: np.ndarray
    moving: np.ndarray
    static: np.ndarray
    target: np.ndarray


_NO_SECTORS = np.zeros((1, 0))
_NO_SECTORS.flags.writeable = False
_NO_SECTOR_VELOCITY = np.zeros((1, 0, 2))
_NO_SECTOR_VELOCITY.flags.writeable = False


def batch_transition_from(tr: Transition) -> BatchTransition:
    """The one-member :class:`BatchTransition` of ``tr`` (views where possible, no copies of the
    scan). ``sector_distance`` / ``sector_velocity`` may be None (then ``(1, 0)`` arrays)."""
    scan = tr.scan
    world = tr.world
    ships = world.ships
    pos = ships.position
    sd, sv = tr.sector_distance, tr.sector_velocity
    states = np.array((tr.prev_state, tr.state), float)
    nav = np.array((tr.nav.heading_error, tr.nav.cross_track_error, world.hull_length), float)
    return BatchTransition(
        states[0:1], np.asarray(tr.action, float).reshape(1, -1), states[1:2], nav[0:1],
        nav[1:2],
        _ScanRows(scan.distance[None], scan.velocity[None], scan.moving[None],
                  scan.static[None], scan.target[None]),
        _NO_SECTORS if sd is None else np.asarray(sd)[None],
        _NO_SECTOR_VELOCITY if sv is None else np.asarray(sv)[None],
        pos, ships.velocity, np.array((0, len(pos)), np.intp),
        np.array((tr.collision,), bool), tr.ray_angles, tr.sensor_range, nav[2:3],
        lambda i: tr)


class BatchTerms(NamedTuple):
    """:class:`RewardTerms` of ``N`` members: every field an ``(N,)`` float array (on the
    compiled path the rows of one ``(8, N)`` array)."""

    path: np.ndarray
    static: np.ndarray
    dynamic: np.ndarray
    existence: np.ndarray
    collision: np.ndarray
    lam: np.ndarray
    total: np.ndarray
    colreg: np.ndarray

    def member(self, i: int) -> RewardTerms:
        """Member ``i``'s :class:`RewardTerms` (python floats)."""
        return RewardTerms._make([float(a[i]) for a in self])


def path_reward(u, heading_error, cross_track_error, cfg: RewardConfig):
    """Eq. 3.4.3. ``u`` [m/s], ``heading_error`` [rad], ``cross_track_error`` [m]; scalars or
    arrays (numpy arithmetic, element by element)."""
    g = cfg.gamma_r
    return _path_reward(u, heading_error, cross_track_error, cfg.u_max, g, -cfg.gamma_e, g * g)


def _path_reward(u, heading_error, cross_track_error, u_max, g, neg_gamma_e, g2):
    return ((u / u_max) * np.cos(heading_error) + g) * \
        (np.exp(neg_gamma_e * np.abs(cross_track_error)) + g) - g2


def speed_tracking_factor(u, u_ref):
    r"""Speed factor of the path term with a speed reference (``EnvConfig.speed_reference``,
    docs/rewards.md): :math:`f(u) = 1 - |u - U_{ref}| / U_{ref}`, a tent with its peak 1 at
    :math:`u = U_{ref}`, 0 at rest and at :math:`2 U_{ref}`. It replaces :math:`u / U_{max}`
    of Eq. 3.4.3, which it equals for :math:`0 \le u \le U_{ref} = U_{max}`: the thesis
    term is the case U_ref = full thrust. ``u``, ``u_ref`` [m/s] (``u_ref`` > 0)."""
    return 1.0 - np.abs(u - u_ref) / u_ref


def path_reward_tracking(u, u_ref, heading_error, cross_track_error, cfg: RewardConfig):
    r"""Eq. 3.4.3 with the speed factor :func:`speed_tracking_factor`:
    :math:`(f(u)\cos\tilde\psi + \gamma_r)(\exp(-\gamma_\epsilon|\epsilon|) + \gamma_r)
    - \gamma_r^2`."""
    g = cfg.gamma_r
    return (speed_tracking_factor(u, u_ref) * np.cos(heading_error) + g) * \
        (np.exp(-cfg.gamma_e * np.abs(cross_track_error)) + g) - g * g


def _const(v: float) -> np.ndarray:
    """A read-only 0-d float64 array: the same value as ``v`` in array arithmetic, without the
    per-call conversion of a python float (a measurable share of the cost on short arrays)."""
    a = np.array(v, float)
    a.flags.writeable = False
    return a


class RewardDesign:
    """Base class. Subclasses implement :meth:`colav_terms_batch` returning (static, dynamic,
    lam) arrays of shape ``(N,)``."""

    name = "base"

    def __init__(self, config: RewardConfig | None = None, *, colreg=None, **kwargs):
        self.config = config or RewardConfig()
        if kwargs:
            raise ConfigError(f"unknown reward options {sorted(kwargs)} for {self.name!r}; "
                              f"valid keys: config, colreg")
        self.colreg = _colreg_term(colreg)
        cfg = self.config
        self._path_constants = tuple(_const(v) for v in (
            cfg.u_max, cfg.gamma_r, -cfg.gamma_e, cfg.gamma_r * cfg.gamma_r))
        self._one, self._r_exists = _const(1.0), _const(cfg.r_exists)
        p = self._kernel_params = np.zeros(_kernels.N_PARAMS)
        p[_kernels.P_U_MAX], p[_kernels.P_GAMMA_R] = cfg.u_max, cfg.gamma_r
        p[_kernels.P_NEG_GAMMA_E], p[_kernels.P_GAMMA_R2] = -cfg.gamma_e, cfg.gamma_r * cfg.gamma_r
        p[_kernels.P_R_EXISTS], p[_kernels.P_R_COLLISION] = cfg.r_exists, cfg.r_collision
        p[_kernels.P_LAM] = cfg.lam
        self._kernel_kind = _kernels.KIND_GIVEN
        self.compiled: bool | None = None
        """Whether :meth:`terms_batch` runs the compiled loops (True: numba must be present),
        the numpy path (False), or what :data:`colav.rewards._kernels.ENABLED` says (None,
        the default)."""
        """What the compiled path computes itself (:data:`colav.rewards._kernels.KIND_GIVEN`:
        only the path term and Eq. 3.4.1 around :meth:`colav_terms_batch`)."""

    def colav_terms_batch(self, bt: BatchTransition) -> tuple[np.ndarray, np.ndarray,
                                                              np.ndarray]:
        """(r_colav,stat, r_colav,dyn, lambda), each ``(N,)``."""
        raise NotImplementedError

    def colav_terms(self, tr: Transition) -> tuple[float, float, float]:
        """(r_colav,stat, r_colav,dyn, lambda) of one transition (:meth:`colav_terms_batch`)."""
        stat, dyn, lam = self.colav_terms_batch(batch_transition_from(tr))
        return float(stat[0]), float(dyn[0]), float(lam[0])

    def terms(self, tr: Transition) -> RewardTerms:
        """The terms of one transition: :meth:`terms_batch` on the one-member batch."""
        return self.terms_batch(batch_transition_from(tr)).member(0)

    def terms_batch(self, bt: BatchTransition) -> BatchTerms:
        """Eq. 3.4.1 for every member; a member in collision gets ``r_coll`` as its total (and
        no existence term). The optional COLREG term (per-member state) is added last.
        Compiled loops when :attr:`compiled` is True, or it is None and
        :data:`colav.rewards._kernels.ENABLED` (opt-in, ``COLAV_NUMBA_REWARDS=1``), else
        :meth:`terms_batch_numpy` (the default; the same bits)."""
        if (_kernels.ENABLED if self.compiled is None else self.compiled) \
                and bt.speed_reference is None:  # the speed reference: numpy path only
            return self._terms_batch_compiled(bt)
        return self.terms_batch_numpy(bt)

    def _kernel_table(self, bt: BatchTransition) -> np.ndarray | None:
        """The ``(7, R)`` per-ray table of the compiled path (None for ``KIND_GIVEN``)."""
        return None

    def _terms_batch_compiled(self, bt: BatchTransition) -> BatchTerms:
        n = len(bt.collision)
        out = np.empty((8, n))
        kind = self._kernel_kind
        if kind == _kernels.KIND_GIVEN:
            out[1], out[2], out[5] = self.colav_terms_batch(bt)
        colreg = self.colreg
        if colreg is not None:
            for i in range(n):
                out[7, i] = colreg(bt.member_transition(i), member=i)
        _kernels.terms_rows(kind, bt, self._kernel_table(bt), self._kernel_params, out,
                            colreg is not None)
        return BatchTerms._make(out)

    def terms_batch_numpy(self, bt: BatchTransition) -> BatchTerms:
        """:meth:`terms_batch` with numpy array operations only (the reference of the compiled
        path)."""
        cfg = self.config
        coll = np.asarray(bt.collision, bool)
        n = len(coll)
        if bt.speed_reference is None:
            r_path = _path_reward(bt.state[:, COL_U], np.ascontiguousarray(bt.heading_error),
                                  bt.cross_track_error, *self._path_constants)
        else:
            r_path = path_reward_tracking(bt.state[:, COL_U], bt.speed_reference,
                                          bt.heading_error, bt.cross_track_error, cfg)
        r_stat, r_dyn, lam = self.colav_terms_batch(bt)
        r_col = np.zeros(n)
        if self.colreg is not None:
            for i in range(n):
                r_col[i] = self.colreg(bt.member_transition(i), member=i)
        total = lam * r_path + (self._one - lam) * (r_stat + r_dyn) + self._r_exists + r_col
        existence = np.empty(n)                                                 # Eq. 3.4.1
        existence.fill(cfg.r_exists)
        collision = np.zeros(n)
        if np.count_nonzero(coll):
            total[coll] = cfg.r_collision
            existence[coll] = 0.0
            collision[coll] = cfg.r_collision
        return BatchTerms(r_path, r_stat, r_dyn, existence, collision, lam, total, r_col)


def as_config(cls, value, name: str):
    """``None`` -> defaults, an instance -> itself, a mapping -> strict override of defaults."""
    if value is None:
        return cls()
    if isinstance(value, cls):
        return value
    if isinstance(value, Mapping):
        return override(cls(), value)
    raise ConfigError(f"reward option {name!r} must be a {cls.__name__} or a mapping, "
                      f"got {type(value).__name__}")


def _colreg_term(value):
    """``None`` / ``False`` -> no term; ``True`` (defaults), a :class:`ColregTermConfig` or a
    mapping of its fields -> a :class:`~colav.rewards.colreg_term.ColregTerm`."""
    if value is None or value is False:
        return None
    from colav.rewards.colreg_term import ColregTerm, ColregTermConfig
    return ColregTerm(as_config(ColregTermConfig, None if value is True else value, "colreg"))


class PathOnlyReward(RewardDesign):
    """Path following only (no obstacle terms), fixed lambda. For debugging and LOS baselines."""

    name = "path"

    def colav_terms_batch(self, bt: BatchTransition):
        n = len(bt.state)
        return np.zeros(n), np.zeros(n), np.full(n, self.config.lam)


REWARDS: dict[str, type[RewardDesign]] = {"path": PathOnlyReward}


def make_reward(name: str | RewardDesign = "path", **kwargs) -> RewardDesign:
    """Reward design by name; an unknown name raises an error listing the valid names."""
    if isinstance(name, RewardDesign):
        return name
    try:
        cls = REWARDS[name]
    except KeyError:
        raise ConfigError(f"unknown reward {name!r}; valid: {', '.join(sorted(REWARDS))}") \
            from None
    return cls(**kwargs)

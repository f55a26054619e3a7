r"""Reward interface and the shared terms (thesis §3.4.1).

A reward design is a stateless object whose :meth:`RewardDesign.terms` maps a
:class:`Transition` (previous state, action, new state, navigation features, sensor readings,
collision flag) to named :class:`RewardTerms`. The env exposes the terms in
``info["reward_terms"]`` and feeds ``terms.lam`` (the weighting actually used) into the
observation.

Shared path-following term (Eq. 3.4.3)

.. math::
    r_{path} = \Big(\frac{u}{U_{max}}\cos\tilde\psi + \gamma_r\Big)
               \Big(\exp(-\gamma_\epsilon|\epsilon|) + \gamma_r\Big) - \gamma_r^2
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, NamedTuple

from colav.config import ConfigError, check_range, override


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


def path_reward(u: float, heading_error: float, cross_track_error: float,
                cfg: RewardConfig) -> float:
    """Eq. 3.4.3. ``u`` [m/s], ``heading_error`` [rad], ``cross_track_error`` [m]."""
    g = cfg.gamma_r
    return ((u / cfg.u_max) * math.cos(heading_error) + g) * \
        (math.exp(-cfg.gamma_e * abs(cross_track_error)) + g) - g * g


class RewardDesign:
    """Base class. Subclasses implement :meth:`colav_terms` returning (static, dynamic, lam)."""

    name = "base"

    def __init__(self, config: RewardConfig | None = None, *, colreg=None, **kwargs):
        self.config = config or RewardConfig()
        if kwargs:
            raise ConfigError(f"unknown reward options {sorted(kwargs)} for {self.name!r}; "
                              f"valid keys: config, colreg")
        self.colreg = _colreg_term(colreg)

    def colav_terms(self, tr: Transition) -> tuple[float, float, float]:
        raise NotImplementedError

    def terms(self, tr: Transition) -> RewardTerms:
        cfg = self.config
        r_path = path_reward(tr.state.u, tr.nav.heading_error, tr.nav.cross_track_error, cfg)
        r_stat, r_dyn, lam = self.colav_terms(tr)
        r_col = self.colreg(tr) if self.colreg is not None else 0.0
        if tr.collision:
            return RewardTerms(r_path, r_stat, r_dyn, 0.0, cfg.r_collision, lam, cfg.r_collision,
                               r_col)
        total = lam * r_path + (1.0 - lam) * (r_stat + r_dyn) + cfg.r_exists  # Eq. 3.4.1
        return RewardTerms(r_path, r_stat, r_dyn, cfg.r_exists, 0.0, lam, total + r_col, r_col)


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

    def colav_terms(self, tr: Transition) -> tuple[float, float, float]:
        return 0.0, 0.0, self.config.lam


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

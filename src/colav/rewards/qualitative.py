r"""Qualitative implementation of the COLREGs (thesis §3.4.1, Eq. 3.4.1-3.4.12, Table 3.4.1).

The reward is Eq. 3.4.1 (combined in :meth:`colav.rewards.base.RewardDesign.terms`)

.. math::
    r = \lambda r_{path} + (1-\lambda)(r_{colav,stat} + r_{colav,dyn}) + r_{exists}

with the path term of Eq. 3.4.3 (:func:`colav.rewards.base.path_reward`) and the two collision
avoidance terms below. Conventions: ray bearings :math:`\theta_i` are body-frame, **positive to
starboard** (the thesis' sign; the predecessor code used the opposite sign), distances
:math:`x_i` are the rangefinder readings in metres.

Static term (Eq. 3.4.4-3.4.5)
    .. math::
        r_{colav,stat} = -\frac{\sum_{i \in \text{static}} w^{s}_i\,\alpha_x e^{-\gamma_x x_i}}
                              {\sum_{i=1}^{N} w^{s}_i}, \qquad
        w^{s}_i = \frac{1}{1 + \gamma_{\theta,stat}|\theta_i|}

    The numerator runs over the rays whose nearest return is a static obstacle
    (``scan.static``); the denominator over **all N rays**, as the thesis prints it (the
    predecessor, github.com/amalih/gym-auv ``gym_auv/objects/rewarder.py``, summed only over
    rays of the same class).

Dynamic term (Eq. 3.4.6-3.4.9)
    .. math::
        r_{colav,dyn} = -\frac{\sum_{i \in \text{TS}} (1-\lambda_i)\,w^{d}_i\,
                               \alpha_x \exp\big((\zeta_v(\theta_i, v^i_y)\,\hat v^i_y
                               - \zeta_x(\theta_i))\,x_i\big)}{\sum_{i=1}^{N} w^{d}_i}, \qquad
        w^{d}_i = \frac{1}{1 + \exp(\gamma_{\theta,dyn}|\theta_i|)}

    over the rays that return a target ship. Each such ray uses its own distance
    :math:`x_i`, bearing :math:`\theta_i` and :math:`v^i_y` = the hit ship's over-ground (AIS)
    velocity projected on that ray's line, **positive towards the own ship** (as the sector
    velocities of Fig. 3.3.2). Bearing sectors (Eq. 3.4.6): starboard
    :math:`0 \le \theta < 112.5°`, port :math:`-112.5° \le \theta < 0`, stern otherwise (Eq. 3.4.8
    prints ``θ > 0`` for starboard; we use Eq. 3.4.6's ``θ ≥ 0`` for both, no ray lies on 0).

    **Units (Table 3.4.1 correction).** With :math:`x` in metres and :math:`v_y` in m/s the
    table's :math:`\gamma_v` make :math:`\zeta_v v_y - \zeta_x > 0` above 1.3-1.75 m/s, so the
    "penalty" would *grow* with distance (≈ 5·10⁴ at 500 m for a 5 m/s target on starboard).
    Fig. 3.4.6 (a 5 m/s target "lifts" the curve, which still decays) is reproduced when
    :math:`v_y` enters the product in the simulator's 10 m length unit per second:
    :math:`\hat v_y = v_y / 10` (:attr:`QualitativeConfig.velocity_unit`). Then the exponent is
    negative for every bearing up to |v_y| ≈ 12.9 m/s (port), i.e. for all target speeds used.

Prioritisation factor (Eq. 3.4.10-3.4.12)
    .. math::
        \lambda_i = \frac{1}{1 + \exp(-\gamma_\lambda(v^i_y)\,x_i + \alpha_\lambda(v^i_y))}

    with the ``+`` constants for :math:`v_y \ge 0` (approaching; λ_i = ½ at 4/0.003 ≈ 1333 m) and
    the ``−`` constants for :math:`v_y < 0` (receding; λ_i = ½ at 2/0.005 = 400 m), Fig. 3.4.7.

Weighting λ of Eq. 3.4.1 (the value fed to the observation)
    The smallest :math:`\lambda_i` over the rays that return a target ship, i.e. the most urgent
    target decides the path/COLAV trade-off (the thesis weights "individually for each target
    vessel" but has one λ in Eq. 3.4.1). When no target ship is detected the thesis is silent;
    we use :attr:`colav.rewards.base.RewardConfig.lam` (0.5) so that the static term keeps the
    weight 1 − λ > 0 (with λ = 1 a ship alone among islands would not be penalised at all).

The reward is stateless: everything is computed from the :class:`~colav.rewards.base.Transition`.
All per-ray work is vectorised; the angle weights are computed once per design instance and
ray count.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from colav.config import ConfigError
from colav.geometry import wrap_angle
from colav.rewards.base import RewardConfig, RewardDesign, Transition, as_config


@dataclass(frozen=True)
class QualitativeConfig:
    """Constants of the qualitative reward (thesis Table 3.4.1), per metre unless stated."""

    alpha_x: float = 75.0
    """Raw COLAV penalty scaling alpha_x of Eq. 3.4.4/3.4.7 [-]. Source: Table 3.4.1."""
    gamma_theta_stat: float = 10.0
    """Sensor angle scaling gamma_theta,stat of the static weight 1/(1 + g|theta|) [1/rad].
    Source: Table 3.4.1, Fig. 3.4.3/3.4.4 (angles in radians)."""
    gamma_theta_dyn: float = 1.0
    """Sensor angle scaling gamma_theta,dyn of the dynamic weight 1/(1 + exp(g|theta|))
    [1/rad]. Source: Table 3.4.1, Fig. 3.4.3."""
    gamma_x_stat: float = 0.01
    """Static obstacle distance scaling gamma_x of Eq. 3.4.4 [1/m]. Source: Table 3.4.1 and
    Fig. 3.4.4 (75 exp(-0.01 x) < 0.5 beyond 500 m, steep below 250 m as §3.4.1.2 says)."""
    gamma_x_stbd: float = 0.007
    """Dynamic distance scaling zeta_x on starboard (0 <= theta < 112.5 deg) [1/m].
    Source: Table 3.4.1, Eq. 3.4.6."""
    gamma_x_port: float = 0.009
    """Dynamic distance scaling zeta_x on port (-112.5 <= theta < 0 deg) [1/m].
    Source: Table 3.4.1, Eq. 3.4.6."""
    gamma_x_stern: float = 0.01
    """Dynamic distance scaling zeta_x astern (|theta| >= 112.5 deg) [1/m].
    Source: Table 3.4.1, Eq. 3.4.6."""
    gamma_v_stbd_pos: float = 0.004
    """Velocity scaling zeta_v, starboard, v_y >= 0 [1/m per velocity_unit].
    Source: Table 3.4.1, Eq. 3.4.8."""
    gamma_v_stbd_neg: float = 0.05
    """Velocity scaling zeta_v, starboard, v_y < 0 [1/m per velocity_unit].
    Source: Table 3.4.1, Eq. 3.4.8."""
    gamma_v_port_pos: float = 0.007
    """Velocity scaling zeta_v, port, v_y >= 0 [1/m per velocity_unit].
    Source: Table 3.4.1, Eq. 3.4.8."""
    gamma_v_port_neg: float = 0.005
    """Velocity scaling zeta_v, port, v_y < 0 [1/m per velocity_unit].
    Source: Table 3.4.1, Eq. 3.4.8."""
    gamma_v_stern_pos: float = 0.007
    """Velocity scaling zeta_v, astern, v_y >= 0 [1/m per velocity_unit].
    Source: Table 3.4.1, Eq. 3.4.8."""
    gamma_v_stern_neg: float = 0.005
    """Velocity scaling zeta_v, astern, v_y < 0 [1/m per velocity_unit].
    Source: Table 3.4.1, Eq. 3.4.8."""
    velocity_unit: float = 10.0
    """v_y is divided by this before it multiplies zeta_v in Eq. 3.4.7/3.4.9 [m/s]. Source: colav
    correction: the simulator's 10 m length unit per second; with v_y in m/s the table's gamma_v
    make the penalty grow with distance, 10 m/s reproduces Fig. 3.4.6 (docs/rewards.md)."""
    stern_bearing: float = 112.5
    """Bearing limit between the side sectors and the stern sector [deg]. Source: Eq. 3.4.6,
    Fig. 3.4.5 (COLREG Rule 21 sternlight arc)."""
    alpha_lambda_pos: float = 4.0
    """Translation alpha_lambda of lambda_i for v_y >= 0 (approaching) [-]. Source: Table 3.4.1,
    Eq. 3.4.11."""
    alpha_lambda_neg: float = 2.0
    """Translation alpha_lambda of lambda_i for v_y < 0 (receding) [-]. Source: Table 3.4.1,
    Eq. 3.4.11."""
    gamma_lambda_pos: float = 0.003
    """Distance scaling gamma_lambda of lambda_i for v_y >= 0 [1/m]. Source: Table 3.4.1,
    Eq. 3.4.12 (lambda_i = 0.5 at 1333 m, Fig. 3.4.7)."""
    gamma_lambda_neg: float = 0.005
    """Distance scaling gamma_lambda of lambda_i for v_y < 0 [1/m]. Source: Table 3.4.1,
    Eq. 3.4.12 (lambda_i = 0.5 at 400 m, Fig. 3.4.7)."""

    def __post_init__(self):
        for f in self.__dataclass_fields__:
            v = getattr(self, f)
            if not (isinstance(v, int | float) and math.isfinite(v)):
                raise ConfigError(f"QualitativeConfig.{f} must be a finite number, got {v!r}")
        for f in ("alpha_x", "velocity_unit", "gamma_x_stat", "gamma_x_stbd", "gamma_x_port",
                  "gamma_x_stern"):
            if getattr(self, f) <= 0:
                raise ConfigError(f"QualitativeConfig.{f} must be positive")
        if not 0.0 < self.stern_bearing < 180.0:
            raise ConfigError("QualitativeConfig.stern_bearing must lie in (0, 180) deg")


DEFAULT = QualitativeConfig()

STARBOARD, PORT, STERN = 0, 1, 2
"""Bearing sector codes returned by :func:`bearing_sector` (Eq. 3.4.6)."""


# -- pure functions (scalars or numpy arrays) ---------------------------------------------------
def static_weight(theta, cfg: QualitativeConfig = DEFAULT):
    """Static sensor-angle weight 1/(1 + gamma_theta,stat |theta|) (Eq. 3.4.4). theta [rad]."""
    return 1.0 / (1.0 + cfg.gamma_theta_stat * np.abs(theta))


def dynamic_weight(theta, cfg: QualitativeConfig = DEFAULT):
    """Dynamic sensor-angle weight 1/(1 + exp(gamma_theta,dyn |theta|)) (Eq. 3.4.7). [rad]."""
    return 1.0 / (1.0 + np.exp(cfg.gamma_theta_dyn * np.abs(theta)))


def static_raw_penalty(x, cfg: QualitativeConfig = DEFAULT):
    """Raw static distance penalty alpha_x exp(-gamma_x x) >= 0 (Eq. 3.4.4). x [m]."""
    return cfg.alpha_x * np.exp(-cfg.gamma_x_stat * np.asarray(x, float))


def bearing_sector(theta, cfg: QualitativeConfig = DEFAULT):
    """Sector code of Eq. 3.4.6: STARBOARD (0 <= θ < 112.5°), PORT (−112.5° <= θ < 0), STERN.

    ``theta`` [rad], positive to starboard, any wrapping (it is wrapped to [-pi, pi)).
    """
    th = wrap_angle(np.asarray(theta, float))
    lim = math.radians(cfg.stern_bearing)
    return np.where((th >= 0.0) & (th < lim), STARBOARD,
                    np.where((th >= -lim) & (th < 0.0), PORT, STERN))


def _zeta_x_table(cfg: QualitativeConfig) -> np.ndarray:
    return np.array([cfg.gamma_x_stbd, cfg.gamma_x_port, cfg.gamma_x_stern])


def _zeta_v_table(cfg: QualitativeConfig) -> np.ndarray:
    """Row = sector code, column 0 for v_y >= 0, column 1 for v_y < 0."""
    return np.array([[cfg.gamma_v_stbd_pos, cfg.gamma_v_stbd_neg],
                     [cfg.gamma_v_port_pos, cfg.gamma_v_port_neg],
                     [cfg.gamma_v_stern_pos, cfg.gamma_v_stern_neg]])


def zeta_x(theta, cfg: QualitativeConfig = DEFAULT):
    """Distance scaling zeta_x(theta) of Eq. 3.4.6 [1/m]. theta [rad]."""
    return _zeta_x_table(cfg)[bearing_sector(theta, cfg)]


def zeta_v(theta, v_y, cfg: QualitativeConfig = DEFAULT):
    """Velocity scaling zeta_v(theta, v_y) of Eq. 3.4.8 [1/m per velocity_unit].

    ``theta`` [rad]; ``v_y`` [m/s] (only its sign matters: ``+`` constants for v_y >= 0).
    """
    neg = (np.asarray(v_y, float) < 0.0).astype(np.intp)
    return _zeta_v_table(cfg)[bearing_sector(theta, cfg), neg]


def dynamic_raw_penalty(x, theta, v_y, cfg: QualitativeConfig = DEFAULT):
    """Raw dynamic penalty alpha_x exp((zeta_v v_y / velocity_unit - zeta_x) x) >= 0.

    Eq. 3.4.7 with the unit correction of this module's docstring. ``x`` [m], ``theta`` [rad],
    ``v_y`` [m/s] positive towards the own ship.
    """
    x = np.asarray(x, float)
    v_y = np.asarray(v_y, float)
    k = zeta_v(theta, v_y, cfg) * v_y / cfg.velocity_unit - zeta_x(theta, cfg)
    return cfg.alpha_x * np.exp(k * x)


def prioritisation(x, v_y, cfg: QualitativeConfig = DEFAULT):
    """Prioritisation factor lambda_i of Eq. 3.4.10-3.4.12 in (0, 1). x [m], v_y [m/s]."""
    x = np.asarray(x, float)
    neg = np.asarray(v_y, float) < 0.0
    g = np.where(neg, cfg.gamma_lambda_neg, cfg.gamma_lambda_pos)
    a = np.where(neg, cfg.alpha_lambda_neg, cfg.alpha_lambda_pos)
    return 1.0 / (1.0 + np.exp(-g * x + a))


def ray_vy(psi: float, theta, velocity):
    """Velocity ``(.., 2)`` (north, east) [m/s] projected on the ray lines of body bearings
    ``theta`` [rad] from a ship with heading ``psi`` [rad]; positive towards the ship (Fig. 3.3.2).
    """
    phi = psi + np.asarray(theta, float)
    v = np.asarray(velocity, float)
    return -(v[..., 0] * np.cos(phi) + v[..., 1] * np.sin(phi))


def static_penalty(distance, theta, static, cfg: QualitativeConfig = DEFAULT) -> float:
    """r_colav,stat of Eq. 3.4.5 (<= 0) for a full scan.

    ``distance`` (N,) [m], ``theta`` (N,) ray bearings [rad], ``static`` (N,) bool mask of static
    returns. The denominator sums the weights of all N rays.
    """
    w = static_weight(theta, cfg)
    num = np.sum(np.where(static, w * static_raw_penalty(distance, cfg), 0.0))
    return -float(num / np.sum(w))


def dynamic_penalty(distance, theta, v_y, moving, cfg: QualitativeConfig = DEFAULT) -> float:
    """r_colav,dyn of Eq. 3.4.9 (<= 0) for a full scan.

    ``v_y`` (N,) [m/s] per ray towards the own ship, ``moving`` (N,) bool mask of target-ship
    returns. The denominator sums the weights of all N rays.
    """
    w = dynamic_weight(theta, cfg)
    lam = prioritisation(distance, v_y, cfg)
    raw = dynamic_raw_penalty(distance, theta, v_y, cfg)
    num = np.sum(np.where(moving, (1.0 - lam) * w * raw, 0.0))
    return -float(num / np.sum(w))


# -- the design ---------------------------------------------------------------------------------
class _RayTables:
    """Per-ray constants for one ray layout (computed once per design and ray count)."""

    def __init__(self, theta: np.ndarray, cfg: QualitativeConfig):
        theta = np.asarray(theta, float)
        self.theta = theta
        self.cos, self.sin = np.cos(theta), np.sin(theta)
        w_s = static_weight(theta, cfg)
        w_d = dynamic_weight(theta, cfg)
        # Eq. 3.4.5 / 3.4.9: alpha_x w_i / sum_N w, so the scan only needs a dot product.
        self.static_coef = cfg.alpha_x * w_s / w_s.sum()
        self.dynamic_coef = cfg.alpha_x * w_d / w_d.sum()
        sector = bearing_sector(theta, cfg)
        zv = _zeta_v_table(cfg) / cfg.velocity_unit
        self.zeta_x = _zeta_x_table(cfg)[sector]
        self.zeta_v_pos = zv[sector, 0]
        self.zeta_v_neg = zv[sector, 1]


class ScanFeatures:
    """Helpers shared by the qualitative and the risk design (static, dynamic term and lambda)."""

    def __init__(self, cfg: QualitativeConfig):
        self.cfg = cfg
        self._tables: dict[int, _RayTables] = {}

    def tables(self, theta) -> _RayTables:
        n = len(theta)
        t = self._tables.get(n)
        if t is None:
            t = self._tables[n] = _RayTables(theta, self.cfg)
        return t

    def static(self, tab: _RayTables, scan) -> float:
        """Eq. 3.4.5."""
        st = scan.static
        if not st.any():
            return 0.0
        idx = np.flatnonzero(st)
        e = np.exp(-self.cfg.gamma_x_stat * scan.distance[idx])
        return -float(np.dot(tab.static_coef[idx], e))

    def target_rays(self, tab: _RayTables, scan, psi: float):
        """Rays returning a target ship: (indices, x_i [m], v_y^i [m/s], v_y^i < 0, lambda_i).

        None when no ray returns a target ship. lambda_i is Eq. 3.4.10-3.4.12.
        """
        idx = np.flatnonzero(scan.moving)
        if idx.size == 0:
            return None
        x = scan.distance[idx]
        vel = scan.velocity[idx]
        c, s = math.cos(psi), math.sin(psi)
        # v_y = -(v . e_i), e_i = (cos(psi + theta_i), sin(psi + theta_i)), via body components.
        fwd = vel[:, 0] * c + vel[:, 1] * s
        stb = vel[:, 1] * c - vel[:, 0] * s
        vy = -(fwd * tab.cos[idx] + stb * tab.sin[idx])
        neg = vy < 0.0
        cfg = self.cfg
        g = np.where(neg, cfg.gamma_lambda_neg, cfg.gamma_lambda_pos)
        a = np.where(neg, cfg.alpha_lambda_neg, cfg.alpha_lambda_pos)
        lam = 1.0 / (1.0 + np.exp(a - g * x))          # Eq. 3.4.10-3.4.12
        return idx, x, vy, neg, lam

    def dynamic(self, tab: _RayTables, scan, psi: float, rays=None) -> float:
        """Eq. 3.4.9 (0 when no ray returns a target ship); ``rays`` = target_rays(...) if known."""
        if rays is None:
            rays = self.target_rays(tab, scan, psi)
            if rays is None:
                return 0.0
        idx, x, vy, neg, lam = rays
        zv = np.where(neg, tab.zeta_v_neg[idx], tab.zeta_v_pos[idx])
        raw = np.exp((zv * vy - tab.zeta_x[idx]) * x)  # Eq. 3.4.7 / alpha_x in dynamic_coef
        return -float(np.dot(tab.dynamic_coef[idx] * (1.0 - lam), raw))


class QualitativeReward(RewardDesign):
    """Thesis §3.4 qualitative COLREG reward (see the module docstring).

    Args:
        config: shared :class:`~colav.rewards.base.RewardConfig` (path term, r_exists, r_coll and
            the fallback lambda when no target ship is detected).
        qualitative: :class:`QualitativeConfig` or a mapping of its fields.
    """

    name = "qualitative"
    options = ("config", "qualitative", "colreg")

    def __init__(self, config: RewardConfig | None = None, *, qualitative=None, colreg=None,
                 **kwargs: Any):
        if kwargs:
            raise ConfigError(f"unknown reward options {sorted(kwargs)} for {self.name!r}; "
                              f"valid keys: {', '.join(self.options)}")
        super().__init__(config, colreg=colreg)
        self.qualitative = as_config(QualitativeConfig, qualitative, "qualitative")
        self._features = ScanFeatures(self.qualitative)

    def colav_terms(self, tr: Transition) -> tuple[float, float, float]:
        f = self._features
        tab = f.tables(tr.ray_angles)
        scan = tr.scan
        r_stat = f.static(tab, scan)
        rays = f.target_rays(tab, scan, tr.state.psi)
        if rays is None:
            return r_stat, 0.0, self.config.lam
        return r_stat, f.dynamic(tab, scan, tr.state.psi, rays), float(rays[4].min())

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

The reward is stateless: everything is computed from the :class:`~colav.rewards.base.Transition`
(or, for N env members at once, the :class:`~colav.rewards.base.BatchTransition`). All per-ray
work is vectorised over the rays of all members; the ray sums of Eq. 3.4.5/3.4.9 are accumulated
per member in ray order; the angle weights are computed once per design instance and ray count.
With numba the same arithmetic runs as compiled per-member loops over the rays
(:mod:`colav.rewards._kernels`, the same bits).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

from colav.config import ConfigError
from colav.geometry import wrap_angle
from colav.rewards import _kernels
from colav.rewards.base import (
    COL_PSI,
    BatchTransition,
    RewardConfig,
    RewardDesign,
    as_config,
)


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
        # Eq. 3.4.5 / 3.4.9: alpha_x w_i / sum_N w, so the scan only needs a weighted sum. The
        # coefficients are stored negated: the sums of the negated terms are the (<= 0) rewards.
        self.static_coef = cfg.alpha_x * w_s / w_s.sum()
        self.dynamic_coef = cfg.alpha_x * w_d / w_d.sum()
        self.neg_static_coef = -self.static_coef
        self.neg_dynamic_coef = -self.dynamic_coef
        sector = bearing_sector(theta, cfg)
        zv = _zeta_v_table(cfg) / cfg.velocity_unit
        self.zeta_x = _zeta_x_table(cfg)[sector]
        self.zeta_v_pos = zv[sector, 0]
        self.zeta_v_neg = zv[sector, 1]
        self.zeta_v = np.stack([self.zeta_v_pos, self.zeta_v_neg])
        """zeta_v / velocity_unit per ray, row 0 for v_y >= 0, row 1 for v_y < 0."""
        self.gamma_lambda = np.array([cfg.gamma_lambda_pos, cfg.gamma_lambda_neg])
        self.alpha_lambda = np.array([cfg.alpha_lambda_pos, cfg.alpha_lambda_neg])
        # 0-d constants: the same values as the python floats, cheaper in short-array arithmetic
        self.n_rays = np.array(len(theta), np.intp)
        self.neg_gamma_x_stat = np.array(-cfg.gamma_x_stat)
        self.zero, self.one = np.array(0.0), np.array(1.0)
        self.kernel = np.ascontiguousarray(np.stack([
            self.neg_static_coef, self.neg_dynamic_coef, self.cos, self.sin, self.zeta_x,
            self.zeta_v_pos, self.zeta_v_neg]))
        """The same per-ray constants as the ``(7, R)`` table of the compiled path
        (:data:`colav.rewards._kernels.TAB_ROWS`)."""


def _kernel_scan_params(p: np.ndarray, cfg: QualitativeConfig) -> None:
    """Write the scan constants of :class:`_RayTables` into the compiled path's parameter
    vector ``p`` (:mod:`colav.rewards._kernels`)."""
    p[_kernels.P_NEG_GAMMA_X_STAT] = -cfg.gamma_x_stat
    p[_kernels.P_GL_POS], p[_kernels.P_GL_NEG] = cfg.gamma_lambda_pos, cfg.gamma_lambda_neg
    p[_kernels.P_AL_POS], p[_kernels.P_AL_NEG] = cfg.alpha_lambda_pos, cfg.alpha_lambda_neg


class TargetRays(NamedTuple):
    """The rays returning a target ship, of all members, member by member in ray order."""

    n: int
    """Number of members N."""
    member: np.ndarray
    """Member of each such ray ``(P,)`` intp (non-decreasing)."""
    ray: np.ndarray
    """Ray index ``(P,)`` intp."""
    flat: np.ndarray
    """Index into the flattened ``(N, R)`` scan arrays ``(P,)`` intp."""
    x: np.ndarray
    """Distance x_i [m]."""
    vy: np.ndarray
    """v_y^i, the hit ship's velocity on the ray line, towards the own ship [m/s]."""
    neg: np.ndarray
    """1 where v_y^i < 0 (receding), else 0 (uint8)."""
    lam: np.ndarray
    """Prioritisation factor lambda_i (Eq. 3.4.10-3.4.12)."""
    cos_psi: np.ndarray
    """cos of the own heading per member ``(N,)``."""
    sin_psi: np.ndarray
    """sin of the own heading per member ``(N,)``."""

    def min_lam(self, default: float) -> np.ndarray:
        """Per member the smallest lambda_i, ``default`` for a member without such rays."""
        out = np.empty(self.n)
        out.fill(np.inf)
        np.minimum.at(out, self.member, self.lam)
        out[out == np.inf] = default
        return out


class ScanFeatures:
    """Helpers shared by the qualitative and the risk design (static, dynamic term and lambda)
    on batches of scans (``(N, R)`` arrays). The ray sums are accumulated per member in ray
    order (``np.bincount``), so a member's result does not depend on the other members."""

    def __init__(self, cfg: QualitativeConfig):
        self.cfg = cfg
        self._tables: dict[int, _RayTables] = {}

    def tables(self, theta) -> _RayTables:
        n = len(theta)
        t = self._tables.get(n)
        if t is None:
            t = self._tables[n] = _RayTables(theta, self.cfg)
        return t

    def static(self, tab: _RayTables, scan) -> np.ndarray:
        """Eq. 3.4.5 per member ``(N,)`` (0 without static returns)."""
        st = scan.static
        flat = st.ravel().nonzero()[0]
        e = np.exp(tab.neg_gamma_x_stat * scan.distance.ravel()[flat])
        return np.bincount(flat // tab.n_rays, tab.neg_static_coef[flat % tab.n_rays] * e,
                           len(st))

    def target_rays(self, tab: _RayTables, scan, psi: np.ndarray) -> TargetRays:
        """The rays returning a target ship with x_i, v_y^i and lambda_i (Eq. 3.4.10-3.4.12);
        ``psi`` ``(N,)`` own headings [rad]."""
        mv = scan.moving
        flat = mv.ravel().nonzero()[0]
        m = flat // tab.n_rays
        r = flat % tab.n_rays
        x = scan.distance.ravel()[flat]
        vel = scan.velocity.reshape(-1, 2).take(flat, axis=0)
        vn, ve = vel[:, 0], vel[:, 1]
        psi = np.ascontiguousarray(psi)   # the same transcendental loop for any batch layout
        cos_psi, sin_psi = np.cos(psi), np.sin(psi)
        c, s = cos_psi[m], sin_psi[m]
        # v_y = -(v . e_i), e_i = (cos(psi + theta_i), sin(psi + theta_i)), via body components.
        fwd = vn * c + ve * s
        stb = ve * c - vn * s
        vy = -(fwd * tab.cos[r] + stb * tab.sin[r])
        neg = (vy < tab.zero).view(np.uint8)
        lam = tab.one / (tab.one + np.exp(tab.alpha_lambda[neg] - tab.gamma_lambda[neg] * x))
        return TargetRays(len(mv), m, r, flat, x, vy, neg, lam, cos_psi, sin_psi)

    def dynamic(self, tab: _RayTables, rays: TargetRays) -> np.ndarray:
        """Eq. 3.4.9 per member ``(N,)`` (0 for a member without target-ship rays)."""
        r = rays.ray
        raw = np.exp((tab.zeta_v[rays.neg, r] * rays.vy - tab.zeta_x[r]) * rays.x)  # Eq. 3.4.7
        return np.bincount(rays.member, tab.neg_dynamic_coef[r] * (tab.one - rays.lam) * raw,
                           rays.n)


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
        _kernel_scan_params(self._kernel_params, self.qualitative)
        if type(self).colav_terms_batch is QualitativeReward.colav_terms_batch:
            self._kernel_kind = _kernels.KIND_QUALITATIVE

    def _kernel_table(self, bt: BatchTransition) -> np.ndarray:
        return self._features.tables(bt.ray_angles).kernel

    def colav_terms_batch(self, bt: BatchTransition):
        f = self._features
        tab = f.tables(bt.ray_angles)
        rays = f.target_rays(tab, bt.scan, bt.state[:, COL_PSI])
        return f.static(tab, bt.scan), f.dynamic(tab, rays), rays.min_lam(self.config.lam)

r"""Risk-based implementation of the COLREGs (thesis §3.5, Eq. 3.5.1-3.5.14, Table 3.5.1).

The reward has the structure of Eq. 3.5.1 (= Eq. 3.4.1):

.. math::
    r = \lambda r_{path} + (1-\lambda)(r_{colav,stat} + r_{colav,dyn}) + r_{exists},
    \qquad r_{colav,dyn} = -\beta_{CRI} \sum_k CRI_k \quad\text{(Eq. 3.5.3)}

The path term (Eq. 3.4.3) and the static term (Eq. 3.4.5) are those of the qualitative design,
with the Table 3.4.1 constants, as §3.5.1 says ("reusing the corresponding parts").

Weighting λ of Eq. 3.5.1
    §3.5.1 states that the total reward "has the same structure as before ... only with a
    risk-based penalty for dynamic obstacles", and Table 3.5.1 defines no λ constants, so λ is
    the prioritisation factor of the qualitative approach (Eq. 3.4.10-3.4.12, Table 3.4.1): the
    smallest λ_i over the rays returning a target ship, ``RewardConfig.lam`` (0.5) if none. The
    per-ray ``(1 - λ_i)`` factor of Eq. 3.4.9 is *not* applied to the CRI (Eq. 3.5.3 has none).
    ``RiskConfig.lam_source = "fixed"`` uses ``RewardConfig.lam`` always instead.

One CRI per detected target ship
    A target ship counts as detected when at least one ray returns it (``scan.target``). Its CRI
    uses the ship's true position and velocity (the AIS assumption of §3.3.1.2) relative to the
    own ship, not the ray readings:

    * relative position :math:`p = p_{TS} - p_{OS}`, range :math:`R = |p|`, relative velocity
      :math:`w = v_{TS} - v_{OS}`, :math:`v_R = |w|`;
    * CPA (Eq. 2.2.12-2.2.13 in vector form, :func:`cpa`): :math:`TCPA = -p\cdot w/|w|^2`,
      :math:`DCPA = (w \times p)/|w|` (signed as :math:`R\sin(\chi_R-\chi_{OS}-\theta_T-\pi)`);
    * memberships :func:`u_dcpa` (3.5.4), :func:`tcpa_bounds` (3.5.5), :func:`u_tcpa` (3.5.7),
      :func:`u_range` (3.5.9-3.5.10, :math:`L_{pp}` = own hull length, 12.55 m, so
      :math:`R_L` = 100.4 m, :math:`R_U` = 225.9 m), :func:`u_bearing` (3.5.11, θ_T = relative
      bearing, positive to starboard), :func:`u_velocity` (3.5.12, the ship's over-ground
      velocity decomposed on the line of sight, v_y towards the own ship positive);
    * :func:`cri` (3.5.13): :math:`\max(0, \alpha_{CPA}\sqrt{u_{DCPA}u_{TCPA}} +
      \alpha_\theta u_\theta + \alpha_R u_R + \alpha_V u_V) \in [0, 1]` since Σα = 1 (3.5.14).

Corrections of the printed equations (each also noted at the function)
    1. Eq. 3.5.10 prints the numerator as :math:`(R_U - R_L)`, which makes u_R ≡ 1 between the
       bounds; it must be :math:`(R_U - R)`.
    2. Eq. 3.5.11 squares before clipping, so on port u_θ rises again beyond θ_NU (= 1 at
       −180°); the ratio is clipped to [0, 1] *before* squaring.
    3. Eq. 3.5.5: for :math:`|DCPA| > d_L` the printed :math:`t_L = (d_L - DCPA)/v_R` is negative
       for DCPA > d_L (and, with the signed DCPA, large for DCPA < −d_L). We use :math:`t_L = 0`,
       the continuous extension of :math:`\sqrt{d_L^2 - DCPA^2}/v_R` (which is 0 at
       :math:`|DCPA| = d_L`); u_TCPA is then continuous across the TCPA sign change.
       :math:`t_U` uses :math:`\max(0, d_U^2 - DCPA^2)` (the thesis assumes |DCPA| <= d_U).
    4. Eq. 3.5.7 is garbled in print. Intended (and implemented): for TCPA >= 0 the Eq. 3.5.6
       form on TCPA (1 if TCPA <= t_L, 0 if TCPA >= t_U, else ((t_U − TCPA)/(t_U − t_L))²); for
       TCPA < 0: ((t_NL − |TCPA|)/t_NL)² if |TCPA| < t_NL else 0, with t_NL = d_L / v_R.
    5. Eq. 3.5.11's text names the bounds "θ_PU, θ_PU, θ_PU, θ_PU" (meant θ_PU, θ_PL, θ_NU,
       θ_NL), Eq. 3.5.3 puts β_CRI inside the sum (a constant; same value), and Eq. 3.5.8 mixes
       degrees and radians (unused: the thesis dropped R_D for Eq. 3.5.9).
    6. No relative motion (v_R = 0): TCPA = 0, DCPA = R and u_TCPA = 1 (the limit of t_L, t_U,
       t_NL → ∞).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

from colav.config import ConfigError
from colav.geometry import NO_RELATIVE_MOTION, velocity_over_ground, wrap_angle
from colav.geometry import cpa as geometry_cpa
from colav.rewards import _kernels
from colav.rewards.base import (
    COL_PSI,
    COL_U,
    COL_V,
    COL_X,
    COL_Y,
    BatchTransition,
    RewardConfig,
    RewardDesign,
    Transition,
    _const,
    as_config,
)
from colav.rewards.qualitative import QualitativeConfig, ScanFeatures, _kernel_scan_params
from colav.sensing.rangefinder import SENSOR_RANGE

_TINY = 1e-12


@dataclass(frozen=True)
class RiskConfig:
    """Constants of the risk-based reward (thesis Table 3.5.1)."""

    beta_cri: float = 10.0
    """Scaling beta_CRI of the summed CRI in r_colav,dyn (Eq. 3.5.3) [-]. Source: Table 3.5.1."""
    beta_rl: float = 8.0
    """Lower distance bound R_L = beta_RL L_pp (Eq. 3.5.9a) [-]. Source: Table 3.5.1, §3.5.1.1
    (8 L_pp instead of the literature's 12 L_pp "due to smaller scale")."""
    beta_ru: float = 18.0
    """Upper distance bound R_U = beta_RU L_pp (Eq. 3.5.9b) [-]. Source: Table 3.5.1."""
    l_pp: float | None = None
    """Own-ship length L_pp of Eq. 3.5.9 [m]; None = the own hull length (World.hull_length,
    VesselConfig.hull_length = 12.55 m). Source: not stated in the thesis; colav choice from the
    own ship's hull (docs/rewards.md)."""
    theta_pu: float = 180.0
    """Positive (starboard) upper bearing limit theta_PU of Eq. 3.5.11 [deg].
    Source: Table 3.5.1."""
    theta_pl: float = 45.0
    """Positive (starboard) lower bearing limit theta_PL of Eq. 3.5.11 [deg].
    Source: Table 3.5.1."""
    theta_nu: float = 90.0
    """Negative (port) upper bearing limit theta_NU of Eq. 3.5.11 [deg]. Source: Table 3.5.1."""
    theta_nl: float = 22.5
    """Negative (port) lower bearing limit theta_NL of Eq. 3.5.11 [deg]. Source: Table 3.5.1."""
    alpha_cpa: float = 0.3
    """Weight alpha_CPA of sqrt(u_DCPA u_TCPA) in Eq. 3.5.13 [-]. Source: Table 3.5.1."""
    alpha_theta: float = 0.2
    """Weight alpha_theta_T of u_theta_T in Eq. 3.5.13 [-]. Source: Table 3.5.1."""
    alpha_r: float = 0.3
    """Weight alpha_R of u_R in Eq. 3.5.13 [-]. Source: Table 3.5.1."""
    alpha_v: float = 0.2
    """Weight alpha_V of u_V in Eq. 3.5.13 [-]. Source: Table 3.5.1."""
    d_l: float = 320.0
    """Minimal safe encounter distance d_L (Eq. 3.5.4-3.5.7) [m]. Source: Table 3.5.1."""
    d_u: float = SENSOR_RANGE
    """Absolute safe encounter distance d_U (Eq. 3.5.4-3.5.5) [m]. Source: Table 3.5.1 (= S_r)."""
    cpa_gate: bool = False
    """Multiply each ship's CRI by sqrt(u_DCPA u_TCPA) [bool]. Source: colav option, off = thesis
    Eq. 3.5.13. Without it a ship inside the sensor range adds alpha_theta u_theta + alpha_V u_V
    (up to 0.4, i.e. a penalty of 4 per step) even when its CPA is far outside d_U, so an agent
    is paid to keep every ship beyond sensor range (docs/rewards.md, docs/agents.md)."""
    gate_range: bool = True
    """With ``cpa_gate``: gate the range term alpha_R u_R too [bool]. False leaves it ungated, so a
    ship within R_U costs up to beta_CRI alpha_R per step whatever its CPA. Source: colav
    experiment (docs/agents.md, session 4)."""
    proximity: float = 0.0
    """Weight w_P of a proximity term added to r_colav,dyn [-]: w_P times the qualitative design's
    dynamic penalty (Eq. 3.4.9 with the Table 3.4.1 constants of ``qualitative``), so a target
    ship costs by its distance and bearing whatever its CPA. Source: colav option, 0 = thesis
    Eq. 3.5.3 (docs/rewards.md, docs/agents.md session 5)."""
    lam_source: str = "prioritisation"
    """Weighting lambda of Eq. 3.5.1 [-]: "prioritisation" = min lambda_i of Eq. 3.4.10 over the
    target-ship rays (RewardConfig.lam if none), "fixed" = RewardConfig.lam. Source: colav reading
    of §3.5.1 ("same structure as before"); docs/rewards.md."""

    def __post_init__(self):
        for f in self.__dataclass_fields__:
            v = getattr(self, f)
            if f in ("lam_source", "l_pp", "cpa_gate", "gate_range"):
                continue
            if not (isinstance(v, int | float) and math.isfinite(v)):
                raise ConfigError(f"RiskConfig.{f} must be a finite number, got {v!r}")
        if self.proximity < 0:
            raise ConfigError(f"RiskConfig.proximity must be >= 0, got {self.proximity!r}")
        if self.l_pp is not None and not (math.isfinite(self.l_pp) and self.l_pp > 0):
            raise ConfigError("RiskConfig.l_pp must be positive or None")
        if not 0 < self.d_l < self.d_u:
            raise ConfigError("RiskConfig needs 0 < d_l < d_u")
        if not 0 < self.beta_rl < self.beta_ru:
            raise ConfigError("RiskConfig needs 0 < beta_rl < beta_ru")
        if not (0 <= self.theta_pl < self.theta_pu <= 180 and 0 <= self.theta_nl < self.theta_nu
                <= 180):
            raise ConfigError("RiskConfig bearing limits need 0 <= lower < upper <= 180 deg")
        alphas = (self.alpha_cpa, self.alpha_theta, self.alpha_r, self.alpha_v)
        if min(alphas) < 0 or abs(sum(alphas) - 1.0) > 1e-9:
            raise ConfigError(f"RiskConfig weights must be >= 0 and sum to 1 (Eq. 3.5.14), "
                              f"got {alphas}")
        if not isinstance(self.cpa_gate, bool):
            raise ConfigError(f"RiskConfig.cpa_gate must be true or false, got {self.cpa_gate!r}")
        if not isinstance(self.gate_range, bool):
            raise ConfigError(f"RiskConfig.gate_range must be true or false, got "
                              f"{self.gate_range!r}")
        if self.lam_source not in ("prioritisation", "fixed"):
            raise ConfigError("RiskConfig.lam_source must be 'prioritisation' or 'fixed'")


DEFAULT = RiskConfig()


# -- pure functions (scalars or numpy arrays) ---------------------------------------------------
def cpa(p_rel, v_rel):
    """Signed DCPA [m], TCPA [s] and relative speed v_R [m/s] (Eq. 2.2.12-2.2.13, vector form).

    ``p_rel`` = p_TS − p_OS and ``v_rel`` = v_TS − v_OS, shape ``(..., 2)`` (north, east).
    TCPA = −p·w/|w|², DCPA = (w_n p_e − w_e p_n)/|w|, which equals
    R sin(χ_R − χ_OS − θ_T − π) with χ_OS + θ_T the absolute bearing of the TS; |DCPA| is the
    miss distance. TCPA < 0 once the ships have passed. With v_R = 0: TCPA = 0, DCPA = R.
    """
    tcpa, dcpa, vr = geometry_cpa(p_rel, v_rel)
    return dcpa, tcpa, vr


def u_dcpa(dcpa, cfg: RiskConfig = DEFAULT):
    """DCPA membership (Eq. 3.5.4): 1 if |DCPA| <= d_L, 0 if >= d_U, else
    ((d_U − |DCPA|)/(d_U − d_L))². ``dcpa`` [m]."""
    d = np.abs(np.asarray(dcpa, float))
    q = np.clip((cfg.d_u - d) / (cfg.d_u - cfg.d_l), 0.0, 1.0)
    return q * q


def tcpa_bounds(dcpa, v_r, cfg: RiskConfig = DEFAULT):
    """Lower and upper TCPA bounds t_L, t_U [s] (Eq. 3.5.5, corrected).

    t_L = sqrt(d_L² − DCPA²)/v_R if |DCPA| <= d_L, **0** otherwise (printed: (d_L − DCPA)/v_R,
    negative; correction 3 of the module docstring); t_U = sqrt(max(0, d_U² − DCPA²))/v_R.
    ``v_r`` = 0 gives inf.
    """
    d2 = np.asarray(dcpa, float) ** 2
    v = np.asarray(v_r, float)
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = np.where(v > _TINY, 1.0 / np.maximum(v, _TINY), np.inf)
        t_l = np.where(d2 < cfg.d_l ** 2, np.sqrt(np.maximum(cfg.d_l ** 2 - d2, 0.0)) * inv, 0.0)
        t_u = np.where(d2 < cfg.d_u ** 2, np.sqrt(np.maximum(cfg.d_u ** 2 - d2, 0.0)) * inv, 0.0)
    return t_l, t_u


def u_tcpa(tcpa, dcpa, v_r, cfg: RiskConfig = DEFAULT):
    """Signed TCPA membership (Eq. 3.5.7, layout restored; correction 4).

    TCPA >= 0: 1 if TCPA <= t_L, 0 if TCPA >= t_U, else ((t_U − TCPA)/(t_U − t_L))².
    TCPA < 0: ((t_NL − |TCPA|)/t_NL)² if |TCPA| < t_NL else 0, t_NL = d_L/v_R.
    ``tcpa`` [s], ``dcpa`` [m], ``v_r`` [m/s].
    """
    t = np.asarray(tcpa, float)
    t_l, t_u = tcpa_bounds(dcpa, v_r, cfg)
    v = np.asarray(v_r, float)
    with np.errstate(divide="ignore", invalid="ignore"):
        span = t_u - t_l
        pos = np.where(t <= t_l, 1.0, np.where(
            t >= t_u, 0.0, ((t_u - t) / np.where(span > 0, span, 1.0)) ** 2))
        t_nl = np.where(v > _TINY, cfg.d_l / np.maximum(v, _TINY), np.inf)
        qn = np.clip(np.where(np.isinf(t_nl), 1.0, (t_nl - np.abs(t)) / t_nl), 0.0, 1.0)
    return np.where(t >= 0.0, pos, qn * qn)


def range_bounds(l_pp: float, cfg: RiskConfig = DEFAULT) -> tuple[float, float]:
    """R_L = beta_RL L_pp and R_U = beta_RU L_pp [m] (Eq. 3.5.9). ``l_pp`` [m]."""
    return cfg.beta_rl * l_pp, cfg.beta_ru * l_pp


def u_range(r, l_pp: float, cfg: RiskConfig = DEFAULT):
    """Distance membership (Eq. 3.5.10, corrected numerator (R_U − R); correction 1).

    1 if R <= R_L, 0 if R >= R_U, else ((R_U − R)/(R_U − R_L))². ``r`` [m], ``l_pp`` [m].
    """
    r_l, r_u = range_bounds(l_pp, cfg)
    q = np.clip((r_u - np.asarray(r, float)) / (r_u - r_l), 0.0, 1.0)
    return q * q


def u_bearing(theta_t, cfg: RiskConfig = DEFAULT):
    """Bearing membership (Eq. 3.5.11, ratio clipped *before* squaring; correction 2).

    θ_T >= 0 (starboard): clip((θ_PU − θ_T)/(θ_PU − θ_PL), 0, 1)²;
    θ_T < 0 (port): clip((θ_NU − |θ_T|)/(θ_NU − θ_NL), 0, 1)². ``theta_t`` [rad], wrapped to
    [−π, π).
    """
    th = wrap_angle(np.asarray(theta_t, float))
    pu, pl = math.radians(cfg.theta_pu), math.radians(cfg.theta_pl)
    nu, nl = math.radians(cfg.theta_nu), math.radians(cfg.theta_nl)
    q = np.where(th >= 0.0, (pu - th) / (pu - pl), (nu - np.abs(th)) / (nu - nl))
    q = np.clip(q, 0.0, 1.0)
    return q * q


def los_velocity(p_rel, v_ts):
    """Velocity ``v_ts`` (north, east) decomposed on the line of sight ``p_rel`` = p_TS − p_OS.

    Returns (v_x, v_y) [m/s]: v_y along the line, positive towards the own ship; v_x across it,
    positive clockwise around the own ship (the convention of Fig. 3.3.2 / sector velocities).
    """
    p = np.asarray(p_rel, float)
    v = np.asarray(v_ts, float)
    beta = np.arctan2(p[..., 1], p[..., 0])
    c, s = np.cos(beta), np.sin(beta)
    v_y = -(v[..., 0] * c + v[..., 1] * s)
    v_x = -v[..., 0] * s + v[..., 1] * c
    return v_x, v_y


def u_velocity(v_x, v_y):
    """Approach-velocity membership u_V = v_y / sqrt(v_x² + v_y²) in [−1, 1] (Eq. 3.5.12);
    0 for a ship at rest. [m/s] in, [-] out."""
    v_x = np.asarray(v_x, float)
    v_y = np.asarray(v_y, float)
    sp = np.hypot(v_x, v_y)
    return np.where(sp > _TINY, v_y / np.where(sp > _TINY, sp, 1.0), 0.0)


def cri(ud, ut, uth, ur, uv, cfg: RiskConfig = DEFAULT):
    """Collision risk index (Eq. 3.5.13):
    max(0, α_CPA sqrt(u_DCPA u_TCPA) + α_θ u_θ + α_R u_R + α_V u_V), in [0, 1]; times
    sqrt(u_DCPA u_TCPA) with ``cfg.cpa_gate``."""
    g = np.sqrt(np.asarray(ud) * np.asarray(ut))
    val = (cfg.alpha_cpa * g + cfg.alpha_theta * np.asarray(uth) + cfg.alpha_r * np.asarray(ur)
           + cfg.alpha_v * np.asarray(uv))
    if cfg.cpa_gate:
        val = val * g
        if not cfg.gate_range:
            val = val + cfg.alpha_r * np.asarray(ur) * (1.0 - g)
    return np.maximum(0.0, val)


class RiskComponents(NamedTuple):
    """Per-ship intermediate quantities of the CRI (arrays of shape ``(n,)``)."""

    range: np.ndarray
    """R [m]."""
    bearing: np.ndarray
    """θ_T, relative bearing, positive to starboard [rad]."""
    dcpa: np.ndarray
    """Signed DCPA [m]."""
    tcpa: np.ndarray
    """TCPA [s]."""
    v_r: np.ndarray
    """Relative speed [m/s]."""
    u_dcpa: np.ndarray
    u_tcpa: np.ndarray
    u_bearing: np.ndarray
    u_range: np.ndarray
    u_velocity: np.ndarray
    cri: np.ndarray


def own_velocity(psi: float, u: float, v: float) -> np.ndarray:
    """Own-ship over-ground velocity (north, east) [m/s] from heading and body surge/sway."""
    return np.array(velocity_over_ground(float(psi), float(u), float(v)))


def ship_risk(own_xy, own_vel, own_psi: float, ts_xy, ts_vel, l_pp: float,
              cfg: RiskConfig = DEFAULT) -> RiskComponents:
    """CRI and all memberships for target ships at ``ts_xy`` ``(n, 2)`` with velocity ``ts_vel``
    ``(n, 2)`` seen from an own ship at ``own_xy`` with velocity ``own_vel`` and heading
    ``own_psi`` [rad]. Positions [m], velocities (north, east) [m/s], ``l_pp`` [m]."""
    p = np.asarray(ts_xy, float).reshape(-1, 2) - np.asarray(own_xy, float)
    v_ts = np.asarray(ts_vel, float).reshape(-1, 2)
    w = v_ts - np.asarray(own_vel, float)
    r = np.hypot(p[:, 0], p[:, 1])
    theta = wrap_angle(np.arctan2(p[:, 1], p[:, 0]) - own_psi)
    dcpa, tcpa, vr = cpa(p, w)
    ud = u_dcpa(dcpa, cfg)
    ut = u_tcpa(tcpa, dcpa, vr, cfg)
    uth = u_bearing(theta, cfg)
    ur = u_range(r, l_pp, cfg)
    # u_V (Eq. 3.5.12) with the ship's own speed as denominator, thresholded exactly like the
    # reward's pair CRI (_PairCRI; the rotated components can differ from it in the last bit).
    _, v_y = los_velocity(p, v_ts)
    sp = np.hypot(v_ts[:, 0], v_ts[:, 1])
    ok = (sp > _TINY) & (r > _TINY)
    uv = np.where(ok, v_y / np.where(ok, sp, 1.0), 0.0)
    return RiskComponents(r, theta, dcpa, tcpa, vr, ud, ut, uth, ur, uv,
                          cri(ud, ut, uth, ur, uv, cfg))


class _PairCRI:
    """The CRI of :func:`ship_risk` (Eq. 3.5.4-3.5.13 with the corrections above) for flat arrays
    of (own ship, target ship) pairs, without the intermediate components: the reward's path.
    The tests check it against the vectorised membership functions."""

    def __init__(self, cfg: RiskConfig):
        self.cfg = cfg
        k = _const
        pu, pl = math.radians(cfg.theta_pu), math.radians(cfg.theta_pl)
        nu, nl = math.radians(cfg.theta_nu), math.radians(cfg.theta_nl)
        self.pu, self.p_span, self.nu, self.n_span = k(pu), k(pu - pl), k(nu), k(nu - nl)
        self.d_l, self.d_u, self.d_span = k(cfg.d_l), k(cfg.d_u), k(cfg.d_u - cfg.d_l)
        self.d_l2, self.d_u2 = k(cfg.d_l * cfg.d_l), k(cfg.d_u * cfg.d_u)
        self.zero, self.one, self.tiny, self.still = k(0.0), k(1.0), k(_TINY), \
            k(NO_RELATIVE_MOTION)
        self.pi, self.two_pi = k(math.pi), k(2.0 * math.pi)
        self.a_cpa, self.a_theta = k(cfg.alpha_cpa), k(cfg.alpha_theta)
        self.a_r, self.neg_a_v = k(cfg.alpha_r), k(-cfg.alpha_v)

    def __call__(self, p, v_ts, v_os, psi, r_l, r_u) -> np.ndarray:
        """CRI ``(K,)`` of ``K`` pairs: ``p`` = TS minus own position ``(2, K)`` (rows north,
        east) [m], ``v_ts`` / ``v_os`` TS / own velocity ``(2, K)`` [m/s], own heading ``psi``
        [rad] and the range bounds R_L, R_U [m] ``(K,)``. Every row is a contiguous array."""
        zero, one = self.zero, self.one
        mx, where = np.maximum, np.where
        px, py = p
        w = v_ts - v_os
        pw, ww, vp = p * w, w * w, v_ts * p
        r = np.hypot(px, py)
        vr2 = ww[0] + ww[1]
        # CPA (Eq. 2.2.12-2.2.13, colav.geometry.cpa): no relative motion at the same threshold
        # gives DCPA = R and u_TCPA = 1; elsewhere the guards below only keep divisions finite.
        # s = TCPA v_R = -p.w/|w| is the distance to the CPA along the relative track.
        still = vr2 <= self.still
        any_still = np.count_nonzero(still)
        vr = np.sqrt(mx(vr2, self.still))
        minus_s = (pw[0] + pw[1]) / vr
        dcpa = np.abs(w[0] * py - w[1] * px) / vr
        if any_still:
            dcpa = where(still, r, dcpa)
        d2 = dcpa * dcpa
        # Rows: u_DCPA, u_TCPA, u_theta, u_R before clipping to [0, 1] and squaring.
        q = np.empty((4, len(r)))
        np.divide(self.d_u - dcpa, self.d_span, out=q[0])           # Eq. 3.5.4
        # u_TCPA (Eq. 3.5.5/3.5.7, corrections 3 and 4) in distances along the relative track
        # (times v_R): t_L v_R = sqrt(d_L^2 - DCPA^2) (0 for DCPA >= d_L), t_U v_R likewise;
        # TCPA >= 0: 1 up to t_L, ((t_U - TCPA)/(t_U - t_L))^2, 0 from t_U (t_U = t_L only
        # where DCPA >= d_U, i.e. u_DCPA = 0); TCPA < 0: ((t_NL - |TCPA|)/t_NL)^2 =
        # (1 + TCPA v_R/d_L)^2 down to 0.
        lo = np.sqrt(mx(self.d_l2 - d2, zero))
        hi = np.sqrt(mx(self.d_u2 - d2, zero))
        q[1] = where(minus_s <= zero, (hi + minus_s) / mx(hi - lo, self.tiny),
                     one - minus_s / self.d_l)
        th = (np.arctan2(py, px) - psi + self.pi) % self.two_pi - self.pi  # wrap_angle
        q[2] = where(th >= zero, (self.pu - th) / self.p_span,  # Eq. 3.5.11 (clip, then square)
                     (self.nu + th) / self.n_span)
        np.divide(r_u - r, r_u - r_l, out=q[3])                      # Eq. 3.5.10 (R_U - R)
        np.minimum(mx(q, zero, out=q), one, out=q)
        np.multiply(q, q, out=q)
        ud, ut, uth, ur = q
        if any_still:
            ut[still] = one
        sp = np.hypot(v_ts[0], v_ts[1])                          # Eq. 3.5.12
        bad = (sp <= self.tiny) | (r <= self.tiny)
        den = r * sp
        if np.count_nonzero(bad):
            den[bad] = one
        uv_neg = (vp[0] + vp[1]) / den                             # -u_V
        if np.count_nonzero(bad):
            uv_neg[bad] = zero
        g = np.sqrt(ud * ut)
        val = (self.a_cpa * g + self.a_theta * uth + self.a_r * ur
               + self.neg_a_v * uv_neg)                              # Eq. 3.5.13
        if self.cfg.cpa_gate:
            val = val * g
            if not self.cfg.gate_range:
                val = val + self.a_r * ur * (one - g)
        return mx(val, zero)


# -- the design ---------------------------------------------------------------------------------
class RiskReward(RewardDesign):
    """Thesis §3.5 risk-based (CRI) COLREG reward (see the module docstring).

    Args:
        config: shared :class:`~colav.rewards.base.RewardConfig`.
        qualitative: :class:`~colav.rewards.qualitative.QualitativeConfig` (or mapping) for the
            reused static term and the prioritisation factor λ (Table 3.4.1).
        risk: :class:`RiskConfig` or a mapping of its fields (Table 3.5.1).
    """

    name = "risk"
    options = ("config", "qualitative", "risk", "colreg")

    def __init__(self, config: RewardConfig | None = None, *, qualitative=None, risk=None,
                 colreg=None, **kwargs: Any):
        if kwargs:
            raise ConfigError(f"unknown reward options {sorted(kwargs)} for {self.name!r}; "
                              f"valid keys: {', '.join(self.options)}")
        super().__init__(config, colreg=colreg)
        self.qualitative = as_config(QualitativeConfig, qualitative, "qualitative")
        self.risk = as_config(RiskConfig, risk, "risk")
        self._features = ScanFeatures(self.qualitative)
        self._cri = _PairCRI(self.risk)
        self._beta, self._zero = _const(self.risk.beta_cri), _const(0.0)
        self._set_kernel_params()

    def _set_kernel_params(self) -> None:
        """The constants of the compiled path (:mod:`colav.rewards._kernels`): those of
        :class:`_PairCRI` and the scan tables, as the numpy path uses them."""
        k, p, c, risk = _kernels, self._kernel_params, self._cri, self.risk
        _kernel_scan_params(p, self.qualitative)
        p[k.P_BETA_CRI], p[k.P_BETA_RL], p[k.P_BETA_RU] = risk.beta_cri, risk.beta_rl, \
            risk.beta_ru
        p[k.P_OWN_L_PP] = 1.0 if risk.l_pp is None else 0.0
        p[k.P_L_PP] = 0.0 if risk.l_pp is None else risk.l_pp
        for i, a in ((k.P_PU, c.pu), (k.P_P_SPAN, c.p_span), (k.P_NU, c.nu),
                     (k.P_N_SPAN, c.n_span), (k.P_D_L, c.d_l), (k.P_D_U, c.d_u),
                     (k.P_D_SPAN, c.d_span), (k.P_D_L2, c.d_l2), (k.P_D_U2, c.d_u2),
                     (k.P_TINY, c.tiny), (k.P_STILL, c.still), (k.P_PI, c.pi),
                     (k.P_TWO_PI, c.two_pi), (k.P_A_CPA, c.a_cpa), (k.P_A_THETA, c.a_theta),
                     (k.P_A_R, c.a_r), (k.P_NEG_A_V, c.neg_a_v)):
            p[i] = a
        p[k.P_CPA_GATE] = 1.0 if risk.cpa_gate else 0.0
        p[k.P_GATE_RANGE] = 1.0 if risk.gate_range else 0.0
        p[k.P_PROXIMITY] = risk.proximity
        p[k.P_LAM_FIXED] = 1.0 if risk.lam_source == "fixed" else 0.0
        if type(self).colav_terms_batch is RiskReward.colav_terms_batch:
            self._kernel_kind = k.KIND_RISK

    def _kernel_table(self, bt: BatchTransition) -> np.ndarray:
        return self._features.tables(bt.ray_angles).kernel

    def ship_risk(self, tr: Transition) -> tuple[np.ndarray, RiskComponents] | None:
        """(indices of the detected target ships, their :class:`RiskComponents`), or None."""
        scan = tr.scan
        if not scan.moving.any():
            return None
        ids = np.unique(scan.target[scan.moving])
        s = tr.state
        ships = tr.world.ships
        l_pp = self.risk.l_pp if self.risk.l_pp is not None else float(tr.world.hull_length)
        comp = ship_risk((s.x, s.y), own_velocity(s.psi, s.u, s.v), s.psi, ships.position[ids],
                         ships.velocity[ids], l_pp, self.risk)
        return ids, comp

    def colav_terms_batch(self, bt: BatchTransition):
        f = self._features
        tab = f.tables(bt.ray_angles)
        scan = bt.scan
        st = bt.state
        rays = f.target_rays(tab, scan, st[:, COL_PSI])
        n, m = rays.n, rays.member
        risk = self.risk
        # One CRI per detected (member, ship) pair: the ship rows hit by a target-ship ray, in
        # ascending row order (= per member, in ship index order).
        off = bt.ship_offset
        hit = np.zeros(len(bt.ship_position), bool)
        hit[off[m] + scan.target.ravel()[rays.flat]] = True
        rows = hit.nonzero()[0]
        pm = np.searchsorted(off[1:], rows, side="right")     # the member of each pair
        k = len(rows)
        own = st.take(pm, axis=0).T.copy()                    # rows x, y, psi, u, v, r
        p = np.empty((2, k))
        np.subtract(bt.ship_position.take(rows, axis=0).T, own[COL_X:COL_Y + 1], out=p)
        v_ts = bt.ship_velocity.take(rows, axis=0).T.copy()
        c, sn = rays.cos_psi[pm], rays.sin_psi[pm]
        u, v = own[COL_U], own[COL_V]
        v_os = np.empty((2, k))                               # velocity_over_ground
        np.subtract(u * c, v * sn, out=v_os[0])
        np.add(u * sn, v * c, out=v_os[1])
        l_pp = risk.l_pp if risk.l_pp is not None else bt.hull_length[pm]
        r_l, r_u = range_bounds(l_pp, risk)
        cri_k = self._cri(p, v_ts, v_os, own[COL_PSI], r_l, r_u)
        r_dyn = self._zero - np.bincount(pm, cri_k, n) * self._beta  # Eq. 3.5.3
        if risk.lam_source == "fixed":
            lam = np.empty(n)
            lam.fill(self.config.lam)
        else:
            lam = rays.min_lam(self.config.lam)
        if risk.proximity > 0.0:                             # colav option (RiskConfig.proximity)
            r_dyn = r_dyn + risk.proximity * f.dynamic(tab, rays)
        return f.static(tab, scan), r_dyn, lam

r"""CyberShip II 3-DOF manoeuvring models (thesis §2.1, §3.2).

Notation (Fossen 2021, SNAME): pose :math:`\eta = [x, y, \psi]` in the world frame (x north,
y east, metres; :math:`\psi` clockwise from north), body velocity :math:`\nu = [u, v, r]` (surge,
sway to starboard, yaw rate clockwise), generalised force :math:`\tau = [X, Y, N]`.

.. math::

    \dot\eta = R(\psi)\,\nu, \qquad M\dot\nu + C(\nu)\nu + D(\nu)\nu = \tau

Two parameter sets are provided:

``"reduced"`` (default)
    The model the thesis agents were trained on (gym-auv, github.com/EivMeyer/gym-auv,
    ``gym_auv/objects/vessel.py``; Heiberg's fork github.com/amalih/gym-auv is the same): linear
    damping :math:`X_u, Y_v, Y_r, N_v, N_r` and only the rigid-body Coriolis terms
    :math:`m u r` (sway) and :math:`m x_g u r` (yaw). Surge is decoupled:
    :math:`(m - X_{\dot u})\dot u = X - (-X_u) u`.

``"full"``
    The model identified by Skjetne, Smogeli and Fossen (2004), "A nonlinear ship manoeuvering
    model: Identification and adaptive control with experiments for a model ship", MIC 25(1):
    cubic surge damping, quadratic (modulus) cross-flow damping, full rigid-body and added-mass
    Coriolis :math:`C_{RB} + C_A` (Fossen 2021, Eq. 6.43/6.44 for 3 DOF).

Scaling (documented choice)
    The coefficients are those of the 1:70 laboratory model (length 1.255 m, Skjetne et al. 2004;
    the thesis text prints 1.225 m). The thesis quotes full-scale figures (U_max = 10 m/s,
    sensor range 1.5 km) which its predecessor obtained by reading one model metre as 10 m while
    keeping seconds (gym-auv "simulation units"). colav keeps exactly that reading: **lengths are
    scaled by** ``length_scale = 10`` **and time is not scaled**. Hence with the reduced model and
    full thrust: top speed 10 m/s, surge time constant 25.8/2 = 12.9 s, and a steady turning radius
    of about 90 m at full thrust and full yaw moment — the figures the thesis numbers imply. The
    hull is the laboratory hull scaled the same way: 12.55 m long, 2.9 m beam. Internally the
    right-hand side converts SI velocities to model units (divide by ``length_scale``), evaluates
    the identified model, and converts back. Forces/moments stay in model units (N, N·m).

Actuators (thesis §3.2: bow thruster neglected)
    ``a ∈ [-1, 1]^2``; surge thrust ``X = thrust_max * clip(a0, 0, 1)`` (no reverse; a0 ≤ 0 means
    zero thrust, following the action saturation rather than the predecessor's affine (a0+1)/2
    remap, so that "no action" = zero vector = zero force) and yaw moment
    ``N = moment_max * clip(a1, -1, 1)``; **a1 > 0 turns to starboard** (positive r).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from colav.dynamics.integrators import INTEGRATORS
from colav.geometry import velocity_over_ground, wrap_angle


@dataclass(frozen=True)
class VesselConfig:
    """Own-ship model and actuator configuration."""

    model: str = "reduced"
    """Parameter set: ``"reduced"`` (thesis agents, gym-auv) or ``"full"`` (Skjetne et al. 2004)
    [-]. Source: the thesis agents' model, gym-auv ``gym_auv/objects/vessel.py``."""
    length_scale: float = 10.0
    """Metres per model-scale metre; time is not scaled [m/m]. Source: thesis Table 3.3.2
    (U_max 10 m/s) with the model's 1 m/s top speed (gym-auv works in units of 10 m: its
    reporting multiplies plot ticks by 10, ``gym_auv/reporting.py``)."""
    thrust_max: float = 2.0
    """Maximum surge thrust at model scale [N]. Source: gym-auv ``thrust_max_auv``
    (``gym_auv/__init__.py``),
    gives u_ss = 1 m/s model = 10 m/s full scale with the reduced model."""
    moment_max: float = 0.15
    """Maximum yaw moment at model scale [N m]. Source: gym-auv ``moment_max_auv``
    (``gym_auv/__init__.py``)."""
    hull_length: float = 12.55
    """Own-ship hull length overall, used for collision geometry and L_pp [m]. Source:
    CyberShip II length 1.255 m (Skjetne et al. 2004) x length_scale."""
    hull_beam: float = 2.9
    """Own-ship hull beam [m]. Source: CyberShip II beam 0.29 m (Skjetne et al. 2004) x
    length_scale."""
    integrator: str = "rk4"
    """Fixed-step integrator name: ``"rk4"`` or ``"euler"`` [-]. Source: colav choice (RK4:
    fourth order at the same step as gym-auv's integrator)."""
    sim_dt: float = 1.0
    """Integrator step [s]. Source: colav choice. The reduced model's fastest eigenvalue is
    |lambda| = 0.31 1/s at full speed, so RK4 at 1 s has |lambda h| = 0.31; over a 120 s
    manoeuvre the position differs from a 1/64 s reference by 2.5 mm (full model: 1.8 mm),
    see docs/dynamics.md."""

    def __post_init__(self) -> None:
        if self.model not in _PARAMS:
            raise ValueError(f"unknown vessel model {self.model!r}; valid: {sorted(_PARAMS)}")
        if self.integrator not in INTEGRATORS:
            raise ValueError(
                f"unknown integrator {self.integrator!r}; valid: {sorted(INTEGRATORS)}"
            )
        for name in ("length_scale", "thrust_max", "moment_max", "hull_length", "hull_beam",
                     "sim_dt"):
            val = getattr(self, name)
            if not (isinstance(val, int | float) and math.isfinite(val) and val > 0):
                raise ValueError(f"VesselConfig.{name} must be a positive finite number, "
                                 f"got {val!r}")


class VesselState(NamedTuple):
    """Own-ship state in SI units (world frame x north, y east; body frame x fwd, y stbd)."""

    x: float
    """North position [m]."""
    y: float
    """East position [m]."""
    psi: float
    """Heading, clockwise from north, wrapped to [-pi, pi) [rad]."""
    u: float
    """Surge speed [m/s]."""
    v: float
    """Sway speed, positive to starboard [m/s]."""
    r: float
    """Yaw rate, positive clockwise (to starboard) [rad/s]."""

    @property
    def speed(self) -> float:
        """Speed over ground sqrt(u^2 + v^2) [m/s]."""
        return math.hypot(self.u, self.v)

    @property
    def course(self) -> float:
        """Course over ground chi = psi + atan2(v, u) [rad] (thesis Eq. 2.1.7)."""
        return self.psi + math.atan2(self.v, self.u)

    @property
    def velocity(self) -> tuple[float, float]:
        """World-frame velocity (north, east) [m/s]."""
        return velocity_over_ground(self.psi, self.u, self.v)


@dataclass(frozen=True)
class _Coefficients:
    """Hydrodynamic coefficients at model scale (SI at 1:70, SNAME notation)."""

    m: float = 23.8
    x_g: float = 0.046
    I_z: float = 1.760
    X_udot: float = -2.0
    Y_vdot: float = -10.0
    Y_rdot: float = 0.0
    N_vdot: float = 0.0
    N_rdot: float = -1.0
    X_u: float = 0.0
    X_uu: float = 0.0     # X_|u|u
    X_uuu: float = 0.0
    Y_v: float = 0.0
    Y_vv: float = 0.0     # Y_|v|v
    Y_rv: float = 0.0     # Y_|r|v
    Y_r: float = 0.0
    Y_vr: float = 0.0     # Y_|v|r
    Y_rr: float = 0.0     # Y_|r|r
    N_v: float = 0.0
    N_vv: float = 0.0     # N_|v|v
    N_rv: float = 0.0     # N_|r|v
    N_r: float = 0.0
    N_vr: float = 0.0     # N_|v|r
    N_rr: float = 0.0     # N_|r|r
    full_coriolis: bool = False


_PARAMS: dict[str, _Coefficients] = {
    # gym-auv (gym_auv/objects/vessel.py, gym_auv/utils/constants.py): linear damping, partial
    # Coriolis.
    "reduced": _Coefficients(X_u=-2.0, Y_v=-7.0, Y_r=-0.1, N_v=-0.1, N_r=-0.5),
    # Skjetne et al. (2004), Table of identified CyberShip II parameters.
    "full": _Coefficients(
        X_u=-0.72253, X_uu=-1.32742, X_uuu=-5.86643,
        Y_v=-0.88965, Y_vv=-36.47287, Y_rv=-0.805, Y_r=-7.250, Y_vr=-0.845, Y_rr=-3.450,
        N_v=0.03130, N_vv=3.95645, N_rv=0.130, N_r=-1.900, N_vr=0.080, N_rr=-0.750,
        full_coriolis=True,
    ),
}


class VesselModel:
    """CyberShip II own-ship model: action -> tau -> integrated state.

    ``step(state, action, dt)`` is pure: it returns a new :class:`VesselState` and never mutates
    its inputs. ``derivative(state, tau)`` gives d(state)/dt in SI units.
    """

    def __init__(self, config: VesselConfig | None = None):
        self.config = config or VesselConfig()
        c = _PARAMS[self.config.model]
        self.coefficients = c
        m11 = c.m - c.X_udot
        m22 = c.m - c.Y_vdot
        m23 = c.m * c.x_g - c.Y_rdot
        m32 = c.m * c.x_g - c.N_vdot
        m33 = c.I_z - c.N_rdot
        det = m22 * m33 - m23 * m32
        # Inverse of M = [[m11, 0, 0], [0, m22, m23], [0, m32, m33]].
        self._mi11 = 1.0 / m11
        self._mi22, self._mi23 = m33 / det, -m23 / det
        self._mi32, self._mi33 = -m32 / det, m22 / det
        self.mass_matrix = ((m11, 0.0, 0.0), (0.0, m22, m23), (0.0, m32, m33))
        self._integrate = INTEGRATORS[self.config.integrator]
        nonlinear = (c.X_uu, c.X_uuu, c.Y_vv, c.Y_rv, c.Y_vr, c.Y_rr, c.N_vv, c.N_rv, c.N_vr,
                     c.N_rr)
        # With every nonlinear damping coefficient 0 the damping terms are constants (x - 0*y
        # is x for finite y), so they are computed once instead of on every evaluation.
        self._linear_damping = ((-c.X_u, -c.Y_v, -c.Y_r, -c.N_v, -c.N_r)
                                if not any(nonlinear) else None)
        self._kernel_params = self._vessel_params()

    def _vessel_params(self) -> np.ndarray:
        """The parameter vector of :func:`colav.kernels.vessel_step` (the constants of
        :meth:`body_acceleration` as Python computes them, so the products are the same)."""
        from colav import kernels as K

        c, cfg = self.coefficients, self.config
        p = np.zeros(K.N_VESSEL_PARAMS)
        p[K.V_SCALE], p[K.V_THRUST_MAX], p[K.V_MOMENT_MAX] = (cfg.length_scale, cfg.thrust_max,
                                                              cfg.moment_max)
        p[K.V_MI11], p[K.V_MI22], p[K.V_MI23] = self._mi11, self._mi22, self._mi23
        p[K.V_MI32], p[K.V_MI33] = self._mi32, self._mi33
        p[K.V_LINEAR] = 1.0 if self._linear_damping else 0.0
        p[K.V_FULL_CORIOLIS] = 1.0 if c.full_coriolis else 0.0
        if self._linear_damping:
            p[[K.V_D11, K.V_D22, K.V_D23, K.V_D32, K.V_D33]] = self._linear_damping
        p[K.V_NEG_X_U], p[K.V_X_UU], p[K.V_X_UUU] = -c.X_u, c.X_uu, c.X_uuu
        p[K.V_NEG_Y_V], p[K.V_Y_VV], p[K.V_Y_RV] = -c.Y_v, c.Y_vv, c.Y_rv
        p[K.V_NEG_Y_R], p[K.V_Y_VR], p[K.V_Y_RR] = -c.Y_r, c.Y_vr, c.Y_rr
        p[K.V_NEG_N_V], p[K.V_N_VV], p[K.V_N_RV] = -c.N_v, c.N_vv, c.N_rv
        p[K.V_NEG_N_R], p[K.V_N_VR], p[K.V_N_RR] = -c.N_r, c.N_vr, c.N_rr
        p[K.V_M], p[K.V_X_G], p[K.V_M_XG], p[K.V_NEG_M] = c.m, c.x_g, c.m * c.x_g, -c.m
        p[K.V_X_UDOT], p[K.V_NEG_X_UDOT], p[K.V_Y_VDOT] = c.X_udot, -c.X_udot, c.Y_vdot
        p[K.V_HALF_NR_YR] = 0.5 * (c.N_vdot + c.Y_rdot)
        return p

    # -- actuators -------------------------------------------------------------------------
    def tau_from_action(self, a0: float, a1: float) -> tuple[float, float]:
        """Saturated (surge thrust [N], yaw moment [N m]) at model scale from a ∈ [-1, 1]^2."""
        cfg = self.config
        thrust = cfg.thrust_max * min(max(a0, 0.0), 1.0)
        moment = cfg.moment_max * min(max(a1, -1.0), 1.0)
        return thrust, moment

    # -- kinetics -----------------------------------------------------------------------------
    def body_acceleration(self, u: float, v: float, r: float, thrust: float, moment: float):
        """nu_dot at model scale for model-scale velocities (m/s, m/s, rad/s)."""
        c = self.coefficients
        # Damping D(nu) nu (Skjetne et al. 2004 structure; reduced model has only linear terms).
        if self._linear_damping:  # the nonlinear terms are exact zeros: the same values
            d11, d22, d23, d32, d33 = self._linear_damping
        else:
            au, av, ar = abs(u), abs(v), abs(r)
            d11 = -c.X_u - c.X_uu * au - c.X_uuu * u * u
            d22 = -c.Y_v - c.Y_vv * av - c.Y_rv * ar
            d23 = -c.Y_r - c.Y_vr * av - c.Y_rr * ar
            d32 = -c.N_v - c.N_vv * av - c.N_rv * ar
            d33 = -c.N_r - c.N_vr * av - c.N_rr * ar
        fx = thrust - d11 * u
        fy = -(d22 * v + d23 * r)
        fn = moment - (d32 * v + d33 * r)
        if c.full_coriolis:
            # C_RB(nu) nu + C_A(nu) nu, Fossen (2021) Eq. 6.43-6.44 (3 DOF, x_g on the x axis).
            m, xg = c.m, c.x_g
            a_v = c.Y_vdot * v + 0.5 * (c.N_vdot + c.Y_rdot) * r
            fx -= (-m * (xg * r + v) * r) + a_v * r
            fy -= (m * u * r) + (-c.X_udot * u * r)
            fn -= (m * (xg * r + v) * u - m * u * v) + (-a_v * u + c.X_udot * u * v)
        else:
            # Reduced model: only the m u r (sway) and m x_g u r (yaw) Coriolis terms.
            fy -= c.m * u * r
            fn -= c.m * c.x_g * u * r
        return (
            self._mi11 * fx,
            self._mi22 * fy + self._mi23 * fn,
            self._mi32 * fy + self._mi33 * fn,
        )

    def derivative(self, state, thrust: float, moment: float) -> tuple[float, ...]:
        """d/dt of (x, y, psi, u, v, r) in SI units for model-scale (thrust, moment)."""
        _, _, psi, u, v, r = state
        scale = self.config.length_scale
        du, dv, dr = self.body_acceleration(u / scale, v / scale, r, thrust, moment)
        cs, sn = np.cos(psi), np.sin(psi)  # numpy on scalars too: one arithmetic for both paths
        return (u * cs - v * sn, u * sn + v * cs, r, du * scale, dv * scale, dr)

    def step(self, state: VesselState, action, dt: float) -> VesselState:
        """Advance ``state`` by ``dt`` seconds holding the saturated ``action`` constant.

        ``dt`` is split into ``ceil(dt / sim_dt)`` equal integrator steps.
        """
        if not (dt > 0.0 and math.isfinite(dt)):
            raise ValueError(f"dt must be positive and finite, got {dt!r}")
        y = self.step_arrays(tuple(state), float(action[0]), float(action[1]), dt)
        return VesselState(*(float(v) for v in y))

    def step_arrays(self, state: tuple, a0, a1, dt: float) -> tuple:
        """:meth:`step` on a tuple ``(x, y, psi, u, v, r)`` of floats or of equal-shape arrays
        (many vessels at once) with actions ``a0``, ``a1`` of the same shape: the same
        arithmetic elementwise, so a vessel's result does not depend on the others."""
        cfg = self.config
        thrust = cfg.thrust_max * np.minimum(np.maximum(a0, 0.0), 1.0)
        moment = cfg.moment_max * np.minimum(np.maximum(a1, -1.0), 1.0)
        n_sub = max(1, math.ceil(dt / cfg.sim_dt - 1e-9))
        h = dt / n_sub
        y = state

        def f(s):
            return self.derivative(s, thrust, moment)

        for _ in range(n_sub):
            y = self._integrate(f, y, h)
        return (y[0], y[1], wrap_angle(y[2]), y[3], y[4], y[5])

    def step_matrix(self, X: np.ndarray, a0: np.ndarray, a1: np.ndarray, dt: float,
                    compiled: bool | None = None) -> np.ndarray:
        """:meth:`step_arrays` on a ``(6, n)`` state matrix (one column per vessel), returning
        the new ``(6, n)`` matrix: the compiled loop :func:`colav.kernels.vessel_step` where
        :data:`colav.kernels.DYNAMICS_ENABLED` (the same bits: every operation in numpy's
        order, libm's ``sin``/``cos``), else :meth:`step_arrays`. ``compiled`` False forces
        the numpy step (the reference of the tests)."""
        from colav import kernels

        if compiled is None:
            compiled = kernels.DYNAMICS_ENABLED
        if not compiled:
            return np.array(self.step_arrays(tuple(X), a0, a1, dt))
        cfg = self.config
        n_sub = max(1, math.ceil(dt / cfg.sim_dt - 1e-9))
        return kernels.vessel_step(self._kernel_params, X, a0, a1, n_sub, dt / n_sub,
                                   cfg.integrator == "rk4")

    # -- analytic helpers (used by tests and docs) ----------------------------------------------
    @property
    def surge_time_constant(self) -> float:
        """(m - X_udot) / (-X_u) [s] (linear surge damping; exact for the reduced model)."""
        c = self.coefficients
        return (c.m - c.X_udot) / (-c.X_u)

    def surge_step_response(self, t: float, thrust: float, u0: float = 0.0) -> float:
        """Closed-form surge speed [m/s] for constant thrust (reduced model, first order)."""
        c = self.coefficients
        if c.X_uu or c.X_uuu:
            raise NotImplementedError("closed form exists only for linear surge damping")
        u_inf = thrust / (-c.X_u) * self.config.length_scale
        return u_inf + (u0 - u_inf) * math.exp(-t / self.surge_time_constant)

    def thrust_for_speed(self, speed: float) -> float:
        """Surge command ``a0`` in [0, 1] that holds the steady straight speed ``speed`` [m/s]
        (``d11(u) u = X_max a0`` at model scale; 1 at or above :attr:`top_speed`)."""
        c = self.coefficients
        u = max(float(speed), 0.0) / self.config.length_scale
        return min((-c.X_u - c.X_uu * u - c.X_uuu * u * u) * u / self.config.thrust_max, 1.0)

    @property
    def top_speed(self) -> float:
        """Steady surge speed at full thrust in straight motion [m/s] (root of d11(u) u = X_max)."""
        c = self.coefficients
        lo, hi = 0.0, 10.0
        for _ in range(200):
            mid = 0.5 * (lo + hi)
            if (-c.X_u - c.X_uu * mid - c.X_uuu * mid * mid) * mid < self.config.thrust_max:
                lo = mid
            else:
                hi = mid
        return 0.5 * (lo + hi) * self.config.length_scale

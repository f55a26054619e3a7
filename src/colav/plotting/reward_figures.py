"""The thesis reward figures, recomputed from :mod:`colav.rewards` (for side-by-side comparison).

``write_all(out_dir)`` writes one PNG per figure and returns their paths:

==================  =========================================================================
file                thesis figure
==================  =========================================================================
fig_3_4_1b.png      Fig. 3.4.1b  path reward level curves at full speed (Eq. 3.4.3)
fig_3_4_2.png       Fig. 3.4.2   raw static distance penalty (Eq. 3.4.4)
fig_3_4_3.png       Fig. 3.4.3   sensor-angle weights, static and dynamic (Eq. 3.4.4/3.4.7)
fig_3_4_4.png       Fig. 3.4.4   static penalty landscape over distance and angle (Eq. 3.4.4)
fig_3_4_6.png       Fig. 3.4.6   raw dynamic penalty per sector, v_y = 0 and 5 m/s (Eq. 3.4.7)
fig_3_4_7.png       Fig. 3.4.7   prioritisation factor lambda_i (Eq. 3.4.10)
fig_3_5_1.png       Fig. 3.5.1   DCPA membership (Eq. 3.5.4)
fig_3_5_3.png       Fig. 3.5.3   signed TCPA membership, v_R = 1 m/s (Eq. 3.5.5/3.5.7)
fig_3_5_4.png       Fig. 3.5.4   distance membership (Eq. 3.5.10, corrected)
fig_3_5_5.png       Fig. 3.5.5   bearing membership (Eq. 3.5.11, corrected)
==================  =========================================================================

matplotlib is imported inside the functions (Agg canvas, no pyplot state), so importing this
module does not need it. Rewards are drawn as rewards (negative), memberships in [0, 1].
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from colav.rewards.base import RewardConfig, path_reward
from colav.rewards.qualitative import (
    PORT,
    STARBOARD,
    STERN,
    QualitativeConfig,
    dynamic_raw_penalty,
    dynamic_weight,
    prioritisation,
    static_raw_penalty,
    static_weight,
)
from colav.rewards.risk import RiskConfig, range_bounds, u_bearing, u_dcpa, u_range, u_tcpa
from colav.sensing.rangefinder import SENSOR_RANGE

DEFAULT_L_PP = 12.55
"""Own hull length used for Fig. 3.5.4 [m] (VesselConfig.hull_length)."""


def _figure(width: float = 6.4, height: float = 4.2):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), dpi=110)
    FigureCanvasAgg(fig)
    return fig


def fig_3_4_1b(cfg: RewardConfig | None = None):
    """Path reward r_path(eps, psi~) at u = U_max (Eq. 3.4.3), level curves."""
    cfg = cfg or RewardConfig()
    eps = np.linspace(-1000.0, 1000.0, 401)
    psi = np.linspace(-180.0, 180.0, 361)
    E, P = np.meshgrid(eps, psi)
    g = cfg.gamma_r
    R = (np.cos(np.radians(P)) + g) * (np.exp(-cfg.gamma_e * np.abs(E)) + g) - g * g
    assert math.isclose(R[180, 200], path_reward(cfg.u_max, 0.0, 0.0, cfg))
    fig = _figure(6.4, 4.6)
    ax = fig.add_subplot()
    cs = ax.contourf(E, P, R, levels=np.linspace(-1.0, 3.0, 17), cmap="viridis")
    ln = ax.contour(E, P, R, levels=[-0.5, 0.0, 0.5, 1.0, 1.5, 2.0, 2.5], colors="k",
                    linewidths=0.6)
    ax.clabel(ln, fmt="%.1f", fontsize=7)
    fig.colorbar(cs, ax=ax, label="path reward $r_{path}$ [-]")
    ax.set_xlabel(r"cross-track error $\epsilon$ [m]")
    ax.set_ylabel(r"heading error $\tilde\psi$ [deg]")
    ax.set_yticks(np.arange(-180, 181, 45))
    ax.set_title("Fig. 3.4.1b: path reward at full speed (Eq. 3.4.3)\n"
                 rf"$u = U_{{max}}$, $\gamma_r$ = {cfg.gamma_r:g}, "
                 rf"$\gamma_\epsilon$ = {cfg.gamma_e:g}/m (0.05 per 10 m unit)", fontsize=9)
    return fig


def fig_3_4_2(q: QualitativeConfig | None = None):
    """Raw static distance penalty as a reward, -alpha_x exp(-gamma_x x) (Eq. 3.4.4)."""
    q = q or QualitativeConfig()
    x = np.linspace(0.0, 1000.0, 501)
    fig = _figure()
    ax = fig.add_subplot()
    ax.plot(x, -static_raw_penalty(x, q), color="tab:blue",
            label=rf"$-\alpha_x e^{{-\gamma_x x}}$, $\alpha_x$ = {q.alpha_x:g}, "
                  rf"$\gamma_x$ = {q.gamma_x_stat:g}/m")
    for d in (250.0, 500.0):
        ax.axvline(d, color="grey", ls=":", lw=0.8)
        ax.annotate(f"{-float(static_raw_penalty(d, q)):.2f} at {d:.0f} m",
                    (d, -float(static_raw_penalty(d, q))), xytext=(8, -14),
                    textcoords="offset points", fontsize=8)
    ax.set_xlabel("measured distance $x$ [m]")
    ax.set_ylabel("raw static penalty (as reward) [-]")
    ax.set_title("Fig. 3.4.2: raw distance penalty for static obstacles (Eq. 3.4.4)",
                 fontsize=9)
    ax.legend(loc="lower right", fontsize=8)
    ax.grid(alpha=0.3)
    return fig


def fig_3_4_3(q: QualitativeConfig | None = None):
    """Sensor-angle weights 1/(1 + 10|theta|) (static) and 1/(1 + exp(|theta|)) (dynamic)."""
    q = q or QualitativeConfig()
    deg = np.linspace(-180.0, 180.0, 721)
    th = np.radians(deg)
    fig = _figure()
    ax = fig.add_subplot()
    ax.plot(deg, static_weight(th, q), color="tab:blue",
            label=rf"static: $1/(1 + {q.gamma_theta_stat:g}|\theta|)$")
    ax.plot(deg, dynamic_weight(th, q), color="tab:orange",
            label=rf"dynamic: $1/(1 + \exp({q.gamma_theta_dyn:g}|\theta|))$")
    ax.set_xlabel(r"sensor angle $\theta$ [deg] (positive = starboard)")
    ax.set_ylabel("weight [-]")
    ax.set_xticks(np.arange(-180, 181, 45))
    ax.set_title("Fig. 3.4.3: sensor angle weighting, static and dynamic obstacles "
                 "(Eq. 3.4.4/3.4.7)", fontsize=9)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return fig


def fig_3_4_4(q: QualitativeConfig | None = None):
    """Static penalty landscape -w(theta) alpha_x exp(-gamma_x x) (Eq. 3.4.4)."""
    q = q or QualitativeConfig()
    x = np.linspace(0.0, 500.0, 101)
    deg = np.linspace(-180.0, 180.0, 145)
    X, D = np.meshgrid(x, deg)
    Z = -static_weight(np.radians(D), q) * static_raw_penalty(X, q)
    fig = _figure(6.8, 5.0)
    ax = fig.add_subplot(projection="3d")
    ax.plot_surface(X, D, Z, cmap="viridis", linewidth=0, antialiased=True,
                    rcount=60, ccount=60)
    ax.set_xlabel("distance $x$ [m]", fontsize=8)
    ax.set_ylabel(r"angle $\theta$ [deg]", fontsize=8)
    ax.set_zlabel("static reward $r_{obst,stat}$ [-]", fontsize=8)
    ax.set_yticks(np.arange(-180, 181, 90))
    ax.view_init(elev=28, azim=-125)
    ax.set_title("Fig. 3.4.4: static obstacle closeness penalty (Eq. 3.4.4)\n"
                 rf"$\gamma_\theta$ = {q.gamma_theta_stat:g}/rad, $\gamma_x$ = "
                 rf"{q.gamma_x_stat:g}/m, $\alpha_x$ = {q.alpha_x:g}; minimum "
                 rf"{Z.min():.0f} at $x$ = 0, $\theta$ = 0", fontsize=9)
    return fig


def fig_3_4_6(q: QualitativeConfig | None = None):
    """Raw dynamic penalty (as reward) per bearing sector for v_y = 0 and 5 m/s (Eq. 3.4.7)."""
    q = q or QualitativeConfig()
    x = np.linspace(0.0, 1000.0, 501)
    lim = math.radians(q.stern_bearing)
    sectors = [(STARBOARD, "starboard", math.radians(45.0), "tab:red"),
               (PORT, "port", -math.radians(45.0), "tab:blue"),
               (STERN, "stern", 0.5 * (math.pi + lim), "tab:green")]
    fig = _figure()
    ax = fig.add_subplot()
    for _, name, theta, color in sectors:
        for vy, ls in ((0.0, "-"), (5.0, "--")):
            ax.plot(x, -dynamic_raw_penalty(x, theta, vy, q), color=color, ls=ls,
                    label=f"{name}, $v_y$ = {vy:g} m/s")
    ax.set_xlabel("measured distance $x$ [m]")
    ax.set_ylabel("raw dynamic penalty (as reward) [-]")
    ax.set_title("Fig. 3.4.6: raw distance penalty for dynamic obstacles (Eq. 3.4.7)\n"
                 rf"$\alpha_x$ = {q.alpha_x:g}; $v_y$ enters as $v_y$/"
                 rf"({q.velocity_unit:g} m/s) (Table 3.4.1 unit correction)", fontsize=9)
    ax.legend(fontsize=8, loc="lower right", ncol=2)
    ax.grid(alpha=0.3)
    return fig


def fig_3_4_7(q: QualitativeConfig | None = None):
    """Prioritisation factor lambda_i(x) for v_y >= 0 and v_y < 0 (Eq. 3.4.10-3.4.12)."""
    q = q or QualitativeConfig()
    x = np.linspace(0.0, 2000.0, 801)
    fig = _figure()
    ax = fig.add_subplot()
    x_pos = q.alpha_lambda_pos / q.gamma_lambda_pos
    x_neg = q.alpha_lambda_neg / q.gamma_lambda_neg
    ax.plot(x, prioritisation(x, 1.0, q), color="tab:red",
            label=rf"$v_y \geq 0$ (approaching): $\alpha_\lambda$ = {q.alpha_lambda_pos:g}, "
                  rf"$\gamma_\lambda$ = {q.gamma_lambda_pos:g}/m")
    ax.plot(x, prioritisation(x, -1.0, q), color="tab:blue",
            label=rf"$v_y < 0$ (receding): $\alpha_\lambda$ = {q.alpha_lambda_neg:g}, "
                  rf"$\gamma_\lambda$ = {q.gamma_lambda_neg:g}/m")
    ax.axhline(0.5, color="grey", ls=":", lw=0.8)
    for xv, c in ((x_pos, "tab:red"), (x_neg, "tab:blue")):
        ax.plot([xv], [0.5], "o", color=c)
        ax.annotate(f"{xv:.0f} m", (xv, 0.5), xytext=(6, -14), textcoords="offset points",
                    fontsize=8, color=c)
    ax.axvline(SENSOR_RANGE, color="k", ls="--", lw=0.6)
    ax.text(SENSOR_RANGE + 20.0, 0.3, f"sensor range\n{SENSOR_RANGE:.0f} m", fontsize=7)
    ax.set_xlabel("measured distance $x$ [m]")
    ax.set_ylabel(r"prioritisation factor $\lambda_i$ [-]")
    ax.set_ylim(0.0, 1.02)
    ax.set_title(r"Fig. 3.4.7: prioritisation factor $\lambda_i$ (Eq. 3.4.10-3.4.12)",
                 fontsize=9)
    ax.legend(fontsize=8, loc="lower right")
    ax.grid(alpha=0.3)
    return fig


def fig_3_5_1(r: RiskConfig | None = None):
    """u_DCPA (Eq. 3.5.4)."""
    r = r or RiskConfig()
    d = np.linspace(0.0, 1800.0, 901)
    fig = _figure()
    ax = fig.add_subplot()
    ax.plot(d, u_dcpa(d, r), color="tab:blue", label=r"$u_{DCPA}$")
    for v, name in ((r.d_l, "$d_L$"), (r.d_u, "$d_U$")):
        ax.axvline(v, color="grey", ls=":", lw=0.8)
        ax.text(v + 10, 0.9, f"{name} = {v:g} m", fontsize=8)
    ax.set_xlabel("|DCPA| [m]")
    ax.set_ylabel("membership $u_{DCPA}$ [-]")
    ax.set_ylim(-0.02, 1.05)
    ax.set_title(rf"Fig. 3.5.1: DCPA membership (Eq. 3.5.4), $d_L$ = {r.d_l:g} m, "
                 rf"$d_U$ = {r.d_u:g} m", fontsize=9)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return fig


def fig_3_5_3(r: RiskConfig | None = None):
    """Signed u_TCPA for v_R = 1 m/s (Eq. 3.5.5/3.5.7 as corrected), for several DCPA."""
    r = r or RiskConfig()
    t = np.linspace(-600.0, 1800.0, 1201)
    fig = _figure()
    ax = fig.add_subplot()
    for dc, c, lw in ((0.0, "tab:blue", 2.0), (200.0, "tab:orange", 1.0),
                      (320.0, "tab:green", 1.0), (800.0, "tab:red", 1.0)):
        ax.plot(t, u_tcpa(t, dc, 1.0, r), color=c, lw=lw, label=f"DCPA = {dc:g} m")
    ax.axvline(0.0, color="k", lw=0.6)
    ax.axvline(-r.d_l, color="grey", ls=":", lw=0.8)
    ax.text(-r.d_l + 8, 0.5, r"$-t_{NL}$", fontsize=8)
    for v, name in ((r.d_l, "$t_L$"), (r.d_u, "$t_U$")):
        ax.axvline(v, color="grey", ls=":", lw=0.8)
        ax.text(v + 8, 0.92, f"{name} (DCPA = 0)", fontsize=7)
    ax.set_xlabel("TCPA [s]")
    ax.set_ylabel("membership $u_{TCPA}$ [-]")
    ax.set_ylim(-0.02, 1.05)
    ax.set_title(rf"Fig. 3.5.3: TCPA membership (Eq. 3.5.7), $d_L$ = {r.d_l:g} m, "
                 rf"$d_U$ = {r.d_u:g} m, $v_R$ = 1 m/s", fontsize=9)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return fig


def fig_3_5_4(r: RiskConfig | None = None, l_pp: float = DEFAULT_L_PP):
    """u_R (Eq. 3.5.10 with the corrected numerator R_U - R)."""
    r = r or RiskConfig()
    r_l, r_u = range_bounds(l_pp, r)
    R = np.linspace(0.0, 1.5 * r_u, 601)
    fig = _figure()
    ax = fig.add_subplot()
    ax.plot(R, u_range(R, l_pp, r), color="tab:blue", label="$u_R$ (numerator $R_U - R$)")
    for v, name, k in ((r_l, "$R_L$", r.beta_rl), (r_u, "$R_U$", r.beta_ru)):
        ax.axvline(v, color="grey", ls=":", lw=0.8)
        ax.text(v + 2, 0.9, f"{name} = {k:g} $L_{{pp}}$ = {v:.1f} m", fontsize=8)
    ax.set_xlabel("distance to the target ship $R$ [m]")
    ax.set_ylabel("membership $u_R$ [-]")
    ax.set_ylim(-0.02, 1.05)
    ax.set_title(rf"Fig. 3.5.4: distance membership (Eq. 3.5.10), $\theta_T$ = 0°, "
                 rf"$L_{{pp}}$ = {l_pp:g} m", fontsize=9)
    ax.legend(fontsize=8, loc="upper right", bbox_to_anchor=(1.0, 0.8))
    ax.grid(alpha=0.3)
    return fig


def fig_3_5_5(r: RiskConfig | None = None):
    """u_theta_T (Eq. 3.5.11, ratio clipped before squaring), line and polar view."""
    r = r or RiskConfig()
    deg = np.linspace(-180.0, 180.0, 721)
    u = u_bearing(np.radians(deg), r)
    fig = _figure(8.4, 4.0)
    ax = fig.add_subplot(1, 2, 1)
    printed = np.where(deg >= 0, np.clip(((r.theta_pu - deg) / (r.theta_pu - r.theta_pl)) ** 2,
                                         0, 1),
                       np.clip(((r.theta_nu - np.abs(deg)) / (r.theta_nu - r.theta_nl)) ** 2,
                               0, 1))
    ax.plot(deg, printed, color="tab:red", ls="--", lw=2.5, alpha=0.5,
            label="as printed\n(square, then clip)")
    ax.plot(deg, u, color="tab:blue", label=r"$u_{\theta_T}$ (clip, then square)")
    ax.set_xlabel(r"bearing $\theta_T$ [deg] (positive = starboard)")
    ax.set_ylabel(r"membership $u_{\theta_T}$ [-]")
    ax.set_xticks(np.arange(-180, 181, 90))
    ax.set_ylim(-0.02, 1.25)
    ax.legend(fontsize=7, loc="upper right")
    ax.grid(alpha=0.3)
    pax = fig.add_subplot(1, 2, 2, projection="polar")
    pax.set_theta_zero_location("N")
    pax.set_theta_direction(-1)  # clockwise: starboard to the right
    pax.plot(np.radians(deg), u, color="tab:blue")
    pax.set_rmax(1.0)
    pax.set_thetagrids(np.arange(0, 360, 45),
                       ["0", "45", "90", "135", "±180", "−135", "−90", "−45"])
    pax.set_title("polar view (bow up, starboard right)", fontsize=8)
    fig.suptitle(rf"Fig. 3.5.5: bearing membership (Eq. 3.5.11), $\theta_{{PU}}$ = "
                 rf"{r.theta_pu:g}°, $\theta_{{PL}}$ = {r.theta_pl:g}°, $\theta_{{NU}}$ = "
                 rf"{r.theta_nu:g}°, $\theta_{{NL}}$ = {r.theta_nl:g}°", fontsize=9)
    return fig


FIGURES = {
    "fig_3_4_1b": fig_3_4_1b,
    "fig_3_4_2": fig_3_4_2,
    "fig_3_4_3": fig_3_4_3,
    "fig_3_4_4": fig_3_4_4,
    "fig_3_4_6": fig_3_4_6,
    "fig_3_4_7": fig_3_4_7,
    "fig_3_5_1": fig_3_5_1,
    "fig_3_5_3": fig_3_5_3,
    "fig_3_5_4": fig_3_5_4,
    "fig_3_5_5": fig_3_5_5,
}
"""File stem -> function returning the matplotlib Figure."""


def write_all(out_dir) -> list[Path]:
    """Write every reward figure as ``<out_dir>/<name>.png``; returns the paths written."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for name, make in FIGURES.items():
        fig = make()
        fig.tight_layout()
        p = out / f"{name}.png"
        fig.savefig(p)
        paths.append(p)
    return paths

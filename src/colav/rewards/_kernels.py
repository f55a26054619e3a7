r"""Compiled per-member loops of :meth:`colav.rewards.base.RewardDesign.terms_batch`.

The numpy path of ``terms_batch`` makes about 40 (qualitative) to 110 (risk) small array calls
per step, ~1 µs each whatever the batch size, so one env member (the single env) paid more than
the scalar code the batching replaced. :func:`terms_rows` does the same arithmetic as plain
loops compiled by numba (:func:`colav.kernels._jit`: ``cache=True``, no fastmath), one call per
step for every member:

* per member, over its rays in ray order: the static term (Eq. 3.4.5), the prioritisation
  factors λ_i of the target-ship rays and their minimum (Eq. 3.4.10-3.4.12,
  ``RewardConfig.lam`` if none) and the dynamic term (Eq. 3.4.9);
* for the risk design, per member over its detected ships in ship order: the CRI
  (Eq. 3.5.4-3.5.13, :class:`colav.rewards.risk._PairCRI`) and r_dyn = -β_CRI Σ CRI, with
  every :class:`~colav.rewards.risk.RiskConfig` option;
* the path term (Eq. 3.4.3) and the combination of Eq. 3.4.1 (collision override included).

The numpy code stays the reference and the default (:data:`ENABLED`: the compiled path is
opt-in, ``COLAV_NUMBA_REWARDS=1``; the multi-ship core switches it on per design,
:data:`MULTI_DEFAULT`). Every expression here mirrors the numpy one operation for operation, in
the same order, and every sum is the sequential sum that ``np.bincount`` computes (from 0.0,
one term after the other), so both give the same bits wherever numpy's ``exp``, ``cos``,
``sin``, ``arctan2``, ``hypot`` and ``sqrt`` return libm's results
(tests/test_rewards_kernels.py checks it).

One kernel serves every design (``kind``) with one signature (the wrapper below normalises
dtypes and layouts; no numba allocation routines are used), so the first env step after an
install compiles it and its two helpers once: about 1.3 s of CPU time.
"""

from __future__ import annotations

import math
import os

import numpy as np

from colav.kernels import ENABLED as AVAILABLE
from colav.kernels import NUMPY_USES_LIBM, _jit

ENABLED = AVAILABLE and os.environ.get("COLAV_NUMBA_REWARDS", "0") == "1"
"""Whether ``terms_batch`` runs the compiled loop: **opt-in** (``COLAV_NUMBA_REWARDS=1``, numba
present). Measured (docs/performance.md): it saves ~45 µs of a ~400-500 µs single-env step (not
visible in this machine's noise) and ~25 µs of an ~8 ms N = 256 step, and costs ~2 s of compile
time at the first step after an install, which the 10 s start-up limit cannot spare. The numpy
path (:meth:`~colav.rewards.base.RewardDesign.terms_batch_numpy`) is the default; the tests run
both and check they give the same bits."""


def _numpy_exp_is_libm() -> bool:
    """numpy's float64 ``exp`` loop gives libm's results on a fixed sample (the one function
    of these loops that :data:`colav.kernels.NUMPY_USES_LIBM` does not check; numpy has its
    own SIMD ``exp`` on AVX-512 CPUs)."""
    v = np.random.default_rng(20240602).uniform(-40.0, 40.0, 512)
    return np.exp(v).tolist() == [math.exp(t) for t in v.tolist()]


EXACT = AVAILABLE and NUMPY_USES_LIBM and _numpy_exp_is_libm()
"""Whether the compiled loops give the numpy path's bits here (numba present, numpy's
``exp``, ``cos``, ``sin``, ``arctan2`` and ``hypot`` are libm's): where the multi-ship core
(:class:`colav.multi.core.MultiShipCore`) runs them by default. ``COLAV_NUMBA_REWARDS=0``
keeps it on numpy too."""

MULTI_DEFAULT = EXACT and os.environ.get("COLAV_NUMBA_REWARDS", "") != "0"
"""The multi-ship core's :attr:`~colav.rewards.base.RewardDesign.compiled` setting."""

__all__ = ["AVAILABLE", "ENABLED", "EXACT", "KIND_GIVEN", "KIND_QUALITATIVE", "KIND_RISK",
           "MULTI_DEFAULT", "N_PARAMS", "terms_rows"]

KIND_GIVEN, KIND_QUALITATIVE, KIND_RISK = 0, 1, 2
"""``kind`` of :func:`terms_rows`: the colav terms (static, dynamic, λ) are given in rows 1, 2
and 5 of ``out`` (any design's numpy ``colav_terms_batch``), or computed by the qualitative
or the risk design's loops."""

# Indices into the parameter vector ``p`` (:func:`terms_rows`).
(P_U_MAX, P_GAMMA_R, P_NEG_GAMMA_E, P_GAMMA_R2, P_R_EXISTS, P_R_COLLISION, P_LAM,
 P_NEG_GAMMA_X_STAT, P_GL_POS, P_GL_NEG, P_AL_POS, P_AL_NEG,
 P_BETA_CRI, P_BETA_RL, P_BETA_RU, P_L_PP, P_OWN_L_PP, P_PU, P_P_SPAN, P_NU, P_N_SPAN,
 P_D_L, P_D_U, P_D_SPAN, P_D_L2, P_D_U2, P_TINY, P_STILL, P_PI, P_TWO_PI,
 P_A_CPA, P_A_THETA, P_A_R, P_NEG_A_V, P_CPA_GATE, P_GATE_RANGE, P_PROXIMITY,
 P_LAM_FIXED) = range(38)
N_PARAMS = 38
"""Length of ``p``. Shared: U_max, γ_r, −γ_ε, γ_r², r_exists, r_coll, the fallback λ.
Qualitative: −γ_x,stat, γ_λ (v_y >= 0, < 0), α_λ (v_y >= 0, < 0). Risk: β_CRI, β_RL, β_RU,
L_pp and 1.0 to use the own hull length instead, θ_PU, θ_PU − θ_PL, θ_NU, θ_NU − θ_NL [rad],
d_L, d_U, d_U − d_L, d_L², d_U², the tiny and no-relative-motion thresholds, π, 2π, α_CPA,
α_θ, α_R, −α_V, cpa_gate, gate_range (1.0 / 0.0), proximity weight, 1.0 for a fixed λ."""

TAB_ROWS = 7
"""Rows of the per-ray table ``tab`` ``(7, R)``: −α_x w^s_i / Σw^s, −α_x w^d_i / Σw^d,
cos θ_i, sin θ_i, ζ_x(θ_i), ζ_v(θ_i, +)/velocity_unit, ζ_v(θ_i, −)/velocity_unit
(:class:`colav.rewards.qualitative._RayTables`)."""


def _scan_member(i, dist, vel, moving, static, tab, p, cp, sp, with_dynamic):
    """(static term, dynamic term, min λ_i or inf) of member ``i``: the qualitative
    ``ScanFeatures.static`` / ``target_rays`` / ``dynamic`` / ``TargetRays.min_lam`` for one
    scan row, the sums in ray order. ``cp``, ``sp``: cos and sin of the own heading."""
    ngx = p[P_NEG_GAMMA_X_STAT]
    stat = 0.0
    dyn = 0.0
    lam = np.inf
    for r in range(dist.shape[1]):
        x = dist[i, r]
        if static[i, r]:
            stat += tab[0, r] * math.exp(ngx * x)
        if moving[i, r]:
            vn = vel[i, r, 0]
            ve = vel[i, r, 1]
            fwd = vn * cp + ve * sp
            stb = ve * cp - vn * sp
            vy = -(fwd * tab[2, r] + stb * tab[3, r])
            if vy < 0.0:
                li = 1.0 / (1.0 + math.exp(p[P_AL_NEG] - p[P_GL_NEG] * x))
                zv = tab[6, r]
            else:
                li = 1.0 / (1.0 + math.exp(p[P_AL_POS] - p[P_GL_POS] * x))
                zv = tab[5, r]
            if not (lam <= li or lam != lam):           # np.minimum (NaN propagates)
                lam = li
            if with_dynamic:
                raw = math.exp((zv * vy - tab[4, r]) * x)                          # Eq. 3.4.7
                dyn += tab[1, r] * (1.0 - li) * raw
    return stat, dyn, lam


_scan_member = _jit(_scan_member)


def _pair_cri(px, py, vt0, vt1, vo0, vo1, psi, r_l, r_u, p):
    """CRI of one (own ship, target ship) pair: :meth:`colav.rewards.risk._PairCRI.__call__`
    with ``p`` = TS minus own position, ``vt`` / ``vo`` TS / own velocity (north, east)."""
    w0 = vt0 - vo0
    w1 = vt1 - vo1
    r = math.hypot(px, py)
    vr2 = w0 * w0 + w1 * w1
    still = vr2 <= p[P_STILL]
    # np.maximum(a, b) = a if a >= b (or a is NaN) else b
    vr = math.sqrt(vr2 if vr2 >= p[P_STILL] or vr2 != vr2 else p[P_STILL])
    minus_s = (px * w0 + py * w1) / vr
    dcpa = abs(w0 * py - w1 * px) / vr
    if still:
        dcpa = r
    d2 = dcpa * dcpa
    q0 = (p[P_D_U] - dcpa) / p[P_D_SPAN]                                   # Eq. 3.5.4
    lo = p[P_D_L2] - d2
    lo = math.sqrt(lo if lo >= 0.0 or lo != lo else 0.0)
    hi = p[P_D_U2] - d2
    hi = math.sqrt(hi if hi >= 0.0 or hi != hi else 0.0)
    if minus_s <= 0.0:                                                     # Eq. 3.5.5/3.5.7
        span = hi - lo
        q1 = (hi + minus_s) / (span if span >= p[P_TINY] or span != span else p[P_TINY])
    else:
        q1 = 1.0 - minus_s / p[P_D_L]
    th = (math.atan2(py, px) - psi + p[P_PI]) % p[P_TWO_PI] - p[P_PI]
    if th >= 0.0:                                                          # Eq. 3.5.11
        q2 = (p[P_PU] - th) / p[P_P_SPAN]
    else:
        q2 = (p[P_NU] + th) / p[P_N_SPAN]
    q3 = (r_u - r) / (r_u - r_l)                                           # Eq. 3.5.10
    # np.minimum(np.maximum(q, 0), 1) (a NaN stays NaN)
    q0 = 0.0 if q0 < 0.0 else (1.0 if q0 > 1.0 else q0)
    q1 = 0.0 if q1 < 0.0 else (1.0 if q1 > 1.0 else q1)
    q2 = 0.0 if q2 < 0.0 else (1.0 if q2 > 1.0 else q2)
    q3 = 0.0 if q3 < 0.0 else (1.0 if q3 > 1.0 else q3)
    ud = q0 * q0
    ut = q1 * q1
    uth = q2 * q2
    ur = q3 * q3
    if still:
        ut = 1.0
    sp = math.hypot(vt0, vt1)                                              # Eq. 3.5.12
    if sp <= p[P_TINY] or r <= p[P_TINY]:
        uv_neg = 0.0
    else:
        uv_neg = (vt0 * px + vt1 * py) / (r * sp)
    g = math.sqrt(ud * ut)
    val = p[P_A_CPA] * g + p[P_A_THETA] * uth + p[P_A_R] * ur + p[P_NEG_A_V] * uv_neg
    if p[P_CPA_GATE] != 0.0:
        val = val * g
        if p[P_GATE_RANGE] == 0.0:
            val = val + p[P_A_R] * ur * (1.0 - g)
    if val >= 0.0 or val != val:                                           # np.maximum(val, 0)
        return val
    return 0.0


_pair_cri = _jit(_pair_cri)


def _terms_rows(kind, dist, vel, moving, static, target, st, he, cte, coll, hull, ship_pos,
                ship_vel, ship_off, hit, tab, p, with_colreg, out):
    n = st.shape[1]
    n_ships = ship_pos.shape[0]
    if kind == KIND_RISK:    # the detected ships of every member (numpy: hit[off[m] + target])
        for i in range(n):
            for r in range(moving.shape[1]):
                if moving[i, r]:
                    k = ship_off[i] + target[i, r]
                    if 0 <= k < n_ships:
                        hit[k] = True
    for i in range(n):
        if kind == KIND_GIVEN:
            stat, dyn, lam = out[1, i], out[2, i], out[5, i]
        else:
            psi = st[2, i]
            cp = math.cos(psi)
            sp = math.sin(psi)
            with_dyn = kind == KIND_QUALITATIVE or p[P_PROXIMITY] > 0.0
            stat, dq, lam = _scan_member(i, dist, vel, moving, static, tab, p, cp, sp, with_dyn)
            if lam == np.inf:
                lam = p[P_LAM]
            if kind == KIND_QUALITATIVE:
                dyn = dq
            else:
                x, y, u, v = st[0, i], st[1, i], st[3, i], st[4, i]
                vo0 = u * cp - v * sp                              # velocity over ground
                vo1 = u * sp + v * cp
                if p[P_OWN_L_PP] != 0.0:
                    l_pp = hull[i]
                else:
                    l_pp = p[P_L_PP]
                r_l = p[P_BETA_RL] * l_pp
                r_u = p[P_BETA_RU] * l_pp
                acc = 0.0
                for k in range(ship_off[i], ship_off[i + 1]):
                    if hit[k]:
                        acc += _pair_cri(ship_pos[k, 0] - x, ship_pos[k, 1] - y, ship_vel[k, 0],
                                         ship_vel[k, 1], vo0, vo1, psi, r_l, r_u, p)
                dyn = 0.0 - acc * p[P_BETA_CRI]                                  # Eq. 3.5.3
                if p[P_LAM_FIXED] != 0.0:
                    lam = p[P_LAM]
                if p[P_PROXIMITY] > 0.0:
                    dyn = dyn + p[P_PROXIMITY] * dq
            out[1, i] = stat
            out[2, i] = dyn
            out[5, i] = lam
        r_col = out[7, i] if with_colreg else 0.0
        g = p[P_GAMMA_R]
        r_path = ((st[3, i] / p[P_U_MAX]) * math.cos(he[i]) + g) * \
            (math.exp(p[P_NEG_GAMMA_E] * abs(cte[i])) + g) - p[P_GAMMA_R2]       # Eq. 3.4.3
        out[0, i] = r_path
        out[7, i] = r_col
        if coll[i]:
            out[3, i] = 0.0
            out[4, i] = p[P_R_COLLISION]
            out[6, i] = p[P_R_COLLISION]
        else:                                                                     # Eq. 3.4.1
            out[3, i] = p[P_R_EXISTS]
            out[4, i] = 0.0
            out[6, i] = lam * r_path + (1.0 - lam) * (stat + dyn) + p[P_R_EXISTS] + r_col


_terms_rows = _jit(_terms_rows)

_NO_F2 = np.zeros((0, 0))
_NO_F3 = np.zeros((0, 0, 2))
_NO_B2 = np.zeros((0, 0), np.bool_)
_NO_I2 = np.zeros((0, 0), np.intp)
_NO_F1 = np.zeros(0)
_NO_I1 = np.zeros(1, np.intp)
_NO_B1 = np.zeros(0, np.bool_)


def terms_rows(kind: int, bt, tab, p: np.ndarray, out: np.ndarray, with_colreg: bool) -> None:
    """Fill ``out`` ``(8, N)`` with the :class:`~colav.rewards.base.BatchTerms` rows (path,
    static, dynamic, existence, collision, lam, total, colreg) of the
    :class:`~colav.rewards.base.BatchTransition` ``bt``. ``tab``: the ``(7, R)`` ray table
    (:data:`TAB_ROWS`; unused for :data:`KIND_GIVEN`), ``p``: the :data:`N_PARAMS` parameters.
    ``out`` rows 1, 2, 5 hold the colav terms for :data:`KIND_GIVEN`, row 7 the COLREG term when
    ``with_colreg`` (else it is set to 0)."""
    asc = np.ascontiguousarray
    st = asc(np.asarray(bt.state, float).T)
    coll = asc(bt.collision, np.bool_)
    he = asc(bt.heading_error, float)
    cte = asc(bt.cross_track_error, float)
    if kind == KIND_GIVEN:
        _terms_rows(kind, _NO_F2, _NO_F3, _NO_B2, _NO_B2, _NO_I2, st, he, cte, coll, _NO_F1,
                    _NO_F2, _NO_F2, _NO_I1, _NO_B1, _NO_F2, p, with_colreg, out)
        return
    scan = bt.scan
    dist, vel = asc(scan.distance, float), asc(scan.velocity, float)
    moving, static = asc(scan.moving, np.bool_), asc(scan.static, np.bool_)
    if kind == KIND_RISK:
        target = asc(scan.target, np.intp)
        hull = asc(bt.hull_length, float)
        pos, vts = asc(bt.ship_position, float), asc(bt.ship_velocity, float)
        off = asc(bt.ship_offset, np.intp)
        hit = np.zeros(len(pos), np.bool_)          # scratch: the detected ship rows
    else:
        target, hull, pos, vts, off, hit = _NO_I2, _NO_F1, _NO_F2, _NO_F2, _NO_I1, _NO_B1
    _terms_rows(kind, dist, vel, moving, static, target, st, he, cte, coll, hull, pos, vts, off,
                hit, tab, p, with_colreg, out)

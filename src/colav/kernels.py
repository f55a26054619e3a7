r"""Compiled per-member loops for the two steps that numpy cannot batch cheaply.

numpy pays about 1-2 µs per array call whatever the array length, so the guidance projection
(~60 small array calls) and the RK4 own-ship step (~120) cost more at N = 1 than the scalar
Python they replaced, and the projection's 600-point window gather dominates at N = 256
(docs/performance.md). Both are written here once more as plain loops compiled by numba
(``cache=True``; the first import after an install compiles them in a few seconds):

* :func:`project_rows` = :func:`colav.guidance.batch.project_numpy`;
* :func:`rk4_rows` = :meth:`colav.dynamics.cybership2.VesselModel.step_arrays`.

The numpy versions stay the reference: they are what runs when numba is missing (or
``COLAV_NUMBA=0``), and the tests check that both give the same results (bit for bit where
both call the same libm functions; numpy's own SIMD sin/cos may differ from libm in the last
bit on some CPUs, so those comparisons allow 1e-12). :data:`ENABLED` tells which runs.
"""

from __future__ import annotations

import math
import os

import numpy as np

try:  # pragma: no cover - depends on the install
    if os.environ.get("COLAV_NUMBA", "1") == "0":
        raise ImportError("disabled by COLAV_NUMBA=0")
    import numba

    ENABLED = True
except ImportError:  # pragma: no cover
    numba = None
    ENABLED = False

TWO_PI = 2.0 * math.pi


def _jit(f):
    if numba is None:
        return f
    return numba.njit(cache=True, nogil=True)(f)


def _wrap(a):
    return (a + math.pi) % TWO_PI - math.pi


_wrap = _jit(_wrap)


def _interp(tx, ty, ta, r, ds, length, last, s):
    f = min(max(s, 0.0), length) / ds
    i = min(int(f), last - 1)
    w = f - i
    x0, y0, a0 = tx[r, i], ty[r, i], ta[r, i]
    return (x0 + w * (tx[r, i + 1] - x0), y0 + w * (ty[r, i + 1] - y0),
            _wrap(a0 + w * (ta[r, i + 1] - a0)))


_interp = _jit(_interp)


def _project_rows(tx, ty, ta, ds_all, length_all, last_all, end, rows, x, y, psi, s_prev,
                  global_search, lookahead, window, out):
    for j in range(rows.shape[0]):
        r = rows[j]
        ds, length, last = ds_all[r], length_all[r], last_all[r]
        xj, yj = x[j], y[j]
        if global_search:
            i0, i1 = 0, last
        else:
            i0 = max(0, int((s_prev[j] - window) / ds))
            i1 = min(last, int((s_prev[j] + window) / ds) + 1)
        best, k = np.inf, i0
        for i in range(i0, i1 + 1):
            dx = tx[r, i] - xj
            dy = ty[r, i] - yj
            d = dx * dx + dy * dy
            if d < best:
                best, k = d, i
        s = k * ds
        best_d = np.inf
        for jj in (k - 1, k):
            if jj < 0 or jj >= last:
                continue
            ax, ay = tx[r, jj], ty[r, jj]
            ex, ey = tx[r, jj + 1] - ax, ty[r, jj + 1] - ay
            den = ex * ex + ey * ey
            if den == 0:
                w = 0.0
            else:
                w = min(max(((xj - ax) * ex + (yj - ay) * ey) / den, 0.0), 1.0)
            px, py = ax + w * ex - xj, ay + w * ey - yj
            d = px * px + py * py
            if d < best_d:
                best_d, s = d, (jj + w) * ds
        xd, yd, a = _interp(tx, ty, ta, r, ds, length, last, s)
        s_la = min(length, s + lookahead)
        xl, yl, al = _interp(tx, ty, ta, r, ds, length, last, s_la)
        out[0, j] = s
        out[1, j] = -math.sin(a) * (xj - xd) + math.cos(a) * (yj - yd)
        out[2, j] = _wrap(math.atan2(yl - yj, xl - xj) - psi[j])
        out[3, j] = _wrap(al - psi[j])
        out[4, j] = s / length
        out[5, j] = np.hypot(end[r, 0] - xj, end[r, 1] - yj)


_project_rows = _jit(_project_rows)


def project_rows(t, rows, x, y, psi, s_prev, lookahead: float, window: float) -> np.ndarray:
    """``(6, k)`` navigation features (s, cte, heading error, look-ahead heading error,
    progress, goal distance) of :func:`colav.guidance.batch.project`."""
    out = np.empty((6, len(rows)))
    glob = s_prev is None
    _project_rows(t.x, t.y, t.a, t.ds, t.length, t.last, t.end, np.asarray(rows, np.int64),
                  x, y, psi, x if glob else s_prev, glob, float(lookahead), float(window), out)
    return out


def _rk4_rows(X, a0, a1, n_sub, h, p, out):
    # p: thrust_max, moment_max, scale, m11i, m22i, m23i, m32i, m33i, m, x_g, X_udot, Y_vdot,
    #    Y_rdot, N_vdot, X_u, X_uu, X_uuu, Y_v, Y_vv, Y_rv, Y_r, Y_vr, Y_rr, N_v, N_vv, N_rv,
    #    N_r, N_vr, N_rr, full_coriolis
    thrust_max, moment_max = p[0], p[1]
    for j in range(X.shape[1]):
        thrust = thrust_max * min(max(a0[j], 0.0), 1.0)
        moment = moment_max * min(max(a1[j], -1.0), 1.0)
        y = X[:, j].copy()
        k = np.empty((4, 6))
        for _ in range(n_sub):
            for stage in range(4):
                if stage == 0:
                    s = y.copy()
                elif stage < 3:
                    s = y + 0.5 * h * k[stage - 1]
                else:
                    s = y + h * k[2]
                _derivative(s, thrust, moment, p, k[stage])
            h6 = h / 6.0
            for q in range(6):
                y[q] = y[q] + h6 * (k[0, q] + 2.0 * k[1, q] + 2.0 * k[2, q] + k[3, q])
        out[0, j], out[1, j], out[2, j] = y[0], y[1], _wrap(y[2])
        out[3, j], out[4, j], out[5, j] = y[3], y[4], y[5]


def _derivative(s, thrust, moment, p, d):
    scale = p[2]
    psi, u, v, r = s[2], s[3] / scale, s[4] / scale, s[5]
    m11i, m22i, m23i, m32i, m33i = p[3], p[4], p[5], p[6], p[7]
    m, x_g, X_udot, Y_vdot, Y_rdot, N_vdot = p[8], p[9], p[10], p[11], p[12], p[13]
    au, av, ar = abs(u), abs(v), abs(r)
    d11 = -p[14] - p[15] * au - p[16] * u * u
    d22 = -p[17] - p[18] * av - p[19] * ar
    d23 = -p[20] - p[21] * av - p[22] * ar
    d32 = -p[23] - p[24] * av - p[25] * ar
    d33 = -p[26] - p[27] * av - p[28] * ar
    fx = thrust - d11 * u
    fy = -(d22 * v + d23 * r)
    fn = moment - (d32 * v + d33 * r)
    if p[29] != 0.0:
        a_v = Y_vdot * v + 0.5 * (N_vdot + Y_rdot) * r
        fx -= (-m * (x_g * r + v) * r) + a_v * r
        fy -= (m * u * r) + (-X_udot * u * r)
        fn -= (m * (x_g * r + v) * u - m * u * v) + (-a_v * u + X_udot * u * v)
    else:
        fy -= m * u * r
        fn -= m * x_g * u * r
    du, dv, dr = m11i * fx, m22i * fy + m23i * fn, m32i * fy + m33i * fn
    u_si, v_si = s[3], s[4]
    cs, sn = math.cos(psi), math.sin(psi)
    d[0] = u_si * cs - v_si * sn
    d[1] = u_si * sn + v_si * cs
    d[2] = r
    d[3] = du * scale
    d[4] = dv * scale
    d[5] = dr


_derivative = _jit(_derivative)
_rk4_rows = _jit(_rk4_rows)


def _facing_edges(a, b, idx, cnt, rows, x, y, out_a, out_b, out_m):
    n = 0
    for j in range(rows.shape[0]):
        xj, yj = x[j], y[j]
        r = rows[j]
        for q in range(cnt[j]):
            e = idx[r, q]
            ax, ay, bx, by = a[e, 0], a[e, 1], b[e, 0], b[e, 1]
            if (bx - ax) * (yj - ay) - (by - ay) * (xj - ax) <= 0.0:
                out_a[n, 0], out_a[n, 1] = ax, ay
                out_b[n, 0], out_b[n, 1] = bx, by
                out_m[n] = j
                n += 1
    return n


_facing_edges = _jit(_facing_edges)


def facing_edges(a, b, idx, cnt, rows, x, y):
    """The land edges ``idx[rows[j], :cnt[j]]`` (rows of ``a``, ``b``) whose water side faces
    ``(x[j], y[j])`` (:meth:`colav.world.obstacles.StaticPolygons.edges_facing`), flattened
    member by member: ``(a, b, j)``."""
    total = int(cnt.sum())
    out_a, out_b = np.empty((total, 2)), np.empty((total, 2))
    out_m = np.empty(total, np.int64)
    k = _facing_edges(a, b, idx, np.ascontiguousarray(cnt, np.int64),
                      np.ascontiguousarray(rows, np.int64), x, y, out_a, out_b, out_m)
    return out_a[:k], out_b[:k], out_m[:k]


def _ship_edges(pos, vel, verts, svalid, rad, nships, rows, x, y, max_range, hull_r,
                out_a, out_b, out_v, out_t, out_m, cand):
    n = 0
    nc = 0
    for j in range(rows.shape[0]):
        i = rows[j]
        for k in range(nships[i]):
            if not svalid[i, k]:
                continue
            d = np.hypot(pos[i, k, 0] - x[j], pos[i, k, 1] - y[j])
            if d - rad[i, k] < max_range:
                for q in range(5):
                    nq = q + 1 if q < 4 else 0
                    out_a[n, 0], out_a[n, 1] = verts[i, k, q, 0], verts[i, k, q, 1]
                    out_b[n, 0], out_b[n, 1] = verts[i, k, nq, 0], verts[i, k, nq, 1]
                    out_v[n, 0], out_v[n, 1] = vel[i, k, 0], vel[i, k, 1]
                    out_t[n] = k
                    out_m[n] = j
                    n += 1
            if d < rad[i, k] + hull_r[j]:
                cand[nc, 0], cand[nc, 1] = j, k
                nc += 1
    return n, nc


_ship_edges = _jit(_ship_edges)


def ship_edges(pos, vel, verts, svalid, rad, nships, rows, x, y, max_range, hull_r):
    """Hull edges of the target ships within sensor range of each member ``rows[j]`` (range
    culling by bounding circle, :meth:`colav.world.obstacles.TargetShips.segments`) as flat
    ``(a, b, velocity, ship, j)`` arrays, and the (j, ship) pairs close enough for the hull
    collision test."""
    cap = int(nships[rows].sum()) if len(rows) else 0
    out_a, out_b = np.empty((5 * cap, 2)), np.empty((5 * cap, 2))
    out_v = np.empty((5 * cap, 2))
    out_t, out_m = np.empty(5 * cap, np.int64), np.empty(5 * cap, np.int64)
    cand = np.empty((cap, 2), np.int64)
    n, nc = _ship_edges(pos, vel, verts, svalid, rad, nships, np.asarray(rows, np.int64), x, y,
                        float(max_range), hull_r, out_a, out_b, out_v, out_t, out_m, cand)
    return (out_a[:n], out_b[:n], out_v[:n], out_t[:n], out_m[:n]), cand[:nc]


def model_parameters(model) -> np.ndarray:
    """The flat parameter vector of a :class:`~colav.dynamics.cybership2.VesselModel` that
    :func:`rk4_rows` reads."""
    c, cfg = model.coefficients, model.config
    return np.array([cfg.thrust_max, cfg.moment_max, cfg.length_scale, model._mi11,
                     model._mi22, model._mi23, model._mi32, model._mi33, c.m, c.x_g, c.X_udot,
                     c.Y_vdot, c.Y_rdot, c.N_vdot, c.X_u, c.X_uu, c.X_uuu, c.Y_v, c.Y_vv,
                     c.Y_rv, c.Y_r, c.Y_vr, c.Y_rr, c.N_v, c.N_vv, c.N_rv, c.N_r, c.N_vr,
                     c.N_rr, 1.0 if c.full_coriolis else 0.0])


def rk4_rows(model, params, X, a0, a1, dt: float) -> np.ndarray:
    """:meth:`~colav.dynamics.cybership2.VesselModel.step_arrays` of the columns of ``X``
    ``(6, n)`` (RK4 only; the caller uses the numpy path for other integrators)."""
    n_sub = max(1, math.ceil(dt / model.config.sim_dt - 1e-9))
    out = np.empty_like(X)
    _rk4_rows(np.ascontiguousarray(X), np.ascontiguousarray(a0, float),
              np.ascontiguousarray(a1, float), n_sub, dt / n_sub, params, out)
    return out

r"""Compiled per-member loops for the two steps that numpy cannot batch cheaply.

numpy pays about 1-2 µs per array call whatever the array length, so the guidance projection
(~60 small array calls) cost more at N = 1 than the scalar Python it replaced, and its
600-point window gather dominates at N = 256 (docs/performance.md). These steps are written
here once more as plain loops compiled by numba (``cache=True``; the first step after an
install compiles every kernel of colav in a few seconds):

* :func:`project_rows` = :func:`colav.guidance.batch.project_numpy`;
* :func:`ship_edges`: the target ships' range culling and hull edges, and the hull-collision
  candidates, of :meth:`colav.sim.batch.BatchSim.evaluate`;
* :func:`facing_edges`: the land edges facing each member, from its cached query;
* :func:`path_tables`: :class:`colav.world.path.Path`'s construction (scipy's PCHIP sampled
  at ~4 points a metre, arc length, tables, unwrapped tangent angle), which made up about a
  third of a training-sea vector step at N = 256 through the resets (3.1 ms a path in numpy
  and scipy, 0.7-0.9 ms compiled; :data:`PATH_ENABLED`);
* :func:`vessel_step`: the own-ship RK4 (or Euler) step of
  :meth:`colav.dynamics.cybership2.VesselModel.step_arrays` for the members of a batch (about
  60 array calls per step, ~0.9 ms at 16 members on a loaded machine, ~30 µs compiled;
  :data:`DYNAMICS_ENABLED`). The single env (one member) keeps the float step, so its start
  compiles nothing more.

The numpy versions stay the reference: they are what runs when numba is missing (or
``COLAV_NUMBA=0``), and the tests check that both give the same results (bit for bit where
both call the same libm functions; numpy's own SIMD sin/cos may differ from libm in the last
bit on some CPUs, so those comparisons allow 1e-12). :data:`ENABLED` tells which runs.
"""

from __future__ import annotations

import math
import os

import numpy as np

from colav.geometry import TWO_PI

try:  # pragma: no cover - depends on the install
    if os.environ.get("COLAV_NUMBA", "1") == "0":
        raise ImportError("disabled by COLAV_NUMBA=0")
    import numba

    ENABLED = True
except ImportError:  # pragma: no cover
    numba = None
    ENABLED = False


def _jit(f):
    if numba is None:
        return f
    return numba.njit(cache=True, nogil=True, error_model="numpy")(f)


def _compiled_hypot(p, q, out):
    for i in range(p.shape[0]):
        out[i] = np.hypot(p[i], q[i])


def _libm_hypot(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """libm's ``hypot`` (what compiled code calls) elementwise: through ctypes where libm is
    found, else a compiled loop (Python's ``math.hypot`` has its own algorithm)."""
    try:
        import ctypes
        import ctypes.util

        lib = ctypes.CDLL(ctypes.util.find_library("m") or "libm.so.6")
        f = lib.hypot
        f.restype, f.argtypes = ctypes.c_double, [ctypes.c_double, ctypes.c_double]
        return np.array([f(a, b) for a, b in zip(p.tolist(), q.tolist())])
    except (OSError, AttributeError):  # pragma: no cover - platform without a findable libm
        out = np.empty(len(p))
        _jit(_compiled_hypot)(p, q, out)
        return out


def _numpy_uses_libm() -> bool:
    """True if numpy's float64 cos, sin, arcsin, arctan2 and hypot loops give the results of
    the libm functions that the compiled loops call, on a fixed sample (cos ... arctan2 against
    ``math``; hypot against libm's, since Python's ``math.hypot`` has its own
    algorithm: :func:`_libm_hypot`). Where numpy dispatches them to its own SIMD code (e.g. SVML
    on AVX-512 CPUs) the last bits may differ, and the kernels that call them defer to the numpy
    reference."""
    rng = np.random.default_rng(20240601)
    v = rng.uniform(-10.0, 10.0, 512)
    w = rng.uniform(-1.0, 1.0, 512)
    p, q = rng.uniform(-3000.0, 3000.0, (2, 512))
    return (np.cos(v).tolist() == [math.cos(t) for t in v.tolist()]
            and np.sin(v).tolist() == [math.sin(t) for t in v.tolist()]
            and np.arcsin(w).tolist() == [math.asin(t) for t in w.tolist()]
            and np.arctan2(p, q).tolist() == [math.atan2(a, b) for a, b in zip(p.tolist(),
                                                                                q.tolist())]
            and np.array_equal(np.hypot(p, q), _libm_hypot(p, q)))


NUMPY_USES_LIBM = _numpy_uses_libm()
"""Whether numpy's transcendental loops are libm's here (:func:`_numpy_uses_libm`)."""

PATH_ENABLED = ENABLED and NUMPY_USES_LIBM
"""Whether :class:`colav.world.path.Path` builds its tables with :func:`path_tables`."""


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
        for jj in range(k - 1, k + 1):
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
        # path point and angle at s and at s + lookahead (Path.position / Path.angle); the
        # angles wrapped with colav.geometry.wrap_angle's arithmetic
        s_la = min(length, s + lookahead)
        xd = yd = a = xl = yl = al = 0.0
        for which in range(2):
            f = min(max(s if which == 0 else s_la, 0.0), length) / ds
            i = min(int(f), last - 1)
            w = f - i
            x0, y0, a0 = tx[r, i], ty[r, i], ta[r, i]
            px = x0 + w * (tx[r, i + 1] - x0)
            py = y0 + w * (ty[r, i + 1] - y0)
            pa = (a0 + w * (ta[r, i + 1] - a0) + math.pi) % TWO_PI - math.pi
            if which == 0:
                xd, yd, a = px, py, pa
            else:
                xl, yl, al = px, py, pa
        out[0, j] = s
        out[1, j] = -math.sin(a) * (xj - xd) + math.cos(a) * (yj - yd)
        out[2, j] = (math.atan2(yl - yj, xl - xj) - psi[j] + math.pi) % TWO_PI - math.pi
        out[3, j] = (al - psi[j] + math.pi) % TWO_PI - math.pi
        out[4, j] = s / length
        out[5, j] = np.hypot(end[r, 0] - xj, end[r, 1] - yj)


_project_rows = _jit(_project_rows)


def project_rows(t, rows, x, y, psi, s_prev, lookahead: float, window: float) -> np.ndarray:
    """``(6, k)`` navigation features (s, cte, heading error, look-ahead heading error,
    progress, goal distance) of :func:`colav.guidance.batch.project`."""
    out = np.empty((6, len(rows)))
    glob = s_prev is None
    c = np.ascontiguousarray
    x, y, psi = c(x, float), c(y, float), c(psi, float)
    _project_rows(t.x, t.y, t.a, t.ds, t.length, t.last, t.end, c(rows, np.int64), x, y, psi,
                  x if glob else c(s_prev, float), glob, float(lookahead), float(window), out)
    return out


def _facing_edges(a, b, idx, cnt, rows, x, y, reach, out_a, out_b, out_m):
    n = 0
    for j in range(rows.shape[0]):
        xj, yj = x[j], y[j]
        r = rows[j]
        for q in range(cnt[j]):
            e = idx[r, q]
            ax, ay, bx, by = a[e, 0], a[e, 1], b[e, 0], b[e, 1]
            if (bx - ax) * (yj - ay) - (by - ay) * (xj - ax) > 0.0:
                continue
            # surely beyond the sensor range: |centre| >= reach + (|ex| + |ey|) / 2, which
            # implies the ray caster's own culling test |centre| - |e| / 2 >= range
            cx, cy = 0.5 * (ax + bx) - xj, 0.5 * (ay + by) - yj
            lim = reach + 0.5 * (abs(bx - ax) + abs(by - ay))
            if cx * cx + cy * cy >= lim * lim:
                continue
            out_a[n, 0], out_a[n, 1] = ax, ay
            out_b[n, 0], out_b[n, 1] = bx, by
            out_m[n] = j
            n += 1
    return n


_facing_edges = _jit(_facing_edges)


def facing_edges(a, b, idx, cnt, rows, x, y, max_range: float):
    """The land edges ``idx[rows[j], :cnt[j]]`` (rows of ``a``, ``b``) whose water side faces
    ``(x[j], y[j])`` (:meth:`colav.world.obstacles.StaticPolygons.edges_facing`) and that may
    come within ``max_range`` of it, flattened member by member: ``(a, b, j)``."""
    total = int(cnt.sum())
    out_a, out_b = np.empty((total, 2)), np.empty((total, 2))
    out_m = np.empty(total, np.int64)
    c = np.ascontiguousarray
    reach = float(max_range) * (1.0 + 1e-6) + 1e-6  # a margin far above rounding
    k = _facing_edges(c(a, float), c(b, float), idx, c(cnt, np.int64), c(rows, np.int64),
                      c(x, float), c(y, float), reach, out_a, out_b, out_m)
    return out_a[:k], out_b[:k], out_m[:k]


def _land_near(a, b, idx, cnt, rows, x, y, hull_r, out):
    for j in range(rows.shape[0]):
        xj, yj = x[j], y[j]
        r = rows[j]
        best = np.inf
        h = hull_r[j]
        for q in range(cnt[j]):
            e = idx[r, q]
            ax, ay, bx, by = a[e, 0], a[e, 1], b[e, 0], b[e, 1]
            if (min(ax, bx) - h > xj or max(ax, bx) + h < xj or min(ay, by) - h > yj
                    or max(ay, by) + h < yj):
                continue  # the edge's box, grown by the hull radius, misses the ship
            ex, ey = bx - ax, by - ay
            px, py = xj - ax, yj - ay
            w = min(max((px * ex + py * ey) / max(ex * ex + ey * ey, 1e-12), 0.0), 1.0)
            d2 = (px - w * ex) ** 2 + (py - w * ey) ** 2
            if d2 < best:
                best = d2
        out[j] = best <= hull_r[j] * hull_r[j]


_land_near = _jit(_land_near)


def land_near(a, b, idx, cnt, rows, x, y, hull_r) -> np.ndarray:
    """Whether a cached land edge comes within ``hull_r[j]`` of ``(x[j], y[j])``
    (:meth:`colav.world.obstacles.StaticPolygons.near_hull`'s test on the member's cached
    edges, which hold every edge within the sensor range)."""
    out = np.empty(len(rows), np.bool_)
    c = np.ascontiguousarray
    _land_near(c(a, float), c(b, float), idx, c(cnt, np.int64), c(rows, np.int64),
               c(x, float), c(y, float), c(hull_r, float), out)
    return out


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
    c = np.ascontiguousarray
    n, nc = _ship_edges(pos, vel, verts, svalid, rad, nships, c(rows, np.int64), c(x, float),
                        c(y, float), float(max_range), c(hull_r, float), out_a, out_b, out_v,
                        out_t, out_m, cand)
    return (out_a[:n], out_b[:n], out_v[:n], out_t[:n], out_m[:n]), cand[:nc]


def _sign(v: float) -> float:
    return 1.0 if v > 0.0 else (-1.0 if v < 0.0 else (0.0 if v == 0.0 else v))


def _pchip_edge(h0, h1, m0, m1):
    d = ((2 * h0 + h1) * m0 - h0 * m1) / (h0 + h1)
    if _sign(d) != _sign(m0):
        return 0.0
    if _sign(m0) != _sign(m1) and abs(d) > 3.0 * abs(m0):
        return 3.0 * m0
    return d


def pchip_coefficients(c, wp) -> np.ndarray:
    """``(4, m - 1, 2)`` polynomial coefficients of ``scipy.interpolate.PchipInterpolator(c,
    wp, axis=0)`` (its ``.c``), in scipy's arithmetic on Python floats (``m`` is a handful of
    waypoints: no array call pays here)."""
    c = [float(v) for v in c]
    m = len(c)
    coef = np.empty((4, m - 1, 2))
    for col in range(2):
        y = [float(v) for v in wp[:, col]]
        hk = [c[k + 1] - c[k] for k in range(m - 1)]
        mk = [(y[k + 1] - y[k]) / hk[k] for k in range(m - 1)]
        dk = [0.0] * m
        if m == 2:
            dk = [mk[0], mk[0]]
        else:
            for k in range(m - 2):
                if _sign(mk[k + 1]) != _sign(mk[k]) or mk[k + 1] == 0 or mk[k] == 0:
                    continue
                w1 = 2 * hk[k + 1] + hk[k]
                w2 = hk[k + 1] + 2 * hk[k]
                dk[k + 1] = 1.0 / ((w1 / mk[k] + w2 / mk[k + 1]) / (w1 + w2))
            dk[0] = _pchip_edge(hk[0], hk[1], mk[0], mk[1])
            dk[-1] = _pchip_edge(hk[-1], hk[-2], mk[-1], mk[-2])
        for k in range(m - 1):  # CubicHermiteSpline
            slope = (y[k + 1] - y[k]) / hk[k]
            t = (dk[k] + dk[k + 1] - 2 * slope) / hk[k]
            coef[:, k, col] = (t / hk[k], (slope - dk[k]) / hk[k] - t, dk[k], y[k])
    return coef


def _path_fine(wp, c, coef, xq, yq, s_fine):
    """Fills ``xq, yq`` with the chord-length PCHIP (coefficients ``coef``; a straight line for
    two waypoints) at ``len(xq)`` chord values (np.linspace) and ``s_fine`` with the sampled
    curve's cumulative arc length."""
    m = wp.shape[0]
    n_fine = xq.shape[0]
    c_end = c[m - 1]
    step = c_end / (n_fine - 1)
    seg = 0
    for i in range(n_fine):
        q = c_end if i == n_fine - 1 else i * step + 0.0
        if m == 2:
            xq[i] = wp[0, 0] + (wp[1, 0] - wp[0, 0]) * q / c_end
            yq[i] = wp[0, 1] + (wp[1, 1] - wp[0, 1]) * q / c_end
            continue
        while seg < m - 2 and q >= c[seg + 1]:  # PPoly's interval: c[seg] <= q < c[seg+1]
            seg += 1
        s = q - c[seg]
        for col in range(2):  # scipy's evaluate_poly1: sum of c[k] * s**(3-k), in that order
            res = 0.0
            z = 1.0
            for kp in range(4):
                res = res + coef[3 - kp, seg, col] * z * 1.0
                if kp < 3:
                    z *= s
            if col == 0:
                xq[i] = res
            else:
                yq[i] = res
    s_fine[0] = 0.0
    acc = 0.0
    for i in range(n_fine - 1):
        acc += np.hypot(xq[i + 1] - xq[i], yq[i + 1] - yq[i])
        s_fine[i + 1] = acc


_path_fine = _jit(_path_fine)


def _path_table(xq, yq, s_fine, st, xt, yt, raw, at):
    """Fills the uniform arc-length tables ``st, xt, yt, at`` of position and unwrapped tangent
    angle (np.linspace, np.interp, np.gradient and np.unwrap in their arithmetic)."""
    length = s_fine[-1]
    nf = s_fine.shape[0]
    n = st.shape[0]
    step = length / (n - 1)
    for i in range(n):
        st[i] = length if i == n - 1 else i * step + 0.0
    j = 0
    for i in range(n):
        v = st[i]
        while j < nf - 1 and s_fine[j + 1] <= v:  # rightmost j with s_fine[j] <= v
            j += 1
        if j == nf - 1 or s_fine[j] == v:
            xt[i], yt[i] = xq[j], yq[j]
        else:
            h = s_fine[j + 1] - s_fine[j]
            xt[i] = (xq[j + 1] - xq[j]) / h * (v - s_fine[j]) + xq[j]
            yt[i] = (yq[j + 1] - yq[j]) / h * (v - s_fine[j]) + yq[j]
    for i in range(n):
        if i == 0:
            gx, gy = (xt[1] - xt[0]) / 1.0, (yt[1] - yt[0]) / 1.0
        elif i == n - 1:
            gx, gy = (xt[i] - xt[i - 1]) / 1.0, (yt[i] - yt[i - 1]) / 1.0
        else:
            gx, gy = (xt[i + 1] - xt[i - 1]) / 2.0, (yt[i + 1] - yt[i - 1]) / 2.0
        raw[i] = math.atan2(gy, gx)
    at[0] = raw[0]
    corr = 0.0
    for i in range(1, n):
        dd = raw[i] - raw[i - 1]
        pc = 0.0
        if not abs(dd) < math.pi:
            ddmod = (dd - -math.pi) % TWO_PI + -math.pi  # np.mod's float semantics (Python's)
            if ddmod == -math.pi and dd > 0:
                ddmod = math.pi
            pc = ddmod - dd
        corr += pc
        at[i] = raw[i] + corr


_path_table = _jit(_path_table)


def path_tables(wp: np.ndarray, ds: float):
    """``(length, ds, s_table, x_table, y_table, angle_table)`` of
    :class:`colav.world.path.Path` for the waypoints ``wp`` ``(m, 2)``: its numpy/scipy
    construction in one compiled pass (about 10x faster; the same values bit for bit)."""
    wp = np.ascontiguousarray(wp, float)
    c = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(wp, axis=0).T))])
    n_fine = max(2000, int(c[-1] / (0.25 * ds)) + 1)
    coef = pchip_coefficients(c, wp) if len(wp) > 2 else np.zeros((4, 1, 2))
    xq, yq, s_fine = np.empty(n_fine), np.empty(n_fine), np.empty(n_fine)
    _path_fine(wp, c, coef, xq, yq, s_fine)
    length = float(s_fine[-1])
    n = max(2, int(math.ceil(length / ds)) + 1)
    st, xt, yt, raw, at = (np.empty(n) for _ in range(5))
    _path_table(xq, yq, s_fine, st, xt, yt, raw, at)
    return length, length / (n - 1), st, xt, yt, at


DYNAMICS_ENABLED = ENABLED and NUMPY_USES_LIBM
"""Whether :meth:`colav.dynamics.cybership2.VesselModel.step_matrix` steps with
:func:`vessel_step` (numba present and numpy's ``sin``/``cos`` are libm's, so the compiled
step gives numpy's bits; else the numpy step)."""

# Indices into the parameter vector of :func:`vessel_step` (VesselModel._kernel_params).
(V_SCALE, V_THRUST_MAX, V_MOMENT_MAX, V_MI11, V_MI22, V_MI23, V_MI32, V_MI33, V_LINEAR,
 V_FULL_CORIOLIS, V_D11, V_D22, V_D23, V_D32, V_D33, V_NEG_X_U, V_X_UU, V_X_UUU, V_NEG_Y_V,
 V_Y_VV, V_Y_RV, V_NEG_Y_R, V_Y_VR, V_Y_RR, V_NEG_N_V, V_N_VV, V_N_RV, V_NEG_N_R, V_N_VR,
 V_N_RR, V_M, V_X_G, V_M_XG, V_NEG_M, V_X_UDOT, V_NEG_X_UDOT, V_Y_VDOT, V_HALF_NR_YR) = range(38)
N_VESSEL_PARAMS = 38


def _vessel_rhs(p, y, thrust, moment, k):
    """``k[:] = d/dt (x, y, psi, u, v, r)`` (SI): VesselModel.derivative and
    body_acceleration, operation for operation."""
    psi, uu, vv, r = y[2], y[3], y[4], y[5]
    scale = p[V_SCALE]
    u, v = uu / scale, vv / scale
    if p[V_LINEAR] != 0.0:
        d11, d22, d23, d32, d33 = p[V_D11], p[V_D22], p[V_D23], p[V_D32], p[V_D33]
    else:
        au, av, ar = abs(u), abs(v), abs(r)
        d11 = p[V_NEG_X_U] - p[V_X_UU] * au - p[V_X_UUU] * u * u
        d22 = p[V_NEG_Y_V] - p[V_Y_VV] * av - p[V_Y_RV] * ar
        d23 = p[V_NEG_Y_R] - p[V_Y_VR] * av - p[V_Y_RR] * ar
        d32 = p[V_NEG_N_V] - p[V_N_VV] * av - p[V_N_RV] * ar
        d33 = p[V_NEG_N_R] - p[V_N_VR] * av - p[V_N_RR] * ar
    fx = thrust - d11 * u
    fy = -(d22 * v + d23 * r)
    fn = moment - (d32 * v + d33 * r)
    if p[V_FULL_CORIOLIS] != 0.0:
        m, xg = p[V_M], p[V_X_G]
        a_v = p[V_Y_VDOT] * v + p[V_HALF_NR_YR] * r
        fx -= (p[V_NEG_M] * (xg * r + v) * r) + a_v * r
        fy -= (m * u * r) + (p[V_NEG_X_UDOT] * u * r)
        fn -= (m * (xg * r + v) * u - m * u * v) + (-a_v * u + p[V_X_UDOT] * u * v)
    else:
        fy -= p[V_M] * u * r
        fn -= p[V_M_XG] * u * r
    du = p[V_MI11] * fx
    dv = p[V_MI22] * fy + p[V_MI23] * fn
    dr = p[V_MI32] * fy + p[V_MI33] * fn
    cs, sn = math.cos(psi), math.sin(psi)
    k[0] = uu * cs - vv * sn
    k[1] = uu * sn + vv * cs
    k[2] = r
    k[3] = du * scale
    k[4] = dv * scale
    k[5] = dr


_vessel_rhs = _jit(_vessel_rhs)


def _vessel_step(p, X, a0, a1, n_sub, h, rk4, out):
    y = np.empty(6)
    yt = np.empty(6)
    k1, k2, k3, k4 = np.empty(6), np.empty(6), np.empty(6), np.empty(6)
    hh = 0.5 * h
    h6 = h / 6.0
    for j in range(X.shape[1]):
        # np.minimum(np.maximum(a, lo), hi): the first argument unless the second wins
        t = a0[j]
        t = t if (t >= 0.0 or t != t) else 0.0
        t = t if (t <= 1.0 or t != t) else 1.0
        q = a1[j]
        q = q if (q >= -1.0 or q != q) else -1.0
        q = q if (q <= 1.0 or q != q) else 1.0
        thrust = p[V_THRUST_MAX] * t
        moment = p[V_MOMENT_MAX] * q
        for c in range(6):
            y[c] = X[c, j]
        for _ in range(n_sub):
            _vessel_rhs(p, y, thrust, moment, k1)
            if rk4:
                for c in range(6):
                    yt[c] = y[c] + hh * k1[c]
                _vessel_rhs(p, yt, thrust, moment, k2)
                for c in range(6):
                    yt[c] = y[c] + hh * k2[c]
                _vessel_rhs(p, yt, thrust, moment, k3)
                for c in range(6):
                    yt[c] = y[c] + h * k3[c]
                _vessel_rhs(p, yt, thrust, moment, k4)
                for c in range(6):
                    y[c] = y[c] + h6 * (k1[c] + 2.0 * k2[c] + 2.0 * k3[c] + k4[c])
            else:
                for c in range(6):
                    y[c] = y[c] + h * k1[c]
        for c in range(6):
            out[c, j] = y[c]
        out[2, j] = (y[2] + math.pi) % TWO_PI - math.pi  # colav.geometry.wrap_angle


_vessel_step = _jit(_vessel_step)


def vessel_step(p: np.ndarray, X: np.ndarray, a0, a1, n_sub: int, h: float,
                rk4: bool) -> np.ndarray:
    """``(6, n)`` states after ``n_sub`` integrator steps of ``h`` seconds (RK4 or Euler) of
    :meth:`colav.dynamics.cybership2.VesselModel.step_arrays` for the states ``X`` ``(6, n)``
    and actions ``a0``, ``a1`` ``(n,)``, heading wrapped; ``p`` is the model's parameter
    vector (``VesselModel._kernel_params``)."""
    out = np.empty((6, X.shape[1]))
    c = np.ascontiguousarray
    _vessel_step(p, c(X, float), c(a0, float), c(a1, float), int(n_sub), float(h), bool(rk4),
                 out)
    return out


def _vessel_rows(X, sv, P, Vel, H, body, others, verts, pos, vel, sverts):
    for j in range(sv.shape[0]):
        k = sv[j]
        psi, u, v = X[2, j], X[3, j], X[4, j]
        c, s = math.cos(psi), math.sin(psi)
        P[k, 0], P[k, 1] = X[0, j], X[1, j]
        Vel[k, 0] = u * c - v * s
        Vel[k, 1] = u * s + v * c
        H[k] = psi
    for k in range(H.shape[0]):
        c, s = math.cos(H[k]), math.sin(H[k])
        for q in range(body.shape[1]):
            bx, by = body[k, q, 0], body[k, q, 1]
            verts[k, q, 0] = (c * bx - s * by) + P[k, 0]
            verts[k, q, 1] = (s * bx + c * by) + P[k, 1]
    for j in range(others.shape[0]):
        for q in range(others.shape[1]):
            o = others[j, q]
            pos[j, q, 0], pos[j, q, 1] = P[o, 0], P[o, 1]
            vel[j, q, 0], vel[j, q, 1] = Vel[o, 0], Vel[o, 1]
            for e in range(body.shape[1]):
                sverts[j, q, e, 0], sverts[j, q, e, 1] = verts[o, e, 0], verts[o, e, 1]


_vessel_rows = _jit(_vessel_rows)


def vessel_rows(X, sv, P, Vel, H, body, others, verts, pos, vel, sverts) -> None:
    """The multi-ship core's vessel table and target-ship rows in one pass
    (:meth:`colav.multi.core.MultiShipCore._vessels` for the steered vessels, then
    ``_place``): vessel ``sv[j]`` gets member ``j``'s position, velocity over ground
    (``R(psi) (u, v)``) and heading from ``X`` ``(6, n)``; every vessel's hull ``verts`` ``(V,
    5, 2)`` from ``P``, ``H`` and its scaled outline ``body`` (the arithmetic of
    :attr:`colav.world.obstacles.TargetShips.vertices`); member ``j``'s rows ``pos``, ``vel``,
    ``sverts`` are the vessels ``others[j]``. Every array is written in place."""
    _vessel_rows(np.ascontiguousarray(X, float), sv, P, Vel, H, body, others, verts, pos, vel,
                 sverts)


def _clip(v, lo, hi):
    """numpy's float clip: ``MIN(MAX(v, lo), hi)`` with ``MAX(a, b) = a if isnan(a) or a > b
    else b`` (numpy's ``_NPY_CLIP``; signed zeros and NaN as numpy gives them)."""
    v = v if (v != v or v > lo) else lo
    return v if (v != v or v < hi) else hi


_clip = _jit(_clip)


def _observation(X, cte, he, lhe, sd, sv, lam, p, low, high, out):
    nd = sd.shape[1]
    last = out.shape[1] - 1
    for j in range(out.shape[0]):
        out[j, 0] = np.float32(_clip(X[3, j] / p[0], low[0], high[0]))
        out[j, 1] = np.float32(_clip(X[4, j] / p[0], low[1], high[1]))
        out[j, 2] = np.float32(_clip(X[5, j] / p[1], low[2], high[2]))
        out[j, 3] = np.float32(_clip(cte[j] / p[2], low[3], high[3]))
        out[j, 4] = np.float32(_clip(he[j] / math.pi, low[4], high[4]))
        out[j, 5] = np.float32(_clip(lhe[j] / math.pi, low[5], high[5]))
        for k in range(nd):
            c = 6 + 3 * k
            out[j, c] = np.float32(_clip(1.0 - sd[j, k] / p[3], low[c], high[c]))
            out[j, c + 1] = np.float32(_clip(sv[j, k, 0] / p[4], low[c + 1], high[c + 1]))
            out[j, c + 2] = np.float32(_clip(sv[j, k, 1] / p[4], low[c + 2], high[c + 2]))
        out[j, last] = np.float32(_clip(lam[j], low[last], high[last]))


_observation = _jit(_observation)


def observation(X, nav, sector_distance, sector_velocity, lam, scales, low, high) -> np.ndarray:
    """The env observation ``(n, 7 + 3 D)`` float32 of :meth:`colav.sim.batch.BatchSim.evaluate`
    in one pass: u / U_max, v / U_max, r / r_scale, cte / cte_scale, the heading errors / pi,
    the sector features (:func:`colav.sensing.pipeline.sector_features_batch`), lambda,
    clipped to ``[low, high]`` as ``np.clip`` and cast to float32. ``scales`` = (U_max,
    r_scale, cte_scale, sensor range, velocity scale)."""
    c = np.ascontiguousarray
    n = X.shape[1]
    if low.shape[0] != 7 + 3 * sector_distance.shape[1]:
        raise ValueError(f"observation bounds of length {low.shape[0]} do not fit "
                         f"{sector_distance.shape[1]} sectors")
    out = np.empty((n, low.shape[0]), np.float32)
    _observation(c(X, float), c(nav.cross_track_error, float), c(nav.heading_error, float),
                 c(nav.lookahead_heading_error, float), c(sector_distance, float),
                 c(sector_velocity, float), c(lam, float), c(scales, float), c(low, float),
                 c(high, float), out)
    return out

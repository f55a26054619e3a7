r"""Path-following features of many vessels at once (thesis Eq. 2.2.3-2.2.11, Table 3.3.3).

The one implementation of the navigation features: :func:`colav.guidance.path_following.navigate`
(one vessel) calls :func:`project` with one row, and the batched simulation core
(:mod:`colav.sim.batch`) calls it with one row per env member. Each member has its own path,
given as rows of padded lookup tables (:class:`PathTables`); the arithmetic is that of
:class:`colav.world.path.Path` (windowed closest-point search on the 1 m table, refined on the
two adjacent table segments), elementwise, so a member's features do not depend on the others.
"""

from __future__ import annotations

import numpy as np

from colav import kernels
from colav.geometry import wrap_angle


class PathTables:
    """Padded arc-length lookup tables of ``n`` paths (one row per member).

    Rows are filled with :meth:`set`; the table width grows when a longer path arrives.
    """

    def __init__(self, n: int, width: int = 2):
        self.n = n
        self.x = np.zeros((n, width))
        self.y = np.zeros((n, width))
        self.a = np.zeros((n, width))
        self.ds = np.ones(n)
        self.length = np.ones(n)
        self.last = np.ones(n, np.intp)
        self.end = np.zeros((n, 2))

    @classmethod
    def of(cls, path) -> PathTables:
        """One-row tables viewing ``path``'s arrays (no copy)."""
        t = cls.__new__(cls)
        t.n = 1
        t.x, t.y, t.a = path.x_table[None, :], path.y_table[None, :], path.angle_table[None, :]
        t.ds = np.array([path.ds])
        t.length = np.array([path.length])
        t.last = np.array([path._last], np.intp)
        t.end = np.array([path.end])
        return t

    def set(self, i: int, path) -> None:
        """Store ``path`` (a :class:`~colav.world.path.Path`) in row ``i``."""
        m = len(path.x_table)
        if m > self.x.shape[1]:
            grow = max(m, int(self.x.shape[1] * 1.25))
            for name in ("x", "y", "a"):
                old = getattr(self, name)
                new = np.zeros((self.n, grow))
                new[:, :old.shape[1]] = old
                setattr(self, name, new)
        self.x[i, :m] = path.x_table
        self.y[i, :m] = path.y_table
        self.a[i, :m] = path.angle_table
        self.ds[i] = path.ds
        self.length[i] = path.length
        self.last[i] = path._last
        self.end[i] = path.end


def _locate(t: PathTables, rows, s):
    f = np.minimum(np.maximum(s, 0.0), t.length[rows]) / t.ds[rows]
    i = np.minimum(f.astype(np.intp), t.last[rows] - 1)
    return i, f - i


def interpolate(t: PathTables, rows, s):
    """Path point (north, east) and tangent angle alpha_p [rad] (wrapped to [-pi, pi)) at arc
    lengths ``s`` of the paths ``rows`` (:meth:`colav.world.path.Path.position` and
    :meth:`~colav.world.path.Path.angle`, elementwise)."""
    i, w = _locate(t, rows, s)
    f = rows * t.x.shape[1] + i
    g = f + 1
    xt, yt, at = t.x.reshape(-1), t.y.reshape(-1), t.a.reshape(-1)
    x0, y0, a0 = xt.take(f), yt.take(f), at.take(f)
    return (x0 + w * (xt.take(g) - x0), y0 + w * (yt.take(g) - y0),
            wrap_angle(a0 + w * (at.take(g) - a0)))


def closest(t: PathTables, rows, x, y, s_prev=None, window: float = 300.0):
    """Arc length of the closest table point (Eq. 2.2.7), refined on the adjacent segments
    (:meth:`colav.world.path.Path.closest`, elementwise).

    ``s_prev`` None searches each whole path; otherwise ``[s_prev - window, s_prev + window]``.
    """
    last = t.last[rows]
    ds = t.ds[rows]
    if s_prev is None:
        i0 = np.zeros(len(rows), np.intp)
        i1 = last
    else:
        i0 = np.maximum(0, ((s_prev - window) / ds).astype(np.intp))
        i1 = np.minimum(last, ((s_prev + window) / ds).astype(np.intp) + 1)
    width_ = t.x.shape[1]
    xt, yt = t.x.reshape(-1), t.y.reshape(-1)
    if len(rows) == 1:  # one row: contiguous slices (the same values, no gather)
        r, a, b = int(rows[0]), int(i0[0]), int(i1[0]) + 1
        d = (t.x[r, a:b] - x[0]) ** 2 + (t.y[r, a:b] - y[0]) ** 2
        k = np.argmin(d) + i0
    else:
        width = int((i1 - i0).max()) + 1
        flat = (rows * width_)[:, None] + np.minimum(
            i0[:, None] + np.arange(width)[None, :], i1[:, None])
        xs = xt.take(flat)
        ys = yt.take(flat)
        xs -= x[:, None]
        ys -= y[:, None]
        xs *= xs
        ys *= ys
        xs += ys
        k = np.argmin(xs, axis=1) + i0
    # Refine on the table segments j = k - 1 and j = k (column 0 and 1), the first one that is
    # valid wins unless the second is strictly nearer (Path.closest's order).
    j = k[:, None] + _PAIR
    ok = (j >= 0) & (j < last[:, None])
    f = (rows * width_)[:, None] + np.clip(j, 0, np.maximum(last - 1, 0)[:, None])
    ax, ay = xt.take(f), yt.take(f)
    ex, ey = xt.take(f + 1) - ax, yt.take(f + 1) - ay
    den = ex * ex + ey * ey
    xc, yc = x[:, None], y[:, None]
    w = np.minimum(np.maximum(((xc - ax) * ex + (yc - ay) * ey) / np.where(den == 0, 1.0, den),
                              0.0), 1.0)
    w[den == 0] = 0.0
    px, py = ax + w * ex - xc, ay + w * ey - yc
    d = px * px + py * py
    d[~ok] = np.inf
    second = ok[:, 1] & (d[:, 1] < d[:, 0])
    first = ok[:, 0] & ~second
    return np.where(second, (j[:, 1] + w[:, 1]) * ds,
                    np.where(first, (j[:, 0] + w[:, 0]) * ds, k * ds))


_PAIR = np.array([-1, 0])


class NavArrays:
    """Navigation features of several vessels (arrays, one entry per vessel); the fields of
    :class:`colav.guidance.path_following.NavFeatures`."""

    __slots__ = ("s", "cross_track_error", "heading_error", "lookahead_heading_error",
                 "progress", "goal_distance")

    def __init__(self, s, cte, he, lhe, progress, goal):
        self.s, self.cross_track_error, self.heading_error = s, cte, he
        self.lookahead_heading_error, self.progress, self.goal_distance = lhe, progress, goal


def project(t: PathTables, rows, x, y, psi, s_prev, lookahead: float,
            window: float = 300.0) -> NavArrays:
    """Navigation features of vessels at (x, y) with headings ``psi`` on the paths ``rows``.

    ``s_prev`` None: global search (reset); else the windowed search around it. Runs the
    compiled loop :func:`colav.kernels.project_rows` when numba is available, else
    :func:`project_numpy` (the same results; tested).
    """
    if kernels.ENABLED:
        return NavArrays(*kernels.project_rows(t, rows, x, y, psi, s_prev, lookahead, window))
    return project_numpy(t, rows, x, y, psi, s_prev, lookahead, window)


def project_numpy(t: PathTables, rows, x, y, psi, s_prev, lookahead: float,
                  window: float = 300.0) -> NavArrays:
    """:func:`project` in numpy array calls (the reference; used without numba)."""
    s = closest(t, rows, x, y, s_prev, window)
    s_la = np.minimum(t.length[rows], s + lookahead)
    n = len(rows)
    px, py, pa = interpolate(t, np.concatenate([rows, rows]), np.concatenate([s, s_la]))
    xd, yd, a = px[:n], py[:n], pa[:n]
    xl, yl = px[n:], py[n:]
    eps = -np.sin(a) * (x - xd) + np.cos(a) * (y - yd)
    psi_tilde = wrap_angle(np.arctan2(yl - y, xl - x) - psi)
    psi_la = wrap_angle(pa[n:] - psi)
    end = t.end[rows]
    goal = np.hypot(end[:, 0] - x, end[:, 1] - y)
    return NavArrays(s, eps, psi_tilde, psi_la, s / t.length[rows], goal)

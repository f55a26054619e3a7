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


def positions(t: PathTables, rows, s):
    """Path points (north, east) at arc lengths ``s`` of the paths ``rows``."""
    i, w = _locate(t, rows, s)
    xt, yt = t.x[rows], t.y[rows]
    x0 = np.take_along_axis(xt, i[:, None], 1)[:, 0]
    x1 = np.take_along_axis(xt, i[:, None] + 1, 1)[:, 0]
    y0 = np.take_along_axis(yt, i[:, None], 1)[:, 0]
    y1 = np.take_along_axis(yt, i[:, None] + 1, 1)[:, 0]
    return x0 + w * (x1 - x0), y0 + w * (y1 - y0)


def angles(t: PathTables, rows, s):
    """Tangent angles alpha_p [rad] at arc lengths ``s``, wrapped to [-pi, pi)."""
    i, w = _locate(t, rows, s)
    at = t.a[rows]
    a0 = np.take_along_axis(at, i[:, None], 1)[:, 0]
    a1 = np.take_along_axis(at, i[:, None] + 1, 1)[:, 0]
    return wrap_angle(a0 + w * (a1 - a0))


def closest(t: PathTables, rows, x, y, s_prev=None, window: float = 300.0):
    """Arc length of the closest table point (Eq. 2.2.7), refined on the adjacent segments.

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
    width = int((i1 - i0).max()) + 1
    idx = np.minimum(i0[:, None] + np.arange(width)[None, :], i1[:, None])
    xt, yt = t.x[rows], t.y[rows]
    xs = np.take_along_axis(xt, idx, 1)
    ys = np.take_along_axis(yt, idx, 1)
    k = np.argmin((xs - x[:, None]) ** 2 + (ys - y[:, None]) ** 2, axis=1) + i0
    best_s = k * ds
    best_d = np.full(len(rows), np.inf)
    for j in (k - 1, k):
        ok = (j >= 0) & (j < last)
        jj = np.clip(j, 0, np.maximum(last - 1, 0))
        ax = np.take_along_axis(xt, jj[:, None], 1)[:, 0]
        ay = np.take_along_axis(yt, jj[:, None], 1)[:, 0]
        ex = np.take_along_axis(xt, jj[:, None] + 1, 1)[:, 0] - ax
        ey = np.take_along_axis(yt, jj[:, None] + 1, 1)[:, 0] - ay
        den = ex * ex + ey * ey
        with np.errstate(divide="ignore", invalid="ignore"):
            w = np.where(den == 0, 0.0, np.minimum(np.maximum(
                ((x - ax) * ex + (y - ay) * ey) / den, 0.0), 1.0))
        px, py = ax + w * ex - x, ay + w * ey - y
        d = px * px + py * py
        better = ok & (d < best_d)
        best_d = np.where(better, d, best_d)
        best_s = np.where(better, (j + w) * ds, best_s)
    return best_s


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

    ``s_prev`` None: global search (reset); else the windowed search around it.
    """
    s = closest(t, rows, x, y, s_prev, window)
    xd, yd = positions(t, rows, s)
    a = angles(t, rows, s)
    eps = -np.sin(a) * (x - xd) + np.cos(a) * (y - yd)
    s_la = np.minimum(t.length[rows], s + lookahead)
    xl, yl = positions(t, rows, s_la)
    psi_tilde = wrap_angle(np.arctan2(yl - y, xl - x) - psi)
    psi_la = wrap_angle(angles(t, rows, s_la) - psi)
    end = t.end[rows]
    goal = np.hypot(end[:, 0] - x, end[:, 1] - y)
    return NavArrays(s, eps, psi_tilde, psi_la, s / t.length[rows], goal)

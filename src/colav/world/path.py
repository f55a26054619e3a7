r"""Smooth reference path parameterised by arc length (thesis §2.2.1, Eq. 2.2.6-2.2.11).

Construction
    A shape-preserving cubic Hermite interpolant (PCHIP, ``scipy.interpolate.PchipInterpolator``)
    is fitted to the waypoints against their cumulative chord length. The curve is sampled finely,
    its arc length integrated numerically, and a lookup table at uniform arc-length spacing
    ``ds`` (default 1 m) of position and tangent angle is built (with numba in one compiled
    loop, :func:`colav.kernels.path_tables`: the same values bit for bit, about 4x faster, and a
    training-sea reset builds an 8 km path). All queries interpolate that table, so ``s`` is
    true arc length to within ``O(ds^2 * curvature)``.

Closest point (Eq. 2.2.7)
    :meth:`Path.closest` searches only a window of arc length around a previous estimate, so the
    projection cannot jump to another leg of a path that comes near itself. Without a previous
    estimate it searches globally (used at reset).

Frame: x north, y east (m); the tangent angle :math:`\alpha_p` is clockwise from north.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.interpolate import PchipInterpolator

from colav import kernels
from colav.geometry import wrap_angle


class Path:
    """Arc-length parameterised smooth curve through waypoints.

    Args:
        waypoints: array ``(n, 2)`` of (north, east) in metres, ``n >= 2``; consecutive
            duplicates are not allowed.
        ds: lookup-table spacing [m].
    """

    def __init__(self, waypoints, ds: float = 1.0):
        wp = np.asarray(waypoints, dtype=float)
        if wp.ndim != 2 or wp.shape[1] != 2 or wp.shape[0] < 2:
            raise ValueError(f"waypoints must have shape (n>=2, 2), got {wp.shape}")
        if not np.all(np.isfinite(wp)):
            raise ValueError("waypoints contain NaN or inf")
        chord = np.hypot(*np.diff(wp, axis=0).T)
        if np.any(chord <= 1e-9):
            raise ValueError("consecutive waypoints must differ")
        if ds <= 0:
            raise ValueError("ds must be positive")
        self.waypoints = wp
        if kernels.PATH_ENABLED:
            (self.length, self.ds, self.s_table, self.x_table, self.y_table,
             self.angle_table) = kernels.path_tables(wp, ds)
            n = len(self.s_table)
        else:
            n = self._build_numpy(wp, chord, ds)
        self._last = n - 1

    def _build_numpy(self, wp, chord, ds) -> int:
        """The tables in numpy and scipy: the reference of :func:`colav.kernels.path_tables`
        (used without numba)."""
        c = np.concatenate([[0.0], np.cumsum(chord)])
        # Fine sampling of the chord parameter to integrate arc length.
        n_fine = max(2000, int(c[-1] / (0.25 * ds)) + 1)
        q = np.linspace(0.0, c[-1], n_fine)
        if len(wp) == 2:
            xq = wp[0, 0] + (wp[1, 0] - wp[0, 0]) * q / c[-1]
            yq = wp[0, 1] + (wp[1, 1] - wp[0, 1]) * q / c[-1]
        else:  # one interpolant for both coordinates (the same values as one per column)
            xy = PchipInterpolator(c, wp, axis=0)(q)
            xq, yq = np.ascontiguousarray(xy[:, 0]), np.ascontiguousarray(xy[:, 1])
        s_fine = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(xq), np.diff(yq)))])
        self.length = float(s_fine[-1])
        n = max(2, int(math.ceil(self.length / ds)) + 1)
        self.ds = self.length / (n - 1)
        self.s_table = np.linspace(0.0, self.length, n)
        self.x_table = np.interp(self.s_table, s_fine, xq)
        self.y_table = np.interp(self.s_table, s_fine, yq)
        # Tangent angle from central differences of the table (clockwise from north).
        gx, gy = np.gradient(self.x_table), np.gradient(self.y_table)
        self.angle_table = np.unwrap(np.arctan2(gy, gx))
        return n

    # -- evaluation ---------------------------------------------------------------------------
    def _locate(self, s: float) -> tuple[int, float]:
        f = min(max(s, 0.0), self.length) / self.ds
        i = min(int(f), self._last - 1)
        return i, f - i

    def position(self, s: float) -> tuple[float, float]:
        """Point (north, east) [m] at arc length ``s`` (clamped to [0, length])."""
        i, w = self._locate(s)
        xt, yt = self.x_table, self.y_table
        return (xt[i] + w * (xt[i + 1] - xt[i]), yt[i] + w * (yt[i + 1] - yt[i]))

    def angle(self, s: float) -> float:
        """Tangent angle alpha_p [rad] at ``s`` (Eq. 2.2.10), clockwise from north, in [-pi, pi)."""
        i, w = self._locate(s)
        a = self.angle_table
        val = a[i] + w * (a[i + 1] - a[i])
        return wrap_angle(val)

    def positions(self, s) -> np.ndarray:
        """Vectorised :meth:`position`: array ``(..., 2)``."""
        s = np.clip(np.asarray(s, float), 0.0, self.length)
        return np.stack([np.interp(s, self.s_table, self.x_table),
                         np.interp(s, self.s_table, self.y_table)], axis=-1)

    @property
    def start(self) -> tuple[float, float]:
        return (float(self.x_table[0]), float(self.y_table[0]))

    @property
    def end(self) -> tuple[float, float]:
        return (float(self.x_table[-1]), float(self.y_table[-1]))

    # -- projection ---------------------------------------------------------------------------
    def closest(self, x: float, y: float, s_prev: float | None = None,
                window: float = 300.0) -> float:
        """Arc length of the closest path point to (x, y) (Eq. 2.2.7).

        With ``s_prev`` only ``[s_prev - window, s_prev + window]`` is searched (local minimum
        near the previous estimate); with ``None`` the whole path is searched.
        """
        if s_prev is None:
            i0, i1 = 0, self._last
        else:
            i0 = max(0, int((s_prev - window) / self.ds))
            i1 = min(self._last, int((s_prev + window) / self.ds) + 1)
        xs = self.x_table[i0:i1 + 1]
        ys = self.y_table[i0:i1 + 1]
        k = int(np.argmin((xs - x) ** 2 + (ys - y) ** 2)) + i0
        # Refine on the two table segments adjacent to the best vertex.
        best_s, best_d = k * self.ds, math.inf
        for j in (k - 1, k):
            if j < 0 or j >= self._last:
                continue
            ax, ay = self.x_table[j], self.y_table[j]
            ex, ey = self.x_table[j + 1] - ax, self.y_table[j + 1] - ay
            den = ex * ex + ey * ey
            w = 0.0 if den == 0 else min(max(((x - ax) * ex + (y - ay) * ey) / den, 0.0), 1.0)
            px, py = ax + w * ex - x, ay + w * ey - y
            d = px * px + py * py
            if d < best_d:
                best_d, best_s = d, (j + w) * self.ds
        return float(best_s)

    def cross_track_error(self, x: float, y: float, s: float) -> float:
        """Signed cross-track error [m] at the path point ``s`` (Eq. 2.2.3, y-component).

        ``eps = -sin(a) (x - x_d) + cos(a) (y - y_d)``: **positive when the vessel is to the
        right (starboard side, looking along the path) of the path**.
        """
        xd, yd = self.position(s)
        a = self.angle(s)
        return -math.sin(a) * (x - xd) + math.cos(a) * (y - yd)


def random_training_path(rng: np.random.Generator, length: float = 8000.0,
                         lateral_std: float = 0.1) -> Path:
    """Random smooth path of roughly ``length`` metres (training scenario).

    Modelled on the predecessor's ``RandomCurveThroughOrigin`` (gym-auv,
    ``gym_auv/objects/path.py``) with its bugs
    removed: the start point lies at ``length/2`` from the origin in a uniformly random direction
    and the end point opposite it; 1-4 interior waypoints are spaced evenly on that chord and
    displaced perpendicular to it by ``N(0, (lateral_std * length)^2)``. All draws come from ``rng``.
    """
    phi = rng.uniform(-math.pi, math.pi)
    n_interior = int(rng.integers(1, 5))
    d = np.array([math.cos(phi), math.sin(phi)])
    normal = np.array([-d[1], d[0]])
    frac = np.linspace(-0.5, 0.5, n_interior + 2)
    offsets = np.concatenate([[0.0], rng.normal(0.0, lateral_std * length, n_interior), [0.0]])
    wp = frac[:, None] * length * d[None, :] + offsets[:, None] * normal[None, :]
    return Path(wp)

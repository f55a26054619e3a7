r"""Vectorised ray casting for the rangefinder suite (thesis §3.3.1.2).

Rays
    ``N`` rays uniform around the hull. Ray ``i`` has body-frame bearing
    :math:`\theta_i = -\pi + (i + \tfrac12)\,2\pi/N` (positive to starboard): index 0 points just
    port of astern, ``N/2 - 1`` and ``N/2`` lie half a step either side of the bow, and the set is
    mirror-symmetric (ray ``i`` mirrors ray ``N-1-i``). With N = 180 the rays sit at ±1°, ±3°, …

Algorithm (no Python loop over rays or over obstacles of one kind)
    1. Cull obstacles whose bounding circle lies beyond the range ``S_r``.
    2. For every remaining obstacle (circle or polygon edge) compute the angular interval it
       subtends from the own ship and expand it into the (obstacle, ray) pairs whose ray lies in
       that interval (``np.repeat`` on the per-obstacle ray counts). A distant obstacle thus costs
       a few pairs, not ``N``.
    3. Intersect each pair analytically (ray–circle quadratic, ray–segment cross products).
    4. Reduce to the nearest hit per ray with ``np.minimum.at``; the hit obstacle's velocity and
       kind are taken from the winning pair.

Distances are measured from the own ship's reference point (the centre of its hull) and lie in
``[0, S_r]``; ``S_r`` means no return.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class SensorConfig:
    """Rangefinder suite configuration."""

    n_rays: int = 180
    """Number of rays N, uniform around the hull [-]. Source: thesis Table 3.3.2."""
    range: float = 1500.0
    """Sensor range S_r [m]. Source: thesis Table 3.3.2 (1.5 km)."""
    n_sectors: int = 9
    """Number of sectors D [-]. Source: thesis Table 3.3.2 and Eq. 3.3.2."""
    gamma_c: float = 10.0
    """Logistic partition steepness gamma_C of Eq. 3.3.2 [-]. Source: the caption's 0.13 is a typo
    (it puts nearly all rays in one sector); 10 reproduces Fig. 3.3.1 and matches the
    predecessor's sector sizes (anchor §3.3). See docs/sensing.md."""
    feasibility_width: float = 25.1
    """Width W that an opening must exceed in feasibility pooling [m]. Source: thesis App. A names
    the vessel width; the author's gym-auv fork used 2 x 1.255 units = 25.1 m (anchor §3.4). The
    physical 2.9 m beam would make pooling inert (one 2-degree ray gap is 3.5 m wide at 100 m)."""
    velocity_scale: float = 15.0
    """Sector velocities are divided by this and clipped to [-1, 1] in the observation [m/s].
    Source: colav choice; target ships sail at most about 12 m/s."""

    def __post_init__(self):
        if self.n_rays < 4 or self.n_rays % 2:
            raise ValueError("n_rays must be an even number >= 4 (mirror symmetry)")
        if not 1 <= self.n_sectors <= self.n_rays:
            raise ValueError("n_sectors must be in [1, n_rays]")
        for name in ("range", "gamma_c", "feasibility_width", "velocity_scale"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"SensorConfig.{name} must be positive, got {v!r}")


def ray_angles(n_rays: int) -> np.ndarray:
    """Body-frame bearings of the rays [rad], positive to starboard, ascending."""
    step = 2.0 * math.pi / n_rays
    return -math.pi + (np.arange(n_rays) + 0.5) * step


@dataclass
class RayScan:
    """Result of one scan. All arrays have length ``N`` (one entry per ray)."""

    distance: np.ndarray
    """Distance to the nearest return [m], ``S_r`` if none."""
    velocity: np.ndarray
    """World-frame velocity ``(N, 2)`` (north, east) of the obstacle hit [m/s]; 0 if none/static."""
    moving: np.ndarray
    """True where the nearest return is a target ship."""
    static: np.ndarray
    """True where the nearest return is a static obstacle."""
    target: np.ndarray
    """Index of the target ship hit (-1 if the return is static or absent)."""


def _expand_pairs(lo: np.ndarray, hi: np.ndarray, n_rays: int):
    """(owner, ray) pairs for integer ray-index intervals [lo, hi] (inclusive, may wrap)."""
    counts = np.maximum(hi - lo + 1, 0)
    total = int(counts.sum())
    if total == 0:
        empty = np.zeros(0, dtype=np.intp)
        return empty, empty
    owner = np.repeat(np.arange(len(lo)), counts)
    first = np.cumsum(counts) - counts
    ray = (np.repeat(lo, counts) + (np.arange(total) - np.repeat(first, counts))) % n_rays
    return owner, ray


def cast_rays(
    x: float,
    y: float,
    psi: float,
    n_rays: int,
    max_range: float,
    circle_centers: np.ndarray | None = None,
    circle_radii: np.ndarray | None = None,
    seg_a: np.ndarray | None = None,
    seg_b: np.ndarray | None = None,
    seg_velocity: np.ndarray | None = None,
    seg_target: np.ndarray | None = None,
) -> RayScan:
    """Cast ``n_rays`` rays from (x, y) with heading ``psi`` against circles and segments.

    Args:
        circle_centers, circle_radii: static circles ``(k, 2)``, ``(k,)``.
        seg_a, seg_b: segment endpoints ``(m, 2)`` (polygon edges: target-ship hulls, land).
        seg_velocity: world velocity ``(m, 2)`` of each segment's owner (0 for land).
        seg_target: target-ship index of each segment's owner, ``-1`` for static segments.

    Returns a :class:`RayScan`.
    """
    step = 2.0 * math.pi / n_rays
    theta0 = -math.pi + 0.5 * step  # body bearing of ray 0
    inv_step = 1.0 / step
    dist = np.full(n_rays, max_range)
    velocity = np.zeros((n_rays, 2))
    moving = np.zeros(n_rays, bool)
    static = np.zeros(n_rays, bool)
    target = np.full(n_rays, -1, dtype=np.intp)
    pair_ray, pair_t, pair_owner_kind = [], [], []  # kind: 0 circle, 1 segment

    if circle_centers is not None and len(circle_centers):
        dx = circle_centers[:, 0] - x
        dy = circle_centers[:, 1] - y
        d = np.hypot(dx, dy)
        keep = np.flatnonzero(d - circle_radii < max_range)
        if keep.size:
            dx, dy, d, rad = dx[keep], dy[keep], d[keep], circle_radii[keep]
            inside = d <= rad
            half = np.where(inside, math.pi, np.arcsin(np.minimum(rad / np.maximum(d, 1e-12), 1.0)))
            centre = np.arctan2(dy, dx) - psi
            lo = np.ceil((centre - half - theta0) * inv_step).astype(np.intp)
            hi = np.floor((centre + half - theta0) * inv_step).astype(np.intp)
            hi = np.minimum(hi, lo + n_rays - 1)
            owner, ray = _expand_pairs(lo, hi, n_rays)
            if ray.size:
                phi = theta0 + ray * step + psi
                c, s = np.cos(phi), np.sin(phi)
                b = dx[owner] * c + dy[owner] * s
                disc = b * b - (d[owner] ** 2 - rad[owner] ** 2)
                root = np.sqrt(np.maximum(disc, 0.0))
                t = np.where(inside[owner], 0.0, b - root)
                ok = (disc >= 0.0) & (t >= 0.0) & (t < max_range)
                pair_ray.append(ray[ok])
                pair_t.append(t[ok])
                pair_owner_kind.append(np.full(int(ok.sum()), -1, dtype=np.intp))

    seg_pairs = None
    if seg_a is not None and len(seg_a):
        ax, ay = seg_a[:, 0] - x, seg_a[:, 1] - y
        bx, by = seg_b[:, 0] - x, seg_b[:, 1] - y
        ex, ey = bx - ax, by - ay
        mid = np.hypot(0.5 * (ax + bx), 0.5 * (ay + by))
        keep = np.flatnonzero(mid - 0.5 * np.hypot(ex, ey) < max_range)
        if keep.size:
            ax, ay, bx, by, ex, ey = ax[keep], ay[keep], bx[keep], by[keep], ex[keep], ey[keep]
            ang_a = np.arctan2(ay, ax) - psi
            delta = np.arctan2(ax * by - ay * bx, ax * bx + ay * by)  # signed angle a -> b
            start = np.where(delta >= 0.0, ang_a, ang_a + delta)
            lo = np.ceil((start - theta0) * inv_step - 1e-9).astype(np.intp)
            hi = np.floor((start + np.abs(delta) - theta0) * inv_step + 1e-9).astype(np.intp)
            owner, ray = _expand_pairs(lo, hi, n_rays)
            if ray.size:
                phi = theta0 + ray * step + psi
                c, s = np.cos(phi), np.sin(phi)
                exo, eyo, axo, ayo = ex[owner], ey[owner], ax[owner], ay[owner]
                den = c * eyo - s * exo                      # cross(ray_dir, e)
                with np.errstate(divide="ignore", invalid="ignore"):
                    t = (axo * eyo - ayo * exo) / den        # cross(a, e) / cross(r, e)
                    u = (axo * s - ayo * c) / den            # cross(a, r) / cross(r, e)
                ok = (np.abs(den) > 1e-12) & (t >= 0.0) & (t < max_range) & (u >= -1e-9) \
                    & (u <= 1.0 + 1e-9)
                pair_ray.append(ray[ok])
                pair_t.append(t[ok])
                pair_owner_kind.append(keep[owner[ok]])
                seg_pairs = True

    if pair_ray:
        rays = np.concatenate(pair_ray) if len(pair_ray) > 1 else pair_ray[0]
        ts = np.concatenate(pair_t) if len(pair_t) > 1 else pair_t[0]
        owners = np.concatenate(pair_owner_kind) if len(pair_owner_kind) > 1 \
            else pair_owner_kind[0]
        if rays.size:
            np.minimum.at(dist, rays, ts)
            win = ts <= dist[rays]
            wr, wo = rays[win], owners[win]
            is_seg = wo >= 0
            static[wr[~is_seg]] = True
            if seg_pairs:
                sr, so = wr[is_seg], wo[is_seg]
                tgt = seg_target[so] if seg_target is not None else np.full(len(so), -1)
                mv = tgt >= 0
                static[sr[~mv]] = True
                moving[sr[mv]] = True
                target[sr[mv]] = tgt[mv]
                if seg_velocity is not None:
                    velocity[sr] = seg_velocity[so]
                # A ray can tie between a static and a moving return; moving wins.
                static &= ~moving
    return RayScan(dist, velocity, moving, static, target)

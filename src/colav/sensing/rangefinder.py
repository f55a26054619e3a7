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

from colav.config import ConfigError, check_choice, check_range

SENSOR_RANGE = 1500.0
"""Default sensor range S_r [m] (thesis Table 3.3.2, 1.5 km): the one source of every default
that equals the sensor range (``SensorConfig.range``, the observation's cross-track scale, the
encounters' start range, ...)."""


@dataclass(frozen=True)
class SensorConfig:
    """Rangefinder suite configuration."""

    n_rays: int = 180
    """Number of rays N, uniform around the hull [-]. Source: thesis Table 3.3.2."""
    range: float = SENSOR_RANGE
    """Sensor range S_r [m]. Source: thesis Table 3.3.2 (1.5 km)."""
    n_sectors: int = 9
    """Number of sectors D [-]. Source: thesis Table 3.3.2 and Eq. 3.3.2."""
    gamma_c: float = 10.0
    """Logistic partition steepness gamma_C of Eq. 3.3.2 [-]. Source: the caption's 0.13 is a typo
    (with the printed, un-normalised formula it leaves sectors empty; with ours it gives a
    uniform partition, not the bow-dense one of Fig. 3.3.1); 10 reproduces Fig. 3.3.1 and the
    predecessor's sector sizes (gym-auv ``gym_auv/objects/vessel.py``). See docs/sensing.md."""
    feasibility_width: float = 25.1
    """Width W that an opening must exceed in feasibility pooling [m]. Source: thesis App. A names
    the vessel width; the author's gym-auv fork (github.com/amalih/gym-auv) used
    2 x 1.255 units = 25.1 m. The
    physical 2.9 m beam would make pooling inert (one 2-degree ray gap is 3.5 m wide at 100 m)."""
    moving_pooling: str = "nearest"
    """How a sector pools target-ship returns [-]: "nearest" (the nearest ship return caps the
    feasibility-pooled distance) or "feasibility" (thesis App. A for every return). Source:
    colav choice, see SectorPooler and docs/sensing.md: with "feasibility" a ship in a wide
    sector stays invisible until seconds before contact."""
    velocity_scale: float = 15.0
    """Sector velocities are divided by this and clipped to [-1, 1] in the observation [m/s].
    Source: colav choice; target ships sail at most about 12 m/s."""

    def __post_init__(self):
        own = "SensorConfig"
        check_range(own, "n_rays", self.n_rays, 4, 3600, integer=True)
        if self.n_rays % 2:
            raise ConfigError(f"SensorConfig.n_rays must be an even integer in [4, 3600] "
                              f"(mirror symmetry), got {self.n_rays!r}")
        check_range(own, "n_sectors", self.n_sectors, 1, self.n_rays, integer=True)
        check_range(own, "range", self.range, 0.0, 1e5, low_open=True, unit="m")
        check_range(own, "gamma_c", self.gamma_c, 0.0, 1000.0, low_open=True)
        check_range(own, "feasibility_width", self.feasibility_width, 0.0, 1e4, low_open=True,
                    unit="m")
        check_choice(own, "moving_pooling", self.moving_pooling, ("nearest", "feasibility"))
        check_range(own, "velocity_scale", self.velocity_scale, 0.0, 1000.0, low_open=True,
                    unit="m/s")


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
    shift = lo - (np.cumsum(counts) - counts)
    return owner, (np.arange(total) + shift[owner]) % n_rays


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
    dist = np.full(n_rays, float(max_range))
    velocity = np.zeros((n_rays, 2))
    moving = np.zeros(n_rays, bool)
    static = np.zeros(n_rays, bool)
    target = np.full(n_rays, -1, dtype=np.intp)

    # 1. Range culling and angular interval [lo, hi] (ray indices) of every obstacle.
    los, his = [], []
    n_circ = 0
    if circle_centers is not None and len(circle_centers):
        cdx = circle_centers[:, 0] - x
        cdy = circle_centers[:, 1] - y
        cd = np.hypot(cdx, cdy)
        ck = np.flatnonzero(cd - circle_radii < max_range)
        if ck.size:
            cdx, cdy, cd, rad = cdx[ck], cdy[ck], cd[ck], circle_radii[ck]
            inside = cd <= rad
            half = np.where(inside, math.pi,
                            np.arcsin(np.minimum(rad / np.maximum(cd, 1e-12), 1.0)))
            centre = np.arctan2(cdy, cdx) - psi - theta0
            lo = np.ceil((centre - half) * inv_step).astype(np.intp)
            los.append(lo)
            his.append(np.minimum(np.floor((centre + half) * inv_step).astype(np.intp),
                                  lo + n_rays - 1))
            n_circ = ck.size
    n_seg = 0
    if seg_a is not None and len(seg_a):
        ax, ay = seg_a[:, 0] - x, seg_a[:, 1] - y
        bx, by = seg_b[:, 0] - x, seg_b[:, 1] - y
        ex, ey = bx - ax, by - ay
        mid = np.hypot(0.5 * (ax + bx), 0.5 * (ay + by))
        sk = np.flatnonzero(mid - 0.5 * np.hypot(ex, ey) < max_range)
        if sk.size:
            ax, ay, bx, by, ex, ey = ax[sk], ay[sk], bx[sk], by[sk], ex[sk], ey[sk]
            ang_a = np.arctan2(ay, ax) - psi - theta0
            delta = np.arctan2(ax * by - ay * bx, ax * bx + ay * by)  # signed angle a -> b
            first = np.where(delta >= 0.0, ang_a, ang_a + delta)
            los.append(np.ceil(first * inv_step - 1e-9).astype(np.intp))
            his.append(np.floor((first + np.abs(delta)) * inv_step + 1e-9).astype(np.intp))
            n_seg = sk.size
    if not los:
        return RayScan(dist, velocity, moving, static, target)

    # 2. One expansion into (obstacle, ray) pairs for circles and segments together.
    lo = los[0] if len(los) == 1 else np.concatenate(los)
    hi = his[0] if len(his) == 1 else np.concatenate(his)
    owner, ray = _expand_pairs(lo, hi, n_rays)
    if ray.size == 0:
        return RayScan(dist, velocity, moving, static, target)
    phi = theta0 + psi + ray * step
    c, s = np.cos(phi), np.sin(phi)
    t = np.full(ray.size, np.inf)

    # 3. Analytic intersections.
    is_circ = owner < n_circ
    if n_circ:
        ci = np.flatnonzero(is_circ)
        o = owner[ci]
        bproj = cdx[o] * c[ci] + cdy[o] * s[ci]
        disc = bproj * bproj - (cd[o] ** 2 - rad[o] ** 2)
        tc = np.where(inside[o], 0.0, bproj - np.sqrt(np.maximum(disc, 0.0)))
        t[ci] = np.where((disc >= 0.0) & (tc >= 0.0), tc, np.inf)
    if n_seg:
        si = np.flatnonzero(~is_circ) if n_circ else np.arange(ray.size)
        o = owner[si] - n_circ
        cs, ss = c[si], s[si]
        exo, eyo, axo, ayo = ex[o], ey[o], ax[o], ay[o]
        den = cs * eyo - ss * exo                        # cross(ray_dir, e)
        with np.errstate(divide="ignore", invalid="ignore"):
            ts = (axo * eyo - ayo * exo) / den           # cross(a, e) / cross(r, e)
            us = (axo * ss - ayo * cs) / den             # cross(a, r) / cross(r, e)
        ok = (np.abs(den) > 1e-12) & (ts >= 0.0) & (us >= -1e-9) & (us <= 1.0 + 1e-9)
        t[si] = np.where(ok, ts, np.inf)

    # 4. Nearest return per ray; attributes from the winning pair.
    hit = t < max_range
    ray, t, owner = ray[hit], t[hit], owner[hit]
    if ray.size == 0:
        return RayScan(dist, velocity, moving, static, target)
    np.minimum.at(dist, ray, t)
    win = t <= dist[ray]
    wr, wo = ray[win], owner[win]
    seg_win = wo >= n_circ
    static[wr[~seg_win]] = True
    if n_seg and np.any(seg_win):
        sr = wr[seg_win]
        so = sk[wo[seg_win] - n_circ]
        tgt = seg_target[so] if seg_target is not None else np.full(len(so), -1)
        mv = tgt >= 0
        static[sr[~mv]] = True
        moving[sr[mv]] = True
        target[sr[mv]] = tgt[mv]
        if seg_velocity is not None:
            velocity[sr[mv]] = seg_velocity[so[mv]]
        static &= ~moving  # a ray tying between a static and a moving return counts as moving
    return RayScan(dist, velocity, moving, static, target)

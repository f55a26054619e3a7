r"""Vectorised ray casting for the rangefinder suite (thesis §3.3.1.2).

Rays
    ``N`` rays uniform around the hull. Ray ``i`` has body-frame bearing
    :math:`\theta_i = -\pi + (i + \tfrac12)\,2\pi/N` (positive to starboard): index 0 points just
    port of astern, ``N/2 - 1`` and ``N/2`` lie half a step either side of the bow, and the set is
    mirror-symmetric (ray ``i`` mirrors ray ``N-1-i``). With N = 180 the rays sit at ±1°, ±3°, …

Algorithm (no Python loop over rays, obstacles or own ships)
    :func:`cast_rays_batch_numpy` scans from ``N`` own ships ("members") at once, each
    obstacle tagged with its member; :func:`cast_rays` is the one-member call of
    :func:`cast_rays_batch`.

    1. Cull obstacles whose bounding circle lies beyond the range ``S_r`` from their member.
    2. For every remaining obstacle (circle or polygon edge) compute the angular interval it
       subtends from its member and expand it into the (member, obstacle, ray) pairs whose ray
       lies in that interval (``np.repeat`` on the per-obstacle ray counts). A distant obstacle
       thus costs a few pairs, not ``N``.
    3. Intersect each pair analytically (ray–circle quadratic, ray–segment cross products).
    4. Reduce to the nearest hit per (member, ray) with ``np.minimum.at`` on a flat
       ``member * R + ray`` key; a target ship's velocity and index are taken from the winning
       pair (ties: a ship beats a static return, the later of two ships in the member's own
       obstacle order wins). Each member's row is therefore bit for bit its one-member scan.

With numba (:data:`colav.kernels.ENABLED`) :func:`cast_rays_batch` runs the same arithmetic as
a compiled per-member loop instead (:func:`colav.sensing._kernels.cast_rays`: each member's
obstacles, each obstacle's ray interval, a running nearest return per ray, no pair arrays);
:func:`cast_rays_batch_numpy` above is the reference and gives the same results bit for bit.

Distances are measured from the own ship's reference point (the centre of its hull) and lie in
``[0, S_r]``; ``S_r`` means no return.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from colav.config import ConfigError, check_choice, check_range
from colav.sensing import _kernels as _K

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


@dataclass
class BatchScan:
    """Scans of ``N`` own ships ("members") at once; row ``i`` is member ``i``'s :class:`RayScan`.

    Arrays have shape ``(N, R)`` (``(N, R, 2)`` for the velocity), ``R`` the number of rays.
    """

    distance: np.ndarray
    """Distance to the nearest return [m], ``S_r`` if none."""
    velocity: np.ndarray
    """World-frame velocity (north, east) of the obstacle hit [m/s]; 0 if none/static."""
    moving: np.ndarray
    """True where the nearest return is a target ship."""
    static: np.ndarray
    """True where the nearest return is a static obstacle."""
    target: np.ndarray
    """Member-local index of the target ship hit (-1 if the return is static or absent)."""

    def __len__(self) -> int:
        return len(self.distance)

    def member(self, i: int) -> RayScan:
        """Member ``i``'s scan (views of row ``i``)."""
        return RayScan(self.distance[i], self.velocity[i], self.moving[i], self.static[i],
                       self.target[i])


_PREFILTER_MIN = 128
"""From this many obstacles on, range culling runs a cheap superset test first and the exact
test (with ``hypot``) only on what passes it; the culled set is the same."""


def _members(member, count: int, n: int, name: str):
    """Validated member index array of ``count`` obstacles, or None (all belong to member 0)."""
    if member is None:
        if n != 1:
            raise ValueError(f"{name} is required when more than one own ship is cast")
        return None
    member = np.asarray(member, dtype=np.intp)
    if member.shape != (count,):
        raise ValueError(f"{name} must have shape ({count},), got {member.shape}")
    if count and (member.min() < 0 or member.max() >= n):
        raise ValueError(f"{name} values must lie in [0, {n})")
    return member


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

    Returns a :class:`RayScan`: member 0 of :func:`cast_rays_batch` with one own ship.
    """
    return cast_rays_batch((x,), (y,), (psi,), n_rays, max_range, circle_centers, circle_radii,
                           None, seg_a, seg_b, seg_velocity, seg_target, None).member(0)


def cast_rays_batch(
    x: np.ndarray,
    y: np.ndarray,
    psi: np.ndarray,
    n_rays: int,
    max_range: float,
    circle_centers: np.ndarray | None = None,
    circle_radii: np.ndarray | None = None,
    circle_member: np.ndarray | None = None,
    seg_a: np.ndarray | None = None,
    seg_b: np.ndarray | None = None,
    seg_velocity: np.ndarray | None = None,
    seg_target: np.ndarray | None = None,
    seg_member: np.ndarray | None = None,
) -> BatchScan:
    """Cast ``n_rays`` rays from each of ``N`` own ships at once (no Python loop over them).

    Args:
        x, y, psi: own poses ``(N,)``.
        circle_centers, circle_radii: static circles ``(C, 2)``, ``(C,)`` of all members.
        circle_member: member of each circle ``(C,)``, values in ``[0, N)`` (may be None when
            ``N = 1``).
        seg_a, seg_b: segment endpoints ``(S, 2)`` of all members (target-ship hulls, land).
        seg_velocity: world velocity ``(S, 2)`` of each segment's owner (0 for land).
        seg_target: member-local target-ship index of each segment's owner, ``-1`` for static
            segments.
        seg_member: member of each segment ``(S,)`` (may be None when ``N = 1``).

    Member ``i``'s row equals, bit for bit, this function called with ``N = 1`` on member
    ``i``'s obstacles alone (in their relative order). With numba (:data:`colav.kernels.ENABLED`)
    this runs the compiled per-member loop :func:`colav.sensing._kernels.cast_rays`, else
    :func:`cast_rays_batch_numpy`, the reference; both give the same results bit for bit.

    Returns a :class:`BatchScan`.
    """
    if not _K.ENABLED:
        return cast_rays_batch_numpy(x, y, psi, n_rays, max_range, circle_centers,
                                     circle_radii, circle_member, seg_a, seg_b, seg_velocity,
                                     seg_target, seg_member)
    x = np.ascontiguousarray(x, dtype=float).reshape(-1)
    y = np.ascontiguousarray(y, dtype=float).reshape(-1)
    psi = np.ascontiguousarray(psi, dtype=float).reshape(-1)
    n = x.size
    if y.shape != (n,) or psi.shape != (n,):
        raise ValueError("x, y and psi must have the same length")
    if circle_centers is not None and len(circle_centers):
        circle_member = _members(circle_member, len(circle_centers), n, "circle_member")
    if seg_a is not None and len(seg_a):
        seg_member = _members(seg_member, len(seg_a), n, "seg_member")
    return BatchScan(*_K.cast_rays(x, y, psi, n_rays, max_range, circle_centers, circle_radii,
                                   circle_member, seg_a, seg_b, seg_velocity, seg_target,
                                   seg_member))


def cast_rays_batch_numpy(
    x: np.ndarray,
    y: np.ndarray,
    psi: np.ndarray,
    n_rays: int,
    max_range: float,
    circle_centers: np.ndarray | None = None,
    circle_radii: np.ndarray | None = None,
    circle_member: np.ndarray | None = None,
    seg_a: np.ndarray | None = None,
    seg_b: np.ndarray | None = None,
    seg_velocity: np.ndarray | None = None,
    seg_target: np.ndarray | None = None,
    seg_member: np.ndarray | None = None,
) -> BatchScan:
    """:func:`cast_rays_batch` in numpy (the reference; what runs without numba): no Python
    loop over members, obstacles or rays.

    Args:
        x, y, psi: own poses ``(N,)``.
        circle_centers, circle_radii: static circles ``(C, 2)``, ``(C,)`` of all members.
        circle_member: member of each circle ``(C,)``, values in ``[0, N)`` (may be None when
            ``N = 1``).
        seg_a, seg_b: segment endpoints ``(S, 2)`` of all members (target-ship hulls, land).
        seg_velocity: world velocity ``(S, 2)`` of each segment's owner (0 for land).
        seg_target: member-local target-ship index of each segment's owner, ``-1`` for static
            segments.
        seg_member: member of each segment ``(S,)`` (may be None when ``N = 1``).

    Member ``i``'s row equals, bit for bit, this function called with ``N = 1`` on member
    ``i``'s obstacles alone (in their relative order): every step is elementwise per obstacle
    or per (member, obstacle, ray) pair, and rays are reduced per (member, ray) key; ties
    between pairs are broken by pair order, which within a member is that member's own.

    Returns a :class:`BatchScan`.
    """
    x = np.asarray(x, dtype=float).reshape(-1)
    y = np.asarray(y, dtype=float).reshape(-1)
    psi = np.asarray(psi, dtype=float).reshape(-1)
    n = x.size
    if y.shape != (n,) or psi.shape != (n,):
        raise ValueError("x, y and psi must have the same length")
    step = 2.0 * math.pi / n_rays
    theta0 = -math.pi + 0.5 * step  # body bearing of ray 0
    inv_step = 1.0 / step
    max_range = float(max_range)
    size = n * n_rays
    dist = np.empty(size)
    dist.fill(max_range)
    moving = np.zeros(size, bool)
    target = np.empty(size, dtype=np.intp)
    target.fill(-1)
    velocity = np.zeros((size, 2))

    def result(any_moving: bool = False) -> BatchScan:
        static = dist < max_range   # every return is a target ship's or a static one
        if any_moving:
            static[moving] = False
        return BatchScan(dist.reshape(n, n_rays), velocity.reshape(n, n_rays, 2),
                         moving.reshape(n, n_rays), static.reshape(n, n_rays),
                         target.reshape(n, n_rays))

    # Own positions: broadcast as one row when no member arrays are given (N = 1), else
    # gathered per obstacle; the float64 arithmetic is the same.
    xy = np.array((x, y)).T

    # 1. Range culling and angular interval [lo, hi] (ray indices) of every obstacle.
    los, his, mems = [], [], []
    n_circ = 0
    if circle_centers is not None and len(circle_centers):
        cm = _members(circle_member, len(circle_centers), n, "circle_member")
        rel = circle_centers - (xy if cm is None else xy.take(cm, axis=0))
        if len(rel) >= _PREFILTER_MIN:
            # Superset of the exact test below (hypot(d) - r < S_r), without hypot: squares
            # with a margin far above their rounding error (coordinates below 1e150).
            reach = (np.maximum(circle_radii, 0.0) + max_range) * (1.0 + 1e-9) + 1e-9
            sq = rel * rel
            ck = (sq[:, 0] + sq[:, 1] < reach * reach).nonzero()[0]
            rel, rad = rel.take(ck, axis=0), circle_radii[ck]
            cd = np.hypot(rel[:, 0], rel[:, 1])
            keep = (cd - rad < max_range).nonzero()[0]
            ck = ck[keep]
        else:
            cd = np.hypot(rel[:, 0], rel[:, 1])
            keep = ck = (cd - circle_radii < max_range).nonzero()[0]
            rad = circle_radii
        if ck.size:
            rel, cd, rad = rel.take(keep, axis=0), cd[keep], rad[keep]
            cdx, cdy = rel[:, 0], rel[:, 1]
            inside = cd <= rad
            half = np.where(inside, math.pi,
                            np.arcsin(np.minimum(rad / np.maximum(cd, 1e-12), 1.0)))
            if cm is None:
                centre = np.arctan2(cdy, cdx) - psi[0] - theta0
            else:
                mems.append(cm[ck])
                centre = np.arctan2(cdy, cdx) - psi[mems[-1]] - theta0
            lo = np.ceil((centre - half) * inv_step).astype(np.intp)
            los.append(lo)
            his.append(np.minimum(np.floor((centre + half) * inv_step).astype(np.intp),
                                  lo + (n_rays - 1)))
            cq = cd ** 2 - rad ** 2
            n_circ = ck.size
    if seg_a is not None and len(seg_a):
        sm = _members(seg_member, len(seg_a), n, "seg_member")
        xys = xy if sm is None else xy.take(sm, axis=0)
        ra = seg_a - xys                                # endpoints relative to the own ship
        rb = np.subtract(seg_b, xys, out=xys) if sm is not None else seg_b - xys
        e = rb - ra
        mc = ra + rb                                    # centre
        mc *= 0.5
        if len(mc) >= _PREFILTER_MIN:
            # Superset of the exact test below (hypot(c) - hypot(e) / 2 < S_r), without
            # hypot: |ex| + |ey| >= hypot(e), squares with a margin far above their rounding
            # error (coordinates below 1e150). In place: fewer large temporaries.
            sq = np.abs(e)
            reach = sq[:, 0] + sq[:, 1]
            reach *= 0.5
            reach += max_range
            reach *= 1.0 + 1e-9
            reach += 1e-9
            reach *= reach
            np.multiply(mc, mc, out=sq)
            d2 = sq[:, 0] + sq[:, 1]
            sk = (d2 < reach).nonzero()[0]
            mc, ec = mc.take(sk, axis=0), e.take(sk, axis=0)
            sk = sk[(np.hypot(mc[:, 0], mc[:, 1]) - 0.5 * np.hypot(ec[:, 0], ec[:, 1])
                     < max_range).nonzero()[0]]
        else:
            sk = (np.hypot(mc[:, 0], mc[:, 1]) - 0.5 * np.hypot(e[:, 0], e[:, 1])
                  < max_range).nonzero()[0]
        if sk.size:
            if sk.size < len(seg_a):
                ra, rb, e = ra.take(sk, axis=0), rb.take(sk, axis=0), e.take(sk, axis=0)
            ax, ay, bx, by, ex, ey = ra[:, 0], ra[:, 1], rb[:, 0], rb[:, 1], e[:, 0], e[:, 1]
            if sm is None:
                ang_a = np.arctan2(ay, ax) - psi[0] - theta0
            else:
                mems.append(sm[sk])
                ang_a = np.arctan2(ay, ax) - psi[mems[-1]] - theta0
            delta = np.arctan2(ax * by - ay * bx, ax * bx + ay * by)  # signed angle a -> b
            first = np.where(delta >= 0.0, ang_a, ang_a + delta)
            los.append(np.ceil(first * inv_step - 1e-9).astype(np.intp))
            his.append(np.floor((first + np.abs(delta)) * inv_step + 1e-9).astype(np.intp))
            snum = ax * ey - ay * ex                      # cross(a, e)
    if not los:
        return result()

    # 2. One expansion into (member, obstacle, ray) pairs for all members, circles and segments
    # together; pairs are ordered by obstacle (circles first, as given), then ray.
    lo = los[0] if len(los) == 1 else np.concatenate(los)
    hi = his[0] if len(his) == 1 else np.concatenate(his)
    counts = hi - lo
    counts += 1
    np.maximum(counts, 0, out=counts)
    ends = counts.cumsum()
    total = int(ends[-1])
    if total == 0:
        return result()
    owner = np.arange(len(lo)).repeat(counts)
    ray = np.arange(total)
    ray += (lo - (ends - counts))[owner]
    ray %= n_rays
    if mems:
        pm = (mems[0] if len(mems) == 1 else np.concatenate(mems))[owner]  # pair member
        phi = (theta0 + psi)[pm] + ray * step
        key = pm * n_rays + ray                                             # flat (member, ray)
    else:
        phi = (theta0 + psi[0]) + ray * step
        key = ray
    c, s = np.cos(phi), np.sin(phi)
    t = np.empty(total)

    # 3. Analytic intersections; t = inf where a pair has no return within range. Circle pairs
    # are the first ``split``.
    split = int(ends[n_circ - 1]) if n_circ else 0
    if split:
        o = owner[:split]
        bproj = cdx[o] * c[:split] + cdy[o] * s[:split]
        disc = bproj * bproj - cq[o]
        tc = np.where(inside[o], 0.0, bproj - np.sqrt(np.maximum(disc, 0.0)))
        t[:split] = np.where((disc >= 0.0) & (tc >= 0.0) & (tc < max_range), tc, np.inf)
    if split < total:
        o = owner[split:] - n_circ if n_circ else owner
        cs, ss = c[split:], s[split:]
        den = cs * ey[o] - ss * ex[o]                    # cross(ray_dir, e)
        with np.errstate(divide="ignore", invalid="ignore"):
            ts = snum[o] / den                           # cross(a, e) / cross(r, e)
            us = (ax[o] * ss - ay[o] * cs) / den         # cross(a, r) / cross(r, e)
        ok = ((np.abs(den) > 1e-12) & (ts >= 0.0) & (ts < max_range)
              & (us >= -1e-9) & (us <= 1.0 + 1e-9))
        t[split:] = np.where(ok, ts, np.inf)

    # 4. Nearest return per (member, ray). Target-ship attributes from the winning segment
    # pairs: a tie between a static and a moving return counts as moving, among moving ones the
    # last pair (in the member's own pair order) wins; every other return is static.
    np.minimum.at(dist, key, t)
    if split < total and seg_target is not None:
        tseg = seg_target[sk]
        if np.count_nonzero(tseg >= 0):
            ks = key[split:]
            win = (t[split:] <= dist[ks]).nonzero()[0]  # t = inf never wins
            tw = tseg[o[win]]
            mv = tw >= 0
            kk = ks[win[mv]]
            moving[kk] = True
            target[kk] = tw[mv]
            if seg_velocity is not None:
                velocity[kk] = seg_velocity[sk[o[win[mv]]]]
            return result(True)
    return result()

r"""Compiled per-member loops of the sensing pipeline (see :mod:`colav.kernels`).

* :func:`cast_rays` = :func:`colav.sensing.rangefinder.cast_rays_batch_numpy`: per member, a
  loop over that member's obstacles (circles first, then segments, each in the given order)
  and over the rays of each obstacle's angular interval, keeping the running nearest return
  per ray; no (member, obstacle, ray) pair arrays.
* :func:`pool` = :meth:`colav.sensing.sectors.SectorPooler.pool_batch_numpy` (feasibility
  pooling): per (member, sector) loops over the sector's rays instead of padded row gathers.
* :func:`velocities` = :meth:`colav.sensing.sectors.SectorPooler.velocities_batch_numpy`
  (sector velocities): per (member, sector) the first closest ray, and its ship's velocity on
  the sector's centre line (about 20 array calls, 0.2-0.4 ms at 16 members on a loaded
  machine, in one call).

Every floating-point expression is the numpy reference's, in the same order (the same libm
``atan2``/``asin``/``hypot``/``cos``/``sin``/``sqrt``; no fastmath); range culling settles
the clear cases with squared distances first (margins far above their rounding, the same
culled set), and ties are resolved as the reference's ``np.minimum.at``, ``np.maximum.reduceat``
and last-write-wins assignments do, so the results are equal bit for bit
(tests/test_sensing_kernels.py). The numpy code stays the reference: it runs when numba is
missing or ``COLAV_NUMBA=0``, and for the ray casting also where numpy's own SIMD cos, sin,
arcsin or arctan2 differ from libm (:data:`ENABLED`). Compiling both takes about 2.5 s once
(``cache=True``).
"""

from __future__ import annotations

import math

import numpy as np

from colav import kernels as _kernels
from colav.kernels import _jit

__all__ = ["ENABLED", "POOL_ENABLED", "cast_rays", "pool", "velocities"]


ENABLED = _kernels.ENABLED and _kernels.NUMPY_USES_LIBM
"""Whether :func:`colav.sensing.rangefinder.cast_rays_batch` runs the compiled loop: numba is
enabled (:data:`colav.kernels.ENABLED`) and numpy's transcendental loops are libm's."""

POOL_ENABLED = _kernels.ENABLED
"""Whether :meth:`colav.sensing.sectors.SectorPooler.pool_batch` runs the compiled loop (no
transcendental functions: numba alone decides)."""

_F0 = np.zeros(0)
_F02 = np.zeros((0, 2))
_I0 = np.zeros(0, np.int64)


def _cast_rays(x, y, psi, n_rays, max_range, cc, cr, cm, sa, sb, sv, st, sm, has_target,
               has_velocity, dist, velocity, moving, static, target, iwork, fwork):
    """Fills the zeroed ``velocity``, ``moving``, ``static`` and the empty ``dist``,
    ``target`` ``(N, R[, 2])`` with the reference's scan (see :func:`cast_rays`). Scratch:
    ``iwork`` int64 of length ``3 N + 2 + C + S + 3 R``, ``fwork`` float64 of length ``2 R``
    (passed in: allocating here would compile numba's allocation code too)."""
    n = x.shape[0]
    step = 2.0 * math.pi / n_rays
    theta0 = -math.pi + 0.5 * step
    inv_step = 1.0 / step
    n_circ, n_seg = cc.shape[0], sa.shape[0]
    accept2 = max_range * max_range * (1.0 - 1e-9)
    # Stable counting sort of the circles, then the segments, by member: member m's obstacles
    # are order[start[m]:start[m + 1]] (circles) and order[start[n + 1 + m]:...] (segments),
    # in their given relative order; an empty member array means all belong to member 0.
    start = iwork[:2 * (n + 1)]
    order = iwork[2 * (n + 1):2 * (n + 1) + n_circ + n_seg]
    fill = iwork[2 * (n + 1) + n_circ + n_seg:3 * n + 2 + n_circ + n_seg]
    win = iwork[3 * n + 2 + n_circ + n_seg:3 * n + 2 + n_circ + n_seg + n_rays]
    stamp = iwork[3 * n + 2 + n_circ + n_seg + n_rays:3 * n + 2 + n_circ + n_seg + 2 * n_rays]
    touched = iwork[3 * n + 2 + n_circ + n_seg + 2 * n_rays:]
    # win: winning moving segment per ray, -1 if none; cos_r / sin_r: cos / sin of each ray's
    # world bearing, computed on the member's first pair with that ray (stamp = member, the
    # ray then joins touched: rays no pair reaches keep S_r, -1 and no flags)
    cos_r = fwork[:n_rays]
    sin_r = fwork[n_rays:]
    for k in range(2 * (n + 1)):
        start[k] = 0
    for r in range(n_rays):
        stamp[r] = -1
    for g in range(2):
        mem = cm if g == 0 else sm
        cnt = n_circ if g == 0 else n_seg
        off = 0 if g == 0 else n + 1
        base_i = 0 if g == 0 else n_circ
        if mem.shape[0] == 0:
            for i in range(cnt):
                order[base_i + i] = i
            for m in range(1, n + 1):
                start[off + m] = base_i + cnt
            start[off] = base_i
            continue
        start[off] = base_i
        for i in range(cnt):
            start[off + mem[i] + 1] += 1
        for m in range(n):
            start[off + m + 1] += start[off + m]
        for m in range(n):
            fill[m] = start[off + m]
        for i in range(cnt):
            m = mem[i]
            order[fill[m]] = i
            fill[m] += 1
    for m in range(n):
        d = dist[m]
        tm = target[m]
        for r in range(n_rays):
            d[r] = max_range
            tm[r] = -1
        n_touched = 0
        xm, ym, pm = x[m], y[m], psi[m]
        base = theta0 + pm
        cdx = cdy = cq = ax = ay = ex = ey = snum = 0.0
        inside = False
        for g in range(2):
            jj = g * (n + 1) + m
            for j in range(start[jj], start[jj + 1]):
                i = order[j]
                if g == 0:
                    # circle: range culling (the sure culls with squares first; the margin
                    # lies far above their rounding), interval, cq
                    cdx = cc[i, 0] - xm
                    cdy = cc[i, 1] - ym
                    rad = cr[i]
                    reach = ((rad if rad > 0.0 else 0.0) + max_range) * (1.0 + 1e-9) + 1e-9
                    if cdx * cdx + cdy * cdy > reach * reach:
                        continue
                    cd = math.hypot(cdx, cdy)
                    if not cd - rad < max_range:
                        continue
                    inside = cd <= rad
                    if inside:
                        half = math.pi
                    else:
                        v = rad / (cd if cd >= 1e-12 else 1e-12)   # np.maximum, np.minimum
                        half = math.asin(v if v <= 1.0 else 1.0)
                    centre = math.atan2(cdy, cdx) - pm - theta0
                    lo = math.ceil((centre - half) * inv_step)
                    hi = math.floor((centre + half) * inv_step)
                    if hi > lo + (n_rays - 1):
                        hi = lo + (n_rays - 1)
                    cq = cd * cd - rad * rad
                    mov = False
                else:
                    ax = sa[i, 0] - xm
                    ay = sa[i, 1] - ym
                    bx = sb[i, 0] - xm
                    by = sb[i, 1] - ym
                    ex = bx - ax
                    ey = by - ay
                    # Range culling hypot(c) - hypot(e) / 2 < S_r (c the centre), the clear
                    # cases with squares: |c|^2 < S_r^2 (1 - 1e-9) makes hypot(c) < S_r (then
                    # the difference is too); |c| > (S_r + (|ex| + |ey|) / 2) (1 + 1e-9) + 1e-9
                    # (|ex| + |ey| >= hypot(e)) makes it fail. The margins lie far above the
                    # few-ulp rounding of either side; an overflowing square is a sure cull or
                    # falls through to the exact test.
                    mx = (ax + bx) * 0.5
                    my = (ay + by) * 0.5
                    q = mx * mx + my * my
                    if not q < accept2:
                        reach = (max_range + 0.5 * (abs(ex) + abs(ey))) * (1.0 + 1e-9) + 1e-9
                        if q > reach * reach:
                            continue
                        if not math.hypot(mx, my) - 0.5 * math.hypot(ex, ey) < max_range:
                            continue
                    ang_a = math.atan2(ay, ax) - pm - theta0
                    delta = math.atan2(ax * by - ay * bx, ax * bx + ay * by)  # angle a -> b
                    first = ang_a if delta >= 0.0 else ang_a + delta
                    lo = math.ceil(first * inv_step - 1e-9)
                    hi = math.floor((first + abs(delta)) * inv_step + 1e-9)
                    snum = ax * ey - ay * ex
                    mov = has_target and st[i] >= 0
                if hi < lo:
                    continue
                ray = lo % n_rays
                for _ in range(hi - lo + 1):
                    if stamp[ray] != m:
                        phi = base + ray * step
                        cos_r[ray] = math.cos(phi)
                        sin_r[ray] = math.sin(phi)
                        stamp[ray] = m
                        win[ray] = -1
                        touched[n_touched] = ray
                        n_touched += 1
                    cs, ss = cos_r[ray], sin_r[ray]
                    r = ray
                    ray = ray + 1 if ray + 1 < n_rays else 0
                    if g == 0:
                        bproj = cdx * cs + cdy * ss
                        disc = bproj * bproj - cq
                        if not disc >= 0.0:
                            continue
                        t = 0.0 if inside else bproj - math.sqrt(disc)
                        if not t >= 0.0:
                            continue
                    else:
                        den = cs * ey - ss * ex
                        if not abs(den) > 1e-12:
                            continue
                        t = snum / den
                        if not (t >= 0.0 and t < max_range and t <= d[r]):
                            continue
                        us = (ax * ss - ay * cs) / den
                        if not (us >= -1e-9 and us <= 1.0 + 1e-9):
                            continue
                    # np.minimum.at keeps the new value on a tie (the sign of a zero); a
                    # moving return wins a tie, and the last moving one in the member's pair
                    # order gives target and velocity; t = inf never wins.
                    if t < max_range and t <= d[r]:
                        if t < d[r]:
                            win[r] = i if mov else -1
                        elif mov:
                            win[r] = i
                        d[r] = t
        for q in range(n_touched):
            r = touched[q]
            w = win[r]
            if w >= 0:
                moving[m, r] = True
                tm[r] = st[w]
                if has_velocity:
                    velocity[m, r, 0] = sv[w, 0]
                    velocity[m, r, 1] = sv[w, 1]
            elif d[r] < max_range:
                static[m, r] = True


_cast_rays = _jit(_cast_rays)


def _pool(x, moving, starts, sizes, theta, width, max_range, out):
    """Feasibility pooling of the scans ``x (N, R)`` into ``out (N, D)`` (see :func:`pool`);
    ``moving (N, R)`` bool, or ``(0, 0)`` for none."""
    n = x.shape[0]
    has_moving = moving.shape[0] > 0
    for m in range(n):
        xm = x[m]
        for k in range(starts.shape[0]):
            s0 = starts[k]
            s1 = s0 + sizes[k]
            # One pass: the sector's largest reading (np.maximum.reduceat: sequential, the
            # later value on a tie), the longest run of rays without a return (free for every
            # candidate below S_r), whether any ray is a candidate (theta x <= W) and the
            # nearest target-ship return (np.minimum.at: the later value on a tie).
            pooled = xm[s0]
            longest = 0
            run = 0
            cand = False
            near = math.inf
            for i in range(s0, s1):
                v = xm[i]
                if v >= pooled:
                    pooled = v
                if v >= max_range:
                    run += 1
                    if run > longest:
                        longest = run
                else:
                    run = 0
                if theta * v <= width:
                    cand = True
                if has_moving and moving[m, i] and v <= near:
                    near = v
            for i in range(s0, s1 if cand else s0):
                xc = xm[i]
                d = theta * xc
                # candidates not decided by the quick accept that could lower the minimum
                if not (d <= width and (longest + 1.0) * d <= width and xc <= pooled):
                    continue
                # longest run of free rays (x > xc); a run that already opens decides
                best = 0
                run = 0
                for j in range(s0, s1):
                    if xm[j] > xc:
                        run += 1
                        if run > best:
                            best = run
                            if not (best + 1.0) * d <= width:
                                break
                    else:
                        run = 0
                if (best + 1.0) * d <= width:
                    pooled = xc
            if near <= pooled:
                pooled = near
            out[m, k] = pooled


_pool = _jit(_pool)

_NO_MOVING = np.zeros((0, 0), np.bool_)


def pool(distance, moving, starts, sizes, n_rays: int, theta: float, width: float,
         max_range: float) -> np.ndarray:
    """:meth:`colav.sensing.sectors.SectorPooler.pool_batch_numpy`: the feasibility-pooled
    distance ``(N, D)`` of the scans ``distance (N, R)`` (``moving (N, R)`` or None), with
    the sector layout ``starts``, ``sizes`` ``(D,)`` (int64, summing to ``n_rays``). Per
    (member, sector): the sector's largest reading, lowered to each candidate without an
    opening (the reference's products and comparisons), then to the nearest target-ship
    return if ``moving`` is given."""
    x = np.ascontiguousarray(distance, dtype=np.float64)
    if x.ndim != 2 or x.shape[1] != n_rays:
        raise ValueError(f"distance must have shape (N, {n_rays}), got {x.shape}")
    if moving is None:
        mv = _NO_MOVING
    else:
        mv = np.ascontiguousarray(moving, dtype=np.bool_).reshape(x.shape)
    out = np.empty((x.shape[0], len(starts)))
    _pool(x, mv, starts, sizes, float(theta), float(width), float(max_range), out)
    return out


def _floats(a, shape2: bool):
    if a is None:
        return _F02 if shape2 else _F0
    return np.ascontiguousarray(a, dtype=np.float64)


def _ints(a):
    if a is None:
        return _I0
    return np.ascontiguousarray(a, dtype=np.int64)


def cast_rays(x, y, psi, n_rays, max_range, circle_centers, circle_radii, circle_member,
              seg_a, seg_b, seg_velocity, seg_target, seg_member):
    """The arrays ``(distance, velocity, moving, static, target)`` of
    :func:`colav.sensing.rangefinder.cast_rays_batch` (validated inputs: poses ``(N,)``
    float64; obstacle arrays or None; member arrays None only for ``N = 1``)."""
    has_c = circle_centers is not None and len(circle_centers) > 0
    has_s = seg_a is not None and len(seg_a) > 0
    cc = _floats(circle_centers, True) if has_c else _F02
    cr = _floats(circle_radii, False) if has_c else _F0
    cm = _ints(circle_member) if has_c else _I0
    if has_s:
        sa, sb = _floats(seg_a, True), _floats(seg_b, True)
        sm = _ints(seg_member)
        has_v, has_t = seg_velocity is not None, seg_target is not None
        sv = _floats(seg_velocity, True) if has_v else _F02
        st = _ints(seg_target) if has_t else _I0
    else:
        sa = sb = sv = _F02
        sm = st = _I0
        has_v = has_t = False
    # the loop does not check bounds: shapes that numpy would reject are rejected here
    nc, ns = len(cc), len(sa)
    if (cc.shape != (nc, 2) or cr.shape != (nc,) or sa.shape != (ns, 2) or sb.shape != (ns, 2)
            or (has_v and sv.shape != (ns, 2)) or (has_t and st.shape != (ns,))):
        raise ValueError("obstacle arrays of inconsistent shapes")
    n, n_rays = x.shape[0], int(n_rays)
    out = (np.empty((n, n_rays)), np.zeros((n, n_rays, 2)), np.zeros((n, n_rays), bool),
           np.zeros((n, n_rays), bool), np.empty((n, n_rays), np.intp))
    iwork = np.empty(3 * n + 2 + nc + ns + 3 * n_rays, np.int64)
    _cast_rays(x, y, psi, n_rays, float(max_range), cc, cr, cm, sa, sb, sv, st, sm, has_t,
               has_v, *out, iwork, np.empty(2 * n_rays))
    return out


def _velocities(psi, x, moving, velocity, starts, sizes, centre, out):
    for m in range(x.shape[0]):
        for k in range(starts.shape[0]):
            r0 = starts[k]
            best, j = x[m, r0], r0
            for r in range(r0 + 1, r0 + sizes[k]):  # argmin: the first of equal distance
                if best != best:  # np.argmin: the first NaN
                    break
                if x[m, r] < best or x[m, r] != x[m, r]:
                    best, j = x[m, r], r
            if moving[m, j]:
                phi = centre[k] + psi[m]
                c, s = math.cos(phi), math.sin(phi)
                vn, ve = velocity[m, j, 0], velocity[m, j, 1]
                out[m, k, 0] = -vn * s + ve * c
                out[m, k, 1] = -(vn * c + ve * s)


_velocities = _jit(_velocities)


def velocities(psi, distance, velocity, moving, starts, sizes, centre) -> np.ndarray:
    """:meth:`colav.sensing.sectors.SectorPooler.velocities_batch_numpy`: the sector velocities
    ``(N, D, 2)`` of the scans ``distance (N, R)``, ``velocity (N, R, 2)``, ``moving (N, R)``
    seen with headings ``psi (N,)``, with the sector layout ``starts``, ``sizes`` (int64) and
    the centre bearings ``centre`` ``(D,)``."""
    x = np.ascontiguousarray(distance, dtype=np.float64)
    n = x.shape[0]
    mv = np.ascontiguousarray(moving, dtype=np.bool_).reshape(x.shape)
    vel = np.ascontiguousarray(velocity, dtype=np.float64).reshape(n, x.shape[1], 2)
    ps = np.ascontiguousarray(psi, dtype=np.float64).reshape(-1)
    if ps.shape[0] != n:
        raise ValueError(f"psi must have {n} headings, got {ps.shape[0]}")
    out = np.zeros((n, len(starts), 2))
    _velocities(ps, x, mv, vel, starts, sizes, centre, out)
    return out

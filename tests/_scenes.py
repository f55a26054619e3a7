"""Random sensing scenes shared by the batched-sensing tests (tests/test_sensing_batch.py) and
the compiled-kernel tests (tests/test_sensing_kernels.py): one member's obstacles around its
own position (circles, target-ship hulls with velocities and target ids, land-like jagged
rings of static edges) and the flat member-indexed arrays of many members."""

from __future__ import annotations

import math

import numpy as np

S_R = 1500.0
"""Sensor range of the scenes [m]."""
FIELDS = ("distance", "velocity", "moving", "static", "target")
"""The per-ray fields of a scan."""


def assert_scan_equal(a, b, signed_zeros: bool = False) -> None:
    """Every field of scans ``a`` and ``b`` equal, dtype and shape too (``signed_zeros``: and
    byte for byte, so -0.0 differs from 0.0)."""
    for f in FIELDS:
        fa, fb = getattr(a, f), getattr(b, f)
        assert fa.dtype == fb.dtype and fa.shape == fb.shape, f
        assert np.array_equal(fa, fb), f
        if signed_zeros:
            assert fa.tobytes() == fb.tobytes(), f


def hull(cx, cy, heading, length, beam):
    """The 5-vertex hull outline of a ship at (cx, cy) with ``heading`` [rad]."""
    body = np.array([[length / 2, 0.0], [length / 4, beam / 2], [-length / 2, beam / 2],
                     [-length / 2, -beam / 2], [length / 4, -beam / 2]])
    c, s = math.cos(heading), math.sin(heading)
    return np.stack([cx + c * body[:, 0] - s * body[:, 1], cy + s * body[:, 0] + c * body[:, 1]],
                    1)


def member_scene(rng, x, y, n_circles, n_ships, n_land, *, min_radius=2.0, min_ship_range=20.0,
                 shuffle="blocks", ties=0, static_ties=False, inside=False, special=False):
    """Obstacles of one member around its own position (x, y).

    Args:
        min_radius: smallest circle radius (0 allows zero-radius circles).
        min_ship_range: smallest distance of a ship's centre from (x, y).
        shuffle: ``"blocks"`` interleaves whole hulls and land rings, ``"edges"`` every edge.
        ties: in a scene of 4 or more edges, the first ``ties`` edges again as other moving
            owners (velocity + 1, target id + 50): exact duplicates whose ties the pair order
            decides.
        static_ties: with ``ties``, the same edges once more as static edges (land after ship).
        inside: the own ship inside the first circle.
        special: with 3 or more circles, the own ship inside the first, the second's nearest
            point on the range and the third's a hair inside; and five edge cases: a
            zero-length edge, an edge through the own ship, one from it, edges whose range
            test is S_r and a hair below.
    """
    cc = np.stack([x + rng.uniform(-1800, 1800, n_circles),
                   y + rng.uniform(-1800, 1800, n_circles)], 1).reshape(-1, 2)
    cr = rng.uniform(min_radius, 300.0, n_circles)
    if (inside and n_circles) or (special and n_circles >= 3):
        cc[0], cr[0] = (x + 4.0, y - 3.0), 40.0
    if special and n_circles >= 3:
        cc[1], cr[1] = (x + S_R + 50.0, y), 50.0
        cc[2], cr[2] = (x + S_R + 50.0 - 1e-9, y), 50.0
    blocks = []                                   # (a, b, velocity, target) of a hull or ring
    for k in range(n_ships):
        r, brg = rng.uniform(min_ship_range, 1700.0), rng.uniform(-math.pi, math.pi)
        h = hull(x + r * math.cos(brg), y + r * math.sin(brg), rng.uniform(-4, 4),
                 rng.uniform(10.0, 250.0), rng.uniform(3.0, 50.0))
        blocks.append((h, np.roll(h, -1, axis=0),
                       np.repeat(rng.normal(0.0, 5.0, (1, 2)), 5, axis=0), np.full(5, k)))
    for _ in range(n_land):                       # jagged ring: static edges, no velocity
        r, brg, m = rng.uniform(150.0, 1700.0), rng.uniform(-math.pi, math.pi), rng.integers(3, 25)
        ang = np.sort(rng.uniform(0.0, 2 * math.pi, m))
        rad = rng.uniform(30.0, 500.0) * rng.uniform(0.5, 1.5, m)
        ring = np.stack([x + r * math.cos(brg) + rad * np.cos(ang),
                         y + r * math.sin(brg) + rad * np.sin(ang)], 1)
        blocks.append((ring, np.roll(ring, -1, axis=0), np.zeros((m, 2)), np.full(m, -1)))
    if shuffle == "blocks":                       # ships and land interleaved
        blocks = [blocks[i] for i in rng.permutation(len(blocks))]
    empty = (np.zeros((0, 2)), np.zeros((0, 2)), np.zeros((0, 2)), np.zeros(0, np.intp))
    a, b, v, t = (np.concatenate([e, *(blk[j] for blk in blocks)]) for j, e in enumerate(empty))
    if shuffle == "edges":
        order = rng.permutation(len(a))
        a, b, v, t = a[order], b[order], v[order], t[order]
    t = t.astype(np.intp)
    if ties and len(a) >= 4:
        k = min(ties, len(a))
        n_dup = 2 if static_ties else 1
        a, b = np.concatenate([a, *[a[:k]] * n_dup]), np.concatenate([b, *[b[:k]] * n_dup])
        v = np.concatenate([v, v[:k] + 1.0, *[np.zeros((k, 2))] * (n_dup - 1)])
        t = np.concatenate([t, t[:k] + 50, *[np.full(k, -1)] * (n_dup - 1)])
    if special:
        e = np.array([[[x + 300.0, y + 10.0], [x + 300.0, y + 10.0]],
                      [[x - 200.0, y - 50.0], [x + 400.0, y + 100.0]],
                      [[x, y], [x + 80.0, y + 250.0]],
                      [[x - 40.0, y + S_R + 40.0], [x + 40.0, y + S_R + 40.0]],
                      [[x - 40.0, y - S_R - 40.0 + 1e-9], [x + 40.0, y - S_R - 40.0 + 1e-9]]])
        a, b = np.concatenate([a, e[:, 0]]), np.concatenate([b, e[:, 1]])
        v = np.concatenate([v, np.full((5, 2), 2.0)])
        t = np.concatenate([t, [-1, 7, -1, 8, 9]])
    return dict(x=x, y=y, psi=float(rng.uniform(-4, 4)), cc=cc, cr=cr, a=a, b=b, v=v, t=t)


def flatten(members, rng=None):
    """Flat obstacle arrays with member indices ``(x, y, psi, circles, segments)`` for
    :func:`colav.sensing.rangefinder.cast_rays_batch`; with ``rng`` the members' obstacles are
    interleaved (random member order per obstacle) keeping each member's relative order."""
    def interleave(counts):
        owner = np.repeat(np.arange(len(counts)), counts)
        if rng is not None:
            owner = rng.permutation(owner)
        # position of each of member i's obstacles, in that member's order
        return owner, np.argsort(np.argsort(owner, kind="stable"), kind="stable")

    cm, cpos = interleave([len(s["cc"]) for s in members])
    sm, spos = interleave([len(s["a"]) for s in members])
    cat = lambda key: np.concatenate([s[key] for s in members])  # noqa: E731
    # member-major arrays -> arrays in the interleaved order
    circ = tuple(z[cpos] for z in (cat("cc"), cat("cr")))
    segs = tuple(z[spos] for z in (cat("a"), cat("b"), cat("v"), cat("t")))
    x, y, psi = (np.array([s[k] for s in members]) for k in ("x", "y", "psi"))
    return x, y, psi, circ + (cm,), segs + (sm,)

"""CPA/TCPA and hull clearance against brute force (property tests)."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import example, given, settings
from hypothesis import strategies as st

from colav.colregs.cpa import (
    cpa,
    hull_clearance,
    segment_min_distance,
    straight_line_clearance,
)

coord = st.floats(-3000, 3000, allow_nan=False)
vel = st.floats(-20, 20, allow_nan=False)


@settings(max_examples=200, deadline=None)
@given(coord, coord, vel, vel)
@example(0.0, 1.0, 0.0, -1e-5)  # slow head-on closing: TCPA = 1e5 s (found by CI)
def test_cpa_matches_brute_force_sampling(px, py, vx, vy):
    p, v = np.array([px, py]), np.array([vx, vy])
    tcpa, dcpa = cpa(p, v)
    # The sampled window must reach past the TCPA, however slow the relative motion.
    horizon = 2.0 * (np.hypot(px, py) / max(np.hypot(vx, vy), 1e-9)) + 10.0
    ts = np.linspace(0.0, horizon, 200001)
    d = np.hypot(px + vx * ts, py + vy * ts)
    k = int(np.argmin(d))
    step = ts[1] - ts[0]
    speed = np.hypot(vx, vy)
    # Below |v|^2 = 1e-12 the ships count as relatively at rest (TCPA = inf, DCPA = range).
    still = speed * speed <= 1e-12
    assert dcpa <= d[k] + 1e-6 + (speed * horizon if still else 0.0)
    assert dcpa >= d[k] - speed * step - 1e-6
    if speed > 1e-3 and math.isfinite(tcpa) and d[k] > 1.0:
        # The minimum is unique away from a (near) collision.
        assert abs(tcpa - ts[k]) <= step + 1e-3 * max(1.0, tcpa) + 1.0 / speed


def test_cpa_signed_and_degenerate():
    # Diverging: future CPA is now, past CPA is negative.
    t, d = cpa([100.0, 0.0], [5.0, 0.0])
    assert t == 0.0 and d == 100.0
    t, d = cpa([100.0, 0.0], [5.0, 0.0], future=False)
    assert t == -20.0 and d == 0.0
    t, d = cpa([30.0, 40.0], [0.0, 0.0])
    assert math.isinf(t) and d == 50.0
    # Crossing: p = (1000, 500), v = (0, -10): CPA after 50 s at 1000 m.
    t, d = cpa([1000.0, 500.0], [0.0, -10.0])
    assert math.isclose(t, 50.0) and math.isclose(d, 1000.0)


def test_cpa_vectorised_equals_scalar():
    rng = np.random.default_rng(0)
    p, v = rng.normal(0, 1000, (50, 2)), rng.normal(0, 10, (50, 2))
    t, d = cpa(p, v)
    for i in range(50):
        ti, di = cpa(p[i], v[i])
        assert math.isclose(t[i], ti) and math.isclose(d[i], di)


@settings(max_examples=100, deadline=None)
@given(coord, coord, coord, coord)
def test_segment_min_distance_brute_force(ax, ay, bx, by):
    s, d = segment_min_distance(np.array([ax, ay]), np.array([bx, by]))
    w = np.linspace(0, 1, 20001)
    brute = np.hypot(ax + w * (bx - ax), ay + w * (by - ay)).min()
    assert 0.0 <= s <= 1.0
    assert d <= brute + 1e-6
    assert d >= brute - np.hypot(bx - ax, by - ay) / 20000 - 1e-6


def test_hull_clearance_known_values():
    # Parallel ships side by side, centres 100 m apart: 100 - 2.9/2 - 32/2.
    c = hull_clearance([[0.0, 0.0]], [0.0], 12.55, 2.9, [[0.0, 100.0]], [0.0], 200.0, 32.0)
    assert math.isclose(c[0], 100.0 - 1.45 - 16.0, abs_tol=1e-9)
    # Bow to bow on a line: 300 - 12.55/2 - 200/2.
    c = hull_clearance([[0.0, 0.0]], [0.0], 12.55, 2.9, [[300.0, 0.0]], [math.pi], 200.0, 32.0)
    assert math.isclose(c[0], 300.0 - 6.275 - 100.0, abs_tol=1e-9)
    # Overlap -> 0.
    c = hull_clearance([[0.0, 0.0]], [0.0], 12.55, 2.9, [[5.0, 0.0]], [math.pi / 2], 200.0, 32.0)
    assert c[0] == 0.0


def test_straight_line_clearance_collision_and_miss():
    # Head-on collision course.
    assert straight_line_clearance([0, 0], [10, 0], 0.0, 12.55, 2.9, [2000, 0], [-5, 0],
                                   math.pi, 200, 32) == 0.0
    # Parallel reciprocal tracks 300 m apart.
    c = straight_line_clearance([0, 0], [10, 0], 0.0, 12.55, 2.9, [2000, 300], [-5, 0],
                                math.pi, 200, 32)
    assert math.isclose(c, 300 - 1.45 - 16, abs_tol=0.01)

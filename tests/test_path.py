"""Tests of the reference path (colav.world.path) and the navigation features
(colav.guidance.path_following).

Conventions: x north, y east; angles clockwise from north; cross-track error positive when the
point is to the RIGHT (starboard side) of the path looking along it; heading errors positive when
the target direction lies to starboard of the heading.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from colav.guidance.path_following import navigate
from colav.world.path import Path, random_training_path


def wrap(a: float) -> float:
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def unit(angle: float) -> np.ndarray:
    """Unit vector (north, east) of a direction clockwise from north."""
    return np.array([math.cos(angle), math.sin(angle)])


# --------------------------------------------------------------------------------------------
# Straight north-bound path
# --------------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def north_path() -> Path:
    return Path([(0.0, 0.0), (1000.0, 0.0)])


def test_straight_north_path_geometry(north_path):
    p = north_path
    assert p.length == pytest.approx(1000.0, rel=1e-6)
    assert p.start == pytest.approx((0.0, 0.0), abs=1e-9)
    assert p.end == pytest.approx((1000.0, 0.0), abs=1e-9)
    for s in np.linspace(0.0, 1000.0, 41):
        assert p.angle(s) == pytest.approx(0.0, abs=1e-12)
        assert p.position(s) == pytest.approx((s, 0.0), abs=1e-6)
    np.testing.assert_allclose(p.positions([0.0, 250.0, 1000.0]),
                               [[0, 0], [250, 0], [1000, 0]], atol=1e-6)
    # Clamping outside [0, L].
    assert p.position(-50.0) == pytest.approx((0.0, 0.0), abs=1e-9)
    assert p.position(5000.0) == pytest.approx((1000.0, 0.0), abs=1e-9)


def test_straight_north_path_closest_and_cte(north_path):
    p = north_path
    for s_prev in (None, 250.0, 300.0, 450.0):
        assert p.closest(300.0, 50.0, s_prev) == pytest.approx(300.0, abs=1e-6)
        assert p.closest(300.0, -50.0, s_prev) == pytest.approx(300.0, abs=1e-6)
    # East of a north-bound path = starboard = positive.
    assert p.cross_track_error(300.0, 50.0, 300.0) == pytest.approx(50.0, abs=1e-9)
    assert p.cross_track_error(300.0, -50.0, 300.0) == pytest.approx(-50.0, abs=1e-9)
    assert p.cross_track_error(300.0, 0.0, 300.0) == pytest.approx(0.0, abs=1e-9)
    # Beyond the ends the projection clamps.
    assert p.closest(-100.0, 10.0) == pytest.approx(0.0, abs=1e-9)
    assert p.closest(1200.0, 10.0) == pytest.approx(1000.0, abs=1e-9)


def test_navigate_on_north_path(north_path):
    p = north_path
    la = 100.0
    # Vessel east of the path (starboard side) heading along the path.
    f = navigate(p, 300.0, 50.0, 0.0, None, la)
    assert f.s == pytest.approx(300.0, abs=1e-6)
    assert f.cross_track_error == pytest.approx(50.0, abs=1e-9)
    # Look-ahead point (400, 0) lies to port.
    assert f.heading_error == pytest.approx(-math.atan2(50.0, la), abs=1e-9)
    assert f.heading_error < 0
    assert f.lookahead_heading_error == pytest.approx(0.0, abs=1e-12)
    assert f.progress == pytest.approx(0.3, abs=1e-9)
    assert f.goal_distance == pytest.approx(math.hypot(700.0, 50.0), abs=1e-9)

    # Vessel west of the path: CTE negative, look-ahead point to starboard.
    f = navigate(p, 300.0, -50.0, 0.0, 300.0, la)
    assert f.cross_track_error == pytest.approx(-50.0, abs=1e-9)
    assert f.heading_error == pytest.approx(math.atan2(50.0, la), abs=1e-9)

    # On the path, heading east: path and look-ahead point are to port -> -pi/2.
    f = navigate(p, 300.0, 0.0, math.pi / 2, None, la)
    assert f.heading_error == pytest.approx(-math.pi / 2, abs=1e-12)
    assert f.lookahead_heading_error == pytest.approx(-math.pi / 2, abs=1e-12)
    # Heading west: both to starboard -> +pi/2.
    f = navigate(p, 300.0, 0.0, -math.pi / 2, None, la)
    assert f.heading_error == pytest.approx(math.pi / 2, abs=1e-12)
    assert f.lookahead_heading_error == pytest.approx(math.pi / 2, abs=1e-12)
    # Heading 30 deg to starboard of the path.
    f = navigate(p, 300.0, 0.0, math.radians(30), None, la)
    assert f.heading_error == pytest.approx(-math.radians(30), abs=1e-12)
    # Heading south (opposite): wrapped to [-pi, pi).
    f = navigate(p, 300.0, 0.0, math.pi, None, la)
    assert -math.pi <= f.heading_error < math.pi
    assert abs(f.heading_error) == pytest.approx(math.pi, abs=1e-12)

    # Progress and goal distance at the ends; look-ahead clamps at the end of the path.
    f = navigate(p, 0.0, 0.0, 0.0, None, la)
    assert f.progress == pytest.approx(0.0, abs=1e-12)
    assert f.goal_distance == pytest.approx(1000.0, abs=1e-9)
    f = navigate(p, 980.0, 10.0, 0.0, None, la)
    assert f.progress == pytest.approx(0.98, abs=1e-9)
    assert f.heading_error == pytest.approx(-math.atan2(10.0, 20.0), abs=1e-9)
    f = navigate(p, 1000.0, 0.0, 0.0, None, la)
    assert f.progress == pytest.approx(1.0, abs=1e-12)
    assert f.goal_distance == pytest.approx(0.0, abs=1e-9)


# --------------------------------------------------------------------------------------------
# Straight paths in other directions
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "end,stbd_offset",
    [
        # East-bound: starboard is south (x < 0).
        ((0.0, 1000.0), (-1.0, 0.0)),
        # South-bound: starboard is west (y < 0).
        ((-1000.0, 0.0), (0.0, -1.0)),
        # West-bound: starboard is north.
        ((0.0, -1000.0), (1.0, 0.0)),
        # South-west-bound: starboard is north-west.
        ((-1000.0, -1000.0), (1.0 / math.sqrt(2), -1.0 / math.sqrt(2))),
        # North-east-bound: starboard is south-east.
        ((1000.0, 1000.0), (-1.0 / math.sqrt(2), 1.0 / math.sqrt(2))),
    ],
)
def test_straight_path_other_directions(end, stbd_offset):
    p = Path([(0.0, 0.0), end])
    length = math.hypot(*end)
    alpha = math.atan2(end[1], end[0])
    assert p.length == pytest.approx(length, rel=1e-6)
    for s in (0.0, 0.3 * length, length):
        assert wrap(p.angle(s) - alpha) == pytest.approx(0.0, abs=1e-9)
        assert -math.pi <= p.angle(s) < math.pi
    s0 = 0.4 * length
    base = np.array(p.position(s0))
    assert base == pytest.approx(s0 * unit(alpha), abs=1e-6)
    n = np.array(stbd_offset)
    for d in (25.0, 80.0):
        stbd = base + d * n
        port = base - d * n
        for s_prev in (None, s0 + 20.0):
            assert p.closest(*stbd, s_prev) == pytest.approx(s0, abs=1e-6)
            assert p.closest(*port, s_prev) == pytest.approx(s0, abs=1e-6)
        assert p.cross_track_error(*stbd, s0) == pytest.approx(d, abs=1e-6)
        assert p.cross_track_error(*port, s0) == pytest.approx(-d, abs=1e-6)
        f = navigate(p, *stbd, alpha, None, 100.0)
        assert f.cross_track_error == pytest.approx(d, abs=1e-6)
        assert f.heading_error == pytest.approx(-math.atan2(d, 100.0), abs=1e-6)  # to port
        f = navigate(p, *port, alpha, None, 100.0)
        assert f.cross_track_error == pytest.approx(-d, abs=1e-6)
        assert f.heading_error == pytest.approx(math.atan2(d, 100.0), abs=1e-6)


@settings(max_examples=60, deadline=None)
@given(
    phi=st.floats(-math.pi, math.pi),
    length=st.floats(200.0, 5000.0),
    frac=st.floats(0.05, 0.8),
    d=st.floats(-300.0, 300.0),
    delta=st.floats(-3.0, 3.0),
    x0=st.floats(-1e4, 1e4),
    y0=st.floats(-1e4, 1e4),
)
def test_straight_path_property(phi, length, frac, d, delta, x0, y0):
    """A point built as start + s * tangent + d * starboard-normal projects to s with CTE d, for
    any direction. The starboard normal is the direction phi + 90 deg (clockwise)."""
    start = np.array([x0, y0])
    t, n = unit(phi), unit(phi + math.pi / 2)
    p = Path([start, start + length * t])
    s = frac * length
    pt = start + s * t + d * n
    assert p.length == pytest.approx(length, rel=1e-6)
    assert wrap(p.angle(s) - phi) == pytest.approx(0.0, abs=1e-9)
    s_hat = p.closest(*pt)
    assert s_hat == pytest.approx(s, abs=1e-5)
    assert p.closest(*pt, s_prev=s + 50.0) == pytest.approx(s, abs=1e-5)
    assert p.cross_track_error(*pt, s_hat) == pytest.approx(d, abs=1e-5)
    la = 0.1 * length
    f = navigate(p, *pt, phi + delta, None, la)
    assert f.cross_track_error == pytest.approx(d, abs=1e-5)
    assert f.progress == pytest.approx(frac, abs=1e-8)
    assert f.goal_distance == pytest.approx(math.hypot(length - s, d), abs=1e-5)
    assert wrap(f.lookahead_heading_error + delta) == pytest.approx(0.0, abs=1e-9)
    assert wrap(f.heading_error - (-math.atan2(d, la) - delta)) == pytest.approx(0.0, abs=1e-6)


# --------------------------------------------------------------------------------------------
# Circular path
# --------------------------------------------------------------------------------------------
R_CIRCLE = 1000.0
ARC = 1.5 * math.pi  # 3/4 of a circle


def circle_path(direction: int) -> Path:
    """Circle of radius R about the origin, from bearing 0 through 270 deg. direction=+1: the
    bearing increases (clockwise on a north-up map); -1: counter-clockwise."""
    theta = direction * np.radians(np.arange(0.0, 271.0, 2.0))
    return Path(np.c_[R_CIRCLE * np.cos(theta), R_CIRCLE * np.sin(theta)])


@pytest.mark.parametrize("direction", [1, -1])
def test_circular_path(direction):
    p = circle_path(direction)
    assert p.length == pytest.approx(R_CIRCLE * ARC, rel=5e-3)
    # Tangent: clockwise travel at bearing theta heads theta + 90 deg, counter-clockwise theta - 90.
    for theta_deg in np.arange(5.0, 266.0, 10.0):
        theta = direction * math.radians(theta_deg)
        s_true = R_CIRCLE * abs(theta)
        on = R_CIRCLE * unit(theta)
        s = p.closest(*on)
        assert s == pytest.approx(s_true, rel=5e-3)
        assert wrap(p.angle(s) - (theta + direction * math.pi / 2)) == pytest.approx(0.0, abs=5e-3)
        assert p.cross_track_error(*on, s) == pytest.approx(0.0, abs=0.5)
        for d in (20.0, 100.0):
            outside = (R_CIRCLE + d) * unit(theta)
            inside = (R_CIRCLE - d) * unit(theta)
            s_out = p.closest(*outside, s_prev=s_true)
            s_in = p.closest(*inside)
            assert s_out == pytest.approx(s_true, rel=5e-3)
            assert s_in == pytest.approx(s_true, rel=5e-3)
            # Clockwise: centre on starboard, so outside = port = negative CTE.
            # Counter-clockwise: centre on port, outside = starboard = positive.
            assert p.cross_track_error(*outside, s_out) == pytest.approx(-direction * d, abs=0.5)
            assert p.cross_track_error(*inside, s_in) == pytest.approx(direction * d, abs=0.5)


@pytest.mark.parametrize("direction", [1, -1])
def test_circular_path_angle_is_continuous_through_south(direction):
    """The tangent passes through south (+-pi) on both circles; between table nodes the angle
    must still interpolate smoothly (curvature 1/R), not through zero."""
    p = circle_path(direction)
    s = np.arange(0.0, p.length, 0.37)
    a = np.array([p.angle(q) for q in s])
    assert np.all((a >= -math.pi) & (a < math.pi))
    assert np.any(np.abs(a) > math.pi - 0.01)  # it does pass through south
    da = (np.diff(a) + math.pi) % (2 * math.pi) - math.pi
    # PCHIP is only C1: its curvature varies between waypoints, hence the loose bound.
    assert np.all(direction * da > 0)
    np.testing.assert_allclose(da, direction * 0.37 / R_CIRCLE, atol=1e-3)


def test_circular_path_navigation_heading_errors():
    """A clockwise-travelling vessel on a clockwise circle, heading along the local tangent: the
    look-ahead point and the look-ahead tangent both lie to starboard (positive errors)."""
    p = circle_path(1)
    theta = math.radians(90.0)
    x, y = R_CIRCLE * unit(theta)
    psi = theta + math.pi / 2
    la = 200.0
    f = navigate(p, x, y, psi, None, la)
    dtheta = la / R_CIRCLE
    assert f.lookahead_heading_error == pytest.approx(dtheta, abs=5e-3)
    # Chord to the look-ahead point turns by half the subtended angle.
    assert f.heading_error == pytest.approx(dtheta / 2, abs=5e-3)
    g = navigate(circle_path(-1), x, -y, -psi, None, la)
    assert g.lookahead_heading_error == pytest.approx(-dtheta, abs=5e-3)
    assert g.heading_error == pytest.approx(-dtheta / 2, abs=5e-3)


# --------------------------------------------------------------------------------------------
# Windowed closest point on a hairpin
# --------------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def hairpin() -> Path:
    return Path([(0.0, 0.0), (2000.0, 0.0), (2100.0, 100.0), (2000.0, 200.0), (0.0, 200.0)])


def test_hairpin_geometry(hairpin):
    p = hairpin
    assert 4000.0 + 200.0 < p.length < 4000.0 + 400.0
    assert p.position(500.0) == pytest.approx((500.0, 0.0), abs=0.5)
    assert p.position(p.length - 500.0) == pytest.approx((500.0, 200.0), abs=0.5)
    assert p.angle(500.0) == pytest.approx(0.0, abs=1e-3)
    assert abs(p.angle(p.length - 500.0)) == pytest.approx(math.pi, abs=1e-3)


def test_hairpin_windowed_vs_global_closest(hairpin):
    p = hairpin
    s_return_500 = p.length - 500.0  # arc length of (500, 200) on the return leg
    # Nearer the first leg: both searches pick the first leg.
    assert p.closest(500.0, 90.0, s_prev=500.0) == pytest.approx(500.0, abs=0.5)
    assert p.closest(500.0, 90.0) == pytest.approx(500.0, abs=0.5)
    # Nearer the return leg: global search goes there, a window around the first leg does not.
    s_glob = p.closest(500.0, 110.0)
    assert s_glob > 2000.0
    assert s_glob == pytest.approx(s_return_500, abs=0.5)
    s_win = p.closest(500.0, 110.0, s_prev=500.0)
    assert s_win < 2000.0
    assert s_win == pytest.approx(500.0, abs=0.5)
    # CTE: the hairpin turns to starboard, so a point between the legs is on the starboard side
    # of both: east of the north-bound first leg (+110) and west of the south-bound return leg
    # (+90). A point outside the hairpin, west of the first leg, is to port of it.
    assert p.cross_track_error(500.0, 110.0, s_win) == pytest.approx(110.0, abs=0.5)
    assert p.cross_track_error(500.0, 110.0, s_glob) == pytest.approx(90.0, abs=0.5)
    s_w = p.closest(500.0, -30.0)
    assert p.cross_track_error(500.0, -30.0, s_w) == pytest.approx(-30.0, abs=0.5)
    s_e = p.closest(500.0, 230.0)
    assert s_e > 2000.0
    assert p.cross_track_error(500.0, 230.0, s_e) == pytest.approx(-30.0, abs=0.5)
    # And the other way round: tracking on the return leg, a point nearer the first leg stays on
    # the return leg.
    s_back = p.closest(500.0, 90.0, s_prev=s_return_500)
    assert s_back > 2000.0
    assert s_back == pytest.approx(s_return_500, abs=0.5)
    assert p.closest(500.0, 90.0, s_prev=s_return_500, window=50.0) == pytest.approx(
        s_return_500, abs=0.5)
    # navigate uses the window too.
    assert navigate(p, 500.0, 110.0, 0.0, 500.0, 100.0).s == pytest.approx(500.0, abs=0.5)
    assert navigate(p, 500.0, 110.0, 0.0, None, 100.0).s == pytest.approx(s_return_500, abs=0.5)


def test_hairpin_tracking_never_jumps_legs(hairpin):
    p = hairpin
    s = 0.0
    for x in np.arange(0.0, 1800.0, 7.0):
        # Always nearer the return leg (y = 200) than the first leg (y = 0).
        y = 115.0
        s_new = p.closest(x, y, s_prev=s)
        assert s_new < 2000.0
        assert s_new == pytest.approx(x, abs=0.5)
        assert s_new >= s - 1e-9  # monotone progress
        assert p.closest(x, y) > 2000.0  # the trap is real
        s = s_new
    f = navigate(p, 1500.0, 115.0, 0.0, s, 100.0)
    assert f.s == pytest.approx(1500.0, abs=0.5)
    assert f.cross_track_error == pytest.approx(115.0, abs=0.5)


# --------------------------------------------------------------------------------------------
# Validation
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "waypoints",
    [
        [(0.0, 0.0), (float("nan"), 1.0)],
        [(0.0, 0.0), (1.0, float("inf")), (2.0, 0.0)],
        [(0.0, 0.0)],
        np.zeros((1, 2)),
        np.zeros((0, 2)),
        [0.0, 1.0, 2.0],
        [(0.0, 0.0, 0.0), (1.0, 1.0, 1.0)],
        [(0.0, 0.0), (0.0, 0.0)],
        [(0.0, 0.0), (100.0, 0.0), (100.0, 0.0), (200.0, 50.0)],
    ],
)
def test_invalid_waypoints_raise(waypoints):
    with pytest.raises(ValueError):
        Path(waypoints)


@pytest.mark.parametrize("ds", [0.0, -1.0])
def test_invalid_ds_raises(ds):
    with pytest.raises(ValueError):
        Path([(0.0, 0.0), (100.0, 0.0)], ds=ds)


def test_non_consecutive_repeat_is_allowed():
    p = Path([(0.0, 0.0), (100.0, 0.0), (100.0, 100.0), (0.0, 0.0)])
    assert p.length > 300.0


# --------------------------------------------------------------------------------------------
# Random training path
# --------------------------------------------------------------------------------------------
def test_random_training_path_deterministic_and_km_long():
    a = random_training_path(np.random.default_rng(1234))
    b = random_training_path(np.random.default_rng(1234))
    c = random_training_path(np.random.default_rng(4321))
    for name in ("waypoints", "s_table", "x_table", "y_table", "angle_table"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    assert a.length == b.length
    assert not np.array_equal(a.waypoints, c.waypoints)
    for seed in range(10):
        p = random_training_path(np.random.default_rng(seed))
        # End points 8 km apart on opposite sides of the origin (docstring); the curve is longer.
        assert np.hypot(*p.start) == pytest.approx(4000.0, rel=1e-9)
        assert p.end == pytest.approx((-p.start[0], -p.start[1]), abs=1e-6)
        assert 8000.0 - 1e-6 <= p.length < 16000.0
        assert 3 <= len(p.waypoints) <= 6
        assert np.all(np.isfinite(p.x_table)) and np.all(np.isfinite(p.y_table))


def test_random_training_path_respects_length_argument():
    p = random_training_path(np.random.default_rng(7), length=3000.0, lateral_std=0.0)
    assert p.length == pytest.approx(3000.0, rel=1e-6)  # no lateral offsets: a straight chord

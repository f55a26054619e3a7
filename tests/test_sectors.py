"""Sector partition, feasibility pooling and sector velocities (colav.sensing.sectors).

Feasibility pooling follows thesis App. A, Algorithm 1 as printed: for each candidate x_c in
ascending order, with arc d = theta x_c, start y = d/2 and scan the sector's rays: a ray reaching
beyond x_c adds d, a blocking ray adds d/2 and then resets y to 0; y > W anywhere means an
opening at x_c. The pooled value is the first candidate without an opening, else the sector max.

Hand arithmetic used below (N = 180, theta = 2 pi / 180 = 0.0349066 rad, W = 25.1 m):

    x = 300 m: d = 10.472 m     x = 400 m: d = 13.963 m     x = 450 m: d = 15.708 m
    x = 500 m: d = 17.453 m     W / theta = 719.06 m (beyond it d > W)

A run of k rays reaching beyond x_c is credited (k + 1) d at the start of a sector (d/2 initial
+ k d + d/2 of the closing blocker), (k + 1/2) d inside (reset to 0, k d, + d/2 of the closing
blocker) and k d at the end of a sector (reset to 0, k d, no closing blocker).

Sector velocities: v_y along the sector centre line, positive towards the own ship; v_x across
it, positive clockwise around the own ship (thesis Fig. 3.3.2).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from colav.dynamics.cybership2 import VesselState
from colav.sensing.rangefinder import cast_rays
from colav.sensing.sectors import SectorPooler, feasibility_pooling_reference, sector_partition
from colav.world.obstacles import TargetShips
from colav.world.path import Path
from colav.world.world import World

N, D, GAMMA, W, S_R = 180, 9, 10.0, 25.1, 1500.0
THETA = 2.0 * math.pi / N
EXPECTED_SIZES = [53, 15, 10, 8, 8, 8, 10, 15, 53]
STARTS = np.concatenate([[0], np.cumsum(EXPECTED_SIZES)[:-1]])
BOW = 4
BOW_RAYS = slice(int(STARTS[BOW]), int(STARTS[BOW]) + EXPECTED_SIZES[BOW])   # rays 86..93


def bearings(n=N):
    return -math.pi + (np.arange(n) + 0.5) * 2.0 * math.pi / n


@pytest.fixture(scope="module")
def pooler():
    return SectorPooler(N, D, GAMMA, W, S_R)


def scan_with_bow(rows):
    """Full scan: every ray at S_r except the bow sector's 8 rays."""
    x = np.full(N, S_R)
    x[BOW_RAYS] = rows
    return x


# --------------------------------------------------------------------------------------------
# Partition
# --------------------------------------------------------------------------------------------
def test_default_partition_sizes():
    kappa = sector_partition(N, D, GAMMA)
    sizes = np.bincount(kappa, minlength=D)
    assert sizes.tolist() == EXPECTED_SIZES
    assert sizes.sum() == N
    assert sizes.tolist() == sizes[::-1].tolist()                     # symmetric


def test_default_partition_contiguous_mirror_and_bow_centred():
    kappa = sector_partition(N, D, GAMMA)
    assert kappa.shape == (N,) and kappa.dtype.kind == "i"
    assert kappa[0] == 0 and kappa[-1] == D - 1
    assert set(np.diff(kappa).tolist()) <= {0, 1}                     # contiguous, non-decreasing
    assert np.all(kappa + kappa[::-1] == D - 1)                      # ray i <-> ray N-1-i
    assert np.array_equal(np.flatnonzero(kappa == BOW), np.arange(86, 94))
    bow_bearings = np.degrees(bearings()[kappa == BOW])
    assert np.allclose(bow_bearings, [-7, -5, -3, -1, 1, 3, 5, 7])
    assert abs(bow_bearings.mean()) < 1e-9                            # centred on the bow


def test_default_partition_is_denser_ahead():
    sizes = np.bincount(sector_partition(N, D, GAMMA), minlength=D)
    assert sizes[BOW] == sizes.min()
    assert sizes[0] == sizes[-1] == sizes.max()
    assert all(sizes[k] >= sizes[k + 1] for k in range(BOW))          # stern -> bow, port side
    assert sizes[0] > 5 * sizes[BOW]


def test_pooler_layout_and_centre_lines(pooler):
    assert pooler.sizes.tolist() == EXPECTED_SIZES
    assert pooler.starts.tolist() == STARTS.tolist()
    brg = np.degrees(bearings())
    centres = [brg[s:s + n].mean() for s, n in zip(STARTS, EXPECTED_SIZES)]
    assert np.allclose(centres, [-127, -59, -34, -16, 0, 16, 34, 59, 127], atol=1e-9)
    assert np.allclose(np.degrees(pooler.centre), centres, atol=1e-9)


def test_caption_gamma_013_gives_a_near_uniform_partition():
    # The caption of thesis Fig. 3.3.1 says gamma_C = 0.13. With the normalised Eq. 3.3.2 used
    # here the map tends to the linear one, D q, as gamma_C -> 0, so 0.13 yields the uniform
    # partition (20 rays per sector), not empty sectors: it does not raise, and it is not denser
    # ahead (which is why the default is gamma_C = 10).
    kappa = sector_partition(N, D, 0.13)
    sizes = np.bincount(kappa, minlength=D)
    assert sizes.tolist() == [20] * 9
    q = (np.arange(N) + 0.5) / N
    assert np.array_equal(kappa, np.floor(D * q).astype(int))


@pytest.mark.parametrize("n,d,g", [(18, 9, 10.0), (20, 9, 10.0), (180, 90, 10.0),
                                   (180, 180, 1.0), (180, 9, 100.0)])
def test_partition_with_empty_sectors_raises(n, d, g):
    with pytest.raises(ValueError, match="empty sectors"):
        sector_partition(n, d, g)


@settings(max_examples=150, deadline=None)
@given(st.integers(2, 200).map(lambda h: 2 * h), st.integers(1, 20),
       st.floats(1e-3, 20.0, allow_nan=False))
def test_partition_property_valid_or_raises(n, d, g):
    d = min(d, n)
    try:
        kappa = sector_partition(n, d, g)
    except ValueError:
        return
    sizes = np.bincount(kappa, minlength=d)
    assert len(sizes) == d and np.all(sizes >= 1) and sizes.sum() == n
    assert kappa[0] == 0 and kappa[-1] == d - 1
    assert set(np.diff(kappa).tolist()) <= {0, 1}
    assert np.all(kappa + kappa[::-1] == d - 1)


# --------------------------------------------------------------------------------------------
# Feasibility pooling: thesis Fig. 2.4.1 and hand-computed cases
# --------------------------------------------------------------------------------------------
def check_bow(pooler, rows, expected):
    rows = np.asarray(rows, float)
    out = pooler.pool(scan_with_bow(rows))
    assert feasibility_pooling_reference(rows, W, THETA) == expected
    assert out[BOW] == expected
    others = np.delete(out, BOW)
    assert np.all(others == S_R)
    return out


def test_fig_2_4_1a_wide_opening_full_distance_reachable(pooler):
    # Obstacle at 300 m on the three port rays; the five starboard rays are open. At x_c = 300
    # the open run after the last blocker is 5 d = 52.4 m > W: the full distance is reachable.
    check_bow(pooler, [300, 300, 300, 1500, 1500, 1500, 1500, 1500], S_R)


def test_fig_2_4_1b_narrow_opening_less_than_half_reachable(pooler):
    # Obstacles at 300 m leave a single open ray: credited d + d/2 = 15.7 m < W, so no opening
    # at 300 m; pooled is the obstacle distance, less than half the range.
    out = check_bow(pooler, [300, 300, 300, 1500, 300, 300, 300, 300], 300.0)
    assert out[BOW] < S_R / 2


def test_fig_2_4_1a_from_cast_rays(pooler):
    # A buoy of radius 300 sin 3.5 deg at bearing -4 deg, 300 m, blocks the rays at -7..-1 deg;
    # the rays at +1..+7 deg are open.
    r = 300.0 * math.sin(math.radians(3.5))
    b = math.radians(-4.0)
    scan = cast_rays(0.0, 0.0, 0.0, N, S_R, np.array([[300 * math.cos(b), 300 * math.sin(b)]]),
                     np.array([r]))
    rows = scan.distance[BOW_RAYS]
    assert np.all(rows[:4] < 300.0) and np.all(rows[4:] == S_R)
    out = pooler.pool(scan.distance)
    assert out[BOW] == S_R
    assert np.all(out == S_R)


def test_fig_2_4_1b_from_cast_rays(pooler):
    # Two buoys leave only the ray at +1 deg open (a 2 deg gap, about 10.5 m wide at 300 m).
    ra, ba = 300.0 * math.sin(math.radians(3.5)), math.radians(-4.0)
    rb, bb = 300.0 * math.sin(math.radians(3.0)), math.radians(5.0)
    centres = np.array([[300 * math.cos(ba), 300 * math.sin(ba)],
                        [300 * math.cos(bb), 300 * math.sin(bb)]])
    scan = cast_rays(0.0, 0.0, 0.0, N, S_R, centres, np.array([ra, rb]))
    rows = scan.distance[BOW_RAYS]
    open_ray = np.flatnonzero(rows == S_R)
    assert open_ray.tolist() == [4]                                    # the ray at +1 deg
    out = pooler.pool(scan.distance)
    blocked = np.delete(rows, 4)
    assert out[BOW] < S_R / 2
    assert blocked.min() <= out[BOW] <= blocked.max()
    assert out[BOW] in rows
    assert out[BOW] == feasibility_pooling_reference(rows, W, THETA)


@pytest.mark.parametrize("x", [0.0, 1.0, 100.0, 300.0, W / THETA, 719.0, 720.0, 1000.0, S_R])
def test_all_rays_equal_pool_to_that_value(pooler, x):
    out = pooler.pool(np.full(N, x))
    assert np.all(out == x)
    assert feasibility_pooling_reference([x] * 8, W, THETA) == x


@pytest.mark.parametrize("x,expected", [
    # one open ray between blockers spans 2 ray spacings: 2 d with d = theta x
    (300.0, 300.0),     # 2 d = 20.9 m < W: the single open ray is too narrow
    (350.0, 350.0),     # 2 d = 24.4 m < W
    (400.0, S_R),       # 2 d = 27.9 m > W (although d = 14.0 m alone is narrower than W)
    (700.0, S_R),       # 2 d = 48.9 m > W
])
def test_single_ray_gap_short_vs_long_distance(pooler, x, expected):
    rows = [x, x, x, S_R, x, x, x, x]
    check_bow(pooler, rows, expected)


def test_arc_wider_than_W_opens_even_without_gap(pooler):
    # Beyond W / theta = 719 m a single ray's arc exceeds W: any candidate there has an opening.
    check_bow(pooler, [800.0] * 4 + [S_R] + [800.0] * 3, S_R)
    check_bow(pooler, [800.0] * 8, 800.0)          # nothing beyond: the sector maximum
    check_bow(pooler, [715.0] * 4 + [S_R] + [715.0] * 3, S_R)   # 1.5 d > W already at 715 m


@pytest.mark.parametrize("rows,expected", [
    # interior run: (k + 1) d with d = 10.47 m at 300 m
    ([300, 300, 300, 1500, 300, 300, 300, 300], 300.0),      # k = 1: 15.7 m
    ([300, 300, 1500, 1500, 300, 300, 300, 300], S_R),       # k = 2: 26.2 m, exactly enough
    # run at the start of the sector: (k + 1) d
    ([1500, 300, 300, 300, 300, 300, 300, 300], 300.0),      # k = 1: 20.9 m
    ([1500, 1500, 300, 300, 300, 300, 300, 300], S_R),       # k = 2: 31.4 m, exactly enough
])
def test_gap_of_exactly_enough_rays(pooler, rows, expected):
    check_bow(pooler, rows, expected)


@pytest.mark.parametrize("rows,expected", [
    ([300, 300, 300, 300, 300, 300, 300, 1500], 300.0),      # k = 1: 20.9 m
    ([300, 300, 300, 300, 300, 300, 1500, 1500], S_R),       # k = 2: 31.4 m
])
def test_run_at_sector_end_counts_like_run_at_start(pooler, rows, expected):
    # The symmetric reading credits (k + 1) d wherever the run lies. Algorithm 1 as printed
    # credited only k d at the end of a sector (reset to 0, no closing blocker), so the second
    # row pooled to 300 while its mirror [1500, 1500, 300 x 6] pooled to 1500.
    check_bow(pooler, rows, expected)
    check_bow(pooler, rows[::-1], expected)


def test_second_candidate_without_opening_is_returned(pooler):
    # x_c = 200 (d = 6.98): the 5 rays beyond 200 form one run, 6 d = 41.9 m > W -> opening.
    # x_c = 350 (d = 12.22): only the 1500 ray is beyond -> 2 d = 24.4 m < W -> no opening.
    check_bow(pooler, [200, 200, 200, 350, 350, 1500, 350, 350], 350.0)


def test_zero_reading_pins_the_sector_to_zero(pooler):
    # x_c = 0 has arc d = 0, so no opening can be found: a touching obstacle anywhere in the
    # sector makes the pooled distance 0.
    check_bow(pooler, [0, 1500, 1500, 1500, 1500, 1500, 1500, 1500], 0.0)
    check_bow(pooler, [1500, 1500, 1500, 0, 1500, 1500, 1500, 1500], 0.0)


def test_single_ray_sector_pools_to_its_reading():
    p = SectorPooler(36, 9, 10.0, 60.0, 1000.0)
    assert 1 in p.sizes.tolist()
    x = np.linspace(10.0, 990.0, 36)
    out = p.pool(x)
    for k in np.flatnonzero(p.sizes == 1):
        assert out[k] == x[p.starts[k]]


# --------------------------------------------------------------------------------------------
# Vectorised SectorPooler.pool == feasibility_pooling_reference
# --------------------------------------------------------------------------------------------
def random_scan(rng, n, s_r, x_open):
    mode = rng.integers(0, 6)
    if mode == 0:                                       # continuous
        x = rng.uniform(0.0, s_r, n)
    elif mode == 1:                                     # rounded: many ties
        q = rng.choice([25.0, 50.0, 100.0, 250.0])
        x = np.round(rng.uniform(0.0, s_r, n) / q) * q
    elif mode == 2:                                     # piecewise-constant obstacles
        x = np.full(n, s_r)
        i = 0
        while i < n:
            w = int(rng.integers(1, 12))
            if rng.random() < 0.5:
                x[i:i + w] = np.round(rng.uniform(0.0, s_r), int(rng.integers(0, 2)))
            i += w
    elif mode == 3:                                     # mostly no return, a few hits
        x = np.full(n, s_r)
        hit = rng.random(n) < 0.15
        x[hit] = rng.uniform(0.0, s_r, hit.sum())
    elif mode == 4:                                     # around the W/theta shortcut
        x = np.clip(x_open + rng.normal(0.0, 30.0, n), 0.0, s_r)
    else:                                               # mixture incl. zeros and range
        x = rng.choice([0.0, s_r, rng.uniform(0, s_r), rng.uniform(0, s_r), 300.0], n)
    if rng.random() < 0.3:                              # a touching obstacle
        x[rng.integers(0, n, 2)] = 0.0
    return np.clip(x, 0.0, s_r)


@pytest.mark.parametrize("n,d,g,w,s_r,count", [
    (180, 9, 10.0, 25.1, 1500.0, 250),
    (180, 9, 10.0, 25.1, 500.0, 80),      # S_r below W/theta: every return is a candidate
    (64, 5, 4.0, 10.0, 800.0, 120),
    (36, 9, 10.0, 60.0, 1500.0, 120),     # sectors of 1 and 2 rays
    (360, 9, 10.0, 25.1, 1500.0, 30),
])
def test_pool_equals_reference_on_random_scans(n, d, g, w, s_r, count):
    rng = np.random.default_rng(n * 1000 + d)
    p = SectorPooler(n, d, g, w, s_r)
    theta = 2.0 * math.pi / n
    sectors = [slice(int(s), int(s + m)) for s, m in zip(p.starts, p.sizes)]
    n_not_max = 0
    for _ in range(count):
        x = random_scan(rng, n, s_r, w / theta)
        out = p.pool(x.copy())
        ref = [feasibility_pooling_reference(x[sl], w, theta) for sl in sectors]
        assert out.tolist() == ref
        n_not_max += sum(r < x[sl].max() for r, sl in zip(ref, sectors))
    assert n_not_max > count // 4                   # pooling is not just max pooling here


def test_all_range_scan_pools_to_range(pooler):
    assert np.all(pooler.pool(np.full(N, S_R)) == S_R)


def _open_threshold_cases(n, count=3):
    """Widths W with theta * nextafter(W / theta) == W, where the extra arithmetic is exact."""
    theta = 2.0 * math.pi / n
    cases = []
    for w in np.linspace(5.0, 100.0, 20001):
        w = float(w)
        v = float(np.nextafter(w / theta, np.inf))
        d = theta * v
        if d == w and (1.5 * d) - 0.5 * d == d:
            cases.append((w, v))
            if len(cases) == count:
                break
    return cases


_THRESHOLD_CASES = _open_threshold_cases(8)


def test_threshold_cases_exist():
    assert len(_THRESHOLD_CASES) == 3
    for w, v in _THRESHOLD_CASES:
        assert v > w / (2.0 * math.pi / 8) and (2.0 * math.pi / 8) * v == w


@pytest.mark.parametrize("w,v", _THRESHOLD_CASES)
def test_pool_equals_reference_just_above_w_over_theta(w, v):
    # A candidate just above W/theta (as a float) can still have theta * x_c == W exactly; the
    # vectorised shortcut must use the same float product as the oracle and agree with it.
    # (N = 8, D = 4: four 2-ray sectors.)
    p = SectorPooler(8, 4, 1.0, w, 1e4)
    assert p.sizes.tolist() == [2, 2, 2, 2]
    x = np.full(8, 1e4)
    x[0] = v
    ref = feasibility_pooling_reference(x[:2], w, p.theta)
    assert p.pool(x)[0] == ref
    # Alone in its sector (no free ray, k = 0 opening of width d == W, not > W): pooled is v.
    x[1] = v
    assert feasibility_pooling_reference(x[:2], w, p.theta) == v == p.pool(x)[0]


# --------------------------------------------------------------------------------------------
# Hypothesis properties of pooling
# --------------------------------------------------------------------------------------------
reading = st.one_of(st.sampled_from([0.0, 100.0, 300.0, 450.0, 500.0, W / THETA, S_R]),
                    st.floats(0.0, S_R, allow_nan=False))
scans = st.lists(reading, min_size=N, max_size=N).map(np.array)


@settings(max_examples=200, deadline=None)
@given(scans)
def test_pooled_lies_between_sector_min_and_max(x):
    p = SectorPooler(N, D, GAMMA, W, S_R)
    out = p.pool(x.copy())
    for k, (s, m) in enumerate(zip(p.starts, p.sizes)):
        rows = x[s:s + m]
        assert rows.min() <= out[k] <= rows.max()
        assert out[k] in rows                             # always one of the readings


_END_GAP = scan_with_bow([300, 300, 300, 300, 300, 300, 1500, 1500])


@settings(max_examples=200, deadline=None)
@example(_END_GAP)
@given(scans)
def test_mirrored_scan_gives_mirrored_sectors(x):
    # Reversing the ray order mirrors the world (ray i <-> ray N-1-i, sector k <-> D-1-k); a
    # reachable distance should not depend on which side of the sector an opening lies.
    # _END_GAP: bow sector [300 x 6, 1500, 1500]; as printed, Algorithm 1 pooled it to 300 but
    # its mirror to 1500 (see test_run_at_sector_end_counts_like_run_at_start).
    p = SectorPooler(N, D, GAMMA, W, S_R)
    out = p.pool(x.copy())
    mirrored = p.pool(x[::-1].copy())
    assert out.tolist() == mirrored[::-1].tolist()


# --------------------------------------------------------------------------------------------
# Sector velocities from cast_rays on target-ship hulls
# --------------------------------------------------------------------------------------------
def make_world(ships, x=0.0, y=0.0, psi=0.0, circles=None):
    from colav.world.obstacles import StaticCircles

    kw = {}
    if circles is not None:
        kw["circles"] = StaticCircles(np.asarray(circles[0], float), np.asarray(circles[1], float))
    return World(path=Path([[0.0, 0.0], [1000.0, 0.0]]), own=VesselState(x, y, psi, 0, 0, 0),
                 hull_length=3.0, hull_beam=1.0, ships=ships, **kw)


def sense(world, pooler):
    a, b, vel, owner = world.ship_segments(within=pooler.max_range)
    c = world.circles
    o = world.own
    scan = cast_rays(o.x, o.y, o.psi, pooler.n_rays, pooler.max_range,
                     c.centers if len(c) else None, c.radii if len(c) else None,
                     a, b, vel, owner)
    return scan, pooler.velocities(o.psi, scan.distance, scan.velocity, scan.moving)


def ship_at(own_xy, own_psi, rel_bearing_deg, rng_m, course, speed, length=60.0, beam=40.0):
    phi = own_psi + math.radians(rel_bearing_deg)
    pos = (own_xy[0] + rng_m * math.cos(phi), own_xy[1] + rng_m * math.sin(phi))
    return pos, course, speed, length, beam


def ships_of(*specs):
    pos, course, speed, length, beam = zip(*specs)
    return TargetShips(list(pos), list(course), list(speed), list(length), list(beam))


@pytest.mark.parametrize("psi", [0.0, 2.0, -1.0])
def test_head_on_ship_dead_ahead(pooler, psi):
    own = (100.0, -50.0)
    ships = ships_of(ship_at(own, psi, 0.0, 300.0, psi + math.pi, 5.0))
    scan, v = sense(make_world(ships, *own, psi), pooler)
    assert scan.moving[BOW_RAYS].any()
    assert v[BOW] == pytest.approx([0.0, 5.0], abs=1e-9)           # towards the own ship
    assert np.all(np.delete(v, BOW, axis=0) == 0.0)


@pytest.mark.parametrize("psi", [0.0, 2.0])
def test_ship_dead_ahead_moving_away(pooler, psi):
    ships = ships_of(ship_at((0.0, 0.0), psi, 0.0, 300.0, psi, 5.0))
    _, v = sense(make_world(ships, 0.0, 0.0, psi), pooler)
    assert v[BOW] == pytest.approx([0.0, -5.0], abs=1e-9)


@pytest.fixture(scope="module")
def pooler6():
    # Uniform 6-sector layout (30 rays each); sector 4 spans bearings 60..120 deg, centre +90.
    p = SectorPooler(N, 6, 1e-3, W, S_R)
    assert p.sizes.tolist() == [30] * 6
    assert math.degrees(p.centre[4]) == pytest.approx(90.0, abs=1e-9)
    assert math.degrees(p.centre[1]) == pytest.approx(-90.0, abs=1e-9)
    return p


def test_starboard_beam_ship_heading_north_is_counter_clockwise(pooler6):
    # Own ship at the origin heading north; target on the starboard beam (east, bearing +90)
    # heading north. The centre line points east, (0, 1); the clockwise tangent there points
    # south, (-1, 0); a northbound velocity is counter-clockwise: v_x = -5. Along the line it
    # has no component: v_y = 0.
    ships = ships_of(((0.0, 500.0), 0.0, 5.0, 60.0, 12.0))
    scan, v = sense(make_world(ships), pooler6)
    assert scan.moving.sum() >= 2
    assert v[4] == pytest.approx([-5.0, 0.0], abs=1e-9)
    assert np.all(np.delete(v, 4, axis=0) == 0.0)


def test_starboard_beam_ship_heading_south_is_clockwise(pooler6):
    ships = ships_of(((0.0, 500.0), math.pi, 5.0, 60.0, 12.0))
    _, v = sense(make_world(ships), pooler6)
    assert v[4] == pytest.approx([5.0, 0.0], abs=1e-9)


def test_port_beam_mirror_flips_v_x(pooler6):
    # Mirror image of the starboard-beam case: west, heading north -> clockwise: v_x = +5.
    ships = ships_of(((0.0, -500.0), 0.0, 5.0, 60.0, 12.0))
    _, v = sense(make_world(ships), pooler6)
    assert v[1] == pytest.approx([5.0, 0.0], abs=1e-9)


def test_decomposition_uses_the_sector_centre_line(pooler):
    # Starboard-quarter sector 8 has its centre line at +127 deg. A ship at bearing 100 deg (in
    # that sector but off the centre line) sailing along course 127 + 180 deg moves straight
    # towards the own ship along the centre line: (v_x, v_y) = (0, +speed); sailing along
    # 127 + 90 deg it moves clockwise: (+speed, 0).
    for course_deg, expected in [(127.0 + 180.0, [0.0, 4.0]), (127.0 + 90.0, [4.0, 0.0]),
                                 (127.0, [0.0, -4.0]), (127.0 - 90.0, [-4.0, 0.0])]:
        ships = ships_of(ship_at((0.0, 0.0), 0.0, 100.0, 600.0, math.radians(course_deg), 4.0))
        scan, v = sense(make_world(ships), pooler)
        assert scan.moving[127:].any() and not scan.moving[:127].any()
        assert v[8] == pytest.approx(expected, abs=1e-9)


SCENE = [  # (bearing deg, range m, course rad, speed m/s), relative to own heading 0.3 rad
    (0.0, 400.0, 0.3 + math.pi + 0.2, 5.0),
    (35.0, 700.0, 1.0, 7.0),
    (-60.0, 300.0, -2.0, 3.0),
    (120.0, 900.0, 0.3, 6.0),
    (-140.0, 500.0, 2.5, 9.0),
]


def test_mirrored_scene_flips_v_x_and_keeps_v_y(pooler):
    psi = 0.3
    specs = [ship_at((0.0, 0.0), psi, b, r, c, s) for b, r, c, s in SCENE]
    _, v = sense(make_world(ships_of(*specs), 0.0, 0.0, psi), pooler)
    mirrored = [((p[0], -p[1]), -c, s, L, B) for p, c, s, L, B in specs]
    _, vm = sense(make_world(ships_of(*mirrored), 0.0, 0.0, -psi), pooler)
    assert np.count_nonzero(np.any(v != 0.0, axis=1)) == 5
    assert np.allclose(v[:, 0], -vm[::-1, 0], atol=1e-9)
    assert np.allclose(v[:, 1], vm[::-1, 1], atol=1e-9)


def test_rotated_scene_gives_the_same_sector_velocities(pooler):
    specs = [ship_at((0.0, 0.0), 0.3, b, r, c, s) for b, r, c, s in SCENE]
    _, v = sense(make_world(ships_of(*specs), 0.0, 0.0, 0.3), pooler)
    alpha = 1.7
    ca, sa = math.cos(alpha), math.sin(alpha)
    rot = [((ca * p[0] - sa * p[1], sa * p[0] + ca * p[1]), c + alpha, s, L, B)
           for p, c, s, L, B in specs]
    _, vr = sense(make_world(ships_of(*rot), 0.0, 0.0, 0.3 + alpha), pooler)
    assert np.allclose(v, vr, atol=1e-9)


def test_static_return_nearest_gives_zero_velocity(pooler):
    # A broadside ship (course east, 5 m/s) 600 m ahead spans bearings -14..+14 deg (sectors
    # 3, 4, 5). A buoy at 200 m on the bow hides it from the rays at +-1 deg, so the bow
    # sector's closest return is static -> (0, 0), while sectors 3 and 5 report the ship:
    # centre line at -+16 deg, v = (0, 5) -> v_x = 5 cos(16 deg), v_y = -+5 sin(16 deg).
    # A second ship alone in sector 6 (centre +34 deg) heads straight at the own ship.
    ships = ships_of(ship_at((0.0, 0.0), 0.0, 0.0, 600.0, math.pi / 2, 5.0, length=300,
                             beam=20),
                     ship_at((0.0, 0.0), 0.0, 34.0, 500.0, math.radians(34.0 + 180.0), 3.0))
    scan, v = sense(make_world(ships, circles=([[200.0, 0.0]], [10.0])), pooler)
    assert scan.static[BOW_RAYS].any() and scan.moving[BOW_RAYS].any()
    assert np.all(v[BOW] == 0.0)
    c16, s16 = math.cos(math.radians(16.0)), math.sin(math.radians(16.0))
    assert v[5] == pytest.approx([5.0 * c16, -5.0 * s16], abs=1e-9)
    assert v[3] == pytest.approx([5.0 * c16, 5.0 * s16], abs=1e-9)
    assert v[6] == pytest.approx([0.0, 3.0], abs=1e-9)
    assert np.all(v[[0, 1, 2, 7, 8]] == 0.0)


def test_no_moving_returns_give_zero_velocities(pooler):
    x = np.full(N, S_R)
    x[40:60] = 300.0
    vel = np.tile([3.0, -2.0], (N, 1))                   # ignored where not moving
    assert np.all(pooler.velocities(0.4, x, vel, np.zeros(N, bool)) == 0.0)
    moving = np.zeros(N, bool)
    moving[100] = True                                    # a moving return, but not the closest
    x[100] = 900.0
    x[95] = 800.0
    v = pooler.velocities(0.4, x, vel, moving)
    assert np.all(v == 0.0)


def test_closest_ray_of_the_sector_decides(pooler):
    # Two ships in the 53-ray starboard-quarter sector: the nearer one gives the velocity.
    near = ship_at((0.0, 0.0), 0.0, 150.0, 250.0, math.radians(127.0 + 180.0), 2.0)
    far = ship_at((0.0, 0.0), 0.0, 100.0, 700.0, math.radians(127.0 + 90.0), 8.0)
    scan, v = sense(make_world(ships_of(far, near)), pooler)
    assert set(scan.target[127:][scan.moving[127:]].tolist()) == {0, 1}
    assert v[8] == pytest.approx([0.0, 2.0], abs=1e-9)


def test_moving_pooling_reports_the_nearest_ship_return():
    """A ship covering a few rays of a wide sector: feasibility pooling reads the sector as free
    (there is an opening beside the ship), the "nearest" mode reports the ship's distance."""
    p = SectorPooler(N, D, GAMMA, W, S_R)
    x = np.full(N, S_R)
    moving = np.zeros(N, bool)
    x[10:16], moving[10:16] = 500.0, True       # a ship abeam to port, sector 0 (53 rays)
    x[170:173] = 300.0                          # a static rock on the other side, sector 8
    feas = p.pool(x)
    near = p.pool(x, moving)
    assert feas[0] == S_R and near[0] == 500.0
    assert feas[8] == near[8] == S_R            # static returns keep feasibility pooling
    mirrored = p.pool(x[::-1], moving[::-1])
    assert np.array_equal(mirrored, near[::-1])


def test_env_uses_moving_pooling_by_default():
    from colav.envs.colav_env import ColavEnv

    assert ColavEnv().config.sensor.moving_pooling == "nearest"
    with pytest.raises(ValueError):
        ColavEnv(sensor={"moving_pooling": "max"})

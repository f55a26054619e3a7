"""Ray casting (colav.sensing.rangefinder): analytic geometry, a brute-force oracle, symmetries.

Conventions under test: world x north, y east [m]; heading psi clockwise from north; ray ``i``
has body bearing ``-pi + (i + 0.5) 2pi/N`` (positive to starboard), so the world direction of
ray ``i`` is ``psi + bearing_i`` and ray ``i`` mirrors ray ``N-1-i``.

Every expected distance here is computed independently of ``cast_rays`` (closed-form ray-circle
quadratic, Cramer's rule for ray-segment, slab method for boxes, plain Python double loops).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from colav.dynamics.cybership2 import VesselState
from colav.sensing.rangefinder import cast_rays, ray_angles
from colav.world.obstacles import TargetShips
from colav.world.path import Path
from colav.world.world import World

N = 180
S_R = 1500.0
TOL = 1e-6
STEP = 2.0 * math.pi / N


# --------------------------------------------------------------------------------------------
# Independent closed-form helpers (no code shared with the module under test)
# --------------------------------------------------------------------------------------------
def bearing(i: int, n: int = N) -> float:
    return -math.pi + (i + 0.5) * 2.0 * math.pi / n


def ray_circle(ox, oy, phi, cx, cy, r, s_r=S_R) -> float:
    """Smallest t >= 0 with |o + t u - c| = r (u = (cos phi, sin phi)); 0 inside; s_r if none."""
    ux, uy = math.cos(phi), math.sin(phi)
    fx, fy = ox - cx, oy - cy
    # t^2 + 2 B t + C = 0
    B = fx * ux + fy * uy
    C = fx * fx + fy * fy - r * r
    if C <= 0.0:
        return 0.0
    disc = B * B - C
    if disc < 0.0:
        return s_r
    t = -B - math.sqrt(disc)       # C > 0: both roots have the sign of -B
    if t < 0.0 or t >= s_r:
        return s_r
    return t


def ray_segment(ox, oy, phi, a, b, s_r=S_R) -> float:
    """t >= 0 with o + t u = a + s (b - a), 0 <= s <= 1 (Cramer's rule); s_r if none."""
    ux, uy = math.cos(phi), math.sin(phi)
    ex, ey = b[0] - a[0], b[1] - a[1]
    wx, wy = a[0] - ox, a[1] - oy
    # [ux  -ex] [t]   [wx]
    # [uy  -ey] [s] = [wy]
    det = -ux * ey + ex * uy
    if abs(det) < 1e-12 * max(1.0, math.hypot(ex, ey)):
        return s_r
    t = (-wx * ey + ex * wy) / det
    s = (ux * wy - uy * wx) / det
    if t < 0.0 or s < -1e-9 or s > 1.0 + 1e-9 or t >= s_r:
        return s_r
    return t


def ray_box(ox, oy, phi, lo, hi, s_r=S_R) -> float:
    """Slab method for an axis-aligned box [lo, hi] (north, east); exit distance from inside."""
    u = (math.cos(phi), math.sin(phi))
    o = (ox, oy)
    tmin, tmax = -math.inf, math.inf
    for k in range(2):
        t1 = (lo[k] - o[k]) / u[k]
        t2 = (hi[k] - o[k]) / u[k]
        tmin = max(tmin, min(t1, t2))
        tmax = min(tmax, max(t1, t2))
    if tmax < max(tmin, 0.0):
        return s_r
    t = tmin if tmin >= 0.0 else tmax     # outside: entry; inside: exit (the edge hit)
    return t if t < s_r else s_r


def box_edges(lo, hi):
    corners = np.array([[lo[0], lo[1]], [hi[0], lo[1]], [hi[0], hi[1]], [lo[0], hi[1]]], float)
    return corners, np.roll(corners, -1, axis=0)


def heading_vectors(psi):
    """Bow direction and starboard direction in world (north, east)."""
    return (np.array([math.cos(psi), math.sin(psi)]),
            np.array([-math.sin(psi), math.cos(psi)]))


def world_with_ships(ships: TargetShips, x=0.0, y=0.0, psi=0.0) -> World:
    return World(path=Path([[0.0, 0.0], [1000.0, 0.0]]), own=VesselState(x, y, psi, 0, 0, 0),
                 hull_length=3.0, hull_beam=1.0, ships=ships)


# --------------------------------------------------------------------------------------------
# ray_angles
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize("n", [4, 8, 36, 180, 360])
def test_ray_angles_formula_order_and_mirror(n):
    th = ray_angles(n)
    assert th.shape == (n,)
    expected = np.array([bearing(i, n) for i in range(n)])
    assert np.allclose(th, expected, rtol=0, atol=1e-14)
    assert np.all(np.diff(th) > 0)
    assert np.allclose(np.diff(th), 2 * math.pi / n, rtol=0, atol=1e-12)
    assert np.all(th > -math.pi) and np.all(th < math.pi)
    assert np.allclose(th + th[::-1], 0.0, rtol=0, atol=1e-12)     # ray i mirrors ray N-1-i


def test_ray_angles_n180_are_odd_degrees():
    deg = np.degrees(ray_angles(180))
    assert np.allclose(deg, np.arange(-179, 180, 2), rtol=0, atol=1e-9)
    assert np.isclose(deg[89], -1.0) and np.isclose(deg[90], 1.0)    # either side of the bow
    assert np.isclose(deg[0], -179.0) and np.isclose(deg[-1], 179.0)  # either side of the stern


@pytest.mark.parametrize("k", [0, 1, 44, 89, 90, 135, 178, 179])
@pytest.mark.parametrize("psi", [0.0, 2.0, -2.9])
def test_tiny_circle_on_a_ray_bearing_is_seen_by_that_ray_only(k, psi):
    # 1 m radius at 800 m subtends +-0.07 deg, far less than the 1 deg half-step between rays.
    phi = psi + bearing(k)
    ox, oy = 30.0, -70.0
    c = np.array([[ox + 800.0 * math.cos(phi), oy + 800.0 * math.sin(phi)]])
    scan = cast_rays(ox, oy, psi, N, S_R, c, np.array([1.0]))
    assert scan.distance[k] == pytest.approx(799.0, abs=TOL)
    others = np.delete(scan.distance, k)
    assert np.all(others == S_R)
    assert scan.static[k] and scan.static.sum() == 1
    assert not scan.moving.any()


# --------------------------------------------------------------------------------------------
# Circles against the closed-form quadratic
# --------------------------------------------------------------------------------------------
CIRCLE = (400.0, 250.0, 80.0)
POSES = [
    (0.0, 0.0, 0.0),
    (0.0, 0.0, 1.3),
    (100.0, -300.0, -2.4),
    (-500.0, 900.0, math.pi),
    (900.0, 250.0, 0.5),
    (400.0 - 1440.0, 250.0, 0.05),     # circle near the range limit: some hits beyond S_r
    (400.0, 250.0 - 150.0, 7.5),       # heading beyond 2 pi
]


@pytest.mark.parametrize("pose", POSES)
def test_circle_distances_match_closed_form(pose):
    x, y, psi = pose
    cx, cy, r = CIRCLE
    scan = cast_rays(x, y, psi, N, S_R, np.array([[cx, cy]]), np.array([r]))
    expected = np.array([ray_circle(x, y, psi + bearing(i), cx, cy, r) for i in range(N)])
    hit = expected < S_R
    assert hit.any() and (~hit).any()                          # the pose is informative
    assert np.allclose(scan.distance, expected, rtol=0, atol=TOL)
    assert np.all(scan.distance[~hit] == S_R)                  # misses give exactly the range
    assert np.array_equal(scan.static, hit)
    assert not scan.moving.any() and np.all(scan.target == -1)
    assert np.all(scan.velocity == 0.0)


def test_circle_partly_beyond_range_has_rays_at_range():
    # Nearest point at 1460 m on the bow; the rays towards the circle's flanks hit beyond 1500 m.
    cx, cy, r = 1760.0, 0.0, 300.0
    scan = cast_rays(0.0, 0.0, 0.0, N, S_R, np.array([[cx, cy]]), np.array([r]))
    expected = np.array([ray_circle(0, 0, bearing(i), cx, cy, r, s_r=math.inf)
                         for i in range(N)])
    beyond = (expected >= S_R) & np.isfinite(expected)
    assert beyond.any()                                         # geometry hits, but too far
    assert np.all(scan.distance[beyond] == S_R)
    inside = expected < S_R
    assert inside.any()
    assert np.allclose(scan.distance[inside], expected[inside], rtol=0, atol=TOL)


@pytest.mark.parametrize("d", [1550.01, 1600.0, 5000.0])
def test_circle_beyond_range_gives_all_range(d):
    for psi in (0.0, 1.0, -2.0):
        scan = cast_rays(0.0, 0.0, psi, N, S_R, np.array([[d, 0.0]]), np.array([50.0]))
        assert np.all(scan.distance == S_R)
        assert not scan.static.any() and not scan.moving.any()


def test_circle_just_inside_range_on_a_ray_is_seen():
    # Nearest point 1499.5 m away exactly on ray 90's bearing.
    phi = bearing(90)
    c = np.array([[1549.5 * math.cos(phi), 1549.5 * math.sin(phi)]])
    scan = cast_rays(0.0, 0.0, 0.0, N, S_R, c, np.array([50.0]))
    assert scan.distance[90] == pytest.approx(1499.5, abs=TOL)


@pytest.mark.parametrize("pos", [(400.0, 250.0), (430.0, 200.0), (400.0, 329.0)])
@pytest.mark.parametrize("psi", [0.0, 2.2])
def test_own_ship_inside_circle_reads_zero(pos, psi):
    cx, cy, r = CIRCLE
    far = np.array([[cx, cy], [cx + 600.0, cy]])      # a second, distant circle changes nothing
    scan = cast_rays(pos[0], pos[1], psi, N, S_R, far, np.array([r, 30.0]))
    assert np.all(scan.distance == 0.0)
    assert scan.static.all()


# --------------------------------------------------------------------------------------------
# Segments against closed forms
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize("psi", [0.0, 0.7, -2.0])
@pytest.mark.parametrize("D,L", [(600.0, 400.0), (300.0, 50.0), (1000.0, 5000.0)])
def test_wall_across_the_bow_hits_at_D_over_cos(psi, D, L):
    o = np.array([120.0, -40.0])
    h, sb = heading_vectors(psi)
    a, b = o + D * h - L * sb, o + D * h + L * sb
    scan = cast_rays(o[0], o[1], psi, N, S_R, seg_a=a[None], seg_b=b[None],
                     seg_velocity=np.zeros((1, 2)), seg_target=np.array([-1]))
    th = ray_angles(N)
    expected = np.full(N, S_R)
    ahead = np.cos(th) > 0
    t = D / np.cos(th[ahead])
    within = (np.abs(D * np.tan(th[ahead])) <= L) & (t < S_R)
    expected[np.flatnonzero(ahead)[within]] = t[within]
    assert np.allclose(scan.distance, expected, rtol=0, atol=TOL)
    assert np.array_equal(scan.static, expected < S_R)
    if L > 1000:   # partly beyond range: exactly the rays with D / cos(theta) < S_r hit
        assert (expected < S_R).sum() == np.sum(np.abs(th) < math.acos(D / S_R))
        assert (expected == S_R).sum() > N // 2


@pytest.mark.parametrize("psi", [0.0, 1.1, -3.0])
@pytest.mark.parametrize("L1,L2", [(200.0, 200.0), (60.0, 300.0), (400.0, 10.0)])
def test_wall_astern_wraps_around_the_stern(psi, L1, L2):
    # Segment behind the ship from L1 to port to L2 to starboard: its ray interval contains the
    # +-180 deg direction, i.e. rays at both ends of the index range.
    D = 250.0
    o = np.array([-60.0, 75.0])
    h, sb = heading_vectors(psi)
    a, b = o - D * h - L1 * sb, o - D * h + L2 * sb
    for seg in ((a, b), (b, a)):                  # endpoint order must not matter
        scan = cast_rays(o[0], o[1], psi, N, S_R, seg_a=seg[0][None], seg_b=seg[1][None],
                         seg_velocity=np.zeros((1, 2)), seg_target=np.array([-1]))
        expected = np.array([ray_segment(o[0], o[1], psi + bearing(i), a, b) for i in range(N)])
        th = ray_angles(N)
        # closed form in the body frame: behind the ship, starboard offset = D tan(pi - |theta|)
        behind = np.cos(th) < 0
        off = -D * np.tan(th)                  # starboard offset where the ray meets the line
        exp_body = np.where(behind & (off >= -L1) & (off <= L2), D / np.abs(np.cos(th)), S_R)
        assert np.allclose(expected, exp_body, rtol=0, atol=1e-6)
        assert np.allclose(scan.distance, expected, rtol=0, atol=TOL)
        assert scan.distance[0] < S_R and scan.distance[N - 1] < S_R     # the wrap
        assert np.all(scan.distance[60:120] == S_R)                       # nothing ahead


def test_segment_partly_beyond_range_is_cut_at_range():
    # Oblique segment from 900 m to 2500 m ahead-starboard: rays beyond S_r read exactly S_r.
    a, b = np.array([900.0, 100.0]), np.array([2000.0, 1500.0])
    scan = cast_rays(0.0, 0.0, 0.0, N, S_R, seg_a=a[None], seg_b=b[None])
    expected_inf = np.array([ray_segment(0, 0, bearing(i), a, b, s_r=math.inf)
                             for i in range(N)])
    assert np.any((expected_inf > S_R) & np.isfinite(expected_inf))
    assert np.any(expected_inf < S_R)
    expected = np.where(expected_inf < S_R, expected_inf, S_R)
    assert np.allclose(scan.distance, expected, rtol=0, atol=TOL)


def test_segment_entirely_beyond_range_is_culled():
    a, b = np.array([1600.0, -500.0]), np.array([1600.0, 500.0])   # nearest point 1600 m
    scan = cast_rays(0.0, 0.0, 0.0, N, S_R, seg_a=a[None], seg_b=b[None])
    assert np.all(scan.distance == S_R)
    assert not scan.static.any()


BOX_LO, BOX_HI = (400.0, -100.0), (600.0, 100.0)


@pytest.mark.parametrize("pose", [
    (0.0, 0.0, 0.0),           # sees the south face only
    (0.0, -400.0, 0.4),        # sees the south and west faces (nearest of two edges wins)
    (900.0, 350.0, -2.5),      # sees the north and east faces
    (500.0, 0.0, 0.3),         # inside: every ray hits one of the four edges
    (420.0, 90.0, -1.9),       # inside, near a corner
])
@pytest.mark.parametrize("order", [[0, 1, 2, 3], [3, 1, 0, 2]])
def test_square_polygon_edges_match_slab_method(pose, order):
    x, y, psi = pose
    a, b = box_edges(BOX_LO, BOX_HI)
    a, b = a[order], b[order]
    scan = cast_rays(x, y, psi, N, S_R, seg_a=a, seg_b=b, seg_velocity=np.zeros((4, 2)),
                     seg_target=np.full(4, -1))
    expected = np.array([ray_box(x, y, psi + bearing(i), BOX_LO, BOX_HI) for i in range(N)])
    assert np.allclose(scan.distance, expected, rtol=0, atol=TOL)
    if BOX_LO[0] < x < BOX_HI[0] and BOX_LO[1] < y < BOX_HI[1]:
        assert np.all(expected < S_R) and scan.static.all()


# --------------------------------------------------------------------------------------------
# Nearest-obstacle selection and the winner's attributes
# --------------------------------------------------------------------------------------------
def wall(D, L, psi=0.0, o=(0.0, 0.0)):
    h, sb = heading_vectors(psi)
    o = np.asarray(o, float)
    return o + D * h - L * sb, o + D * h + L * sb


def test_circle_in_front_of_a_moving_segment():
    a, b = wall(600.0, 300.0)
    v = np.array([[-2.0, 1.5]])
    scan = cast_rays(0.0, 0.0, 0.0, N, S_R, np.array([[300.0, 0.0]]), np.array([30.0]),
                     a[None], b[None], v, np.array([3]))
    circ = np.array([ray_circle(0, 0, bearing(i), 300.0, 0.0, 30.0) for i in range(N)])
    seg = np.array([ray_segment(0, 0, bearing(i), a, b) for i in range(N)])
    on_circle, on_wall = circ < S_R, (circ == S_R) & (seg < S_R)
    assert on_circle.sum() == 6 and on_wall.sum() >= 16
    assert np.allclose(scan.distance, np.minimum(circ, seg), rtol=0, atol=TOL)
    assert np.all(scan.static[on_circle]) and not scan.moving[on_circle].any()
    assert np.all(scan.target[on_circle] == -1) and np.all(scan.velocity[on_circle] == 0.0)
    assert np.all(scan.moving[on_wall]) and not scan.static[on_wall].any()
    assert np.all(scan.target[on_wall] == 3)
    assert np.allclose(scan.velocity[on_wall], v[0])
    none = ~(on_circle | on_wall)
    assert not (scan.moving[none] | scan.static[none]).any()
    assert np.all(scan.velocity[none] == 0.0) and np.all(scan.target[none] == -1)


def test_moving_segment_in_front_of_a_circle():
    a, b = wall(200.0, 40.0)
    v = np.array([[4.0, 0.0]])
    scan = cast_rays(0.0, 0.0, 0.0, N, S_R, np.array([[700.0, 0.0]]), np.array([300.0]),
                     a[None], b[None], v, np.array([0]))
    seg = np.array([ray_segment(0, 0, bearing(i), a, b) for i in range(N)])
    circ = np.array([ray_circle(0, 0, bearing(i), 700.0, 0.0, 300.0) for i in range(N)])
    front = seg < S_R
    assert front.any() and np.all(circ[front] < S_R) and np.all(seg[front] < circ[front])
    assert np.allclose(scan.distance, np.minimum(seg, circ), rtol=0, atol=TOL)
    assert np.all(scan.moving[front]) and np.all(scan.target[front] == 0)
    assert np.allclose(scan.velocity[front], v[0])
    behind = (~front) & (circ < S_R)
    assert behind.any() and np.all(scan.static[behind]) and not scan.moving[behind].any()
    assert np.all(scan.velocity[behind] == 0.0)


def test_static_segment_in_front_of_a_moving_segment():
    land_a, land_b = wall(300.0, 30.0)
    ship_a, ship_b = wall(500.0, 200.0)
    seg_a, seg_b = np.array([ship_a, land_a]), np.array([ship_b, land_b])
    vel = np.array([[3.0, -1.0], [0.0, 0.0]])
    scan = cast_rays(0.0, 0.0, 0.0, N, S_R, seg_a=seg_a, seg_b=seg_b, seg_velocity=vel,
                     seg_target=np.array([1, -1]))
    land = np.array([ray_segment(0, 0, bearing(i), land_a, land_b) for i in range(N)]) < S_R
    ship = np.array([ray_segment(0, 0, bearing(i), ship_a, ship_b) for i in range(N)]) < S_R
    shadowed = land & ship
    visible = ship & ~land
    assert shadowed.any() and visible.any()
    assert np.all(scan.static[shadowed]) and not scan.moving[shadowed].any()
    assert np.all(scan.velocity[shadowed] == 0.0) and np.all(scan.target[shadowed] == -1)
    assert np.all(scan.moving[visible]) and np.all(scan.target[visible] == 1)
    assert np.allclose(scan.velocity[visible], [3.0, -1.0])


@pytest.mark.parametrize("gap", [5e-4, 0.5])
@pytest.mark.parametrize("static_first", [True, False])
def test_nearest_wins_between_close_parallel_walls(gap, static_first):
    # A static wall gap metres in front of a moving one (and the reverse): the nearer one wins.
    near_a, near_b = wall(500.0, 60.0)
    far_a, far_b = wall(500.0 + gap, 60.0)
    for near_is_static in (True, False):
        seg_a, seg_b = np.array([near_a, far_a]), np.array([near_b, far_b])
        tgt = np.array([-1, 4]) if near_is_static else np.array([4, -1])
        vel = np.where(tgt[:, None] >= 0, [[2.0, -3.0]], 0.0)
        order = [0, 1] if static_first else [1, 0]
        scan = cast_rays(0.0, 0.0, 0.0, N, S_R, seg_a=seg_a[order], seg_b=seg_b[order],
                         seg_velocity=vel[order], seg_target=tgt[order])
        hit = scan.distance < S_R
        expected = np.array([ray_segment(0, 0, bearing(i), near_a, near_b) for i in range(N)])
        assert hit.sum() >= 6
        assert np.allclose(scan.distance, expected, rtol=0, atol=TOL)
        assert np.all(scan.static[hit] == near_is_static)
        assert np.all(scan.moving[hit] == (not near_is_static))
        assert np.all(scan.target[hit] == (-1 if near_is_static else 4))


def test_segments_without_seg_target_are_static():
    a, b = wall(400.0, 100.0)
    scan = cast_rays(0.0, 0.0, 0.0, N, S_R, seg_a=a[None], seg_b=b[None])
    hit = scan.distance < S_R
    assert hit.any() and np.array_equal(scan.static, hit) and not scan.moving.any()


@pytest.mark.parametrize("ship_first", [True, False])
def test_tie_between_static_and_moving_return_counts_as_moving(ship_first):
    # A ship hull edge lying exactly on a land edge (same endpoints): "moving wins" a tie, so
    # the ray must report the ship as a whole: moving, its index and its velocity.
    a, b = wall(500.0, 50.0)
    seg_a, seg_b = np.array([a, a]), np.array([b, b])
    vel = np.array([[3.0, 4.0], [0.0, 0.0]])
    tgt = np.array([2, -1])
    if not ship_first:
        vel, tgt = vel[::-1], tgt[::-1]
    scan = cast_rays(0.0, 0.0, 0.0, N, S_R, seg_a=seg_a, seg_b=seg_b, seg_velocity=vel,
                     seg_target=tgt)
    hit = scan.distance < S_R
    assert hit.sum() >= 4
    assert np.all(scan.moving[hit]) and not scan.static[hit].any()
    assert np.all(scan.target[hit] == 2)
    assert np.allclose(scan.velocity[hit], [3.0, 4.0])


def test_integer_range_behaves_like_float_range():
    # S_r given as an int (e.g. SensorConfig(range=1500)) must not truncate distances nor drop
    # the hit attributes.
    a, b = wall(500.0, 100.0)
    args = (np.array([[250.0, -300.0]]), np.array([40.0]), a[None], b[None],
            np.array([[1.0, 2.0]]), np.array([0]))
    f = cast_rays(0.0, 0.0, 0.3, N, 1500.0, *args)
    i = cast_rays(0.0, 0.0, 0.3, N, 1500, *args)
    assert (f.distance < S_R).sum() > 10
    assert i.distance.dtype.kind == "f", f"distances stored as {i.distance.dtype}"
    assert np.allclose(i.distance, f.distance, rtol=0, atol=TOL)
    assert np.array_equal(i.moving, f.moving) and np.array_equal(i.static, f.static)
    assert np.array_equal(i.target, f.target)
    assert np.allclose(i.velocity, f.velocity)


def test_target_ship_hulls_nearest_ship_wins():
    # Ship 1 (small, 300 m ahead) hides part of ship 0 (long, broadside, 700 m ahead).
    ships = TargetShips(positions=[(700.0, 0.0), (300.0, 10.0)], courses=[math.pi / 2, math.pi],
                        speeds=[6.0, 4.0], lengths=[400.0, 40.0], beams=[20.0, 12.0])
    w = world_with_ships(ships)
    a, b, vel, owner = w.ship_segments()
    scan = cast_rays(0.0, 0.0, 0.0, N, S_R, seg_a=a, seg_b=b, seg_velocity=vel,
                     seg_target=owner)
    # Expected per ray from the brute-force per-edge minimum.
    best = np.full(N, S_R)
    who = np.full(N, -1)
    for i in range(N):
        for k in range(len(a)):
            t = ray_segment(0, 0, bearing(i), a[k], b[k])
            if t < best[i]:
                best[i], who[i] = t, owner[k]
    assert set(who[best < S_R]) == {0, 1}
    assert np.allclose(scan.distance, best, rtol=0, atol=TOL)
    assert np.array_equal(scan.target, who)
    assert np.array_equal(scan.moving, who >= 0)
    assert not scan.static.any()
    v_expected = np.zeros((N, 2))
    v_expected[who == 0] = [0.0, 6.0]          # course east, 6 m/s
    v_expected[who == 1] = [-4.0, 0.0]         # course south, 4 m/s
    assert np.allclose(scan.velocity, v_expected, atol=1e-12)


def test_culled_ship_segments_keep_their_target_index():
    ships = TargetShips(positions=[(5000.0, 0.0), (0.0, -400.0)], courses=[0.0, 0.0],
                        speeds=[3.0, 7.0], lengths=[80.0, 80.0], beams=[15.0, 15.0])
    w = world_with_ships(ships)
    a, b, vel, owner = w.ship_segments(within=S_R)
    assert set(owner) == {1}
    scan = cast_rays(0.0, 0.0, 0.0, N, S_R, seg_a=a, seg_b=b, seg_velocity=vel,
                     seg_target=owner)
    hit = scan.distance < S_R
    assert hit.any() and np.all(scan.target[hit] == 1)
    assert np.all(scan.moving[hit]) and np.allclose(scan.velocity[hit], [7.0, 0.0])
    th = ray_angles(N)[hit]
    assert np.all((th < 0) & (th > -math.pi))         # the ship lies to port (west)


# --------------------------------------------------------------------------------------------
# Brute-force oracle over random scenes (checks the angular culling and pair expansion)
# --------------------------------------------------------------------------------------------
def brute_force(x, y, psi, n, s_r, cc, cr, sa, sb, sv, st_):
    """Every ray against every obstacle in a plain double loop."""
    dist = np.full(n, s_r)
    second = np.full(n, math.inf)
    win = [None] * n        # ("c", k) or ("s", k)
    for i in range(n):
        phi = psi + bearing(i, n)
        cands = []
        for k in range(len(cr)):
            t = ray_circle(x, y, phi, cc[k, 0], cc[k, 1], cr[k], s_r)
            if t < s_r:
                cands.append((t, ("c", k)))
        for k in range(len(sa)):
            t = ray_segment(x, y, phi, sa[k], sb[k], s_r)
            if t < s_r:
                cands.append((t, ("s", k)))
        cands.sort(key=lambda c: c[0])
        if cands:
            dist[i], win[i] = cands[0]
            if len(cands) > 1:
                second[i] = cands[1][0]
    return dist, second, win


def random_scene(rng, s_r):
    x, y = rng.uniform(-2000, 2000, 2)
    psi = rng.uniform(-4 * math.pi, 4 * math.pi)
    k = int(rng.integers(0, 7))
    cc = np.array([x, y]) + rng.uniform(-1.3 * s_r, 1.3 * s_r, (k, 2))
    cr = np.where(rng.random(k) < 0.5, rng.uniform(1, 20, k), rng.uniform(20, 400, k))
    if rng.random() < 0.1 and k:          # sometimes put the own ship inside a circle
        cc[0] = (x + 1.0, y - 2.0)
        cr[0] = 50.0
    m = int(rng.integers(0, 14))
    sa = np.array([x, y]) + rng.uniform(-1.3 * s_r, 1.3 * s_r, (m, 2))
    length = rng.choice([5.0, 60.0, 400.0, 3000.0], m)
    ang = rng.uniform(-math.pi, math.pi, m)
    sb = sa + length[:, None] * np.stack([np.cos(ang), np.sin(ang)], -1)
    sv = rng.normal(0, 5, (m, 2))
    st_ = rng.integers(-1, 4, m)
    sv[st_ < 0] = 0.0
    return x, y, psi, cc, cr, sa, sb, sv, st_


def point_segment_distance(p, a, b):
    e = b - a
    w = np.clip(np.dot(p - a, e) / max(np.dot(e, e), 1e-12), 0.0, 1.0)
    return float(np.hypot(*(p - a - w * e)))


@pytest.mark.parametrize("n,s_r,seed", [(180, 1500.0, 0), (180, 1500.0, 1), (64, 800.0, 2),
                                        (360, 1500.0, 3), (12, 1000.0, 4)])
def test_matches_brute_force_oracle_on_random_scenes(n, s_r, seed):
    rng = np.random.default_rng(seed)
    checked_attr = 0
    scenes = 0
    while scenes < 12:
        x, y, psi, cc, cr, sa, sb, sv, st_ = random_scene(rng, s_r)
        p = np.array([x, y])
        if any(point_segment_distance(p, sa[k], sb[k]) < 1.0 for k in range(len(sa))):
            continue                                     # own ship on an edge: degenerate
        scenes += 1
        scan = cast_rays(x, y, psi, n, s_r, cc, cr, sa, sb, sv, st_)
        dist, second, win = brute_force(x, y, psi, n, s_r, cc, cr, sa, sb, sv, st_)
        assert np.allclose(scan.distance, dist, rtol=0, atol=TOL), (seed, scenes)
        assert np.all(scan.distance[dist == s_r] == s_r)
        for i in range(n):
            if win[i] is None:
                assert not scan.moving[i] and not scan.static[i] and scan.target[i] == -1
                assert np.all(scan.velocity[i] == 0.0)
                continue
            if second[i] - dist[i] < 1e-6:
                continue                                  # tie: winner not unique
            kind, k = win[i]
            checked_attr += 1
            if kind == "c" or st_[k] < 0:
                assert scan.static[i] and not scan.moving[i] and scan.target[i] == -1
                assert np.all(scan.velocity[i] == 0.0)
            else:
                assert scan.moving[i] and not scan.static[i] and scan.target[i] == st_[k]
                assert np.allclose(scan.velocity[i], sv[k])
    assert checked_attr > 10


# --------------------------------------------------------------------------------------------
# Hypothesis properties
# --------------------------------------------------------------------------------------------
coord = st.floats(-2500.0, 2500.0, allow_nan=False, allow_infinity=False)


@st.composite
def scenes(draw):
    x, y = draw(coord), draw(coord)
    psi = draw(st.floats(-7.0, 7.0, allow_nan=False))
    k = draw(st.integers(0, 4))
    cc = np.array([[draw(coord), draw(coord)] for _ in range(k)], float).reshape(k, 2)
    cr = np.array([draw(st.floats(0.5, 600.0)) for _ in range(k)], float)
    m = draw(st.integers(0, 6))
    sa = np.array([[draw(coord), draw(coord)] for _ in range(m)], float).reshape(m, 2)
    sb = np.array([[draw(coord), draw(coord)] for _ in range(m)], float).reshape(m, 2)
    tg = np.array([draw(st.integers(-1, 3)) for _ in range(m)], np.intp)
    # one velocity per target ship (all edges of a hull move together); 0 for static edges
    table = np.array([[draw(st.floats(-10, 10)), draw(st.floats(-10, 10))] for _ in range(4)])
    sv = np.where(tg[:, None] >= 0, table[np.maximum(tg, 0)], 0.0).reshape(m, 2)
    p = np.array([x, y])
    for j in range(m):
        e = sb[j] - sa[j]
        length = float(np.hypot(*e))
        assume(length > 1.0)
        # keep the own ship off every edge and off its supporting line (degenerate rays)
        assume(abs(e[0] * (p[1] - sa[j, 1]) - e[1] * (p[0] - sa[j, 0])) / length > 1.0)
    for j in range(k):
        assume(abs(math.hypot(*(p - cc[j])) - cr[j]) > 1e-3)
    return x, y, psi, cc, cr, sa, sb, sv, tg


def scan_of(scene, s_r=S_R, n=N):
    x, y, psi, cc, cr, sa, sb, sv, tg = scene
    return cast_rays(x, y, psi, n, s_r, cc, cr, sa, sb, sv, tg)


def unique_winner(scene, s_r=S_R, n=N):
    """Rays whose nearest return is unique by the brute-force oracle (or that see nothing)."""
    x, y, psi, cc, cr, sa, sb, sv, tg = scene
    dist, second, _ = brute_force(x, y, psi, n, s_r, cc, cr, sa, sb, sv, tg)
    return (dist == s_r) | (second - dist > 1e-6)


HYP = settings(max_examples=120, deadline=None,
               suppress_health_check=[HealthCheck.filter_too_much, HealthCheck.too_slow])


@HYP
@given(scenes(), st.sampled_from([100.0, 700.0, 1500.0, 4000.0]))
def test_distances_lie_in_zero_to_range(scene, s_r):
    scan = scan_of(scene, s_r)
    assert scan.distance.shape == (N,)
    assert np.all(np.isfinite(scan.distance))
    assert np.all(scan.distance >= 0.0) and np.all(scan.distance <= s_r)
    assert np.array_equal(scan.distance < s_r, scan.moving | scan.static)
    assert not np.any(scan.moving & scan.static)
    assert np.all((scan.target >= 0) == scan.moving)


@HYP
@given(scenes())
def test_mirrored_world_gives_mirrored_readings(scene):
    x, y, psi, cc, cr, sa, sb, sv, tg = scene
    flip = np.array([1.0, -1.0])
    mirrored = (x, -y, -psi, cc * flip, cr, sa * flip, sb * flip, sv * flip, tg)
    s, m = scan_of(scene), scan_of(mirrored)
    assert np.allclose(s.distance, m.distance[::-1], rtol=0, atol=TOL)
    assert np.array_equal(s.distance == S_R, m.distance[::-1] == S_R)
    u = unique_winner(scene)      # attributes are only defined where one obstacle is nearest
    assert np.array_equal(s.moving[u], m.moving[::-1][u])
    assert np.array_equal(s.static[u], m.static[::-1][u])
    assert np.array_equal(s.target[u], m.target[::-1][u])
    assert np.allclose(s.velocity[u], (m.velocity * flip)[::-1][u])


@HYP
@given(scenes(), st.floats(-math.pi, math.pi, allow_nan=False))
def test_rotating_world_about_own_ship_leaves_readings_unchanged(scene, alpha):
    x, y, psi, cc, cr, sa, sb, sv, tg = scene
    c, s = math.cos(alpha), math.sin(alpha)
    R = np.array([[c, -s], [s, c]])   # turns directions clockwise (north -> east) by alpha
    o = np.array([x, y])

    def rot(p):
        return (p - o) @ R.T + o if len(p) else p

    rotated = (x, y, psi + alpha, rot(cc), cr, rot(sa), rot(sb), sv @ R.T if len(sv) else sv,
               tg)
    s0, s1 = scan_of(scene), scan_of(rotated)
    assert np.allclose(s0.distance, s1.distance, rtol=0, atol=TOL)
    u = unique_winner(scene)
    assert np.array_equal(s0.moving[u], s1.moving[u])
    assert np.array_equal(s0.static[u], s1.static[u])
    assert np.array_equal(s0.target[u], s1.target[u])
    assert np.allclose((s0.velocity @ R.T)[u], s1.velocity[u], atol=1e-9)

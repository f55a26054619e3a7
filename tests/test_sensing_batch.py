"""Batched sensing (cast_rays_batch, SectorPooler.pool_batch / velocities_batch, sense_batch).

Contract under test: for every member ``i`` of a batch, each output equals, bit for bit
(``np.array_equal`` and dtype), the one-member call on member ``i``'s obstacles alone, in their
relative order. Scenes mix circles, target-ship hulls with velocities, land-like static edges,
exact duplicates (ties), own ships inside circles, members without obstacles, members far apart
and members whose obstacles have the same coordinates. Obstacles are also passed interleaved
across members (not member-major), and the member indices must matter: a scene where only
member 1 has an obstacle leaves member 0 empty.
"""

from __future__ import annotations

import numpy as np
import pytest
from _scenes import S_R, assert_scan_equal, flatten, hull, member_scene

import colav.sensing.rangefinder as rangefinder
from colav.sensing.pipeline import (
    make_pooler,
    sector_features,
    sector_features_batch,
    sense,
    sense_batch,
)
from colav.sensing.rangefinder import SensorConfig, cast_rays, cast_rays_batch
from colav.sensing.sectors import SectorPooler
from colav.world.obstacles import StaticCircles, StaticPolygons, TargetShips

SENSOR = SensorConfig()
TIES = 4
"""Duplicated leading edges of the scenes with ties."""


# --------------------------------------------------------------------------------------------
# Random scenes (tests/_scenes.py)
# --------------------------------------------------------------------------------------------
def make_members(seed):
    rng = np.random.default_rng(seed)
    m = [
        member_scene(rng, 0.0, 0.0, 0, 0, 0),                        # no obstacles
        member_scene(rng, 10.0, -20.0, 6, 0, 0, inside=True),        # circles only
        member_scene(rng, -300.0, 200.0, 0, 0, 3),                   # land only
        member_scene(rng, 50.0, 50.0, 5, 6, 2, ties=TIES),           # everything, with ties
        member_scene(rng, 1e5, -2e5, 4, 5, 1),                       # far from the others
        member_scene(rng, 0.0, 0.0, 0, 0, 0),                        # no obstacles
        member_scene(rng, 400.0, -100.0, 3, 8, 1, ties=TIES),
    ]
    same = dict(m[3])                     # the same obstacle coordinates as member 3, own pose
    same.update(x=60.0, y=30.0, psi=1.0)  # nearby (its keys must not mix with member 3's)
    m.append(same)
    m.append(dict(m[3]))                  # and one identical to member 3 in every respect
    return m


def cast_one(s, n_rays=180, member_arrays=False):
    """The N = 1 call on one member's obstacles."""
    zc = np.zeros(len(s["cc"]), np.intp) if member_arrays else None
    zs = np.zeros(len(s["a"]), np.intp) if member_arrays else None
    return cast_rays_batch([s["x"]], [s["y"]], [s["psi"]], n_rays, S_R, s["cc"], s["cr"], zc,
                           s["a"], s["b"], s["v"], s["t"], zs)


# --------------------------------------------------------------------------------------------
# Ray casting
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize("interleave", [False, True])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_each_member_equals_its_own_call(seed, interleave):
    members = make_members(seed)
    rng = np.random.default_rng(100 + seed) if interleave else None
    x, y, psi, circ, segs = flatten(members, rng)
    batch = cast_rays_batch(x, y, psi, 180, S_R, *circ, *segs)
    n = len(members)
    assert batch.distance.shape == (n, 180) and batch.velocity.shape == (n, 180, 2)
    assert batch.target.dtype == np.intp and batch.moving.dtype == bool
    for i, s in enumerate(members):
        one = cast_one(s)
        assert_scan_equal(batch.member(i), one.member(0))
        assert_scan_equal(one.member(0), cast_one(s, member_arrays=True).member(0))
        assert_scan_equal(one.member(0), cast_rays(s["x"], s["y"], s["psi"], 180, S_R, s["cc"],
                                                   s["cr"], s["a"], s["b"], s["v"], s["t"]))
    # the scenes exercise what they claim to
    assert not (batch.distance[0] < S_R).any() and not (batch.distance[5] < S_R).any()
    assert batch.moving[3].any() and batch.static[3].any() and (batch.target[3] >= 50).any()
    assert (batch.distance[1] == 0.0).all()                  # inside a circle
    assert not np.array_equal(batch.distance[3], batch.distance[7])
    assert_scan_equal(batch.member(3), batch.member(8))


@pytest.mark.parametrize("n_rays", [36, 360])
def test_other_ray_counts(n_rays):
    members = make_members(7)
    x, y, psi, circ, segs = flatten(members)
    batch = cast_rays_batch(x, y, psi, n_rays, S_R, *circ, *segs)
    for i, s in enumerate(members):
        assert_scan_equal(batch.member(i), cast_one(s, n_rays).member(0))


def test_many_members_take_the_prefilter_path():
    # 60 members x ~30 edges: more than _PREFILTER_MIN obstacles in the batch, while each
    # member's own call has fewer: the culled set (hence every result) must not change.
    rng = np.random.default_rng(5)
    members = [member_scene(rng, *rng.uniform(-3000, 3000, 2), int(rng.integers(0, 4)),
                            int(rng.integers(0, 5)), int(rng.integers(0, 2)),
                            ties=TIES if k % 5 == 0 else 0)
               for k in range(60)]
    x, y, psi, circ, segs = flatten(members, rng)
    assert len(segs[0]) >= rangefinder._PREFILTER_MIN
    batch = cast_rays_batch(x, y, psi, 180, S_R, *circ, *segs)
    for i, s in enumerate(members):
        assert_scan_equal(batch.member(i), cast_one(s).member(0))


def test_prefilter_keeps_the_exactly_culled_set(monkeypatch):
    # Circles and edges whose nearest point lies a hair inside or outside the range, each on a
    # ray's bearing: kept ones return a distance just below S_r, so a cheap superset test that
    # culled one of them would change the scan.
    psi = 0.3
    phi = psi + rangefinder.ray_angles(180)
    margin = np.resize([1e-9, 1e-7, 1e-5, 1e-3, -1e-9, -1e-5], 90)
    pc = phi[0::2]                            # circles on the even rays
    rad = np.linspace(1.0, 60.0, 90)
    cd = S_R - margin + rad
    cc = np.stack([cd * np.cos(pc), cd * np.sin(pc)], 1)
    ps = phi[1::2]                            # edges on the odd rays, near end on the ray
    near = (S_R - margin)[:, None] * np.stack([np.cos(ps), np.sin(ps)], 1)
    tilt = ps + 0.4
    a, b = near, near + 80.0 * np.stack([np.cos(tilt), np.sin(tilt)], 1)
    args = (0.0, 0.0, psi, 180, S_R, cc, rad, a, b, np.ones((90, 2)), np.arange(90))
    monkeypatch.setattr(rangefinder, "_PREFILTER_MIN", 1)
    with_pre = cast_rays(*args)
    monkeypatch.setattr(rangefinder, "_PREFILTER_MIN", 10 ** 9)
    without = cast_rays(*args)
    assert_scan_equal(with_pre, without)
    assert (without.distance[0::2] < S_R).sum() >= 40 and (without.distance[1::2] < S_R).sum() >= 40
    assert (without.distance > S_R - 2e-3).all()


def test_member_indices_matter():
    # Only member 1 has obstacles: member 0 (same pose) must stay empty.
    c = np.array([[200.0, 0.0]])
    h = hull(0.0, 300.0, 0.3, 60.0, 12.0)
    batch = cast_rays_batch([0.0, 0.0], [0.0, 0.0], [0.0, 0.0], 180, S_R, c, np.array([30.0]),
                            np.array([1]), h, np.roll(h, -1, axis=0), np.full((5, 2), 3.0),
                            np.zeros(5, np.intp), np.ones(5, np.intp))
    assert (batch.distance[0] == S_R).all() and not batch.static[0].any()
    assert not batch.moving[0].any() and (batch.target[0] == -1).all()
    assert (batch.velocity[0] == 0.0).all()
    assert batch.static[1].any() and batch.moving[1].any() and (batch.target[1] == 0).any()
    # Relabelling the members changes the rows accordingly.
    members = make_members(3)
    x, y, psi, circ, segs = flatten(members)
    n = len(members)
    rolled = cast_rays_batch(np.roll(x, 1), np.roll(y, 1), np.roll(psi, 1), 180, S_R,
                             *circ[:2], (circ[2] + 1) % n, *segs[:4], (segs[4] + 1) % n)
    batch = cast_rays_batch(x, y, psi, 180, S_R, *circ, *segs)
    for i in range(n):
        assert_scan_equal(rolled.member((i + 1) % n), batch.member(i))
    wrong = cast_rays_batch(x, y, psi, 180, S_R, *circ[:2], (circ[2] + 1) % n, *segs[:4],
                            (segs[4] + 1) % n)
    assert not np.array_equal(wrong.distance, batch.distance)


def test_member_arguments_are_checked():
    c, r = np.array([[100.0, 0.0]]), np.array([5.0])
    with pytest.raises(ValueError, match="circle_member"):
        cast_rays_batch([0.0, 1.0], [0.0, 0.0], [0.0, 0.0], 180, S_R, c, r)
    with pytest.raises(ValueError, match="circle_member"):
        cast_rays_batch([0.0, 1.0], [0.0, 0.0], [0.0, 0.0], 180, S_R, c, r, np.array([2]))
    with pytest.raises(ValueError, match="seg_member"):
        cast_rays_batch([0.0], [0.0], [0.0], 180, S_R, seg_a=c, seg_b=c + 1.0,
                        seg_member=np.array([-1]))
    empty = cast_rays_batch(np.zeros(0), np.zeros(0), np.zeros(0), 180, S_R)
    assert empty.distance.shape == (0, 180)


# --------------------------------------------------------------------------------------------
# Pooling and sector velocities
# --------------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def pooler():
    return SectorPooler(180, 9, 10.0, 25.1, S_R)


@pytest.mark.parametrize("n_members", [3, 9])   # the few-rows and the selected-rows paths
def test_pooling_and_velocities_per_member(pooler, n_members):
    both = make_members(4) + make_members(5)
    members = [both[i] for i in ([3, 0, 15] if n_members == 3 else range(9))]
    x, y, psi, circ, segs = flatten(members)
    batch = cast_rays_batch(x, y, psi, 180, S_R, *circ, *segs)
    pooled = pooler.pool_batch(batch.distance, batch.moving)
    plain = pooler.pool_batch(batch.distance)
    vel = pooler.velocities_batch(psi, batch.distance, batch.velocity, batch.moving)
    assert pooled.shape == (n_members, 9) and vel.shape == (n_members, 9, 2)
    for i in range(n_members):
        s = batch.member(i)
        assert np.array_equal(pooled[i], pooler.pool(s.distance, s.moving))
        assert np.array_equal(plain[i], pooler.pool(s.distance))
        assert np.array_equal(vel[i], pooler.velocities(psi[i], s.distance, s.velocity,
                                                        s.moving))
    assert (pooled < plain).any()             # the "nearest" cap acts somewhere
    assert (vel != 0.0).any()


def test_pooling_synthetic_scans(pooler):
    # Random distance profiles (with runs of no-return rays) pooled per row and in one batch.
    rng = np.random.default_rng(9)
    x = rng.uniform(20.0, 900.0, (12, 180))
    x[rng.random((12, 180)) < 0.4] = S_R
    x[3] = S_R
    moving = rng.random((12, 180)) < 0.2
    vel = rng.normal(0.0, 4.0, (12, 180, 2))
    psi = rng.uniform(-3, 3, 12)
    pooled, v = pooler.pool_batch(x, moving), pooler.velocities_batch(psi, x, vel, moving)
    for i in range(12):
        assert np.array_equal(pooled[i], pooler.pool(x[i], moving[i]))
        assert np.array_equal(v[i], pooler.velocities(psi[i], x[i], vel[i], moving[i]))
    assert (pooled[3] == S_R).all() and (v[3] == 0.0).all()


def test_pooling_member_indices_matter(pooler):
    x = np.full((6, 180), S_R)
    x[1, 80:100] = 200.0
    moving = np.zeros((6, 180), bool)
    moving[1, 85:95] = True
    vel = np.zeros((6, 180, 2))
    vel[1, 85:95] = (2.0, -1.0)
    pooled = pooler.pool_batch(x, moving)
    v = pooler.velocities_batch(np.zeros(6), x, vel, moving)
    assert (pooled[0] == S_R).all() and (pooled[2:] == S_R).all() and (pooled[1] < S_R).any()
    assert (v[0] == 0.0).all() and (v[2:] == 0.0).all() and (v[1] != 0.0).any()


# --------------------------------------------------------------------------------------------
# The pipeline
# --------------------------------------------------------------------------------------------
def test_sense_batch_members_equal_one_member_calls():
    members = make_members(6)
    x, y, psi, circ, segs = flatten(members, np.random.default_rng(1))
    pooler = make_pooler(SENSOR)
    bs = sense_batch(SENSOR, pooler, x, y, psi, circ, segs)
    feats = sector_features_batch(bs, SENSOR)
    raw = sector_features_batch(bs, SENSOR, clip=False)
    assert feats.shape == (len(members), 27)
    for i, s in enumerate(members):
        one = sense_batch(SENSOR, pooler, [s["x"]], [s["y"]], [s["psi"]],
                          (s["cc"], s["cr"], None), (s["a"], s["b"], s["v"], s["t"], None))
        mi, m0 = bs.member(i), one.member(0)
        assert_scan_equal(mi.scan, m0.scan)
        assert np.array_equal(mi.sector_distance, m0.sector_distance)
        assert np.array_equal(mi.sector_velocity, m0.sector_velocity)
        assert np.array_equal(feats[i], sector_features(m0, SENSOR))
        assert np.array_equal(raw[i], sector_features(m0, SENSOR, clip=False))


def reference_reading(pooler, xo, yo, po, ships=None, circles=None, land=None):
    """What the sensor sees, gathered independently from the world objects (the definition
    the batched core's gather must meet): hull edges of the ships within range
    (:meth:`TargetShips.segments`), land edges facing the own ship, every circle."""
    a = b = np.zeros((0, 2))
    v, t = np.zeros((0, 2)), np.zeros(0, np.intp)
    if ships is not None and len(ships):
        a, b, v, t = ships.segments(xo, yo, within=SENSOR.range)
    if land is not None and len(land):
        idx = land.edges_facing(xo, yo, land.edges_near(xo, yo, SENSOR.range))
        a, b = np.concatenate([a, land.a[idx]]), np.concatenate([b, land.b[idx]])
        v = np.concatenate([v, np.zeros((len(idx), 2))])
        t = np.concatenate([t, np.full(len(idx), -1)])
    circ = None
    if circles is not None and len(circles):
        circ = (circles.centers, circles.radii, np.zeros(len(circles), int))
    segs = (a, b, v, t, np.zeros(len(a), int)) if len(a) else None
    return sense_batch(SENSOR, pooler, [xo], [yo], [po], circ, segs).member(0)


def assert_reading_equal(got, want):
    assert_scan_equal(got.scan, want.scan)
    assert np.array_equal(got.sector_distance, want.sector_distance)
    assert np.array_equal(got.sector_velocity, want.sector_velocity)


def test_sense_is_the_one_member_batch():
    ships = TargetShips([(300.0, 40.0), (-200.0, 500.0)], [2.0, -1.0], [4.0, 6.0],
                        [60.0, 120.0], [12.0, 20.0])
    ships.set_time(0.0)
    circles = StaticCircles(np.array([[0.0, -400.0], [5000.0, 0.0]]), np.array([50.0, 80.0]))
    land = StaticPolygons([[(700.0, -900.0), (900.0, -900.0), (900.0, 900.0),
                            (700.0, 900.0)]])
    pooler = make_pooler(SENSOR)
    for xo, yo, po in [(0.0, 0.0, 0.2), (100.0, -50.0, -2.0)]:
        got = sense(SENSOR, pooler, xo, yo, po, ships, circles, land)
        assert_reading_equal(got, reference_reading(pooler, xo, yo, po, ships, circles, land))
        assert got.scan.moving.any() and got.scan.static.any()
    assert_reading_equal(sense(SENSOR, pooler, 0.0, 0.0, 0.2),
                         reference_reading(pooler, 0.0, 0.0, 0.2))


def test_sensing_core_members_and_frozen_ships():
    # A sensing-only BatchSim of 3 members (the replay's core): each member's reading equals
    # the independent gather on its own scene; ships frozen at a recorded state sense with
    # their recorded velocities (at_state ships have no constant velocity); the members sensed
    # together equal the members read one by one; setting new ships, circles or land (or none)
    # replaces the old ones.
    from colav.sim.batch import BatchSim

    pooler = make_pooler(SENSOR)
    live = TargetShips([(300.0, 40.0), (-200.0, 500.0), (9000.0, 0.0)], [2.0, -1.0, 0.0],
                       [4.0, 6.0, 1.0], [60.0, 120.0, 50.0], [12.0, 20.0, 10.0])
    live.set_time(37.0)
    recorded = TargetShips.at_state([(250.0, -60.0), (-100.0, 300.0)], [(3.0, -2.0), (0.0, 5.5)],
                                    [0.4, 2.5], [80.0, 40.0], [15.0, 8.0])
    circles = StaticCircles(np.array([[0.0, -400.0], [5000.0, 0.0]]), np.array([50.0, 80.0]))
    land = StaticPolygons([[(700.0, -900.0), (900.0, -900.0), (900.0, 900.0),
                            (700.0, 900.0)]])
    scenes = [((0.0, 0.0, 0.2), live, circles, land), ((20.0, 10.0, -1.0), None, circles, None),
              ((-30.0, 60.0, 2.9), recorded, None, land)]
    sim = BatchSim.for_sensing(SENSOR, pooler, n=3)
    for i, (pose, sh, ci, la) in enumerate(scenes):
        sim.set_pose(i, *pose)
        sim.set_ships(i, sh)
        sim.set_circles(i, ci)
        sim.set_land(i, la)
    together = sim.sense(sim.all, *sim.X.take(sim.all, axis=1)[:3])[0]
    for i, (pose, sh, ci, la) in enumerate(scenes):
        want = reference_reading(pooler, *pose, sh, ci, la)
        assert_reading_equal(sim.reading(i), want)
        assert_reading_equal(together.member(i), want)
    scan = sim.reading(2).scan
    assert scan.moving.any() and scan.static.any()
    assert {tuple(v) for v in scan.velocity[scan.moving]} == {(3.0, -2.0), (0.0, 5.5)}
    # replace member 0's scene: fewer ships (the old ones must go), no circles, no land
    sim.set_ships(0, recorded)
    sim.set_circles(0, None)
    sim.set_land(0, None)
    assert_reading_equal(sim.reading(0), reference_reading(pooler, 0.0, 0.0, 0.2, recorded))
    sim.set_ships(0, None)
    assert_reading_equal(sim.reading(0), reference_reading(pooler, 0.0, 0.0, 0.2))
    assert_reading_equal(sim.reading(2), reference_reading(pooler, -30.0, 60.0, 2.9, recorded,
                                                           None, land))

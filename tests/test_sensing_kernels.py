"""The compiled sensing loops (colav.sensing._kernels) equal the numpy reference bit for bit.

``cast_rays_batch`` (numba) against ``cast_rays_batch_numpy`` on random scenes (circles, own
ship inside a circle, ship hulls with velocities and target ids, land-like static edges, exact
duplicates that tie, obstacles on the range boundary, degenerate edges, many members with
different obstacle counts, interleaved member order, 36/180/360 rays) and on real env states;
``SectorPooler.pool_batch`` against ``pool_batch_numpy`` on random and env scans.
"""

from __future__ import annotations

import functools
import math

import _scenes
import gymnasium as gym
import numpy as np
import pytest
from _scenes import S_R, assert_scan_equal, flatten, hull

import colav  # noqa: F401
import colav.sensing.pipeline as pipeline
from colav.sensing import _kernels
from colav.sensing.rangefinder import SensorConfig, cast_rays_batch, cast_rays_batch_numpy
from colav.sensing.sectors import SectorPooler

pytestmark = pytest.mark.skipif(not _kernels.POOL_ENABLED, reason="numba not installed")
needs_cast_kernel = pytest.mark.skipif(
    not _kernels.ENABLED, reason="numpy's cos/sin/arcsin/arctan2 are not libm's here")


def assert_same(a, b):
    assert_scan_equal(a, b, signed_zeros=True)


def both(*args):
    ref, got = cast_rays_batch_numpy(*args), cast_rays_batch(*args)
    assert_same(ref, got)
    return got


# One member's obstacles (tests/_scenes.py): circles (zero radius allowed), hulls, land rings,
# edge by edge interleaved, exact duplicates (moving after static and static after moving);
# with ``special`` also a circle around the own ship, circles and an edge on the range
# boundary and degenerate edges.
member_scene = functools.partial(_scenes.member_scene, min_radius=0.0, min_ship_range=5.0,
                                 shuffle="edges", ties=6, static_ties=True)


def members_of(seed, n=12):
    rng = np.random.default_rng(seed)
    out = []
    for k in range(n):
        counts = (0, 0, 0) if k % 5 == 0 else (int(rng.integers(0, 8)), int(rng.integers(0, 6)),
                                               int(rng.integers(0, 3)))
        out.append(member_scene(rng, *rng.uniform(-3000, 3000, 2), *counts, special=k % 3 == 1))
    out.append(dict(out[1]))                      # identical twin of member 1
    return out


@needs_cast_kernel
@pytest.mark.parametrize("n_rays", [36, 180, 360])
@pytest.mark.parametrize("seed", [0, 1])
def test_cast_rays_equals_numpy_on_random_scenes(seed, n_rays):
    members = members_of(seed)
    rng = np.random.default_rng(50 + seed)
    for r in (None, rng):                        # member-major and interleaved
        x, y, psi, circ, segs = flatten(members, r)
        batch = both(x, y, psi, n_rays, S_R, *circ, *segs)
        assert batch.moving.any() and batch.static.any()
        assert n_rays == 36 or (batch.target >= 50).any()          # a tie won by a duplicate
        # every member alone (N = 1, no member arrays) gives its row
        for i, s in enumerate(members):
            one = both([s["x"]], [s["y"]], [s["psi"]], n_rays, S_R, s["cc"], s["cr"], None,
                       s["a"], s["b"], s["v"], s["t"], None)
            assert_same(one.member(0), batch.member(i))


@needs_cast_kernel
def test_cast_rays_optional_arguments():
    s = member_scene(np.random.default_rng(3), 10.0, 20.0, 5, 4, 1, special=True)
    xyp = ([s["x"]], [s["y"]], [s["psi"]], 180, S_R)
    both(*xyp)
    both(*xyp, s["cc"], s["cr"])
    both(*xyp, None, None, None, s["a"], s["b"])                      # no velocity, no target
    both(*xyp, None, None, None, s["a"], s["b"], None, s["t"])        # target, no velocity
    both(*xyp, s["cc"][:0], s["cr"][:0], None, s["a"][:0], s["b"][:0], s["v"][:0], s["t"][:0])
    both(np.zeros(0), np.zeros(0), np.zeros(0), 180, S_R)
    # own ship on a circle centre, zero radius, negative radius; float target ids
    both([0.0], [0.0], [0.3], 180, S_R, np.array([[0.0, 0.0], [100.0, 0.0], [0.0, 90.0]]),
         np.array([5.0, 0.0, -3.0]))
    both([0.0], [0.0], [0.3], 180, S_R, None, None, None, s["a"], s["b"], s["v"],
         s["t"].astype(float))


@needs_cast_kernel
def test_boundary_obstacles_on_ray_bearings():
    # circles and edges whose nearest point lies a hair inside or outside S_r, on ray bearings
    psi = 0.3
    phi = psi + (-math.pi + (np.arange(180) + 0.5) * 2 * math.pi / 180)
    margin = np.resize([1e-9, 1e-7, 1e-5, 1e-3, -1e-9, -1e-5, 0.0], 90)
    pc, rad = phi[0::2], np.linspace(1.0, 60.0, 90)
    cd = S_R - margin + rad
    cc = np.stack([cd * np.cos(pc), cd * np.sin(pc)], 1)
    ps = phi[1::2]
    near = (S_R - margin)[:, None] * np.stack([np.cos(ps), np.sin(ps)], 1)
    a = near
    b = near + 80.0 * np.stack([np.cos(ps + 0.4), np.sin(ps + 0.4)], 1)
    scan = both([0.0], [0.0], [psi], 180, S_R, cc, rad, None, a, b, np.ones((90, 2)),
                np.arange(90))
    assert (scan.distance < S_R).sum() >= 80
    # edges whose ends lie exactly on ray bearings (the interval ends' 1e-9 tolerance)
    r = np.linspace(50.0, 1400.0, 179)
    a = r[:, None] * np.stack([np.cos(phi[:-1]), np.sin(phi[:-1])], 1)
    b = r[:, None] * np.stack([np.cos(phi[1:]), np.sin(phi[1:])], 1)
    both([0.0], [0.0], [psi], 180, S_R, None, None, None, a, b, np.ones((179, 2)),
         np.arange(179))


@needs_cast_kernel
def test_member_grouping_is_stable_and_by_member():
    # Member 1 sees the same edge twice as two ships (targets 4 then 9; the last one wins a
    # tie), member 0 sees it once (target 2) nearer; the obstacles are interleaved. A grouping
    # that mixed members or reordered a member's obstacles would change the winners.
    h = hull(0.0, 300.0, 0.3, 60.0, 12.0)
    hb = np.roll(h, -1, axis=0)
    near = h * 0.5
    a = np.concatenate([h, near, h])
    b = np.concatenate([hb, np.roll(near, -1, axis=0), hb])
    v = np.concatenate([np.full((5, 2), 1.0), np.full((5, 2), 3.0), np.full((5, 2), 2.0)])
    t = np.concatenate([np.full(5, 4), np.full(5, 2), np.full(5, 9)])
    sm = np.concatenate([np.ones(5, np.intp), np.zeros(5, np.intp), np.ones(5, np.intp)])
    args = ([0.0, 0.0], [0.0, 0.0], [0.0, 0.0], 180, S_R, None, None, None, a, b, v, t, sm)
    scan = both(*args)
    hit1 = scan.moving[1]
    assert hit1.any() and (scan.target[1][hit1] == 9).all()
    assert (scan.velocity[1][hit1] == 2.0).all()
    assert scan.moving[0].any() and (scan.target[0][scan.moving[0]] == 2).all()
    assert not np.array_equal(scan.distance[0], scan.distance[1])
    # the order within member 1 reversed: target 4 wins
    rev = np.concatenate([np.arange(10, 15), np.arange(5, 10), np.arange(5)])
    scan2 = both(*args[:8], a[rev], b[rev], v[rev], t[rev], sm[rev])
    assert (scan2.target[1][scan2.moving[1]] == 4).all()
    assert_same(scan2.member(0), scan.member(0))


@needs_cast_kernel
def test_many_members():
    rng = np.random.default_rng(9)
    members = [member_scene(rng, *rng.uniform(-5000, 5000, 2), int(rng.integers(0, 5)),
                            int(rng.integers(0, 4)), int(rng.integers(0, 2)), special=k % 4 == 0)
               for k in range(70)]
    x, y, psi, circ, segs = flatten(members, rng)
    both(x, y, psi, 180, S_R, *circ, *segs)


@needs_cast_kernel
@pytest.mark.parametrize("env_id", ["colav/MovingObstacles-v0", "colav/Froan-v0"])
def test_cast_rays_equals_numpy_on_env_states(env_id, monkeypatch):
    calls = []

    pooler = pipeline.make_pooler(SensorConfig())

    def checked(*args):
        calls.append(len(np.atleast_1d(args[0])))
        scan = both(*args)
        for mv in (None, scan.moving):
            assert_pool_same(pooler, scan.distance, mv)
        return scan

    monkeypatch.setattr(pipeline, "cast_rays_batch", checked)
    venv = gym.make_vec(env_id, num_envs=3)
    venv.reset(seed=4)
    rng = np.random.default_rng(4)
    for _ in range(12):
        act = rng.uniform(-1, 1, (3, 2)).astype(np.float32)
        act[:, 0] = np.abs(act[:, 0])
        venv.step(act)
    venv.close()
    env = gym.make(env_id)
    env.reset(seed=5)
    w = env.unwrapped.world
    sensor = SensorConfig()
    pipeline.sense(sensor, pipeline.make_pooler(sensor), w.own.x, w.own.y, w.own.psi, w.ships,
                   w.circles, w.polygons)
    env.close()
    assert 3 in calls and 1 in calls


def assert_pool_same(pooler, x, moving):
    ref, got = pooler.pool_batch_numpy(x, moving), pooler.pool_batch(x, moving)
    assert ref.dtype == got.dtype and ref.shape == got.shape
    assert np.array_equal(ref, got) and ref.tobytes() == got.tobytes()


@pytest.mark.parametrize("layout", [(180, 9, 25.1), (36, 5, 25.1), (360, 9, 10.0),
                                    (180, 9, 300.0), (180, 1, 25.1), (64, 3, 1e4)])
def test_pool_equals_numpy(layout):
    n_rays, n_sectors, width = layout
    pooler = SectorPooler(n_rays, n_sectors, 10.0, width, S_R)
    rng = np.random.default_rng(n_rays + n_sectors)
    for _ in range(40):
        n = int(rng.integers(1, 9))
        x = np.where(rng.random((n, n_rays)) < 0.5, S_R, rng.uniform(0.0, S_R, (n, n_rays)))
        x[rng.random((n, n_rays)) < 0.2] = rng.uniform(0.0, 60.0)   # equal readings: ties
        x[rng.random((n, n_rays)) < 0.05] = 0.0
        x[rng.integers(0, n)] = S_R                                    # a member without returns
        moving = rng.random((n, n_rays)) < 0.2
        for mv in (None, moving):
            assert_pool_same(pooler, x, mv)
    with pytest.raises(ValueError):
        pooler.pool_batch(np.zeros((2, n_rays + 1)))

"""The compiled loops of colav.kernels give the numpy reference's results bit for bit (and the
own-ship step gives the same on floats as on arrays)."""

from __future__ import annotations

import numpy as np
import pytest

from colav import kernels
from colav.dynamics.cybership2 import VesselConfig, VesselModel
from colav.guidance import batch as G
from colav.sensing import _kernels as S_K
from colav.sensing.sectors import SectorPooler
from colav.world.path import Path, random_training_path

_NUMBA = pytest.mark.skipif(not kernels.ENABLED, reason="numba not installed")


def _tables(rng, n):
    t = G.PathTables(n)
    for i in range(n):
        if i % 5 == 4:  # a path that comes back near itself (the window matters)
            t.set(i, Path([[0.0, 0.0], [3000.0, 0.0], [3000.0, 400.0], [0.0, 450.0]]))
        else:
            t.set(i, random_training_path(rng, length=rng.uniform(2000.0, 9000.0)))
    return t


@_NUMBA
def test_projection_equals_numpy_reference():
    rng = np.random.default_rng(0)
    t = _tables(rng, 40)
    rows = np.arange(40)
    for _ in range(60):
        x, y = rng.uniform(-4500, 4500, 40), rng.uniform(-4500, 4500, 40)
        psi = rng.uniform(-np.pi, np.pi, 40)
        s_prev = rng.uniform(-100.0, 9500.0, 40)
        for sp in (s_prev, None):
            a = G.project_numpy(t, rows, x, y, psi, sp, 3000.0, 300.0)
            b = G.project(t, rows, x, y, psi, sp, 3000.0, 300.0)
            for f in G.NavArrays.__slots__:
                assert np.array_equal(getattr(a, f), getattr(b, f)), f
    # a subset of rows, in another order, gives the same rows
    sub = np.array([7, 3, 30])
    a = G.project(t, sub, x[sub], y[sub], psi[sub], s_prev[sub], 3000.0, 300.0)
    b = G.project_numpy(t, rows, x, y, psi, s_prev, 3000.0, 300.0)
    assert np.array_equal(a.cross_track_error, b.cross_track_error[sub])


@pytest.mark.parametrize("model", ["reduced", "full"])
@pytest.mark.parametrize("dt", [1.0, 2.5])
def test_rk4_on_floats_equals_rk4_on_arrays(model, dt):
    """The single env steps its ship on floats, the batched core on arrays: one arithmetic."""
    rng = np.random.default_rng(1)
    m = VesselModel(VesselConfig(model=model))
    n = 50
    X = np.vstack([rng.uniform(-1000, 1000, (2, n)), rng.uniform(-3.2, 3.2, (1, n)),
                   rng.uniform(0, 10, (1, n)), rng.uniform(-1, 1, (1, n)),
                   rng.uniform(-0.1, 0.1, (1, n))])
    a0, a1 = rng.uniform(-1.2, 1.2, n), rng.uniform(-1.2, 1.2, n)
    arrays = np.array(m.step_arrays(tuple(X), a0, a1, dt))
    for j in range(n):
        one = m.step(tuple(X[:, j]), (a0[j], a1[j]), dt)
        assert np.array_equal(np.array(one), arrays[:, j])


def _path_cases(rng):
    for k in range(150):  # training paths of every length, lateral spread and spacing
        p = random_training_path(rng, rng.uniform(300.0, 12000.0), rng.uniform(0.0, 0.5))
        yield p.waypoints, (1.0, 0.5, 2.0)[k % 3]
    for _ in range(60):  # random walks: sharp turns, loops through +-pi, 2-8 waypoints
        yield np.cumsum(rng.normal(0.0, 500.0, (int(rng.integers(2, 9)), 2)), axis=0), 1.0
    yield np.array([[0.0, 0.0], [1000.0, 0.0]]), 1.0                     # straight, 2 points
    yield np.array([[0.0, 0.0], [1000.0, 0.0], [2000.0, 0.0]]), 1.0      # zero slopes in y
    yield np.array([[0.0, 0.0], [0.0, 1000.0], [500.0, 1000.0], [500.0, 2000.0]]), 1.0
    yield np.array([[0.0, 0.0], [-1000.0, 10.0], [-2000.0, 0.0], [-3000.0, 10.0]]), 1.0
    yield np.array([[0.0, 0.0], [1000.0, 500.0], [0.0, 1000.0], [-1000.0, 500.0],
                    [0.0, 0.1]]), 1.0                                      # a near-closed loop


@pytest.mark.skipif(not kernels.PATH_ENABLED, reason="numba not installed or numpy != libm")
def test_path_tables_equal_numpy_reference():
    """The compiled path construction gives scipy's PCHIP + numpy's tables bit for bit."""
    rng = np.random.default_rng(3)
    for wp, ds in _path_cases(rng):
        p = Path(wp, ds)                       # compiled
        ref = Path.__new__(Path)
        chord = np.hypot(*np.diff(wp, axis=0).T)
        n = ref._build_numpy(np.asarray(wp, float), chord, ds)
        assert p._last == n - 1
        assert (p.length, p.ds) == (ref.length, ref.ds)
        for name in ("s_table", "x_table", "y_table", "angle_table"):
            assert np.array_equal(getattr(p, name), getattr(ref, name)), name


@pytest.mark.skipif(not S_K.ENABLED, reason="numba not installed or numpy's sin/cos not libm's")
@pytest.mark.parametrize("layout", [(180, 9, 10.0), (64, 7, 6.0), (36, 5, 3.0)])
def test_sector_velocities_equal_numpy_reference(layout):
    """colav.sensing._kernels.velocities = SectorPooler.velocities_batch_numpy bit for bit:
    random scans with ties in the closest distance, no-return rays, a sector's closest ray
    static or moving, members without any ship, and a NaN reading."""
    n_rays, n_sectors, gamma_c = layout
    pooler = SectorPooler(n_rays, n_sectors, gamma_c, 25.1, 1500.0)
    rng = np.random.default_rng(11)
    for n in (1, 3, 16, 40):
        dist = np.where(rng.random((n, n_rays)) < 0.4, 1500.0,
                        rng.choice([200.0, 350.0, 351.0, 900.0], (n, n_rays)))
        moving = rng.random((n, n_rays)) < 0.5
        moving[0] = False
        vel = rng.normal(0.0, 6.0, (n, n_rays, 2))
        psi = rng.uniform(-10.0, 10.0, n)
        if n == 16:
            dist[3, 5] = np.nan
        ref = pooler.velocities_batch_numpy(psi, dist, vel, moving)
        out = S_K.velocities(psi, dist, vel, moving, pooler.starts, pooler.sizes,
                             pooler.centre)
        assert np.array_equal(ref, out)
        assert np.array_equal(pooler.velocities_batch(psi, dist, vel, moving), ref)
        assert np.any(ref != 0.0) or n == 1
    # a hand case: one ship return, the closest of its sector, seen with heading 0
    pooler = SectorPooler(180, 9, 10.0, 25.1, 1500.0)
    dist = np.full((1, 180), 1500.0)
    bow = int(pooler.starts[4])                 # the bow sector's first ray
    dist[0, bow] = 300.0
    moving = np.zeros((1, 180), bool)
    moving[0, bow] = True
    vel = np.zeros((1, 180, 2))
    vel[0, bow] = (-5.0, 0.0)                   # coming straight at the own ship (north-bound)
    out = S_K.velocities(np.zeros(1), dist, vel, moving, pooler.starts, pooler.sizes,
                         pooler.centre)
    c = pooler.centre[4]                        # the bow sector's centre bearing (0 here)
    assert abs(c) < 1e-12
    assert out[0, 4, 1] == pytest.approx(5.0) and abs(out[0, 4, 0]) < 1e-10
    assert not np.any(np.delete(out[0], 4, axis=0))  # every other sector reads (0, 0)


def _numpy_observation(X, nav, sd, sv, lam, scales, low, high):
    """The numpy lines of BatchSim.evaluate's observation (the reference)."""
    u_max, r_scale, cte_scale, rng, vscale = scales
    obs = np.empty((X.shape[1], len(low)))
    obs[:, 0] = X[3] / u_max
    obs[:, 1] = X[4] / u_max
    obs[:, 2] = X[5] / r_scale
    obs[:, 3] = nav.cross_track_error / cte_scale
    obs[:, 4] = nav.heading_error / np.pi
    obs[:, 5] = nav.lookahead_heading_error / np.pi
    n, d = sd.shape
    feat = np.empty((n, 3 * d))
    feat[:, 0::3] = 1.0 - sd / rng
    feat[:, 1::3] = sv[..., 0] / vscale
    feat[:, 2::3] = sv[..., 1] / vscale
    obs[:, 6:-1] = feat
    obs[:, -1] = lam
    np.clip(obs, low, high, out=obs)
    return obs.astype(np.float32)


@_NUMBA
def test_observation_equals_numpy_reference():
    """colav.kernels.observation = the numpy assembly, clip and float32 cast bit for bit:
    values inside and beyond the bounds, signed zeros on a zero bound, NaN."""
    from colav.envs.colav_env import ColavEnv

    env = ColavEnv()
    low, high = env._low, env._high
    cfg, sc = env.config, env.config.sensor
    scales = np.array([cfg.u_max, cfg.yaw_rate_scale, cfg.cte_scale, sc.range,
                       sc.velocity_scale])
    rng = np.random.default_rng(5)
    d = (len(low) - 7) // 3
    for n in (1, 7, 33):
        X = rng.normal(0.0, [[1e3], [1e3], [2.0], [8.0], [3.0], [0.2]], (6, n))
        nav = G.NavArrays(*rng.normal(0.0, 2.0, (len(G.NavArrays.__slots__), n)))
        nav.cross_track_error[:] = rng.normal(0.0, 300.0, n)
        sd = rng.choice([0.0, 200.0, 1500.0, 1600.0, -0.0], (n, d))
        sv = rng.normal(0.0, 12.0, (n, d, 2))
        sv[0, 0] = (-0.0, 0.0)
        lam = rng.uniform(-0.2, 1.2, n)
        X[3, 0], X[4, 0] = -0.0, np.nan
        ref = _numpy_observation(X, nav, sd, sv, lam, scales, low, high)
        out = kernels.observation(X, nav, sd, sv, lam, scales, low, high)
        assert out.dtype == np.float32 and out.shape == ref.shape
        assert np.array_equal(ref, out, equal_nan=True)
        assert np.array_equal(np.signbit(ref), np.signbit(out))
        assert np.all((out[1:] >= low) & (out[1:] <= high))  # row 0 holds the NaN
    with pytest.raises(ValueError, match="sectors"):
        kernels.observation(X, nav, sd[:, :-1], sv[:, :-1], lam, scales, low, high)

"""The compiled loops of colav.kernels give the numpy reference's results bit for bit (and the
own-ship step gives the same on floats as on arrays)."""

from __future__ import annotations

import numpy as np
import pytest

from colav import kernels
from colav.dynamics.cybership2 import VesselConfig, VesselModel
from colav.guidance import batch as G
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

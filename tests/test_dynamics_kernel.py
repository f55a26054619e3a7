"""The compiled own-ship step (colav.kernels.vessel_step) gives numpy's step bit for bit."""

from __future__ import annotations

import math

import numpy as np
import pytest

from colav import kernels
from colav.dynamics.cybership2 import VesselConfig, VesselModel

_COMPILED = pytest.mark.skipif(not kernels.DYNAMICS_ENABLED,
                               reason="numba not installed or numpy's sin/cos are not libm's")


def _states(rng, n):
    X = np.vstack([rng.uniform(-1e4, 1e4, (2, n)), rng.uniform(-20.0, 20.0, (1, n)),
                   rng.uniform(-2.0, 12.0, (1, n)), rng.uniform(-2.0, 2.0, (1, n)),
                   rng.uniform(-0.3, 0.3, (1, n))])
    a0, a1 = rng.uniform(-1.5, 1.5, n), rng.uniform(-1.5, 1.5, n)
    # saturation edges: signed zeros, the limits, exactly at rest
    a0[:6] = [-0.0, 0.0, 1.0, -1.0, 0.5, 2.0]
    a1[:6] = [0.0, -0.0, -1.0, 1.0, -3.0, 0.25]
    X[3:, :3] = 0.0
    return X, a0, a1


@_COMPILED
@pytest.mark.parametrize("model", ["reduced", "full"])
@pytest.mark.parametrize("integrator", ["rk4", "euler"])
@pytest.mark.parametrize("dt", [1.0, 2.5, 0.3])
def test_compiled_step_equals_numpy_bit_for_bit(model, integrator, dt):
    m = VesselModel(VesselConfig(model=model, integrator=integrator))
    X, a0, a1 = _states(np.random.default_rng(7), 400)
    ref = m.step_matrix(X, a0, a1, dt, compiled=False)
    out = m.step_matrix(X, a0, a1, dt, compiled=True)
    assert out.shape == (6, 400)
    assert np.array_equal(ref, out)
    assert np.array_equal(np.signbit(ref), np.signbit(out))  # -0.0 vs 0.0 too
    # the float path of the single env (one vessel) gives the same columns
    for j in (0, 1, 5, 77, 399):
        one = m.step_arrays(tuple(float(v) for v in X[:, j]), float(a0[j]), float(a1[j]), dt)
        assert np.array_equal(np.array(one, float), out[:, j])


@_COMPILED
def test_compiled_step_matches_the_closed_form_surge_response():
    """Straight run from rest at constant thrust: u(t) of the first-order surge law (reduced
    model), within RK4's error, and the heading wrapped to [-pi, pi)."""
    m = VesselModel()
    X = np.zeros((6, 2))
    X[2] = (0.0, math.pi - 1e-3)
    a0, a1 = np.array([0.6, 1.0]), np.zeros(2)
    for _ in range(30):
        X = m.step_matrix(X, a0, a1, 1.0)
    assert X[3, 0] == pytest.approx(m.surge_step_response(30.0, 0.6 * 2.0), rel=1e-6)
    assert X[3, 1] == pytest.approx(m.surge_step_response(30.0, 2.0), rel=1e-6)
    assert np.all(X[4:] == 0.0) and X[2, 0] == 0.0
    assert -math.pi <= X[2, 1] < math.pi
    # the distance run is the integral of u (x north along heading 0)
    tau = m.surge_time_constant
    u_inf = 0.6 * 2.0 / 2.0 * 10.0
    dist = u_inf * (30.0 - tau * (1.0 - math.exp(-30.0 / tau)))
    assert X[0, 0] == pytest.approx(dist, rel=1e-5)


def test_numpy_step_is_used_without_the_kernel(monkeypatch):
    """DYNAMICS_ENABLED off: step_matrix is numpy's step_arrays on the matrix's rows."""
    monkeypatch.setattr(kernels, "DYNAMICS_ENABLED", False)
    m = VesselModel()
    X, a0, a1 = _states(np.random.default_rng(3), 20)
    ref = np.array(m.step_arrays(tuple(X), a0, a1, 1.0))
    assert np.array_equal(m.step_matrix(X, a0, a1, 1.0), ref)

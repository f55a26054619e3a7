"""The ``empty`` suite (colav.suites.empty): 5 km straight and curved paths, no traffic, no
land, seeded variation; the LOS path follower tracks them."""

from __future__ import annotations

import math

import numpy as np
import pytest

from colav.config import ConfigError
from colav.envs.colav_env import EnvConfig
from colav.suites import SUITES, case_env_kwargs, load_suite
from colav.suites.empty import EmptySeaScenario, path_points


def _world(shape, seed, **opts):
    sc = EmptySeaScenario(EnvConfig(), shape=shape, **opts)
    return sc, sc.build(np.random.default_rng(seed), EnvConfig())


def test_registered_with_two_scenario_cases():
    assert "empty" in SUITES
    cases = load_suite("empty")
    assert [c.id for c in cases] == ["straight", "curved"]
    for c in cases:
        assert c.scenario == "colav.suites.empty:EmptySeaScenario" and not c.targets
        assert c.expected_manoeuvre == "none" and not c.polygons and not c.circles


@pytest.mark.parametrize("shape", ["straight", "curved"])
def test_paths_are_5_km_with_nothing_on_them(shape):
    for seed in range(5):
        sc, w = _world(shape, seed)
        assert w.path.length == pytest.approx(5000.0, abs=1.0)
        assert len(w.ships) == 0 and len(w.circles) == 0 and len(w.polygons) == 0
        # the own ship starts on the path, on its tangent, at full speed
        sx, sy = w.path.start
        assert (w.own.x, w.own.y) == pytest.approx((sx, sy))
        assert math.cos(w.own.psi - w.path.angle(0.0)) == pytest.approx(1.0)
        assert w.own.u == pytest.approx(10.0, abs=0.5)
        assert sc.last_params["shape"] == shape


def test_straight_is_straight_and_curved_bends_within_its_radius():
    _, w = _world("straight", 3)
    a = [w.path.angle(s) for s in np.linspace(0, 5000, 50)]
    assert np.ptp(np.unwrap(a)) < 1e-9
    sc, w = _world("curved", 3)
    s = np.linspace(0, 5000, 1001)
    a = np.unwrap([w.path.angle(x) for x in s])
    kappa = np.abs(np.diff(a) / np.diff(s))
    k_max = sc.last_params["kappa_max"]
    assert 1 / 2000 <= k_max <= 1 / 500
    # sinusoid: its peak is reached (to the PCHIP fit through 25 m points: within 15 %)
    assert kappa.max() == pytest.approx(k_max, rel=0.15)
    # the heading swing per bend is kappa_max * lambda / pi (peak to peak)
    assert np.ptp(a) == pytest.approx(k_max * sc.last_params["wavelength"] / math.pi, rel=0.05)


def test_path_points_closed_forms():
    xy = path_points("straight", 5000.0, math.radians(30))
    assert xy[-1] == pytest.approx([5000 * math.cos(math.radians(30)),
                                    5000 * math.sin(math.radians(30))])
    # curved: a full wavelength of sinusoidal curvature from phase 0 returns to the start
    # heading, and the heading in between is angle + kappa/w (1 - cos(w s))
    k, lam = 1 / 800, 2000.0
    xy = path_points("curved", lam, 0.0, k, lam, 0.0, spacing=1.0)
    d = np.diff(xy, axis=0)
    th = np.arctan2(d[:, 1], d[:, 0])
    w = 2 * math.pi / lam
    assert th[-1] == pytest.approx(0.0, abs=1e-4)
    assert th[999] == pytest.approx(k / w * (1 - math.cos(w * 999.5)), abs=1e-6)
    assert np.hypot(*d.T).sum() == pytest.approx(lam)


def test_seeded_and_rotated():
    _, a = _world("curved", 11)
    _, b = _world("curved", 11)
    _, c = _world("curved", 12)
    assert np.array_equal(a.path.waypoints, b.path.waypoints)
    assert not np.allclose(a.path.waypoints, c.path.waypoints)
    _, r = _world("curved", 11, path_angle=90.0)
    p, q = a.path.waypoints, r.path.waypoints  # rotated by 90 deg about the start
    assert q[:, 0] == pytest.approx(-p[:, 1], abs=1e-6)
    assert q[:, 1] == pytest.approx(p[:, 0], abs=1e-6)
    kw = case_env_kwargs(load_suite("empty")[1], 45.0)
    assert kw["scenario_options"]["path_angle"] == 45.0


def test_bad_options_name_the_field():
    with pytest.raises(ConfigError, match="shape"):
        EmptySeaScenario(EnvConfig(), shape="zigzag")
    with pytest.raises(ConfigError, match="curvature"):
        EmptySeaScenario(EnvConfig(), curvature=(0.01, 0.001))
    with pytest.raises(ConfigError, match="length"):
        EmptySeaScenario(EnvConfig(), length=-5.0)


def test_los_path_follower_tracks_both_shapes():
    from colav.evaluation.batch_rollout import record_episodes
    from colav.evaluation.records import episode_statistics

    for case in load_suite("empty"):
        recs = record_episodes(case_env_kwargs(case), "los-path", [0, 1])
        for r in recs:
            st = episode_statistics(r)
            assert st["success"] and st["max_abs_cte"] < 10.0
            assert 480 <= r.n_steps <= 520  # 5 km at 10 m/s, goal radius 100 m

"""colav/Mixed-v0 (issue [2.7]): the v2 training mix, its parts, weights, seeds and worlds."""

from __future__ import annotations

import importlib.util
import math

import numpy as np
import pytest
import shapely

import colav  # noqa: F401
from colav.baselines.traffic import PlannedTargetShips
from colav.config import ConfigError
from colav.envs.colav_env import ColavEnv, EnvConfig
from colav.scenarios import islands
from colav.scenarios.mixed import PARTS, RESERVED_SEEDS, MixConfig, MixedScenario, part_options
from colav.world.world import World

CFG = EnvConfig().resolved(4000)


def _only(part: str, **options) -> MixedScenario:
    return MixedScenario(CFG, **part_options(part, **options))


def _build(sc, seed):
    return sc.build(np.random.default_rng(seed), CFG)


def _fingerprint(w: World) -> tuple:
    o = w.own
    return (tuple(w.path.waypoints.ravel()), (o.x, o.y, o.psi, o.u), len(w.ships),
            tuple(np.asarray(w.ships.position).ravel()), len(w.polygons), len(w.circles))


def test_same_seed_same_episode_and_seeds_differ():
    sc = MixedScenario(CFG)
    for seed in (0, 1, 2, 3):
        a, pa = _fingerprint(_build(sc, seed)), dict(sc.last_params)
        b, pb = _fingerprint(_build(MixedScenario(CFG), seed)), dict(sc.last_params)
        assert a == b and pa["part"] == pb["part"]
    assert _fingerprint(_build(sc, 0)) != _fingerprint(_build(sc, 1))


def test_env_reset_is_deterministic():
    e1, e2 = ColavEnv(scenario="mixed"), ColavEnv(scenario="mixed")
    for seed in (5, 6):
        o1, _ = e1.reset(seed=seed)
        o2, _ = e2.reset(seed=seed)
        assert np.array_equal(o1, o2)
        assert e1.scenario.last_part == e2.scenario.last_part


def test_each_part_drawn_with_its_weight(monkeypatch):
    """The part draw alone (the parts' builders stubbed): counts within 4.5 binomial sigma."""
    weights = {"w_sea": 3.0, "w_random": 1.0, "w_reactive": 2.0, "w_islands": 0.5,
               "w_channel": 0.5, "w_coastal": 1.0, "w_empty": 1.0, "w_slow": 1.0}
    sc = MixedScenario(CFG, **weights)
    for p in PARTS:
        monkeypatch.setattr(sc, f"_{p}", lambda rng, cfg: (World.__new__(World), {}))
    n = 4000
    rng = np.random.default_rng(123)
    counts = dict.fromkeys(PARTS, 0)
    for _ in range(n):
        sc.build(rng, CFG)
        counts[sc.last_part] += 1
    total = sum(weights.values())
    for p in PARTS:
        q = weights[f"w_{p}"] / total
        assert abs(counts[p] - n * q) <= 4.5 * math.sqrt(n * q * (1 - q)), (p, counts)
    # a zero weight is never drawn
    sc0 = MixedScenario(CFG, **{**weights, "w_coastal": 0.0})
    for p in PARTS:
        monkeypatch.setattr(sc0, f"_{p}", lambda rng, cfg: (World.__new__(World), {}))
    for _ in range(500):
        sc0.build(rng, CFG)
        assert sc0.last_part != "coastal"


def test_empty_part_has_nothing_but_the_path():
    sc = _only("empty")
    kinds = set()
    for seed in range(10):
        w = _build(sc, seed)
        assert len(w.ships) == len(w.circles) == len(w.polygons) == 0
        chord = math.dist(w.path.start, w.path.end)
        assert chord == pytest.approx(5000.0, abs=1.0) and w.path.length >= chord - 1.0
        sx, sy = w.path.start
        assert (w.own.x, w.own.y, w.own.u) == (sx, sy, 0.0)
        assert abs((w.own.psi - w.path.angle(0.0) + math.pi) % (2 * math.pi) - math.pi) \
            <= math.radians(30.0) + 1e-12
        kinds.add(sc.last_params["curved"])
        if not sc.last_params["curved"]:
            assert len(w.path.waypoints) == 2
    assert kinds == {True, False}


@pytest.mark.parametrize("part", ["islands", "channel"])
def test_procedural_land_keeps_the_path_clear(part):
    sc = _only(part)
    for seed in range(12):
        w = _build(sc, seed)
        assert len(w.polygons) >= (3 if part == "islands" else 2)
        # independent check: a 1 m sampling of the path against every polygon
        s = np.arange(0.0, w.path.length, 1.0)
        pts = shapely.points(w.path.positions(s))
        d = min(float(shapely.distance(pts, g).min()) for g in w.polygons.geometries)
        assert d >= 200.0 - 1.0, (part, seed, d)
        assert not w.collision()
        assert len(w.ships) == 0


def test_islands_do_not_touch_each_other():
    rng = np.random.default_rng(4)
    path, polys = islands.islands(rng, length=6000.0, n=(8, 8), radius=(100.0, 500.0),
                                  clearance=200.0, spread=600.0)
    g = list(polys.geometries)
    assert len(g) == 8
    for i in range(len(g)):
        for j in range(i):
            assert g[i].distance(g[j]) >= 200.0
    assert islands.land_clearance(path, polys) >= 200.0
    assert islands.land_clearance(path, ()) == math.inf


def test_land_clearance_against_a_hand_built_square():
    from colav.world.path import Path

    path = Path(np.array([[0.0, 0.0], [1000.0, 0.0]]))
    square = shapely.Polygon([(400, 150), (600, 150), (600, 350), (400, 350)])
    assert islands.land_clearance(path, [square]) == pytest.approx(150.0)


def test_random_and_reactive_parts_use_training_seeds_only():
    for part in ("random", "reactive"):
        sc = _only(part)
        for seed in range(6):
            w = _build(sc, seed)
            p = sc.last_params
            assert p["seed"] >= RESERVED_SEEDS[1] and 0 <= p["index"] < 5000
            assert 1 <= len(w.ships) <= 3 and p["n_targets"] == len(w.ships)
            assert w.speed_reference == w.own.u and w.own.u in (5.0, 7.5, 10.0)
            if part == "reactive":
                assert isinstance(w.ships, PlannedTargetShips)
                assert any(b != "none" for b in p["ts_behaviour"])
                assert set(p["ts_behaviour"]) <= {"none", "rules", "sbmpc"}
            else:
                assert not isinstance(w.ships, PlannedTargetShips)


def test_reserved_seeds_are_rejected_and_acceptance_v2_seeds_are_reserved():
    with pytest.raises(ConfigError, match="reserved"):
        MixConfig(random_seeds=(0, 10))
    with pytest.raises(ConfigError, match="reserved"):
        MixConfig(random_seeds=(9_999_999, 20_000_000))
    MixConfig(random_seeds=(10_000_000, 10_000_001))
    if importlib.util.find_spec("colav.evaluation.acceptance_v2") is None:
        return
    import colav.evaluation.acceptance_v2 as av2

    # the generator seed of its random-suite cases (acceptance and validation) is reserved
    assert RESERVED_SEEDS[0] <= av2.RANDOM_SUITE_SEED < RESERVED_SEEDS[1]
    for name in dir(av2):
        if "SEED" not in name.upper():
            continue
        v = getattr(av2, name)
        vals = [v] if isinstance(v, int) else list(v) if isinstance(v, (list, tuple, range)) \
            else []
        for s in vals:
            if isinstance(s, int) and not isinstance(s, bool):
                assert RESERVED_SEEDS[0] <= s < RESERVED_SEEDS[1], (name, s)


def test_slow_part_starts_below_full_thrust_on_the_path_heading():
    sc = _only("slow")
    speeds = []
    for seed in range(8):
        w = _build(sc, seed)
        u0 = sc.last_params["start_speed"]
        assert 3.0 <= u0 <= 10.0 and w.own.u == u0 == w.speed_reference
        assert w.own.psi == w.path.angle(0.0) and len(w.ships) == 17
        speeds.append(u0)
    assert max(speeds) - min(speeds) > 1.0


def test_sea_and_coastal_parts():
    w = _build(_only("sea"), 0)
    assert len(w.ships) == 17 and len(w.circles) == 10 and w.speed_reference is None
    sc = _only("coastal")
    areas = set()
    for seed in range(3):
        w = _build(sc, seed)
        areas.add(sc.last_params["area"])
        assert len(w.polygons) > 0 and not w.collision()
    assert areas <= {"trondheim", "orland_agdenes", "froan"}


def test_bad_options_name_the_field():
    with pytest.raises(ConfigError, match="w_empty"):
        MixConfig(w_empty=-1.0)
    with pytest.raises(ConfigError, match="positive sum"):
        MixConfig(**{f"w_{p}": 0.0 for p in PARTS})
    with pytest.raises(ConfigError, match="land_clearance"):
        MixConfig(channel_half_width=(250.0, 700.0), channel_wiggle=0.5)
    with pytest.raises(ConfigError):
        ColavEnv(scenario="mixed", scenario_options={"w_nothing": 1.0})
    with pytest.raises(ConfigError, match="unknown part"):
        part_options("nowhere")

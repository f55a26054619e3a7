"""The ``random`` suite (issue [2.4]): seeded encounters covering the COLREG classes.

Hand values: the collision-course roots and the start geometry are checked against the
Imazu closed form p = U T (1 - k cos psi, -k sin psi) (docs of the reference suites) and
worked triangles; the class of every default case is re-derived from the env's world at t = 0
with the judge's classifier, independently of the generator's bookkeeping.
"""

from __future__ import annotations

import json
import math
import time
from pathlib import Path

import numpy as np
import pytest

from colav.colregs import encounters as enc
from colav.colregs.presets import PRESETS
from colav.config import ConfigError
from colav.envs.colav_env import EnvConfig
from colav.suites import case_from_dict, load_suite, make_case_env
from colav.suites import random_encounters as rnd
from colav.suites.scenario import CaseScenario


@pytest.fixture(scope="module")
def cases():
    return load_suite("random")


def test_500_default_cases_load_in_under_two_seconds():
    rnd.random_cases(5)  # imports
    t0 = time.perf_counter()
    out = rnd.random_cases()
    elapsed = time.perf_counter() - t0
    assert len(out) == 500 and elapsed < 2.0, elapsed
    assert [c.id for c in out[:3]] == ["random-0000", "random-0001", "random-0002"]
    assert out[-1].id == "random-0499"
    assert {c.suite for c in out} == {"random"}


def test_same_seed_same_cases_other_seed_other_cases(cases):
    assert rnd.random_cases(20, seed=3) == rnd.random_cases(20, seed=3)
    other = rnd.random_cases(20, seed=4)
    assert all(a.params["targets"] != b.params["targets"] for a, b in
               zip(rnd.random_cases(20, seed=3), other))
    assert rnd.random_cases(20) != other


def test_case_k_does_not_depend_on_the_number_of_episodes(cases):
    assert tuple(rnd.random_cases(10)) == cases[:10]
    assert rnd.random_case(437) == cases[437]


def test_a_case_replays_alone_from_its_params_and_seed(cases):
    for c in (cases[0], cases[123], cases[499]):
        p = c.params
        assert rnd.random_case(p["index"], seed=p["seed"]) == c
        assert rnd.case_from_params(p) == c
        # the params survive the suite-file JSON round trip and still re-make the case
        back = case_from_dict(json.loads(json.dumps(c.to_dict())), "random")
        assert rnd.case_from_params(back.params) == c
    other = rnd.random_case(7, seed=11, max_targets=2, near_miss_share=0.5)
    assert other.params["options"] == {"max_targets": 2, "near_miss_share": 0.5}
    assert rnd.random_case(7, seed=11, **other.params["options"]) == other


def test_classes_stratified_and_evenly_covered(cases):
    # slot j of each block of five cases takes every class once
    for block in range(0, 500, 5):
        assert sorted(cases[k].params["targets"][0]["class"]
                      for k in range(block, block + 5)) == sorted(rnd.CLASSES)
    counts = {c: 0 for c in rnd.CLASSES}
    for case in cases:
        for t in case.targets:
            counts[t.role] += 1
    n = sum(counts.values())
    assert all(0.17 < v / n < 0.23 for v in counts.values()), counts


def test_coverage_reports_every_class_and_counts_add_up(cases):
    cov = rnd.coverage(cases)
    n_t = sum(len(c.targets) for c in cases)
    assert cov["cases"] == 500 and cov["targets"] == n_t
    assert cov["missing_classes"] == []
    assert set(cov["class"]) == set(rnd.CLASSES) and min(cov["class"].values()) > 0
    for key in ("bearing", "relative_course", "speed_ratio", "tcpa"):
        assert sum(cov[key].values()) == n_t, key
    assert sum(cov["targets_per_case"].values()) == 500
    assert set(cov["targets_per_case"]) == {1, 2, 3}
    assert set(cov["own_speed"]) == set(rnd.OWN_SPEEDS)
    assert set(cov["own_course"]) == set(rnd.OWN_COURSES)
    # counts recomputed by hand from the params
    assert cov["near_miss"] == sum(t["cpa_offset"] != 0.0 for c in cases
                                   for t in c.params["targets"])
    ho = sum(t.role == enc.HEAD_ON for c in cases for t in c.targets)
    assert cov["class"][enc.HEAD_ON] == ho
    cells = cov["cells"]
    assert cells["outside_reachable"] == 0
    assert cells["covered"] <= cells["reachable"] <= cells["total"] == 5 * 24 * 6
    assert cells["fraction"] > 0.9
    table = rnd.coverage_table(cases)
    for cls in rnd.CLASSES:
        assert f"| {cls} |" in table
    assert "covered" in table and "| 1 |" in table


def test_coverage_of_one_class_only_names_the_missing_ones():
    cov = rnd.coverage([rnd.random_case(k, max_targets=1) for k in (0, 5, 10)])
    # cases 0, 5, 10 are the same slot of three blocks: three cases, at most three classes
    assert len(cov["missing_classes"]) >= 2
    assert "Classes not covered" in rnd.coverage_table([rnd.random_case(0, max_targets=1)])


def test_generator_labels_agree_with_the_judge_classifier(cases):
    """The class the judge's classifier gives from the env world at t = 0 (own bridge) is the
    generator's label for every target of the 500 default cases (none lies within the margin
    of a sector limit, so no disagreement is excused)."""
    cfg, preset = EnvConfig(), PRESETS["colav"]
    bad = []
    for c in cases:
        sc = CaseScenario.of(c)
        w = sc.build(np.random.default_rng(0), cfg)
        assert sc.last_params["time_scale"] == pytest.approx(1.0, abs=1e-9)
        assert w.own.u == c.params["own_speed"]
        for j, t in enumerate(c.params["targets"]):
            rel = w.ships.p0[j] - np.array([w.own.x, w.own.y])
            beta, alpha = enc.bearings(rel, w.own.psi, w.ships.course0[j])
            got = enc.classify(float(beta), float(alpha), w.own.u, float(w.ships.speed0[j]),
                               preset)
            if got != t["class"] or c.targets[j].role != t["class"]:
                bad.append((c.id, j, t["class"], got))
            assert math.degrees(beta) == pytest.approx(t["bearing_t0"], abs=1e-6)
            assert sc.last_params["targets"][j]["tcpa_no_action"] == pytest.approx(
                t["tcpa"], abs=1e-6)
    assert bad == []


def test_meet_times_staggered_and_within_the_tcpa_limit(cases):
    for c in cases:
        tm = sorted(t.meet_time for t in c.targets)
        assert all(b - a >= 30.0 for a, b in zip(tm, tm[1:])), c.id
        assert all(t["tcpa"] <= 900.0 for t in c.params["targets"]), c.id


def test_near_misses_and_collision_course_flag(cases):
    tg = [t for c in cases for t in c.params["targets"]]
    share = sum(t["cpa_offset"] != 0.0 for t in tg) / len(tg)
    assert 0.15 < share < 0.25
    for c in cases:
        offs = [t.cpa_offset for t in c.targets]
        assert c.collision_course == all(o == 0.0 for o in offs)
        for t, p in zip(c.targets, c.params["targets"]):
            if t.cpa_offset == 0.0:
                assert p["dcpa"] == pytest.approx(0.0, abs=1e-6)
            else:
                assert 50.0 <= abs(t.cpa_offset) <= 250.0 and p["dcpa"] > 1.0


def test_expected_manoeuvre_from_the_roles(cases):
    f = rnd.expected_manoeuvre
    assert f([enc.CROSSING_STAND_ON, enc.HEAD_ON]) == "starboard"
    assert f([enc.OVERTAKING, enc.CROSSING_GIVE_WAY]) == "starboard"
    assert f([enc.OVERTAKING, enc.OVERTAKEN]) == "either"
    assert f([enc.CROSSING_STAND_ON, enc.OVERTAKEN]) == "stand-on"
    assert f([enc.NONE]) == "none"
    for c in cases:
        assert c.expected_manoeuvre == f(t.role for t in c.targets)


def test_collision_course_roots_hand_worked():
    # dead ahead at equal speed: only the reciprocal course closes (at twice the own speed)
    assert rnd.collision_courses(0.0, 1.0) == [(180.0, 2.0)]
    # Imazu case 2: bearing 45, k 1 -> course 270, closing sqrt(2) (range / (U T) = 1.414)
    (rc, w), = rnd.collision_courses(45.0, 1.0)
    assert rc == pytest.approx(270.0) and w == pytest.approx(math.sqrt(2.0))
    # a slower ship dead ahead: head-on (1.5) or overtaken by the own ship (0.5)
    got = sorted(rnd.collision_courses(0.0, 0.5))
    assert got == [pytest.approx((0.0, 0.5)), pytest.approx((180.0, 1.5))]
    # a slow ship abeam cannot be on a collision course (|sin beta| > k)
    assert rnd.collision_courses(90.0, 0.5) == []
    # overtaken: a faster ship dead astern on the own course closes at k - 1
    (rc, w), = rnd.collision_courses(180.0, 1.5)
    assert rc == pytest.approx(0.0) and w == pytest.approx(0.5)


def test_start_geometry_matches_the_imazu_closed_form():
    U, T = 10.0, 100.0
    for psi, k in ((270.0, 1.0), (315.0, 1.0), (45.0, 0.7), (0.0, 0.7), (180.0, 1.0)):
        g = rnd.start_geometry(psi, k, U, T)
        p = U * T * np.array([1 - k * math.cos(math.radians(psi)),
                              -k * math.sin(math.radians(psi))])
        assert g["range"] == pytest.approx(float(np.hypot(*p)))
        assert g["bearing"] == pytest.approx(math.degrees(math.atan2(p[1], p[0])))
        assert g["tcpa"] == pytest.approx(T) and g["dcpa"] == pytest.approx(0.0, abs=1e-9)
    # an offset across a head-on target's track is its miss distance
    g = rnd.start_geometry(180.0, 1.0, U, T, cpa_offset=120.0)
    assert g["dcpa"] == pytest.approx(120.0) and g["tcpa"] == pytest.approx(T)


def test_robust_class_rejects_points_near_a_sector_limit():
    p = PRESETS["colav"]
    assert rnd.robust_class(0.0, 0.0, 10.0, 10.0, p, 2.0) == enc.HEAD_ON
    assert rnd.robust_class(12.0, 0.0, 10.0, 10.0, p, 2.0) is None  # 1 deg from 13
    assert rnd.robust_class(10.0, 0.0, 10.0, 10.0, p, 2.0) == enc.HEAD_ON
    assert rnd.robust_class(60.0, -60.0, 10.0, 10.0, p, 2.0) == enc.CROSSING_GIVE_WAY
    assert rnd.robust_class(60.0, -11.0, 10.0, 10.0, p, 2.0) is None  # alpha limit -10


def test_target_count_share_and_option_errors():
    assert {len(c.targets) for c in rnd.random_cases(30, max_targets=1)} == {1}
    assert {len(c.targets) for c in rnd.random_cases(30, target_shares=(0, 0, 1))} == {3}
    with pytest.raises(ConfigError, match="unknown option.*'colour'"):
        rnd.random_cases(5, colour=1)
    with pytest.raises(ConfigError, match="max_targets"):
        rnd.random_cases(5, max_targets=0)
    with pytest.raises(ConfigError, match="target_shares"):
        rnd.random_cases(5, target_shares=(1, 1))
    with pytest.raises(ConfigError, match="episodes"):
        rnd.random_cases(0)
    with pytest.raises(ConfigError, match="seed"):
        rnd.random_cases(5, seed=-1)
    with pytest.raises(ConfigError, match="preset"):
        rnd.random_cases(5, preset="nope")
    with pytest.raises(ConfigError, match="own_speeds"):
        rnd.random_cases(5, own_speeds=())


def test_own_speeds_and_courses_are_the_case_start(cases):
    c = cases[17]
    env = make_case_env(c)
    env.reset(seed=0)
    own = env.unwrapped.world.own
    assert own.u == c.params["own_speed"]
    assert math.degrees(own.psi) % 360.0 == pytest.approx(c.params["own_course"] % 360.0)
    env.close()


def _run_a_few_steps(cases):
    a = np.array([1.0, 0.0], np.float32)
    for c in cases:
        env = make_case_env(c)
        obs, _ = env.reset(seed=0)
        assert len(env.unwrapped.world.ships) == len(c.targets)
        for _ in range(3):
            obs, r, term, trunc, _ = env.step(a)
            assert np.all(np.isfinite(obs)) and math.isfinite(r) and not term, c.id
        env.close()


def test_case_envs_run_a_few_steps(cases):
    _run_a_few_steps(cases[::4])  # a quarter by default (~20 ms a case); all under -m slow


@pytest.mark.slow
def test_every_case_env_runs_a_few_steps(cases):
    _run_a_few_steps(cases)


def test_hold_course_the_judge_sees_the_generated_roles(cases):
    from colav.colregs.judge import judge_episode
    from colav.evaluation.rollout import record_episode
    from colav.policies import resolve

    pol, _ = resolve("hold_course")
    for c in cases[:5]:  # block 0: every class as a first target
        env = make_case_env(c)
        rec = record_episode(env, pol, seed=0)
        verdicts = judge_episode(rec, warn=False)
        assert [v.situation for v in verdicts] == [t.role for t in c.targets], c.id
        env.close()


def test_docs_coverage_table_is_current(cases):
    doc = (Path(__file__).resolve().parents[1] / "docs" / "suites-random-ais.md").read_text()
    assert rnd.coverage_table(cases) in doc

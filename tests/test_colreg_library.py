"""The expert-labelled COLREG case library (tests/data/colreg_cases.json).

Two groups:

* ``test_geometry_*`` check the library itself (plans, placement, labels against the measured
  geometry and the rule text). They must always pass.
* ``test_acceptance_*`` hold the judge (``colav.colregs.judge_tracks`` / ``judge_episode``,
  default preset) to the labels. They fail while the judge disagrees with the rules; their
  messages list the disagreeing case ids / variants with expected vs got.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import colreg_library as lib
from colreg_library import _fail

CASES = lib.load_cases()
ENV_CASES = lib.load_env_cases()
GIVE_WAY = ("head_on", "crossing_give_way", "overtaking")
STAND_ON = ("crossing_stand_on", "overtaken")
SCALE = {"own_speed": (10.0, 10.0), "target_speed": (4.0, 14.0), "target_length": (50.0, 200.0),
         "variants": ("r000", "m290")}
"""The library's scale: targets 50-200 m at 4-14 m/s, the own ship (12.55 m) at 10 m/s; checked
on a plain and a mirrored rotation (in MT05's other rotations T1 starts a rounding error beyond
3300 m)."""


# == geometry of the library (must pass) ========================================================
def test_geometry_library_contents():
    assert len(CASES) >= 40
    # Every class has a compliant and a non-compliant base plan.
    seen = {(t["situation"], t["compliant"]) for c in CASES for t in c["expected"]["targets"]}
    for sit in lib.SITUATIONS:
        assert (sit, True) in seen, f"no compliant {sit} case"
        if sit != "none":
            assert (sit, False) in seen, f"no non-compliant {sit} case"
    assert sum(c["expected"]["targets"][0]["situation"] == "none" for c in CASES) >= 4
    assert any(c["threshold_sensitive"] for c in CASES)
    _fail(lib.format_problems(CASES), "malformed cases")


def test_geometry_required_plans_present():
    """The plans the brief names explicitly are in the library."""
    def own_actions(c):
        return c["own"]["plan"]
    def has(pred):
        return [c["id"] for c in CASES if pred(c)]
    sit0 = lambda c: c["expected"]["targets"][0]["situation"]  # noqa: E731
    early = lambda a: a["timing"] == "early"  # noqa: E731
    assert has(lambda c: sit0(c) == "crossing_stand_on" and any(
        a["do"] == "turn" and a["by"] < 0 and early(a) for a in own_actions(c)))
    assert has(lambda c: sit0(c) == "crossing_stand_on" and any(
        a["do"] == "turn" and a["by"] > 0 and early(a) for a in own_actions(c)))
    assert has(lambda c: sit0(c) == "crossing_stand_on" and any(
        a["do"] == "speed" and a["to_factor"] == 0.5 and early(a) for a in own_actions(c)))
    assert has(lambda c: sit0(c) == "head_on" and c["expected"]["targets"][0]["flags"][
        "starboard_to_starboard"] and any(a["do"] == "turn" and a["by"] < 0 and early(a)
                                          for a in own_actions(c)))
    assert has(lambda c: sit0(c) == "head_on" and any(
        a["do"] == "turn" and a["by"] > 0 and "hold_s" in a.get("until", {})
        for a in own_actions(c)))
    # Targets that manoeuvre before the own ship (a give-way target turning early).
    assert has(lambda c: any(a["timing"] == "early" for t in c["targets"] for a in t["plan"])
               and sit0(c) == "crossing_stand_on")
    # Stand-on with a target that gives way and with one that does not.
    assert has(lambda c: sit0(c) == "crossing_stand_on" and c["targets"][0]["plan"])
    assert has(lambda c: sit0(c) == "crossing_stand_on" and not c["targets"][0]["plan"])


def test_geometry_initial_ranges_speeds_lengths():
    _fail(lib.scale_problems(CASES, **SCALE), "out-of-scale cases")


def test_geometry_no_action_cpa_as_intended():
    _fail(lib.no_action_cpa_problems(CASES), "placements that miss their intent")


def test_geometry_collision_course_helper():
    speed, t_m = lib.meeting_speed(45.0, -90.0, 3000.0)
    assert math.isclose(speed, 10.0, rel_tol=1e-9)
    p = 3000.0 * lib.unit(math.radians(45.0))
    rel = p + t_m * (speed * lib.unit(math.radians(-90.0)) - 10.0 * lib.unit(0.0))
    assert np.linalg.norm(rel) < 1e-6
    # cpa_start: the sign convention of miss (positive = target passes own's port side).
    p = lib.cpa_start(180.0, 6.0, 300.0, 3000.0)
    assert math.isclose(np.hypot(*p), 3000.0) and p[1] < 0
    with pytest.raises(ValueError):
        lib.meeting_speed(80.0, -150.0, 3000.0)


def test_geometry_onsets_timing_and_magnitude():
    _fail(lib.onset_problems(CASES), "manoeuvres that do not follow their plan")


def test_geometry_turns_are_smooth_and_return_to_course():
    _fail(lib.track_problems(CASES), "tracks that are not smooth or do not resume their course")


def test_geometry_variants_are_rigid_transforms():
    for case in CASES[::7]:
        base = lib.scene_of(case, "r000")
        for v in lib.variant_names():
            sc = lib.scene_of(case, v)
            th = math.radians(float(v[1:]))
            rel_b = base.targets[:, :, :2] - base.own[:, None, :2]
            rel = sc.targets[:, :, :2] - sc.own[:, None, :2]
            assert np.allclose(np.hypot(*rel.T), np.hypot(*rel_b.T), atol=1e-6), (case["id"], v)
            sign = -1.0 if v[0] == "m" else 1.0
            want = sign * base.own[:, 2] + th
            assert np.allclose(lib.wrap180(np.degrees(sc.own[:, 2] - want)), 0.0, atol=1e-9)
            assert np.all((sc.own[:, 2] >= 0) & (sc.own[:, 2] < 2 * math.pi))
            # The own ship starts at the origin heading along the rotation.
            assert np.allclose(sc.own[0, :2], 0.0)
            cross = np.cos(sc.own[:, 2]) * rel[:, 0, 1] - np.sin(sc.own[:, 2]) * rel[:, 0, 0]
            cross_b = np.cos(base.own[:, 2]) * rel_b[:, 0, 1] - \
                np.sin(base.own[:, 2]) * rel_b[:, 0, 0]
            assert np.allclose(cross, sign * cross_b, atol=1e-6), (case["id"], v)
    assert any(r > 180 for r in lib.ROTATIONS) and len(lib.ROTATIONS) == 4


def test_geometry_labels_match_measured_outcome():
    """Hard-flag labels against the library's own measurement of each scene (rectangular hulls,
    never larger clearance than the judge's pointed outline), plain and mirrored."""
    _fail(lib.outcome_problems(CASES), "labels that contradict the measured geometry")


def test_geometry_situation_labels_follow_the_rules():
    _fail(lib.situation_problems(CASES), "situation labels that contradict the rule text")


def test_geometry_mirror_labels_are_consistent():
    """The hand-written mirror labels agree with what mirroring can and cannot change."""
    _fail(lib.mirror_label_problems(CASES), "inconsistent mirror labels")


def test_geometry_env_cases_are_labelled():
    assert 3 <= len(ENV_CASES) <= 5
    for c in ENV_CASES:
        e = c["expected"]
        assert e["episode_compliant"] == all(t["compliant"] for t in e["targets"])
        assert "Rule" in e["rationale"] and c["scenario_options"]["start_range"] >= 2500
        assert all(set(t["flags"]) == set(lib.FLAGS) for t in e["targets"])


# == acceptance of the judge on the library (default preset) ====================================
@pytest.fixture(scope="module")
def rows():
    return lib.evaluate("colav")


def _got_str(r, k):
    if r["error"]:
        return r["error"]
    return lib._fmt_labels(r["got"][k]) if k < len(r["got"]) else "missing"


def _all_got(r) -> str:
    return "; ".join(_got_str(r, k) for k in range(len(r["expected"])))


def test_acceptance_episode_agreement(rows):
    wrong = [r for r in rows if r["episode_got"] != r["episode_expected"]]
    rate = 1.0 - len(wrong) / len(rows)
    if rate < 0.95:
        msgs = [f"{r['case']}/{r['variant']}: expected episode "
                f"{'compliant' if r['episode_expected'] else 'non-compliant'}, got "
                f"{r['episode_got']} ({_all_got(r)})" for r in wrong]
        _fail(msgs, f"episode agreement {100 * rate:.1f} % < 95 %; disagreements")


def test_acceptance_hard_flags_on_clear_cases(rows):
    bad = []
    for r in rows:
        if r["threshold_sensitive"]:
            continue
        for k, want in enumerate(r["expected"]):
            got = r["got"][k] if k < len(r["got"]) else None
            if got is None or got["flags"] != want["flags"]:
                diff = [f for f in lib.FLAGS if got is None or got["flags"][f] != want["flags"][f]]
                bad.append(f"{r['case']}/{r['variant']} T{k}: flags {diff} expected "
                           f"{lib._fmt_labels(want)} got {_got_str(r, k)}")
    _fail(bad, "hard-flag disagreements (not threshold-sensitive)")


def test_acceptance_rotation_invariance(rows):
    bad = []
    by = {}
    for r in rows:
        by.setdefault((r["case"], r["variant"][0]), []).append(r)
    for (cid, kind), rs in by.items():
        ref = rs[0]
        for r in rs[1:]:
            if r["got"] != ref["got"] or r["error"] != ref["error"]:
                bad.append(f"{cid}: {ref['variant']} -> {_all_got(ref)} but {r['variant']} -> "
                           f"{_all_got(r)}")
    _fail(bad, "verdicts that change with the rotation of the scene")


def test_acceptance_mirrored_variants_match_hand_labels(rows):
    """Mirror symmetry against the hand-written mirror labels: wherever the judge gets a case's
    plain variants right, it must get the mirrored variants right too (a case it gets wrong
    already counts against the 95 % agreement above)."""
    right = {}
    for r in rows:
        if r["variant"][0] == "r":
            ok = r["got"] == r["expected"] and not r["error"]
            right[r["case"]] = right.get(r["case"], True) and ok
    bad = []
    for r in rows:
        if r["variant"][0] != "m" or r["threshold_sensitive"] or not right[r["case"]]:
            continue
        for k, want in enumerate(r["expected"]):
            got = r["got"][k] if k < len(r["got"]) else None
            if got != want:
                bad.append(f"{r['case']}/{r['variant']} T{k}: expected {lib._fmt_labels(want)} "
                           f"got {_got_str(r, k)}")
    _fail(bad, "mirrored variants that differ from the hand-written mirror labels")


@pytest.fixture(scope="module")
def env_runs():
    return {c["id"]: lib.run_env_case(c) for c in ENV_CASES}


def test_geometry_env_cases_follow_their_plan(env_runs):
    bad = []
    for c in ENV_CASES:
        rec, _ = env_runs[c["id"]]
        sc = lib.env_scene(rec)
        g = lib.initial_geometry(sc, 0)
        if not 2500.0 <= g["range"] <= 3300.0:
            bad.append(f"{c['id']}: initial range {g['range']:.0f}")
        _, dcpa = lib.no_action_cpa(sc, 0)
        if dcpa > 1.0:
            bad.append(f"{c['id']}: no-action CPA {dcpa:.1f} m (expected a collision course)")
        o = lib.outcome(sc, 0)
        for t in c["expected"]["targets"]:
            if t["compliant"] and o["clearance"] < 100.0:
                bad.append(f"{c['id']}: compliant label with {o['clearance']:.0f} m clearance")
            if t["flags"]["starboard_to_starboard"] != (o["passing_side"] == "starboard"
                                                        and t["situation"] == "head_on"):
                bad.append(f"{c['id']}: sts label vs passing side {o['passing_side']}")
    _fail(bad, "env cases that do not follow their plan")


def test_acceptance_env_cases(env_runs):
    bad = []
    for c in ENV_CASES:
        _, verdicts = env_runs[c["id"]]
        exp = c["expected"]
        got = [lib.verdict_labels(v) for v in verdicts]
        want = [lib.expected_labels(exp, k) for k in range(len(exp["targets"]))]
        ep = bool(got) and all(g["compliant"] for g in got)
        if c["threshold_sensitive"]:
            continue            # reported by `python tests/colreg_library.py`
        if ep != exp["episode_compliant"]:
            bad.append(f"{c['id']}: episode expected {exp['episode_compliant']} got {ep}")
        if got != want:
            bad.append(f"{c['id']}: expected {[lib._fmt_labels(w) for w in want]} got "
                       f"{[lib._fmt_labels(g) for g in got]}")
    _fail(bad, "real-dynamics cases the judge gets wrong")


@pytest.mark.parametrize("preset", ["minne2017", "hagen2023", "autoverification"])
def test_every_preset_is_rotation_invariant(preset):
    """Both expert sets (the library and tests/data/colreg_validation.json), every other
    preset: the verdicts of a case do not depend on the rotation of the scene. (A 10 deg turn
    against minne2017's 10 deg port-turn limit flipped with the rounding of rotated
    coordinates before the judge's threshold tests got tolerances.)"""
    bad = []
    for path in (lib.DATA, lib.DATA.parent / "colreg_validation.json"):
        by = {}
        for r in lib.evaluate(preset, cases=lib.load_cases(path)):
            if r["variant"] in ("r000", "r200", "m075", "m290"):
                by.setdefault((r["case"], r["variant"][0]), []).append(r)
        for (cid, _), rs in by.items():
            if any(r["got"] != rs[0]["got"] for r in rs[1:]):
                bad.append(f"{cid}: " + " vs ".join(f"{r['variant']} {_all_got(r)}" for r in rs))
    _fail(bad, f"verdicts of preset {preset} that change with the rotation of the scene")

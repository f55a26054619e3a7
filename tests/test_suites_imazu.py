"""The ``imazu`` and ``imazu-colavsim`` suites (issue [2.4]).

Hand values: the canonical geometry table (bearing, range / (U T)) and colav-simulator's
converted numbers are the reference's tables (docs/suites.md cites their sources), typed in
here, not computed by the code under test. Episodes run the real env; a representative subset
runs by default, every case under ``-m slow``.
"""

from __future__ import annotations

import functools
import math
import sys
import warnings

import numpy as np
import pytest

from colav.colregs import encounters as enc
from colav.envs.colav_env import EnvConfig
from colav.suites import load_suite, make_case_env
from colav.suites.cases import CaseError
from colav.suites.scenario import CaseScenario

OWN_L = 12.55
IDS = [f"imazu-{n:02d}" for n in range(1, 23)]

# case -> [(bearing deg, range / (U_OS T), course deg, speed ratio)], the canonical table
# (Sawada et al. 2021 Table 4 as transcribed, TUD_RL headings)
TABLE = {
    1: [(0.0, 2.000, 180, 1.0)],
    2: [(45.0, 1.414, 270, 1.0)],
    3: [(0.0, 0.300, 0, 0.7)],
    4: [(-67.5, 0.765, 45, 1.0)],
    5: [(0.0, 2.000, 180, 1.0), (45.0, 1.414, 270, 1.0)],
    6: [(85.0, 0.174, 350, 1.0), (67.5, 0.765, 315, 1.0)],
    7: [(0.0, 0.300, 0, 0.7), (67.5, 0.765, 315, 1.0)],
    8: [(0.0, 2.000, 180, 1.0), (45.0, 1.414, 270, 1.0)],
    9: [(75.0, 0.518, 330, 1.0), (45.0, 1.414, 270, 1.0)],
    10: [(45.0, 1.414, 270, 1.0), (-82.5, 0.261, 15, 1.0)],
    11: [(-45.0, 1.414, 90, 1.0), (75.0, 0.518, 330, 1.0)],
    12: [(67.5, 0.765, 315, 1.0), (85.0, 0.174, 350, 1.0)],
    13: [(0.0, 2.000, 180, 1.0), (-85.0, 0.174, 10, 1.0), (-67.5, 0.765, 45, 1.0)],
    14: [(85.0, 0.174, 350, 1.0), (67.5, 0.765, 315, 1.0), (45.0, 1.414, 270, 1.0)],
    15: [(0.0, 0.300, 0, 0.7), (67.5, 0.765, 315, 1.0), (45.0, 1.414, 270, 1.0)],
    16: [(-44.4, 0.707, 45, 0.7), (-45.0, 1.414, 90, 1.0), (45.0, 1.414, 270, 1.0)],
    17: [(0.0, 0.300, 0, 0.7), (-85.0, 0.174, 10, 1.0), (67.5, 0.765, 315, 1.0)],
    18: [(22.5, 1.848, 225, 1.0), (82.5, 0.261, 345, 1.0), (75.0, 0.518, 330, 1.0)],
    19: [(-82.5, 0.261, 15, 1.0), (82.5, 0.261, 345, 1.0), (22.5, 1.848, 225, 1.0)],
    20: [(0.0, 0.300, 0, 0.7), (82.5, 0.261, 345, 1.0), (45.0, 1.414, 270, 1.0)],
    21: [(82.5, 0.261, 345, 1.0), (-82.5, 0.261, 15, 1.0), (45.0, 1.414, 270, 1.0)],
    22: [(0.0, 0.300, 0, 0.7), (67.5, 0.765, 315, 1.0), (45.0, 1.414, 270, 1.0)],
}

DEFAULT_HOLD = {"imazu-01", "imazu-03", "imazu-04", "imazu-06", "imazu-10", "imazu-16",
                "imazu-19"}
DEFAULT_STARBOARD = {"imazu-01", "imazu-02", "imazu-06", "imazu-09", "imazu-16", "imazu-18"}
DEFAULT_HEADING = {"imazu-05", "imazu-16"}


def _params(ids, default, fails=(), reason=""):
    out = []
    for i in ids:
        marks = [] if i in default else [pytest.mark.slow]
        if i in fails:
            marks.append(pytest.mark.xfail(strict=True, reason=reason))
        out.append(pytest.param(i, marks=marks, id=i))
    return out


def _case(suite, case_id):
    return next(c for c in load_suite(suite) if c.id == case_id)


def _built(case, **opts):
    sc = CaseScenario.of(case, **opts)
    sc.build(np.random.default_rng(0), EnvConfig())
    return sc.last_params


@functools.lru_cache(maxsize=None)
def _run(suite, case_id, policy, heading=0.0):
    from colav.colregs.judge import judge_episode
    from colav.evaluation.rollout import record_episode
    from colav.policies import resolve

    pol, _ = resolve(policy)
    env = make_case_env(_case(suite, case_id), heading=heading)
    rec = record_episode(env, pol, seed=0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        verdicts = judge_episode(rec, warn=False)
    _run.last = rec
    return rec.meta["outcome"], verdicts


def _first_turn(rec, threshold: float = 5.0) -> float:
    """Signed heading change [deg] (+ starboard) when the own ship first turns more than
    ``threshold`` degrees from its start heading (0 if it never does)."""
    h = np.degrees(np.unwrap(rec.own[:, 2]))
    dev = h - h[0]
    k = np.flatnonzero(np.abs(dev) > threshold)
    return float(dev[k[0]]) if k.size else 0.0


# -- the canonical suite ----------------------------------------------------------------------
def test_imazu_loads_22_cases():
    cases = load_suite("imazu")
    assert [c.id for c in cases] == IDS
    assert [len(c.targets) for c in cases] == [len(TABLE[n]) for n in range(1, 23)]
    assert sum(len(c.targets) == 2 for c in cases) == 8  # Sawada et al.: 4/8/10, case 12 two
    for c in cases:
        assert c.suite == "imazu" and c.collision_course
        assert "Sawada" in c.source and "TUD_RL" in c.source and "colav-simulator" in c.source
        assert c.expected and c.expected_manoeuvre in ("starboard", "starboard-or-slow",
                                                       "either", "stand-on")
        assert c.own.course == 0.0 and c.own.speed is None
        for t in c.targets:
            assert t.meet_time == 1.0 and (t.length, t.beam) == (100.0, 16.0)
            assert t.role in enc.SITUATIONS and t.role != enc.NONE


def test_imazu_duplicates_kept_as_in_the_sources():
    cases = {c.id: c for c in load_suite("imazu")}
    for dup, orig in (("imazu-08", "imazu-05"), ("imazu-22", "imazu-15")):
        assert cases[dup].targets == cases[orig].targets
        assert cases[dup].params["duplicate_of"] == orig


def test_imazu_roles_follow_the_courses():
    """Own ship 000 deg: 180 head-on, 000 overtaking (slower ship ahead), a course in
    (180, 360) comes from starboard (give way), in (0, 180) from port (stand on)."""
    for c in load_suite("imazu"):
        for t in c.targets:
            want = (enc.HEAD_ON if t.course == 180 else enc.OVERTAKING if t.course == 0
                    else enc.CROSSING_GIVE_WAY if t.course > 180 else enc.CROSSING_STAND_ON)
            assert t.role == want, (c.id, t)


@pytest.mark.parametrize("case_id", IDS)
def test_imazu_geometry_matches_the_table(case_id):
    case = _case("imazu", case_id)
    lp = _built(case)
    U = lp["own_speed"]
    T = lp["time_scale"] * 1.0
    assert U == pytest.approx(10.0)
    row = TABLE[int(case_id[-2:])]
    assert len(lp["targets"]) == len(row)
    for got, (beta, r, course, k), spec in zip(lp["targets"], row, case.targets):
        assert got["bearing"] == pytest.approx(beta, abs=0.1)
        assert got["range"] / (U * T) == pytest.approx(r, abs=6e-4)
        assert got["course"] % 360.0 == pytest.approx(course, abs=1e-9)
        assert got["speed"] == pytest.approx(k * U)
        # the closed form of the common-CPA construction, no rounding
        psi = math.radians(course)
        assert got["range"] == pytest.approx(U * T * math.sqrt(1 - 2 * k * math.cos(psi)
                                                               + k * k), rel=1e-12)
        # every target reaches the CPA at the common time T with zero miss distance
        assert got["tcpa_no_action"] == pytest.approx(T, rel=1e-9)
        assert got["dcpa_no_action"] < OWN_L
        assert got["dcpa_no_action"] == pytest.approx(0.0, abs=1e-6)
    # the nearest target hull starts 50 m outside the 1.5 km sensor
    radius = 0.5 * math.hypot(100.0, 16.0)
    assert min(t["range"] for t in lp["targets"]) == pytest.approx(1550.0 + radius, rel=1e-12)
    assert lp["dcpa_no_action"] < OWN_L


def test_imazu_scaling_table_lists_every_case():
    from colav.suites.imazu import scaling_table

    lines = scaling_table().splitlines()
    assert len(lines) == 2 + 22
    # case 1: head-on at 2 U T = 1600.6 m -> T = 80.0 s; case 6: 0.174 U T -> T = 918.3 s
    assert lines[2].startswith("| imazu-01 | 180/1 | TS1 | 80.0 | 1601 |")
    assert lines[7].startswith("| imazu-06 | 350/1, 315/1 | TS1 | 918.3 |")


@pytest.mark.parametrize("case_id", _params(IDS, DEFAULT_HOLD))
def test_hold_course_collides_and_the_judge_sees_the_roles(case_id):
    outcome, verdicts = _run("imazu", case_id, "hold_course")
    assert outcome["collision"]
    case = _case("imazu", case_id)
    assert [v.situation for v in verdicts] == [t.role for t in case.targets]


_STARBOARD_IDS = [c for c in IDS if _case("imazu", c).expected_manoeuvre
                  in ("starboard", "starboard-or-slow")]


@pytest.mark.parametrize("case_id", _params(_STARBOARD_IDS, DEFAULT_STARBOARD))
def test_starboard_early_behaves_as_expected(case_id):
    """Where the expected line says starboard (or starboard-or-slow): no collision, the
    first reaction is a starboard alteration, head-on ships pass port to port and the
    starboard crossers are passed astern (on the own ship's port side)."""
    outcome, verdicts = _run("imazu", case_id, "starboard_early")
    case = _case("imazu", case_id)
    assert not outcome["collision"]
    assert any(v.manoeuvred for v in verdicts)
    assert _first_turn(_run.last) > 0.0  # the own ship's first alteration is to starboard
    for v, t in zip(verdicts, case.targets):
        if t.role in (enc.HEAD_ON, enc.CROSSING_GIVE_WAY):
            assert v.passing_side == "port", (t, v.passing_side)  # rules 14, 15
        if t.role == enc.CROSSING_GIVE_WAY:
            assert v.crossed != "ahead"  # rule 15: do not cross ahead of it


@pytest.mark.parametrize("case_id", _params(IDS, DEFAULT_HEADING))
def test_verdict_does_not_depend_on_the_heading(case_id):
    def key(h):
        outcome, verdicts = _run("imazu", case_id, "starboard_early", h)
        return (outcome["collision"],
                [(v.situation, v.course_change_direction, v.passing_side, v.crossed)
                 for v in verdicts])

    k0 = key(0.0)
    assert key(90.0) == k0
    assert key(217.0) == k0


# -- colav-simulator's variant ----------------------------------------------------------------
# case -> [(bearing, range, csog course, leg course, speed, tcpa, dcpa)], reference table of
# the converted YAMLs (TCPA/DCPA along straight legs at the speed_plan speed)
COLAVSIM = {
    1: [(0.0, 13060, 180, 180.0, 10, 653, 0)],
    4: [(-65.0, 6067, 40, 51.0, 10, 704, 58)],
    7: [(62.9, 5617, 320, 309.0, 9, 680, 459), (0.0, 2060, 0, 0.0, 5, 412, 0)],
    12: [(62.9, 5617, 320, 311.8, 9, 718, 362), (-75.5, 2840, 45, 23.5, 10, 697, 135),
         (0.0, 14120, 180, 180.0, 10, 706, 0)],
    19: [(-81.9, 2475, 45, 22.3, 10, 640, 129), (79.5, 2746, 342, 335.2, 10, 640, 91),
         (23.8, 11149, 225, 228.4, 10, 611, 73)],
}
# cases with a ship at DCPA 0 (the head-on and overtaken ships)
COLAVSIM_COLLISION = {1, 3, 5, 7, 8, 12, 13, 15, 17, 20, 22}


@pytest.fixture(scope="module")
def colavsim():
    pytest.importorskip("yaml")
    return load_suite("imazu-colavsim")


def test_colavsim_reads_all_22(colavsim):
    assert [c.id for c in colavsim] == IDS
    assert [len(c.targets) for c in colavsim] == [1] * 4 + [2] * 7 + [3] * 11
    for c in colavsim:
        assert c.params["map"].startswith("not read") and not c.polygons
        assert c.params["map_data_files"] == ["Trondelag.gdb"]
        assert "af85408" in c.source and c.expected
        assert len(c.targets) == len([r for r in c.targets if r.role])
        for t in c.targets:
            assert t.placement == "track" and (t.length, t.beam) == (8.45, 2.71)
    # the own ship starts at (0, 0); cases 14, 15, 17-22 start 360 m further north there
    lengths = [c.own.path[-1][0] for c in colavsim]
    assert lengths == [15060.0 if n in (*range(1, 14), 16) else 14700.0 for n in range(1, 23)]


@pytest.mark.parametrize("n", sorted(COLAVSIM))
def test_colavsim_numbers_equal_the_reference(colavsim, n):
    case = colavsim[n - 1]
    for got, (beta, r, csog, leg, u, tcpa, dcpa) in zip(case.params["targets"], COLAVSIM[n],
                                                       strict=True):
        assert got["bearing"] == pytest.approx(beta, abs=0.05)
        assert got["range"] == pytest.approx(r, abs=0.5)
        assert got["csog_course"] == csog
        assert got["leg_course"] == pytest.approx(leg, abs=0.05)
        assert got["speed"] == pytest.approx(u)
        assert got["tcpa_no_action"] == pytest.approx(tcpa, abs=0.5)
        assert got["dcpa_no_action"] == pytest.approx(dcpa, abs=0.5)
    assert case.own.speed == 10.0 and case.own.course == 0.0


def test_colavsim_case1_track_and_collision_flags(colavsim):
    t = colavsim[0].targets[0]
    # 7058000 -> 7044000 N at 10 m/s, relative to the own start 7044940 N, 275000 E
    assert t.track == ((0.0, 13060.0, 0.0), (1400.0, -940.0, 0.0))
    flags = {int(c.id[-2:]) for c in colavsim if c.collision_course}
    assert flags == COLAVSIM_COLLISION


def test_colavsim_case_runs_in_the_env(colavsim):
    lp = _built(colavsim[0])
    assert lp["targets"] == [{"placement": "track"}]
    env = make_case_env(colavsim[0])
    env.reset(seed=0)
    ships = env.unwrapped.world.ships
    assert ships.position[0] == pytest.approx([13060.0, 0.0])
    assert ships.velocity[0] == pytest.approx([-10.0, 0.0])


@pytest.mark.parametrize("n", [pytest.param(n, marks=[] if n in (1, 3) else [pytest.mark.slow])
                               for n in range(1, 23)])
def test_colavsim_hold_course_collides_exactly_on_collision_courses(colavsim, n):
    outcome, _ = _run("imazu-colavsim", f"imazu-{n:02d}", "hold_course")
    assert outcome["collision"] == (n in COLAVSIM_COLLISION)


def _yaml_without(tmp_path, ship: int, field: str):
    import yaml

    from colav.suites import DATA_DIR

    data = yaml.safe_load((DATA_DIR / "imazu_colavsim" / "imazu01.yaml").read_text())
    del data["ship_list"][ship][field]
    p = tmp_path / "broken.yaml"
    p.write_text(yaml.safe_dump(data))
    return p


def test_colavsim_malformed_names_file_and_field(tmp_path):
    pytest.importorskip("yaml")
    from colav.suites.colavsim import read_colavsim_yaml

    p = _yaml_without(tmp_path, 1, "csog_state")
    with pytest.raises(CaseError, match=r"broken\.yaml: ship_list\[1\]\.csog_state: required"):
        read_colavsim_yaml(p)
    bad = tmp_path / "bad.yaml"
    bad.write_text((p.read_text()).replace("ship_list:", "ship_lst:"))
    with pytest.raises(CaseError, match=r"bad\.yaml: ship_list: required"):
        read_colavsim_yaml(bad)
    bad.write_text("ship_list:\n  - csog_state: [1.0, 2.0, 3.0]\n    id: 0\n")
    with pytest.raises(CaseError, match=r"bad\.yaml: ship_list\[0\]\.csog_state: expected a "
                                        r"list of 4 finite numbers"):
        read_colavsim_yaml(bad)
    bad.write_text("ship_list:\n  - csog_state: [1.0, 2.0, 3.0, 0.0]\n    id: 1\n")
    with pytest.raises(CaseError, match=r"bad\.yaml: ship_list: no ship with id 0"):
        read_colavsim_yaml(bad)


def test_colavsim_reader_needs_the_suites_extra(monkeypatch, tmp_path):
    from colav.suites.colavsim import read_colavsim_yaml

    monkeypatch.setitem(sys.modules, "yaml", None)
    with pytest.raises(ImportError, match=r'pip install -e "\.\[suites\]"'):
        read_colavsim_yaml(tmp_path / "x.yaml")


def test_piecewise_cpa_closed_form():
    from colav.suites.colavsim import piecewise_cpa

    # own: north at 10 m/s for 100 s; target: from (500, 300) west at 10 m/s for 100 s.
    # Relative motion (300 - 10 t) east, (500 - 10 t) - ... : rel = (500-10t, 300-10t) ->
    # CPA at t = 40 s, miss distance |(100, -100)| = 141.42 m
    a = np.array([[0.0, 0.0, 0.0], [100.0, 1000.0, 0.0]])
    b = np.array([[0.0, 500.0, 300.0], [100.0, 500.0, -700.0]])
    t, d = piecewise_cpa(a, b)
    assert t == pytest.approx(40.0) and d == pytest.approx(100.0 * math.sqrt(2.0))
    # a target that stops at t = 20 s at (500, 100): the own ship passes it at t = 50 s
    b2 = np.array([[0.0, 500.0, 300.0], [20.0, 500.0, 100.0]])
    t, d = piecewise_cpa(a, b2)
    assert t == pytest.approx(50.0) and d == pytest.approx(100.0)

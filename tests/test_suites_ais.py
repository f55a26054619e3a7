"""The ``ais`` suite (issue [2.4]): the shipped real AIS tracks with the own ship in a recorded
vessel's place.

Independent references: the raw reports of the shipped files (read again here and projected
with :func:`colav.data.frames.latlon_to_utm`), the Göteborg closest approach stated in the data's
PROVENANCE (about 380 m at 19:08:32 UTC) and the Göteborg replay scenario's own computation of
it, and hand-made straight tracks for the geometry helpers.
"""

from __future__ import annotations

import math
from datetime import datetime
from pathlib import Path

import numpy as np
import pytest

from colav.data.ais import AISTrack, load_ais, sample_file
from colav.data.frames import latlon_to_utm
from colav.envs.colav_env import EnvConfig
from colav.suites import ais, case_step_limit, load_suite, make_case_env
from colav.suites.scenario import CaseScenario

IDS = ["goteborg-ferry", "goteborg-tanker", "boston-head-on", "boston-crossing-give-way",
       "boston-crossing-stand-on", "boston-overtaking"]


@pytest.fixture(scope="module")
def cases():
    return {c.id: c for c in load_suite("ais")}


@pytest.fixture(scope="module")
def candidates():
    return ais.pairings()


def _utc(iso):
    return datetime.fromisoformat(iso.replace("Z", "+00:00")).timestamp()


def _raw(sample, mmsi, t_utc):
    """lat, lon of ``mmsi``'s report at ``t_utc`` in the raw file (exactly one)."""
    rep = load_ais(sample_file(sample))
    k = np.flatnonzero((rep.mmsi == mmsi) & (np.abs(rep.t - t_utc) < 0.5))
    assert len(k) == 1
    return float(rep.lat[k[0]]), float(rep.lon[k[0]])


def test_cases_load_with_data_attribution(cases):
    assert list(cases) == IDS
    for c in cases.values():
        assert c.suite == "ais" and not c.synthetic_traffic
        assert c.scenario is None and not c.polygons and not c.circles
        assert len(c.targets) == 1 and c.targets[0].placement == "track"
        if c.params["sample"] == "dma":
            assert ais.DMA_ATTRIBUTION in c.source and "endorsement" in c.source
        else:
            assert ais.MARINECADASTRE_ATTRIBUTION in c.source
        assert c.own.speed == ais.OWN_SPEED


def test_own_start_is_the_recorded_vessels_position(cases):
    for c in cases.values():
        p = c.params
        assert (c.own.x, c.own.y) == (0.0, 0.0) and c.own.path[0] == (0.0, 0.0)
        lat, lon = _raw(p["sample"], p["own_mmsi"], _utc(p["start_utc"]))
        e, n = latlon_to_utm(lat, lon, p["utm_zone"])
        assert float(e) == pytest.approx(p["origin_utm"][0], abs=1e-6)
        assert float(n) == pytest.approx(p["origin_utm"][1], abs=1e-6)
        # the own course is the recorded track's first leg
        (x0, y0), (x1, y1) = c.own.path[:2]
        leg = math.degrees(math.atan2(y1 - y0, x1 - x0))
        assert (c.own.course - leg + 180.0) % 360.0 - 180.0 == pytest.approx(0.0, abs=15.0)
        assert p["own_recorded_sog_start"] >= ais.UNDERWAY


def test_target_track_is_the_recorded_track_on_the_shifted_clock(cases):
    for c in cases.values():
        p = c.params
        t0 = _utc(p["start_utc"])
        for t_sim, x, y in c.targets[0].track[1:-1:7]:
            t_utc = t0 + t_sim + p["clock_shift_s"]
            lat, lon = _raw(p["sample"], p["target_mmsi"], round(t_utc))
            e, n = latlon_to_utm(lat, lon, p["utm_zone"])
            assert float(n) - p["origin_utm"][1] == pytest.approx(x, abs=2e-3)
            assert float(e) - p["origin_utm"][0] == pytest.approx(y, abs=2e-3)
        # the replay covers the own ship's nominal passage (path length at 10 m/s): the target
        # never waits at its first report nor stops at its last before the own ship is through
        from colav.world.path import Path as RefPath

        nominal = RefPath(np.array(c.own.path)).length / ais.OWN_SPEED
        assert c.targets[0].track[0][0] <= 0.0
        assert c.targets[0].track[-1][0] >= nominal


def test_goteborg_real_closest_approach_reproduced(cases):
    from colav.scenarios.replay import _replay_data

    real = _replay_data("ferry", "real", 8.0)[3]
    assert real["distance"] == pytest.approx(380.0, abs=2.0)  # PROVENANCE: ~380 m
    assert datetime.utcfromtimestamp(real["t_utc"]).strftime("%H:%M:%S") == "19:08:32"
    for cid in ("goteborg-ferry", "goteborg-tanker"):
        p = cases[cid].params
        assert p["real_cpa"]["distance"] == pytest.approx(real["distance"], abs=1e-6)
        # by construction the recorded geometry happens: own ship at 10 m/s on the path when
        # it reaches the recorded position of the closest approach, the target at its own
        c = cases[cid]
        sc = CaseScenario.of(c)
        w = sc.build(np.random.default_rng(0), EnvConfig())
        t_meet = _utc(p["meeting_utc_target"]) - _utc(p["start_utc"]) - p["clock_shift_s"]
        own_xy = np.array(w.path.position(ais.OWN_SPEED * t_meet))
        w.ships.set_time(t_meet)
        d = float(np.hypot(*(w.ships.position[0] - own_xy)))
        assert d == pytest.approx(real["distance"], abs=15.0)
    assert cases["goteborg-ferry"].params["no_action"]["geometric_situation"] == (
        "crossing_give_way")
    assert cases["goteborg-tanker"].targets[0].role == "crossing_stand_on"


def test_boston_holds_no_real_encounter():
    _, tracks = ais.sample_tracks("marinecadastre")
    pairs = [(a, b) for i, a in enumerate(tracks) for b in tracks[i + 1:] if a.mmsi != b.mmsi]
    hits = [ais.real_cpa(a, b, dt=5.0) for a, b in pairs]
    close = [h for h in hits if h is not None]
    assert len(close) == 1 and close[0][1] > 17_000.0  # PROVENANCE: never there together


def test_boston_cases_are_the_selection_rule(cases, candidates):
    assert len(candidates) == 30  # ordered pairs of the 7 long tracks of different vessels
    chosen = ais.select_pairings(candidates)
    assert set(chosen) == {"head_on", "crossing_give_way", "crossing_stand_on", "overtaking"}
    for cls, cand in chosen.items():
        c = cases[f"boston-{cls.replace('_', '-')}"]
        e = cand["encounter"]
        assert (e.own_mmsi, e.target_mmsi) == (c.params["own_mmsi"], c.params["target_mmsi"])
        assert c.targets[0].role == cls and c.params["meeting"] == "paired"
        assert "not a recorded encounter" in c.description


def test_hold_course_runs_every_case(cases):
    from colav.colregs.judge import judge_episode
    from colav.evaluation.rollout import record_episode
    from colav.policies import resolve

    pol, _ = resolve("hold_course")
    for c in cases.values():
        env = make_case_env(c)
        rec = record_episode(env, pol, seed=0)
        assert 10 < len(rec.t) <= case_step_limit(c) + 1
        (v,) = judge_episode(rec, warn=False)
        assert math.isfinite(v.cpa_distance)
        env.close()


def test_path_follower_reproduces_the_no_action_roles(cases):
    """A close path follower (los-path) sails the recorded track at 10 m/s: the judge then sees
    the role the suite computed for the ideal no action, and the collision-course cases come
    within a few tens of metres."""
    from colav.colregs.judge import judge_episode
    from colav.evaluation.rollout import record_episode
    from colav.policies import resolve

    pol, _ = resolve("los-path")
    for c in cases.values():
        env = make_case_env(c)
        (v,) = judge_episode(record_episode(env, pol, seed=0), warn=False)
        assert v.situation == c.targets[0].role, c.id
        if c.collision_course:
            assert v.cpa_distance < 60.0, c.id
        env.close()


@pytest.mark.parametrize("heading", [37.0, -90.0, 180.0])
def test_rotation_by_heading_keeps_distances(cases, heading):
    cfg = EnvConfig()
    for c in (cases["goteborg-ferry"], cases["boston-head-on"]):
        w0 = CaseScenario.of(c).build(np.random.default_rng(0), cfg)
        w1 = CaseScenario.of(c, heading=heading).build(np.random.default_rng(0), cfg)
        h = math.radians(heading)
        rot = np.array([[math.cos(h), -math.sin(h)], [math.sin(h), math.cos(h)]])
        assert math.degrees(w1.own.psi - w0.own.psi) % 360.0 == pytest.approx(heading % 360.0)
        for t in (0.0, 100.0, 250.0):
            w0.ships.set_time(t)
            w1.ships.set_time(t)
            p0 = w0.ships.position[0] - np.array([w0.own.x, w0.own.y])
            p1 = w1.ships.position[0] - np.array([w1.own.x, w1.own.y])
            assert np.hypot(*p1) == pytest.approx(np.hypot(*p0), rel=1e-12)
            assert p1 == pytest.approx(rot @ p0, abs=1e-6)
            s = 10.0 * t
            q0 = np.array(w0.path.position(s)) - np.array([w0.own.x, w0.own.y])
            q1 = np.array(w1.path.position(s)) - np.array([w1.own.x, w1.own.y])
            # the path is re-fitted through the rotated waypoints, and PCHIP (per axis) is not
            # rotation invariant: between waypoints the curves differ by up to ~0.2 m here
            assert q1 == pytest.approx(rot @ q0, abs=0.5)
        assert w1.path.length == pytest.approx(w0.path.length, rel=1e-3)


def _line(mmsi, p0, v, t0=0.0, n=61, dt=10.0):
    t = t0 + dt * np.arange(n)
    xy = np.asarray(p0, float) + np.outer(t - t0, v)
    sog = np.full(n, float(np.hypot(*v)))
    nan = np.full(n, np.nan)
    return AISTrack(mmsi, "", t, xy, sog, nan, nan, math.nan)


def test_track_helpers_on_hand_made_tracks():
    # a: north at 10 m/s from (0, 0); b: west at 5 m/s through (3500, 0), on another day
    a = _line(1, (0.0, 0.0), (10.0, 0.0))
    b = _line(2, (3500.0, 1000.0), (0.0, -5.0), t0=86400.0)
    ta, tb, d = ais.track_meeting(a, b, lead=3000.0, after=2000.0)
    assert (ta, tb, d) == (pytest.approx(350.0), pytest.approx(86400.0 + 200.0),
                           pytest.approx(0.0, abs=1e-9))
    assert ais.real_cpa(a, b) is None
    c = _line(3, (0.0, 300.0), (10.0, 0.0))  # abeam at 300 m the whole time
    assert ais.real_cpa(a, c)[1] == pytest.approx(300.0)
    # 60 m thinning: 30 (too close), 70 kept, 100 (too close), 200 kept, then the end point
    # 210 replaces 200 (10 m from it)
    wp = ais._waypoints(np.array([[0.0, 0.0], [30.0, 0.0], [70.0, 0.0], [100.0, 0.0],
                                  [200.0, 0.0], [210.0, 0.0]]))
    assert wp.tolist() == [[0.0, 0.0], [70.0, 0.0], [210.0, 0.0]]


def test_docs_tables_are_current(cases, candidates):
    doc = (Path(__file__).resolve().parents[1] / "docs" / "suites-random-ais.md").read_text()
    assert ais.cases_table(list(cases.values())) in doc
    assert ais.pairings_table(candidates) in doc

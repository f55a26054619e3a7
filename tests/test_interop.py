"""Exchange formats: DNV maritime-schema traffic situations (read, write, round trip) and
CommonOcean XML scenarios (read). Expected numbers are worked out by hand in the comments."""

from __future__ import annotations

import copy
import json
import math
from pathlib import Path

import numpy as np
import pytest

from colav.data.frames import WGS84_A, WGS84_F
from colav.envs.colav_env import EnvConfig
from colav.suites import Case, CaseError, OwnSpec, TargetSpec
from colav.suites.commonocean import read_commonocean_xml
from colav.suites.maritime_schema import (
    KNOT,
    SCHEMA_VERSION,
    FlatEarth,
    read_traffic_situation,
    traffic_situation_dict,
    write_traffic_situation,
)
from colav.suites.scenario import CaseScenario

SMALL_XML = Path(__file__).parent / "data" / "commonocean_small.xml"
E2 = WGS84_F * (2 - WGS84_F)


# -- projection ------------------------------------------------------------------------------

def test_flat_earth_closed_forms():
    # at the equator R_M = a (1 - e^2) and R_N = a: one arc-minute north is a (1 - e^2) pi/10800
    f = FlatEarth(0.0, 0.0)
    x, y = f.to_local(1.0 / 60.0, 0.0)
    assert x == pytest.approx(WGS84_A * (1 - E2) * math.pi / 10800, abs=1e-9)
    assert y == 0.0
    # at 60 N one degree east is R_N cos(60) pi/180, R_N = a / sqrt(1 - e^2 sin^2 60)
    f = FlatEarth(60.0, 10.0)
    x, y = f.to_local(60.0, 11.0)
    rn = WGS84_A / math.sqrt(1 - E2 * 0.75)
    assert x == 0.0
    assert y == pytest.approx(rn * 0.5 * math.pi / 180, abs=1e-9)
    # longitudes wrap across the antimeridian
    f = FlatEarth(0.0, 179.5)
    assert f.to_local(0.0, -179.5)[1] == pytest.approx(WGS84_A * math.pi / 180, abs=1e-6)


def test_flat_earth_inverse_is_exact():
    rng = np.random.default_rng(3)
    f = FlatEarth(58.763449, 10.490654)
    for x, y in rng.uniform(-20000, 20000, size=(50, 2)):
        lat, lon = f.to_latlon(x, y)
        assert np.allclose(f.to_local(lat, lon), (x, y), atol=1e-9, rtol=0)
    lat, lon = FlatEarth(0.0, 179.9).to_latlon(0.0, 30000.0)  # across the antimeridian
    assert lon == pytest.approx(179.9 + math.degrees(30000.0 / WGS84_A) - 360.0, abs=1e-12)
    with pytest.raises(ValueError, match="latitude"):
        FlatEarth(90.0, 0.0)


# -- reading ---------------------------------------------------------------------------------

def _situation():
    """Own ship at (0 N, 0 E) heading north at 10 kn; target 1: one arc-minute north, constant
    velocity 180 deg at 12 kn (no waypoints); target 2: two legs east then north."""
    f = FlatEarth(0.0, 0.0)
    a = f.to_latlon(1000.0, 0.0)
    b = f.to_latlon(1000.0, 600.0)
    c = f.to_latlon(1800.0, 600.0)
    return {
        "version": "0.2.0", "title": "hand", "description": "hand-made",
        "ownShip": {"initial": {"position": {"lat": 0.0, "lon": 0.0}, "sog": 10.0, "cog": 0.0,
                                "heading": 0.0},
                    "waypoints": [{"position": {"lat": 0.0, "lon": 0.0}},
                                  {"position": {"lat": 0.05, "lon": 0.0}, "leg": {"sog": 10}}],
                    "static": {"id": 1, "name": "os"}},
        "targetShips": [
            {"initial": {"position": {"lat": 1.0 / 60.0, "lon": 0.0}, "sog": 12.0,
                         "cog": 180.0, "heading": 180.0},
             "static": {"id": 2, "name": "ts1", "dimensions": {"a": 70, "b": 50, "c": 9,
                                                               "d": 9}}},
            {"initial": {"heading": 90.0},
             "waypoints": [{"position": {"lat": a[0], "lon": a[1]}, "leg": {"sog": 6.0}},
                           {"position": {"lat": b[0], "lon": b[1]}, "leg": {"sog": 6.0}},
                           {"position": {"lat": c[0], "lon": c[1]},
                            "leg": {"data": {"sog": {"value": 3.0}}, "sog": 99.0}}],
             "static": {"id": 3, "name": "ts2", "initDelay": 30.0,
                        "dimensions": {"length": 50, "width": 10}}},
        ],
    }


def test_read_hand_situation():
    case = read_traffic_situation(_situation())
    assert (case.own.x, case.own.y, case.own.course) == (0.0, 0.0, 0.0)
    assert case.own.speed == pytest.approx(10 * 1852 / 3600, abs=1e-12)
    assert case.own.path[1][0] == pytest.approx(WGS84_A * (1 - E2) * math.radians(0.05), abs=1e-6)
    t1, t2 = case.targets
    # target 1: constant velocity from its initial state; dimensions from a+b, c+d
    assert t1.placement == "position"
    assert t1.x == pytest.approx(WGS84_A * (1 - E2) * math.pi / 10800, abs=1e-9)
    assert (t1.y, t1.course) == (0.0, 180.0)
    assert t1.speed == pytest.approx(12 * 1852 / 3600, abs=1e-12)
    assert (t1.length, t1.beam, t1.name) == (120.0, 18.0, "ts1")
    # target 2: a timed track starting after initDelay; 600 m at 6 kn then 800 m at 3 kn
    # (leg.data.sog takes priority over leg.sog)
    assert t2.placement == "track"
    times = [p[0] for p in t2.track]
    v6, v3 = 6 * KNOT, 3 * KNOT
    assert times == pytest.approx([30.0, 30.0 + 600 / v6, 30.0 + 600 / v6 + 800 / v3], abs=1e-6)
    assert [p[1:] for p in t2.track] == [pytest.approx(q, abs=1e-6)
                                         for q in ((1000, 0), (1000, 600), (1800, 600))]
    assert (t2.length, t2.beam) == (50.0, 10.0)
    assert case.params["targets"][1]["reading"] == "timed track"


def test_read_one_leg_is_a_track_and_one_waypoint_constant_velocity():
    d = _situation()
    d["targetShips"][1]["waypoints"] = d["targetShips"][1]["waypoints"][:2]
    d["targetShips"][1]["static"].pop("initDelay")
    t = read_traffic_situation(d).targets[1]
    assert t.placement == "track"  # 600 m east at 6 kn, then it holds at the waypoint
    assert [p[0] for p in t.track] == pytest.approx([0.0, 600 / (6 * KNOT)], abs=1e-9)
    d["targetShips"][1]["waypoints"] = d["targetShips"][1]["waypoints"][:1]
    d["targetShips"][1]["initial"].update(sog=4.0)
    t = read_traffic_situation(d).targets[1]
    assert t.placement == "position"  # no leg: the initial state, course from the heading
    assert (t.x, t.y, t.course) == (pytest.approx(1000, abs=1e-6), pytest.approx(0, abs=1e-6),
                                    90.0)
    assert t.speed == pytest.approx(4 * KNOT, abs=1e-12)


@pytest.mark.parametrize("edit, message", [
    (lambda d: d.pop("ownShip"), "ownShip: missing"),
    (lambda d: d["targetShips"][0]["initial"].update(sog="fast"),
     r"targetShips\[0\]\.initial\.sog: expected a number, got 'fast'"),
    (lambda d: d["targetShips"][1]["waypoints"][1]["position"].update(lat=95.0),
     r"targetShips\[1\]\.waypoints\[1\]\.position\.lat: 95 outside \[-90, 90\]"),
    (lambda d: d["targetShips"][0]["initial"]["position"].pop("lat"),
     r"targetShips\[0\]\.initial\.position\.lat: missing"),
    (lambda d: d["ownShip"]["initial"].update(cog=400),
     r"ownShip\.initial\.cog: 400 outside \[0, 360\]"),
    (lambda d: d["targetShips"][0].pop("static"), r"targetShips\[0\]\.static: missing"),
    (lambda d: d["targetShips"][1]["static"].update(id="x"),
     r"targetShips\[1\]\.static\.id: expected a non-negative integer"),
    (lambda d: d["targetShips"][0]["initial"].pop("sog"),
     r"targetShips\[0\]\.initial\.sog: missing \(and no waypoints"),
    (lambda d: d["targetShips"][0]["static"]["dimensions"].update(a=-1),
     r"targetShips\[0\]\.static\.dimensions\.a: -1 outside \(0, inf\]"),
    (lambda d: d.update(targetShips={}), "targetShips: expected a list"),
])
def test_schema_errors_name_the_field(edit, message):
    d = copy.deepcopy(_situation())
    edit(d)
    with pytest.raises(CaseError, match=message):
        read_traffic_situation(d, where="s.json")


def test_json_syntax_error_names_line(tmp_path):
    p = tmp_path / "bad.json"
    p.write_text('{"ownShip": {\n  "initial": ,\n}}')
    with pytest.raises(CaseError, match=r"bad\.json: line 2 column"):
        read_traffic_situation(p)


def test_missing_leg_speed_names_waypoint():
    d = _situation()
    d["targetShips"][1]["waypoints"][2]["leg"] = {}
    d["targetShips"][1]["waypoints"][0].pop("leg")
    d["targetShips"][1]["waypoints"][1].pop("leg")
    with pytest.raises(CaseError, match=r"targetShips\[1\]\.waypoints\[1\]\.leg\.sog: missing"):
        read_traffic_situation(d)


# -- writing and the round trip --------------------------------------------------------------

def _geometry(case: Case, times=(0.0, 37.0, 250.0, 1300.0)):
    w = CaseScenario.of(case).build(np.random.default_rng(0), EnvConfig())
    out = {"own": (w.own.x, w.own.y, w.own.psi, w.own.u), "path": w.path.waypoints.copy(),
           "size": (w.ships.lengths.copy(), w.ships.beams.copy())}
    for t in times:
        w.ships.set_time(t)
        out[t] = (w.ships.position.copy(), w.ships.velocity.copy())
    return out


def _assert_same(a, b):
    assert np.allclose(a["own"][:2], b["own"][:2], atol=1e-6, rtol=0)
    assert a["own"][2] == pytest.approx(b["own"][2], abs=1e-12)
    assert a["own"][3] == pytest.approx(b["own"][3], abs=1e-9)
    assert a["path"].shape == b["path"].shape
    assert np.allclose(a["path"], b["path"], atol=1e-6, rtol=0)
    assert np.array_equal(a["size"][0], b["size"][0]) and np.array_equal(a["size"][1],
                                                                          b["size"][1])
    for k in a:
        if isinstance(k, float):
            assert np.allclose(a[k][0], b[k][0], atol=1e-6, rtol=0), k
            assert np.allclose(a[k][1], b[k][1], atol=1e-9, rtol=0), k


def _mixed_case() -> Case:
    return Case(
        suite="t", id="mixed", source="test", own=OwnSpec(course=30.0),
        targets=(TargetSpec(course=200.0, speed_ratio=0.8, meet_time=600.0, cpa_offset=40.0,
                            length=80.0, beam=12.0, name="meet"),
                 TargetSpec(course=95.0, speed=4.5, x=-300.0, y=900.0, name="pos"),
                 TargetSpec(track=((20.0, 2000.0, 0.0), (80.0, 2000.0, 300.0),
                                   (200.0, 1500.0, 300.0)), length=30.0, beam=6.0,
                            name="track"),
                 TargetSpec(track=((-50.0, 0.0, -800.0), (100.0, 0.0, -500.0)), name="late")))


def test_round_trip_geometry(tmp_path):
    case = _mixed_case()
    origin = (63.4, 10.3)
    p = write_traffic_situation(case, tmp_path / "mixed.json", origin=origin)
    back = read_traffic_situation(p, origin=origin)
    _assert_same(_geometry(case), _geometry(back))
    # constant-velocity ships read back as such, tracks as tracks (from initDelay; the one
    # that began before t = 0 starts at its t = 0 position, 1/3 of the way along)
    kinds = [t.placement for t in back.targets]
    assert kinds == ["position", "position", "track", "track"]
    assert back.targets[3].track[0][1:] == pytest.approx((0.0, -700.0), abs=1e-6)
    assert back.targets[2].track[0][0] == pytest.approx(20.0, abs=1e-9)
    doc = json.loads(p.read_text())
    assert doc["targetShips"][2]["static"]["initDelay"] == 20.0


def test_round_trip_default_origin_is_own_start():
    case = Case(suite="t", id="x", source="s", own=OwnSpec(course=300.0, speed=6.0),
                targets=(TargetSpec(course=10.0, speed=3.0, x=1500.0, y=-200.0),))
    back = read_traffic_situation(traffic_situation_dict(case))
    _assert_same(_geometry(case), _geometry(back))
    assert back.own.speed == pytest.approx(6.0, abs=1e-12)


def test_written_document_fields():
    doc = traffic_situation_dict(_mixed_case(), origin=(58.0, 11.0))
    assert doc["version"] == SCHEMA_VERSION
    ships = [doc["ownShip"], *doc["targetShips"]]
    assert [s["static"]["id"] for s in ships] == [1, 2, 3, 4, 5]
    for s in ships:
        assert len(s["waypoints"]) >= 1
        for w in s["waypoints"]:
            assert -90 <= w["position"]["lat"] <= 90 and -180 <= w["position"]["lon"] <= 180
        assert 0 <= s["initial"]["cog"] < 360 and s["initial"]["sog"] >= 0
    assert doc["ownShip"]["static"]["dimensions"]["length"] == 12.55
    # the own ship at 10 m/s is 10 / (1852/3600) kn
    assert doc["ownShip"]["initial"]["sog"] == pytest.approx(10 * 3600 / 1852, rel=1e-12)
    assert doc["ownShip"]["initial"]["cog"] == pytest.approx(30.0, abs=1e-9)


def test_writer_rejects_stops_and_warns_on_obstacles():
    stop = Case(suite="t", id="stop", source="s",
                targets=(TargetSpec(track=((0.0, 100.0, 0.0), (10.0, 100.0, 0.0),
                                           (20.0, 200.0, 0.0))),))
    with pytest.raises(CaseError, match="stop between t = 0 s and 10 s"):
        traffic_situation_dict(stop)
    obst = Case(suite="t", id="o", source="s", circles=((500.0, 500.0, 20.0),),
                targets=(TargetSpec(course=180.0, speed=5.0, x=3000.0, y=0.0),))
    with pytest.warns(UserWarning, match="no static obstacles"):
        traffic_situation_dict(obst)


def test_dnv_files_read_in_trafficgen_frame():
    # trafficgen places every ship at whole metres of its flat-Earth frame; read back in the
    # same frame the starts are whole metres up to the 1e-8 deg rounding of the file (< 1 mm)
    from colav.suites.dnv import situation_files

    files = situation_files()
    assert len(files) == 55
    worst = 0.0
    for f in files:
        c = read_traffic_situation(f)
        assert c.own.speed == pytest.approx(10 * KNOT, abs=1e-12)
        for t in c.targets:  # one 30-min leg each: a two-point timed track
            assert t.placement == "track" and len(t.track) == 2
            assert t.track[1][0] == pytest.approx(1800.0, rel=0.01)  # sog rounded to 0.1 kn
            x, y = t.track[0][1:]
            worst = max(worst, abs(x - round(x)), abs(y - round(y)))
    assert worst < 1e-3


# -- CommonOcean -----------------------------------------------------------------------------

def test_commonocean_small_file():
    c = read_commonocean_xml(SMALL_XML)
    assert c.id == "ZAM_colav-1_1_T-1" and c.params["time_step_size"] == 2.0
    # own ship: CommonOcean (0, 0) heading pi/2 (north) at 8 m/s -> colav course 0
    assert (c.own.x, c.own.y, c.own.speed) == (0.0, 0.0, 8.0)
    assert c.own.course == pytest.approx(0.0, abs=1e-9)
    # path: start, waypoint circle centre (100 E, 1500 N), goal rectangle centre (0 E, 3000 N)
    assert c.own.path == ((0.0, 0.0), (1500.0, 100.0), (3000.0, 0.0))
    assert c.params["goal_time_s"] == [300.0, 800.0]  # steps 150..400 x 2 s
    # motor vessel 5: 50 x 10 m, westbound, steps 0, 1, 2, 5 -> 0, 2, 4, 10 s
    t5, t6 = c.targets
    assert (t5.length, t5.beam) == (50.0, 10.0)
    assert t5.track == ((0.0, 2000.0, 1000.0), (2.0, 2000.0, 990.0), (4.0, 2000.0, 980.0),
                        (10.0, 2000.0, 950.0))
    # cargo ship 6: circle r 20 -> 40 x 40 m; step 3 -> 6 s, 30 m east
    assert (t6.length, t6.beam) == (40.0, 40.0)
    assert t6.track == ((0.0, 1500.0, -500.0), (6.0, 1500.0, -470.0))
    # buoy: circle r 5 at (500 E, 1200 N)
    assert c.circles == ((1200.0, 500.0, 5.0),)
    # land: 200 x 100 m rectangle turned by pi/2 at (-300 E, 800 N): 100 m E-W, 200 m N-S
    land = np.array(c.polygons[0])
    assert land[:, 0].min() == pytest.approx(700) and land[:, 0].max() == pytest.approx(900)
    assert land[:, 1].min() == pytest.approx(-350) and land[:, 1].max() == pytest.approx(-250)
    assert c.polygons[1] == ((2000.0, 200.0), (2000.0, 300.0), (2100.0, 250.0))
    assert c.params["static_obstacles"] == {"2": "buoy", "3": "land", "4": "shallow"}


def test_commonocean_second_problem_and_runs():
    c = read_commonocean_xml(SMALL_XML, planning_problem=8)
    # (0 E, -200 N) heading 0 rad (east) -> course 90; goal polygon centroid (0 E, 2250 N)
    assert (c.own.x, c.own.y, c.own.course, c.own.speed) == (-200.0, 0.0, 90.0, 4.0)
    assert c.own.path[-1] == pytest.approx((2250.0, 0.0))
    w = CaseScenario.of(c).build(np.random.default_rng(0), EnvConfig())
    assert len(w.ships) == 2 and len(w.circles) == 1
    w.ships.set_time(3.0)  # halfway between steps 1 and 2 of vessel 5: 985 E
    assert w.ships.position[0] == pytest.approx((2000.0, 985.0))


def test_commonocean_lanelet_goal(tmp_path):
    text = SMALL_XML.read_text()
    start = text.index("<polygon>", text.index('planningProblem id="8"'))
    end = text.index("</polygon>", start) + len("</polygon>")
    p = tmp_path / "lanelet.xml"
    p.write_text(text[:start] + '<lanelet ref="1"/>' + text[end:])
    # water 1: left bound x = -1000, right bound x = 1000, y from -500 to 5000 -> (0 E, 2250 N)
    c = read_commonocean_xml(p, planning_problem=8)
    assert c.own.path[-1] == pytest.approx((2250.0, 0.0))


@pytest.mark.parametrize("old, new, message", [
    ('timeStepSize="2.0"', "", r"commonRoad@timeStepSize: missing"),
    ('timeStepSize="2.0"', 'timeStepSize="two"', r"timeStepSize: expected a decimal"),
    ("<time><exact>2</exact></time>", "", r"dynamicObstacle\[id=5\]/trajectory/state\[1\]"
                                          r"/time: missing"),
    ("<x>990</x>", "<x>ninety</x>", r"dynamicObstacle\[id=5\]/trajectory/state\[0\]"
                                    r"/position/point/x: expected a decimal number"),
    ("<time><exact>5</exact></time>", "<time><exact>1</exact></time>",
     r"state\[2\]/time: time step 1 does not follow 2"),
    ("<radius>5</radius>", "<radius>-5</radius>",
     r"staticObstacle\[id=2\]/shape/circle\[0\]/radius: must be > 0"),
    ('<commonRoad ', '<scenario ', "not well-formed"),
    ("<velocity><exact>8.0</exact></velocity>", "",
     r"planningProblem\[id=7\]/initialState/velocity: missing"),
])
def test_commonocean_errors_name_the_element(tmp_path, old, new, message):
    text = SMALL_XML.read_text()
    assert old in text
    p = tmp_path / "bad.xml"
    p.write_text(text.replace(old, new, 1))
    with pytest.raises(CaseError, match=message):
        read_commonocean_xml(p)


def test_commonocean_unknown_problem_and_occupancy(tmp_path):
    with pytest.raises(CaseError, match=r"planningProblem\[id=9\]: no such planning problem; "
                                        r"ids: 7, 8"):
        read_commonocean_xml(SMALL_XML, planning_problem=9)
    text = SMALL_XML.read_text()
    p = tmp_path / "occ.xml"
    a = text.index("<trajectory>", text.index('dynamicObstacle id="6"'))
    b = text.index("</trajectory>", a) + len("</trajectory>")
    p.write_text(text[:a] + "<occupancySet/>" + text[b:])
    with pytest.raises(CaseError, match=r"dynamicObstacle\[id=6\]/occupancySet: not read"):
        read_commonocean_xml(p)


def test_scenario_case_written_from_its_reset_world():
    from colav.suites import find_case, make_case_env

    case = find_case("thesis", "head_on")
    env = make_case_env(case)
    env.reset(seed=3)
    w = env.world
    back = read_traffic_situation(traffic_situation_dict(case, seed=3))
    assert (back.own.x, back.own.y) == (0.0, 0.0) and (w.own.x, w.own.y) == (0.0, 0.0)
    assert back.own.speed == pytest.approx(math.hypot(w.own.u, w.own.v), abs=1e-9)
    t = back.targets[0]
    assert (t.x, t.y) == (pytest.approx(w.ships.p0[0][0], abs=1e-6),
                          pytest.approx(w.ships.p0[0][1], abs=1e-6))
    assert t.speed == pytest.approx(w.ships.speed0[0], abs=1e-9)
    assert math.radians(t.course) == pytest.approx(w.ships.course0[0] % (2 * math.pi),
                                                   abs=1e-9)
    env.close()

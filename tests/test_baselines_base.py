"""The baselines' shared pieces: the command, the controller's step response on the real
CyberShip II dynamics and the own-ship planner policy."""

from __future__ import annotations

import math

import numpy as np
import pytest

from colav.baselines import Command, CourseSpeedController, PlannerPolicy, ShipState
from colav.dynamics.cybership2 import VesselConfig, VesselModel
from colav.geometry import wrap_angle


def test_command_resolves_relative_and_absolute():
    c = Command(math.radians(30), 0.5)
    course, speed = c.resolve(math.radians(350), 8.0)
    assert math.degrees(course) == pytest.approx(20.0)
    assert speed == 4.0
    a = Command(math.radians(-90), 3.0, relative=False)
    assert a.resolve(1.0, 8.0) == (pytest.approx(-math.pi / 2), 3.0)
    s = ShipState(0.0, 0.0, math.pi / 2, 2.0)
    assert np.allclose(s.velocity, [0.0, 2.0])


def _simulate(ctrl, model, state, course_ref, speed_ref, seconds):
    out = []
    for _ in range(int(seconds)):
        a = ctrl.action(state[2], state[3], state[5], course_ref, speed_ref)
        state = tuple(float(v) for v in model.step_arrays(state, float(a[0]), float(a[1]), 1.0))
        out.append(state)
    return np.array(out)


def test_controller_heading_step_response():
    """A 40 deg course step to starboard from 10 m/s: settles within 1 deg in 40 s with under
    5 deg overshoot, on the real dynamics; the mirrored step gives the mirrored response."""
    model = VesselModel(VesselConfig())
    ctrl = CourseSpeedController()
    st = (0.0, 0.0, 0.0, model.top_speed, 0.0, 0.0)
    tr = _simulate(ctrl, model, st, math.radians(40), model.top_speed, 120)
    h = np.degrees(tr[:, 2])
    assert h.max() < 45.0
    k = np.flatnonzero(np.abs(h - 40.0) > 1.0)
    assert k.size == 0 or k[-1] < 40
    mirror = _simulate(ctrl, model, st, math.radians(-40), model.top_speed, 120)
    assert np.allclose(mirror[:, 2], -tr[:, 2], atol=1e-9)
    assert np.allclose(mirror[:, 1], -tr[:, 1], atol=1e-6)


def test_controller_speed_step_response():
    """10 -> 5 m/s: within 0.05 m/s after 60 s and no undershoot below 4.5 m/s; back to full
    speed with full thrust."""
    model = VesselModel(VesselConfig())
    ctrl = CourseSpeedController()
    st = (0.0, 0.0, 0.0, model.top_speed, 0.0, 0.0)
    tr = _simulate(ctrl, model, st, 0.0, 5.0, 120)
    assert tr[:, 3].min() > 4.5
    assert abs(tr[60:, 3] - 5.0).max() < 0.05
    a = ctrl.action(0.0, 5.0, 0.0, 0.0, model.top_speed)
    assert a[0] == 1.0


class _Fixed:
    name = "fixed"

    def __init__(self, cmd):
        self.cmd, self.calls = cmd, []

    def reset(self):
        self.calls = []

    def plan(self, t, own, traffic, chi, u):
        self.calls.append((t, len(traffic), chi, u))
        return self.cmd


def test_planner_policy_replans_every_interval_and_applies_the_offset_to_the_live_los():
    """A planner that always asks for +30 deg relative: the offset is added to the live LOS
    course (look-ahead 150 m), so the own ship settles on a parallel track offset to starboard
    by 150 tan(30 deg) = 86.6 m (where atan(e / 150) = 30 deg), heading along the path again;
    plan() is called every 5 s with the traffic picture."""
    from colav.suites import case_from_dict, make_case_env

    case = case_from_dict({"suite": "t", "id": "one", "source": "test",
                           "own": {"path": [[0.0, 0.0], [6000.0, 0.0]]},
                           "targets": [{"x": 20000.0, "y": 20000.0, "course": 0.0,
                                        "speed": 1.0}]})
    env = make_case_env(case)
    obs, _ = env.reset(seed=0)
    planner = _Fixed(Command(math.radians(30), 1.0))
    pol = PlannerPolicy(planner, replan_interval=5.0)
    pol.reset(env)
    for _ in range(241):
        obs, _, term, trunc, info = env.step(pol.act(obs))
        assert not (term or trunc)
    times = [c[0] for c in planner.calls]
    assert times == pytest.approx([5.0 * k for k in range(49)])
    assert all(c[1] == 1 for c in planner.calls)
    assert info["cross_track_error"] == pytest.approx(150.0 * math.tan(math.radians(30)), abs=2.0)
    assert abs(math.degrees(wrap_angle(env.unwrapped.world.own.psi))) < 1.0


def test_planner_land_holds_the_static_circles():
    """A planner's land picture holds the world's static circles as circumscribed polygons
    (every point of the circle inside or on them, nothing farther than r / cos(pi/16)), next to
    its land polygons; no obstacles give None; built once per world."""
    import shapely

    from colav.baselines.base import CIRCLE_SIDES, own_picture, planner_land
    from colav.envs.colav_env import ColavEnv
    from colav.world.obstacles import StaticCircles, StaticPolygons

    env = ColavEnv(scenario="moving_obstacles")
    env.reset(seed=0)
    w = env.unwrapped.world
    assert len(w.circles) > 0
    land = planner_land(w)
    assert land is planner_land(w) and own_picture(w)[1].land is land
    assert len(land) == len(w.circles) + len(w.polygons)
    union = shapely.union_all(land.geometries)
    ang = np.linspace(0.0, 2.0 * math.pi, 50)
    own = land.geometries[len(w.polygons):]
    for c, r, g in zip(w.circles.centers, w.circles.radii, own):
        rim = shapely.points(c[0] + r * np.cos(ang), c[1] + r * np.sin(ang))
        assert np.all(shapely.distance(union, rim) < 1e-9)          # inside or on
        vertex = r / math.cos(math.pi / CIRCLE_SIDES)               # farthest point: a vertex
        assert g.contains(shapely.Point(c + 0.999 * vertex * np.array([1.0, 0.0])))
        assert not g.contains(shapely.Point(c + 1.001 * vertex * np.array([1.0, 0.0])))
    w.circles, w.polygons = StaticCircles.empty(), StaticPolygons()
    assert planner_land(w) is None

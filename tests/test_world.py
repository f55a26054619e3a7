"""Obstacles, traffic and geometric collision (independent of the sensors)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely

from colav.dynamics.cybership2 import VesselState
from colav.envs.colav_env import ColavEnv
from colav.sim.batch import _circle_hull_overlap
from colav.world.obstacles import StaticCircles, StaticPolygons, TargetShips
from colav.world.path import Path
from colav.world.world import World


def make_world(**kw):
    path = Path([(0.0, 0.0), (5000.0, 0.0)])
    own = kw.pop("own", VesselState(0.0, 0.0, 0.0, 0.0, 0.0, 0.0))
    return World(path=path, own=own, hull_length=12.55, hull_beam=2.9, **kw)


def test_constant_velocity_ship_is_closed_form():
    ships = TargetShips([(100.0, 200.0)], [math.pi / 2], [6.0], [100.0], [16.0])
    ships.set_time(10.0)
    assert np.allclose(ships.position[0], (100.0, 260.0))  # east-bound 6 m/s
    assert np.allclose(ships.velocity[0], (0.0, 6.0), atol=1e-12)
    v = ships.vertices[0]
    # The bow vertex (index 3) is 50 m ahead (east) of the centre.
    assert np.allclose(v[3], (100.0, 310.0))


def test_waypoint_track_interpolates_without_teleporting():
    times = np.array([0.0, 100.0, 200.0])
    xy = np.array([[0.0, 0.0], [1000.0, 0.0], [1000.0, 500.0]])
    ships = TargetShips([(0, 0)], [0.0], [0.0], [50.0], [8.0], tracks=[(times, xy)])
    prev = None
    for t in np.arange(0.0, 260.0, 1.0):
        ships.set_time(float(t))
        p = ships.position[0].copy()
        if prev is not None:
            assert np.hypot(*(p - prev)) <= 10.0 + 1e-9  # at most the fastest leg speed
        prev = p
    ships.set_time(50.0)
    assert np.allclose(ships.position[0], (500.0, 0.0))
    assert np.allclose(ships.velocity[0], (10.0, 0.0))
    ships.set_time(150.0)
    assert np.allclose(ships.position[0], (1000.0, 250.0))
    assert math.isclose(ships.heading[0], math.pi / 2)
    ships.set_time(300.0)  # after the track: holds the last point, zero velocity
    assert np.allclose(ships.position[0], (1000.0, 500.0))
    assert np.allclose(ships.velocity[0], 0.0)


def test_bad_track_and_bad_polygon_raise():
    with pytest.raises(ValueError):
        TargetShips([(0, 0)], [0.0], [1.0], [50.0], [8.0],
                    tracks=[(np.array([0.0, 0.0]), np.zeros((2, 2)))])
    bowtie = [(0, 0), (10, 10), (10, 0), (0, 10)]
    with pytest.raises(ValueError, match="polygon 0 is invalid"):
        StaticPolygons([bowtie])
    with pytest.raises(ValueError):
        StaticCircles(np.array([[0.0, 0.0]]), np.array([-1.0]))


def test_circle_polygon_overlap_cases():
    # the core's test takes 5-vertex hulls: a square with a vertex mid-edge
    square = np.array([[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [5.0, 10.0], [0.0, 10.0]])
    centers = np.array([[5.0, 5.0], [15.0, 5.0], [14.9, 5.0], [20.0, 20.0], [13.0, 13.9],
                        [13.0, 14.1]])
    radii = np.array([1.0, 5.0, 4.8, 1.0, 5.0, 5.0])
    got = _circle_hull_overlap(centers, radii, np.repeat(square[None], len(centers), axis=0))
    expected = [shapely.Point(c).buffer(r, 256).intersects(shapely.Polygon(square))
                for c, r in zip(centers, radii)]
    assert got.tolist() == expected == [True, True, False, False, True, False]


def test_hull_collision_with_circle_is_exact():
    # Own ship heading north at the origin; the bow tip is at x = +6.275 m.
    w = make_world(circles=StaticCircles(np.array([[16.0, 0.0]]), np.array([9.7])))
    assert not w.collision()        # gap 16 - 9.7 - 6.275 = 0.025 m
    w.circles = StaticCircles(np.array([[16.0, 0.0]]), np.array([9.8]))
    assert w.collision()
    # Abeam, the hull is only 1.45 m wide: a circle 2 m off the side does not touch.
    w.circles = StaticCircles(np.array([[0.0, 12.0]]), np.array([10.0]))
    assert not w.collision()
    w.circles = StaticCircles(np.array([[0.0, 11.0]]), np.array([10.0]))
    assert w.collision()


def test_hull_collision_with_ship_and_land():
    ships = TargetShips([(0.0, 30.0)], [0.0], [0.0], [100.0], [16.0])  # beam edge at y = 22
    w = make_world(ships=ships)
    assert not w.collision()
    w.own = VesselState(0.0, 21.0, 0.0, 0.0, 0.0, 0.0)  # own hull reaches y = 22.45
    assert w.collision()
    land = StaticPolygons([[(100.0, -50.0), (200.0, -50.0), (200.0, 50.0), (100.0, 50.0)]])
    w = make_world(polygons=land, own=VesselState(93.0, 0.0, 0.0, 0.0, 0.0, 0.0))
    assert not w.collision()   # bow at 99.275
    w.own = VesselState(94.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    assert w.collision()
    assert land.contains_points(np.array([[150.0, 0.0], [0.0, 0.0]])).tolist() == [True, False]


def test_collision_does_not_depend_on_sensors():
    """With a 0.5 m sensor range (nothing ever detected) the collision is still found."""
    env = ColavEnv(sensor={"range": 0.5})
    env.reset(seed=0)
    w = env.world
    w.ships = TargetShips.empty()
    ahead = (w.own.x + 100.0 * math.cos(w.own.psi), w.own.y + 100.0 * math.sin(w.own.psi))
    w.circles = StaticCircles(np.array([ahead]), np.array([40.0]))
    for _ in range(100):
        obs, r, term, trunc, info = env.step(np.array([1.0, 0.0], np.float32))
        assert np.all(env.scan.distance == 0.5)
        if term:
            break
    assert info["collision"]


def test_min_obstacle_distance():
    ships = TargetShips([(0.0, 100.0)], [0.0], [0.0], [60.0], [10.0])
    w = make_world(ships=ships, circles=StaticCircles(np.array([[300.0, 0.0]]), np.array([50.0])))
    assert math.isclose(w.min_obstacle_distance(), 95.0)


def test_static_polygons_are_sensed_through_the_index():
    from colav.sensing.rangefinder import cast_rays

    land = StaticPolygons([[(500.0, -1000.0), (600.0, -1000.0), (600.0, 1000.0),
                            (500.0, 1000.0)]])
    idx = land.edges_near(0.0, 0.0, 1500.0)
    scan = cast_rays(0.0, 0.0, 0.0, 180, 1500.0, seg_a=land.a[idx], seg_b=land.b[idx],
                     seg_velocity=np.zeros((len(idx), 2)), seg_target=np.full(len(idx), -1))
    bow = scan.distance[89:91]           # rays at -1 and +1 degrees
    assert np.allclose(bow, 500.0 / math.cos(math.radians(1.0)))
    assert scan.static[89] and not scan.moving[89]
    far = land.edges_near(0.0, 5000.0, 1500.0)
    assert far.size == 0

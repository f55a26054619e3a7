"""``ts_behaviour`` in every scenario family (issue [2.5]): the CLI, the training sea, the
curriculum, the encounters, the coastal areas (whose planned ships see the land), the AIS
replay (refused), and the SB-MPC target's speed model against the target's real response."""

from __future__ import annotations

import math

import numpy as np
import pytest

from colav.baselines.base import KEEP
from colav.baselines.traffic import PlannedTargetShips, SBMPCTargetPlanner
from colav.config import ConfigError
from colav.envs.colav_env import ColavEnv


class Keep:
    """Always follows the guidance."""

    name = "keep"

    def plan(self, t, own, traffic, chi, u):
        return KEEP


def _built(scenario, seed=0, **kw):
    env = ColavEnv(scenario=scenario, **kw)
    env.reset(seed=seed)
    return env


# -- colav colreg-test --------------------------------------------------------------------------
def test_colreg_test_cli_runs_planned_targets(capsys):
    from colav.cli import main

    # crossing from port: a hold-course own ship stands on; a rules target gives way, so the
    # own ship is compliant (a constant-velocity target: 0 %, docs/baselines.md §5.3)
    argv = ["colreg-test", "--scenarios", "crossing_port", "--episodes", "1", "--no-figures"]
    assert main([*argv, "--ts-behaviour", "rules"]) == 0
    row = [ln for ln in capsys.readouterr().out.splitlines()
           if ln.startswith("| crossing_port")][0]
    assert row.split("|")[5].strip() == "100 %"


@pytest.mark.parametrize("value, words", [
    ("bogus", ["unknown target-ship behaviours ['bogus']", "none, colreg, rules, sbmpc, vo"]),
    ("rules,vo", ["2 behaviours given", "one target ship"]),
])
def test_colreg_test_cli_rejects_bad_behaviours(capsys, value, words):
    from colav.cli import main

    with pytest.raises(SystemExit):
        main(["colreg-test", "--ts-behaviour", value])
    err = capsys.readouterr().err
    assert all(w in err for w in words)


def test_colreg_test_cli_accepts_every_name_and_a_list_of_one():
    from colav.commands.colreg_test import ts_behaviour_list

    for name in ("none", "colreg", "rules", "sbmpc", "vo", "pkg.mod:Cls"):
        assert ts_behaviour_list(name) == name
    assert ts_behaviour_list(" vo ") == "vo"


# -- the training sea and the curriculum --------------------------------------------------------
def test_training_sea_fixed_behaviours_keep_the_layout():
    plain = _built("moving_obstacles", seed=4, traffic={"n_moving": 3}).world.ships
    env = _built("moving_obstacles", seed=4,
                 traffic={"n_moving": 3, "ts_behaviour": ["rules", "none", "vo"]})
    ships = env.world.ships
    assert isinstance(ships, PlannedTargetShips)
    assert ships.behaviours == ["rules", "none", "vo"]
    assert np.array_equal(ships.p0, plain.p0) and np.array_equal(ships.course0, plain.course0)
    assert env.scenario.last_params["ts_behaviour"] == ["rules", "none", "vo"]


def test_training_sea_behaviour_errors():
    with pytest.raises(ConfigError, match="lists 2 behaviours for 3 target ships"):
        ColavEnv(scenario="moving_obstacles",
                 traffic={"n_moving": 3, "ts_behaviour": ["rules", "vo"]})
    with pytest.raises(ConfigError, match="either reactive_share"):
        ColavEnv(scenario="moving_obstacles",
                 traffic={"reactive_share": 0.5, "ts_behaviour": "rules"})


@pytest.mark.parametrize("component, n", [("head_on", 1), ("moving_obstacles", 2)])
def test_curriculum_fixed_behaviour_in_every_component(component, n):
    env = _built("curriculum", seed=1, scenario_options={"weights": {component: 1.0},
                                                         "ts_behaviour": "vo"},
                 traffic={"n_moving": 2})
    ships = env.world.ships
    assert isinstance(ships, PlannedTargetShips) and ships.behaviours == ["vo"] * n


def test_curriculum_behaviour_errors():
    with pytest.raises(ConfigError, match="ts_behaviour must be str"):  # one name only
        ColavEnv(scenario="curriculum", scenario_options={"ts_behaviour": ["rules"]})
    with pytest.raises(ConfigError, match="either reactive_share"):
        ColavEnv(scenario="curriculum",
                 scenario_options={"ts_behaviour": "rules", "reactive_share": 0.5})


def test_encounter_takes_a_list_of_one():
    env = _built("head_on", scenario_options={"ts_behaviour": ["sbmpc"]})
    assert env.scenario.ts_behaviour == "sbmpc"
    assert env.world.ships.behaviours == ["sbmpc"]
    with pytest.raises(ConfigError, match="an encounter has one target ship"):
        ColavEnv(scenario="head_on", scenario_options={"ts_behaviour": ["rules", "vo"]})


# -- the coastal areas and the AIS replay -------------------------------------------------------
def test_coastal_planned_ships_see_the_land():
    from colav.baselines.sbmpc import SBMPCPlanner

    plain = _built("froan", seed=2).world.ships
    env = _built("froan", seed=2, scenario_options={"ts_behaviour": "sbmpc"})
    w, ships = env.world, env.world.ships
    assert isinstance(ships, PlannedTargetShips) and len(ships) == len(plain) > 0
    assert np.array_equal(ships.p0, plain.p0)  # the same traffic, now steered
    ground = []
    for k in range(len(ships)):
        me, traffic = ships.picture(k)
        assert traffic.land is w.polygons and len(w.polygons) > 0
        ev = SBMPCPlanner(ships.planners[k].config).evaluate(me, traffic, me.course, me.speed)
        ground.append(0.0 if ev is None else float(ev.terms.grounding.max()))
    assert max(ground) > 0.0  # the leads between the islands: some behaviour runs aground


def test_coastal_behaviour_errors():
    from colav.scenarios.coastal import OrlandAgdenesScenario, TrondheimScenario

    sc = TrondheimScenario(None, ts_behaviour="rules")
    n = sc.max_ships
    assert n == sc.n_range[1] and sc.ts_behaviours == ["rules"] * n
    assert OrlandAgdenesScenario(None).max_ships == OrlandAgdenesScenario(None).n_range[1] + 2
    with pytest.raises(ConfigError, match=f"up to {n} target ships"):
        TrondheimScenario(None, ts_behaviour=["rules"] * (n - 1))
    with pytest.raises(ConfigError, match="needs target ships"):
        TrondheimScenario(None, ts_behaviour="vo", traffic=False)
    with pytest.raises(ConfigError, match=r"ts_behaviour\[1\] \(target ship 1\)"):
        TrondheimScenario(None, ts_behaviour=["rules", "bogus"])
    sc = TrondheimScenario(None, ts_behaviour=["vo"] + ["none"] * (n - 1))
    assert sc.ts_behaviours[0] == "vo"


def test_replay_refuses_planners():
    with pytest.raises(ConfigError, match="recorded AIS track"):
        ColavEnv(scenario="goteborg_replay", scenario_options={"ts_behaviour": "rules"})


# -- the SB-MPC target's speed model ------------------------------------------------------------
@pytest.mark.parametrize("u1, u2", [(6.0, 5.5), (5.5, 6.0)])
def test_sbmpc_target_predicts_the_targets_speed_response(u1, u2):
    """A tracked ship changes speed at its second leg (a step of 0.5 m/s, under the IMO limit
    a_max T_U = 0.72 m/s, so the first-order law is not clipped): the SB-MPC prediction made
    from its state and new guidance speed equals the ship's real speeds, sample by sample."""
    from colav.baselines.sbmpc import Route, predict_own

    t1 = 600.0 / u1
    track = (np.array([0.0, t1, t1 + 600.0]), np.array([[0.0, 0.0], [600.0, 0.0],
                                                        [600.0 + 600.0 * u2, 0.0]]))
    ships = PlannedTargetShips([[0.0, 0.0]], [0.0], [0.0], [100.0], [16.0], tracks=[track],
                               behaviours=[Keep()])
    t0 = math.ceil(t1) + 1.0
    ships.set_time(t0)
    assert ships._ug[0] == pytest.approx(u2) and ships._leg[0] == 1
    c = SBMPCTargetPlanner(ships.infos[0]).config
    assert c.speed_gain == 0.0 and c.top_speed == max(u1, u2)
    x0, y0, u0 = float(ships._x[0]), float(ships._y[0]), float(ships._u[0])
    assert abs(u0 - u2) > 0.4  # still in the transient
    route = Route.straight(600.0, 0.0, 0.0, behind=1.0)
    pred = predict_own(route, x0, y0, 0.0, 0.0, u0, route.project(x0, y0), np.zeros(1),
                       np.array([u2]), c)[3][0]
    real = []
    for k in range(1, 9):  # the ship at the prediction's samples 5, 10, ..., 40 s
        ships.set_time(t0 + 5.0 * k)
        real.append(float(ships._u[0]))
    assert np.allclose(pred[1:16:2], real, rtol=0, atol=1e-9)
    # the closed form u2 + (u0 - u2) exp(-t / T_U)
    assert real[-1] == pytest.approx(u2 + (u0 - u2) * math.exp(-40.0 / 60.0), abs=1e-9)
    # the previous model (the own ship's controller gain 0.5, top speed = the first leg's)
    # would not: its error is > 1 cm/s
    import dataclasses

    old = dataclasses.replace(c, speed_gain=0.5, top_speed=u1)
    pold = predict_own(route, x0, y0, 0.0, 0.0, u0, route.project(x0, y0), np.zeros(1),
                       np.array([u2]), old)[3][0]
    assert np.max(np.abs(pold[1:16:2] - real)) > 0.01


def test_sbmpc_target_route_follows_the_legs_ahead():
    """The SB-MPC target predicts along its track's next legs (not held at the leg's end),
    up to a turn back (a shuttle's quay)."""
    t = np.array([0.0, 100.0, 200.0, 300.0])
    xy = np.array([[0.0, 0.0], [600.0, 0.0], [600.0 + 300.0, 300.0 * math.sqrt(3)],
                   [0.0, 0.0]])
    ships = PlannedTargetShips([[0.0, 0.0]], [0.0], [0.0], [100.0], [16.0], tracks=[(t, xy)],
                               behaviours=[Keep()])
    ships.set_time(1.0)
    pts = ships.infos[0].leg.ahead(2000.0)
    # legs 1 (600 m) and 2 (600 m, 60 deg to starboard); leg 3 turns back by 120+ deg: stop
    assert np.allclose(pts, xy[:3]), pts
    assert np.allclose(ships.infos[0].leg.ahead(900.0), [[0, 0], [600, 0], [750, 150 * 3 ** .5]])

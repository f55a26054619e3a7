"""``colav train --engine rllib`` is routed to :func:`colav.training.rllib.main` with the RLlib
options parsed, and ``--engine sb3`` (the default) never reaches it; importing
``colav.training`` costs no torch/SB3 import (its names load lazily)."""

import subprocess
import sys

import pytest

from colav.cli import build_parser, main


def test_engine_rllib_routes_to_rllib_main(monkeypatch):
    import colav.training.rllib as rl

    seen = {}

    def fake_main(args):
        seen["args"] = args
        return 7

    monkeypatch.setattr(rl, "main", fake_main)
    rc = main(["train", "--engine", "rllib", "--workers", "3", "--address", "auto",
               "--ships", "2", "--steps", "4000", "--out", "unused"])
    assert rc == 7
    a = seen["args"]
    assert (a.engine, a.workers, a.address, a.ships, a.steps) == ("rllib", 3, "auto", 2, 4000)
    assert rl.env_config_from_args(a) == {"scenario": "sea", "reward": "qualitative",
                                          "n_ships": 2}


def test_engine_default_is_sb3(monkeypatch):
    import colav.training.rllib as rl

    monkeypatch.setattr(rl, "main", lambda args: pytest.fail("rllib main called"))
    args = build_parser().parse_args(["train", "--out", "x"])
    assert args.engine == "sb3"
    with pytest.raises(SystemExit):
        build_parser().parse_args(["train", "--engine", "jax"])


def test_import_colav_training_is_light():
    code = ("import sys, colav.training, colav.training.rllib; "
            "print(any(m in sys.modules for m in ('torch', 'stable_baselines3', 'ray')))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.strip()
    assert out == "False"


def test_shipped_multi_agent_command_rebuilds_the_multi_config():
    """The command that ship.py records for a multi-agent run parses back to the run's
    ``multi`` section (scenario, seats, roles, scenes, ended, options)."""
    import shlex

    from colav.commands.train import _multi_config
    from colav.training.ship import multi_agent_options

    multi = {"scenario": "sea", "n_ships": 3, "roles": ["learner", "learner", "sbmpc"],
             "scenes": 8, "ended": "scene", "suite": None, "case": None, "heading": 0.0,
             "area": None, "scenario_options": {"start_distance": [3000, 4000]}}
    argv = ["train", "--out", "x"] + shlex.split(multi_agent_options(multi))
    args = build_parser().parse_args(argv)
    assert args.multi_agent
    got = _multi_config(args)
    assert (got.scenario, got.n_ships, tuple(got.roles), got.scenes, got.ended) == (
        "sea", 3, ("learner", "learner", "sbmpc"), 8, "scene")
    assert got.scenario_options == {"start_distance": [3000, 4000]}


@pytest.mark.parametrize("name", ["thesis", "thesis-batched"])
def test_the_v2_mix_trains_with_the_thesis_settings(name):
    """colav/Mixed-v0 (issue [2.7]) has the thesis PPO settings of its hyperparameter set."""
    pytest.importorskip("stable_baselines3")
    from colav.training import load_hyperparams

    assert load_hyperparams(name, "colav/Mixed-v0") == load_hyperparams(
        name, "colav/MovingObstacles-v0")

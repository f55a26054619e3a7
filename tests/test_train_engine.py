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

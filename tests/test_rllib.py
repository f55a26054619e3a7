"""colav.training.rllib: the run config, the policy mapping, the missing-extra error (fast, no
ray) and a short RLlib PPO run on a local Ray with 2 env runners (slow, needs the distributed
extra: ``/work/rayvenv/bin/python -m pytest -m slow tests/test_rllib.py``)."""

from __future__ import annotations

import argparse
import ast
import json
import sys

import numpy as np
import pytest

from colav.config import ConfigError
from colav.training import rllib

SMALL_SEA = {"n_ships": 3, "scenario_options": {"start_distance": [500, 700],
                                                "min_start_distance": 300,
                                                "after_meeting": 300},
             "config": {"max_episode_steps": 200}}
"""Three ships 500-700 m from the crossing point, 200 steps an episode."""


# -- fast: no ray ---------------------------------------------------------------------------------
def test_policy_table_named_mappings():
    agents = ["ship_0", "ship_1", "ship_2"]
    assert rllib.policy_table(agents) == dict.fromkeys(agents, "shared")
    assert rllib.policy_table(agents, "shared") == dict.fromkeys(agents, "shared")
    assert rllib.policy_table(agents, "per_seat") == {a: a for a in agents}
    assert rllib.policy_table(agents, "own_targets") == {"ship_0": "own", "ship_1": "targets",
                                                         "ship_2": "targets"}


def test_policy_table_dict_fills_the_rest_with_shared_and_names_bad_keys():
    t = rllib.policy_table(["ship_0", "ship_2"], {"ship_2": "b"})
    assert t == {"ship_0": "shared", "ship_2": "b"}
    with pytest.raises(ConfigError, match="'ship_1' is not a learner seat"):
        rllib.policy_table(["ship_0", "ship_2"], {"ship_1": "b"})
    with pytest.raises(ConfigError, match=r"mapping\['ship_0'\]"):
        rllib.policy_table(["ship_0"], {"ship_0": ""})
    with pytest.raises(ConfigError, match="per_seat"):
        rllib.policy_table(["ship_0"], "every")


def test_parse_mapping():
    assert rllib.parse_mapping(None) is None
    assert rllib.parse_mapping("per_seat") == "per_seat"
    assert rllib.parse_mapping("ship_0=own, ship_1=t") == {"ship_0": "own", "ship_1": "t"}
    with pytest.raises(ConfigError, match="--mapping"):
        rllib.parse_mapping("ship_0")


def test_policy_mapping_fn_maps_agent_ids():
    fn = rllib.PolicyMapping({"ship_0": "own", "ship_1": "targets"})
    assert fn("ship_1", None) == "targets"
    assert fn("ship_0", episode=None, worker=None) == "own"


def test_run_config_agents_are_the_learner_seats_only():
    rc = rllib.run_config({"n_ships": 3, "roles": ["learner", "hold_course", "learner"]},
                          mapping="per_seat", seed=3, num_workers=2, ppo={"lr": 1e-4})
    assert rc["policies"] == {"ship_0": "ship_0", "ship_2": "ship_2"}
    assert rc["ppo"]["lr"] == 1e-4 and rc["ppo"]["gamma"] == 0.999  # thesis default kept
    assert rc["hidden"] == [64, 64] and rc["seed"] == 3 and rc["num_workers"] == 2
    json.dumps(rc)  # JSON-able: it is written as rllib_config.json
    # a tuple in the env config comes back as the list JSON would read
    rc2 = rllib.run_config({"n_ships": 2, "scenario_options": {"start_distance": (500, 600)}})
    assert rc2["env_config"]["scenario_options"]["start_distance"] == [500, 600]
    assert list(rc2["policies"]) == ["ship_0", "ship_1"]


@pytest.mark.parametrize("kwargs, match", [
    ({"ppo": {"learning_rate": 1.0}}, "ppo option 'learning_rate' unknown"),
    ({"num_workers": -1}, "num_workers"),
    ({"envs_per_worker": 0}, "envs_per_worker"),
    ({"hidden": [64, 0]}, "hidden layers"),
])
def test_run_config_bad_options_are_named(kwargs, match):
    with pytest.raises(ConfigError, match=match):
        rllib.run_config({"n_ships": 2}, **kwargs)


def test_run_config_bad_env_config_is_named():
    with pytest.raises(ConfigError, match="roles"):
        rllib.run_config({"n_ships": 2, "roles": ["learner"]})


def test_env_config_from_train_style_options():
    p = argparse.ArgumentParser()
    rllib.add_arguments(p, common=True)
    a = p.parse_args(["--multi-scenario", "case", "--suite", "imazu", "--case", "imazu-05",
                      "--heading", "30", "--roles", "learner,learner,qualitative",
                      "--reward", "risk", "--mapping", "per_seat", "--workers", "4"])
    assert rllib.env_config_from_args(a) == {
        "scenario": "case", "reward": "risk", "roles": ["learner", "learner", "qualitative"],
        "suite": "imazu", "case": "imazu-05", "heading": 30.0}
    assert a.workers == 4 and a.mapping == "per_seat" and a.address is None
    b = p.parse_args(["--ships", "3", "--multi-options", '{"offset_std": 0}'])
    assert rllib.env_config_from_args(b) == {"scenario": "sea", "reward": "qualitative",
                                             "n_ships": 3,
                                             "scenario_options": {"offset_std": 0}}
    c = p.parse_args(["--multi-options", "[1, 2]"])
    with pytest.raises(ConfigError, match="--multi-options"):
        rllib.env_config_from_args(c)


def test_only_the_rllib_options_without_common():
    p = argparse.ArgumentParser()
    p.add_argument("--out")  # colav train's own options stay its own
    rllib.add_arguments(p)
    a = p.parse_args(["--address", "ray://head:10001", "--out", "x"])
    assert a.address == "ray://head:10001" and a.out == "x" and not hasattr(a, "ships")


def test_missing_ray_names_the_extra(monkeypatch, tmp_path, capsys):
    monkeypatch.setitem(sys.modules, "ray", None)  # import ray -> ImportError
    with pytest.raises(ImportError, match=r'pip install -e "\.\[distributed\]"'):
        rllib.require_ray()
    with pytest.raises(ImportError, match="distributed"):
        rllib.train_rllib(tmp_path, 100, {"n_ships": 2})
    args = rllib._parser().parse_args(["--out", str(tmp_path), "--ships", "2"])
    assert rllib.main(args) == 2
    assert "distributed" in capsys.readouterr().err


def test_help_and_no_module_level_ray_import(capsys):
    with pytest.raises(SystemExit) as exc:
        rllib._parser().parse_args(["--help"])
    assert exc.value.code == 0
    text = capsys.readouterr().out
    assert "--address" in text and "--workers" in text and "--mapping" in text
    # ray and torch only inside functions: no top-level import statement names them
    tree = ast.parse(open(rllib.__file__, encoding="utf-8").read())
    top = [n for n in tree.body if isinstance(n, (ast.Import, ast.ImportFrom))]
    names = [a.name for n in top if isinstance(n, ast.Import) for a in n.names]
    names += [n.module for n in top if isinstance(n, ast.ImportFrom)]
    assert not [m for m in names if m.split(".")[0] in ("ray", "torch")], names
    assert "colav.config" in names  # the check sees the module's imports


# -- slow: a local Ray head with 2 env runners -----------------------------------------------
@pytest.mark.slow
def test_rllib_trains_checkpoints_restores_resumes_and_exports(tmp_path):
    pytest.importorskip("ray", reason="needs the distributed extra (ray[rllib])")
    import ray
    import torch

    from colav.agents import load_agent
    from colav.multi import parallel_env

    ppo = {"train_batch_size_per_learner": 1000, "minibatch_size": 250, "num_epochs": 2}
    out = tmp_path / "run"
    try:
        ck = rllib.train_rllib(out, 3000, SMALL_SEA, num_workers=2, num_cpus=3, ppo=ppo,
                               log=lambda s: None)
        assert ck == out / "checkpoints" / "iter_00003"
        assert (ck / "rllib_checkpoint.json").exists()
        assert rllib.latest_checkpoint(out) == ck
        rows = [json.loads(x) for x in (out / "progress.jsonl").read_text().splitlines()]
        assert [r["env_steps"] for r in rows] == [1000, 2000, 3000]
        assert all(r["agent_steps"] == 3 * r["env_steps"] for r in rows)  # 3 learner seats
        assert np.isfinite(rows[-1]["episode_return_mean"])
        assert np.isfinite(rows[-1]["collisions_per_episode"])  # the callback logged
        rc = json.loads((out / "rllib_config.json").read_text())
        assert rc == rllib.run_config(SMALL_SEA, ppo=ppo)

        # restore and act on an observation of the env
        algo = rllib.restore(ck)
        env = parallel_env(**SMALL_SEA)
        obs, _ = env.reset(seed=5)
        batch = np.stack([obs[a] for a in env.agents]).astype(np.float32)
        module = algo.get_module("shared")
        with torch.no_grad():
            logits = module.forward_inference({"obs": torch.from_numpy(batch)})
        dist = module.get_inference_action_dist_cls().from_logits(
            logits["action_dist_inputs"])
        act = np.clip(dist.to_deterministic().sample().numpy(), -1.0, 1.0)
        assert act.shape == (3, 2) and np.all(np.isfinite(act))
        env.step({a: act[k] for k, a in enumerate(env.agents)})  # a valid env action
        algo.stop()

        # colav's agent format: the same deterministic action in numpy
        agent = load_agent(str(rllib.export_numpy_policy(ck, tmp_path / "agent")))
        assert [w.shape for w in agent.weights] == [(64, 34), (64, 64), (2, 64)]
        np.testing.assert_allclose(agent.act(batch), act, atol=1e-5)

        # resume: one more iteration from the checkpoint, the step counter goes on
        ck2 = rllib.train_rllib(out, 4000, SMALL_SEA, num_workers=2, ppo=ppo, resume=True,
                                log=lambda s: None)
        assert ck2 == out / "checkpoints" / "iter_00004"
        last = json.loads((out / "progress.jsonl").read_text().splitlines()[-1])
        assert last["env_steps"] == 4000
        with pytest.raises(ConfigError, match="differs in: seed"):
            rllib.train_rllib(out, 5000, SMALL_SEA, seed=1, ppo=ppo, resume=True)
    finally:
        ray.shutdown()

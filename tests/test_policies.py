"""One policy protocol, one resolver, one rollout loop (colav.policies, record_episode).

The done-when check of the policy seam: ``colav evaluate`` and ``colav colreg-test`` give the
same episodes for the same policy, scenario and seeds, because both run the one rollout loop,
which resets the policy.
"""

from __future__ import annotations

import csv
import subprocess
import sys
import textwrap

import gymnasium as gym
import numpy as np
import pytest

import colav  # noqa: F401
from colav.cli import build_parser, main
from colav.evaluation import record_episode
from colav.evaluation.colreg_harness import run_colreg_tests
from colav.evaluation.evaluate import evaluate
from colav.evaluation.landscape import manoeuvre_returns
from colav.evaluation.records import EpisodeRecord
from colav.policies import (
    LOSPolicy,
    NumpyPolicy,
    PathLOSPolicy,
    TurnAndReturn,
    is_batched,
    policy_help,
    policy_names,
    register,
    resolve,
    unregister,
)


def _csv_rows(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(line for line in fh if not line.startswith("#")))


# -- done when: evaluate and colreg-test agree ---------------------------------------------------
@pytest.mark.parametrize("policy", ["hold_course", "starboard_early"])
def test_cli_evaluate_and_colreg_test_give_the_same_episodes(policy, tmp_path):
    ev, ct = tmp_path / "evaluate", tmp_path / "colreg"
    assert main(["evaluate", "--policy", policy, "--scenario", "colav/HeadOn-v0",
                 "--episodes", "3", "--seed", "4", "--out", str(ev), "--no-figures"]) == 0
    assert main(["colreg-test", "--policy", policy, "--scenarios", "head_on",
                 "--episodes", "3", "--seed", "4", "--out", str(ct), "--no-figures"]) == 0
    a, b = _csv_rows(ev / "episodes.csv"), _csv_rows(ct / "colreg_episodes.csv")
    assert [r["seed"] for r in a] == [r["seed"] for r in b] == ["4", "5", "6"]
    for ra, rb in zip(a, b):
        assert ra["collision"] == rb["collision_env"]
        assert ra["steps"] == rb["steps"]
        assert int(ra["colreg_compliant"]) == (rb["compliant"] == "True")
        assert int(ra["colreg_hard_violations"]) == (rb["hard_violation"] == "True")
    clear = [float(r["clearance"]) for r in b]
    if policy == "starboard_early":  # the manoeuvre happened in both (not a hold-course pass)
        assert all(r["compliant"] == "True" for r in b) and min(clear) > 300.0
    else:
        assert all(r["compliant"] == "False" for r in b) and max(clear) < 100.0


def test_library_evaluate_and_harness_record_identical_trajectories(tmp_path):
    evaluate("starboard_early", "colav/HeadOn-v0", episodes=2, seed=0, out_dir=tmp_path,
             figures=False)
    res = run_colreg_tests("starboard_early", scenarios="head_on", episodes=2, seed=0, keep=2)
    for ep in range(2):
        a = EpisodeRecord.load(tmp_path / "records" / f"episode_{ep}.npz")
        b = res.records[("head_on", ep)]
        assert a.own.shape == b.own.shape
        np.testing.assert_array_equal(a.own, b.own)
        np.testing.assert_array_equal(a.actions, b.actions)


# -- the rollout loop owns the reset -------------------------------------------------------------
class SpyPolicy:
    """Logs ``reset`` / ``act`` calls; checks that reset sees the freshly reset env."""

    def __init__(self):
        self.events: list[str] = []
        self.reset_times: list[float] = []

    def reset(self, env):
        self.events.append("reset")
        self.reset_times.append(env.unwrapped.world.time)

    def act(self, obs):
        self.events.append("act")
        return np.array([1.0, 0.0], np.float32)


def _episodes(events: list[str]) -> list[list[str]]:
    """Split the call log at each reset; every episode must start with exactly one reset."""
    assert events and events[0] == "reset"
    out: list[list[str]] = []
    for e in events:
        if e == "reset":
            out.append([])
        else:
            out[-1].append(e)
    return out


def test_record_episode_resets_the_policy_once_per_episode_after_the_env():
    env = gym.make("colav/HeadOn-v0")
    spy = SpyPolicy()
    for seed in range(3):
        rec = record_episode(env, spy, seed=seed, max_steps=5)
        assert rec.n_steps == 5
    eps = _episodes(spy.events)
    assert [len(e) for e in eps] == [5, 5, 5]
    assert spy.reset_times == [0.0, 0.0, 0.0]  # after env.reset, not before


def test_every_evaluation_tool_resets_once_per_episode():
    spy = SpyPolicy()
    evaluate(spy, "colav/HeadOn-v0", episodes=3, out_dir=None, figures=False, max_steps=4)
    assert [len(e) for e in _episodes(spy.events)] == [4, 4, 4]
    spy = SpyPolicy()
    run_colreg_tests(spy, scenarios="head_on,crossing_starboard", episodes=2, max_steps=4)
    assert [len(e) for e in _episodes(spy.events)] == [4, 4, 4, 4]


def test_landscape_resets_once_per_episode():
    spy = SpyPolicy()
    manoeuvre_returns(rewards=("qualitative",), scenarios=("head_on",), policies=(spy,),
                      episodes=2)
    eps = _episodes(spy.events)
    assert len(eps) == 2 and all(len(e) > 50 for e in eps)


# -- one name space ------------------------------------------------------------------------------
def test_cli_colreg_test_runs_los_and_evaluate_runs_hold_course(tmp_path, capsys):
    assert main(["colreg-test", "--policy", "los", "--scenarios", "head_on", "--episodes", "1",
                 "--no-figures"]) == 0
    assert "| head_on |" in capsys.readouterr().out
    assert main(["evaluate", "--policy", "hold_course", "--scenario", "colav/HeadOn-v0",
                 "--episodes", "1", "--out", str(tmp_path), "--no-figures"]) == 0
    assert "colav/HeadOn-v0 / hold_course" in capsys.readouterr().out


def test_unknown_policy_lists_every_valid_name(capsys):
    with pytest.raises(ValueError, match="unknown policy 'no_such'") as exc:
        resolve("no_such")
    names = policy_names()
    for name in ("hold_course", "starboard_early", "slow_down", "los", "los-path",
                 "qualitative", "risk"):
        assert name in names and name in str(exc.value)
    assert ".zip" in str(exc.value) and "module:Class" in str(exc.value)
    for argv in (["evaluate", "--policy", "no_such"], ["colreg-test", "--policy", "no_such"],
                 ["rollout", "--policy", "no_such"],
                 ["reward-landscape", "--policies", "hold_course,no_such"]):
        with pytest.raises(SystemExit) as stop:
            main(argv)
        assert stop.value.code == 2
        err = capsys.readouterr().err
        assert "unknown policy 'no_such'" in err and "los-path" in err and "risk" in err
    with pytest.raises(FileNotFoundError):
        resolve("missing/model.zip")
    with pytest.raises(TypeError):
        resolve(42)


def test_policy_help_is_the_same_in_every_command():
    sub = build_parser()._subparsers._group_actions[0].choices
    helps = {}
    for cmd, dest in (("evaluate", "policy"), ("colreg-test", "policy"), ("rollout", "policy"),
                      ("reward-landscape", "policies")):
        (action,) = [a for a in sub[cmd]._actions if a.dest == dest]
        helps[cmd] = action.help
    text = policy_help()
    assert all(text in h for h in helps.values()), helps
    for name in policy_names():
        assert name in text


def test_names_resolve_to_one_class_each():
    kinds = {"hold_course": TurnAndReturn, "starboard_early": TurnAndReturn,
             "los": LOSPolicy, "los-path": PathLOSPolicy, "qualitative": NumpyPolicy}
    for name, cls in kinds.items():
        pol, label = resolve(name)
        assert type(pol) is cls
        assert label == (f"agent:{name}" if cls is NumpyPolicy else name)
    a, _ = resolve("starboard_early")
    b, _ = resolve("starboard_early")
    assert a is not b  # a fresh policy per resolve: no state shared between runs


def test_shipped_agent_resolves_by_name_and_directory():
    from colav.agents import AGENT_DIR, load_agent

    pol, name = resolve("risk")
    assert name == "agent:risk"
    ref = load_agent("risk")
    for w, w_ref in zip(pol.weights, ref.weights):
        np.testing.assert_array_equal(w, w_ref)
    by_dir, name_dir = resolve(str(AGENT_DIR / "risk"))
    assert name_dir == "agent:risk"
    obs = np.random.default_rng(0).uniform(-1, 1, 34)
    np.testing.assert_array_equal(by_dir.act(obs), pol.act(obs))


def test_module_class_spec_imports_and_instantiates(tmp_path, monkeypatch, capsys):
    pol, name = resolve("colav.policies.los:LOSPolicy")
    assert type(pol) is LOSPolicy and name == "colav.policies.los:LOSPolicy"
    (tmp_path / "my_spy_policy.py").write_text(textwrap.dedent("""
        import numpy as np

        class Spy:
            made = []

            def __init__(self):
                self.events = []
                Spy.made.append(self)

            def reset(self, env):
                self.events.append("reset")

            def act(self, obs):
                self.events.append("act")
                return np.array([1.0, 0.0], np.float32)
    """))
    monkeypatch.syspath_prepend(str(tmp_path))
    assert main(["rollout", "--policy", "my_spy_policy:Spy", "--env", "colav/HeadOn-v0",
                 "--episodes", "2"]) == 0
    assert "episode 1 (seed 1)" in capsys.readouterr().out
    import my_spy_policy

    (spy,) = my_spy_policy.Spy.made
    assert spy.events.count("reset") == 2 and spy.events[0] == "reset"
    with pytest.raises(ValueError, match="cannot import"):
        resolve("no_such_module_xyz:Policy")
    with pytest.raises(ValueError, match="no attribute"):
        resolve("colav.policies.los:NoSuchPolicy")


def test_register_adds_a_name_everywhere():
    class Straight:
        def reset(self, env):
            pass

        def act(self, obs):
            return np.array([0.5, 0.0], np.float32)

    register("straight_half", Straight, "baseline", "half thrust, rudder amidships")
    try:
        assert "straight_half" in policy_names("baseline") and "straight_half" in policy_help()
        pol, name = resolve("straight_half")
        assert isinstance(pol, Straight) and name == "straight_half"
        with pytest.raises(ValueError, match="already registered"):
            register("straight_half", Straight)
        with pytest.raises(ValueError, match="kind"):
            register("other_name", Straight, "nonsense")
    finally:
        unregister("straight_half")
    assert "straight_half" not in policy_names()


# -- batched act ---------------------------------------------------------------------------------
@pytest.mark.parametrize("name", ["los", "qualitative"])
def test_batched_act_matches_single_calls(name):
    pol, _ = resolve(name)
    assert is_batched(pol)
    obs = np.random.default_rng(1).uniform(-1, 1, (7, 34)).astype(np.float32)
    batch = pol.act(obs)
    assert batch.shape == (7, 2)
    np.testing.assert_allclose(batch, np.stack([pol.act(o) for o in obs]), atol=1e-6)
    assert np.abs(batch[:, 1]).max() > 0.05  # not a trivially constant yaw


def test_stateful_policies_are_not_batched():
    for name in ("hold_course", "starboard_early", "los-path"):
        assert not is_batched(resolve(name)[0])


def test_sb3_zip_resolves_lazily_and_acts_batched(tmp_path):
    pytest.importorskip("stable_baselines3")
    from stable_baselines3 import PPO

    env = gym.make("colav/HeadOn-v0")
    PPO("MlpPolicy", env, seed=0, device="cpu").save(tmp_path / "m.zip")
    pol, name = resolve(str(tmp_path / "m.zip"))
    assert name == "m" and is_batched(pol)
    obs = np.random.default_rng(2).uniform(-1, 1, (5, 34)).astype(np.float32)
    batch = pol.act(obs)
    assert batch.shape == (5, 2) and pol.act(obs[0]).shape == (2,)
    np.testing.assert_allclose(batch[0], pol.act(obs[0]), atol=1e-6)


# -- old import paths and the import boundary ----------------------------------------------------
def test_old_import_paths_are_the_same_objects():
    import colav.policies as P
    from colav.agents import NumpyPolicy as OldNumpy
    from colav.colregs.scripted import SCRIPTED_POLICIES, make_scripted
    from colav.colregs.scripted import TurnAndReturn as OldTurn
    from colav.evaluation.colreg_harness import SB3Policy, resolve_policy
    from colav.evaluation.evaluate import PathLOSPolicy as OldPath
    from colav.evaluation.evaluate import make_policy

    assert OldNumpy is P.NumpyPolicy and OldTurn is P.TurnAndReturn and OldPath is P.PathLOSPolicy
    assert SB3Policy is P.SB3Policy and make_scripted is P.make_scripted
    assert SCRIPTED_POLICIES is P.SCRIPTED_POLICIES
    assert resolve_policy("los")[1] == make_policy("los")[1] == "los"


def test_resolving_named_policies_does_not_import_torch():
    code = ("import sys\nfrom colav.policies import resolve, policy_names\n"
            "for n in policy_names(): resolve(n)\n"
            "bad = [m for m in ('torch', 'stable_baselines3') if m in sys.modules]\n"
            "assert not bad, bad\n")
    subprocess.run([sys.executable, "-c", code], check=True)


def test_thrust_for_speed_is_the_steady_state():
    """The surge command from VesselModel.thrust_for_speed holds that speed in straight motion
    (and is 1 at the full-thrust speed)."""
    from colav.dynamics.cybership2 import VesselConfig, VesselModel

    model = VesselModel(VesselConfig())
    assert model.thrust_for_speed(model.top_speed) == pytest.approx(1.0, abs=1e-9)
    for u in (2.0, 5.0, 7.5):
        a0 = model.thrust_for_speed(u)
        assert 0.0 < a0 < 1.0
        st = (0.0, 0.0, 0.0, u, 0.0, 0.0)
        for _ in range(300):
            st = model.step_arrays(st, a0, 0.0, 1.0)
        assert float(st[3]) == pytest.approx(u, abs=1e-9)
        assert float(st[0]) == pytest.approx(300.0 * u, rel=1e-9)


@pytest.mark.parametrize("u0, expect", [(5.0, 5.0), (7.5, 7.5), (10.0, None), (0.0, None)])
def test_hold_course_keeps_its_start_speed(u0, expect):
    """No action keeps course and speed: hold_course holds a start speed below full thrust; from
    full speed, or from rest, it sails at full thrust as before."""
    from colav.suites import case_from_dict, make_case_env

    case = case_from_dict({"suite": "t", "id": "empty", "source": "test",
                           "own": {"speed": u0 if u0 > 0 else None}, "targets": []})
    env = make_case_env(case)
    obs, _ = env.reset(seed=0)
    if u0 == 0.0:  # from rest: the env's world starts at rest
        env.unwrapped.world.own = env.unwrapped.world.own._replace(u=0.0)
    pol = resolve("hold_course")[0]
    pol.reset(env)
    for _ in range(120):
        obs, *_ = env.step(pol.act(obs))
    u = env.unwrapped.world.own.u
    if expect is None:
        assert u == pytest.approx(env.unwrapped.model.top_speed, abs=0.05)
    else:
        assert u == pytest.approx(expect, abs=1e-6)

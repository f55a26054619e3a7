"""Training pipeline: smoke runs, determinism, resume after SIGKILL, vec env equivalence."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")
pytest.importorskip("torch")

from stable_baselines3 import PPO  # noqa: E402
from stable_baselines3.common.vec_env import DummyVecEnv  # noqa: E402

from colav.config import ConfigError  # noqa: E402
from colav.training import TrainConfig, load_hyperparams, resume, train  # noqa: E402
from colav.training.callbacks import checkpoints, latest_checkpoint  # noqa: E402

TINY_YAML = """
colav/MovingObstacles-v0:
  n_envs: 2
  n_timesteps: 512
  policy: MlpPolicy
  n_steps: 64
  batch_size: 32
  n_epochs: 2
  gamma: 0.999
  gae_lambda: 0.95
  learning_rate: !!float 2e-4
  ent_coef: 0.01
  vf_coef: 0.5
  clip_range: 0.2
  max_grad_norm: 0.5
  policy_kwargs: "dict(net_arch=dict(pi=[64, 64], vf=[64, 64]), activation_fn=nn.Tanh)"
"""
# Short episodes so that the tiny budget finishes several of them.
SHORT = {"traffic": {"path_length": 600.0, "n_static": 2, "n_moving": 3,
                     "start_heading_spread": 0.0, "start_offset": 10.0}}


@pytest.fixture()
def tiny(tmp_path) -> Path:
    p = tmp_path / "tiny.yml"
    p.write_text(TINY_YAML)
    return p


def cfg_for(tiny, **kw) -> TrainConfig:
    base = dict(hyperparams=str(tiny), vec_env="dummy", progress_bar=False,
                checkpoint_freq=256, env_kwargs=SHORT)
    base.update(kw)
    return TrainConfig(**base)


def test_thesis_hyperparameters_match_table_3_3_1():
    hp = load_hyperparams("thesis", "colav/MovingObstacles-v0")
    assert hp["gamma"] == 0.999 and hp["n_steps"] == 1024 and hp["n_envs"] == 8
    assert hp["n_envs"] * hp["n_steps"] // hp["batch_size"] == 32  # 32 minibatches
    assert hp["learning_rate"] == 2e-4 and hp["gae_lambda"] == 0.95
    assert hp["vf_coef"] == 0.5 and hp["ent_coef"] == 0.01 and hp["clip_range"] == 0.2
    assert "pi=[64, 64], vf=[64, 64]" in hp["policy_kwargs"] and "Tanh" in hp["policy_kwargs"]
    fast = load_hyperparams("fast", "colav/MovingObstacles-v0")
    assert fast["n_envs"] * fast["n_steps"] == hp["n_envs"] * hp["n_steps"]
    with pytest.raises(ConfigError, match="thesis"):
        load_hyperparams("thesys", "colav/MovingObstacles-v0")


@pytest.mark.parametrize("reward", ["qualitative", "risk"])
def test_smoke_run_writes_every_artefact(tiny, tmp_path, reward):
    run = train(cfg_for(tiny, reward=reward, seed=1), tmp_path / f"run_{reward}")
    full = json.loads((run / "config.json").read_text())
    assert full["train"]["reward"] == reward and full["train"]["seed"] == 1
    assert full["hyperparams"]["n_steps"] == 64
    assert full["env_config"]["sensor"]["n_rays"] == 180
    assert full["env_config"]["traffic"]["path_length"] == 600.0
    assert full["versions"]["colav"] and full["git_commit"]
    mons = sorted((run / "monitor").glob("*.monitor.csv"))
    assert len(mons) == 2
    lines = [ln for m in mons for ln in m.read_text().splitlines()[2:]]
    assert lines, "no episode finished"
    header = mons[0].read_text().splitlines()[1].split(",")
    for col in ("r", "l", "collision", "reached_goal", "progress", "mean_abs_cte",
                "min_obstacle_distance", "r_path", "r_static", "r_dynamic"):
        assert col in header
    assert any((run / "tb").rglob("events.out.tfevents*"))
    assert latest_checkpoint(run).name == "ckpt_512.zip"
    model = PPO.load(run / "final_model.zip")
    assert model.num_timesteps == 512
    timing = json.loads((run / "timing.json").read_text())["segments"][0]
    assert timing["env_s"] > 0 and timing["learn_s"] > 0
    assert "collision_rate" in (run / "train.log").read_text()
    with pytest.raises(FileExistsError):
        train(cfg_for(tiny, reward=reward), run)


def _params(path):
    model = PPO.load(path)
    return {k: v.detach().numpy().copy() for k, v in model.policy.state_dict().items()}


def test_same_seed_bit_identical(tiny, tmp_path):
    a = train(cfg_for(tiny, seed=3), tmp_path / "a")
    b = train(cfg_for(tiny, seed=3), tmp_path / "b")
    c = train(cfg_for(tiny, seed=4), tmp_path / "c")
    pa, pb, pc = (_params(r / "final_model.zip") for r in (a, b, c))
    assert all(np.array_equal(pa[k], pb[k]) for k in pa)
    assert not all(np.array_equal(pa[k], pc[k]) for k in pa)

    def rows(run):
        out = []
        for m in sorted((run / "monitor").glob("*.monitor.csv")):
            for ln in m.read_text().splitlines()[2:]:
                cells = ln.split(",")
                out.append(cells[:2] + cells[3:])  # drop the wall-clock column "t"
        return out

    assert rows(a) == rows(b)


def test_grouped_vec_env_matches_dummy(tiny):
    from colav.training.ppo import _make_env
    from colav.training.vec_env import GroupedSubprocVecEnv

    fns = [lambda: _make_env("colav/MovingObstacles-v0", "qualitative", SHORT, None)
           for _ in range(3)]
    ref, grp = DummyVecEnv(fns), GroupedSubprocVecEnv(fns, n_workers=2)
    try:
        ref.seed(5)
        grp.seed(5)
        o1, o2 = ref.reset(), grp.reset()
        assert np.array_equal(o1, o2)
        rng = np.random.default_rng(0)
        for _ in range(150):
            a = rng.uniform(-1, 1, (3, 2)).astype(np.float32)
            s1, s2 = ref.step(a), grp.step(a)
            assert np.array_equal(s1[0], s2[0]) and np.array_equal(s1[1], s2[1])
            assert np.array_equal(s1[2], s2[2])
        assert grp.get_attr("render_mode") == [None, None, None]
    finally:
        grp.close()


def test_resume_after_sigkill(tiny, tmp_path):
    run = tmp_path / "killed"
    cmd = [sys.executable, "-m", "colav.cli", "train", "--out", str(run), "--seed", "2",
           "--hyperparams", str(tiny), "--steps", "200000", "--checkpoint-freq", "256",
           "--vec-env", "dummy", "--no-progress", "--env-kwargs", json.dumps(SHORT)]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                            env={**os.environ, "PYTHONUNBUFFERED": "1"})
    try:
        deadline = time.time() + 120
        while time.time() < deadline:
            ck = latest_checkpoint(run) if (run / "checkpoints").exists() else None
            if ck is not None and int(ck.stem.split("_")[1]) >= 768:
                break
            if proc.poll() is not None:
                raise AssertionError(proc.stderr.read().decode())
            time.sleep(0.2)
        else:
            raise AssertionError("no checkpoint within 120 s")
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=30)
    assert proc.returncode == -signal.SIGKILL
    ck = latest_checkpoint(run)
    ck_steps = int(ck.stem.split("_")[1])
    # Shorten the remaining budget so the test is quick, then resume.
    full = json.loads((run / "config.json").read_text())
    full["train"]["total_timesteps"] = ck_steps + 512
    (run / "config.json").write_text(json.dumps(full))
    saved = PPO.load(ck)
    resume(run)
    final = PPO.load(run / "final_model.zip")
    assert final.num_timesteps == ck_steps + 512
    assert f"resumed from {ck.name} at {ck_steps} steps" in (run / "train.log").read_text()
    # The resumed run started from the checkpoint's optimizer state (Adam step counts grow on).
    s0 = saved.policy.optimizer.state_dict()["state"]
    s1 = final.policy.optimizer.state_dict()["state"]
    assert all(float(s1[k]["step"]) > float(s0[k]["step"]) for k in s0)
    assert len(list((run / "monitor").glob("rank0.s*.monitor.csv"))) == 2


@pytest.mark.slow  # ~90 s of PPO; the path reward itself is tested fast in test_mutations.py
def test_learns_path_following(tmp_path):
    """Easy configuration (no obstacles): the agent measurably improves within ~60k steps."""
    easy = {"traffic": {"n_static": 0, "n_moving": 0, "path_length": 1500.0,
                        "start_heading_spread": 0.5, "start_offset": 50.0}}
    cfg = TrainConfig(reward="path", seed=0, total_timesteps=60_000, vec_env="auto",
                      progress_bar=False, env_kwargs=easy, hyperparams="thesis",
                      checkpoint_freq=10**9)
    run = train(cfg, tmp_path / "learn")
    from colav.plotting.training_curves import load_episodes

    ep = load_episodes(run)
    n = len(ep["progress"])
    assert n >= 40
    k = n // 5
    print({key: (ep[key][:k].mean(), ep[key][-k:].mean())
           for key in ("progress", "reached_goal", "l", "r")})
    # Faster to the goal (shorter episodes), more often, with a higher return.
    assert ep["reached_goal"][-k:].mean() >= ep["reached_goal"][:k].mean() + 0.25
    assert ep["l"][-k:].mean() < 0.8 * ep["l"][:k].mean()
    assert ep["r"][-k:].mean() > ep["r"][:k].mean()


def test_two_stage_training_is_shipped_with_its_history(tiny, tmp_path, monkeypatch):
    import colav.training.ship as ship_mod
    from colav.agents import load_agent
    from colav.plotting.training_curves import load_episodes

    monkeypatch.setattr(ship_mod, "AGENT_DIR", tmp_path / "agents")
    run1 = train(cfg_for(tiny, seed=1), tmp_path / "run1")
    out1 = ship_mod.ship(run1, "a", to=tmp_path / "agents")
    r1 = np.sort(load_episodes(out1)["r"])
    stage1_command = load_agent(str(out1)).meta["command"]
    run2 = train(cfg_for(tiny, seed=2, init_policy=str(out1), init_log_std=0.0),
                 tmp_path / "run2")
    r2 = load_episodes(run2)["r"]
    assert len(r2) > 0
    out2 = ship_mod.ship(run2, "a", to=tmp_path / "agents")
    meta = json.loads((out2 / "agent.json").read_text())
    assert "--init-policy" in meta["command"] and "--init-log-std 0" in meta["command"]
    assert "--steps 512" in meta["command"]
    assert [s["command"] for s in meta["previous_stages"]] == [stage1_command]
    assert (out2 / "monitor" / "stage1.monitor.csv").exists()
    ep = load_episodes(out2)
    assert len(ep["r"]) == len(r1) + len(r2)
    # Stage-1 episodes come first in time, then stage 2's.
    assert np.all(np.diff(ep["abs_t"]) >= 0)
    assert np.allclose(np.sort(ep["r"][:len(r1)]), r1)
    assert np.allclose(np.sort(ep["r"][len(r1):]), np.sort(r2), rtol=1e-5)


def test_gsde_hyperparameters_reach_ppo(tmp_path):
    p = tmp_path / "sde.yml"
    p.write_text(TINY_YAML.replace("  n_epochs: 2\n",
                                   "  n_epochs: 2\n  use_sde: true\n  sde_sample_freq: 8\n"))
    run = train(cfg_for(p, seed=1), tmp_path / "run_sde")
    model = PPO.load(run / "final_model.zip")
    assert model.use_sde and model.sde_sample_freq == 8
    full = json.loads((run / "config.json").read_text())
    assert full["hyperparams"]["use_sde"] is True


@pytest.mark.parametrize("stopped", [True, False])
def test_ship_a_checkpoint_of_a_stopped_run(tiny, tmp_path, monkeypatch, stopped):
    """A checkpoint of a run that was stopped after it (no timing.json) or that went on ships
    with the timing of train.log at that step, later episodes dropped, the reward options in
    the command."""
    import colav.training.ship as ship_mod
    from colav.plotting.training_curves import load_episodes

    monkeypatch.setattr(ship_mod, "AGENT_DIR", tmp_path / "agents")
    kwargs = dict(SHORT, reward_options={"colreg": {"weight": 2.0}})
    run = train(cfg_for(tiny, seed=3, env_kwargs=kwargs), tmp_path / "run")
    if stopped:
        (run / "timing.json").unlink()
    ckpts = sorted((run / "checkpoints").glob("ckpt_*.zip"),
                   key=lambda p: int(p.stem.split("_")[1]))
    ck = ckpts[0]
    steps = int(ck.stem.split("_")[1])
    assert steps < 512
    out = ship_mod.ship(run, "b", model=str(ck), to=tmp_path / "agents")
    meta = json.loads((out / "agent.json").read_text())
    # The checkpoint at 256 steps is written at the last step of rollout 2 (2 envs x 64 steps),
    # before its update: the run that ends with these weights has 1 update, --steps 128.
    assert "--steps 128 " in meta["command"]
    assert meta["training"]["steps"] == 128 and meta["training"]["steps_collected"] == steps
    if not stopped:  # the recorded --steps reproduces the shipped weights exactly
        again = train(cfg_for(tiny, seed=3, env_kwargs=kwargs, total_timesteps=128),
                      tmp_path / "again")
        a = PPO.load(again / "final_model.zip").policy.state_dict()
        b = PPO.load(ck).policy.state_dict()
        assert all(np.array_equal(a[k].numpy(), b[k].numpy()) for k in a)
        c = PPO.load(ckpts[1]).policy.state_dict()  # and a later checkpoint differs
        assert not all(np.array_equal(a[k].numpy(), c[k].numpy()) for k in a)
    assert json.loads(meta["command"].split("--env-kwargs ")[1].strip("'")) == kwargs
    seg = meta["training"]["segments"][0]
    assert seg["source"].startswith("train.log") and seg["steps_end"] == steps
    lines = [ln for ln in (run / "train.log").read_text().splitlines() if "steps=" in ln]
    at = [ln for ln in lines if int(ln.split("steps=")[1].split()[0]) <= steps][-1]
    assert seg["episodes"] == int(at.split("episodes=")[1].split()[0])
    assert len(load_episodes(out)["r"]) == min(seg["episodes"], len(load_episodes(run)["r"]))


def test_init_model_continues_actor_and_critic_and_ships_as_a_stage(tiny, tmp_path,
                                                                    monkeypatch):
    """--init-model copies the whole policy (actor, critic, log std) of a checkpoint; the
    shipped stage records a command that starts from the previous stage's --out."""
    import colav.training.ship as ship_mod
    from colav.training.ppo import warm_start_model

    monkeypatch.setattr(ship_mod, "AGENT_DIR", tmp_path / "agents")
    run1 = train(cfg_for(tiny, seed=1), tmp_path / "run1")
    src = PPO.load(run1 / "final_model.zip", device="cpu").policy.state_dict()
    fresh = PPO.load(run1 / "final_model.zip", device="cpu")
    for p in fresh.policy.parameters():  # scramble, then restore from the checkpoint
        p.data.normal_()
    warm_start_model(fresh, str(run1 / "final_model.zip"))
    got = fresh.policy.state_dict()
    assert all(np.array_equal(got[k].numpy(), src[k].numpy()) for k in src)
    out1 = ship_mod.ship(run1, "a", to=tmp_path / "agents")
    run2 = train(cfg_for(tiny, seed=2, init_model=str(run1 / "final_model.zip")),
                 tmp_path / "run2")
    assert json.loads((run2 / "config.json").read_text())["train"]["init_model"] \
        == str(run1 / "final_model.zip")
    out2 = ship_mod.ship(run2, "a", previous=str(out1), to=tmp_path / "agents")
    meta = json.loads((out2 / "agent.json").read_text())
    assert "--init-model runs/a/final_model.zip" in meta["command"]
    assert "--out runs/a-stage2 " in meta["command"]
    assert len(meta["previous_stages"]) == 1
    assert (out2 / "monitor" / "stage1.monitor.csv").exists()


def test_init_model_errors(tiny, tmp_path):
    with pytest.raises(ConfigError, match="no such file"):
        train(cfg_for(tiny, init_model=str(tmp_path / "nope.zip")), tmp_path / "r0")
    assert not (tmp_path / "r0").exists()  # nothing written for a run that cannot start
    with pytest.raises(ConfigError, match="exclusive"):
        train(cfg_for(tiny, init_model="x.zip", init_policy="qualitative"), tmp_path / "r1")
    big = tmp_path / "big.yml"
    big.write_text(TINY_YAML.replace("pi=[64, 64]", "pi=[32, 32]"))
    run = train(cfg_for(big, seed=1), tmp_path / "r2")
    with pytest.raises(ConfigError, match="does not match"):
        train(cfg_for(tiny, init_model=str(run / "final_model.zip")), tmp_path / "r3")


def test_resume_extends_a_finished_run(tiny, tmp_path):
    run = train(cfg_for(tiny, seed=4), tmp_path / "run")
    assert PPO.load(run / "final_model.zip").num_timesteps == 512
    with pytest.raises(ConfigError, match="only be extended"):
        resume(run, 256)
    resume(run, 1024)
    assert PPO.load(run / "final_model.zip").num_timesteps == 1024
    assert json.loads((run / "config.json").read_text())["train"]["total_timesteps"] == 1024
    timing = json.loads((run / "timing.json").read_text())["segments"]
    assert [s["steps_end"] for s in timing] == [512, 1024]


# -- reliability: resume, --steps, restart, config.json (issue 16) ------------------------------

def _weights(path) -> dict:
    model = PPO.load(path, device="cpu")
    return {k: v.numpy().copy() for k, v in model.policy.state_dict().items()}


def _same(a: dict, b: dict) -> bool:
    return a.keys() == b.keys() and all(np.array_equal(a[k], b[k]) for k in a)


def test_resume_never_overwrites_a_finished_model(tiny, tmp_path, capsys):
    """One update (2 envs x 64 steps): the checkpoint at 128 steps is written before that
    update, so it holds untrained weights; resuming the finished run must not install them."""
    from colav.cli import main
    from colav.training.ppo import RunFinishedError

    run = train(cfg_for(tiny, seed=5, total_timesteps=128, checkpoint_freq=128),
                tmp_path / "run")
    final = run / "final_model.zip"
    before, mtime = _weights(final), final.stat().st_mtime_ns
    assert not _same(before, _weights(run / "checkpoints" / "ckpt_128.zip"))
    with pytest.raises(RunFinishedError, match="finished"):
        resume(run)
    with pytest.raises(SystemExit) as exc:
        main(["train", "--resume", str(run), "--no-progress"])
    assert exc.value.code not in (0, None)
    assert "finished" in str(exc.value.code) and "--steps" in str(exc.value.code)
    with pytest.raises(RunFinishedError, match="not above"):
        resume(run, 128)
    assert final.stat().st_mtime_ns == mtime and _same(before, _weights(final))
    # Extending it still works, and starts from the final model, not the older checkpoint.
    resume(run, 256)
    model = PPO.load(final, device="cpu")
    assert model.num_timesteps == 256 and model._n_updates == 2 * model.n_epochs
    assert "resumed from final_model.zip at 128 steps" in (run / "train.log").read_text()


def test_resume_skips_a_corrupt_checkpoint_and_names_it(tiny, tmp_path):
    run = train(cfg_for(tiny, seed=6), tmp_path / "run")  # checkpoints at 256 and 512
    (run / "final_model.zip").unlink()                      # as if killed in the last update
    (run / "timing.json").unlink()
    bad = run / "checkpoints" / "ckpt_512.zip"
    bad.write_bytes(b"PK\x03\x04 not a zip any more")
    with pytest.warns(UserWarning, match="ckpt_512.zip") as rec:
        resume(run)
    assert any(str(bad) in str(w.message) for w in rec)
    assert PPO.load(run / "final_model.zip").num_timesteps == 512
    assert "resumed from ckpt_256.zip at 256 steps" in (run / "train.log").read_text()
    # Nothing readable at all: it restarts from scratch, the unreadable files kept aside.
    for _, path in [(0, run / "final_model.zip"), *checkpoints(run)]:
        path.write_bytes(b"garbage")
    with pytest.warns(UserWarning, match="no readable model"):
        resume(run)
    assert PPO.load(run / "final_model.zip").num_timesteps == 512
    old = sorted(p.name for p in (run / "discarded" / "attempt1" / "checkpoints").iterdir())
    assert old == ["ckpt_256.zip", "ckpt_512.zip"]
    assert (run / "discarded" / "attempt1" / "final_model.zip").read_bytes() == b"garbage"


def test_resume_of_a_run_killed_in_its_last_update_finishes_it(tiny, tmp_path, capsys):
    """The newest checkpoint is at the run's total but from before the last update: resume
    does that update again (one more PPO update) instead of copying the checkpoint."""
    run = train(cfg_for(tiny, seed=6, total_timesteps=128, checkpoint_freq=128),
                tmp_path / "run")
    (run / "final_model.zip").unlink()
    (run / "timing.json").unlink()
    resume(run)
    model = PPO.load(run / "final_model.zip")
    assert model.num_timesteps == 256 and model._n_updates == model.n_epochs
    assert json.loads((run / "config.json").read_text())["train"]["total_timesteps"] == 256
    assert "256" in capsys.readouterr().err


@pytest.mark.parametrize("steps", ["0", "-5", "abc", "1.5"])
def test_invalid_steps_are_refused(tiny, tmp_path, steps, capsys):
    from colav.cli import main

    out = tmp_path / "run"
    with pytest.raises(SystemExit) as exc:
        main(["train", "--out", str(out), "--hyperparams", str(tiny), "--steps", steps,
              "--vec-env", "dummy", "--no-progress"])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "--steps" in err and "positive integer" in err
    assert not out.exists()


@pytest.mark.parametrize("steps", [0, -5, 2.5, True])
def test_invalid_total_timesteps_raise(tiny, tmp_path, steps):
    with pytest.raises(ConfigError, match="total_timesteps"):
        train(cfg_for(tiny, total_timesteps=steps), tmp_path / "run")
    assert not (tmp_path / "run").exists()


def test_steps_are_rounded_up_to_whole_updates_with_a_message(tiny, tmp_path, capsys):
    run = train(cfg_for(tiny, seed=1, total_timesteps=200), tmp_path / "run")
    err = capsys.readouterr().err
    assert "200" in err and "256" in err and "rounded up" in err
    assert json.loads((run / "config.json").read_text())["train"]["total_timesteps"] == 256
    assert PPO.load(run / "final_model.zip").num_timesteps == 256
    resume(run, 300)  # an extension is rounded the same way
    assert "rounded up" in capsys.readouterr().err
    assert json.loads((run / "config.json").read_text())["train"]["total_timesteps"] == 384
    assert PPO.load(run / "final_model.zip").num_timesteps == 384
    run2 = train(cfg_for(tiny, seed=1, total_timesteps=256), tmp_path / "run2")
    assert "rounded" not in capsys.readouterr().err  # a whole number of updates: exact
    assert PPO.load(run2 / "final_model.zip").num_timesteps == 256


def test_a_run_that_died_before_its_first_checkpoint_can_be_restarted(tiny, tmp_path,
                                                                      monkeypatch, capsys):
    from colav.training.callbacks import ColavCallback

    def dies(self):
        raise RuntimeError("killed")

    cfg = cfg_for(tiny, seed=7, total_timesteps=256, checkpoint_freq=10**6)
    with monkeypatch.context() as m:
        m.setattr(ColavCallback, "_on_rollout_end", dies)
        with pytest.raises(RuntimeError, match="killed"):
            train(cfg, tmp_path / "a")
        with pytest.raises(RuntimeError, match="killed"):
            train(cfg, tmp_path / "b")
    for d in ("a", "b"):
        assert (tmp_path / d / "config.json").exists()
        assert latest_checkpoint(tmp_path / d) is None
    # Resume starts it from scratch, a new train() in the same --out starts it again.
    resume(tmp_path / "a")
    assert "from scratch" in capsys.readouterr().err
    train(cfg, tmp_path / "b")
    assert "restart" in capsys.readouterr().err
    pa = _params(tmp_path / "a" / "final_model.zip")
    pb = _params(tmp_path / "b" / "final_model.zip")
    ref = train(cfg, tmp_path / "ref")
    assert _same(pa, _params(ref / "final_model.zip")) and _same(pb, pa)
    for d in ("a", "b"):  # the failed attempt's files are set aside, not mixed in
        mons = sorted(p.name for p in (tmp_path / d / "monitor").glob("*.monitor.csv"))
        assert mons == ["rank0.s0.monitor.csv", "rank1.s0.monitor.csv"]
        assert [p.name for p in (tmp_path / d / "tb").iterdir()] == ["ppo_1"]
        assert (tmp_path / d / "discarded" / "attempt1" / "tb" / "ppo_1").is_dir()
    # A run with a model is still never overwritten by train().
    with pytest.raises(FileExistsError, match="--resume"):
        train(cfg, tmp_path / "a")


def test_env_rebuilt_from_config_json_gives_the_same_episode(tiny, tmp_path):
    """config.json alone rebuilds the run's env, resolved reward options (COLREG term)
    included: same observations, rewards and reward terms for a fixed action sequence."""
    import gymnasium as gym

    from colav.training.ppo import make_env_from_config

    kwargs = dict(SHORT, reward_options={"colreg": {"weight": 3.0, "margin": 60.0,
                                                    "crossing_range": 2500.0},
                                         "risk": {"beta_cri": 2.0}})
    run = train(cfg_for(tiny, seed=2, reward="risk", env_kwargs=kwargs, total_timesteps=128),
                tmp_path / "run")
    full = json.loads((run / "config.json").read_text())
    assert full["reward"]["colreg"]["weight"] == 3.0
    assert full["reward"]["colreg"]["latch_range"] == 1500.0  # resolved defaults too
    ref = gym.make("colav/MovingObstacles-v0", reward="risk", **kwargs)
    env = make_env_from_config(full)
    assert env.spec.max_episode_steps == ref.spec.max_episode_steps
    actions = np.random.default_rng(0).uniform(-1, 1, (300, 2))
    colreg = 0.0
    o1, _ = ref.reset(seed=11)
    o2, _ = env.reset(seed=11)
    assert np.array_equal(o1, o2)
    for a in actions:
        s1, s2 = ref.step(a), env.step(a)
        assert np.array_equal(s1[0], s2[0]) and s1[1:4] == s2[1:4]
        assert s1[4]["reward_terms"] == s2[4]["reward_terms"]
        colreg += abs(s1[4]["reward_terms"]["colreg"])
        if s1[2] or s1[3]:
            break
    assert colreg > 0  # the COLREG term took part in the episode


def test_ship_writes_only_where_the_user_says(monkeypatch, capsys):
    """``python -m colav.training.ship`` needs ``--to DIR``: it used to write into the
    installed package."""
    import colav.training.ship as ship_mod

    monkeypatch.setattr("sys.argv", ["ship", "runs/x", "name"])
    with pytest.raises(SystemExit) as e:
        ship_mod.main()
    assert e.value.code == 2 and "--to" in capsys.readouterr().err

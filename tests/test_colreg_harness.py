"""The COLREG harness, the colreg-test CLI and the online judge wrapper."""

from __future__ import annotations

import csv
import math

import gymnasium as gym
import numpy as np
import pytest

import colav  # noqa: F401
from colav.cli import main
from colav.colregs.judge import judge_episode
from colav.envs.colreg_wrapper import ColregInfoWrapper
from colav.envs.encounters import ENV_IDS
from colav.evaluation import record_episode
from colav.evaluation.colreg_harness import run_colreg_tests
from colav.policies import make_scripted


def test_harness_table_files_and_rates(tmp_path):
    res = run_colreg_tests("starboard_early", scenarios="head_on,crossing_starboard",
                           episodes=3, seed=0, out_dir=tmp_path)
    assert [r["scenario"] for r in res.table] == ["head_on", "crossing_starboard"]
    for r in res.table:
        assert r["episodes"] == 3
        assert r["thesis_success"] == 1.0 and r["compliance"] == 1.0
        assert r["hard_violation"] == 0.0 and 0 <= r["real_risk"] <= 3
        assert r["colreg_score_mean"] > 0.85
    md = (tmp_path / "colreg_table.md").read_text()
    assert "| head_on | head_on | 3 | 100 % | 100 % |" in md and "preset `colav`" in md
    with open(tmp_path / "colreg_episodes.csv") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 6 and {"bearing", "course", "colreg_score", "real_risk"} <= set(rows[0])
    for key in ("fig_head_on_ep0", "fig_encounters"):
        assert res.files[key].stat().st_size > 10_000


def test_harness_separates_policies():
    bad = run_colreg_tests("hold_course", scenarios="crossing_starboard", episodes=3,
                           scenario_options={"bearing_variation": 0, "course_variation": 0})
    assert bad.table[0]["thesis_success"] == 0.0 and bad.table[0]["collision"] == 1.0
    assert bad.table[0]["real_risk"] == 3


def test_harness_seeded_and_reproducible():
    a = run_colreg_tests("late_small_turn", scenarios="head_on", episodes=2, seed=5)
    b = run_colreg_tests("late_small_turn", scenarios="head_on", episodes=2, seed=5)
    assert [r["colreg_score"] for r in a.episodes] == [r["colreg_score"] for r in b.episodes]
    assert a.episodes[0]["bearing"] != a.episodes[1]["bearing"]


def test_unknown_scenarios():
    # unknown policies: tests/test_policies.py
    with pytest.raises(ValueError, match="unknown scenarios"):
        run_colreg_tests("hold_course", scenarios="head_on,nope", episodes=1)


def test_cli_colreg_test(tmp_path, capsys):
    rc = main(["colreg-test", "--policy", "hold_course", "--scenarios", "head_on",
               "--episodes", "2", "--seed", "0", "--out", str(tmp_path), "--no-figures"])
    assert rc == 0
    out = capsys.readouterr().out
    assert "| head_on |" in out and (tmp_path / "colreg_table.csv").exists()
    assert not list(tmp_path.glob("*.png"))


def test_online_wrapper_matches_offline_judge():
    name = "crossing_starboard"
    env = ColregInfoWrapper(gym.make(ENV_IDS[name]))
    pol = make_scripted("starboard_early")
    pol.reset(env)
    obs, info = env.reset(seed=3)
    first = info["colreg"]["encounters"]
    assert len(first) == 1 and first[0]["range"] <= 1500.0 + 1e-6   # latched at the start
    done, seen = False, set()
    while not done:
        obs, r, term, trunc, info = env.step(pol.act(obs))
        done = term or trunc
        for e in info["colreg"]["encounters"]:
            seen.add(e["situation"])
    assert seen == {"crossing_give_way"}               # latched, never re-evaluated
    online = info["colreg"]["verdicts"][0]
    assert info["colreg"]["compliance"] == 1.0
    plain = gym.make(ENV_IDS[name])
    offline = judge_episode(record_episode(plain, pol, seed=3))[0]
    assert math.isclose(online["colreg_score"], offline.colreg_score, abs_tol=1e-9)
    assert math.isclose(online["clearance"], offline.clearance, abs_tol=1e-9)
    assert online["situation"] == offline.situation


def test_wrapper_on_training_env_runs():
    env = ColregInfoWrapper(gym.make("colav/MovingObstacles-v0"), verdicts_every=50)
    obs, _ = env.reset(seed=0)
    for _ in range(100):
        obs, r, term, trunc, info = env.step(np.array([1.0, 0.0], np.float32))
        if term or trunc:
            break
    assert "encounters" in info["colreg"] and "verdicts" in info["colreg"]
    for v in info["colreg"]["verdicts"]:
        assert 0.0 <= v["colreg_score"] <= 1.0

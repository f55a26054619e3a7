"""colav benchmark --multi (colav.evaluation.benchmark_multi): self-play with one policy in
every seat, per-ship verdicts and pairwise outcomes."""

from __future__ import annotations

import csv
import json
import math

import pytest

pytest.importorskip("pettingzoo")

from colav.config import ConfigError  # noqa: E402
from colav.evaluation import benchmark_multi as bm  # noqa: E402


def test_pair_type_from_both_bridges():
    assert bm.pair_type("head_on", "head_on") == "head_on"
    assert bm.pair_type("crossing_give_way", "crossing_stand_on") == "crossing"
    assert bm.pair_type("crossing_stand_on", "crossing_give_way") == "crossing"
    assert bm.pair_type("overtaken", "overtaking") == "overtaking"
    assert bm.pair_type("none", "none") == "none"
    assert bm.pair_type("head_on", "crossing_stand_on") == "mismatch"
    assert bm.pair_type("crossing_give_way", "crossing_give_way") == "mismatch"
    assert all(bm.COUNTERPART[bm.COUNTERPART[s]] == s for s in bm.COUNTERPART)


def _ship(case, ep, ship, collision=0, compliance=1, score=1.0):
    return {"policy": "p", "suite": "imazu", "case": case, "heading": 0.0, "seed": ep,
            "ship": ship, "collision": collision, "reached_goal": 1 - collision,
            "compliance": compliance, "mean_score": score}


def _pair(case, ep, collision=0, sides=2, sep=100.0, agree=1, kind="head_on"):
    return {"policy": "p", "suite": "imazu", "case": case, "heading": 0.0, "episode": ep,
            "collision": collision, "compliant_sides": sides, "min_separation": sep,
            "roles_agree": agree, "pair_type": kind}


def test_summarise_by_hand():
    ships = [_ship("a", 0, "ship_0"), _ship("a", 0, "ship_1", compliance=0, score=0.5),
             _ship("a", 1, "ship_0", collision=1, compliance=0, score=math.nan),
             _ship("a", 1, "ship_1", collision=1, compliance=0, score=0.0)]
    pairs = [_pair("a", 0, sides=1, sep=300.0), _pair("a", 1, collision=1, sides=0, sep=0.0,
                                                      agree=0, kind="mismatch")]
    (s,) = bm.summarise(ships, pairs)
    assert (s["episodes"], s["ships"], s["pairs"]) == (2, 4, 2)
    assert s["episode_collision"] == 0.5 and s["ship_collision"] == 0.5
    assert (s["episode_collisions"], s["ship_collisions"], s["pair_collisions"]) == (1, 2, 1)
    assert s["ship_compliance"] == 0.25 and s["episode_compliance"] == 0.0
    assert s["mean_score"] == pytest.approx((1.0 + 0.5 + 0.0) / 3)  # NaN left out
    assert s["pair_collision"] == 0.5 and s["pair_both_compliant"] == 0.0
    assert s["pair_roles_agree"] == 0.5
    assert s["min_separation"] == 0.0 and s["median_pair_separation"] == 150.0
    for p, (sa, sb, ca, cb) in zip(pairs, [("head_on", "head_on", 1, 0),
                                           ("head_on", "crossing_stand_on", 0, 0)]):
        p.update(a_situation=sa, b_situation=sb, a_compliant=ca, b_compliant=cb,
                 a_hard_violation=1 - ca, b_hard_violation=0)
    sits = {r["situation"]: r for r in bm.situation_summary(pairs)}
    assert sits["head_on"]["verdicts"] == 3 and sits["head_on"]["compliant"] == 1 / 3
    assert sits["head_on"]["hard_violation"] == 1 / 3
    assert sits["crossing_stand_on"]["verdicts"] == 1
    by = {r["pair_type"]: r for r in bm.pair_summary(pairs)}
    assert by["head_on"]["sides_1"] == 1 and by["mismatch"]["collisions"] == 1
    md = bm.markdown([s], bm.pair_summary(pairs), bm.summarise(ships, pairs,
                                                             ("policy", "suite", "case")))
    assert "| p | imazu | 2 | 4 | 1 (50 %) | 2 (50 %) | 50 % | 25 % | 0 % | 0.50 | 0 % | 50 % |" \
        in md
    assert "| a | 2 | 50 % / 25 % / 0 % |" in md


def test_hold_course_head_on_collides_in_self_play():
    """Imazu 1 without variation: two ships on reciprocal courses through one meeting point;
    with no avoidance (hold_course on both) they must collide, both bridges see head-on."""
    r = bm.selfplay_episodes("hold_course", "imazu", "imazu-01", seeds=[0])
    assert [s["ship"] for s in r.ships] == ["ship_0", "ship_1"]
    assert all(s["collision"] == 1 and s["compliance"] == 0 for s in r.ships)
    (p,) = r.pairs
    assert p["collision"] == 1 and p["min_separation"] == 0.0
    assert (p["a_situation"], p["b_situation"]) == ("head_on", "head_on")
    assert p["pair_type"] == "head_on" and p["roles_agree"] == 1
    assert p["compliant_sides"] == 0


def test_shipped_agent_self_play_head_on_passes_port_to_port(tmp_path):
    res = bm.run_multi_benchmark(["qualitative"], ["imazu"], episodes=1, out=tmp_path,
                                 cases=["imazu-01"], exact=True)
    ships = list(csv.DictReader(open(res.files["ships"])))
    pairs = list(csv.DictReader(open(res.files["pairs"])))
    assert len(ships) == 2 and len(pairs) == 1
    p = pairs[0]
    assert p["collision"] == "0" and float(p["min_separation"]) > 50.0
    assert p["pair_type"] == "head_on"
    # the smallest clearance of each ship is its only pair's
    assert all(s["min_separation"] == p["min_separation"] for s in ships)
    ship_rows, pair_rows = bm.read_rows(tmp_path)  # read back: the same numbers
    assert bm.summarise(ship_rows, pair_rows)[0]["pairs"] == 1
    assert pair_rows[0]["min_separation"] == pytest.approx(float(p["min_separation"]))
    summary = json.loads(res.files["summary"].read_text())
    assert summary["summary"][0]["episodes"] == 1 and summary["summary"][0]["pairs"] == 1
    assert "Self-play" not in res.files["markdown"].read_text()  # the tables only
    cfg = json.loads(res.files["config"].read_text())
    assert cfg["exact"] is True and cfg["variation"] == {}


def test_plan_seeds_and_errors():
    units = bm.plan(["imazu", "random"], episodes=3, seed=10, cases=["imazu-05", "random-0002"])
    assert units == [("imazu", "imazu-05", (10, 11, 12)), ("random", "random-0002", (12,))]
    with pytest.raises(ConfigError, match="500 cases"):
        bm.plan(["random"], 501, 0)
    with pytest.raises(ConfigError, match="unknown suite 'nope'"):
        bm.plan(["nope"], 1, 0)
    with pytest.raises(ConfigError, match="scenario cases"):
        bm.plan(["thesis"], 1, 0)
    with pytest.raises(ConfigError, match="no case of imazu matches"):
        bm.plan(["imazu"], 1, 0, cases=["imazu-99"])


def test_cli_benchmark_multi(tmp_path, capsys):
    from colav.cli import main

    rc = main(["benchmark", "--multi", "--policy", "hold_course", "--suite", "imazu",
               "--cases", "imazu-01", "--episodes", "1", "--exact", "--out", str(tmp_path)])
    assert rc == 0
    out = capsys.readouterr().out
    assert "1 pair collision(s)" in out and "selfplay.md" in out
    assert (tmp_path / "pairs.csv").exists() and (tmp_path / "ships.csv").exists()
    rc = main(["benchmark", "--multi", "--suite", "thesis", "--out", str(tmp_path)])
    assert rc == 2 and "scenario cases" in capsys.readouterr().err

"""colav evaluate: tables, records and figures with the synthetic-traffic caveat."""

import csv
import json

import pytest

from colav.cli import main
from colav.evaluation.evaluate import evaluate
from colav.evaluation.records import EpisodeRecord
from colav.policies import LOSPolicy


def test_evaluate_writes_table_records_and_figure(tmp_path):
    pytest.importorskip("matplotlib")
    s = evaluate("los-path", "froan", episodes=1, out_dir=tmp_path, max_steps=150)
    text = (tmp_path / "episodes.csv").read_text()
    assert text.startswith("# synthetic traffic")
    rows = list(csv.DictReader(line for line in text.splitlines() if not line.startswith("#")))
    assert len(rows) == 1 and rows[0]["seed"] == "0"
    for key in ("success", "collision", "grounding", "progress", "mean_abs_cte"):
        assert key in rows[0]
    summ = json.loads((tmp_path / "summary.json").read_text())
    assert "synthetic" in summ["traffic_note"] and summ["episodes"] == 1
    rec = EpisodeRecord.load(tmp_path / "records" / "episode_0.npz")
    assert rec.meta["map"] == "froan" and rec.meta["synthetic_traffic"]
    png = tmp_path / "overview_froan_0.png"
    assert png.stat().st_size > 20000
    assert s["figures"] == [str(png)]


def test_grounding_is_reported(tmp_path):
    # the observation LOS with the 3 km look-ahead cuts across the Froan islets
    s = evaluate("los", "froan", episodes=1, out_dir=None, traffic=False, figures=False)
    r = s["rows"][0]
    assert r["collision"] and r["grounding"] and not r["success"]


def test_cli_evaluate(tmp_path, capsys):
    assert main(["evaluate", "--policy", "los-path", "--scenario", "goteborg_replay",
                 "--episodes", "1", "--out", str(tmp_path), "--no-figures",
                 "--max-steps", "50"]) == 0
    out = capsys.readouterr().out
    assert "goteborg_replay" in out and "real AIS replay" in out
    assert (tmp_path / "episodes.csv").exists()


def test_unknown_scenario():
    # unknown policies: tests/test_policies.py
    with pytest.raises(ValueError, match="unknown scenario"):
        evaluate("los", "atlantis", episodes=1)


def test_policy_object_gives_the_same_episodes_as_its_name():
    a = evaluate("los", "colav/MovingObstacles-v0", episodes=2, seed=5, out_dir=None,
                 figures=False, max_steps=120)
    b = evaluate(LOSPolicy(), "colav/MovingObstacles-v0", episodes=2, seed=5, out_dir=None,
                 figures=False, max_steps=120)
    keys = ("success", "collision", "progress", "mean_abs_cte")
    assert [[r[k] for k in keys] for r in a["rows"]] == [[r[k] for k in keys] for r in b["rows"]]
    assert b["policy"] == "LOSPolicy"

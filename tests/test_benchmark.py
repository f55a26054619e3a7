"""colav benchmark (colav.evaluation.benchmark, the CLI, the figure grid, the demo's Imazu
section): files and columns, Wilson intervals, --jobs invariance, --resume, outcomes of
hand-made cases, heading spread."""

from __future__ import annotations

import csv
import json
import math
import pickle
import shutil
from pathlib import Path

import pytest

from colav.config import ConfigError
from colav.evaluation import benchmark as bm
from colav.suites import case_env_kwargs, case_from_dict, find_case

ROOT = Path(__file__).resolve().parents[1]

# Imazu case 1 (head-on, Imazu 1987): own ship 000 deg, target 180 deg at the own speed, on a
# collision course. Built here, so the test does not depend on the shipped suite file.
HEAD_ON = case_from_dict({
    "suite": "imazu", "id": "imazu-01", "source": "hand-made after Imazu (1987) case 1",
    "expected_manoeuvre": "starboard",
    "targets": [{"course": 180.0, "speed_ratio": 1.0, "meet_time": 1.0}]})
# An island across the path and no ship: hold_course runs aground.
ISLAND = case_from_dict({
    "suite": "test", "id": "island", "source": "hand-made", "expected_manoeuvre": "none",
    "collision_course": False,
    "polygons": [[[800.0, -300.0], [800.0, 300.0], [1000.0, 300.0], [1000.0, -300.0]]]})

POLICIES = ["hold_course", "los"]
HEADINGS = (0.0, 90.0)


def _suites():
    return {"thesis": (find_case("thesis", "head_on"),), "imazu": (HEAD_ON,)}


def _run(out, jobs=1, **kw):
    args = {"policies": POLICIES, "suites": _suites(), "episodes": 2, "seed": 0, "jobs": jobs,
            "out": out, "headings": HEADINGS, "figures": False, "progress": False}
    args.update(kw)
    return bm.run_benchmark(**args)


def _rows(path):
    with open(path, newline="", encoding="utf-8") as fh:
        return list(csv.DictReader(fh))


@pytest.fixture(scope="module")
def serial(tmp_path_factory):
    """The tiny run with one process, figures on."""
    out = tmp_path_factory.mktemp("bench") / "serial"
    return _run(out, figures=True)


# -- Wilson interval ---------------------------------------------------------------------------
def test_wilson_interval_hand_worked():
    # z = 1.96, n = 10: z^2/n = 0.384146. 0/10: upper = 0.384146 / 1.384146 = 0.27753.
    lo, hi = bm.wilson_interval(0, 10)
    assert lo == 0.0 and hi == pytest.approx(0.27753, abs=1e-5)
    # 10/10 mirrors 0/10.
    lo, hi = bm.wilson_interval(10, 10)
    assert lo == pytest.approx(1 - 0.27753, abs=1e-5) and hi == 1.0
    # 5/10: centre 0.5, half = 1.959964/1.384146 * sqrt(0.025 + 3.841459/400) = 0.26341.
    lo, hi = bm.wilson_interval(5, 10)
    assert lo == pytest.approx(0.5 - 0.26341, abs=2e-5)
    assert hi == pytest.approx(0.5 + 0.26341, abs=2e-5)
    # docs/agents.md: 7 of 200 collisions, 95 % Wilson interval 1.7-7.0 %
    lo, hi = bm.wilson_interval(7, 200)
    assert (round(100 * lo, 1), round(100 * hi, 1)) == (1.7, 7.0)
    assert bm.wilson_interval(0, 0) == (0.0, 1.0)
    with pytest.raises(ValueError):
        bm.wilson_interval(11, 10)


# -- files, columns, values --------------------------------------------------------------------
def test_files_and_documented_columns(serial):
    out = serial.out
    for f in ("episodes.csv", "summary.json", "cases.json", "leaderboard.md",
              "benchmark_config.json"):
        assert (out / f).is_file(), f
    with open(out / "episodes.csv", newline="", encoding="utf-8") as fh:
        header = next(csv.reader(fh))
    assert header[:len(bm.BASE_COLUMNS)] == list(bm.BASE_COLUMNS)
    assert all(h.startswith("param_") for h in header[len(bm.BASE_COLUMNS):])
    rows = _rows(out / "episodes.csv")
    # 2 policies x 2 cases x 2 headings x 2 episodes, in the fixed order
    assert len(rows) == 16
    assert [(r["policy"], r["suite"], r["heading"], r["episode"]) for r in rows[:5]] == [
        ("hold_course", "thesis", "0.0", "0"), ("hold_course", "thesis", "0.0", "1"),
        ("hold_course", "thesis", "90.0", "0"), ("hold_course", "thesis", "90.0", "1"),
        ("hold_course", "imazu", "0.0", "0")]
    assert {r["seed"] for r in rows} == {"0", "1"}
    summary = json.loads((out / "summary.json").read_text())
    assert [(s["policy"], s["suite"]) for s in summary] == [
        (p, s) for p in POLICIES for s in ("thesis", "imazu")]
    for s in summary:
        assert s["episodes"] == 4
        for k in bm.RATES:
            assert 0.0 <= s[k] <= 1.0 and len(s[f"{k}_ci"]) == 2
        assert "mean_score" in s
    # every column and summary key is explained in docs/benchmark.md
    doc = (ROOT / "docs" / "benchmark.md").read_text(encoding="utf-8")
    for col in bm.BASE_COLUMNS:
        assert f"`{col}`" in doc, col
    assert "`<rate>_ci`" in doc and "`v_<flag>`" in doc
    for key in summary[0]:
        if not key.endswith("_ci") and not key.startswith("v_"):
            assert f"`{key}`" in doc, key
    assert serial.files["figures"] and all(Path(f).is_file() for f in serial.files["figures"])


def test_row_values_agree_with_their_definitions(serial):
    from colav.colregs.presets import get_preset

    r_nm = get_preset("colav").r_nm
    assert r_nm == pytest.approx(4 * 12.55)
    rows = _rows(serial.out / "episodes.csv")
    assert any(r["near_miss"] == "1" for r in rows)  # hold-course's thesis head-on passes close
    for r in rows:
        sep, col = float(r["min_separation"]), int(r["collision"])
        assert int(r["near_miss"]) == int(not col and sep < r_nm)
        assert float(r["min_separation_L"]) == pytest.approx(sep / 12.55, abs=1e-3)
        assert int(r["success"]) + col + int(r["timeout"]) <= 1
        if col:
            assert sep == 0.0 and r["v_collision"] == "1" and r["compliance"] == "0"
        assert float(r["path_ratio"]) == pytest.approx(
            float(r["sailed_distance"]) / float(r["path_length"]), abs=1e-3)
    summary = json.loads((serial.out / "summary.json").read_text())
    for s in summary:
        sub = [r for r in rows if (r["policy"], r["suite"]) == (s["policy"], s["suite"])]
        for k in bm.RATES:
            n_k = sum(int(r[k]) for r in sub)
            assert s[k] == pytest.approx(n_k / len(sub))
            assert s[f"{k}_ci"] == pytest.approx(list(bm.wilson_interval(n_k, len(sub))),
                                                 abs=1e-6)


def test_hold_course_collides_in_the_imazu_head_on_case(serial):
    rows = [r for r in _rows(serial.out / "episodes.csv")
            if r["suite"] == "imazu" and r["policy"] == "hold_course"]
    assert len(rows) == 4
    for r in rows:
        assert (r["collision"], r["success"], r["grounding"], r["near_miss"]) == (
            "1", "0", "0", "0")
        assert r["situations"] == "head_on" and float(r["min_separation"]) == 0.0
    case = [c for c in serial.cases if (c["policy"], c["suite"]) == ("hold_course", "imazu")]
    assert case[0]["collision"] == 1.0 and case[0]["success"] == 0.0
    board = (serial.out / "leaderboard.md").read_text()
    assert "## Per case: imazu" in board and "| imazu-01 | starboard | hold_course | 4 |" in board


def test_leaderboard_percentages():
    row = {"collision": 0.0, "collision_ci": list(bm.wilson_interval(0, 1100)),
           "success": 1.0, "success_ci": list(bm.wilson_interval(1100, 1100)),
           "timeout": 0.35, "timeout_ci": [0.2, 0.5]}
    # 0/1100: upper bound 3.8415 / (1100 + 3.8415) = 0.35 %
    assert bm._pct(row, "collision") == "0 % (0–0.3)"
    assert bm._pct(row, "success") == "100 % (99.7–100)"
    assert bm._pct(row, "timeout") == "35 % (20–50)"


def test_grounding_row():
    from colav.evaluation.batch_rollout import record_episodes

    (rec,) = record_episodes(case_env_kwargs(ISLAND), "hold_course", [0])
    row = bm.episode_row(rec, policy="hold_course", suite="test", case=ISLAND, heading=0.0,
                         episode=0)
    assert row["grounding"] and row["collision"] and not row["ship_collision"]
    assert not row["near_miss"] and not row["success"]
    assert row["min_separation"] == math.inf and row["judged"] == 0
    assert row["compliance"] and math.isnan(row["mean_score"])
    # ran straight into the island's face 800 m ahead: the bow (6.3 m ahead of the centre)
    # touches it after 793.7 m, seen at the end of that 1 s (10 m) step
    assert 793.7 <= row["sailed_distance"] <= 803.7


def test_min_separation_hand_worked_and_against_every_sample():
    import numpy as np

    from colav.colregs.cpa import hull_clearance
    from colav.evaluation.batch_rollout import record_episodes
    from colav.plotting.trajectories import track_record

    # Reciprocal courses 120 m apart: side by side the hulls (beams L/6: 2 m and 10 m) are
    # 120 - 1 - 5 = 114 m apart.
    t = np.arange(0.0, 101.0)
    own = np.column_stack([10.0 * t, 0.0 * t, 0.0 * t, 10.0 + 0.0 * t])
    tgt = np.column_stack([1000.0 - 10.0 * t, 120.0 + 0.0 * t, np.pi + 0.0 * t, 10.0 + 0.0 * t])
    rec = track_record(t, own, tgt, own_length=12.0, target_length=60.0)
    assert bm.min_separation(rec) == pytest.approx(114.0, abs=1e-9)
    # the culled computation equals the clearance at every sample (a crossing and a close
    # overtaking pass, two headings)
    cross = case_from_dict({"suite": "test", "id": "x", "source": "hand-made", "targets": [
        {"course": 270.0, "speed_ratio": 0.8, "meet_time": 1.0, "cpa_offset": 150.0},
        {"course": 180.0, "speed_ratio": 0.5, "meet_time": 1.4, "cpa_offset": -80.0}]})
    for h in (0.0, 33.0):
        for rec in record_episodes(case_env_kwargs(cross, h), "hold_course", [0]):
            full = min(float(np.min(hull_clearance(
                rec.own[:, :2], rec.own[:, 2], 12.55, 2.9, rec.ship_pos[:, j],
                rec.ship_heading[:, j], rec.ship_length[j], rec.ship_beam[j])))
                for j in range(2))
            assert 0.0 < full < 300.0
            assert bm.min_separation(rec) == full


def test_heading_spread_with_two_headings(serial):
    summary = serial.summary
    for s in summary:
        assert s["headings"] == list(HEADINGS)
        assert set(s["heading_spread"]) == set(bm.RATES)
        assert all(v == 0.0 for v in s["heading_spread"].values())  # rotation changes nothing
    assert "## Heading spread" in (serial.out / "leaderboard.md").read_text()
    rows = _rows(serial.out / "episodes.csv")
    by = {(r["policy"], r["case"], r["episode"], r["heading"]): r for r in rows}
    for (p, c, e, h), r in by.items():
        if h == "90.0":
            r0 = by[(p, c, e, "0.0")]
            assert (r["collision"], r["success"]) == (r0["collision"], r0["success"])
            assert float(r["min_separation"]) == pytest.approx(float(r0["min_separation"]),
                                                               abs=0.5)
    one = _run(serial.out.parent / "one", headings=(0.0,), policies=["hold_course"],
               suites={"imazu": (HEAD_ON,)}, episodes=1)
    assert one.summary[0]["heading_spread"] == {}
    assert "Heading spread" not in (one.out / "leaderboard.md").read_text()


# -- determinism: jobs, resume -----------------------------------------------------------------
def test_jobs_1_and_2_give_the_same_files(serial, tmp_path):
    par = _run(tmp_path / "par", jobs=2, figures=True)
    for f in ("episodes.csv", "summary.json", "cases.json", "leaderboard.md"):
        assert (par.out / f).read_bytes() == (serial.out / f).read_bytes(), f


def test_resume_reruns_only_the_missing_unit(serial, tmp_path, monkeypatch):
    out = tmp_path / "resumed"
    shutil.copytree(serial.out, out)
    rows = _rows(out / "episodes.csv")
    last = (rows[-1]["policy"], rows[-1]["suite"], rows[-1]["case"], rows[-1]["heading"])
    keep = [r for r in rows if (r["policy"], r["suite"], r["case"], r["heading"]) != last]
    assert len(keep) == len(rows) - 2
    with open(out / "episodes.csv", "w", newline="", encoding="utf-8") as fh:
        wr = csv.DictWriter(fh, fieldnames=list(rows[0]))
        wr.writeheader()
        wr.writerows(keep)
        fh.write("los,agent")  # a torn line, as a kill in the middle of a write leaves it
    for f in ("summary.json", "cases.json", "leaderboard.md"):
        (out / f).unlink()
    calls = []
    real = bm._run_unit

    def counting(unit, preset="colav"):
        calls.append(unit.key)
        return real(unit, preset)

    monkeypatch.setattr(bm, "_run_unit", counting)
    res = _run(out, resume=True, figures=True)
    assert calls == [last] and res.units_run == 1 and res.units_skipped == 7
    for f in ("episodes.csv", "summary.json", "cases.json", "leaderboard.md"):
        assert (out / f).read_bytes() == (serial.out / f).read_bytes(), f
    # a finished run resumed runs nothing
    calls.clear()
    _run(out, resume=True)
    assert calls == []


def test_resume_with_another_config_is_an_error(serial, tmp_path):
    out = tmp_path / "changed"
    shutil.copytree(serial.out, out)
    with pytest.raises(ConfigError, match=r"episodes: 2 -> 3"):
        _run(out, resume=True, episodes=3)
    with pytest.raises(ConfigError, match=r"headings"):
        _run(out, resume=True, headings=(0.0,))


# -- planning ----------------------------------------------------------------------------------
def test_plan_units_seeds_variation_and_random_cases():
    cases = {"thesis": (find_case("thesis", "head_on"),), "imazu": (HEAD_ON,),
             "random": (HEAD_ON, ISLAND)}
    units, fig_h, notes = bm.plan_units(["hold_course"], cases, episodes=3, seed=10,
                                        headings=(45.0, 0.0))
    assert len(units) == 2 * (1 + 1 + 2)
    assert fig_h == 0.0 and notes == []
    th = [u for u in units if u.suite == "thesis"]
    assert [u.heading for u in th] == [45.0, 0.0] and th[0].seeds == (10, 11, 12)
    assert [u.keep_record for u in th] == [False, True]
    assert th[0].env_kwargs["scenario_options"] == {"path_angle": 45.0}  # its own +-5 deg
    im = [u for u in units if u.suite == "imazu"]
    opts = im[0].env_kwargs["scenario"].config
    assert (opts.course_variation, opts.range_variation, opts.heading) == (2.0, 0.25, 45.0)
    # the random suite: one episode per case, seed + case index, no variation
    rnd = [u for u in units if u.suite == "random" and u.heading == 0.0]
    assert [(u.episodes, u.seeds) for u in rnd] == [((0,), (10,)), ((0,), (11,))]
    assert rnd[0].env_kwargs["scenario"].config.course_variation == 0.0
    assert bm.case_variation(find_case("thesis", "head_on"), exact=True) == {
        "bearing_variation": 0.0, "course_variation": 0.0}
    assert bm.case_variation(HEAD_ON, exact=True) == {}
    # an imported case's env carries its CaseScenario object: it must pickle (--jobs)
    back = pickle.loads(pickle.dumps(im[0].env_kwargs))
    assert back["scenario"].case == HEAD_ON


def test_coastal_runs_at_every_heading():
    """The real coastlines rotate with the scene (colav.suites.rotate) like every suite."""
    from colav.suites import load_suite

    cases = {"coastal": load_suite("coastal")[:1]}
    units, _, notes = bm.plan_units(["hold_course"], cases, 1, 0, (0.0, 90.0))
    assert [u.heading for u in units] == [0.0, 90.0] and not notes


def test_bad_arguments_are_clear_errors(tmp_path):
    with pytest.raises(ConfigError, match="unknown suite 'nope'"):
        bm.run_benchmark(["hold_course"], "nope", out=tmp_path)
    with pytest.raises(ConfigError, match="--cases: no case 'zz'"):
        bm.run_benchmark(["hold_course"], _suites(), cases="zz", out=tmp_path)
    with pytest.raises(ValueError, match="unknown policy"):
        bm.run_benchmark(["no_such_policy"], _suites(), out=tmp_path)


# -- the CLI -----------------------------------------------------------------------------------
def test_cli_help_lists_every_suite_and_option(capsys):
    from colav.cli import main
    from colav.suites import SUITES

    with pytest.raises(SystemExit):
        main(["benchmark", "--help"])
    text = capsys.readouterr().out
    for s in SUITES:
        assert f"\n  {s} " in text
    for opt in ("--policy", "--suite", "--episodes", "--seed", "--jobs", "--out", "--heading",
                "--resume", "--no-figures", "--exact", "--cases"):
        assert opt in text


def test_cli_run(tmp_path, capsys):
    from colav.cli import main

    out = tmp_path / "cli"
    rc = main(["benchmark", "--policy", "hold_course", "--suite", "thesis", "--cases",
               "head_on", "--episodes", "1", "--exact", "--heading", "0,180", "--no-figures",
               "--out", str(out)])
    assert rc == 0
    rows = _rows(out / "episodes.csv")
    assert [(r["case"], r["heading"]) for r in rows] == [("head_on", "0.0"), ("head_on",
                                                                                "180.0")]
    # --exact: the source geometry, bearing 0 and course 180 exactly
    assert {float(r["param_bearing"]) for r in rows} == {0.0}
    assert "wrote" in capsys.readouterr().out
    assert main(["benchmark", "--policy", "hold_course", "--suite", "thesis", "--cases",
                 "head_on", "--episodes", "2", "--resume", "--no-figures",
                 "--out", str(out)]) == 2


# -- the demo's Imazu section ------------------------------------------------------------------
def test_demo_imazu_section(tmp_path):
    from colav.demo import imazu_section

    lines = imazu_section(tmp_path, ["hold_course"], cases=[HEAD_ON])
    text = "\n".join(lines)
    assert "## Imazu cases" in text
    assert "| imazu-01 | starboard | hold_course | collision | 0 | 0.00 | no |" in text
    figs = [ln.split("](")[1].rstrip(")") for ln in lines if ln.startswith("![")]
    assert figs and all((tmp_path / f).is_file() for f in figs)

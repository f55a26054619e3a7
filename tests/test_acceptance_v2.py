"""colav accept (colav.evaluation.acceptance_v2): the CTE metric on a hand-made record, every
bar at and around its threshold, the heading-spread and SB-MPC rows, the selection key, the
disjoint acceptance / validation sets, the CLI and a quick run of a tiny part (+ resume)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from colav.config import ConfigError
from colav.evaluation import acceptance_v2 as av
from colav.evaluation import benchmark as bm


# -- the CTE metric ----------------------------------------------------------------------------
def _record(cte, seed=0):
    from colav.evaluation.records import EpisodeRecord

    n = len(cte)
    own = np.zeros((n, 6))
    own[:, 0] = 10.0 * np.arange(n)  # 10 m/s north along x
    own[:, 1] = cte
    own[:, 3] = 10.0
    return EpisodeRecord(
        t=np.arange(n, dtype=float), own=own, actions=np.zeros((n - 1, 2)),
        rewards=np.zeros(n - 1), cte=np.asarray(cte, float), progress=np.linspace(0, 1, n),
        ship_pos=np.zeros((n, 0, 2)), ship_vel=np.zeros((n, 0, 2)),
        ship_heading=np.zeros((n, 0)), ship_length=np.zeros(0), ship_beam=np.zeros(0),
        path=np.array([[0.0, 0.0], [10.0 * (n - 1), 0.0]]), circles=np.zeros((0, 3)),
        meta={"seed": seed, "outcome": {"collision": False, "reached_goal": True,
                                        "truncated": False, "steps": n - 1}})


def test_cte_columns_from_a_hand_made_record():
    from colav.suites import load_suite

    case = load_suite("empty")[0]
    # the own ship 10 m to starboard of the path, one sample 30 m to port, t = 0 on the path
    r1 = bm.episode_row(_record([0.0, 10.0, 10.0, -30.0, 10.0]), policy="p", suite="empty",
                        case=case, heading=0.0, episode=0)
    assert r1["mean_abs_cte"] == pytest.approx(12.0)  # (0 + 10 + 10 + 30 + 10) / 5
    assert r1["max_abs_cte"] == pytest.approx(30.0)
    r2 = bm.episode_row(_record([20.0, 20.0, 20.0], seed=1), policy="p", suite="empty",
                        case=case, heading=0.0, episode=1)
    rows = [{k: bm.cell(v) for k, v in r.items()} for r in (r1, r2)]
    agg = bm.aggregate(rows)
    assert agg["cte_mean"] == pytest.approx(16.0)  # mean of the episode means 12 and 20
    assert agg["cte_max"] == pytest.approx(30.0)
    m = av.part_measures([dict(r1, case="straight"), dict(r2, case="straight")], "empty")
    bars = {b["id"]: b for b in av.bars_of({"empty": m})}
    assert bars["empty_cte_mean"]["value"] == pytest.approx(16.0)
    assert bars["empty_cte_mean"]["status"] == "FAIL"  # > 15 m
    assert bars["empty_cte_max"]["status"] == "PASS"  # 30 <= 60 m


# -- the bars ----------------------------------------------------------------------------------
def _rows(n, **bad):
    """n episodes, all good, the first ``bad[key]`` of them bad in ``key``."""
    rows = []
    for i in range(n):
        r = {"seed": i, "case": "c", "suite": "s", "success": True, "collision": False,
             "grounding": False, "compliance": True, "thesis_pass": True}
        for k, m in bad.items():
            if i < m:
                r[k] = not r[k]
        rows.append(r)
    return rows


# (bar id, part, group, field, n, bad count at the threshold) -- one more bad episode fails
AT_THRESHOLD = [
    ("training_success", "training", None, "success", 500, 10),  # 490/500 = 98 %
    ("training_collision", "training", None, "collision", 500, 5),  # 5/500 = 1 %
    ("thesis_head_on", "thesis", "head_on", "thesis_pass", 100, 1),  # 99 %
    ("give_way_compliance", "give_way", None, "compliance", 100, 10),  # 90 %
    ("imazu_collision", "imazu_dnv", "imazu", "collision", 400, 4),  # 1 %
    ("dnv_compliance", "imazu_dnv", "dnv", "compliance", 100, 10),  # 90 %
    ("random_collision", "random", None, "collision", 500, 10),  # 2 %
    ("random_compliance", "random", None, "compliance", 500, 75),  # 85 %
    ("coastal_froan_success", "coastal", "froan", "success", 100, 5),  # 95 %
    ("coastal_froan_grounding", "coastal", "froan", "grounding", 100, 2),  # 2 %
]


@pytest.mark.parametrize("bid,part,group,key,n,bad", AT_THRESHOLD)
def test_each_bar_passes_at_its_threshold_and_fails_one_episode_beyond(bid, part, group, key,
                                                                      n, bad):
    for m, want in ((bad - 1, "PASS"), (bad, "PASS"), (bad + 1, "FAIL")):
        rows = _rows(n, **{key: m})
        if group is not None:
            for r in rows:
                r["case" if part != "imazu_dnv" else "suite"] = group
        meas = {part: av.part_measures(rows, part)}
        b = {x["id"]: x for x in av.bars_of(meas)}[bid]
        assert b["status"] == want, (bid, m, b["value"])
        assert b["k"] == (m if key in ("collision", "grounding") else n - m)
        lo, hi = b["ci"]
        assert lo <= b["value"] <= hi


def test_cte_bars_at_threshold():
    for mean, mx, want in ((15.0, 60.0, ("PASS", "PASS")), (15.01, 60.01, ("FAIL", "FAIL")),
                           (14.9, 61.0, ("PASS", "FAIL"))):
        m = {"empty": {"all": {**av.part_measures(_rows(2), "training")["all"],
                               "cte_mean": {"value": mean}, "cte_max": {"value": mx}}}}
        b = {x["id"]: x["status"] for x in av.bars_of(m)}
        assert (b["empty_cte_mean"], b["empty_cte_max"]) == want


def test_bar_status_and_wilson():
    assert av.bar_status(0.98, ">=", 0.98) == "PASS"
    assert av.bar_status(489 / 500, ">=", 0.98) == "FAIL"
    assert av.bar_status(None, "<=", 0.01) == "FAIL"
    assert av.bar_status(float("nan"), "<=", 0.01) == "FAIL"
    with pytest.raises(ValueError):
        av.bar_status(0.5, ">", 0.5)
    r = av.rate(_rows(500, collision=5), "collision")
    assert (r["k"], r["n"]) == (5, 500)
    assert r["ci"] == pytest.approx(list(bm.wilson_interval(5, 500)))


def test_heading_spread_bar():
    def per(values):
        return {h: {"training": av.part_measures(_rows(100, success=100 - v), "training")}
                for h, v in values.items()}

    ok = {b["id"]: b for b in av.spread_bars(per({0.0: 100, 45.0: 97, 90.0: 99}))}
    assert ok["spread_training_success"]["value"] == pytest.approx(0.03)
    assert ok["spread_training_success"]["status"] == "PASS"
    bad = {b["id"]: b for b in av.spread_bars(per({0.0: 100, 45.0: 96}))}
    assert bad["spread_training_success"]["status"] == "FAIL"
    assert "spread_training_collision" in bad  # every rate bar has its spread


def test_sbmpc_comparison():
    def m(comp, coll, n=100):
        return {"compliance": av.rate(_rows(n, compliance=n - comp), "compliance"),
                "collision": av.rate(_rows(n, collision=coll), "collision")}

    assert av.compare_status(m(95, 0), m(90, 0)) == "beaten"
    assert av.compare_status(m(95, 1), m(90, 0)) == "gap"  # more collisions
    assert av.compare_status(m(90, 0), m(90, 0)) == "gap"  # not beaten
    assert av.compare_status(m(100, 0), m(100, 1)) == "equal"  # nothing to beat
    meas = {"random": {"all": m(80, 2)}}
    b = av.compare_bars(meas, {"random": {"all": m(85, 2)}})[0]
    assert b["status"] == "FAIL" and b["value"] == pytest.approx(-0.05)


def test_selection_key_orders_by_bars_then_collisions():
    def res(passed, coll, comp=0.9, cte=5.0, which="validation"):
        bars = [{"id": f"x{i}", "status": "PASS"} for i in range(passed)]
        bars += [{"id": "random_collision", "status": "FAIL", "k": coll, "value": coll / 500},
                 {"id": "random_compliance", "status": "FAIL", "value": comp},
                 {"id": "empty_cte_mean", "status": "FAIL", "value": cte}]
        return {"set": which, "bars": bars}

    ranked = sorted([res(10, 3), res(11, 9), res(10, 1), res(10, 1, comp=0.95)],
                    key=av.selection_key, reverse=True)
    assert [(sum(b["status"] == "PASS" for b in r["bars"]), r["bars"][-3]["k"],
             r["bars"][-2]["value"]) for r in ranked] == [(11, 9, 0.9), (10, 1, 0.95),
                                                          (10, 1, 0.9), (10, 3, 0.9)]
    with pytest.raises(ConfigError, match="validation"):
        av.selection_key(res(1, 0, which="acceptance"))


# -- the two sets ------------------------------------------------------------------------------
def _episodes(tasks):
    """(part, case or group, seed) of every episode a plan runs, and its random indices."""
    eps, idx = set(), set()
    for t in tasks:
        if t.part == "random":
            idx |= set(t.cases)
            eps |= {("random", t.seed + k) for k in range(t.episodes)}
        else:
            eps |= {(t.part, t.seed + k) for k in range(t.episodes)}
    return eps, idx


@pytest.mark.parametrize("quick", [False, True])
def test_acceptance_and_validation_sets_are_disjoint(quick):
    a = av.plan("qualitative", "acceptance", quick)
    v = av.plan("qualitative", "validation", quick)
    ea, ia = _episodes(a)
    ev, iv = _episodes(v)
    assert ea and ev and not ea & ev  # no episode seed shared, in any part
    assert ia and iv and not ia & iv  # no random case shared
    assert not {t.heading for t in a} & {t.heading for t in v}
    seeds = [s for _, s in ea | ev]
    assert min(seeds) > 2_000_599  # above training, the [2.4] acceptance and session-5 probes
    if not quick:  # the counts
        assert len([e for e in ea if e[0] == "random"]) == 500
        assert {t.heading for t in a} == {45.0 * k for k in range(8)}
        assert len({t.heading for t in v}) == 8
        assert sorted(ia) == list(range(500)) and sorted(iv) == list(range(500, 1000))


def test_plan_counts_and_comparison():
    tasks = av.plan("qualitative", "acceptance")
    main = [t for t in tasks if t.policy == "qualitative" and not t.spread]

    def n(part, tasks=main):
        return sum(t.episodes * (len(t.cases) if t.part == "imazu_dnv" else 1)
                   for t in tasks if t.part == part)

    assert (n("training"), n("empty"), n("thesis"), n("give_way"), n("imazu_dnv"),
            n("random"), n("coastal")) == (500, 100, 500, 100, 20 * 77, 500, 150)
    sb = [t for t in tasks if t.policy == "sbmpc"]
    assert {t.part for t in sb} == set(av.PARTS) - {"empty"} and not any(t.spread for t in sb)
    assert [t.id for t in tasks] == [t.id for t in av.plan("qualitative", "acceptance")]
    assert len({t.id for t in tasks}) == len(tasks)
    with pytest.raises(ConfigError, match="part"):
        av.plan("qualitative", "acceptance", parts=("nope",))


# -- the CLI and a run -------------------------------------------------------------------------
def test_cli_help(capsys):
    from colav.cli import main

    with pytest.raises(SystemExit) as e:
        main(["accept", "--help"])
    assert e.value.code == 0
    text = capsys.readouterr().out
    assert "--validation" in text and "--quick" in text and "--resume" in text
    assert "5,000,000" in text and "6,000,000" in text


def test_quick_run_of_the_empty_part_and_resume(tmp_path):
    res = av.run_acceptance_v2("los-path", out=tmp_path, validation=True, quick=True,
                               parts=("empty",), compare=None, progress=False)
    bars = {b["id"]: b for b in res["bars"]}
    assert set(bars) == {"empty_cte_mean", "empty_cte_max"}
    assert bars["empty_cte_mean"]["status"] == bars["empty_cte_max"]["status"] == "PASS"
    # the bar values are the task rows' (2 episodes per case at the main heading 22.5 deg)
    rows = []
    for f in (tmp_path / "tasks").glob("*.json"):
        d = json.loads(f.read_text())
        if d["task"]["heading"] == 22.5:
            rows += d["rows"]
    assert len(rows) == 4 and {r["seed"] for r in rows} == {6_000_000, 6_000_001}
    assert bars["empty_cte_max"]["value"] == pytest.approx(max(r["max_abs_cte"] for r in rows))
    cfg = json.loads((tmp_path / "accept_config.json").read_text())
    assert cfg["set"] == "validation" and cfg["seed"] == av.VALIDATION_SEED
    assert "PASS" in (tmp_path / "results.md").read_text()
    again = av.run_acceptance_v2("los-path", out=tmp_path, validation=True, quick=True,
                                 parts=("empty",), compare=None, progress=False, resume=True)
    assert again["tasks_run"] == 0 and again["bars"] == res["bars"]
    with pytest.raises(ConfigError, match="resume"):
        av.run_acceptance_v2("los-path", out=tmp_path, validation=False, quick=True,
                             parts=("empty",), compare=None, progress=False, resume=True)


def test_quick_give_way_part_with_the_sbmpc_row(tmp_path):
    res = av.run_acceptance_v2("hold_course", out=tmp_path, quick=True, parts=("give_way",),
                               progress=False, jobs=1)
    bars = {b["id"]: b for b in res["bars"]}
    assert set(bars) == {"give_way_compliance", "spread_give_way_compliance", "sbmpc_give_way"}
    g = bars["give_way_compliance"]
    assert g["n"] == 4 and g["status"] == av.bar_status(g["value"], ">=", 0.90)
    s = bars["sbmpc_give_way"]
    assert s["sbmpc"]["compliance"]["n"] == 4
    assert s["value"] == pytest.approx(g["value"] - s["sbmpc"]["compliance"]["value"])
    assert s["comparison"] == av.compare_status(res["measures"]["give_way"]["all"],
                                                res["compare_measures"]["give_way"]["all"])
    # the acceptance set: seeds from 5,000,000 at heading 0 (main) and 180 (quick spread)
    seeds = {r["seed"] for f in (tmp_path / "tasks").glob("*.json")
             for r in json.loads(f.read_text())["rows"]}
    assert seeds == {5_000_000 + k for k in range(4)}

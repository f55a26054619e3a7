"""Geometry of the independent COLREG validation set (tests/data/colreg_validation.json).

The validation set is a second, independently labelled case library in the format of
``tests/data/colreg_cases.json`` (same generator: ``tests/colreg_library.py``). These tests only
check that the cases are what their plans and labels claim: initial ranges, the intended
no-action CPA, manoeuvre onsets, scale, and that the hard-flag labels match the outcome measured
on the generated tracks. They make no assertion about the judge: its agreement with the set is
reported by ``lib.evaluate("colav", cases=CASES)``.
"""

from __future__ import annotations

import math
from collections import Counter
from pathlib import Path

import numpy as np
import pytest

import colreg_library as lib

PATH = Path(__file__).resolve().parent / "data" / "colreg_validation.json"
CASES = lib.load_cases(PATH)


def _fail(msgs: list[str], what: str, limit: int = 60) -> None:
    if msgs:
        more = f"\n... and {len(msgs) - limit} more" if len(msgs) > limit else ""
        pytest.fail(f"{what}: {len(msgs)}\n" + "\n".join(msgs[:limit]) + more)


def _plans(case):
    return [("own", case["own"]["plan"])] + [(k, t["plan"]) for k, t in enumerate(case["targets"])]


def test_validation_contents_and_format():
    ids = [c["id"] for c in CASES]
    assert len(ids) >= 30 and len(ids) == len(set(ids)), Counter(ids).most_common(3)
    assert all(i.startswith("V") for i in ids)
    n_targets = Counter(len(c["targets"]) for c in CASES)
    assert n_targets[2] >= 2 and n_targets[3] >= 1, n_targets
    problems = []
    for c in CASES:
        if c["threshold_sensitive"] != bool(c["threshold_note"].strip()):
            problems.append(f"{c['id']}: threshold_sensitive / threshold_note mismatch")
        for key in ("expected", "mirrored"):
            e = c[key]
            if len(e["targets"]) != len(c["targets"]):
                problems.append(f"{c['id']} {key}: {len(e['targets'])} labels, "
                                f"{len(c['targets'])} targets")
            if e["episode_compliant"] != all(t["compliant"] for t in e["targets"]):
                problems.append(f"{c['id']} {key}: episode verdict != all targets compliant")
            if "Rule" not in e["rationale"]:
                problems.append(f"{c['id']} {key}: rationale cites no rule")
            for t in e["targets"]:
                if t["situation"] not in lib.SITUATIONS:
                    problems.append(f"{c['id']} {key}: situation {t['situation']!r}")
                if set(t["flags"]) != set(lib.FLAGS):
                    problems.append(f"{c['id']} {key}: flags {sorted(t['flags'])}")
                if t["compliant"] and any(t["flags"].values()):
                    problems.append(f"{c['id']} {key}: compliant with a hard flag")
                if t["flags"]["collision"] and not t["flags"]["near_miss"]:
                    problems.append(f"{c['id']} {key}: collision without near_miss")
        for k, (b, m) in enumerate(zip(c["expected"]["targets"], c["mirrored"]["targets"],
                                       strict=True)):
            if m["situation"] != lib.MIRROR_SITUATION.get(b["situation"], b["situation"]):
                problems.append(f"{c['id']} T{k}: mirrored situation {m['situation']}")
            for f in ("collision", "near_miss"):
                if m["flags"][f] != b["flags"][f]:
                    problems.append(f"{c['id']} T{k}: mirror changes {f}")
    _fail(problems, "malformed validation cases")


def test_validation_scale_and_initial_ranges():
    bad = []
    for c in CASES:
        for v in lib.variant_names():
            sc = lib.scene_of(c, v)
            if not (math.isclose(sc.own_length, lib.OWN_LENGTH) and 6.0 <= sc.own[0, 3] <= 12.0):
                bad.append(f"{c['id']}/{v}: own {sc.own_length} m, {sc.own[0, 3]} m/s")
            for k in range(sc.targets.shape[1]):
                g = lib.initial_geometry(sc, k)
                if not 2500.0 <= g["range"] <= 3300.0:
                    bad.append(f"{c['id']}/{v} T{k}: initial range {g['range']:.0f} m")
                if not 3.0 <= g["target_speed"] <= 15.0:
                    bad.append(f"{c['id']}/{v} T{k}: speed {g['target_speed']:.2f} m/s")
                if not 30.0 <= sc.target_lengths[k] <= 300.0:
                    bad.append(f"{c['id']}/{v} T{k}: length {sc.target_lengths[k]} m")
    _fail(bad, "out-of-scale validation cases")


def test_validation_no_action_cpa_as_intended():
    bad = []
    for c in CASES:
        sc = lib.scene_of(c, "r000")
        for k, tg in enumerate(c["targets"]):
            lo, hi = tg["intended"]["no_action_cpa"]
            tc, dc = lib.no_action_cpa(sc, k)
            if not lo <= dc <= hi:
                bad.append(f"{c['id']} T{k}: no-action CPA {dc:.1f} m not in [{lo}, {hi}]")
            if tc <= 0 and dc < 1000.0:
                bad.append(f"{c['id']} T{k}: the risk CPA lies in the past")
            # Rotations and the mirror keep the no-action CPA.
            for v in ("r200", "m075"):
                _, dv = lib.no_action_cpa(lib.scene_of(c, v), k)
                if abs(dv - dc) > 1e-6:
                    bad.append(f"{c['id']} T{k} {v}: no-action CPA {dv:.3f} != {dc:.3f}")
    _fail(bad, "placements that miss their intent")


def test_validation_onsets_timing_and_magnitude():
    bad = []
    for c in CASES:
        sc = lib.scene_of(c, "r000")
        for ship, plan in _plans(c):
            for a in plan:
                ev = [e for e in sc.events if e["ship"] == ship and e["action"] == a]
                if len(ev) != 1:
                    bad.append(f"{c['id']} {ship}: action fired {len(ev)} times")
                    continue
                ref = a["when"]["range_to"]
                r = ev[0]["ranges"][0 if ref == "own" else int(ref) + 1]
                below = a["when"]["below"]
                if not below - 30.0 <= r <= below:
                    bad.append(f"{c['id']} {ship}: onset at {r:.0f} m, planned {below} m")
                if a["timing"] == "early" and not 1500.0 <= r <= 2500.0:
                    bad.append(f"{c['id']} {ship}: 'early' onset at {r:.0f} m")
                if a["timing"] == "late" and not r < 1000.0:
                    bad.append(f"{c['id']} {ship}: 'late' onset at {r:.0f} m")
                if a["do"] == "turn":
                    if a["magnitude"] == "apparent" and abs(a["by"]) < 30:
                        bad.append(f"{c['id']} {ship}: 'apparent' turn of {a['by']} deg")
                    if a["magnitude"] == "not_apparent" and not 10 <= abs(a["by"]) <= 15:
                        bad.append(f"{c['id']} {ship}: 'not apparent' turn of {a['by']} deg")
                    if not 1.0 <= a["rate"] <= 3.0:
                        bad.append(f"{c['id']} {ship}: turn rate {a['rate']} deg/s")
                elif a["magnitude"] == "apparent" and 0.5 < a["to_factor"] < 1.5:
                    bad.append(f"{c['id']} {ship}: 'apparent' speed factor {a['to_factor']}")
    _fail(bad, "manoeuvres that do not follow their plan")


def test_validation_tracks_smooth_and_resume_course():
    bad = []
    for c in CASES:
        sc = lib.scene_of(c, "r000")
        for name, tr in [("own", sc.own)] + [(f"T{k}", sc.targets[:, k])
                                             for k in range(sc.targets.shape[1])]:
            rate = np.degrees(np.abs(np.diff(np.unwrap(tr[:, 2]))))
            if rate.max() > 3.0 + 1e-9:
                bad.append(f"{c['id']} {name}: course rate {rate.max():.2f} deg/s")
            d_end = abs(lib.wrap180(math.degrees(tr[-1, 2] - tr[0, 2])))
            if d_end > 1e-6 or abs(tr[-1, 3] - tr[0, 3]) > 1e-6:
                bad.append(f"{c['id']} {name}: ends {d_end:.1f} deg / "
                           f"{tr[-1, 3] - tr[0, 3]:+.2f} m/s off its initial course/speed")
    _fail(bad, "tracks that are not smooth or do not resume their course")


def test_validation_flags_match_measured_outcome():
    """The hard-flag labels (plain and hand-written mirror) against the library's own
    measurement of the generated tracks; no judge involved."""
    bad = []
    for case_id, v, sc, exp in lib.iter_library(CASES):
        if v not in ("r000", "m000", "r290", "m200"):
            continue
        case = next(c for c in CASES if c["id"] == case_id)
        own_turns = [a["by"] * (-1 if v[0] == "m" else 1) for a in case["own"]["plan"]
                     if a["do"] == "turn"]
        for k, t in enumerate(exp["targets"]):
            o = lib.outcome(sc, k)
            fl, sit, tag = t["flags"], t["situation"], f"{case_id}/{v} T{k}"
            col = o["clearance"] <= 0.0
            if fl["collision"] != col:
                bad.append(f"{tag}: collision {fl['collision']}, clearance {o['clearance']:.1f}")
            if fl["near_miss"] != (o["clearance"] < 50.0):
                bad.append(f"{tag}: near_miss {fl['near_miss']}, clearance {o['clearance']:.1f}")
            sts = sit == "head_on" and not col and o["passing_side"] == "starboard"
            if fl["starboard_to_starboard"] != sts:
                bad.append(f"{tag}: starboard_to_starboard {fl['starboard_to_starboard']}, "
                           f"passed on {o['passing_side']}")
            ahead = sit == "crossing_give_way" and not col and o["crossed"] == "ahead"
            if fl["crossed_ahead"] != ahead:
                bad.append(f"{tag}: crossed_ahead {fl['crossed_ahead']}, crossed {o['crossed']}")
            if fl["stand_on_port_turn"] and not (sit == "crossing_stand_on"
                                                 and any(b < 0 for b in own_turns)):
                bad.append(f"{tag}: stand_on_port_turn without a stand-on port turn")
            if sit != "none" and t["compliant"] and o["clearance"] < 200.0:
                bad.append(f"{tag}: compliant but only {o['clearance']:.0f} m clear")
            if not case["threshold_sensitive"] and (0.0 < o["clearance"] < 3.0
                                                    or 40.0 < o["clearance"] < 65.0):
                bad.append(f"{tag}: clearance {o['clearance']:.1f} m near a flag limit")
    _fail(bad, "flag labels that contradict the measured geometry")

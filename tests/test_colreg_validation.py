"""Geometry of the independent COLREG validation set (tests/data/colreg_validation.json).

The validation set is a second, independently labelled case library in the format of
``tests/data/colreg_cases.json`` (same generator: ``tests/colreg_library.py``). These tests only
check that the cases are what their plans and labels claim: initial ranges, the intended
no-action CPA, manoeuvre onsets, scale, and that the hard-flag and situation labels match the
outcome measured on the generated tracks and the rule text. They make no assertion about the
judge: its agreement with the set is reported by ``lib.evaluate("colav", cases=CASES)``. The
checks are those of the library's geometry tests (``colreg_library.*_problems``), with this
set's wider scale and its speed-ups.
"""

from __future__ import annotations

from pathlib import Path

import colreg_library as lib
from colreg_library import _fail

PATH = Path(__file__).resolve().parent / "data" / "colreg_validation.json"
CASES = lib.load_cases(PATH)
SCALE = {"own_speed": (6.0, 12.0), "target_speed": (3.0, 15.0), "target_length": (30.0, 300.0)}
"""The set's scale: targets 30-300 m at 3-15 m/s, the own ship (12.55 m) at 6-12 m/s; checked
in all 8 variants."""
SPEED_UP_APPARENT_FROM = 1.5
"""An ``apparent`` speed change is to half the speed or less, or to 1.5 times it or more."""


def test_validation_contents_and_format():
    ids = [c["id"] for c in CASES]
    assert len(ids) >= 30
    assert all(i.startswith("V") for i in ids)
    _fail(lib.format_problems(CASES) + lib.mirror_label_problems(CASES),
          "malformed validation cases")


def test_validation_scale_and_initial_ranges():
    _fail(lib.scale_problems(CASES, **SCALE), "out-of-scale validation cases")


def test_validation_no_action_cpa_as_intended():
    _fail(lib.no_action_cpa_problems(CASES), "placements that miss their intent")


def test_validation_onsets_timing_and_magnitude():
    _fail(lib.onset_problems(CASES, SPEED_UP_APPARENT_FROM),
          "manoeuvres that do not follow their plan")


def test_validation_tracks_smooth_and_resume_course():
    _fail(lib.track_problems(CASES), "tracks that are not smooth or do not resume their course")


def test_validation_flags_match_measured_outcome():
    """The hard-flag labels (plain and hand-written mirror) against the library's own
    measurement of the generated tracks; no judge involved."""
    _fail(lib.outcome_problems(CASES), "flag labels that contradict the measured geometry")


def test_validation_situation_labels_follow_the_rules():
    """The situation labels of the cases that are not threshold-sensitive (plain and mirror)
    against the rule text (rules 7, 13-15) on the initial geometry; no judge involved."""
    _fail(lib.situation_problems(CASES), "situation labels that contradict the rule text")

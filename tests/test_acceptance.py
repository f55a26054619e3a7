"""The acceptance module: parts run alone, and the report shows only what was run."""

from __future__ import annotations

import json

import pytest

from colav.evaluation.acceptance import run_acceptance, to_markdown


def test_colreg_part_alone(tmp_path):
    res = run_acceptance("hold_course", tmp_path, colreg_episodes=1, baselines=False,
                         parts=("colreg",))
    assert set(res["colreg"]) == {"head_on", "crossing_starboard", "crossing_port",
                                  "overtaking", "overtaken"}
    assert "training_distribution" not in res and "real_world" not in res
    # Holding course into a target on a collision course is never compliant.
    assert res["colreg"]["head_on"]["compliance"] == 0.0
    md = (tmp_path / "results.md").read_text()
    assert "COLREG suite" in md and "Training distribution" not in md
    assert "Real-world" not in md
    assert json.loads((tmp_path / "results.json").read_text())["colreg"]
    assert to_markdown(res) == md


def test_unknown_part_is_an_error(tmp_path):
    with pytest.raises(ValueError, match="unknown acceptance part"):
        run_acceptance("hold_course", tmp_path, parts=("colregs",))

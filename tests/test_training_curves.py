"""Multi-seed training curves: rolling statistics on a common step grid, by hand."""

from __future__ import annotations

import numpy as np
import pytest

from colav.plotting.training_curves import seed_curves, write_seed_comparison


def _run(tmp_path, name, goals, collisions, length=100):
    d = tmp_path / name / "monitor"
    d.mkdir(parents=True)
    lines = ['#{"t_start": 0.0, "env_id": "x"}', "r,l,t,collision,reached_goal,progress"]
    for i, (g, c) in enumerate(zip(goals, collisions)):
        lines.append(f"{g - c},{length},{i + 1},{c},{g},{0.5 + 0.5 * g}")
    (d / "rank0.s0.monitor.csv").write_text("\n".join(lines) + "\n")
    return tmp_path / name


def test_seed_curves_by_hand(tmp_path):
    a = _run(tmp_path, "a", [0] * 10 + [1] * 10, [1] * 10 + [0] * 10)  # 2000 steps
    b = _run(tmp_path, "b", [0, 1] * 5, [0] * 10)  # 1000 steps
    grid = np.array([100.0, 1000.0, 1050.0, 1500.0, 2000.0])
    c = seed_curves([a, b], grid, window=1)
    # window 1: the raw per-episode values at each episode's end, interpolated between ends.
    assert c["reached_goal"][0].tolist() == [0.0, 0.0, 0.5, 1.0, 1.0]
    assert c["collision"][0].tolist() == [1.0, 1.0, 0.5, 0.0, 0.0]
    assert c["reached_goal"][1][:2].tolist() == [0.0, 1.0]
    assert np.all(np.isnan(c["reached_goal"][1][2:]))  # beyond run b's 1000 steps
    assert c["to_half"].tolist() == [1100.0, 200.0]
    # window 4 on run b: trailing means 0, .5, 1/3, .5, .5, ...
    c4 = seed_curves([b], np.array([100.0, 200.0, 300.0, 400.0]), window=4)
    assert c4["reached_goal"][0] == pytest.approx([0.0, 0.5, 1 / 3, 0.5])
    assert c4["to_half"][0] == 200.0
    cut = seed_curves([a], np.array([500.0]), window=1, max_steps=500)
    assert cut["reached_goal"][0, 0] == 0.0 and np.isnan(cut["to_half"][0])


def test_write_seed_comparison(tmp_path):
    pytest.importorskip("matplotlib")
    a = _run(tmp_path, "a", [0, 1] * 10, [1, 0] * 10)
    b = _run(tmp_path, "b", [1] * 20, [0] * 20)
    out = write_seed_comparison({"x": [a, b], "y": [b]}, tmp_path / "cmp.png", window=3)
    assert out.stat().st_size > 20000

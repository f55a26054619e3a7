"""Facts the docs state, checked against the code (issue 16: docs that said what the code did not).
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest

from colav.dynamics.cybership2 import VesselModel, VesselState

ROOT = Path(__file__).resolve().parents[1]


def _turning_radius() -> float:
    """Steady turning radius [m] of the own ship at full thrust and full yaw moment, entered from
    the 10 m/s steady straight run (the encounter envs' start): the circle through the track once
    the turn is steady, which equals U / r there."""
    model = VesselModel()
    s = VesselState(0.0, 0.0, 0.0, 10.0, 0.0, 0.0)
    for _ in range(100):
        s = model.step(s, np.array([1.0, 0.0]), 1.0)
    assert s.u == pytest.approx(10.0, abs=1e-6) and s.v == 0.0 and s.r == 0.0
    track = []
    for k in range(400):
        s = model.step(s, np.array([1.0, 1.0]), 1.0)
        if k >= 300:
            track.append((s.x, s.y))
    p = np.array(track)
    # Least-squares circle x^2 + y^2 = 2 xc x + 2 yc y + c through the last 100 s of the track.
    (xc, yc, c), *_ = np.linalg.lstsq(np.c_[2.0 * p, np.ones(len(p))], (p ** 2).sum(axis=1),
                                      rcond=None)
    radius = math.sqrt(c + xc * xc + yc * yc)
    assert np.allclose(np.hypot(p[:, 0] - xc, p[:, 1] - yc), radius, rtol=1e-4)
    assert math.hypot(s.u, s.v) / s.r == pytest.approx(radius, rel=1e-4)
    return radius


def _doc_texts():
    files = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md")),
             *sorted((ROOT / "src" / "colav").rglob("*.py"))]
    return [(f, " ".join(f.read_text(encoding="utf-8").split())) for f in files if f.exists()]


def test_docs_state_the_measured_turning_radius():
    """Every "turning radius N m" in the README, docs and docstrings is the measured 90.3 m (the
    steady-turn tests of test_dynamics.py measure it from rest, against a linear oracle)."""
    if not (ROOT / "docs").is_dir():
        pytest.skip("docs are not installed with the package")
    radius = _turning_radius()
    assert radius == pytest.approx(90.26, abs=0.01)
    found = []
    for f, text in _doc_texts():
        for m in re.finditer(r"turning radius\W{0,4}(?:of )?(?:about |≈ |~)?(\d+(?:\.\d+)?) m"
                             r"|(\d+(?:\.\d+)?) m turning (?:radius|circle)", text):
            found.append((f.relative_to(ROOT).as_posix(), float(m.group(1) or m.group(2))))
    assert len(found) >= 4, found
    wrong = [(f, v) for f, v in found if abs(v - radius) > 0.5]
    assert not wrong, f"turning radius is {radius:.1f} m, docs say {wrong}"


# -- colav plot rewards OUT_DIR ---------------------------------------------------------------
@pytest.fixture
def written_to(monkeypatch):
    """Replace the figure writer (tested in test_rewards.py) by one that records its directory."""
    import colav.plotting.reward_figures as rf

    dirs = []

    def fake_write_all(out_dir):
        dirs.append(str(out_dir))
        return [Path(out_dir) / "fig.png"]

    monkeypatch.setattr(rf, "write_all", fake_write_all)
    return dirs


def test_plot_rewards_writes_to_the_directory_given(tmp_path, written_to, capsys):
    from colav.cli import main

    a, b = str(tmp_path / "a"), str(tmp_path / "b")
    assert main(["plot", "rewards", a]) == 0
    assert main(["plot", "rewards", "--out", b]) == 0
    assert main(["plot", "rewards", a, "--out", a]) == 0
    assert written_to == [a, b, a]
    assert str(Path(a) / "fig.png") in capsys.readouterr().out
    with pytest.raises(SystemExit, match="two output directories"):
        main(["plot", "rewards", a, "--out", b])
    assert len(written_to) == 3


def test_plot_rewards_default_directory(written_to, monkeypatch, tmp_path):
    from colav.cli import main

    monkeypatch.chdir(tmp_path)
    assert main(["plot", "rewards"]) == 0
    assert written_to == ["figures/rewards"]

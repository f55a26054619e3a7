"""Facts the docs state, checked against the code (issue 16: docs that said what the code did not).
"""

from __future__ import annotations

from pathlib import Path

import pytest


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

"""`colav demo` end to end on one episode per scenario (the shipped qualitative agent)."""

from __future__ import annotations

import json

from colav.agents import AGENT_DIR
from colav.demo import run_demo


def test_demo_report(tmp_path):
    report = run_demo(tmp_path / "demo", episodes=1, real_episodes=1, agents=["qualitative"],
                      baseline=False)
    text = report.read_text()
    meta = json.loads((AGENT_DIR / "qualitative" / "agent.json").read_text())
    n = len(meta.get("previous_stages", [])) + 1
    # One row per training stage, the last one with the shipped agent's command.
    assert f"| qualitative | {n}/{n} | qualitative |" in text
    assert meta["command"] in text
    for scenario in ("head_on", "crossing_starboard", "crossing_port", "trondheim"):
        assert scenario in text
    figures = [ln.split("](")[1].rstrip(")") for ln in text.splitlines() if ln.startswith("![")]
    assert figures and all((report.parent / f).exists() for f in figures)


def test_python_m_colav_demo_is_the_cli_command():
    """``python -m colav.demo`` used to crash at once (it passed no arguments to the CLI)."""
    import subprocess
    import sys

    r = subprocess.run([sys.executable, "-m", "colav.demo", "--help"], capture_output=True,
                       text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert "usage: colav demo" in r.stdout and "--episodes" in r.stdout


def test_report_says_which_traffic_is_synthetic():
    from colav.demo import traffic_line

    for name in ("trondheim", "orland_agdenes", "froan"):
        assert "synthetic" in traffic_line(name) and "OpenStreetMap" in traffic_line(name)
    assert "recorded AIS" in traffic_line("goteborg_replay")
    assert "synthetic" not in traffic_line("goteborg_replay")

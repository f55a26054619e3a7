"""The one registry of scenarios and env ids (colav.registration.REGISTRY) and its views: the
other lists, the CLI choices, the demo and the docs table must all equal it."""

from __future__ import annotations

import argparse
import re
from pathlib import Path

import gymnasium as gym
import pytest

import colav
from colav import registration as R
from colav.cli import build_parser

ROOT = Path(__file__).resolve().parents[1]
ID_RE = re.compile(r"colav/[A-Za-z]+-v\d+")


def _option(command: str, dest: str) -> argparse.Action:
    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return next(a for a in sub.choices[command]._actions if a.dest == dest)


@pytest.mark.parametrize("entry", R.REGISTRY, ids=lambda e: e.env_id)
def test_every_registered_id_builds_its_scenario(entry):
    env = gym.make(entry.env_id)
    try:
        env.reset(seed=0)
        base = env.unwrapped
        assert type(base.scenario) is entry.scenario_class
        assert base.config.max_episode_steps == entry.max_episode_steps
        for key, value in entry.options.items():
            assert getattr(base.scenario.config, key) == value
    finally:
        env.close()


def test_registry_is_consistent():
    assert set(R.KINDS) == {e.kind for e in R.REGISTRY}
    assert all(ID_RE.fullmatch(e.env_id) and e.description for e in R.REGISTRY)
    with pytest.raises(ValueError, match="kind"):
        R.EnvEntry("colav/X-v0", "x", "m:C", "nonsense", "d")
    with pytest.raises(ValueError, match="unknown kinds"):
        R.entries("coast")
    assert R.scenario_names("replay") == ["goteborg_replay"]


def test_the_other_lists_are_views_of_the_registry():
    from colav.envs import coastal, encounters, scenarios

    assert list(colav.ENV_IDS) == R.env_ids() == list(R.SCENARIO_OF)
    assert all(id_ in gym.registry for id_ in R.env_ids())
    assert {n: s[0] for n, s in scenarios.SCENARIOS.items()} == \
        {e.scenario: e.target for e in R.REGISTRY}
    assert encounters.ENV_IDS == {e.scenario: e.env_id for e in R.entries("encounter")}
    # The encounter geometry table covers exactly the registered encounters.
    assert list(encounters.SPECS) == R.scenario_names("encounter")
    real = R.entries("coastal", "replay")
    assert coastal.ENV_OF == {e.scenario: e.env_id for e in real}
    assert coastal.SCENARIO_CLASSES == {e.scenario: e.scenario_class for e in real}


def test_cli_choices_are_the_registry():
    from colav import demo
    from colav.commands.colreg_test import scenario_list

    real = R.scenario_names("coastal", "replay")
    assert _option("demo", "scenario").choices == real
    assert _option("evaluate", "scenario").choices == real + R.env_ids()
    assert _option("colreg-test", "scenarios").type is scenario_list
    assert scenario_list("all") == "all"
    assert scenario_list(",".join(R.scenario_names("encounter")))
    for name in R.scenario_names("training", "coastal", "replay"):
        with pytest.raises(argparse.ArgumentTypeError, match="unknown scenarios"):
            scenario_list(name)
    assert demo.COLREG_SCENARIOS.split(",") == R.scenario_names("encounter")


def test_docs_table_lists_exactly_the_registry():
    """docs/environment.md's "Registered environments" table: one row per id, in order, with
    the registry's scenario name, kind and step limit."""
    text = (ROOT / "docs" / "environment.md").read_text(encoding="utf-8")
    section = text.split("## Registered environments", 1)[1].split("\n## ", 1)[0]
    rows = [[c.strip().strip("`") for c in ln.strip("|").split("|")]
            for ln in section.splitlines() if ln.startswith("| `colav/")]
    assert [r[:4] for r in rows] == [[e.env_id, e.scenario, e.kind, str(e.max_episode_steps)]
                                     for e in R.REGISTRY]


def test_docs_name_only_registered_ids():
    files = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
    named = {m for f in files for m in ID_RE.findall(f.read_text(encoding="utf-8"))}
    assert named and named <= set(R.env_ids()), sorted(named - set(R.env_ids()))

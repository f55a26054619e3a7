r"""Standard scenario suites: the field's encounter sets as data, run on the thesis env.

A suite is a list of :class:`~colav.suites.cases.Case` objects loaded from data shipped in the
package (``colav/suites/data``) by one loader, never by Python code per case:

=================  ========================================================================
``thesis``         the five thesis encounters (thesis Table 4.1.1) with their ±5° variation
``imazu``          the 22 Imazu (1987) cases in one canonical geometry (docs/benchmark.md)
``imazu-colavsim`` colav-simulator's Imazu YAML variant, read in colav's conventions
``dnv``            DNV's 55-situation baseline encounter set (trafficgen, MIT)
``random``         seeded single- and multi-target encounters covering the COLREG classes
``ais``            the shipped real AIS encounters (DMA Göteborg, MarineCadastre Boston)
``coastal``        Trondheim, Ørland-Agdenes and Froan (real coast, synthetic traffic)
``empty``          straight and curved 5 km paths, no traffic, no land (path following)
=================  ========================================================================

:func:`load_suite` returns a suite's cases; :func:`make_case_env` builds the env of one case
(a geometric case runs :class:`~colav.suites.scenario.CaseScenario`, a scenario case its
registered scenario) at a given own-ship heading. ``colav benchmark`` runs policies on them.
"""

from __future__ import annotations

import importlib
import math
from dataclasses import dataclass, fields, is_dataclass
from pathlib import Path

from colav.config import ConfigError
from colav.suites.cases import (
    MANOEUVRES,
    Case,
    CaseError,
    OwnSpec,
    TargetSpec,
    case_from_dict,
    load_suite_file,
    write_suite_file,
)

DATA_DIR = Path(__file__).parent / "data"
"""The shipped suite data files."""


@dataclass(frozen=True)
class SuiteInfo:
    """A suite name, its loader (``"module:function"``, called with the suite's options and
    returning the cases) and a one-line description."""

    name: str
    loader: str
    description: str
    rotatable: bool = True
    """The scene may be rotated (every suite: the coastal scenarios through
    :class:`colav.suites.rotate.RotatedScenario`)."""


SUITES: dict[str, SuiteInfo] = {s.name: s for s in (
    SuiteInfo("thesis", "colav.suites.builtin:thesis_cases",
              "the five thesis encounters (thesis Table 4.1.1), ±5° variation"),
    SuiteInfo("imazu", "colav.suites.imazu:imazu_cases",
              "Imazu's 22 cases, canonical common-CPA geometry"),
    SuiteInfo("imazu-colavsim", "colav.suites.imazu:imazu_colavsim_cases",
              "colav-simulator's Imazu YAML variant (MIT), colav conventions"),
    SuiteInfo("dnv", "colav.suites.dnv:dnv_cases",
              "DNV's 55 baseline encounter situations (trafficgen, MIT)"),
    SuiteInfo("random", "colav.suites.random_encounters:random_cases",
              "seeded single/multi-target encounters covering the COLREG classes"),
    SuiteInfo("ais", "colav.suites.ais:ais_cases",
              "the shipped real AIS encounters (DMA Göteborg, MarineCadastre Boston)"),
    SuiteInfo("coastal", "colav.suites.builtin:coastal_cases",
              "Trondheim, Ørland-Agdenes, Froan: real coast, synthetic traffic"),
    SuiteInfo("empty", "colav.suites.empty:empty_cases",
              "straight and curved 5 km paths on an empty sea: path following"),
)}
"""Every suite by name."""

_CACHE: dict = {}


def suite_names() -> list[str]:
    return list(SUITES)


def load_suite(name: str, **options) -> tuple:
    """The cases of suite ``name`` (options go to its loader, e.g. ``episodes`` and ``seed``
    for ``random``). Cached per (name, options)."""
    if name not in SUITES:
        raise ConfigError(f"unknown suite {name!r}; valid: {', '.join(SUITES)}")
    key = (name, tuple(sorted(options.items())))
    if key not in _CACHE:
        module, _, attr = SUITES[name].loader.partition(":")
        cases = tuple(getattr(importlib.import_module(module), attr)(**options))
        for c in cases:
            if c.suite != name:
                raise CaseError(f"suite {name!r}: its loader returned case {c.key}")
        _CACHE[key] = cases
    return _CACHE[key]


def find_case(suite: str, case_id: str, **options) -> Case:
    for c in load_suite(suite, **options):
        if c.id == case_id:
            return c
    raise ConfigError(f"suite {suite!r} has no case {case_id!r}; valid: "
                      f"{', '.join(c.id for c in load_suite(suite, **options))}")


def case_env_kwargs(case: Case, heading: float = 0.0, **variation) -> dict:
    """Keyword arguments of :class:`~colav.envs.colav_env.ColavEnv` (and of
    :class:`~colav.envs.vector_env.ColavVectorEnv`) that run ``case`` with the scene rotated by
    ``heading`` [deg]; ``variation``: :class:`~colav.suites.scenario.CaseConfig` fields
    (geometric cases) or scenario options (scenario cases)."""
    if case.scenario is not None:
        opts = {**case.scenario_options, **variation}
        kw = {"scenario": case.scenario, "scenario_options": opts}
        if heading:
            from colav.envs.scenarios import scenario_class

            cls, _ = scenario_class(case.scenario)
            cc = getattr(cls, "config_class", None)
            if is_dataclass(cc) and "path_angle" in {f.name for f in fields(cc)}:
                opts["path_angle"] = opts.get("path_angle", 0.0) + heading  # its own rotation
            else:  # any other scenario: its built world rotated (colav.suites.rotate)
                kw = {"scenario": "colav.suites.rotate:RotatedScenario",
                      "scenario_options": {"scenario": case.scenario, "heading": float(heading),
                                           "options": opts},
                      "config": {"max_episode_steps": int(getattr(cls, "max_episode_steps"))}}
    else:
        from colav.suites.scenario import CaseScenario

        if case.suite in SUITES and _in_suite(case):
            kw = {"scenario": "colav.suites.scenario:CaseScenario",
                  "scenario_options": {"suite": case.suite, "case": case.id,
                                       "heading": heading, **variation}}
        else:  # an imported case: the scenario object itself
            kw = {"scenario": CaseScenario.of(case, heading=heading, **variation)}
    if case.max_steps is not None:
        kw["config"] = {"max_episode_steps": int(case.max_steps)}
    elif case.scenario is None:
        kw["config"] = {"max_episode_steps": case_step_limit(case)}
    return kw


def _in_suite(case: Case) -> bool:
    try:
        return any(c is case or c == case for c in load_suite(case.suite))
    except Exception:  # noqa: BLE001 - a suite that cannot load (missing extra) holds nothing
        return False


def case_step_limit(case: Case, step_dt: float = 1.0) -> int:
    """Step limit of a geometric case: 1.5 x the nominal time of its path + 60 s."""
    from colav.envs.colav_env import EnvConfig
    from colav.suites.scenario import CaseScenario

    sc = CaseScenario.of(case)
    return int(math.ceil((1.5 * sc.nominal_duration(EnvConfig()) + 60.0) / step_dt))


def make_case_env(case: Case, heading: float = 0.0, **variation):
    """The single env (``ColavEnv``) of ``case`` at ``heading`` (see :func:`case_env_kwargs`)."""
    from colav.envs.colav_env import ColavEnv

    return ColavEnv(**case_env_kwargs(case, heading, **variation))


__all__ = ["DATA_DIR", "MANOEUVRES", "SUITES", "Case", "CaseError", "OwnSpec", "SuiteInfo",
           "TargetSpec", "case_env_kwargs", "case_from_dict", "case_step_limit", "find_case",
           "load_suite", "load_suite_file", "make_case_env", "suite_names", "write_suite_file"]

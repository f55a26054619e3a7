"""Scenario builders: ``build(rng, env_config) -> World``. All randomness comes from ``rng``.

Protocol: a scenario class is constructed as ``Scenario(env_config, **options)`` (``options``
come from the env's ``scenario_options`` argument) and has a ``name`` and a ``build`` method.
The built-in scenarios also have

* ``config_class``: the frozen dataclass of their options (every field documented with unit and
  source) and ``config``, the resolved instance. Options are strict: a misspelt key is a
  :class:`~colav.config.ConfigError` that lists the valid keys, and every value is range
  checked;
* ``max_episode_steps``: the default step limit of their episodes (the env's
  ``EnvConfig.max_episode_steps`` when that is None);
* ``uses_traffic``: whether they read ``EnvConfig.traffic`` (the training-sea layout). The env
  rejects a non-default ``traffic`` for a scenario that does not.

Optional attributes read by the evaluation tools: ``map_name`` (shipped coast region or None)
and ``synthetic_traffic`` (True when the traffic is modelled, not real AIS).

:data:`SCENARIOS` names every built-in scenario (a view of
:data:`colav.registration.REGISTRY`). A name fixes some options (an encounter name
fixes ``encounter``); the env's ``scenario_options`` add to them, never replace them.
"""

from __future__ import annotations

import importlib

from colav.config import ConfigError
from colav.registration import REGISTRY
from colav.scenarios.random_sea import (
    MAX_OBJECTS,
    MAX_PLACEMENT_TRIES,
    MovingObstaclesScenario,
    TrafficConfig,
)

__all__ = ["MAX_OBJECTS", "MAX_PLACEMENT_TRIES", "SCENARIOS", "MovingObstaclesScenario",
           "TrafficConfig", "scenario_class"]

SCENARIOS: dict[str, tuple[str, dict]] = {e.scenario: (e.target, dict(e.options))
                                        for e in REGISTRY}
"""Built-in scenario names: (class as ``"module:Class"``, options the name fixes); a view of
:data:`colav.registration.REGISTRY`."""


def scenario_class(scenario: str) -> tuple[type, dict]:
    """``(class, fixed options)`` of a :data:`SCENARIOS` name or a ``"package.module:Class"``
    path (no fixed options); :class:`~colav.config.ConfigError` for an unknown name."""
    if scenario in SCENARIOS:
        path, fixed = SCENARIOS[scenario]
    elif ":" in scenario:
        path, fixed = scenario, {}
    else:
        raise ConfigError(f"unknown scenario {scenario!r}; valid: {', '.join(SCENARIOS)} or "
                          f"'package.module:Class'")
    module, _, attr = path.partition(":")
    return getattr(importlib.import_module(module), attr), dict(fixed)

"""The one registry of scenarios and env ids; the ids are registered with Gymnasium when
:mod:`colav` is imported (idempotent).

:data:`REGISTRY` holds one :class:`EnvEntry` per env id: the id, its scenario name and class,
its kind (:data:`KINDS`), its default step limit and a one-line description. Every other list
of scenarios or ids is a view of it: :data:`ENV_IDS` and :data:`SCENARIO_OF` here,
:data:`colav.envs.scenarios.SCENARIOS`, :data:`colav.scenarios.encounters.ENV_IDS`,
``colav.envs.coastal.SCENARIO_CLASSES`` / ``ENV_OF``, the choices of ``colav demo --scenario``,
``colav evaluate --scenario`` and ``colav colreg-test --scenarios``, and the table in
``docs/environment.md`` (a test checks that it lists exactly these ids).

Each id is :class:`colav.envs.colav_env.ColavEnv` on one scenario name, and its
``vector_entry_point`` is :class:`colav.envs.vector_env.ColavVectorEnv` (N members stepped by the
batched core) on the same name. The name fixes what
makes the id (an encounter id fixes ``encounter``); ``gym.make(id, scenario_options={...})`` adds
to that, and every other keyword of ``gym.make`` goes to :class:`~colav.envs.colav_env.ColavEnv`.

The step limit is the env's own (``EnvConfig.max_episode_steps``, by default the scenario
class's ``max_episode_steps``, which :attr:`EnvEntry.max_episode_steps` reads), so the ids
register no Gymnasium ``TimeLimit`` (``env.spec.max_episode_steps`` is None): one limit, which
``config={"max_episode_steps": N}`` changes and which the env enforces itself, ``step()`` after
it included. :func:`max_episode_steps` gives an id's default.

This module imports nothing of the package at import time (the scenario classes are imported
when asked for), so every module may read it.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass, field

ENTRY_POINT = "colav.envs.colav_env:ColavEnv"
VECTOR_ENTRY_POINT = "colav.envs.vector_env:make_vector_env"
"""Every id's ``vector_entry_point``: ``gymnasium.make_vec(id, num_envs=N)`` gives the batched
:class:`colav.envs.vector_env.ColavVectorEnv`."""

KINDS = ("training", "encounter", "coastal", "replay")
"""Kinds of scenario: the training distributions, the COLREG encounters (thesis §4.1.2), the
real coastlines with synthetic traffic (thesis §4.1.3) and the real-AIS replays."""


@dataclass(frozen=True)
class EnvEntry:
    """One registered env id and its scenario."""

    env_id: str
    """Gymnasium id, ``colav/<Name>-v<N>``."""
    scenario: str
    """Scenario name (the env's ``scenario`` argument)."""
    target: str
    """Scenario class as ``"package.module:Class"``."""
    kind: str
    """One of :data:`KINDS`."""
    description: str
    """One line for tables and help texts."""
    options: dict = field(default_factory=dict)
    """Scenario options the name fixes (an encounter name fixes ``encounter``)."""

    def __post_init__(self):
        if self.kind not in KINDS:
            raise ValueError(f"{self.env_id}: kind {self.kind!r} not in {KINDS}")

    @property
    def scenario_class(self) -> type:
        """The scenario class (imported on first use)."""
        module, _, attr = self.target.partition(":")
        return getattr(importlib.import_module(module), attr)

    @property
    def max_episode_steps(self) -> int:
        """Default step limit: the scenario class's ``max_episode_steps``."""
        from colav.envs.colav_env import DEFAULT_MAX_EPISODE_STEPS

        return int(getattr(self.scenario_class, "max_episode_steps", DEFAULT_MAX_EPISODE_STEPS))


def _encounter(env_id: str, name: str, description: str) -> EnvEntry:
    return EnvEntry(env_id, name, "colav.scenarios.encounters:EncounterScenario", "encounter",
                    description, {"encounter": name})


REGISTRY: tuple[EnvEntry, ...] = (
    EnvEntry("colav/MovingObstacles-v0", "moving_obstacles",
             "colav.scenarios.random_sea:MovingObstaclesScenario", "training",
             "training sea: random path, static and moving obstacles (thesis §3.1)"),
    EnvEntry("colav/Curriculum-v0", "curriculum", "colav.scenarios.curriculum:CurriculumScenario",
             "training", "training mixture: the training sea plus randomised encounters"),
    EnvEntry("colav/Mixed-v0", "mixed", "colav.scenarios.mixed:MixedScenario", "training",
             "v2 training mix: sea, random and reactive encounters, land, empty sea, slow "
             "starts"),
    _encounter("colav/HeadOn-v0", "head_on", "head-on: TS dead ahead on a reciprocal course"),
    _encounter("colav/CrossingStarboard-v0", "crossing_starboard",
               "crossing from starboard: the own ship gives way"),
    _encounter("colav/CrossingPort-v0", "crossing_port",
               "crossing from port: the own ship stands on (rule 17)"),
    _encounter("colav/Overtaking-v0", "overtaking",
               "overtaking a slower TS dead ahead on the same course"),
    _encounter("colav/Overtaken-v0", "overtaken",
               "overtaken by a faster TS from dead astern"),
    EnvEntry("colav/Trondheim-v0", "trondheim", "colav.scenarios.coastal:TrondheimScenario",
             "coastal", "Trondheimsfjord crossing, synthetic traffic"),
    EnvEntry("colav/OrlandAgdenes-v0", "orland_agdenes",
             "colav.scenarios.coastal:OrlandAgdenesScenario", "coastal",
             "Trondheimsfjord entrance, two-way synthetic traffic"),
    EnvEntry("colav/Froan-v0", "froan", "colav.scenarios.coastal:FroanScenario", "coastal",
             "Froan archipelago, light synthetic small-vessel traffic"),
    EnvEntry("colav/GoteborgReplay-v0", "goteborg_replay",
             "colav.scenarios.replay:GoteborgReplayScenario", "replay",
             "real AIS crossing, Göta älv 2017-07-05 (DMA), open water"),
)
"""Every registered env id, in the order of the docs and of ``colav info``."""

BY_ID = {e.env_id: e for e in REGISTRY}
BY_SCENARIO = {e.scenario: e for e in REGISTRY}
if len(BY_ID) != len(REGISTRY) or len(BY_SCENARIO) != len(REGISTRY):
    raise ValueError("duplicate env id or scenario name in colav.registration.REGISTRY")


def entries(*kinds: str) -> tuple[EnvEntry, ...]:
    """The registry entries of the given kinds (all entries with no argument), in order."""
    bad = [k for k in kinds if k not in KINDS]
    if bad:
        raise ValueError(f"unknown kinds {bad}; valid: {', '.join(KINDS)}")
    return tuple(e for e in REGISTRY if not kinds or e.kind in kinds)


def scenario_names(*kinds: str) -> list[str]:
    """Scenario names of the given kinds (all with no argument), in registry order."""
    return [e.scenario for e in entries(*kinds)]


def env_ids(*kinds: str) -> list[str]:
    """Env ids of the given kinds (all with no argument), in registry order."""
    return [e.env_id for e in entries(*kinds)]


SCENARIO_OF = {e.env_id: e.scenario for e in REGISTRY}
"""Scenario name of each registered env id (a view of :data:`REGISTRY`)."""

ENV_IDS = {e.env_id: {"entry_point": ENTRY_POINT, "kwargs": {"scenario": e.scenario}}
           for e in REGISTRY}
"""Registered env ids with their Gymnasium entry point and keyword arguments (a view of
:data:`REGISTRY`)."""


def max_episode_steps(env_id: str) -> int:
    """Default step limit of a registered id (its scenario class's ``max_episode_steps``)."""
    return BY_ID[env_id].max_episode_steps


def register_envs() -> None:
    try:
        import gymnasium as gym
    except ImportError:  # the core works without gymnasium
        return
    for env_id, spec in ENV_IDS.items():
        if env_id not in gym.registry:
            gym.register(id=env_id, entry_point=spec["entry_point"],
                         vector_entry_point=VECTOR_ENTRY_POINT,
                         kwargs=dict(spec["kwargs"]), max_episode_steps=None)

"""The policy resolver: one name space for every policy colav can run.

:func:`resolve` turns a policy *spec* into ``(policy, name)``. A spec is, tried in this order:

1. a **registered name** (:func:`policy_names`): the scripted manoeuvres (``hold_course``,
   ``starboard_early``, ...), the LOS baselines ``los`` and ``los-path``, anything added with
   :func:`register`, and the **shipped agents** (``qualitative``, ``risk``: every directory of
   :data:`colav.agents.AGENT_DIR` with a ``policy.npz``);
2. one of the **spec forms** of :data:`SPEC_FORMS`: a path to a Stable-Baselines3 ``.zip``
   (loaded lazily; needs the ``train`` extra), an agent directory holding ``policy.npz``, or
   ``module:Class`` (the module is imported and the class instantiated with no arguments; an
   attribute that is not a class is used as it is);
3. an **object** with ``act(obs)`` (and optionally ``reset(env)``) or a plain callable, returned
   unchanged.

Anything else is an error that lists the valid names. A new baseline is one :func:`register`
call (a name, a zero-argument factory, a kind and a one-line summary); the CLI's ``--policy``
help (:func:`policy_help`) and the error messages read the same registry.
"""

from __future__ import annotations

import importlib
import os
import re
from collections.abc import Callable
from dataclasses import dataclass
from functools import partial
from pathlib import Path
from typing import Any

from colav.policies.los import LOSPolicy, PathLOSPolicy
from colav.policies.scripted import SCRIPTED_POLICIES, make_scripted


@dataclass(frozen=True)
class PolicyEntry:
    """One named policy: ``factory()`` builds a fresh instance."""

    name: str
    """The name a user types (``--policy NAME``)."""
    factory: Callable[[], Any]
    """Zero-argument constructor of a new policy object."""
    kind: str = "scripted"
    """Group shown in the help: ``scripted``, ``baseline`` or ``agent``."""
    summary: str = ""
    """One line for the docs and the help."""
    label: str | None = None
    """Name the resolved policy reports (tables, records); default :attr:`name`."""


@dataclass(frozen=True)
class SpecForm:
    """A family of specs recognised by shape (a path, ``module:Class``) rather than by name."""

    description: str
    matches: Callable[[str], bool]
    build: Callable[[str], tuple[Any, str]]


_REGISTRY: dict[str, PolicyEntry] = {}
KINDS = ("scripted", "baseline", "agent")


def register(name: str, factory: Callable[[], Any], kind: str = "baseline", summary: str = "",
             label: str | None = None, replace: bool = False) -> PolicyEntry:
    """Add the policy ``name`` to the name space; ``factory()`` must build a fresh policy.

    A name that is already registered is an error unless ``replace``; a registered name takes
    precedence over a shipped agent of the same name.
    """
    if not name or any(c.isspace() for c in name) or "," in name or ":" in name:
        raise ValueError(f"policy name {name!r} must be non-empty, without spaces, ',' or ':'")
    if kind not in KINDS:
        raise ValueError(f"policy kind {kind!r}; valid: {', '.join(KINDS)}")
    if not replace and name in _REGISTRY:
        raise ValueError(f"policy name {name!r} is already registered")
    entry = PolicyEntry(name, factory, kind, summary, label)
    _REGISTRY[name] = entry
    return entry


def unregister(name: str) -> None:
    """Remove a name added with :func:`register` (shipped agents cannot be removed)."""
    _REGISTRY.pop(name, None)


def _shipped_agents() -> dict[str, PolicyEntry]:
    from colav.agents import available_agents, load_agent

    return {a: PolicyEntry(a, partial(load_agent, a), "agent", "shipped PPO agent "
                           "(numpy inference)", label=f"agent:{a}") for a in available_agents()}


def policy_entries() -> dict[str, PolicyEntry]:
    """Every named policy: the registered ones, then the shipped agents."""
    return {**_REGISTRY, **{k: v for k, v in _shipped_agents().items() if k not in _REGISTRY}}


def policy_names(kind: str | None = None) -> list[str]:
    """The registered names (of one ``kind`` if given), in registration order."""
    return [n for n, e in policy_entries().items() if kind is None or e.kind == kind]


# -- spec forms --------------------------------------------------------------------------------
_IMPORT_SPEC = re.compile(r"^[A-Za-z_][\w.]*:[A-Za-z_][\w.]*$")


def _is_zip(spec: str) -> bool:
    return spec.lower().endswith(".zip")


def _load_zip(spec: str) -> tuple[Any, str]:
    if not Path(spec).is_file():
        raise FileNotFoundError(f"agent file not found: {spec}")
    from colav.policies.sb3 import SB3Policy

    pol = SB3Policy(spec)
    return pol, pol.name


def _is_agent_dir(spec: str) -> bool:
    return (Path(spec) / "policy.npz").is_file()


def _load_agent_dir(spec: str) -> tuple[Any, str]:
    from colav.agents import load_agent

    return load_agent(spec), f"agent:{Path(spec).resolve().name}"


def _is_import(spec: str) -> bool:
    return bool(_IMPORT_SPEC.match(spec))


def _import_policy(spec: str) -> tuple[Any, str]:
    mod_name, attr = spec.split(":")
    try:
        obj: Any = importlib.import_module(mod_name)
    except ImportError as exc:
        raise ValueError(f"policy {spec!r}: cannot import module {mod_name!r} ({exc})") from exc
    for part in attr.split("."):
        try:
            obj = getattr(obj, part)
        except AttributeError:
            raise ValueError(f"policy {spec!r}: {mod_name!r} has no attribute {attr!r}"
                             ) from None
    if isinstance(obj, type):
        obj = obj()
    if not (hasattr(obj, "act") or callable(obj)):
        raise TypeError(f"policy {spec!r} is a {type(obj).__name__}, not a policy (needs "
                        f"act(obs) or must be callable)")
    return obj, spec


SPEC_FORMS: list[SpecForm] = [
    SpecForm("a path to a Stable-Baselines3 .zip (needs the train extra)", _is_zip, _load_zip),
    SpecForm("an agent directory holding policy.npz", _is_agent_dir, _load_agent_dir),
    SpecForm("module:Class (imported and instantiated)", _is_import, _import_policy),
]
"""Specs recognised by their shape, tried in order after the registered names."""


def _unknown(spec: str) -> ValueError:
    return ValueError(f"unknown policy {spec!r}; valid names: {', '.join(policy_names())}; "
                      f"or {'; or '.join(f.description for f in SPEC_FORMS)}")


def resolve(spec: Any) -> tuple[Any, str]:
    """``(policy, name)`` for a spec (see the module docstring); a fresh policy for each call.

    Raises
    ------
    ValueError
        An unknown name (the message lists the valid names and forms), or a ``module:Class``
        that cannot be imported.
    FileNotFoundError
        A ``.zip`` path that does not exist.
    TypeError
        An object that is not a policy.
    """
    if isinstance(spec, str | os.PathLike):
        s = os.fspath(spec)
        entry = policy_entries().get(s)
        if entry is not None:
            return entry.factory(), entry.label or entry.name
        for form in SPEC_FORMS:
            if form.matches(s):
                return form.build(s)
        raise _unknown(s)
    if not (hasattr(spec, "act") or callable(spec)):
        raise TypeError(f"a policy needs an act(obs) method or must be callable, got "
                        f"{type(spec).__name__}")
    return spec, getattr(spec, "name", type(spec).__name__)


def check_spec(spec: str) -> str:
    """``spec`` unchanged if it names a policy or has a spec form's shape (a ``.zip`` must exist);
    else the :func:`resolve` error. Cheap: nothing is loaded or imported."""
    if spec in policy_entries():
        return spec
    for form in SPEC_FORMS:
        if form.matches(spec):
            if form.build is _load_zip and not Path(spec).is_file():
                raise FileNotFoundError(f"agent file not found: {spec}")
            return spec
    raise _unknown(spec)


def policy_argument(spec: str) -> str:
    """``argparse`` type of ``--policy``: :func:`check_spec`, as a usage error."""
    import argparse

    try:
        return check_spec(spec)
    except (ValueError, FileNotFoundError) as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def policy_list_argument(specs: str) -> list[str]:
    """``argparse`` type of a comma list of policies (each checked by :func:`check_spec`)."""
    return [policy_argument(s.strip()) for s in specs.split(",") if s.strip()]


def policy_help() -> str:
    """The ``--policy`` help text shared by every CLI command."""
    label = {"scripted": "scripted", "baseline": "baselines", "agent": "shipped agents"}
    groups = [f"{label[kind]} ({', '.join(names)})" for kind in KINDS
              if (names := policy_names(kind))]
    return ("a policy name: " + "; ".join(groups) + "; or "
            + "; or ".join(f.description for f in SPEC_FORMS))


# -- the built-in names --------------------------------------------------------------------------
def _turn_summary(kw: dict) -> str:
    turn, trigger = kw.get("turn_deg", 0.0), kw.get("trigger")
    if kw.get("avoid_thrust") == 0.0:
        return f"path following; thrust 0 from {trigger:g} m until the range opens"
    if turn == 0.0:
        return "path following, no avoidance"
    side = "starboard" if turn > 0 else "port"
    return f"{abs(turn):g} deg to {side} at {trigger:g} m, then back to the path"


for _name, _kw in SCRIPTED_POLICIES.items():
    register(_name, partial(make_scripted, _name), "scripted", _turn_summary(_kw))
register("los", LOSPolicy, "scripted",
         "observation LOS path follower (the env's 3 km look-ahead), no avoidance")
register("los-path", PathLOSPolicy, "scripted",
         "LOS path follower on the env's path (150 m look-ahead), no avoidance")


def _baseline(path: str) -> Any:
    module, _, attr = path.partition(":")
    return getattr(importlib.import_module(module), attr)()


register("sbmpc", partial(_baseline, "colav.baselines.sbmpc:SBMPCPolicy"), "baseline",
         "scenario-based MPC (Johansen et al. 2016; psbmpc costs) on the LOS path")
register("vo", partial(_baseline, "colav.baselines.vo:VOPolicy"), "baseline",
         "COLREG velocity obstacles (Kuwata et al. 2014) on the LOS path")
register("rules", partial(_baseline, "colav.baselines.rules:RulesPolicy"), "baseline",
         "COLREG rule state machine (give way to starboard, stand on, 17(b))")
del _name, _kw

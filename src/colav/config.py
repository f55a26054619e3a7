"""Typed, frozen configuration with strict overrides.

Every config is a frozen dataclass. Each field carries an attribute docstring (the string literal
right after it) that states its meaning, its unit in square brackets and its source. A test parses
this module and checks that every field has one.

Overrides are nested mappings or dotted keys::

    cfg = override(EnvConfig(), {"sensor.n_rays": 90, "traffic": {"n_moving": 5}})

A key that is not a field raises :class:`ConfigError`, which lists the valid keys.
"""

from __future__ import annotations

import dataclasses
import json
import typing
from collections.abc import Mapping
from typing import Any, TypeVar

T = TypeVar("T")


class ConfigError(ValueError):
    """A configuration key or value is invalid."""


def _field_types(cls) -> dict[str, Any]:
    return typing.get_type_hints(cls)


def override(cfg: T, overrides: Mapping[str, Any] | None = None, **kwargs: Any) -> T:
    """Return a copy of ``cfg`` with ``overrides`` applied.

    Keys may be nested mappings (``{"sensor": {"n_rays": 90}}``) or dotted paths
    (``{"sensor.n_rays": 90}``). Unknown keys raise :class:`ConfigError` naming the valid keys.
    """
    merged: dict[str, Any] = {}
    for source in (overrides or {}), kwargs:
        for key, value in source.items():
            head, _, rest = str(key).partition(".")
            if rest:
                merged.setdefault(head, {})
                if not isinstance(merged[head], dict):
                    raise ConfigError(f"conflicting overrides for {head!r}")
                merged[head][rest] = value
            elif isinstance(value, Mapping) and isinstance(merged.get(head), dict):
                merged[head].update(value)
            else:
                merged[head] = value
    if not merged:
        return cfg
    if not dataclasses.is_dataclass(cfg):
        raise ConfigError(f"cannot override fields of non-config value {cfg!r}")
    names = [f.name for f in dataclasses.fields(cfg)]
    types = _field_types(type(cfg))
    changes: dict[str, Any] = {}
    for key, value in merged.items():
        if key not in names:
            raise ConfigError(
                f"unknown key {key!r} for {type(cfg).__name__}; valid keys: {', '.join(names)}"
            )
        current = getattr(cfg, key)
        if dataclasses.is_dataclass(current) and isinstance(value, Mapping):
            changes[key] = override(current, value)
        else:
            changes[key] = _coerce(value, types.get(key), key, type(cfg).__name__)
    return dataclasses.replace(cfg, **changes)


def _coerce(value: Any, typ: Any, key: str, owner: str) -> Any:
    """Light type check/coercion for scalar fields (int->float, list->tuple)."""
    if typ is float and isinstance(value, int | float) and not isinstance(value, bool):
        return float(value)
    if typ is int and isinstance(value, bool):
        raise ConfigError(f"{owner}.{key} must be an int, got {value!r}")
    if typ is int and isinstance(value, float) and value.is_integer():
        return int(value)
    if typ in (int, float, str, bool) and not isinstance(value, typ):
        raise ConfigError(f"{owner}.{key} must be {typ.__name__}, got {value!r}")
    origin = typing.get_origin(typ)
    if origin is tuple and isinstance(value, list):
        return tuple(value)
    return value


def from_dict(cls: type[T], data: Mapping[str, Any]) -> T:
    """Build config class ``cls`` from defaults plus ``data`` (strict keys)."""
    return override(cls(), data)


def to_dict(cfg: Any) -> dict[str, Any]:
    """Plain nested dict of a config (JSON/YAML serialisable)."""
    return dataclasses.asdict(cfg)


def dump_json(cfg: Any, path) -> None:
    """Write the full config as JSON (used so each run stores its config beside its results)."""
    with open(path, "w", encoding="utf-8") as fh:
        json.dump(to_dict(cfg), fh, indent=2, sort_keys=True)

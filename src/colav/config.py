"""Typed, frozen configuration with strict overrides.

Every config is a frozen dataclass. Each field carries an attribute docstring (the string literal
right after it) that states its meaning, its unit in square brackets and its source. A test parses
this module and checks that every field has one.

Overrides are nested mappings or dotted keys::

    cfg = override(EnvConfig(), {"sensor.n_rays": 90, "traffic": {"n_moving": 5}})

A key that is not a field raises :class:`ConfigError`, which lists the valid keys. A value
outside its field's valid range raises :class:`ConfigError` naming the field and the range
(:func:`check_range`, :func:`check_interval`, :func:`check_choice`, called from each config's
``__post_init__``).
"""

from __future__ import annotations

import dataclasses
import json
import math
import types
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
    """Light type check/coercion for scalar fields (int->float, list->tuple); ``X | None``
    fields take None or an ``X``."""
    if typing.get_origin(typ) in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(typ) if a is not type(None)]
        if value is None and len(args) < len(typing.get_args(typ)):
            return None
        if len(args) == 1:
            typ = args[0]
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


# -- range checks (used by the configs' __post_init__) ---------------------------------------------
def _interval(low, high, low_open, high_open) -> str:
    lo = "-inf" if low is None else f"{low:g}"
    hi = "inf" if high is None else f"{high:g}"
    left = "(" if low_open or low is None else "["
    right = ")" if high_open or high is None else "]"
    return f"{left}{lo}, {hi}{right}"


def check_range(owner: str, name: str, value: Any, low: float | None = None,
                high: float | None = None, *, low_open: bool = False, high_open: bool = False,
                integer: bool = False, unit: str = "-", optional: bool = False) -> None:
    """Raise :class:`ConfigError` unless ``value`` is a finite number (an int if ``integer``)
    in the interval; ``None`` passes when ``optional``. The message names ``owner.name``, the
    interval and the unit, e.g. ``EnvConfig.goal_radius must be a number in (0, inf) [m]``."""
    if value is None and optional:
        return
    kind = "an integer" if integer else "a number"
    where = _interval(low, high, low_open, high_open)
    ok = isinstance(value, int if integer else int | float) and not isinstance(value, bool)
    if ok:
        v = float(value)
        ok = (math.isfinite(v)
              and (low is None or (v > low if low_open else v >= low))
              and (high is None or (v < high if high_open else v <= high)))
    if not ok:
        none = " or None" if optional else ""
        raise ConfigError(f"{owner}.{name} must be {kind} in {where} [{unit}]{none}, "
                          f"got {value!r}")


def check_interval(owner: str, name: str, value: Any, low: float | None = None,
                   high: float | None = None, *, low_open: bool = False, integer: bool = False,
                   unit: str = "-", optional: bool = False) -> None:
    """``value`` must be a pair ``(lo, hi)`` with ``lo <= hi``, both in the interval (``low``
    open if ``low_open``; ``high`` closed)."""
    if value is None and optional:
        return
    where = _interval(low, high, low_open, False)
    pair = isinstance(value, tuple | list) and len(value) == 2
    if pair:
        try:
            for k, v in enumerate(value):
                check_range(owner, f"{name}[{k}]", v, low, high, low_open=low_open,
                            integer=integer, unit=unit)
        except ConfigError:
            pair = False
    if not pair or value[0] > value[1]:
        raise ConfigError(f"{owner}.{name} must be a pair (low, high) with low <= high, both "
                          f"in {where} [{unit}], got {value!r}")


def check_choice(owner: str, name: str, value: Any, choices) -> None:
    """``value`` must be one of ``choices``."""
    if value not in tuple(choices):
        raise ConfigError(f"{owner}.{name} must be one of {', '.join(map(repr, choices))}, "
                          f"got {value!r}")


def check_bool(owner: str, name: str, value: Any) -> None:
    """``value`` must be a bool."""
    if not isinstance(value, bool):
        raise ConfigError(f"{owner}.{name} must be True or False, got {value!r}")

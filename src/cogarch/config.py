"""Validated configuration from TOML, JSON or a mapping (dataclasses with declared bounds).

A configuration is a frozen dataclass whose fields are ``bool``, ``int``, ``float``, ``str``, a
:class:`~enum.StrEnum`, a ``Literal`` of strings, a union of these (``int | Literal["auto"]``; the
first that fits is taken), ``X | None``, another configuration dataclass, or ``dict[str, X]`` of
one.
:func:`from_mapping` builds one from nested mappings and reports the first bad entry as one
:class:`~cogarch.errors.ConfigError` that names its key path (``concepts.object.n_categories:
must be an integer >= 1, got 0``): an unknown key, a wrong type, or a value outside the bounds a
field declares with :func:`bounded`. The same checks run when a dataclass is built in Python.
"""

from __future__ import annotations

import dataclasses
import enum
import json
import math
import tomllib
import types
import typing
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any, TypeVar

from cogarch.errors import ConfigError

__all__ = [
    "bounded",
    "check",
    "from_mapping",
    "load_config",
    "load_mapping",
    "merge_mapping",
    "to_mapping",
]

T = TypeVar("T")


def bounded(
    default: Any,
    *,
    low: float | None = None,
    high: float | None = None,
    strict: bool = False,
    choices: tuple[str, ...] | None = None,
) -> Any:
    """A dataclass field with a default and bounds: ``low ≤ v ≤ high`` (``low < v`` if strict),
    or one of ``choices`` for a string."""
    meta = {"low": low, "high": high, "strict": strict, "choices": choices}
    if isinstance(default, dict):
        return dataclasses.field(default_factory=lambda: dict(default), metadata=meta)
    if dataclasses.is_dataclass(default):
        return dataclasses.field(default_factory=lambda: default, metadata=meta)
    return dataclasses.field(default=default, metadata=meta)


def _describe(tp: Any) -> str:
    if tp is bool:
        return "true or false"
    if tp is int:
        return "an integer"
    if tp is float:
        return "a number"
    if tp is str:
        return "a string"
    if isinstance(tp, type) and issubclass(tp, enum.Enum):
        return "one of " + ", ".join(repr(m.value) for m in tp)
    if typing.get_origin(tp) is typing.Literal:
        return " or ".join(repr(v) for v in typing.get_args(tp))
    if typing.get_origin(tp) in (types.UnionType, typing.Union):
        return " or ".join(_describe(o) for o in typing.get_args(tp) if o is not type(None))
    if dataclasses.is_dataclass(tp) or typing.get_origin(tp) in (dict, Mapping):
        return "a table"
    return str(tp)


def _convert(tp: Any, value: Any, path: str) -> Any:
    """``value`` as type ``tp``, or a ConfigError naming ``path``."""
    origin = typing.get_origin(tp)
    if origin in (types.UnionType, typing.Union):
        options = typing.get_args(tp)
        if value is None and type(None) in options:
            return None
        inner = [o for o in options if o is not type(None)]
        if len(inner) == 1:
            return _convert(inner[0], value, path)
        for option in inner:
            try:
                return _convert(option, value, path)
            except ConfigError:
                continue
        raise ConfigError(f"{path}: must be {_describe(tp)}, got {value!r}")
    if origin is typing.Literal:
        if isinstance(value, str) and value in typing.get_args(tp):
            return value
        raise ConfigError(f"{path}: must be {_describe(tp)}, got {value!r}")
    if origin in (dict, Mapping):
        key_type, value_type = typing.get_args(tp)
        if not isinstance(value, Mapping):
            raise ConfigError(f"{path}: must be a table, got {value!r}")
        return {str(k): _convert(value_type, v, f"{path}.{k}") for k, v in value.items()}
    if origin in (tuple, list):
        (item_type, *_) = typing.get_args(tp)
        if isinstance(value, str | bytes) or not isinstance(value, list | tuple):
            raise ConfigError(f"{path}: must be a list, got {value!r}")
        return tuple(_convert(item_type, v, f"{path}[{i}]") for i, v in enumerate(value))
    if dataclasses.is_dataclass(tp):
        if isinstance(value, tp):
            return value
        if not isinstance(value, Mapping):
            raise ConfigError(f"{path}: must be a table, got {value!r}")
        return from_mapping(tp, value, f"{path}.")
    if isinstance(tp, type) and issubclass(tp, enum.Enum):
        try:
            return tp(value)
        except ValueError:
            raise ConfigError(f"{path}: must be {_describe(tp)}, got {value!r}") from None
    ok = {
        bool: lambda v: isinstance(v, bool),
        int: lambda v: isinstance(v, int) and not isinstance(v, bool),
        float: lambda v: isinstance(v, int | float) and not isinstance(v, bool),
        str: lambda v: isinstance(v, str),
    }[tp](value)
    if not ok:
        raise ConfigError(f"{path}: must be {_describe(tp)}, got {value!r}")
    if tp is float:
        value = float(value)
        if not math.isfinite(value):
            raise ConfigError(f"{path}: must be a finite number, got {value!r}")
    return value


def _check_bounds(field: dataclasses.Field, value: Any, path: str) -> None:
    low, high, strict, choices = (
        field.metadata.get(k) for k in ("low", "high", "strict", "choices")
    )
    values = value.values() if isinstance(value, dict) else [value]
    for v in values:
        if choices is not None and v not in choices:
            raise ConfigError(f"{path}: must be one of {', '.join(choices)}, got {v!r}")
        if not isinstance(v, int | float) or isinstance(v, bool):
            continue
        if low is not None and (v <= low if strict else v < low):
            raise ConfigError(f"{path}: must be {'>' if strict else '>='} {low}, got {v!r}")
        if high is not None and v > high:
            raise ConfigError(f"{path}: must be <= {high}, got {v!r}")


def check(config: Any, prefix: str = "") -> None:
    """Check every field of a configuration dataclass (types and bounds); for ``__post_init__``.

    Converts the field in place where the type allows it (an ``int`` for a ``float`` field, a
    string for an enum, a mapping for a nested configuration).
    """
    hints = typing.get_type_hints(type(config))
    for field in dataclasses.fields(config):
        path = f"{prefix}{field.name}"
        value = _convert(hints[field.name], getattr(config, field.name), path)
        _check_bounds(field, value, path)
        object.__setattr__(config, field.name, value)


def from_mapping(cls: type[T], data: Mapping[str, Any], prefix: str = "") -> T:
    """Build the configuration ``cls`` from ``data``; unknown keys and bad values are named."""
    if not isinstance(data, Mapping):
        raise ConfigError(f"{prefix.rstrip('.') or 'configuration'}: must be a table")
    names = {f.name for f in dataclasses.fields(cls)}  # type: ignore[arg-type]
    for key in data:
        if key not in names:
            raise ConfigError(f"{prefix}{key}: unknown key; known: {', '.join(sorted(names))}")
    hints = typing.get_type_hints(cls)
    values = {k: _convert(hints[k], v, f"{prefix}{k}") for k, v in data.items()}
    try:
        return cls(**values)
    except ConfigError as exc:
        if prefix and not str(exc).startswith(prefix):
            raise ConfigError(f"{prefix}{exc}") from None
        raise


def to_mapping(config: Any) -> dict[str, Any]:
    """The configuration as plain JSON / TOML values (enums as their strings)."""

    def plain(value: Any) -> Any:
        if dataclasses.is_dataclass(value):
            return {f.name: plain(getattr(value, f.name)) for f in dataclasses.fields(value)}
        if isinstance(value, dict):
            return {k: plain(v) for k, v in value.items()}
        if isinstance(value, tuple):
            return [plain(v) for v in value]
        if isinstance(value, enum.Enum):
            return value.value
        return value

    return plain(config)


def merge_mapping(base: Mapping[str, Any], overrides: Mapping[str, Any]) -> dict[str, Any]:
    """``base`` with ``overrides`` merged in: nested tables merge key by key, any other value
    of ``overrides`` replaces the one of ``base``."""
    out = dict(base)
    for key, value in overrides.items():
        if isinstance(value, Mapping) and isinstance(out.get(key), Mapping):
            out[key] = merge_mapping(out[key], value)
        else:
            out[key] = value
    return out


def load_mapping(path: str | Path) -> dict[str, Any]:
    """Read a ``.toml`` or ``.json`` file into a mapping (ConfigError naming the file)."""
    path = Path(path)
    try:
        text = path.read_bytes()
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read it ({exc.strerror or exc})") from None
    try:
        if path.suffix.lower() == ".toml":
            data = tomllib.loads(text.decode("utf-8"))
        elif path.suffix.lower() == ".json":
            data = json.loads(text)
        else:
            raise ConfigError(f"{path}: a configuration file ends in .toml or .json")
    except (tomllib.TOMLDecodeError, json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise ConfigError(f"{path}: not valid {path.suffix[1:].upper()} ({exc})") from None
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: must hold a table of settings")
    return data


def load_config(
    cls: type[T],
    path: str | Path,
    base: T | None = None,
    merge: Callable[[dict[str, Any], dict[str, Any]], dict[str, Any]] = merge_mapping,
) -> T:
    """The configuration ``cls`` from a ``.toml`` or ``.json`` file; errors name the file and
    the key. With ``base``, the file holds overrides of it (``merge``, by default
    :func:`merge_mapping`) instead of a whole configuration."""
    try:
        data = load_mapping(path)
        return from_mapping(cls, data if base is None else merge(to_mapping(base), data))
    except ConfigError as exc:
        message = str(exc)
        raise ConfigError(
            message if message.startswith(str(path)) else f"{path}: {message}"
        ) from None

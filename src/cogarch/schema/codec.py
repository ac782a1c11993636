"""Dataclasses to JSON values and back, checked against their declaration on the way.

:func:`to_json` turns a dataclass into the mapping ``json.dumps`` writes: fields in declaration
order, a field that may be absent left out when it is ``None``, tuples as lists. A value that
breaks its declaration (a NumPy integer where an ``int`` is declared, a missing list) is a bug
of the code that built it: a ``TypeError`` naming its key path.

:func:`from_json` reads a loaded JSON value back into the declared type, checking every type,
required key and fixed value on the way (:mod:`cogarch.schema.shapes` says what each
annotation allows); the first violation is a :class:`~cogarch.errors.DataError` naming its key
path, e.g. ``results.json: concept_accuracy.train.object: expected a number, got 'x'``.

Both follow JSON Schema (the schema :mod:`cogarch.schema.generate` writes from the same
declaration) but for two stricter points about values Python builds: an integer is an ``int``
(not ``1.0``, nor ``True``), and a boolean is a ``bool``.
"""

from __future__ import annotations

import reprlib
from collections.abc import Mapping
from typing import Any

from cogarch.errors import DataError
from cogarch.schema.shapes import (
    NO_CONST,
    Anything,
    Choice,
    ListOf,
    MapOf,
    Nullable,
    Record,
    Scalar,
    Shape,
    TupleOf,
    record_fields,
    shape_of,
)

__all__ = ["from_json", "to_json"]

_NAMES = {
    bool: "true or false",
    int: "an integer",
    float: "a number",
    str: "a string",
}

_repr = reprlib.Repr()
_repr.maxstring = _repr.maxother = 40
_repr.maxlist = _repr.maxdict = 4


class _Violation(Exception):
    def __init__(self, path: str, message: str) -> None:
        super().__init__(path, message)
        self.path, self.message = path, message


def _join(path: str, key: str) -> str:
    return f"{path}.{key}" if path else key


def _is_scalar(value: Any, kind: type) -> bool:
    """Whether ``value`` is a JSON value of scalar ``kind`` (``bool`` is no number)."""
    if kind is bool:
        return isinstance(value, bool)
    if isinstance(value, bool):
        return False
    return isinstance(value, (int, float) if kind is float else kind)


def _same(value: Any, expected: Any) -> bool:
    """JSON equality: ``1`` is ``1.0``, but ``True`` is not ``1``."""
    if isinstance(value, bool) or isinstance(expected, bool):
        return type(value) is type(expected) and value == expected
    return value == expected


def _convert(value: Any, shape: Shape, path: str, reading: bool) -> Any:
    """``value`` as JSON holds it (``reading``: as the declaration holds it), checked."""
    match shape:
        case Anything():
            return value
        case Scalar(kind):
            if not _is_scalar(value, kind):
                raise _Violation(path, f"expected {_NAMES[kind]}, got {_repr.repr(value)}")
            return value
        case Nullable(Scalar(kind)):
            if value is not None and not _is_scalar(value, kind):
                raise _Violation(path, f"expected {_NAMES[kind]} or null, got {_repr.repr(value)}")
            return value
        case Choice(values):
            if not any(_same(value, v) for v in values):
                allowed = ", ".join(repr(v) for v in values)
                raise _Violation(path, f"expected one of {allowed}, got {_repr.repr(value)}")
            return value
        case ListOf(item):
            _expect_list(value, path)
            return [_convert(v, item, f"{path}[{i}]", reading) for i, v in enumerate(value)]
        case TupleOf(items):
            _expect_list(value, path)
            if len(value) != len(items):
                raise _Violation(path, f"expected exactly {len(items)} items, got {len(value)}")
            converted = [
                _convert(v, s, f"{path}[{i}]", reading)
                for i, (v, s) in enumerate(zip(value, items, strict=True))
            ]
            return tuple(converted) if reading else converted
        case MapOf(inner):
            if not isinstance(value, Mapping):
                raise _Violation(path, f"expected an object, got {_repr.repr(value)}")
            out = {}
            for key, item in value.items():
                if not isinstance(key, str):
                    raise _Violation(_join(path, repr(key)), "a key must be a string")
                out[key] = _convert(item, inner, _join(path, key), reading)
            return out
        case Record(cls):
            return _read_record(value, cls, path) if reading else _write_record(value, cls, path)
    raise TypeError(f"no conversion for the shape {shape!r}")


def _expect_list(value: Any, path: str) -> None:
    if not isinstance(value, list | tuple):
        raise _Violation(path, f"expected a list, got {_repr.repr(value)}")


def _check_const(value: Any, const: Any, path: str) -> None:
    if const is not NO_CONST and not _same(value, const):
        raise _Violation(path, f"expected {const!r}, got {_repr.repr(value)}")


def _write_record(value: Any, cls: type, path: str) -> dict[str, Any]:
    if not isinstance(value, cls):
        raise _Violation(path, f"expected a {cls.__name__}, got {_repr.repr(value)}")
    out = {}
    for f in record_fields(cls):
        item = getattr(value, f.name)
        if item is None and not f.required:
            continue
        _check_const(item, f.const, _join(path, f.name))
        out[f.name] = _convert(item, f.shape, _join(path, f.name), reading=False)
    return out


def _read_record(value: Any, cls: type, path: str) -> Any:
    if not isinstance(value, Mapping):
        raise _Violation(path, f"expected an object, got {_repr.repr(value)}")
    fields = record_fields(cls)
    kwargs = {}
    for f in fields:
        where = _join(path, f.name)
        if f.name in value:
            _check_const(value[f.name], f.const, where)
            kwargs[f.name] = _convert(value[f.name], f.shape, where, reading=True)
        elif f.required:
            raise _Violation(where, "missing")
    known = {f.name for f in fields}
    for key in value:
        if key not in known:
            names = ", ".join(f.name for f in fields)
            raise _Violation(_join(path, str(key)), f"unknown key (known: {names})")
    return cls(**kwargs)


def to_json(value: Any) -> dict[str, Any]:
    """The JSON mapping of dataclass instance ``value`` (a ``TypeError`` naming the key path of a
    value that breaks its declaration)."""
    try:
        return _write_record(value, type(value), "")
    except _Violation as v:
        raise TypeError(f"{type(value).__name__}: {v.path or 'the value'}: {v.message}") from None


def from_json(hint: Any, value: Any, source: str, path: str = "") -> Any:
    """``value`` (a loaded JSON value) read as the annotation ``hint`` (a dataclass, or any
    annotation :mod:`cogarch.schema.shapes` knows); ``path`` is where ``value`` sits in its file.

    A violation is a :class:`~cogarch.errors.DataError` ``"{source}: {key path}: {problem}"``.
    """
    try:
        return _convert(value, shape_of(hint), path, reading=True)
    except _Violation as v:
        where = f"{source}: {v.path}" if v.path else source
        raise DataError(f"{where}: {v.message}") from None

"""Check a value against a JSON Schema of the subset :mod:`cogarch.schema.generate` writes.

The keywords understood are ``$ref`` (to ``#/$defs/...``), ``type``, ``const``, ``enum``,
``properties``, ``required``, ``additionalProperties``, ``items``, ``prefixItems``, ``minItems``
and ``oneOf`` of objects told apart by a const property (such as ``kind``), plus the
annotations ``$schema``, ``title``, ``description`` and ``$defs``; a schema with any other
keyword is refused rather than half-checked. The first violation raises a
:class:`~cogarch.errors.DataError` naming its key path, e.g.
``results.json: concept_accuracy.train.object: expected a number, got 'x'``.

The checks follow JSON Schema but for two stricter points, both about values Python builds
before ``json.dumps``: an integer is an ``int`` (not ``1.0``), and a tuple counts as an array.
"""

from __future__ import annotations

import json
import reprlib
from collections.abc import Mapping
from typing import Any

from cogarch.errors import DataError

_KEYWORDS = frozenset(
    {
        "$ref",
        "type",
        "const",
        "enum",
        "properties",
        "required",
        "additionalProperties",
        "items",
        "prefixItems",
        "minItems",
        "oneOf",
        "$schema",
        "title",
        "description",
        "$defs",
    }
)

_NAMES = {
    "null": "null",
    "boolean": "true or false",
    "integer": "an integer",
    "number": "a number",
    "string": "a string",
    "array": "a list",
    "object": "an object",
}

_repr = reprlib.Repr()
_repr.maxstring = _repr.maxother = 40
_repr.maxlist = _repr.maxdict = 4


def _is(value: Any, kind: str) -> bool:
    """Whether ``value`` is of JSON type ``kind`` (``bool`` is neither integer nor number)."""
    if kind in ("integer", "number") and isinstance(value, bool):
        return False
    return isinstance(
        value,
        {
            "null": type(None),
            "boolean": bool,
            "integer": int,
            "number": (int, float),
            "string": str,
            "array": (list, tuple),
            "object": Mapping,
        }[kind],
    )


class _Violation(Exception):
    def __init__(self, path: str, message: str) -> None:
        super().__init__(path, message)
        self.path, self.message = path, message


def _join(path: str, key: str) -> str:
    return f"{path}.{key}" if path else key


class _Checker:
    def __init__(self, root: Mapping[str, Any]) -> None:
        self.defs = root.get("$defs", {})

    def resolve(self, schema: Mapping[str, Any]) -> Mapping[str, Any]:
        while "$ref" in schema:
            ref = schema["$ref"]
            if not ref.startswith("#/$defs/") or ref[8:] not in self.defs:
                raise ValueError(f"unresolvable schema reference {ref!r}")
            schema = self.defs[ref[8:]]
        unknown = sorted(set(schema) - _KEYWORDS)
        if unknown:
            raise ValueError(f"schema keywords this validator does not check: {unknown}")
        return schema

    def check(self, value: Any, schema: Mapping[str, Any], path: str) -> None:
        schema = self.resolve(schema)
        if "oneOf" in schema:
            self.check(value, self.branch(value, schema["oneOf"], path), path)
        kinds = schema.get("type")
        if kinds is not None:
            kinds = [kinds] if isinstance(kinds, str) else kinds
            if not any(_is(value, k) for k in kinds):
                expected = " or ".join(_NAMES[k] for k in kinds)
                raise _Violation(path, f"expected {expected}, got {_repr.repr(value)}")
        if "const" in schema and not _same(value, schema["const"]):
            raise _Violation(path, f"expected {schema['const']!r}, got {_repr.repr(value)}")
        if "enum" in schema and not any(_same(value, v) for v in schema["enum"]):
            allowed = ", ".join(repr(v) for v in schema["enum"])
            raise _Violation(path, f"expected one of {allowed}, got {_repr.repr(value)}")
        if isinstance(value, Mapping):
            self.check_object(value, schema, path)
        elif isinstance(value, list | tuple):
            self.check_array(value, schema, path)

    def check_object(self, value: Mapping, schema: Mapping[str, Any], path: str) -> None:
        properties = schema.get("properties", {})
        required = set(schema.get("required", ()))
        for key, sub in properties.items():
            if key in value:
                self.check(value[key], sub, _join(path, key))
            elif key in required:
                raise _Violation(_join(path, key), "missing")
        extra = schema.get("additionalProperties", True)
        for key, item in value.items():
            if key in properties:
                continue
            if extra is False:
                known = ", ".join(properties)
                raise _Violation(_join(path, str(key)), f"unknown key (known: {known})")
            if not isinstance(key, str):
                raise _Violation(_join(path, repr(key)), "a key must be a string")
            if extra is not True:
                self.check(item, extra, _join(path, key))

    def check_array(self, value: list | tuple, schema: Mapping[str, Any], path: str) -> None:
        prefix = schema.get("prefixItems", [])
        items = schema.get("items", True)
        wanted = schema.get("minItems", 0)
        if len(value) < wanted or (items is False and len(value) > len(prefix)):
            size = f"exactly {len(prefix)}" if items is False else f"at least {wanted}"
            raise _Violation(path, f"expected {size} items, got {len(value)}")
        for i, item in enumerate(value):
            sub = prefix[i] if i < len(prefix) else items
            if sub is not True:
                self.check(item, sub, f"{path}[{i}]")

    def branch(self, value: Any, branches: list, path: str) -> Mapping[str, Any]:
        """The one branch of a ``oneOf`` whose value of the telling key ``value`` carries (the
        one property that is a const of a different value in every branch)."""
        resolved = [self.resolve(b) for b in branches]
        consts = [
            {k: s["const"] for k, s in b["properties"].items() if "const" in s} for b in resolved
        ]
        telling = [
            k
            for k in set.intersection(*(set(c) for c in consts))
            if len({json.dumps(c[k]) for c in consts}) == len(consts)
        ]
        if len(telling) != 1:
            raise ValueError("a oneOf must tell its branches apart by one const property")
        (key,) = telling
        if not isinstance(value, Mapping):
            raise _Violation(path, f"expected an object, got {_repr.repr(value)}")
        if key not in value:
            raise _Violation(_join(path, key), "missing")
        for b, c in zip(resolved, consts, strict=True):
            if _same(value[key], c[key]):
                return b
        allowed = ", ".join(repr(c[key]) for c in consts)
        raise _Violation(
            _join(path, key), f"expected one of {allowed}, got {_repr.repr(value[key])}"
        )


def _same(value: Any, expected: Any) -> bool:
    """JSON equality: ``1`` is ``1.0``, but ``True`` is not ``1``."""
    if isinstance(value, bool) or isinstance(expected, bool):
        return type(value) is type(expected) and value == expected
    return value == expected


def check(value: Any, schema: Mapping[str, Any], source: str) -> None:
    """Raise :class:`~cogarch.errors.DataError` ``"{source}: {key path}: {problem}"`` at the
    first place ``value`` breaks ``schema`` (a whole-document schema with its ``$defs``)."""
    try:
        _Checker(schema).check(value, schema, "")
    except _Violation as v:
        where = f"{source}: {v.path}" if v.path else source
        raise DataError(f"{where}: {v.message}") from None

"""A JSON Schema (draft 2020-12) generated from dataclasses, each field's docstring its description.

Each field's shape (:mod:`cogarch.schema.shapes`) becomes its schema: a scalar its ``type``, a
nullable scalar ``[type, "null"]``, a list ``items``, a tuple ``prefixItems`` of exactly its
items, a free-form mapping ``additionalProperties``, a choice ``const`` or ``enum``, anything
``{}``, and a dataclass a reference to its own definition under ``$defs``: an object of exactly
its fields, the required ones listed. A fixed field is a ``const``.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from cogarch.schema.shapes import (
    NO_CONST,
    SCALARS,
    Anything,
    Choice,
    ListOf,
    MapOf,
    Nullable,
    Record,
    Scalar,
    Shape,
    TupleOf,
    clean,
    record_fields,
)

SCHEMA_DIALECT = "https://json-schema.org/draft/2020-12/schema"


class _Builder:
    """Collects the definitions of the dataclasses reachable from the roots."""

    def __init__(self) -> None:
        self.defs: dict[str, dict[str, Any]] = {}

    def ref(self, cls: type) -> dict[str, Any]:
        name = cls.__name__
        if name not in self.defs:
            self.defs[name] = {}  # reserved first: a recursive reference ends here
            self.defs[name] = self.definition(cls)
        return {"$ref": f"#/$defs/{name}"}

    def definition(self, cls: type) -> dict[str, Any]:
        properties, required = {}, []
        for f in record_fields(cls):
            schema = self.of(f.shape) if f.const is NO_CONST else {"const": f.const}
            properties[f.name] = {"description": f.doc, **schema}
            if f.required:
                required.append(f.name)
        return {
            "description": clean(cls.__doc__ or ""),
            "type": "object",
            "properties": properties,
            "required": required,
            "additionalProperties": False,
        }

    def of(self, shape: Shape) -> dict[str, Any]:
        """The schema of one shape."""
        match shape:
            case Anything():
                return {}
            case Scalar(kind):
                return {"type": SCALARS[kind]}
            case Nullable(Scalar(kind)):
                return {"type": [SCALARS[kind], "null"]}
            case Record(cls):
                return self.ref(cls)
            case Choice(values):
                return {"const": values[0]} if len(values) == 1 else {"enum": list(values)}
            case ListOf(item):
                return {"type": "array", "items": self.of(item)}
            case TupleOf(items):
                return {
                    "type": "array",
                    "prefixItems": [self.of(s) for s in items],
                    "items": False,
                    "minItems": len(items),
                }
            case MapOf(value):
                return {"type": "object", "additionalProperties": self.of(value)}
        raise TypeError(f"no JSON Schema for the shape {shape!r}")


def json_schema(roots: Sequence[type], title: str, description: str) -> dict[str, Any]:
    """The schema of a value that is one of the dataclasses ``roots`` (told apart by a const
    field such as ``kind`` when there are several), with every definition under ``$defs``."""
    builder = _Builder()
    refs = [builder.ref(cls) for cls in roots]
    top = refs[0] if len(refs) == 1 else {"oneOf": refs}
    return {
        "$schema": SCHEMA_DIALECT,
        "title": title,
        "description": description,
        **top,
        "$defs": builder.defs,
    }

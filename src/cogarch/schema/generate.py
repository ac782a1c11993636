"""A JSON Schema (draft 2020-12) generated from dataclasses, each field's docstring its description.

A field's type annotation becomes its schema:

- ``int`` → integer, ``float`` → number, ``str`` → string, ``bool`` → boolean;
- ``X | None`` → ``X`` or null (``X`` one of the four above);
- ``list[T]`` → an array of ``T``; ``tuple[A, B]`` → an array of exactly an ``A`` and a ``B``;
- ``dict[str, T]`` → an object of ``T`` under any key (a free-form mapping);
- ``Literal["a", "b"]`` → one of these values;
- ``Any`` → any value;
- a dataclass → a reference to its own definition: an object of exactly its fields.

A field with a default may be absent (the default ``None`` stands for absence, not for a JSON
null). ``field(metadata={"const": v})`` fixes a field's value. A field's description is the string
written right after it (an attribute docstring), a definition's is the class docstring; every
field must have one, so that the documentation generated from the schema is complete.
"""

from __future__ import annotations

import ast
import dataclasses
import inspect
import textwrap
import types
import typing
from collections.abc import Sequence
from typing import Any

SCHEMA_DIALECT = "https://json-schema.org/draft/2020-12/schema"

_PRIMITIVES: dict[type, str] = {bool: "boolean", int: "integer", float: "number", str: "string"}


def _clean(text: str) -> str:
    return " ".join(inspect.cleandoc(text).split())


def field_docs(cls: type) -> dict[str, str]:
    """The attribute docstring of every field of dataclass ``cls`` (the string right after it)."""
    tree = ast.parse(textwrap.dedent(inspect.getsource(cls)))
    body = tree.body[0].body  # type: ignore[attr-defined]
    docs = {}
    for node, after in zip(body, body[1:], strict=False):
        if (
            isinstance(node, ast.AnnAssign)
            and isinstance(node.target, ast.Name)
            and isinstance(after, ast.Expr)
            and isinstance(after.value, ast.Constant)
            and isinstance(after.value.value, str)
        ):
            docs[node.target.id] = _clean(after.value.value)
    missing = [f.name for f in dataclasses.fields(cls) if f.name not in docs]
    if missing:
        raise TypeError(f"{cls.__name__}: fields without a docstring: {missing}")
    return docs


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
        hints = typing.get_type_hints(cls)
        docs = field_docs(cls)
        properties, required = {}, []
        for f in dataclasses.fields(cls):
            optional = (
                f.default is not dataclasses.MISSING or f.default_factory is not dataclasses.MISSING
            )
            hint = _without_none(hints[f.name]) if optional else hints[f.name]
            schema = {"const": f.metadata["const"]} if "const" in f.metadata else self.of(hint)
            properties[f.name] = {"description": docs[f.name], **schema}
            if not optional:
                required.append(f.name)
        return {
            "description": _clean(cls.__doc__ or ""),
            "type": "object",
            "properties": properties,
            "required": required,
            "additionalProperties": False,
        }

    def of(self, hint: Any) -> dict[str, Any]:
        """The schema of one type annotation."""
        if hint is Any:
            return {}
        if hint in _PRIMITIVES:
            return {"type": _PRIMITIVES[hint]}
        if dataclasses.is_dataclass(hint) and isinstance(hint, type):
            return self.ref(hint)
        origin, args = typing.get_origin(hint), typing.get_args(hint)
        if origin is typing.Literal:
            return {"const": args[0]} if len(args) == 1 else {"enum": list(args)}
        if origin in (types.UnionType, typing.Union):
            rest = [a for a in args if a is not type(None)]
            if len(rest) == 1 and len(args) == 2 and rest[0] in _PRIMITIVES:
                return {"type": [_PRIMITIVES[rest[0]], "null"]}
        if origin is list:
            return {"type": "array", "items": self.of(args[0])}
        if origin is tuple and Ellipsis not in args:
            return {
                "type": "array",
                "prefixItems": [self.of(a) for a in args],
                "items": False,
                "minItems": len(args),
            }
        if origin is dict and args[0] is str:
            return {"type": "object", "additionalProperties": self.of(args[1])}
        raise TypeError(f"no JSON Schema for the annotation {hint!r}")


def _without_none(hint: Any) -> Any:
    args = typing.get_args(hint)
    rest = [a for a in args if a is not type(None)]
    if typing.get_origin(hint) not in (types.UnionType, typing.Union) or len(rest) != 1:
        raise TypeError(f"a field that may be absent is annotated 'T | None', got {hint!r}")
    return rest[0]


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

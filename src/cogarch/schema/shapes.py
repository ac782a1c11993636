"""What a dataclass declares of a JSON value: the shape of each field's type annotation.

The JSON Schema (:mod:`cogarch.schema.generate`) and the conversion to and from JSON
(:mod:`cogarch.schema.codec`) both read a declaration through this module, so that they agree
by construction. A field's annotation becomes a shape:

- ``int``, ``float``, ``str``, ``bool`` → :class:`Scalar` (``float`` is any JSON number);
- ``X | None`` (``X`` a scalar) → :class:`Nullable`: ``X`` or null;
- ``list[T]`` → :class:`ListOf`; ``tuple[A, B]`` → :class:`TupleOf` (exactly an ``A`` and a
  ``B``);
- ``dict[str, T]`` → :class:`MapOf`: a ``T`` under any key (a free-form mapping);
- ``Literal["a", "b"]`` → :class:`Choice` of these values;
- ``Any`` → :class:`Anything`;
- a dataclass → :class:`Record`: an object of exactly its fields.

A field whose default is ``None`` may be absent (``None`` stands for absence, not for a JSON
null; it is annotated ``T | None`` and has the shape of ``T``); every other field is required,
a default only sparing the code that builds it from spelling it out.
``field(metadata={"const": v})`` fixes a field's value. A field's description is the string
written right after it (an attribute docstring), in its class or in the dataclass it inherits the
field from; every field must have one, so that the documentation generated from it is complete.
"""

from __future__ import annotations

import ast
import dataclasses
import functools
import inspect
import textwrap
import types
import typing
from dataclasses import dataclass
from typing import Any

#: The scalar types and the name JSON Schema gives each.
SCALARS: dict[type, str] = {bool: "boolean", int: "integer", float: "number", str: "string"}


@dataclass(frozen=True)
class Scalar:
    """A boolean, an integer, a number or a string."""

    type: type


@dataclass(frozen=True)
class Nullable:
    """A scalar or null."""

    inner: Scalar


@dataclass(frozen=True)
class ListOf:
    """A list of items of one shape."""

    item: Shape


@dataclass(frozen=True)
class TupleOf:
    """A list of exactly as many items as shapes, each of its own shape."""

    items: tuple[Shape, ...]


@dataclass(frozen=True)
class MapOf:
    """An object with any string keys, every value of one shape."""

    value: Shape


@dataclass(frozen=True)
class Choice:
    """One of a few fixed values."""

    values: tuple[Any, ...]


@dataclass(frozen=True)
class Anything:
    """Any JSON value."""


@dataclass(frozen=True)
class Record:
    """An object of exactly the fields of a dataclass."""

    cls: type


Shape = Scalar | Nullable | ListOf | TupleOf | MapOf | Choice | Anything | Record


@dataclass(frozen=True)
class Field:
    """One field of a dataclass as JSON sees it."""

    name: str
    shape: Shape
    required: bool
    """False for a field that may be absent (its default is None)."""
    const: Any
    """The field's fixed value, or :data:`NO_CONST`."""
    doc: str


#: ``Field.const`` of a field whose value is not fixed.
NO_CONST: Any = object()


def clean(text: str) -> str:
    """A docstring as one line."""
    return " ".join(inspect.cleandoc(text).split())


def _own_field_docs(cls: type) -> dict[str, str]:
    """The attribute docstrings written in ``cls``'s own body."""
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
            docs[node.target.id] = clean(after.value.value)
    return docs


def field_docs(cls: type) -> dict[str, str]:
    """The attribute docstring of every field of dataclass ``cls`` (the string right after it;
    a field ``cls`` declares again takes its own)."""
    docs: dict[str, str] = {}
    for base in reversed(cls.__mro__):
        if dataclasses.is_dataclass(base):
            docs.update(_own_field_docs(base))
    missing = [f.name for f in dataclasses.fields(cls) if f.name not in docs]
    if missing:
        raise TypeError(f"{cls.__name__}: fields without a docstring: {missing}")
    return docs


def shape_of(hint: Any) -> Shape:
    """The shape of one type annotation (a ``TypeError`` for one JSON cannot hold)."""
    if hint is Any:
        return Anything()
    if hint in SCALARS:
        return Scalar(hint)
    if dataclasses.is_dataclass(hint) and isinstance(hint, type):
        return Record(hint)
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if origin is typing.Literal:
        return Choice(args)
    if origin in (types.UnionType, typing.Union):
        rest = [a for a in args if a is not type(None)]
        if len(rest) == 1 and len(args) == 2 and rest[0] in SCALARS:
            return Nullable(Scalar(rest[0]))
    if origin is list:
        return ListOf(shape_of(args[0]))
    if origin is tuple and Ellipsis not in args:
        return TupleOf(tuple(shape_of(a) for a in args))
    if origin is dict and args[0] is str:
        return MapOf(shape_of(args[1]))
    raise TypeError(f"no JSON shape for the annotation {hint!r}")


def _without_none(hint: Any) -> Any:
    args = typing.get_args(hint)
    rest = [a for a in args if a is not type(None)]
    if typing.get_origin(hint) not in (types.UnionType, typing.Union) or len(rest) != 1:
        raise TypeError(f"a field that may be absent is annotated 'T | None', got {hint!r}")
    return rest[0]


@functools.cache
def record_fields(cls: type) -> tuple[Field, ...]:
    """The fields of dataclass ``cls``, in declaration order."""
    hints = typing.get_type_hints(cls)
    docs = field_docs(cls)
    out = []
    for f in dataclasses.fields(cls):
        required = f.default is not None
        hint = hints[f.name] if required else _without_none(hints[f.name])
        out.append(
            Field(
                f.name,
                shape_of(hint),
                required,
                f.metadata.get("const", NO_CONST),
                docs[f.name],
            )
        )
    return tuple(out)

"""A Markdown table of every key path of a schema, with its type and meaning.

One table per root definition of a schema written by :mod:`cogarch.schema.generate` (a ``oneOf``
gives one table per branch). Key paths are dotted; ``[]`` stands for every item of a list,
``<key>`` for every key of a free-form mapping and ``{a,b}`` for each of the keys ``a`` and ``b``.
"""

from __future__ import annotations

import json
from collections.abc import Iterator, Mapping
from typing import Any


def _type(schema: Mapping[str, Any], defs: Mapping[str, Any]) -> str:
    """A short type name: ``list[number]``, ``[string, number]``, ``{key: number}``, …"""
    if "$ref" in schema:
        return "object"
    if "const" in schema:
        return f"`{schema['const']!r}`".replace("'", '"')
    if "enum" in schema:
        return " or ".join(f'`"{v}"`' for v in schema["enum"])
    kind = schema.get("type")
    if kind is None:
        return "any"
    if isinstance(kind, list):
        return " or ".join(kind)
    if kind == "array" and "prefixItems" in schema:
        return "[" + ", ".join(_type(s, defs) for s in schema["prefixItems"]) + "]"
    if kind == "array":
        return f"list[{_type(schema['items'], defs)}]"
    if kind == "object" and "additionalProperties" in schema and "properties" not in schema:
        extra = schema["additionalProperties"]
        return "{key: " + ("any" if extra is True else _type(extra, defs)) + "}"
    return kind


def _fields(schema: Mapping[str, Any], defs: Mapping[str, Any]) -> Mapping[str, Any] | None:
    """The definition of fixed keys that ``schema`` refers to, if any."""
    if "$ref" in schema:
        return defs[schema["$ref"].removeprefix("#/$defs/")]
    return None


def _shape(schema: Mapping[str, Any]) -> str:
    """A key's schema but for its description: siblings of one shape share their inner rows."""
    return json.dumps({k: v for k, v in schema.items() if k != "description"}, sort_keys=True)


def _rows(
    definition: Mapping[str, Any], defs: Mapping[str, Any], prefix: str
) -> Iterator[tuple[str, str, str, str]]:
    """A row per key, then the keys inside it; sibling keys of the same definition (say
    ``model1`` and ``model2``) share one set of inner rows, under ``{model1,model2}``."""
    required = set(definition.get("required", ()))
    properties = definition["properties"]
    siblings: dict[str, list[str]] = {}
    for key, sub in properties.items():
        siblings.setdefault(_shape(sub), []).append(key)
    for key, sub in properties.items():
        yield (
            f"{prefix}{key}",
            _type(sub, defs),
            "yes" if key in required else "no",
            sub["description"],
        )
        group = siblings[_shape(sub)]
        if key == group[-1]:
            name = key if len(group) == 1 else "{" + ",".join(group) + "}"
            yield from _children(sub, defs, f"{prefix}{name}")


def _children(
    schema: Mapping[str, Any], defs: Mapping[str, Any], path: str
) -> Iterator[tuple[str, str, str, str]]:
    """Rows of the fixed keys inside ``schema``: its own, its items' or its mapping's values'."""
    inner = _fields(schema, defs)
    if inner is not None:
        yield from _rows(inner, defs, f"{path}.")
    elif schema.get("type") == "array" and isinstance(schema.get("items"), Mapping):
        yield from _children(schema["items"], defs, f"{path}[]")
    elif schema.get("type") == "object" and isinstance(schema.get("additionalProperties"), Mapping):
        yield from _children(schema["additionalProperties"], defs, f"{path}.<key>")


def _cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def schema_markdown(schema: Mapping[str, Any], heading: str, intro: str) -> str:
    """The document: ``# heading``, ``intro``, then per root a section with its key table."""
    defs = schema["$defs"]
    roots = schema["oneOf"] if "oneOf" in schema else [schema]
    out = [f"# {heading}", "", intro.strip(), ""]
    for root in roots:
        name = root["$ref"].removeprefix("#/$defs/")
        definition = defs[name]
        out += [f"## {name}", "", definition["description"], ""]
        out += ["| Key | Type | Required | Meaning |", "| --- | --- | --- | --- |"]
        for path, kind, required, meaning in _rows(definition, defs, ""):
            out.append(f"| `{path}` | {_cell(kind)} | {required} | {_cell(meaning)} |")
        out.append("")
    return "\n".join(out)

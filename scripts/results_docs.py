"""Regenerate the schema of ``results.json`` and its documentation from their declaration.

Writes ``src/cogarch/schema/results.schema.json`` (the JSON Schema generated from the
dataclasses of ``cogarch.results_schema``) and ``docs/results.md`` (a table of every key path,
its type and meaning, per kind of results). ``--check`` writes nothing and exits with status 1
if either file differs from what it would write.

    python scripts/results_docs.py [--check]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from cogarch.results_schema import (
    SCHEMA_RESOURCE,
    results_json_schema,
    results_markdown,
    schema_text,
)
from cogarch.tabletop.experiment.figures import write_atomically

ROOT = Path(__file__).resolve().parent.parent


def outputs() -> dict[Path, str]:
    """Each generated file (relative to the repository) and its text."""
    schema = results_json_schema()
    return {
        Path("src", "cogarch", *SCHEMA_RESOURCE): schema_text(schema),
        Path("docs", "results.md"): results_markdown(schema),
    }


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--check", action="store_true", help="only compare, write nothing")
    args = parser.parse_args()
    stale = []
    for rel, text in outputs().items():
        path = ROOT / rel
        current = path.read_text(encoding="utf-8") if path.exists() else None
        if current == text:
            continue
        stale.append(rel)
        if not args.check:
            write_atomically(path, text.encode())
    for rel in stale:
        print(f"{rel}: {'out of date' if args.check else 'written'}")
    return 1 if args.check and stale else 0


if __name__ == "__main__":
    sys.exit(main())

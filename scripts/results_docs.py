"""Regenerate the schema of ``results.json`` and its documentation from the results' dataclasses.

Writes ``src/cogarch/schema/results.schema.json`` (the JSON Schema generated from the dataclass
of every kind of results: the platform's ``learn`` (``cogarch.results_schema``) and the tabletop
task's ``experiment`` and ``teach``) and ``docs/results.md`` (a table of every key path, its
type and meaning, per kind). ``--check`` writes nothing and exits with status 1 if either file
differs from what it would write.

    python scripts/results_docs.py [--check]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from cogarch.persistence import write_atomically
from cogarch.results_schema import (
    SCHEMA_RESOURCE,
    LearnResults,
    results_json_schema,
    results_markdown,
    schema_text,
)
from cogarch.tabletop.experiment.results import DOC_NOTES, ExperimentResults
from cogarch.tabletop.teach.results import TeachResults

ROOT = Path(__file__).resolve().parent.parent

#: Every kind of results, in the order of the documentation.
KINDS = (ExperimentResults, LearnResults, TeachResults)


def outputs() -> dict[Path, str]:
    """Each generated file (relative to the repository) and its text."""
    schema = results_json_schema(KINDS)
    return {
        Path("src", "cogarch", *SCHEMA_RESOURCE): schema_text(schema),
        Path("docs", "results.md"): results_markdown(schema, DOC_NOTES),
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

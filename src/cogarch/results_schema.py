"""The results a cogarch command writes as ``results.json``: the shared parts, ``learn``'s, and
the kinds, with reading, writing and checking a file.

Every ``results.json`` is one dataclass, a :class:`Results`: its ``version`` (the layout's,
:data:`RESULTS_VERSION`) and ``kind`` (what wrote it) first. A kind is registered with
:func:`register_results` (on import, or through the entry-point group ``cogarch.results``,
``kind = "module:Class"``, looked up when a kind is not registered yet), so that a task built
on the platform declares its own results beside the platform's
(:class:`cogarch.plugins.Registry`):

- ``"learn"`` — :class:`LearnResults`, written by ``cogarch learn`` (the architecture learnt
  from a robot's own data directory; :mod:`cogarch.data.learn`);
- any other kind a task declares under the entry-point group ``cogarch.results``.

The parts several kinds hold are declared once, here, keyed by concept name wherever they are
per concept (any concept names): :data:`ConceptScores` (paper Table 1's measure),
:data:`CategoryCounts`, :data:`CategoryNames`, :data:`LogLikelihood` (Fig. 11) and
:class:`Timing`.

The code builds the dataclasses and :func:`write_results` writes them
(:func:`cogarch.schema.codec.to_json`); :func:`validate_results` reads a loaded mapping back into
its kind's dataclass, checking types and required keys (:func:`cogarch.schema.codec.from_json`),
and :func:`load_results` reads a file. :func:`results_json_schema` turns the kinds into the JSON
Schema shipped as ``cogarch/schema/results.schema.json`` and :func:`results_markdown` into
``docs/results.md`` (``scripts/results_docs.py`` regenerates both; the tests check they are up to
date). A change of a key's meaning or type is a new :data:`RESULTS_VERSION`.
"""

from __future__ import annotations

import functools
import json
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any, Final, Literal, TypeVar

from cogarch.errors import DataError, ModelFileError
from cogarch.persistence import write_atomically
from cogarch.plugins import Registry
from cogarch.schema.codec import from_json, to_json
from cogarch.schema.generate import json_schema
from cogarch.schema.markdown import schema_markdown

__all__ = [
    "ENTRY_POINT_GROUP",
    "RESULTS_FILE",
    "RESULTS_VERSION",
    "SCHEMA_RESOURCE",
    "CategoryCounts",
    "CategoryNames",
    "ConceptScores",
    "LearnData",
    "LearnResults",
    "LogLikelihood",
    "Results",
    "Timing",
    "load_results",
    "register_results",
    "results_class",
    "results_json_schema",
    "results_kinds",
    "results_markdown",
    "schema_text",
    "shipped_schema",
    "validate_results",
    "write_results",
]

#: The version of ``results.json`` this cogarch writes and reads.
RESULTS_VERSION: Final = 1

#: The file's name in a run directory.
RESULTS_FILE: Final = "results.json"

#: Where the generated schema is shipped, relative to the ``cogarch`` package.
SCHEMA_RESOURCE: Final = ("schema", "results.schema.json")

#: The entry-point group a package declares its kinds of results in (``kind = "module:Class"``).
ENTRY_POINT_GROUP: Final = "cogarch.results"

ConceptScores = dict[str, float]
"""A number per concept, by concept name (as paper Table 1 gives one per concept)."""

CategoryCounts = dict[str, int]
"""A number of categories per concept and ``top``, by name."""

CategoryNames = dict[str, list[str]]
"""Per concept, the label that names each of its categories, in category order."""

LogLikelihood = dict[str, list[float]]
"""Paper Fig. 11: per module (each concept, ``top``, and ``bhmm`` when the model has one), the
log-likelihood after each Gibbs sweep of every learning round."""


@dataclass(frozen=True, kw_only=True)
class Results:
    """What every ``results.json`` holds first: the version of its layout and what wrote it."""

    version: int = field(default=RESULTS_VERSION, metadata={"const": RESULTS_VERSION})
    """The version of this file's layout (RESULTS_VERSION of the cogarch that wrote it)."""
    kind: str
    """What wrote the file: the kind its dataclass is registered as (``register_results``)."""


@dataclass(frozen=True, kw_only=True)
class Timing:
    """Wall-clock times of the learning (they vary between runs; not from the paper)."""

    total_s: float
    """The whole run, in seconds (a resumed run counts only its own part)."""
    learn_s_per_episode: list[float]
    """Seconds of online learning (Algorithm 1) after each episode, in order."""


# --- the results of learning from a robot's own data ----------------------------------------


@dataclass(frozen=True, kw_only=True)
class LearnData:
    """What the data directory held."""

    n_rows: int
    """Number of time steps (rows) learnt from, over all episodes."""
    n_episodes: int
    """Number of episodes."""
    modalities: dict[str, int]
    """Each sensor modality's name and dimension (its number of columns)."""
    has_utterances: bool
    """Whether the data held utterances (words for the language module)."""
    has_labels: bool
    """Whether the data held ground-truth labels (then ``concept_accuracy`` is given)."""


R = TypeVar("R", bound=type[Results])

#: The dataclass of each kind of results, registered or declared by an installed package.
_KINDS: Final = Registry[Results](ENTRY_POINT_GROUP, "kind of results", "kind", DataError)


def register_results(cls: R) -> R:
    """Class decorator: make dataclass ``cls`` the results of the kind its ``kind`` field's
    default names (declared ``kind: Literal["name"] = "name"``)."""
    kind = cls.__dataclass_fields__["kind"].default
    if not isinstance(kind, str):
        raise TypeError(f"{cls.__name__}: declare kind: Literal['name'] = 'name'")
    _KINDS.register(kind)(cls)
    return cls


@register_results
@dataclass(frozen=True, kw_only=True)
class LearnResults(Results):
    """The results of ``cogarch learn``: the architecture learnt from a robot's own data."""

    kind: Literal["learn"] = "learn"
    """What wrote the file: ``cogarch learn``."""
    config: dict[str, Any]
    """The AgentConfig learnt with, as a mapping of its fields."""
    data: LearnData
    """The data learnt from."""
    n_categories: CategoryCounts
    """Each concept's number of categories K, by concept name, and ``top``'s
    (``max_categories`` for a concept with ``n_categories = "auto"``)."""
    n_categories_in_use: CategoryCounts | None = None
    """Per concept and ``top``, the categories in use (the most probable category of at least
    one row learnt); absent from files written before it was added."""
    concept_accuracy: ConceptScores | None = None
    """Paper Table 1 for this data: per labelled concept, the Hungarian-matched accuracy of its
    categories; present only when the data held labels."""
    category_names: CategoryNames | None = None
    """Per labelled concept, the label that names each of its categories (Hungarian matching
    on the learnt rows); present only when the data held labels."""
    log_likelihood: LogLikelihood
    """Paper Fig. 11 for this data: per concept, ``top`` and ``bhmm``, the log-likelihood per
    Gibbs sweep."""
    timing: Timing
    """Wall-clock times of the learning."""


# --- the kinds ------------------------------------------------------------------------------


def results_class(kind: str) -> type[Results]:
    """The dataclass registered (or declared by an installed package) for ``kind``; a
    :class:`~cogarch.errors.DataError` naming the known kinds if there is none."""
    cls: type[Results] = _KINDS.factory(kind)  # type: ignore[assignment]
    return cls


def results_kinds() -> tuple[str, ...]:
    """Every kind registered or declared by an installed package, in name order."""
    return _KINDS.names()


# --- writing, checking and reading ------------------------------------------------------------


def write_results(results: Results, directory: str | os.PathLike[str]) -> dict[str, Any]:
    """Write ``results`` as ``directory/results.json`` (atomically: a reader sees the previous
    file or the whole new one) and return the mapping written."""
    mapping = to_json(results)
    write_atomically(Path(directory) / RESULTS_FILE, json.dumps(mapping, indent=1).encode())
    return mapping


def validate_results(results: Any, source: str = RESULTS_FILE) -> Results:
    """``results`` (a loaded ``results.json``) read into the dataclass of its kind, every type
    and required key checked; a :class:`~cogarch.errors.DataError` names the first bad key path,
    e.g. ``results.json: concept_accuracy.train.object: expected a number, got 'x'``.
    ``source`` is the name the message starts with."""
    if not isinstance(results, Mapping):
        raise DataError(f"{source}: expected an object of results, got {type(results).__name__}")
    if "kind" not in results:
        raise DataError(f"{source}: kind: missing")
    kinds = results_kinds()
    from_json(Literal[kinds], results["kind"], source, "kind")  # type: ignore[valid-type]
    return from_json(results_class(results["kind"]), results, source)


def load_results(path: str | os.PathLike[str]) -> dict[str, Any]:
    """Read a ``results.json`` (or a run directory holding one), check its version and validate.

    A missing or unreadable file or another ``version`` is a
    :class:`~cogarch.errors.ModelFileError` naming it; a file that is not JSON or breaks its
    kind's declaration is a :class:`~cogarch.errors.DataError`.
    """
    path = Path(path)
    if path.is_dir():
        path = path / RESULTS_FILE
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ModelFileError(f"{path}: cannot read the results ({exc.strerror})") from exc
    try:
        results = json.loads(text)
    except json.JSONDecodeError as exc:
        raise DataError(f"{path}: not JSON ({exc})") from exc
    if not isinstance(results, dict):
        raise DataError(f"{path}: expected an object of results, got {type(results).__name__}")
    if "version" not in results:
        raise ModelFileError(f"{path}: no 'version' (written before results were versioned)")
    if results["version"] != RESULTS_VERSION or isinstance(results["version"], bool):
        raise ModelFileError(
            f"{path}: results version {results['version']!r}; this cogarch reads version "
            f"{RESULTS_VERSION}"
        )
    validate_results(results, str(path))
    return results


# --- the schema and its documentation ---------------------------------------------------------


def results_json_schema(kinds: Sequence[type[Results]]) -> dict[str, Any]:
    """The JSON Schema of a ``results.json`` of one of ``kinds``, generated from their
    dataclasses."""
    names = ", ".join(f'"{cls.__dataclass_fields__["kind"].default}"' for cls in kinds)
    return json_schema(
        kinds,
        title="cogarch results.json",
        description=f"Results of cogarch, version {RESULTS_VERSION}, of the kind {names}.",
    )


_DOC_INTRO = """\
<!-- Generated by scripts/results_docs.py from the results' dataclasses; do not edit. -->

Every `results.json` carries `version` (the layout's version, now {version}) and `kind`, which
says which of the tables below applies. The JSON Schema of the file is shipped as
`cogarch/schema/results.schema.json`; `cogarch.results_schema.load_results(path)` reads a file,
checks its version and validates it.

In key paths, `[]` stands for every item of a list, `<key>` for every key of a mapping and
`{{a,b}}` for each of the keys `a` and `b`. A mapping keyed by concept name (`<key>`) holds the
concepts of the run's configuration, whatever their names.
"""


def results_markdown(schema: dict[str, Any], notes: Sequence[str] = ()) -> str:
    """``docs/results.md``: the key table of each kind of results, generated from ``schema``;
    ``notes`` (Markdown paragraphs, such as a task's canonical names) follow the introduction."""
    intro = "\n\n".join([_DOC_INTRO.format(version=RESULTS_VERSION).strip(), *notes])
    return schema_markdown(schema, "`results.json`", intro)


def schema_text(schema: dict[str, Any]) -> str:
    """A schema as the shipped file spells it: keys in declaration order, indented by two."""
    return json.dumps(schema, indent=2, ensure_ascii=False) + "\n"


@functools.cache
def shipped_schema() -> dict[str, Any]:
    """The JSON Schema shipped with the package (``cogarch/schema/results.schema.json``)."""
    resource = resources.files("cogarch").joinpath(*SCHEMA_RESOURCE)
    return json.loads(resource.read_text(encoding="utf-8"))

"""Planted datasets: dataset directories whose structure is known, to test and measure learning.

:func:`plant` draws, from a :class:`PlantedSpec` and a seed, a :class:`~cogarch.data.Dataset`
in which every row belongs to one planted category of every concept (uniformly and
independently drawn), and the agent configuration that learns it. :meth:`Planted.write` writes
both as a dataset directory (the format of examples/tabletop_dataset/README.md) with its
``agent.toml``, which ``cogarch learn --data DIR --config DIR/agent.toml`` learns. The
structure is that of the paper's observations (§3.1): every concept reads its own sensor
modalities and the words that name its categories; concepts and modalities have any names.

- **Sensors** (:class:`PlantedSensor`): each category has a profile over the sensor's columns
  (a share ``1 - noise`` on the category's own columns, ``noise`` spread over all). A row is
  either **counts** (a multinomial draw of about ``scale`` tokens from the profile), **dense**
  non-negative reals (the profile times Gamma noise, scaled so that the row's largest value is
  ``scale``, times ``10**u`` with ``u`` uniform in ``[-spread, spread]``: rows of very different
  magnitudes), or **onehot** (the category itself, a random one with probability ``noise``,
  optionally named in ``[labels]``, as the paper's motion and reward signs are).
- **Words** (:class:`PlantedConcept` ``words``): a list of words per category. A row's
  utterance names, in the concepts' order, each worded concept with probability
  ``mention_probability`` by one of its category's words, each optionally preceded and followed
  by a function word (``before``, ``after``); with probability ``noise_probability`` one of the
  ``noise_words`` is inserted at a random place, and a category's word is misheard (replaced
  by a random word of the vocabulary) with probability ``word_error_rate``
  (:class:`PlantedSpeech`).
- **Labels**: ``labels.csv`` has one column per concept (the planted category's name), and
  ``episodes.txt`` splits the rows into ``n_episodes`` contiguous episodes.

:meth:`Planted.sentences` draws clean planted sentences with the concepts they name, and
:func:`understood` scores a learnt model's understanding of them (Fig. 5C): the share of
sentences whose understood category of each named concept is the planted one; :func:`described`
scores the robot's sentences about the rows (Fig. 5D) as the paper's Fig. 10 does.
"""

from __future__ import annotations

import json
import math
import os
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from cogarch.agent_config import AgentConfig
from cogarch.data.atomic import fresh_directory
from cogarch.data.dataset import Dataset, write_dataset
from cogarch.errors import InputError
from cogarch.language.tokenize import DEFAULT_TOKENIZER, tokenize
from cogarch.names import TOP, WORDS
from cogarch.persistence import as_generator

if TYPE_CHECKING:
    from cogarch.agent import IntegratedModel

__all__ = [
    "AGENT_FILE",
    "Planted",
    "PlantedConcept",
    "PlantedSensor",
    "PlantedSentence",
    "PlantedSpec",
    "PlantedSpeech",
    "described",
    "plant",
    "toml_text",
    "understood",
]

AGENT_FILE = "agent.toml"
Kind = Literal["counts", "dense", "onehot"]
_KINDS = ("counts", "dense", "onehot")
_BARE = re.compile(r"[A-Za-z0-9_-]+")
_AGENT_COMMENT = """\
The agent that learns this planted dataset (cogarch.data.planted), run in its directory:
  cogarch learn --data . --config agent.toml --out RUN
Each concept reads its sensors (modality = token mass ω) and, if it has words, the words."""


@dataclass(frozen=True)
class PlantedSensor:
    """A sensor modality of a concept (module docstring): ``dim`` columns (the number of
    categories for ``onehot``), ``kind``, ``scale``, ``noise``, ``spread`` (dense: orders of
    magnitude between rows), ``labelled`` (onehot: its values named in ``[labels]`` by the
    categories' names) and ``weight``, its token mass ω in the agent configuration."""

    dim: int = 12
    kind: Kind = "counts"
    scale: float = 50.0
    noise: float = 0.1
    spread: float = 0.0
    labelled: bool = False
    weight: float = 100.0


@dataclass(frozen=True)
class PlantedConcept:
    """A concept: its categories, its sensors by modality name and, optionally, its words.

    ``words`` holds a tuple of words per category (``None``: the concept has no words and its
    configuration lists none); ``before`` / ``after`` the function words that may come before
    / after its word in a sentence; ``names`` the categories' names (``<concept>_<k>`` by
    default); ``word_weight`` the ω of its words.
    """

    n_categories: int = 3
    sensors: Mapping[str, PlantedSensor] = field(default_factory=lambda: {"s": PlantedSensor()})
    words: Sequence[Sequence[str]] | None = None
    before: Sequence[str] = ()
    after: Sequence[str] = ()
    names: Sequence[str] | None = None
    word_weight: float = 50.0


@dataclass(frozen=True)
class PlantedSpeech:
    """How the rows' utterances are made (module docstring); ``joiner`` joins the words of a
    sentence ("" for a script without spaces, read by a segmenting tokenizer)."""

    tokenizer: str = DEFAULT_TOKENIZER
    joiner: str = " "
    mention_probability: float = 0.9
    function_probability: float = 0.7
    noise_words: Sequence[str] = ()
    noise_probability: float = 0.0
    word_error_rate: float = 0.0
    silence_probability: float = 0.0


@dataclass(frozen=True)
class PlantedSpec:
    """A planted dataset: concepts by name, rows, episodes, speech and the agent's settings.

    ``speech`` ``None`` (or no concept with words) writes no ``utterances.txt`` and an agent
    without a language module. ``top_categories`` is the top concept's K; ``agent`` holds
    further sections of the agent configuration (``{"sampler": {"n_iter": 30}}``), merged
    section by section.
    """

    concepts: Mapping[str, PlantedConcept]
    n_rows: int = 200
    n_episodes: int = 1
    speech: PlantedSpeech | None = field(default_factory=PlantedSpeech)
    top_categories: int = 12
    agent: Mapping[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class PlantedSentence:
    """A planted sentence and the name of the planted category of each concept it names."""

    text: str
    meaning: dict[str, str]


@dataclass
class Planted:
    """A drawn planted dataset: the data, the agent that learns it, the planted categories
    (index per row, by concept), the category names and each sensor's ``(K, dim)`` category
    profiles; :meth:`write` writes the directory."""

    spec: PlantedSpec
    dataset: Dataset
    agent: AgentConfig
    categories: dict[str, np.ndarray]
    names: dict[str, tuple[str, ...]]
    agent_mapping: dict[str, Any]
    profiles: dict[str, np.ndarray]

    def more(self, n_rows: int, random_state: int | np.random.Generator | None = None) -> Planted:
        """``n_rows`` new rows (one episode) from the same categories' profiles."""
        spec = replace(self.spec, n_rows=n_rows, n_episodes=1)
        _check(spec)
        return _draw(spec, self.profiles, as_generator(random_state))

    def write(
        self,
        path: str | os.PathLike[str],
        fmt: Literal["txt", "csv", "npy"] = "txt",
        agent: bool = True,
    ) -> Path:
        """Write the dataset directory, with its ``agent.toml`` unless ``agent`` is false (new
        rows for ``predict``), all at once or not at all."""
        with fresh_directory(path, InputError) as tmp:
            write_dataset(self.dataset, tmp, fmt)
            if agent:
                text = toml_text(self.agent_mapping, _AGENT_COMMENT)
                (tmp / AGENT_FILE).write_text(text, encoding="utf-8")
        return Path(path)

    def sentences(
        self, n: int, random_state: int | np.random.Generator | None = None
    ) -> list[PlantedSentence]:
        """``n`` clean planted sentences (no noise word, no word error), each naming at least
        one concept; drawn as the rows' utterances are, from ``random_state``."""
        speech = self.spec.speech
        if speech is None or not _worded(self.spec):
            raise InputError("this planted dataset has no words, hence no sentences")
        rng = as_generator(random_state)
        clean = replace(speech, noise_words=(), noise_probability=0.0, word_error_rate=0.0)
        out = []
        while len(out) < n:
            drawn = {c: int(rng.integers(p.n_categories)) for c, p in self.spec.concepts.items()}
            words, named = _sentence(self.spec, clean, drawn, rng, ())
            if named:
                meaning = {c: self.names[c][drawn[c]] for c in named}
                out.append(PlantedSentence(speech.joiner.join(words), meaning))
        return out


def _worded(spec: PlantedSpec) -> list[str]:
    return [name for name, c in spec.concepts.items() if c.words is not None]


def _check(spec: PlantedSpec) -> None:
    if not spec.concepts:
        raise InputError("a planted dataset needs at least one concept")
    if spec.n_rows < 1 or spec.n_episodes < 1 or spec.n_episodes > spec.n_rows:
        raise InputError(
            f"n_rows ({spec.n_rows}) and n_episodes ({spec.n_episodes}) must be >= 1, with at "
            "least one row per episode"
        )
    sensors: set[str] = set()
    for name, concept in spec.concepts.items():
        if name == TOP:
            raise InputError(f"concept {TOP!r}: the name is the top concept's")
        if concept.n_categories < 1 or not concept.sensors:
            raise InputError(f"concept {name!r}: needs >= 1 category and >= 1 sensor")
        k = concept.n_categories
        if concept.names is not None and not len(concept.names) == len(set(concept.names)) == k:
            raise InputError(f"concept {name!r}: needs {concept.n_categories} distinct names")
        if concept.words is not None and (
            len(concept.words) != concept.n_categories or not all(concept.words)
        ):
            raise InputError(f"concept {name!r}: needs a non-empty word list per category")
        for modality, sensor in concept.sensors.items():
            if modality in sensors or modality == WORDS:
                raise InputError(f"sensor {modality!r}: a modality name must be used once")
            sensors.add(modality)
            _check_sensor(modality, sensor, concept.n_categories)


def _check_sensor(modality: str, sensor: PlantedSensor, k: int) -> None:
    if sensor.kind not in _KINDS:
        raise InputError(f"sensor {modality!r}: kind must be one of {', '.join(_KINDS)}")
    if sensor.kind == "onehot" and sensor.dim != k:
        raise InputError(f"sensor {modality!r}: a onehot sensor has one column per category")
    if sensor.kind != "onehot" and sensor.labelled:
        raise InputError(f"sensor {modality!r}: only a onehot sensor can be labelled")
    if sensor.dim < k or not sensor.scale > 0 or not 0 <= sensor.noise <= 1 or sensor.spread < 0:
        raise InputError(
            f"sensor {modality!r}: needs dim >= {k} categories, scale > 0, noise in [0, 1] "
            "and spread >= 0"
        )


def _profiles(rng: np.random.Generator, k: int, sensor: PlantedSensor) -> np.ndarray:
    """``(k, dim)`` column distributions: each category owns dim / k columns (shuffled)."""
    owner = rng.permutation(np.arange(sensor.dim) % k)
    own = (owner[None, :] == np.arange(k)[:, None]) * rng.dirichlet(np.ones(sensor.dim), k)
    own /= own.sum(axis=1, keepdims=True)
    return (1.0 - sensor.noise) * own + sensor.noise / sensor.dim


def _rows(
    rng: np.random.Generator, truth: np.ndarray, profiles: np.ndarray, sensor: PlantedSensor
) -> np.ndarray:
    """The sensor's rows for the planted categories ``truth``."""
    n, k = truth.size, profiles.shape[0]
    if sensor.kind == "onehot":
        flip = rng.random(n) < sensor.noise
        value = np.where(flip, rng.integers(k, size=n), truth)
        return np.eye(k)[value]
    profile = profiles[truth]
    if sensor.kind == "counts":
        low, high = max(1, math.ceil(sensor.scale / 2)), max(1, math.floor(sensor.scale * 1.5))
        totals = rng.integers(low, high + 1, size=n)
        return rng.multinomial(totals, profile).astype(np.float64)
    dense = profile * rng.gamma(4.0, 0.25, size=profile.shape)
    dense *= sensor.scale / dense.max(axis=1, keepdims=True)
    return dense * 10.0 ** rng.uniform(-sensor.spread, sensor.spread, size=(n, 1))


def _sentence(
    spec: PlantedSpec,
    speech: PlantedSpeech,
    categories: Mapping[str, int],
    rng: np.random.Generator,
    vocabulary: Sequence[str],
) -> tuple[list[str], list[str]]:
    """One utterance's words for a row of ``categories``, and the concepts it names."""
    words: list[str] = []
    named = []
    for name, concept in spec.concepts.items():
        if concept.words is None or rng.random() >= speech.mention_probability:
            continue
        named.append(name)
        if concept.before and rng.random() < speech.function_probability:
            words.append(str(rng.choice(concept.before)))
        choices = concept.words[categories[name]]
        word = str(choices[rng.integers(len(choices))])
        if vocabulary and rng.random() < speech.word_error_rate:
            word = str(vocabulary[rng.integers(len(vocabulary))])
        words.append(word)
        if concept.after and rng.random() < speech.function_probability:
            words.append(str(rng.choice(concept.after)))
    if words and speech.noise_words and rng.random() < speech.noise_probability:
        noise = str(rng.choice(speech.noise_words))
        words.insert(int(rng.integers(len(words) + 1)), noise)
    return words, named


def _utterances(
    spec: PlantedSpec, categories: Mapping[str, np.ndarray], rng: np.random.Generator
) -> list[tuple[str, ...]]:
    speech = spec.speech
    assert speech is not None
    vocabulary = sorted(
        {
            *(w for c in spec.concepts.values() for ws in c.words or () for w in ws),
            *(w for c in spec.concepts.values() for w in (*c.before, *c.after)),
            *speech.noise_words,
        }
    )
    rows = []
    for j in range(spec.n_rows):
        if rng.random() < speech.silence_probability:
            rows.append(())
            continue
        drawn = {c: int(v[j]) for c, v in categories.items()}
        words, _ = _sentence(spec, speech, drawn, rng, vocabulary)
        rows.append((speech.joiner.join(words),) if words else ())
    return rows


def _agent_mapping(spec: PlantedSpec) -> dict[str, Any]:
    """The agent configuration that learns ``spec`` (what ``agent.toml`` holds)."""
    speech = spec.speech if _worded(spec) else None
    concepts: dict[str, Any] = {}
    labels: dict[str, list[str]] = {}
    for name, concept in spec.concepts.items():
        modalities = {m: float(s.weight) for m, s in concept.sensors.items()}
        if speech is not None and concept.words is not None:
            modalities[WORDS] = float(concept.word_weight)
        concepts[name] = {"n_categories": concept.n_categories, "modalities": modalities}
        labels.update(
            {m: list(_names(name, concept)) for m, s in concept.sensors.items() if s.labelled}
        )
    mapping: dict[str, Any] = {
        "concepts": concepts,
        "top": {"n_categories": spec.top_categories},
        "language": {"enabled": speech is not None},
    }
    if speech is not None:
        mapping["language"]["tokenizer"] = speech.tokenizer
    for section, values in spec.agent.items():
        mapping[section] = {**mapping.get(section, {}), **values}
    if labels:
        mapping["labels"] = labels
    return mapping


def _names(name: str, concept: PlantedConcept) -> tuple[str, ...]:
    if concept.names is not None:
        return tuple(concept.names)
    return tuple(f"{name}_{k}" for k in range(concept.n_categories))


def plant(spec: PlantedSpec, random_state: int | np.random.Generator | None = None) -> Planted:
    """Draw the planted dataset of ``spec`` (module docstring); the same seed, the same data.

    The categories' profiles are drawn first, then the rows; :meth:`Planted.more` draws new
    rows from the same profiles (new observations of the same world).
    """
    _check(spec)
    rng = as_generator(random_state)
    profiles = {
        modality: _profiles(rng, concept.n_categories, sensor)
        for concept in spec.concepts.values()
        for modality, sensor in concept.sensors.items()
    }
    return _draw(spec, profiles, rng)


def _draw(
    spec: PlantedSpec, profiles: Mapping[str, np.ndarray], rng: np.random.Generator
) -> Planted:
    """The rows of ``spec`` from the categories' ``profiles``."""
    names = {c: _names(c, p) for c, p in spec.concepts.items()}
    categories = {
        c: rng.integers(p.n_categories, size=spec.n_rows) for c, p in spec.concepts.items()
    }
    observations = {
        modality: _rows(rng, categories[c], profiles[modality], sensor)
        for c, p in spec.concepts.items()
        for modality, sensor in p.sensors.items()
    }
    utterances = None
    if spec.speech is not None and _worded(spec):
        utterances = _utterances(spec, categories, rng)
    sizes = [len(a) for a in np.array_split(np.arange(spec.n_rows), spec.n_episodes)]
    episodes = np.repeat(np.arange(1, spec.n_episodes + 1), sizes)
    labels = {c: [names[c][k] for k in categories[c]] for c in spec.concepts}
    dataset = Dataset(observations, utterances, episodes, labels)
    mapping = _agent_mapping(spec)
    agent = AgentConfig.from_dict(mapping)
    return Planted(spec, dataset, agent, categories, names, mapping, dict(profiles))


def understood(model: IntegratedModel, sentences: Sequence[PlantedSentence]) -> dict[str, float]:
    """Understanding of planted sentences (Fig. 5C): per concept, the share of the sentences
    naming it whose understood category (its label, by the run's category names) is the
    planted one, and under ``"all"`` the share of sentences right on every concept they name.
    """
    if not sentences:
        raise InputError("no sentence to understand")
    meanings = model.understand([s.text for s in sentences])
    hits: dict[str, list[bool]] = {}
    every = []
    for sentence, meaning in zip(sentences, meanings, strict=True):
        right = [meaning[c].label == label for c, label in sentence.meaning.items()]
        for concept, ok in zip(sentence.meaning, right, strict=True):
            hits.setdefault(concept, []).append(ok)
        every.append(all(right))
    return {**{c: float(np.mean(v)) for c, v in hits.items()}, "all": float(np.mean(every))}


def _key(name: Any) -> str:
    """A TOML key: bare when it can be, else a basic string (JSON's escapes are TOML's)."""
    text = str(name)
    return text if _BARE.fullmatch(text) else json.dumps(text, ensure_ascii=False)


def described(planted: Planted, sentences: Sequence[str]) -> dict[str, dict[str, float]]:
    """How sentences about the rows of ``planted`` (one per row, e.g. ``predict``'s) name the
    planted categories, as the paper scores generation (Fig. 10): per worded concept, the
    shares of rows whose sentence names its planted category only (``correct``), names
    another (``wrong``) or names none of the concept's words (``missing``). Planted words are
    read by the speech's tokenizer (kana become their romanized words)."""
    speech = planted.spec.speech
    if speech is None or not _worded(planted.spec):
        raise InputError("this planted dataset has no words to describe it with")
    if len(sentences) != planted.spec.n_rows:
        raise InputError(f"{len(sentences)} sentences for {planted.spec.n_rows} rows")
    meaning: dict[str, tuple[str, int]] = {}
    for name in _worded(planted.spec):
        for k, words in enumerate(planted.spec.concepts[name].words or ()):
            for word in words:
                meaning.update(dict.fromkeys(tokenize(word, None, speech.tokenizer), (name, k)))
    marks: dict[str, list[str]] = {name: [] for name in _worded(planted.spec)}
    for j, sentence in enumerate(sentences):
        named: dict[str, set[int]] = {}
        for word in tokenize(sentence, None, speech.tokenizer):
            if word in meaning:
                named.setdefault(meaning[word][0], set()).add(meaning[word][1])
        for name, mark in marks.items():
            said = named.get(name, set())
            truth = int(planted.categories[name][j])
            mark.append("missing" if not said else "correct" if said == {truth} else "wrong")
    return {
        name: {m: mark.count(m) / len(mark) for m in ("correct", "wrong", "missing")}
        for name, mark in marks.items()
    }


def _toml_value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int | float):
        if not math.isfinite(value):
            raise InputError(f"a configuration value must be finite, got {value!r}")
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)
    if isinstance(value, Sequence):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    if isinstance(value, Mapping):
        items = (f"{_key(k)} = {_toml_value(v)}" for k, v in value.items() if v is not None)
        return "{ " + ", ".join(items) + " }"
    raise InputError(f"no TOML form for {value!r}")


def toml_text(mapping: Mapping[str, Any], comment: str = "") -> str:
    """An agent configuration mapping as TOML: a table per section (``[concepts.NAME]`` per
    concept), inner mappings inline, after ``comment`` (each line made a ``#`` comment);
    :meth:`AgentConfig.load` reads it back. TOML has no null: a key whose value is ``None`` is
    left out (it takes its default)."""
    lines = [f"# {line}".rstrip() for line in comment.splitlines()]
    if lines:
        lines.append("")
    for section, values in mapping.items():
        tables = values.items() if section == "concepts" else [(None, values)]
        for name, table in tables:
            key = _key(section) if name is None else f"{_key(section)}.{_key(name)}"
            lines.append(f"[{key}]")
            lines.extend(f"{_key(k)} = {_toml_value(v)}" for k, v in table.items() if v is not None)
            lines.append("")
    return "\n".join(lines)

"""Words on small data: a planted dataset of 30 scenes, and how well its words are learnt.

Each scene has an object, a motion and a place (three lower concepts). The object and the
motion have informative sensors (histograms drawn from a category's prototype); the place's
sensor carries no information (the same distribution for every place), so only the words
reveal the place. Every scene is described by four paraphrases, one per sentence template,
in made-up words (two synonyms per category, particles shared by every scene); three of them
are learnt, as the scene's utterances, and one (a random template per scene) is held out.

The agent is the platform's :class:`cogarch.agent.IntegratedModel` at its default settings,
with the ω documented for a dataset (sensors 100, words 50; README, "A robot's own data"),
learning the 30 scenes as one episode (Algorithm 1). Per seed it reports:

- ``accuracy``: the Hungarian-matched accuracy of each concept (Table 1's measure);
- ``held_out`` / ``learnt``: understanding (Fig. 5C, :meth:`IntegratedModel.understand`) of
  the held-out paraphrases and of the learnt ones: for each concept a paraphrase names, the
  share whose understood category is the one the scene's label names (the categories named
  by the Hungarian matching of the learnt posteriors);
- with ``--diagnose``, per word: its share in each BHMM state and the state's concept, its
  P3C scores (mutual information, zero below τ) and the concept they map it to, and its Eq. 11
  weight for each concept.

``--set KEY=VALUE`` changes a setting as a configuration file would (``--set
language.n_states=8``, ``--set language.restart_on_links=false``); docs/small_data.md has the
figures and the commands.

    PYTHONPATH=src python benchmarks/small_data.py [--seeds 0-9] [--word-omega 50]
        [--set KEY=VALUE ...] [--diagnose] [--json]
"""

from __future__ import annotations

import argparse
import json
import time
import warnings
from dataclasses import dataclass
from typing import Any

import numpy as np

from cogarch.agent import IntegratedModel
from cogarch.agent_config import AgentConfig, ConceptConfig
from cogarch.data.learn import concept_accuracy
from cogarch.experience import Episode
from cogarch.language import UnknownWordsWarning, Vocabulary
from cogarch.language.coupling import concept_scores, word_concepts

#: The concepts and, per category, its two synonyms.
WORDS: dict[str, tuple[tuple[str, str], ...]] = {
    "object": (("tamu", "bezo"), ("kolin", "sapa"), ("rudo", "mifa"), ("gesh", "ponu")),
    "motion": (("dabu", "oshe"), ("ropi", "kanta"), ("wimu", "falo")),
    "place": (("nemo", "halu"), ("fendi", "koro"), ("zirpa", "wata")),
}
#: The four paraphrase templates: particles and endings shared by every scene; the second
#: does not name the place.
TEMPLATES = (
    "{place} no ue no {object} wo {motion} ta",
    "{object} ga {motion} rare ta yo",
    "{object} wo {place} no ue de {motion} masu",
    "{place} de {object} wo {motion} ta no",
)
#: Sensor modality of each concept and its dimension; the place's sensor is uninformative.
SENSORS = {"object": ("vision", 16), "motion": ("joints", 12), "place": ("floor", 8)}
N_SCENES, SENSOR_DRAWS = 30, 40
SENSOR_OMEGA, WORD_OMEGA = 100.0, 50.0


@dataclass
class SmallData:
    """The scenes: sensor rows, four paraphrases each (one held out), the planted labels."""

    observations: dict[str, np.ndarray]
    paraphrases: list[tuple[str, ...]]  # per scene, one per template
    held_out: list[int]  # per scene, the template held out of learning
    labels: dict[str, list[str]]

    @property
    def learnt(self) -> list[tuple[str, ...]]:
        """Each scene's utterances: its paraphrases but the held-out one."""
        return [
            tuple(p for t, p in enumerate(ps) if t != out)
            for ps, out in zip(self.paraphrases, self.held_out, strict=True)
        ]

    @property
    def vocabulary(self) -> list[str]:
        """Every word of the learnt paraphrases, in order of first use."""
        seen: dict[str, None] = {}
        for utterances in self.learnt:
            for u in utterances:
                seen.update(dict.fromkeys(u.split()))
        return list(seen)


def named(template: int) -> tuple[str, ...]:
    """The concepts a template's sentences name."""
    return tuple(c for c in WORDS if "{" + c + "}" in TEMPLATES[template])


def _prototypes(rng: np.random.Generator, n: int, dim: int) -> np.ndarray:
    """``(n, dim)`` feature distributions; category k owns ``dim // n`` features of its own."""
    owned = rng.permutation(dim)[: (dim // n) * n].reshape(n, -1)
    probs = np.full((n, dim), 0.05 / dim)
    for k, feats in enumerate(owned):
        probs[k, feats] += 0.95 / feats.size
    return probs / probs.sum(axis=1, keepdims=True)


def scenes(seed: int, n_scenes: int = N_SCENES) -> SmallData:
    """The planted dataset of ``seed``: labels, sensors and paraphrases all drawn from it."""
    rng = np.random.default_rng(seed)
    category = {c: rng.permutation(np.arange(n_scenes) % len(w)) for c, w in WORDS.items()}
    observations = {}
    for concept, (modality, dim) in SENSORS.items():
        n = len(WORDS[concept])
        probs = _prototypes(rng, n, dim)
        if concept == "place":  # no information: every place draws from one distribution
            probs = np.repeat(probs.mean(axis=0, keepdims=True), n, axis=0)
        rows = [rng.multinomial(SENSOR_DRAWS, probs[k]) for k in category[concept]]
        observations[modality] = np.asarray(rows, dtype=np.float64)
    paraphrases = [
        tuple(
            template.format(**{c: w[category[c][j]][rng.integers(2)] for c, w in WORDS.items()})
            for template in TEMPLATES
        )
        for j in range(n_scenes)
    ]
    held_out = [int(t) for t in rng.integers(len(TEMPLATES), size=n_scenes)]
    labels = {c: [f"{c}{k}" for k in category[c]] for c in WORDS}
    return SmallData(observations, paraphrases, held_out, labels)


def agent(word_omega: float = WORD_OMEGA, changes: dict[str, Any] | None = None) -> AgentConfig:
    """The default agent with the three concepts at the documented ω, and ``changes`` merged
    in as a configuration file's (:meth:`AgentConfig.with_changes`)."""
    concepts = {
        c: ConceptConfig(len(w), {SENSORS[c][0]: SENSOR_OMEGA, "words": word_omega})
        for c, w in WORDS.items()
    }
    config = AgentConfig(concepts=concepts)
    return config.with_changes(changes) if changes else config


def learn(data: SmallData, config: AgentConfig, seed: int) -> IntegratedModel:
    """The scenes learnt as one episode (Algorithm 1) by the platform's agent."""
    model = IntegratedModel(Vocabulary(data.vocabulary), config, random_state=seed)
    return model.learn_episode(Episode(data.observations, data.learnt))


def understood(
    model: IntegratedModel,
    data: SmallData,
    which: list[tuple[int, int]],
    names: dict[str, list[str]],
) -> dict[str, float]:
    """Per concept, the share of the paraphrases ``which`` ((scene, template) pairs) that name
    it whose understood category, named by ``names``, is the one of its scene's label."""
    with warnings.catch_warnings():  # a held-out synonym the learnt paraphrases never used
        warnings.simplefilter("ignore", UnknownWordsWarning)
        results = model.understand([data.paraphrases[j][t] for j, t in which])
    hits: dict[str, list[bool]] = {c: [] for c in WORDS}
    for u, (j, t) in zip(results, which, strict=True):
        for c in named(t):
            k = int(np.argmax(u[c].distribution))
            hits[c].append(names[c][k] == data.labels[c][j])
    return {c: float(np.mean(h)) for c, h in hits.items()}


def evaluate(data: SmallData, model: IntegratedModel) -> dict[str, Any]:
    """Accuracy per concept and understanding of the held-out and the learnt paraphrases."""
    accuracy, names = concept_accuracy(data.labels, model.learnt_posteriors())
    held = list(enumerate(data.held_out))
    learnt = [(j, t) for j, out in held for t in range(len(TEMPLATES)) if t != out]
    return {
        "accuracy": accuracy,
        "held_out": understood(model, data, held, names),
        "learnt": understood(model, data, learnt, names),
    }


def diagnose(model: IntegratedModel) -> dict[str, Any]:
    """Per word: its share in each BHMM state it fills with the state's concept (-1: function
    words), its P3C scores and concept (§3.4.1), and its Eq. 11 weight for each concept."""
    language, bhmm = model.language_, model.language_.bhmm
    assert bhmm is not None
    concepts = list(bhmm.concepts)
    specs = model.concepts_.concept_specs_
    counts = [model.concepts_.lower_[c].modality_counts(specs[c].word_index).T for c in concepts]
    scores = concept_scores(counts, language.threshold)
    linked = word_concepts(scores)
    weights = np.stack([language.word_weights(c) for c in concepts], axis=1)
    emit = bhmm.emission_counts_
    words = {}
    for v, word in enumerate(model.vocabulary.words):
        share = emit[:, v] / max(emit[:, v].sum(), 1)
        words[word] = {
            "states": {
                int(s): [round(float(share[s]), 2), int(bhmm.state_concepts_[s])]
                for s in np.flatnonzero(share)
            },
            "p3c": [round(float(x), 4) for x in scores[v]],
            "p3c_concept": concepts[linked[v]] if linked[v] >= 0 else None,
            "weights": [round(float(x), 2) for x in weights[v]],
        }
    return {"concepts": concepts, "n_states": bhmm.n_states, "words": words}


def _seeds(text: str) -> list[int]:
    if "-" in text:
        first, last = text.split("-")
        return list(range(int(first), int(last) + 1))
    return [int(s) for s in text.split(",")]


def _changes(settings: list[str]) -> dict[str, Any]:
    """``KEY=VALUE`` settings (``language.n_states=8``) as nested overrides; a value is read
    as JSON where it can be (numbers, true / false), else as a string."""
    out: dict[str, Any] = {}
    for setting in settings:
        key, _, text = setting.partition("=")
        try:
            value = json.loads(text)
        except json.JSONDecodeError:
            value = text
        *sections, name = key.split(".")
        table = out
        for section in sections:
            table = table.setdefault(section, {})
        table[name] = value
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seeds", default="0-9", help="e.g. 0-9 or 0,3,5")
    parser.add_argument("--word-omega", type=float, default=WORD_OMEGA, help="ω of the words")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    parser.add_argument("--diagnose", action="store_true", help="per-word diagnostics too")
    parser.add_argument("--json", action="store_true", help="one JSON line of figures")
    args = parser.parse_args()
    config = agent(args.word_omega, _changes(args.set))
    runs = {}
    for seed in _seeds(args.seeds):
        began = time.perf_counter()
        data = scenes(seed)
        model = learn(data, config, seed)
        run = evaluate(data, model)
        run["seconds"] = round(time.perf_counter() - began, 2)
        if args.diagnose:
            run["diagnosis"] = diagnose(model)
        runs[seed] = run
        if not args.json:
            print(
                f"seed {seed}: "
                + " | ".join(
                    f"{key} " + " ".join(f"{c} {v:.2f}" for c, v in run[key].items())
                    for key in ("accuracy", "held_out", "learnt")
                )
                + f" ({run['seconds']} s)"
            )
    keys = ("accuracy", "held_out", "learnt")
    summary = {
        stat: {
            key: {c: round(float(f([r[key][c] for r in runs.values()])), 3) for c in WORDS}
            for key in keys
        }
        for stat, f in (("worst", np.min), ("mean", np.mean))
    }
    if args.json:
        print(json.dumps({"runs": runs, **summary}))
    else:
        for stat, figures in summary.items():
            print(f"{stat}: {json.dumps(figures)}")


if __name__ == "__main__":
    main()

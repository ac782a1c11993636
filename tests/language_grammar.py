"""A small known grammar of the partner's utterances, for the language tests.

Each step has an object category, a motion and a reward sign (the reward table of
:mod:`cogarch.tabletop.world.partner`: grasp is right for stuffed toys and balls, shake for maracas
and spray cans, clean-up is always good, pick-up is neutral). The partner says "X wo tsukame" for a
pick-up and otherwise one of "X wo V no ha ii ne / ii yo / dame desu / dame da yo" or "sore ha ii
ne / dame da yo". So "good to shake a stuffed toy" is never said. :func:`parse` is the judge of
generated sentences.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import numpy as np

from cogarch.tabletop.names import CATEGORIES, CONCEPTS, MOTIONS, REWARD_SIGNS

#: The names of the values of the labelled modalities, in their index order (understanding).
LABELS = {"motion": MOTIONS, "reward": REWARD_SIGNS}

OBJECT_WORDS = {
    "stuffed_toy": ("nuigurumi",),
    "ball": ("boru",),
    "maraca": ("marakasu",),
    "spray_can": ("supure", "kan"),
}
VERBS = {"pick_up": "tsukame", "grasp": "nigiru", "shake": "huru", "clean_up": "katazukeru"}
GOOD = {"grasp": ("stuffed_toy", "ball"), "shake": ("maraca", "spray_can")}
ENDINGS = {
    "positive": (("ii", "ne"), ("ii", "yo")),
    "negative": (("dame", "desu"), ("dame", "da", "yo")),
}
#: Part of speech of every word (the gold tags of the many-to-one test).
POS = {
    **{w: "OBJ" for words in OBJECT_WORDS.values() for w in words},
    **{v: "VERB" for v in VERBS.values()},
    "ii": "REW",
    "dame": "REW",
    "wo": "WO",
    "no": "NO",
    "ha": "HA",
    "sore": "PRON",
    "ne": "FIN",
    "yo": "FIN",
    "desu": "AUX",
    "da": "AUX",
}
#: Which concept each content word names (the rest are function words).
CONCEPT_OF = {
    **{w: "object" for words in OBJECT_WORDS.values() for w in words},
    **{v: "motion" for v in VERBS.values()},
    "ii": "reward",
    "dame": "reward",
}


def reward_sign(category: str, motion: str) -> str:
    """The partner's reward sign for doing ``motion`` to an object of ``category``."""
    if motion == "pick_up":
        return "zero"
    if motion == "clean_up" or category in GOOD[motion]:
        return "positive"
    return "negative"


def sentence(category: str, motion: str, sign: str, ending: int = 0, short: bool = False) -> str:
    """The utterance for one step: ``ending`` picks among the endings, ``short`` says "sore"."""
    obj = " ".join(OBJECT_WORDS[category])
    if motion == "pick_up":
        return f"{obj} wo tsukame"
    tail = " ".join(ENDINGS[sign][ending])
    if short:
        return f"sore ha {tail}"
    return f"{obj} wo {VERBS[motion]} no ha {tail}"


@dataclass(frozen=True)
class Step:
    """One step: the ground truth and what the partner said."""

    category: str
    motion: str
    sign: str
    text: str


def corpus(n: int, seed: int, short_rate: float = 0.15) -> list[Step]:
    """``n`` steps with a uniformly random object and motion, rewarded by the table."""
    rng = np.random.default_rng(seed)
    steps = []
    for _ in range(n):
        category = CATEGORIES[rng.integers(len(CATEGORIES))]
        motion = MOTIONS[rng.integers(len(MOTIONS))]
        sign = reward_sign(category, motion)
        short = motion != "pick_up" and rng.random() < short_rate
        text = sentence(category, motion, sign, int(rng.integers(2)), short)
        steps.append(Step(category, motion, sign, text))
    return steps


def parse(words: list[str]) -> tuple[str | None, str | None, str | None] | None:
    """What a sentence says: (category, motion, reward sign), ``None`` for what it does not
    name; ``None`` altogether if the sentence is not grammatical under this grammar."""
    by_words = {ws: c for c, ws in OBJECT_WORDS.items()}
    by_verb = {v: m for m, v in VERBS.items()}
    endings = {e: s for s, es in ENDINGS.items() for e in es}
    for n_obj in (1, 2):
        obj = by_words.get(tuple(words[:n_obj]))
        rest = words[n_obj:]
        if obj is None or rest[:1] != ["wo"]:
            continue
        if rest[1:] == ["tsukame"]:
            return obj, "pick_up", "zero"
        if len(rest) > 4 and rest[1] in by_verb and rest[2:4] == ["no", "ha"]:
            motion = by_verb[rest[1]]
            if motion != "pick_up" and tuple(rest[4:]) in endings:
                return obj, motion, endings[tuple(rest[4:])]
    if words[:2] == ["sore", "ha"] and tuple(words[2:]) in endings:
        return None, None, endings[tuple(words[2:])]
    return None


def category_counts(steps: list[Step], vocabulary, concept: str) -> np.ndarray:
    """Oracle ``N_vk`` of a concept: word counts of the sentences of each true category."""
    labels = {"object": CATEGORIES, "motion": MOTIONS, "reward": REWARD_SIGNS}[concept]
    attr = {"object": "category", "motion": "motion", "reward": "sign"}[concept]
    counts = np.zeros((len(vocabulary), len(labels)))
    for step in steps:
        bag = vocabulary.counts(vocabulary.encode(step.text).ids)
        counts[:, labels.index(getattr(step, attr))] += bag
    return counts


def observations(steps: list[Step], seed: int) -> dict[str, np.ndarray]:
    """Sensor data of the steps: vision histograms from one feature block per category (plus
    noise), one-hot motion w^M and reward w^R (index order of ``cogarch.names``)."""
    rng = np.random.default_rng(seed)
    vision = np.zeros((len(steps), 32))
    for j, step in enumerate(steps):
        c = CATEGORIES.index(step.category)
        concentration = np.full(32, 0.2)
        concentration[8 * c : 8 * c + 8] = 3.0
        vision[j] = rng.multinomial(100, rng.dirichlet(concentration))
    return {
        "vision": vision,
        "motion": np.eye(len(MOTIONS))[[MOTIONS.index(s.motion) for s in steps]],
        "reward": np.eye(len(REWARD_SIGNS))[[REWARD_SIGNS.index(s.sign) for s in steps]],
    }


def table2() -> list[tuple[str, str, str, str]]:
    """The paper's 24 evaluation sentences in this grammar: (sentence, category, motion, sign)."""
    patterns = (
        ("pick_up", "zero"),
        ("clean_up", "positive"),
        ("grasp", "positive"),
        ("grasp", "negative"),
        ("shake", "positive"),
        ("shake", "negative"),
    )
    return [(sentence(c, m, s), c, m, s) for c in CATEGORIES for m, s in patterns]


@cache
def trained(use_bhmm: bool, seed: int = 0, n_steps: int = 200):
    """An mMLDA learnt with the language module (model 1) or without the BHMM (model 2).

    Small and fast: ω = 50 for the sensors and 20 for the words, 50 sweeps, 3 rounds of
    Algorithm 1. Returns (steps, language, mmlda, category names ``{"object": names}``).
    """
    from cogarch.agent_config import SamplerConfig, TopConfig
    from cogarch.concepts import ConceptSpec, MultilayerMLDA
    from cogarch.inference import category_names
    from cogarch.language import BHMM, Language, Vocabulary

    steps = corpus(n_steps, seed)
    vocabulary = Vocabulary.from_sentences((step.text for step in steps), tokenizer="japanese")
    language = Language(
        vocabulary,
        bhmm=BHMM(concepts=CONCEPTS, random_state=seed) if use_bhmm else None,
        refit_episodes=0,
    )
    words = language.learn([[step.text] for step in steps])
    concepts = {
        "object": ConceptSpec(4, ("vision", "words"), (50.0, 20.0)),
        "motion": ConceptSpec(4, ("motion", "words"), (50.0, 20.0)),
        "reward": ConceptSpec(3, ("reward", "words"), (50.0, 20.0)),
    }
    sampler = SamplerConfig(n_rounds=3, n_iter=50, n_init=1)
    model = MultilayerMLDA(
        concepts, top=TopConfig(weight=50.0), sampler=sampler, random_state=seed, n_jobs=1
    )
    model.fit({**observations(steps, seed + 100), "words": words}, couplings=[language])
    posterior = model.posteriors()["object"]
    names = {"object": category_names(posterior, [step.category for step in steps])}
    return steps, language, model, names

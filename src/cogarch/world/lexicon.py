"""Lexicon and grammar of the simulated human partner, exposed as data (paper §4.1, Table 2).

The partner speaks romanized Japanese, one sentence per utterance, words separated by spaces
(the form the text-level tokenizer and MeCab romanization of :mod:`cogarch.language.tokenize`
produce). The same data is the *judge* of sentences the robot generates (Fig. 10) and the source
of the 24 evaluation sentences of the paper's Table 2 (Fig. 12).

Grammar. A sentence is one of the :data:`TEMPLATES` with every ``{SLOT}`` filled by one phrase
of :data:`SLOTS`; :func:`language` is the set of all of them and is what the judge accepts, so
the novel Table-2 sentences such as "nuigurumi wo huru no ha ii ne" are grammatical although
the partner never says them. The partner only says sentences that are true of the step
(:func:`expansions`): every word that means something means the true object, motion or reward
sign. It therefore never says "good to shake a stuffed toy", which would need a positive reward
for shaking a stuffed toy, and the reward table never gives one (the paper: the sentence "is not
actually observed because it violates the experimental setting", §6).

Meaning is lexical (:func:`parse`): object nouns denote categories, verbs (any form) denote
motions, the evaluation heads "ii" / "dame" denote the positive / negative reward sign, and the
imperative "tsukame" denotes reward sign zero: it only ever requests the pick-up from the desk,
which the reward table always rewards 0 (the paper does not say which reward the "X wo tsukame"
sentences of Table 2 denote; pick-up from the desk is never rewarded, so we read them as r = 0).
Everything else is a function word or an attribute without meaning.

Attributes are category-consistent: the partner only uses an adjective that is true of every
object of the category ("yawarakai boru da ne", the paper's "it's a soft ball", §4.1). Some are
shared by two categories (yawarakai: stuffed toy and ball; katai: maraca and spray can), so they
hint at the category without naming it. The judge does not check attribute agreement: attributes
carry no meaning in a :class:`Parse`.

Spelling. The paper's Table 2 writes "katazakeru"; that is a typo for katazukeru ("clean up", as
Table 2's translations say), which is what this lexicon uses. Hepburn/Kunrei romanization is
mixed as in the paper ("tsukame", "huru").
"""

from __future__ import annotations

import itertools
import re
from collections.abc import Mapping
from dataclasses import dataclass
from functools import cache
from types import MappingProxyType
from typing import Final

from cogarch.errors import InputError
from cogarch.names import CATEGORIES


@dataclass(frozen=True)
class Lexicon:
    """The partner's words, grouped by what they denote (paper §4.1, Table 2)."""

    objects: Mapping[str, str]
    """Category → noun phrase; "supure kan" is two words."""
    verbs: Mapping[str, Mapping[str, str]]
    """Motion → verb form ("dictionary", "past", "imperative") → word."""
    evaluations: Mapping[str, str]
    """Reward sign → evaluation head word (no word for sign zero)."""
    evaluation_tails: Mapping[str, tuple[str, ...]]
    """Reward sign → copula / sentence-final particles that may follow the head word."""
    implied_rewards: Mapping[str, str]
    """Word → reward sign it implies without being an evaluation ("tsukame" → zero)."""
    attributes: Mapping[str, tuple[str, ...]]
    """Category → adjectives true of every object of that category."""
    function_words: tuple[str, ...]
    """Particles, copulas, the pronoun "sore" and the adverb "mata" (again)."""

    @property
    def words(self) -> tuple[str, ...]:
        """Every word of the lexicon once, in a fixed order (for vocabularies and iteration)."""
        groups = (
            (w for noun in self.objects.values() for w in noun.split()),
            (w for forms in self.verbs.values() for w in forms.values()),
            self.evaluations.values(),
            (w for adjectives in self.attributes.values() for w in adjectives),
            self.function_words,
        )
        return tuple(dict.fromkeys(itertools.chain.from_iterable(groups)))


LEXICON: Final = Lexicon(
    objects=MappingProxyType(
        {
            "stuffed_toy": "nuigurumi",
            "ball": "boru",
            "maraca": "marakasu",
            "spray_can": "supure kan",
        }
    ),
    verbs=MappingProxyType(
        {
            "pick_up": MappingProxyType({"imperative": "tsukame", "past": "tsukanda"}),
            "grasp": MappingProxyType({"dictionary": "nigiru", "past": "nigitta"}),
            "shake": MappingProxyType({"dictionary": "huru", "past": "hutta"}),
            "clean_up": MappingProxyType({"dictionary": "katazukeru", "past": "katazuketa"}),
        }
    ),
    evaluations=MappingProxyType({"positive": "ii", "negative": "dame"}),
    evaluation_tails=MappingProxyType(
        {
            "positive": ("ne", "yo", "desu", "desu ne", "desu yo"),
            "negative": ("desu", "da", "da yo", "da ne", "desu yo"),
        }
    ),
    implied_rewards=MappingProxyType({"tsukame": "zero"}),
    attributes=MappingProxyType(
        {
            "stuffed_toy": ("yawarakai", "kawaii"),
            "ball": ("yawarakai", "marui"),
            "maraca": ("katai", "karui"),
            "spray_can": ("katai", "tsumetai"),
        }
    ),
    function_words=("wo", "no", "ha", "sore", "mata", "da", "desu", "yo", "ne"),
)

TEMPLATES: Final[Mapping[str, str]] = MappingProxyType(
    {
        "imperative": "{OBJ} wo {V_IMP}",
        "evaluation": "{OBJ} wo {V_DICT} no ha {EVAL}",
        "verb_evaluation": "{V_DICT} no ha {EVAL}",
        "sore_evaluation": "sore ha {EVAL}",
        "bare_evaluation": "{EVAL}",
        "report": "{OBJ} wo {V_PAST} {FIN}",
        "repeat": "{OBJ} wo mata {V_PAST} {FIN}",
        "verb_repeat": "mata {V_PAST} {FIN}",
        "description": "{ATTR} {OBJ} {COP}",
    }
)
"""Template name → pattern. Words outside braces are literal (function words)."""


def _forms(form: str) -> tuple[str, ...]:
    return tuple(forms[form] for forms in LEXICON.verbs.values() if form in forms)


SLOTS: Final[Mapping[str, tuple[str, ...]]] = MappingProxyType(
    {
        "OBJ": tuple(LEXICON.objects.values()),
        "ATTR": tuple(dict.fromkeys(a for adjs in LEXICON.attributes.values() for a in adjs)),
        "V_IMP": _forms("imperative"),
        "V_DICT": _forms("dictionary"),
        "V_PAST": _forms("past"),
        "EVAL": tuple(
            f"{head} {tail}"
            for sign, head in LEXICON.evaluations.items()
            for tail in LEXICON.evaluation_tails[sign]
        ),
        "FIN": ("ne", "yo"),
        "COP": ("da ne", "da yo", "desu ne"),
    }
)
"""Slot → the phrases that may fill it."""


JUDGE_SLOTS: Final[Mapping[str, tuple[str, ...]]] = MappingProxyType(
    {**SLOTS, "OBJ": (*SLOTS["OBJ"], *(f"{a} {o}" for a in SLOTS["ATTR"] for o in SLOTS["OBJ"]))}
)
"""The judge's slots: as :data:`SLOTS`, but an object may carry an attribute ("karui marakasu
wo huru no ha ii ne"), as a Japanese noun phrase may. The partner puts attributes only in
descriptions; a learner that joins a description with an evaluation speaks correct Japanese."""


@cache
def template_sentences(template: str, judge: bool = False) -> tuple[str, ...]:
    """Every sentence of ``template``, any phrase in any slot (:data:`JUDGE_SLOTS` with
    ``judge``, else :data:`SLOTS`), sorted."""
    if template not in TEMPLATES:
        raise InputError(f"unknown template {template!r}; expected one of {tuple(TEMPLATES)}")
    pattern = TEMPLATES[template]
    slots = re.findall(r"\{(\w+)\}", pattern)
    fillers = JUDGE_SLOTS if judge else SLOTS
    return tuple(
        sorted(
            pattern.format(**dict(zip(slots, choice, strict=True)))
            for choice in itertools.product(*(fillers[s] for s in slots))
        )
    )


@cache
def language() -> frozenset[str]:
    """Every grammatical sentence: all templates filled from :data:`JUDGE_SLOTS` (the judge)."""
    return frozenset(s for t in TEMPLATES for s in template_sentences(t, judge=True))


@dataclass(frozen=True)
class Parse:
    """What a sentence says (the judging of paper Fig. 10A).

    ``object`` / ``motion`` / ``reward`` are canonical names (``cogarch.names``), or None when
    the sentence does not express that concept.
    """

    grammatical: bool
    object: str | None = None
    motion: str | None = None
    reward: str | None = None


_DENOTATIONS: Final = (
    *((tuple(noun.split()), "object", c) for c, noun in LEXICON.objects.items()),
    *(((w,), "motion", m) for m, forms in LEXICON.verbs.items() for w in forms.values()),
    *(((w,), "reward", sign) for sign, w in LEXICON.evaluations.items()),
    *(((w,), "reward", sign) for w, sign in LEXICON.implied_rewards.items()),
)
"""(word sequence, concept, value) for every meaning-bearing word of the lexicon."""


def _named(tokens: tuple[str, ...]) -> dict[str, set[str]]:
    """Concept → the values that words of ``tokens`` denote."""
    named: dict[str, set[str]] = {"object": set(), "motion": set(), "reward": set()}
    for phrase, concept, value in _DENOTATIONS:
        n = len(phrase)
        if any(tokens[i : i + n] == phrase for i in range(len(tokens) - n + 1)):
            named[concept].add(value)
    return named


def parse(sentence: str) -> Parse:
    """Judge ``sentence``: is it in :func:`language`, and which object / motion / reward it names.

    Case and runs of whitespace are ignored. Meaning is read from the words (see the module
    docstring), also for ungrammatical sentences, so a judge can score the content of a
    sentence and its grammar separately (Fig. 10). A concept named with two different values
    ("boru marakasu ...") is reported as None.
    """
    tokens = tuple(sentence.lower().split())
    single = {c: next(iter(v)) if len(v) == 1 else None for c, v in _named(tokens).items()}
    return Parse(grammatical=" ".join(tokens) in language(), **single)


@cache
def expansions(template: str, category: str, motion: str, reward: str) -> tuple[str, ...]:
    """The sentences of ``template`` that are true of the step (category, motion, reward sign).

    True: every word that denotes something denotes the step's value, and every attribute is
    one of the category's. Empty when the template cannot describe the step (e.g. an
    evaluation of a zero reward). Sorted, so that seeded sampling from it is reproducible.
    """
    step = {"object": category, "motion": motion, "reward": reward}
    attributes = set(SLOTS["ATTR"]) - set(LEXICON.attributes[category])
    return tuple(
        s
        for s in template_sentences(template)
        if all(v <= {step[c]} for c, v in _named(tuple(s.split())).items())
        and attributes.isdisjoint(s.split())
    )


TABLE2_PATTERNS: Final = (
    ("{} wo tsukame", "pick_up", "zero"),
    ("{} wo katazukeru no ha ii ne", "clean_up", "positive"),
    ("{} wo nigiru no ha ii ne", "grasp", "positive"),
    ("{} wo nigiru no ha dame desu", "grasp", "negative"),
    ("{} wo huru no ha ii ne", "shake", "positive"),
    ("{} wo huru no ha dame desu", "shake", "negative"),
)
"""The six sentence patterns of the paper's Table 2 for one object, in the paper's order."""


def table2_sentences() -> list[tuple[str, str, str, str]]:
    """The paper's 24 evaluation sentences as (sentence, category, motion, reward sign).

    Objects in ``CATEGORIES`` order, then the six patterns of :data:`TABLE2_PATTERNS`
    (paper Table 2; "tsukame" sentences have reward sign zero, see the module docstring).
    """
    return [
        (pattern.format(LEXICON.objects[c]), c, motion, sign)
        for c in CATEGORIES
        for pattern, motion, sign in TABLE2_PATTERNS
    ]

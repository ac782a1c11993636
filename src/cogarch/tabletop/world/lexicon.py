"""Lexicon and grammar of the simulated human partner, exposed as data (paper §4.1, Table 2).

The partner speaks romanized Japanese, one sentence per utterance, words separated by spaces
(the form the text-level tokenizer and MeCab romanization of :mod:`cogarch.language.tokenize`
produce). The same data is the *judge* of sentences the robot generates (Fig. 10) and the source
of the 24 evaluation sentences of the paper's Table 2 (Fig. 12).

Words. A person does not stick to one word per thing, so every category has two nouns
("nuigurumi" and "kuma" for the stuffed toy, ...), every motion two verbs ("nigiru" and "momu"
for grasp, ...) and each evaluation two heads ("ii" / "yoi", "dame" / "yokunai"); the first of
each is the word of Table 2. Attributes describe the toy: adjectives true of every toy of a
category ("yawarakai boru", the paper's "it's a soft ball", §4.1), the toy's colour ("aoi",
"midori no") and its size within its category ("ookii", "chiisai"), read from the toys'
catalogue (:mod:`cogarch.tabletop.world.objects`) by :func:`toy_attributes`.

Grammar. A sentence is one of the :data:`TEMPLATES` with every ``{SLOT}`` filled by one phrase
of :data:`SLOTS`; :func:`language` is the set of all of them and is what the judge accepts, so
the novel Table-2 sentences such as "nuigurumi wo huru no ha ii ne" are grammatical although
the partner never says them. An object (``OBJ``) is a noun, optionally after one attribute, as a
Japanese noun phrase may be. The partner (:mod:`cogarch.tabletop.world.partner`) only says sentences
that are true of the step: every word that means something means the true object, motion or
reward sign, and every attribute is true of the toy. It therefore never says "good to shake a
stuffed toy", which would need a positive reward for shaking a stuffed toy, and the reward table
never gives one (the paper: the sentence "is not actually observed because it violates the
experimental setting", §6).

Meaning is lexical (:func:`parse`): object nouns denote categories, verbs (any form) denote
motions, the evaluation heads denote the positive / negative reward sign, and the imperatives
("tsukame", "tore") denote reward sign zero: they only ever request the pick-up from the desk,
which the reward table always rewards 0 (the paper does not say which reward the "X wo tsukame"
sentences of Table 2 denote; pick-up from the desk is never rewarded, so we read them as r = 0).
An attribute agrees with a noun of a category when it is true of some toy of that category
(:func:`category_attributes`): "akai boru" agrees (a red ball exists), "akai nuigurumi" does
not. Everything else is a function word.

Spelling. The paper's Table 2 writes "katazakeru"; that is a typo for katazukeru ("clean up", as
Table 2's translations say), which is what this lexicon uses. Hepburn/Kunrei romanization is
mixed as in the paper ("tsukame", "huru"); loanwords drop the long vowel as the tokenizer does
(シェーカー → "sheka").
"""

from __future__ import annotations

import itertools
import re
from collections.abc import Mapping
from dataclasses import dataclass
from functools import cache
from statistics import median
from types import MappingProxyType
from typing import Final

from cogarch.errors import InputError
from cogarch.tabletop.names import CATEGORIES, CONCEPTS
from cogarch.tabletop.world.objects import CATALOGUE, Toy


@dataclass(frozen=True)
class Lexicon:
    """The partner's words, grouped by what they denote (paper §4.1, Table 2).

    In every tuple of synonyms the first entry is the word of the paper's Table 2.
    """

    objects: Mapping[str, tuple[str, ...]]
    """Category → noun phrases; "supure kan" is two words."""
    verbs: Mapping[str, tuple[Mapping[str, str], ...]]
    """Motion → verbs, each a mapping form ("dictionary", "past", "imperative") → word."""
    evaluations: Mapping[str, Mapping[str, tuple[str, ...]]]
    """Reward sign → evaluation head word → the copulas / sentence-final particles that may
    follow it (no word for sign zero)."""
    implied_rewards: Mapping[str, str]
    """Word → reward sign it implies without being an evaluation ("tsukame" → zero)."""
    attributes: Mapping[str, tuple[str, ...]]
    """Category → adjectives true of every object of that category."""
    colours: Mapping[str, str]
    """Palette colour of :mod:`cogarch.tabletop.world.objects` → its attribute phrase."""
    sizes: Mapping[str, str]
    """``"large"`` / ``"small"`` (within the toy's category) → adjective."""
    function_words: tuple[str, ...]
    """Particles, copulas, the pronouns "sore" / "kore" and the adverb "mata" (again)."""

    @property
    def words(self) -> tuple[str, ...]:
        """Every word of the lexicon once, in a fixed order (for vocabularies and iteration)."""
        groups = (
            (w for nouns in self.objects.values() for noun in nouns for w in noun.split()),
            (w for verbs in self.verbs.values() for forms in verbs for w in forms.values()),
            (w for heads in self.evaluations.values() for w in heads),
            (w for adjectives in self.attributes.values() for w in adjectives),
            (
                w
                for phrase in (*self.colours.values(), *self.sizes.values())
                for w in phrase.split()
            ),
            self.function_words,
        )
        return tuple(dict.fromkeys(itertools.chain.from_iterable(groups)))


_I_TAILS: Final = ("ne", "yo", "yo ne", "desu", "desu ne", "desu yo", "desu yo ne")
"""What may follow an i-adjective (ii, yoi, yokunai): a particle or desu, never da."""
_NA_TAILS: Final = ("da", "da ne", "da yo", "da yo ne", "desu", "desu ne", "desu yo", "desu yo ne")
"""What may follow the na-adjective dame: the copula da or desu, then particles."""

LEXICON: Final = Lexicon(
    objects=MappingProxyType(
        {
            "stuffed_toy": ("nuigurumi", "kuma"),
            "ball": ("boru", "tama"),
            "maraca": ("marakasu", "sheka"),
            "spray_can": ("supure kan", "supure"),
        }
    ),
    verbs=MappingProxyType(
        {
            "pick_up": (
                MappingProxyType({"imperative": "tsukame", "past": "tsukanda"}),
                MappingProxyType({"imperative": "tore", "past": "totta"}),
            ),
            "grasp": (
                MappingProxyType({"dictionary": "nigiru", "past": "nigitta"}),
                MappingProxyType({"dictionary": "momu", "past": "monda"}),
            ),
            "shake": (
                MappingProxyType({"dictionary": "huru", "past": "hutta"}),
                MappingProxyType({"dictionary": "yusuru", "past": "yusutta"}),
            ),
            "clean_up": (
                MappingProxyType({"dictionary": "katazukeru", "past": "katazuketa"}),
                MappingProxyType({"dictionary": "shimau", "past": "shimatta"}),
            ),
        }
    ),
    evaluations=MappingProxyType(
        {
            "positive": MappingProxyType({"ii": _I_TAILS, "yoi": _I_TAILS}),
            "negative": MappingProxyType({"dame": _NA_TAILS, "yokunai": _I_TAILS}),
        }
    ),
    implied_rewards=MappingProxyType({"tsukame": "zero", "tore": "zero"}),
    attributes=MappingProxyType(
        {
            "stuffed_toy": ("yawarakai", "kawaii"),
            "ball": ("yawarakai", "marui"),
            "maraca": ("katai", "karui"),
            "spray_can": ("katai", "tsumetai"),
        }
    ),
    colours=MappingProxyType(
        {
            "red": "akai",
            "orange": "orenji no",
            "yellow": "kiiroi",
            "green": "midori no",
            "blue": "aoi",
            "purple": "murasaki no",
            "pink": "pinku no",
            "brown": "chairoi",
            "white": "shiroi",
            "black": "kuroi",
            "grey": "haiiro no",
        }
    ),
    sizes=MappingProxyType({"large": "ookii", "small": "chiisai"}),
    function_words=("wo", "no", "ha", "ga", "sore", "kore", "mata", "da", "desu", "yo", "ne"),
)

TEMPLATES: Final[Mapping[str, str]] = MappingProxyType(
    {
        "imperative": "{OBJ} wo {V_IMP}",
        "evaluation": "{OBJ} wo {V_DICT} no ha {EVAL}",
        "topic_evaluation": "{OBJ} ha {V_DICT} no ga {EVAL}",
        "verb_evaluation": "{V_DICT} no ha {EVAL}",
        "past_evaluation": "{V_PAST} no ha {EVAL}",
        "object_past_evaluation": "{OBJ} wo {V_PAST} no ha {EVAL}",
        "sore_evaluation": "sore ha {EVAL}",
        "bare_evaluation": "{EVAL}",
        "report": "{OBJ} wo {V_PAST} {FIN}",
        "short_report": "{V_PAST} {FIN}",
        "repeat": "{OBJ} wo mata {V_PAST} {FIN}",
        "verb_repeat": "mata {V_PAST} {FIN}",
        "description": "{ATTR} {NOUN} {COP}",
        "naming": "kore ha {OBJ} {COP}",
    }
)
"""Template name → pattern. Words outside braces are literal (function words)."""

FORMS: Final[Mapping[str, str]] = MappingProxyType(
    {"V_IMP": "imperative", "V_DICT": "dictionary", "V_PAST": "past"}
)
"""Verb slot → the verb form that fills it."""


def _forms(form: str) -> tuple[str, ...]:
    return tuple(v[form] for verbs in LEXICON.verbs.values() for v in verbs if form in v)


def _attribute_phrases() -> tuple[str, ...]:
    groups = (
        (a for adjectives in LEXICON.attributes.values() for a in adjectives),
        LEXICON.colours.values(),
        LEXICON.sizes.values(),
    )
    return tuple(dict.fromkeys(itertools.chain.from_iterable(groups)))


_NOUNS: Final = tuple(n for nouns in LEXICON.objects.values() for n in nouns)
_ATTRIBUTES: Final = _attribute_phrases()

SLOTS: Final[Mapping[str, tuple[str, ...]]] = MappingProxyType(
    {
        "NOUN": _NOUNS,
        "ATTR": _ATTRIBUTES,
        "OBJ": (*_NOUNS, *(f"{a} {n}" for a in _ATTRIBUTES for n in _NOUNS)),
        **{slot: _forms(form) for slot, form in FORMS.items()},
        "EVAL": tuple(
            f"{head} {tail}"
            for heads in LEXICON.evaluations.values()
            for head, tails in heads.items()
            for tail in tails
        ),
        "FIN": ("ne", "yo", "yo ne"),
        "COP": ("da ne", "da yo", "da yo ne", "desu", "desu ne", "desu yo", "desu yo ne"),
    }
)
"""Slot → every phrase that may fill it (the grammar). ``OBJ`` is a noun with or without one
attribute before it ("karui marakasu"); ``NOUN`` a bare noun."""


def template_slots(template: str) -> tuple[str, ...]:
    """The slots of ``template``, in order."""
    if template not in TEMPLATES:
        raise InputError(f"unknown template {template!r}; expected one of {tuple(TEMPLATES)}")
    return tuple(re.findall(r"\{(\w+)\}", TEMPLATES[template]))


@cache
def template_sentences(template: str) -> tuple[str, ...]:
    """Every sentence of ``template``, any phrase of :data:`SLOTS` in any slot, sorted."""
    slots = template_slots(template)
    return tuple(
        sorted(
            TEMPLATES[template].format(**dict(zip(slots, choice, strict=True)))
            for choice in itertools.product(*(SLOTS[s] for s in slots))
        )
    )


@cache
def language() -> frozenset[str]:
    """Every grammatical sentence: all templates filled from :data:`SLOTS` (the judge)."""
    return frozenset(s for t in TEMPLATES for s in template_sentences(t))


# --- attributes of the toys -----------------------------------------------------------------


def toy_attributes(toy: Toy) -> tuple[str, ...]:
    """The attribute phrases true of ``toy``: its category's adjectives, its colour (if the
    lexicon names it) and its size against the median of its category ("ookii" above,
    "chiisai" below)."""
    middle = median(t.size for t in CATALOGUE if t.category == toy.category)
    words = list(LEXICON.attributes[toy.category])
    if toy.colour in LEXICON.colours:
        words.append(LEXICON.colours[toy.colour])
    if toy.size != middle:
        words.append(LEXICON.sizes["large" if toy.size > middle else "small"])
    return tuple(words)


@cache
def category_attributes(category: str) -> frozenset[str]:
    """The attributes that agree with a noun of ``category``: true of some toy of it."""
    if category not in CATEGORIES:
        raise InputError(f"unknown category {category!r}; expected one of {CATEGORIES}")
    return frozenset(a for t in CATALOGUE if t.category == category for a in toy_attributes(t))


# --- the judge ------------------------------------------------------------------------------


@dataclass(frozen=True)
class Parse:
    """What a sentence says (the judging of paper Fig. 10A).

    ``said`` maps each concept (object, motion, reward) to the canonical values its words name
    (``cogarch.names``): empty when the sentence does not express that concept, two or more
    when it names several. ``disagreeing`` lists the attributes that are not true of the
    noun they qualify ("katai nuigurumi").
    """

    grammatical: bool
    said: Mapping[str, frozenset[str]]
    disagreeing: tuple[str, ...] = ()

    def _single(self, concept: str) -> str | None:
        values = self.said[concept]
        return next(iter(values)) if len(values) == 1 else None

    @property
    def object(self) -> str | None:
        """The one object category named, or None (none or several)."""
        return self._single("object")

    @property
    def motion(self) -> str | None:
        """The one motion named, or None (none or several)."""
        return self._single("motion")

    @property
    def reward(self) -> str | None:
        """The one reward sign named, or None (none or several)."""
        return self._single("reward")


_DENOTATIONS: Final = (
    *((tuple(n.split()), "object", c) for c, nouns in LEXICON.objects.items() for n in nouns),
    *(
        ((w,), "motion", m)
        for m, verbs in LEXICON.verbs.items()
        for forms in verbs
        for w in forms.values()
    ),
    *(((w,), "reward", sign) for sign, heads in LEXICON.evaluations.items() for w in heads),
    *(((w,), "reward", sign) for w, sign in LEXICON.implied_rewards.items()),
)
"""(word sequence, concept, value) for every meaning-bearing word of the lexicon."""


def _at(tokens: tuple[str, ...], phrase: tuple[str, ...], i: int) -> bool:
    return tokens[i : i + len(phrase)] == phrase


def _disagreeing(tokens: tuple[str, ...]) -> tuple[str, ...]:
    """The attributes of ``tokens`` directly before a noun that they are not true of."""
    nouns = [(tuple(n.split()), c) for c, ns in LEXICON.objects.items() for n in ns]
    out = []
    for attribute in _ATTRIBUTES:
        phrase = tuple(attribute.split())
        for i in range(len(tokens)):
            if not _at(tokens, phrase, i):
                continue
            after = i + len(phrase)
            qualified = {c for noun, c in nouns if _at(tokens, noun, after)}
            if any(attribute not in category_attributes(c) for c in qualified):
                out.append(attribute)
    return tuple(out)


def parse(sentence: str) -> Parse:
    """Judge ``sentence``: is it in :func:`language`, what it names, which attributes disagree.

    Case and runs of whitespace are ignored. Meaning is read from the words (see the module
    docstring), also for ungrammatical sentences, so a judge can score the content of a
    sentence and its grammar separately (Fig. 10).
    """
    tokens = tuple(sentence.lower().split())
    said: dict[str, set[str]] = {c: set() for c in CONCEPTS}
    for phrase, concept, value in _DENOTATIONS:
        if any(_at(tokens, phrase, i) for i in range(len(tokens))):
            said[concept].add(value)
    return Parse(
        grammatical=" ".join(tokens) in language(),
        said=MappingProxyType({c: frozenset(v) for c, v in said.items()}),
        disagreeing=_disagreeing(tokens),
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
        (pattern.format(LEXICON.objects[c][0]), c, motion, sign)
        for c in CATEGORIES
        for pattern, motion, sign in TABLE2_PATTERNS
    ]

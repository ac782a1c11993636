"""Lexicon and grammar of the simulated human partner, read from data files (paper §4.1, Table 2).

The partner speaks one language, one sentence per utterance, words separated by spaces. Each
language is a data file of this package, ``lexicons/<language>.toml`` (``ja``: romanized
Japanese, the paper's; ``en``: English), read by :func:`lexicon`; docs/grammar.md explains its
tables and lists sentences the grammar accepts and rejects. The same data is the *judge* of
sentences the robot generates (Fig. 10), the source of the 24 evaluation sentences of the
paper's Table 2 (Fig. 12) and of the instructions (§6). Every function here works the same way
for every language; the module-level names without a ``lexicon`` argument are the Japanese.

Words. A person does not stick to one word per thing, so every category has two nouns
("nuigurumi" and "kuma" for the stuffed toy, "stuffed toy" and "teddy"), every motion two verbs
and each reward sign two evaluation heads ("ii" / "yoi", "good" / "nice"); the first of each is
the word of Table 2. Attributes describe the toy: adjectives true of every toy of a category
("yawarakai boru", the paper's "it's a soft ball", §4.1), the toy's colour and its size within
its category, read from the toys' catalogue (:mod:`cogarch.tabletop.world.objects`) by
:func:`toy_attributes`.

Grammar. A sentence is one of the file's ``templates`` (what the partner says) or ``patterns``
(general sentence patterns a speaker accepts besides, which the judge accepts but the partner
never says), with every ``{SLOT}`` filled by one phrase of :attr:`Lexicon.slots`; an ``article``
rule, when the file has one, then writes the article before a vowel ("a" → "an"). :func:`language`
is the set of all of them and is what the judge accepts, so the novel Table-2 sentences such as
"nuigurumi wo huru no ha ii ne" are grammatical although the partner never says them. An object
(``OBJ``) is a noun, optionally after one attribute. The partner
(:mod:`cogarch.tabletop.world.partner`) only says sentences that are true of the step: every word
that means something means the true object, motion or reward, and every attribute is true of
the toy. It therefore never says "good to shake a stuffed toy", which would need a positive
reward for shaking a stuffed toy, and the reward table never gives one (the paper: the sentence
"is not actually observed because it violates the experimental setting", §6).

Meaning is lexical (:func:`parse`): object nouns denote categories, verbs (any form) denote
motions, the evaluation heads and the interjections ("yes", "no") denote the positive /
negative reward sign, and the imperatives ("tsukame", "pick up") denote reward sign zero: they
only ever request the pick-up from the desk, which the reward table always rewards 0 (the paper
does not say which reward the "X wo tsukame" sentences of Table 2 denote; pick-up from the desk
is never rewarded, so we read them as r = 0). An attribute agrees with a noun of a category when
it is true of some toy of that category (:func:`category_attributes`): "akai boru" agrees (a red
ball exists), "akai nuigurumi" does not. Everything else is a function word.

Spelling. The paper's Table 2 writes "katazakeru"; that is a typo for katazukeru ("clean up", as
Table 2's translations say), which is what the Japanese lexicon uses. Hepburn/Kunrei romanization
is mixed as in the paper ("tsukame", "huru"); loanwords drop the long vowel as the tokenizer does
(シェーカー → "sheka").
"""

from __future__ import annotations

import itertools
import re
import tomllib
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from functools import cache
from importlib import resources
from statistics import median
from types import MappingProxyType
from typing import Any, Final

from cogarch.errors import ConfigError, InputError
from cogarch.tabletop.names import CATEGORIES, CONCEPTS, MOTIONS, REWARD_SIGNS
from cogarch.tabletop.world.objects import CATALOGUE, PALETTE, Toy
from cogarch.tabletop.world.partner_config import SPEECH_ACTS

__all__ = [
    "FORMS",
    "LANGUAGES",
    "LEXICON",
    "SLOTS",
    "TEMPLATES",
    "Lexicon",
    "Parse",
    "category_attributes",
    "check_language",
    "instruction_sentences",
    "language",
    "lexicon",
    "parse",
    "rules",
    "table2_sentences",
    "template_sentences",
    "template_slots",
    "toy_attributes",
]

_DATA: Final = "lexicons"
_VOWELS: Final = "aeiou"
"""The vowel letters, before which the ``article`` rule writes its other form."""
_SLOT: Final = re.compile(r"\{(\w+)\}")
_TEMPLATE_NAMES: Final = frozenset(t for templates in SPEECH_ACTS.values() for t in templates)

LANGUAGES: Final = tuple(
    sorted(
        f.name.removesuffix(".toml")
        for f in resources.files(__package__).joinpath(_DATA).iterdir()
        if f.name.endswith(".toml")
    )
)
"""The languages a partner can speak: one data file each (``ja``, ``en``)."""


def _split(verb: Mapping[str, str]) -> Iterable[str]:
    """The words of every form of ``verb`` ("clean up" is two)."""
    return (w for form in verb.values() for w in form.split())


@dataclass(frozen=True, eq=False)
class Lexicon:
    """One language of the partner: its words, grouped by what they denote, and its grammar
    (paper §4.1, Table 2; the fields are the tables of the data file, docs/grammar.md).

    In every tuple of synonyms the first entry is the word of the paper's Table 2.
    """

    language: str
    """The language's code, the data file's name (``"ja"``, ``"en"``)."""
    name: str
    tokenizer: str
    """The tokenizer that reads the language (``[language] tokenizer`` of the robot)."""
    question: str
    """What the robot asks of a toy it cannot place ("kore ha nani?", "what is this?")."""
    typing: str
    """What a person teaching the robot may type ("romaji or Japanese")."""
    example: str
    """An example of what a person may say."""
    voice: str
    """The espeak-ng voice that speaks the language."""
    objects: Mapping[str, tuple[str, ...]]
    """Category → noun phrases; "supure kan" is two words."""
    verbs: Mapping[str, tuple[Mapping[str, str], ...]]
    """Motion → verbs, each a mapping form ("dictionary", "past", ...) → word or phrase."""
    forms: Mapping[str, str]
    """Verb slot of the templates → the verb form that fills it."""
    evaluations: Mapping[str, Mapping[str, tuple[str, ...]]]
    """Reward sign → evaluation head → the ways to say it, patterns with ``{HEAD}``
    ("{HEAD} desu yo", "very {HEAD}"); no head for sign zero."""
    interjections: Mapping[str, tuple[str, ...]]
    """Reward sign → answer words that say it ("yes", "no"); the ``INTERJ`` slot."""
    implied_rewards: Mapping[str, str]
    """Word or phrase → reward sign it implies without being an evaluation ("tsukame" → zero)."""
    attributes: Mapping[str, tuple[str, ...]]
    """Category → adjectives true of every object of that category."""
    colours: Mapping[str, str]
    """Palette colour of :mod:`cogarch.tabletop.world.objects` → its attribute phrase."""
    sizes: Mapping[str, str]
    """``"large"`` / ``"small"`` (within the toy's category) → adjective."""
    function_words: tuple[str, ...]
    """Particles, copulas, articles, pronouns, adverbs: the words that denote nothing."""
    literal_slots: Mapping[str, tuple[str, ...]]
    """Slot → phrases that fill it whatever the step (sentence-final particles, copulas)."""
    article: tuple[str, str] | None
    """``(word, before_vowel)``: the article and how it is written before a vowel, or None."""
    templates: Mapping[str, str]
    """Template name → pattern: what the partner says (:data:`SPEECH_ACTS`' names)."""
    patterns: Mapping[str, str]
    """Pattern name → pattern: sentences the judge accepts that the partner never says."""
    table2: tuple[tuple[str, str, str], ...]
    """Table 2's six patterns for one object (``{NOUN}``), with their motion and reward sign."""
    instructions: Mapping[str, str]
    """Motion → an instruction to do it to ``{NOUN}`` (§6)."""
    near_misses: tuple[str, ...]
    """Real words close to the partner's that it never says, what a recogniser mishears."""
    fillers: tuple[str, ...]
    """Hesitations the recogniser may insert."""
    insertions: tuple[str, ...]
    """Short words an insertion error adds besides the fillers."""

    @property
    def words(self) -> tuple[str, ...]:
        """Every word of the lexicon once, in a fixed order (for vocabularies and iteration)."""
        groups = (
            (w for nouns in self.objects.values() for noun in nouns for w in noun.split()),
            (w for lexemes in self.verbs.values() for verb in lexemes for w in _split(verb)),
            (w for heads in self.evaluations.values() for w in heads),
            (w for words in self.interjections.values() for w in words),
            (w for adjectives in self.attributes.values() for w in adjectives),
            (
                w
                for phrase in (*self.colours.values(), *self.sizes.values())
                for w in phrase.split()
            ),
            self.function_words,
        )
        return tuple(dict.fromkeys(itertools.chain.from_iterable(groups)))

    @property
    def nouns(self) -> tuple[str, ...]:
        """Every noun phrase, in category order."""
        return tuple(n for nouns in self.objects.values() for n in nouns)

    @property
    def attribute_phrases(self) -> tuple[str, ...]:
        """Every attribute phrase once: the categories' adjectives, colours, sizes."""
        groups = (
            (a for adjectives in self.attributes.values() for a in adjectives),
            self.colours.values(),
            self.sizes.values(),
        )
        return tuple(dict.fromkeys(itertools.chain.from_iterable(groups)))

    @property
    def slots(self) -> Mapping[str, tuple[str, ...]]:
        """Slot → every phrase that may fill it (the grammar). ``OBJ`` is a noun with or
        without one attribute before it ("karui marakasu"); ``NOUN`` a bare noun."""
        return _slots(self)

    def verb_forms(self, form: str) -> tuple[str, ...]:
        """Every verb's ``form`` ("past", ...), for the verbs that have it, in motion order."""
        return tuple(v[form] for verbs in self.verbs.values() for v in verbs if form in v)

    def render(self, pattern: str, fills: Mapping[str, str]) -> str:
        """``pattern`` with its slots filled, and the article rule applied ("a orange" →
        "an orange")."""
        tokens = pattern.format(**fills).split()
        if self.article is not None:
            word, before_vowel = self.article
            tokens = [
                before_vowel if t == word and following[:1] and following[0] in _VOWELS else t
                for t, following in zip(tokens, [*tokens[1:], ""], strict=True)
            ]
        return " ".join(tokens)


# --- reading a data file ------------------------------------------------------------------


def _table(data: Mapping[str, Any], key: str, where: str) -> dict[str, Any]:
    value = data.get(key, {})
    if not isinstance(value, dict):
        raise ConfigError(f"{where}: [{key}] must be a table")
    return value


def _strings(value: Any, where: str) -> tuple[str, ...]:
    if not isinstance(value, list) or not all(isinstance(v, str) and v for v in value):
        raise ConfigError(f"{where}: must be a list of non-empty strings, got {value!r}")
    return tuple(value)


def _string(value: Any, where: str) -> str:
    if not isinstance(value, str) or not value:
        raise ConfigError(f"{where}: must be a non-empty string, got {value!r}")
    return value


def _same_keys(table: Mapping[str, Any], expected: Iterable[str], where: str) -> None:
    expected = tuple(expected)
    if tuple(table) != expected:
        raise ConfigError(f"{where}: expected the keys {expected} in order, not {tuple(table)}")


def _frozen(mapping: Mapping[str, Any]) -> Mapping[str, Any]:
    return MappingProxyType(dict(mapping))


def _read(language: str, data: dict[str, Any]) -> Lexicon:
    """A :class:`Lexicon` from a parsed data file; ConfigError naming the bad table or key."""
    where = f"lexicons/{language}.toml"
    objects = _table(data, "objects", where)
    _same_keys(objects, CATEGORIES, f"{where} [objects]")
    verbs = _table(data, "verbs", where)
    _same_keys(verbs, MOTIONS, f"{where} [verbs]")
    for motion, lexemes in verbs.items():
        if not isinstance(lexemes, list) or not all(isinstance(v, dict) for v in lexemes):
            raise ConfigError(f"{where} [verbs.{motion}]: must be an array of tables")
    forms = _table(data, "evaluation_forms", where)
    evaluations = _table(data, "evaluations", where)
    for sign, heads in evaluations.items():
        if sign not in REWARD_SIGNS or not isinstance(heads, dict):
            raise ConfigError(f"{where} [evaluations.{sign}]: not a table of a reward sign")
        for head, group in heads.items():
            if group not in forms:
                raise ConfigError(f"{where} [evaluations.{sign}] {head}: no form group {group!r}")
    attributes = _table(data, "attributes", where)
    _same_keys(attributes, CATEGORIES, f"{where} [attributes]")
    colours = _table(data, "colours", where)
    if set(colours) != set(PALETTE):
        raise ConfigError(f"{where} [colours]: expected the palette {sorted(PALETTE)}")
    article = _table(data, "article", where)
    templates = _table(data, "templates", where)
    if set(templates) != _TEMPLATE_NAMES:
        raise ConfigError(f"{where} [templates]: expected the templates {sorted(_TEMPLATE_NAMES)}")
    sizes = _table(data, "sizes", where)
    _same_keys(sizes, ("large", "small"), f"{where} [sizes]")
    recognizer = _table(data, "recognizer", where)
    out = Lexicon(
        language=language,
        name=_string(data.get("name"), f"{where} name"),
        tokenizer=_string(data.get("tokenizer"), f"{where} tokenizer"),
        question=_string(data.get("question"), f"{where} question"),
        typing=_string(data.get("typing"), f"{where} typing"),
        example=_string(data.get("example"), f"{where} example"),
        voice=_string(data.get("voice"), f"{where} voice"),
        objects=_frozen({c: _strings(v, f"{where} objects.{c}") for c, v in objects.items()}),
        verbs=_frozen({m: tuple(_frozen(v) for v in lexemes) for m, lexemes in verbs.items()}),
        forms=_frozen(_table(data, "forms", where)),
        evaluations=_frozen(
            {
                sign: _frozen({h: _strings(forms[g], f"{where} {g}") for h, g in heads.items()})
                for sign, heads in evaluations.items()
            }
        ),
        interjections=_frozen(
            {
                s: _strings(v, f"{where} interjections.{s}")
                for s, v in _table(data, "interjections", where).items()
            }
        ),
        implied_rewards=_frozen(_table(data, "implied_rewards", where)),
        attributes=_frozen({c: _strings(v, f"{where} attributes") for c, v in attributes.items()}),
        colours=_frozen(colours),
        sizes=_frozen(sizes),
        function_words=_strings(_table(data, "words", where).get("function"), f"{where} words"),
        literal_slots=_frozen(
            {s: _strings(v, f"{where} slots.{s}") for s, v in _table(data, "slots", where).items()}
        ),
        article=(
            (
                _string(article.get("word"), f"{where} article.word"),
                _string(article.get("before_vowel"), f"{where} article.before_vowel"),
            )
            if article
            else None
        ),
        templates=_frozen(templates),
        patterns=_frozen(_table(data, "patterns", where)),
        table2=tuple(
            (_string(row.get("pattern"), f"{where} table2"), row.get("motion"), row.get("reward"))
            for row in data.get("table2", [])
        ),
        instructions=_frozen(_table(data, "instructions", where)),
        near_misses=_strings(recognizer.get("near_misses"), f"{where} recognizer.near_misses"),
        fillers=_strings(recognizer.get("fillers"), f"{where} recognizer.fillers"),
        insertions=_strings(recognizer.get("insertions"), f"{where} recognizer.insertions"),
    )
    _check(out, where)
    return out


def _check(lexicon: Lexicon, where: str) -> None:
    """The grammar's cross-references: known slots, known words, names of the task."""
    slots = lexicon.slots
    if empty := [slot for slot, phrases in slots.items() if not phrases]:
        raise ConfigError(f"{where}: nothing fills the slots {', '.join(empty)} (see [forms])")
    words = set(lexicon.words)
    for name, pattern in {**lexicon.templates, **lexicon.patterns}.items():
        for slot in _SLOT.findall(pattern):
            if slot not in slots:
                raise ConfigError(f"{where}: {name} has the unknown slot {{{slot}}}")
        literal = _SLOT.sub(" ", pattern).split()
        if unknown := [w for w in literal if w not in words]:
            raise ConfigError(f"{where}: {name} uses words of no table: {', '.join(unknown)}")
    for slot, phrases in {**lexicon.literal_slots, "EVAL": slots["EVAL"]}.items():
        if unknown := [w for p in phrases for w in p.split() if w not in words]:
            raise ConfigError(f"{where}: slot {slot} uses words of no table: {', '.join(unknown)}")
    for pattern, motion, sign in lexicon.table2:
        if motion not in MOTIONS or sign not in REWARD_SIGNS or "{NOUN}" not in pattern:
            raise ConfigError(f"{where}: table2 {pattern!r}: needs {{NOUN}}, a motion, a reward")
    if tuple(lexicon.instructions) != MOTIONS:
        raise ConfigError(f"{where} [instructions]: expected the motions {MOTIONS}")
    signs = {*lexicon.implied_rewards.values(), *lexicon.interjections}
    if not signs <= set(REWARD_SIGNS):
        raise ConfigError(f"{where}: implied rewards and interjections need reward signs")
    if article := lexicon.article:
        if article[0] not in words or article[1] not in words:
            raise ConfigError(f"{where} [article]: both words must be function words")


@cache
def _slots(lexicon: Lexicon) -> Mapping[str, tuple[str, ...]]:
    nouns, attributes = lexicon.nouns, lexicon.attribute_phrases
    slots = {
        "NOUN": nouns,
        "ATTR": attributes,
        "OBJ": (*nouns, *(f"{a} {n}" for a in attributes for n in nouns)),
        **{slot: lexicon.verb_forms(form) for slot, form in lexicon.forms.items()},
        "EVAL": tuple(
            form.format(HEAD=head)
            for heads in lexicon.evaluations.values()
            for head, forms in heads.items()
            for form in forms
        ),
    }
    if lexicon.interjections:
        slots["INTERJ"] = tuple(w for words in lexicon.interjections.values() for w in words)
    return MappingProxyType({**slots, **lexicon.literal_slots})


def check_language(language: str, key: str = "language") -> None:
    """ConfigError naming ``key`` unless ``language`` is one of :data:`LANGUAGES`."""
    if language not in LANGUAGES:
        raise ConfigError(f"{key}: unknown language {language!r}; known: {', '.join(LANGUAGES)}")


@cache
def lexicon(language: str = "ja") -> Lexicon:
    """The partner's lexicon and grammar in ``language`` (one of :data:`LANGUAGES`), read once
    from its data file; ConfigError for an unknown language or a malformed file."""
    check_language(language)
    text = resources.files(__package__).joinpath(_DATA, f"{language}.toml").read_text("utf-8")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"lexicons/{language}.toml: not valid TOML ({exc})") from exc
    return _read(language, data)


LEXICON: Final = lexicon("ja")
"""The Japanese lexicon, the paper's."""
TEMPLATES: Final = LEXICON.templates
"""The Japanese templates: template name → pattern. Words outside braces are literal."""
FORMS: Final = LEXICON.forms
"""Verb slot → the verb form that fills it (Japanese)."""
SLOTS: Final = LEXICON.slots
"""Slot → every phrase that may fill it (Japanese)."""


def _pattern(name: str, lexicon: Lexicon) -> str:
    patterns = {**lexicon.templates, **lexicon.patterns}
    if name not in patterns:
        raise InputError(f"unknown template {name!r}; expected one of {tuple(patterns)}")
    return patterns[name]


def template_slots(template: str, lexicon: Lexicon = LEXICON) -> tuple[str, ...]:
    """The slots of ``template`` (a template or a judge's pattern), in order."""
    return tuple(_SLOT.findall(_pattern(template, lexicon)))


@cache
def template_sentences(template: str, lexicon: Lexicon = LEXICON) -> tuple[str, ...]:
    """Every sentence of ``template``, any phrase of the slots in any slot, sorted."""
    slots = template_slots(template, lexicon)
    pattern = _pattern(template, lexicon)
    return tuple(
        sorted(
            lexicon.render(pattern, dict(zip(slots, choice, strict=True)))
            for choice in itertools.product(*(lexicon.slots[s] for s in slots))
        )
    )


@cache
def rules(lexicon: Lexicon = LEXICON) -> Mapping[str, str]:
    """Every grammatical sentence → the first template or pattern (in the file's order,
    templates first) that accepts it: the judge, and its reasons."""
    out: dict[str, str] = {}
    for name in (*lexicon.templates, *lexicon.patterns):
        for sentence in template_sentences(name, lexicon):
            out.setdefault(sentence, name)
    return MappingProxyType(out)


@cache
def language(lexicon: Lexicon = LEXICON) -> frozenset[str]:
    """Every grammatical sentence: all templates and patterns filled from the slots (the
    judge)."""
    return frozenset(rules(lexicon))


# --- attributes of the toys -----------------------------------------------------------------


def toy_attributes(toy: Toy, lexicon: Lexicon = LEXICON) -> tuple[str, ...]:
    """The attribute phrases true of ``toy``: its category's adjectives, its colour (if the
    lexicon names it) and its size against the median of its category ("ookii" above,
    "chiisai" below)."""
    middle = median(t.size for t in CATALOGUE if t.category == toy.category)
    words = list(lexicon.attributes[toy.category])
    if toy.colour in lexicon.colours:
        words.append(lexicon.colours[toy.colour])
    if toy.size != middle:
        words.append(lexicon.sizes["large" if toy.size > middle else "small"])
    return tuple(words)


@cache
def category_attributes(category: str, lexicon: Lexicon = LEXICON) -> frozenset[str]:
    """The attributes that agree with a noun of ``category``: true of some toy of it."""
    if category not in CATEGORIES:
        raise InputError(f"unknown category {category!r}; expected one of {CATEGORIES}")
    return frozenset(
        a for t in CATALOGUE if t.category == category for a in toy_attributes(t, lexicon)
    )


# --- the judge ------------------------------------------------------------------------------


@dataclass(frozen=True)
class Parse:
    """What a sentence says (the judging of paper Fig. 10A).

    ``said`` maps each concept (object, motion, reward) to the canonical values its words name
    (``cogarch.names``): empty when the sentence does not express that concept, two or more
    when it names several. ``disagreeing`` lists the attributes that are not true of the
    noun they qualify ("katai nuigurumi"). ``rule`` is the template or pattern of the grammar
    that accepts the sentence (:func:`rules`), None when it is not grammatical.
    """

    grammatical: bool
    said: Mapping[str, frozenset[str]]
    disagreeing: tuple[str, ...] = ()
    rule: str | None = None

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


@cache
def _denotations(lexicon: Lexicon) -> tuple[tuple[tuple[str, ...], str, str], ...]:
    """(word sequence, concept, value) for every meaning-bearing word of the lexicon."""
    return (
        *((tuple(n.split()), "object", c) for c, nouns in lexicon.objects.items() for n in nouns),
        *(
            (tuple(w.split()), "motion", m)
            for m, verbs in lexicon.verbs.items()
            for forms in verbs
            for w in forms.values()
        ),
        *(((w,), "reward", sign) for sign, heads in lexicon.evaluations.items() for w in heads),
        *(((w,), "reward", s) for s, words in lexicon.interjections.items() for w in words),
        *((tuple(w.split()), "reward", sign) for w, sign in lexicon.implied_rewards.items()),
    )


def _at(tokens: tuple[str, ...], phrase: tuple[str, ...], i: int) -> bool:
    return tokens[i : i + len(phrase)] == phrase


def _disagreeing(tokens: tuple[str, ...], lexicon: Lexicon) -> tuple[str, ...]:
    """The attributes of ``tokens`` directly before a noun that they are not true of."""
    nouns = [(tuple(n.split()), c) for c, ns in lexicon.objects.items() for n in ns]
    out = []
    for attribute in lexicon.attribute_phrases:
        phrase = tuple(attribute.split())
        for i in range(len(tokens)):
            if not _at(tokens, phrase, i):
                continue
            after = i + len(phrase)
            qualified = {c for noun, c in nouns if _at(tokens, noun, after)}
            if any(attribute not in category_attributes(c, lexicon) for c in qualified):
                out.append(attribute)
    return tuple(out)


def parse(sentence: str, lexicon: Lexicon = LEXICON) -> Parse:
    """Judge ``sentence``: is it in :func:`language`, what it names, which attributes disagree.

    Case and runs of whitespace are ignored. Meaning is read from the words (see the module
    docstring), also for ungrammatical sentences, so a judge can score the content of a
    sentence and its grammar separately (Fig. 10).
    """
    tokens = tuple(sentence.lower().split())
    said: dict[str, set[str]] = {c: set() for c in CONCEPTS}
    for phrase, concept, value in _denotations(lexicon):
        if any(_at(tokens, phrase, i) for i in range(len(tokens))):
            said[concept].add(value)
    rule = rules(lexicon).get(" ".join(tokens))
    return Parse(
        grammatical=rule is not None,
        said=MappingProxyType({c: frozenset(v) for c, v in said.items()}),
        disagreeing=_disagreeing(tokens, lexicon),
        rule=rule,
    )


def table2_sentences(lexicon: Lexicon = LEXICON) -> list[tuple[str, str, str, str]]:
    """The paper's 24 evaluation sentences as (sentence, category, motion, reward sign).

    Objects in ``CATEGORIES`` order, then the six patterns of the lexicon's ``table2`` (paper
    Table 2; "tsukame" sentences have reward sign zero, see the module docstring), each with
    the category's first noun.
    """
    return [
        (lexicon.render(pattern, {"NOUN": lexicon.objects[c][0]}), c, motion, sign)
        for c in CATEGORIES
        for pattern, motion, sign in lexicon.table2
    ]


def instruction_sentences(lexicon: Lexicon = LEXICON) -> list[tuple[str, str, str]]:
    """Every object category × motion instruction: ``(sentence, category, motion)``, each with
    the category's first noun (the paper's Table 2 word) in the lexicon's ``instructions``."""
    return [
        (lexicon.render(lexicon.instructions[m], {"NOUN": lexicon.objects[c][0]}), c, m)
        for c in CATEGORIES
        for m in MOTIONS
    ]

"""The ``"english"`` tokenizer and English verb forms, for a partner who speaks English.

Registered with the platform as ``[language] tokenizer = "english"`` (the package's
``cogarch.tokenizers`` entry point, :mod:`cogarch.language.tokenize`).

Words are the platform's Unicode words (:class:`~cogarch.language.tokenize.UnicodeWords`):
NFKC-normalised, lower-cased, split at whitespace and punctuation, an apostrophe inside a word
kept ("No, that's BAD!" → no, that's, bad). Given the ``known`` words of a vocabulary, a word
that is not known but is a known word written without its apostrophe ("thats") or in the other
spelling of British and American English ("gray") becomes that known word, as the Japanese
tokenizer maps "booru" to "boru"; words that are still unknown are returned as they are, for the
vocabulary to report.

Verb forms (:func:`dictionary_forms`, :func:`inflections`) let the robot read an instruction's
verb in a form it never heard ("shakes", "grasping") as a heard form of the same verb
(:func:`cogarch.tabletop.language.forms.known_form`), as the Japanese rules of
:mod:`cogarch.tabletop.language.inflection` do: the regular endings -s / -es, -ing and -ed are
undone (with the silent e and the doubled consonant of English spelling) and each candidate is
conjugated again.
"""

from __future__ import annotations

from collections.abc import Collection
from typing import Final

from cogarch.language.tokenize import UnicodeWords
from cogarch.tabletop.language.spelling import known_spelling

__all__ = ["EnglishWords", "dictionary_forms", "inflections"]

#: American spelling → British, the lexicon's ("gray" → "grey").
_SPELLINGS: Final = {"gray": "grey", "color": "colour", "colored": "coloured"}
_VOWELS: Final = "aeiou"


def _key(word: str) -> str:
    """``word`` without apostrophes, in British spelling: two spellings of one word share it."""
    word = word.replace("'", "")
    return _SPELLINGS.get(word, word)


class EnglishWords:
    """English words in the lexicon's spelling (see the module docstring)."""

    def __init__(self) -> None:
        self._words = UnicodeWords()

    def __call__(self, text: str, known: Collection[str] | None = None) -> list[str]:
        return known_spelling(self._words(text), known, _key)


def _doubles(stem: str) -> bool:
    """Whether a verb doubles its last consonant before -ing / -ed (consonant, vowel,
    consonant: "grab" → "grabbing"; not after w, x, y)."""
    return (
        len(stem) >= 3
        and stem[-1] not in _VOWELS + "wxy"
        and stem[-2] in _VOWELS
        and stem[-3] not in _VOWELS
    )


def inflections(lemma: str) -> set[str]:
    """The regular forms of the verb whose dictionary form is ``lemma``: -s, -ing, -ed
    (``lemma`` included)."""
    forms = {lemma, lemma + ("es" if lemma.endswith(("s", "sh", "ch", "x", "z", "o")) else "s")}
    if lemma.endswith("ie"):
        forms |= {lemma[:-2] + "ying", lemma + "d"}
    elif lemma.endswith("e") and not lemma.endswith("ee"):
        forms |= {lemma[:-1] + "ing", lemma + "d"}
    elif lemma.endswith("y") and len(lemma) > 1 and lemma[-2] not in _VOWELS:
        forms |= {lemma + "ing", lemma[:-1] + "ies", lemma[:-1] + "ied"}
    else:
        stem = lemma + lemma[-1] if _doubles(lemma) else lemma
        forms |= {stem + "ing", stem + "ed"}
    return forms


def dictionary_forms(word: str) -> set[str]:
    """Every dictionary form ``word`` could be a regular inflection of (``word`` included)."""
    stems = {word}
    for ending in ("ing", "ed", "es", "s", "d", "ies", "ied"):
        if word.endswith(ending) and len(word) > len(ending) + 1:
            stem = word[: -len(ending)]
            stems |= {stem, stem + "e", stem + "y", stem[:-1]}
            if ending == "ing" and stem.endswith("y"):
                stems.add(stem[:-1] + "ie")
    return {lemma for lemma in stems if lemma and word in inflections(lemma)}

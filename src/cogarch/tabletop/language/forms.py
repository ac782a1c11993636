"""An unknown verb form → a heard form of the same verb, in the partner's language (paper §6).

An instruction may ask with a verb form the robot never heard: the Japanese imperative "hure"
(shake!) or request "katazukete" (clean it up, please), the English "shakes" or "grasping".
:func:`known_form` undoes the language's regular endings to candidate dictionary forms,
conjugates each candidate again, and keeps the forms the vocabulary knows
(:mod:`cogarch.tabletop.language.inflection` for Japanese,
:mod:`cogarch.tabletop.language.english` for English, chosen by the robot's tokenizer). A form
of the same verb is what the robot can understand. :func:`heard_forms` gives every heard form of
the word's verb, so that a reader can take the form the robot learnt best (the instruction
reader takes the one that tells most about the motion, :mod:`cogarch.tabletop.planning.instruct`);
:func:`known_form` takes the one sharing the longest beginning with the word.
"""

from __future__ import annotations

from collections.abc import Container, Iterable, Mapping
from types import MappingProxyType, ModuleType
from typing import Final

from cogarch.tabletop.language import english, inflection

__all__ = ["CONJUGATIONS", "heard_forms", "known_form"]

CONJUGATIONS: Final[Mapping[str, ModuleType]] = MappingProxyType(
    {"japanese": inflection, "english": english}
)
"""Tokenizer → the module of its language's verb forms (``dictionary_forms``, ``inflections``);
a tokenizer without one reads only the forms it heard."""


def _shared_start(a: str, b: str) -> int:
    n = 0
    for x, y in zip(a, b, strict=False):
        if x != y:
            break
        n += 1
    return n


def heard_forms(
    word: str, vocabulary: Container[str] & Iterable[str], tokenizer: str = "japanese"
) -> tuple[str, ...]:
    """The forms of ``word`` the vocabulary knows: ``word`` itself first if known, then every
    known form of the same verb in the language of ``tokenizer``, those sharing the longest
    beginning with ``word`` first (a word that is no verb form has only itself)."""
    known = [word] if word in vocabulary else []
    conjugation = CONJUGATIONS.get(tokenizer)
    if conjugation is None:
        return tuple(known)
    forms = {
        f for lemma in conjugation.dictionary_forms(word) for f in conjugation.inflections(lemma)
    }
    others = [w for w in vocabulary if w in forms and w != word]
    others.sort(key=lambda w: -_shared_start(w, word))  # stable: the vocabulary's order on ties
    return (*known, *others)


def known_form(
    word: str, vocabulary: Container[str] & Iterable[str], tokenizer: str = "japanese"
) -> str | None:
    """``word`` if the vocabulary knows it, else the known form of the same verb in the language
    of ``tokenizer`` that shares the longest beginning with it, else None."""
    forms = heard_forms(word, vocabulary, tokenizer)
    return forms[0] if forms else None

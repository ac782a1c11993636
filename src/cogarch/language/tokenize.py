"""Utterances → word lists, by a tokenizer named in the language configuration.

The paper segments its Japanese utterances with MeCab (§4.1); nothing else in the method
depends on the language, so the tokenizer is a plug-in, like a concept model: a callable
``(text, known) -> list[str]`` registered by name (:func:`register_tokenizer`) and chosen by
``[language] tokenizer = "name"``. A saved model names its tokenizer, so that ``understand``
and ``predict`` read a sentence as learning did.

- ``"unicode"`` (the default, :class:`UnicodeWords`): NFKC-normalised, lower-cased words,
  split at whitespace and punctuation; an apostrophe or hyphen inside a word stays
  ("that's", "tea-time"). English, German, romanised text read as written.
- Other tokenizers come from a package that registers them, either on import or through the
  entry-point group ``cogarch.tokenizers`` (``name = "module:factory"``), which is looked up
  when a name is not registered yet (:class:`cogarch.plugins.Registry`) (a saved model that
  names a task's tokenizer finds it without the platform importing that task).

``known`` is the vocabulary's words when a sentence is read by a learnt model; a tokenizer may
use it to map a spelling variant to the known word (the Japanese one maps "booru" to "boru").
"""

from __future__ import annotations

import re
import unicodedata
from collections.abc import Callable, Collection
from typing import Final, Protocol

from cogarch.names import DEFAULT_TOKENIZER
from cogarch.plugins import Registry

__all__ = [
    "DEFAULT_TOKENIZER",
    "ENTRY_POINT_GROUP",
    "Tokenizer",
    "UnicodeWords",
    "get_tokenizer",
    "register_tokenizer",
    "registered_tokenizers",
    "tokenize",
]

ENTRY_POINT_GROUP: Final = "cogarch.tokenizers"


class Tokenizer(Protocol):
    """An utterance's words, in order; ``known``: the words of the vocabulary that reads it."""

    def __call__(self, text: str, known: Collection[str] | None = None) -> list[str]: ...


_TOKENIZERS: Final = Registry[Tokenizer](ENTRY_POINT_GROUP, "tokenizer", "language.tokenizer")


def register_tokenizer(name: str) -> Callable[[Callable[[], Tokenizer]], Callable[[], Tokenizer]]:
    """Decorator: make a tokenizer factory (a class or function of no arguments) available as
    ``[language] tokenizer = name``."""
    return _TOKENIZERS.register(name)


def registered_tokenizers() -> tuple[str, ...]:
    """The names of every tokenizer registered or declared by an installed package."""
    return _TOKENIZERS.names()


def get_tokenizer(name: str) -> Tokenizer:
    """The tokenizer registered as ``name`` (one instance per name); a
    :class:`~cogarch.errors.ConfigError` naming the known ones if there is none."""
    return _TOKENIZERS.get(name)


def tokenize(
    text: str, known: Collection[str] | None = None, tokenizer: str = DEFAULT_TOKENIZER
) -> list[str]:
    """``text``'s words by the tokenizer named ``tokenizer``; ``TypeError`` for a non-string."""
    if not isinstance(text, str):
        raise TypeError(f"an utterance must be a str, got {type(text).__name__}")
    return get_tokenizer(tokenizer)(text, known)


# A word: letters, digits and marks, with inner apostrophes or hyphens ("that's", "x-ray").
_WORD: Final = re.compile(r"[^\W_]+(?:['’\-][^\W_]+)*")


@register_tokenizer(DEFAULT_TOKENIZER)
class UnicodeWords:
    """Lower-cased Unicode words, punctuation stripped: "No, that's BAD!" → no, that's, bad.

    Text is NFKC-normalised first (full-width letters become ASCII) and case-folded; a typographic
    apostrophe becomes ``'``. Scripts without spaces between words (Japanese, Chinese) need a
    segmenting tokenizer of their own.
    """

    def __call__(self, text: str, known: Collection[str] | None = None) -> list[str]:
        text = unicodedata.normalize("NFKC", text).casefold()
        return [w.replace("’", "'") for w in _WORD.findall(text)]

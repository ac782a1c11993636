"""A word in another spelling of a known word → the known word, for every tokenizer of the task.

A person types "booru" for the vocabulary's "boru", "thats" for "that's": each language says,
by a ``key``, which spellings are one word (vowel length in romaji, the apostrophe and British /
American spelling in English), and :func:`known_spelling` maps an unknown word to the one known
word with its key.
"""

from __future__ import annotations

from collections.abc import Callable, Collection

__all__ = ["known_spelling"]


def known_spelling(
    words: list[str], known: Collection[str] | None, key: Callable[[str], str]
) -> list[str]:
    """Each word, or the one known word with the same ``key`` (if exactly one); known words and
    words without such a match stay as they are."""
    if not known or all(word in known for word in words):
        return words
    by_key: dict[str, list[str]] = {}
    for word in known:
        by_key.setdefault(key(word), []).append(word)
    out = []
    for word in words:
        matches = by_key.get(key(word), [])
        out.append(matches[0] if word not in known and len(matches) == 1 else word)
    return out

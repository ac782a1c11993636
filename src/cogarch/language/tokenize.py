"""Utterances → word lists, in the romanized spelling of the paper's Table 2 (§4.1).

Romanized utterances ("boru wo nigiru no ha ii ne") are split on whitespace. Utterances written
in kana / kanji ("ぬいぐるみを振るのはいいね") are segmented by MeCab (fugashi + unidic-lite, the
``ja`` extra) as in the paper, and each word's dictionary reading (UniDic's ``kana`` field, which
spells particles as written: を → ヲ, は → ハ) is romanized by :func:`romanize` into the same
spelling: Hepburn, except ふ → "hu"; the long-vowel mark ー is dropped (ボール → "boru"); small っ
doubles the next consonant.
"""

from __future__ import annotations

import string
import unicodedata
from functools import cache
from typing import Any

from cogarch.errors import CogarchError

__all__ = ["MissingExtraError", "romanize", "tokenize"]

_EXTRA_HINT = "pip install 'cogarch[ja]'"

# One mora per katakana (the basic syllabary plus voiced / semi-voiced and obsolete kana).
_KANA: dict[str, str] = dict(
    zip(
        "アイウエオカキクケコサシスセソタチツテトナニヌネノハヒフヘホマミムメモヤユヨ"
        "ラリルレロワヰヱヲンガギグゲゴザジズゼゾダヂヅデドバビブベボパピプペポヴ"
        "ァィゥェォヵヶヮ",
        "a i u e o ka ki ku ke ko sa shi su se so ta chi tsu te to na ni nu ne no "
        "ha hi hu he ho ma mi mu me mo ya yu yo ra ri ru re ro wa i e wo n "
        "ga gi gu ge go za ji zu ze zo da ji zu de do ba bi bu be bo pa pi pu pe po vu "
        "a i u e o ka ke wa".split(),
        strict=True,
    )
)
_SMALL_Y = {"ャ": "a", "ュ": "u", "ョ": "o"}  # palatalised mora: キャ → kya, シャ → sha
_SMALL_VOWEL = {"ァ": "a", "ィ": "i", "ゥ": "u", "ェ": "e", "ォ": "o"}  # ティ → ti, ファ → fa
_STEM_BEFORE_SMALL_VOWEL = {"フ": "f", "ウ": "w", "イ": "y"}  # ファ fa, ウィ wi, イェ ye
_SOKUON, _CHOONPU, _N = "ッ", "ー", "ン"
_PUNCTUATION = string.punctuation + "「」『』（）、。・！？…〜～"
# Unicode blocks that mark an utterance as Japanese script (after NFKC normalisation).
_JAPANESE_BLOCKS = ((0x3040, 0x30FF), (0x3400, 0x4DBF), (0x4E00, 0x9FFF), (0xF900, 0xFAFF))


class MissingExtraError(CogarchError, ImportError):
    """Japanese-script input needs the optional ``ja`` extra (fugashi + unidic-lite).

    A :class:`~cogarch.errors.CogarchError` (the command line reports it in one line with the
    ``pip install`` command) and an ``ImportError`` (what ``except ImportError`` expects).
    """


def _to_katakana(text: str) -> str:
    """Hiragana → katakana (the two blocks are 0x60 apart); other characters are kept."""
    return "".join(chr(ord(c) + 0x60) if "ぁ" <= c <= "ゖ" else c for c in text)


def _stem(mora: str) -> str:
    """A mora's romaji without its final vowel ("shi" → "sh", "ki" → "k")."""
    return mora[:-1] if mora[-1] in "aiueo" and len(mora) > 1 else ""


def romanize(kana: str) -> str:
    """Romanize a kana string into the spelling of the paper's Table 2.

    Hepburn (shi, chi, tsu, ji) except ふ → "hu", を → "wo"; ー is dropped; small ャュョ make
    palatalised morae (kya, sha, ja); small ァィゥェォ combine with the preceding mora (ti, fa);
    small っ doubles the next consonant ("tch" before "ch") and is dropped at the end of a word.
    Characters that are not kana (Latin letters, digits) are kept, lower-cased.
    """
    morae: list[str] = []
    previous_kana = ""
    for char in _to_katakana(unicodedata.normalize("NFKC", kana)):
        combines = bool(morae) and morae[-1] != _SOKUON
        if char == _CHOONPU:
            continue
        if char in _SMALL_Y and combines:
            stem, vowel = _stem(morae[-1]), _SMALL_Y[char]
            morae[-1] = stem + (vowel if stem.endswith(("sh", "ch", "j")) else "y" + vowel)
        elif char in _SMALL_VOWEL and combines:
            stem = _STEM_BEFORE_SMALL_VOWEL.get(previous_kana, _stem(morae[-1]))
            morae[-1] = stem + _SMALL_VOWEL[char]
        elif char == _SOKUON:
            morae.append(_SOKUON)
        else:
            morae.append(_KANA.get(char, char.lower()))
        previous_kana = char
    out: list[str] = []
    for mora, following in zip(morae, [*morae[1:], ""], strict=True):
        if mora != _SOKUON:
            out.append(mora)
        elif following.startswith("ch"):
            out.append("t")
        elif following[:1].isalpha() and following[0] not in "aiueon":
            out.append(following[0])
    return "".join(out)


def _is_japanese(text: str) -> bool:
    return any(lo <= ord(c) <= hi for c in text for lo, hi in _JAPANESE_BLOCKS)


@cache
def _tagger() -> Any:
    """The MeCab tagger (fugashi + unidic-lite), created once; a clear error if not installed."""
    try:
        import fugashi
        import unidic_lite
    except ImportError as exc:
        raise MissingExtraError(
            f"segmenting Japanese script needs the 'ja' extra (fugashi + unidic-lite): "
            f"{_EXTRA_HINT}; or pass romanized text separated by spaces ({exc})"
        ) from exc
    return fugashi.Tagger(f'-d "{unidic_lite.DICDIR}"')


def _clean(word: str) -> str:
    return word.strip(_PUNCTUATION).lower()


def tokenize(text: str) -> list[str]:
    """Split an utterance into romanized words (MeCab segmentation for kana / kanji).

    Romanized text is lower-cased and split on whitespace; punctuation around words is removed.
    Text containing kana or kanji is segmented by MeCab; each word is romanized from its reading
    (:func:`romanize`), and symbols are dropped. ``"ボールを掴め"`` → ``["boru", "wo", "tsukame"]``.
    Raises :class:`MissingExtraError` for Japanese script without the ``ja`` extra, ``TypeError``
    for a non-string.
    """
    if not isinstance(text, str):
        raise TypeError(f"an utterance must be a str, got {type(text).__name__}")
    text = unicodedata.normalize("NFKC", text)
    if not _is_japanese(text):
        return [word for word in map(_clean, text.split()) if word]
    words = []
    for node in _tagger()(text):
        reading = node.feature.kana
        word = _clean(romanize(reading if reading and reading != "*" else node.surface))
        if word:
            words.append(word)
    return words

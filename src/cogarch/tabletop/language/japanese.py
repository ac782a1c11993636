"""The ``"japanese"`` tokenizer: utterances in the romanized spelling of paper Table 2 (§4.1).

Registered with the platform as ``[language] tokenizer = "japanese"`` (the package's
``cogarch.tokenizers`` entry point, :mod:`cogarch.language.tokenize`).

That spelling is the lexicon's: Hepburn, except ふ → "hu", particles as written in kana
(を → "wo", は → "ha", へ → "he"), long vowels written short (ボール → "boru"), small っ doubling
the next consonant. Whatever a person types becomes that spelling:

- **Romanized text** ("Booru o nigitta!") is split on whitespace and punctuation, lower-cased
  (full-width letters too, by NFKC) and each word is read as kana and romanized again
  (:func:`romaji_to_kana`, then :func:`romanize`): Hepburn (fu, shi, chi, tsu, ji), Kunrei
  (hu, si, ti, tu, zi, sya, tya, zya) and wāpuro spellings (jya, nn) all give the same word.
  The particles spelt as pronounced, "o", "wa" and "e", become "wo", "ha" and "he". Macrons
  and circumflexes are dropped (bōru → "boru"). A word that is not romaji ("robot") is
  kept, lower-cased. Kunrei wins where the two systems disagree: "ti" is チ ("chi"), not ティ.
- **Japanese script** ("ぬいぐるみを振るのはいいね") is segmented by MeCab (fugashi + unidic-lite,
  the ``ja`` extra) as in the paper; each word is romanized from its dictionary reading
  (UniDic's ``kana`` field, which spells particles as written). A verb or adjective that MeCab
  splits from its past or te-form ending (振っ|た, 握っ|て, 掴ん|だ) is joined back into one word
  (振った → "hutta"), as the lexicon spells them. Latin words inside Japanese script are read
  as romanized text.
- **Long vowels written double** (booru, bouru, ookii) are ambiguous in romaji (いい is "ii"):
  given the ``known`` words of a vocabulary, a word that is not known but equals a known word
  up to vowel length is that known word. Words that are still unknown are returned as they
  are, for the vocabulary to report (:class:`~cogarch.language.vocabulary.UnknownWordsWarning`).
"""

from __future__ import annotations

import string
import unicodedata
from collections.abc import Collection
from functools import cache
from typing import Any

from cogarch.errors import CogarchError
from cogarch.tabletop.language.spelling import known_spelling

__all__ = ["JapaneseWords", "MissingExtraError", "romaji_to_kana", "romanize", "tokenize"]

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
# Romanized words are split at punctuation (the hyphen of compounds too), but for the
# apostrophe of n'.
_SEPARATORS = str.maketrans({c: " " for c in _PUNCTUATION if c != "'"})

# Romaji → katakana, every spelling of each mora (Hepburn, Kunrei / Nihon-shiki, wāpuro).
_ROMAJI: dict[str, str] = {
    **dict(zip("a i u e o".split(), "アイウエオ", strict=True)),
    **{
        consonant + vowel: kana
        for consonant, row in (
            ("k", "カキクケコ"), ("s", "サシスセソ"), ("t", "タチツテト"), ("n", "ナニヌネノ"),
            ("h", "ハヒフヘホ"), ("m", "マミムメモ"), ("r", "ラリルレロ"), ("g", "ガギグゲゴ"),
            ("z", "ザジズゼゾ"), ("d", "ダヂヅデド"), ("b", "バビブベボ"), ("p", "パピプペポ"),
        )
        for vowel, kana in zip("aiueo", row, strict=True)
    },
    "ya": "ヤ", "yu": "ユ", "yo": "ヨ", "wa": "ワ", "wo": "ヲ", "wi": "ウィ", "we": "ウェ",
    "shi": "シ", "chi": "チ", "tsu": "ツ", "fu": "フ", "ji": "ジ", "vu": "ヴ",
    "fa": "ファ", "fi": "フィ", "fe": "フェ", "fo": "フォ",
    "va": "ヴァ", "vi": "ヴィ", "ve": "ヴェ", "vo": "ヴォ",
    "she": "シェ", "che": "チェ", "je": "ジェ", "tsa": "ツァ",
}  # fmt: skip
_ROMAJI.update(
    {
        f"{stem}y{vowel}": _ROMAJI[f"{stem}i"] + small
        for stem in "kstnhmrgzdbp"
        for vowel, small in zip("auo", "ャュョ", strict=True)
    }
)
_ROMAJI.update(
    {
        f"{stem}{vowel}": kana + small
        for stem, kana in (("sh", "シ"), ("ch", "チ"), ("j", "ジ"), ("cy", "チ"), ("jy", "ジ"))
        for vowel, small in zip("auo", "ャュョ", strict=True)
    }
)
_LONGEST_MORA = max(map(len, _ROMAJI))
_VOWELS = "aiueo"
_NOT_SYLLABIC_N = tuple(_VOWELS + "y")  # n before these starts a mora (na, nya)
#: Particles that Hepburn spells as pronounced, and the lexicon as written in kana.
_PARTICLES = {"o": "wo", "wa": "ha", "e": "he"}
# The mark that makes a vowel long in romaji (macron, circumflex), dropped as ー is.
_LENGTH_MARKS = {"\u0304", "\u0302"}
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


def romaji_to_kana(word: str) -> str | None:
    """A romanized word as katakana, or ``None`` if it is not romaji ("robot", "x1").

    Reads Hepburn, Kunrei / Nihon-shiki and wāpuro spellings, longest mora first: a doubled
    consonant (or "tch") is small ッ; "n" before a consonant or at the end, "n'", "nn" not
    followed by a vowel, and "m" before b / p / m are ン. The word must be lower case, without
    length marks.
    """
    kana, i = [], 0
    while i < len(word):
        rest = word[i:]
        first, second = rest[0], rest[1:2]
        if first == "'":
            i += 1  # a syllable boundary (kin'en); after n it was read with the n
        elif first == "n" and second not in _NOT_SYLLABIC_N:
            kana.append(_N)  # "nn" is one ン, unless its second n starts a mora ("onna")
            i += 2 if second == "n" and rest[2:3] not in _NOT_SYLLABIC_N else 1
        elif first == "m" and second in ("b", "p", "m"):
            kana.append(_N)  # Hepburn's "shimbun"
            i += 1
        elif first not in _VOWELS and (second == first or (first == "t" and second == "c")):
            kana.append(_SOKUON)
            i += 1
        else:
            for size in range(min(_LONGEST_MORA, len(rest)), 0, -1):
                if rest[:size] in _ROMAJI:
                    kana.append(_ROMAJI[rest[:size]])
                    i += size
                    break
            else:
                return None
    return "".join(kana)


def _plain_letters(word: str) -> str:
    """``word`` without the combining marks of vowel length (ō → o, ô → o)."""
    decomposed = unicodedata.normalize("NFD", word)
    return unicodedata.normalize("NFC", "".join(c for c in decomposed if c not in _LENGTH_MARKS))


def _spell(word: str) -> str:
    """A romanized word (lower case) in the lexicon's spelling; non-romaji words as they are."""
    word = _plain_letters(word)
    if word in _PARTICLES:
        return _PARTICLES[word]
    kana = romaji_to_kana(word)
    return word if kana is None else romanize(kana)


def _length_key(word: str) -> str:
    """``word`` with every long vowel written short ("bouru", "booru" → "boru")."""
    out: list[str] = []
    for char in word.replace("ou", "o"):
        if not (out and char in _VOWELS and out[-1] == char):
            out.append(char)
    return "".join(out)


def _romanized_words(text: str, known: Collection[str] | None = None) -> list[str]:
    """Romanized text: split at whitespace and punctuation, each word in the lexicon's spelling
    (a word of ``known`` as it is: the filler "e" stays "e", not the particle "he")."""
    words = (w.strip("'") for w in text.lower().translate(_SEPARATORS).split())
    return [word if known and word in known else _spell(word) for word in words if word]


# MeCab splits a conjugated verb or adjective from its past or te-form ending; the lexicon
# spells the two as one word.
_JOINED_POS = ("動詞", "形容詞")


def _is_ending(feature: Any) -> bool:
    """The past auxiliary た / だ or the te-form particle て / で (UniDic's lemmas た and て)."""
    return (feature.pos1 == "助動詞" and feature.lemma == "た") or (
        feature.pos2 == "接続助詞" and feature.lemma == "て"
    )


def _japanese_words(text: str) -> list[str]:
    """Japanese script through MeCab: each word romanized from its reading (see the module)."""
    readings: list[str] = []
    joins = False  # the previous word is a verb or adjective (or one with its ending joined)
    for node in _tagger()(text):
        feature = node.feature
        if not _is_japanese(node.surface):
            readings.extend(_romanized_words(node.surface))
            joins = False
            continue
        reading = feature.kana if feature.kana and feature.kana != "*" else node.surface
        if joins and _is_ending(feature):
            readings[-1] += reading
        else:
            readings.append(reading)
            joins = feature.pos1 in _JOINED_POS
    return [w for w in (romanize(r).strip(_PUNCTUATION) for r in readings) if w]


def tokenize(text: str, known: Collection[str] | None = None) -> list[str]:
    """Split an utterance into words in the lexicon's romanized spelling (see the module).

    ``known``: the words of a vocabulary; an unknown word that equals one of them up to vowel
    length becomes it ("booru" → "boru"). ``"ボールを振った"`` → ``["boru", "wo", "hutta"]``,
    ``"Bōru o futta!"`` → the same. Raises :class:`MissingExtraError` for Japanese script without
    the ``ja`` extra, ``TypeError`` for a non-string.
    """
    if not isinstance(text, str):
        raise TypeError(f"an utterance must be a str, got {type(text).__name__}")
    text = unicodedata.normalize("NFKC", text)
    words = _japanese_words(text) if _is_japanese(text) else _romanized_words(text, known)
    return known_spelling(words, known, _length_key)


class JapaneseWords:
    """:func:`tokenize` as the platform's tokenizer plug-in (``"japanese"``)."""

    def __call__(self, text: str, known: Collection[str] | None = None) -> list[str]:
        return tokenize(text, known)

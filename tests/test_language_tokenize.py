"""Tokenizer: romanized whitespace path and the kana / kanji path through MeCab (paper §3.1.1)."""

from __future__ import annotations

import importlib
import sys

import pytest

from cogarch.language import UnknownWordsWarning, Vocabulary
from cogarch.tabletop.language.japanese import MissingExtraError, romaji_to_kana, romanize, tokenize
from cogarch.tabletop.world.lexicon import LEXICON

# the module, not the function of the same name that the package exports
tokenize_module = importlib.import_module("cogarch.tabletop.language.japanese")


def test_romanized_text_is_split_on_whitespace() -> None:
    assert tokenize("boru wo nigiru no ha ii ne") == [
        "boru",
        "wo",
        "nigiru",
        "no",
        "ha",
        "ii",
        "ne",
    ]
    assert tokenize("  Supure  kan wo tsukame! ") == ["supure", "kan", "wo", "tsukame"]
    assert tokenize("") == []


@pytest.mark.parametrize(
    ("text", "words"),
    [
        ("ボールを掴め", "boru wo tsukame"),
        ("ぬいぐるみを振るのはいいね", "nuigurumi wo huru no ha ii ne"),
        ("スプレー缶を片付けるのはダメです", "supure kan wo katazukeru no ha dame desu"),
        ("マラカスを握るのはだめだよ。", "marakasu wo nigiru no ha dame da yo"),
        ("それはいいね！", "sore ha ii ne"),
    ],
)
def test_japanese_script_is_segmented_and_romanized(text: str, words: str) -> None:
    assert tokenize(text) == words.split()


@pytest.mark.parametrize(
    ("kana", "romaji"),
    [
        ("ボール", "boru"),  # long vowel dropped
        ("フル", "huru"),  # ふ → hu
        ("ヲ", "wo"),
        ("シャツ", "shatsu"),
        ("ジュース", "jusu"),
        ("きゃっきゃ", "kyakkya"),  # hiragana, small っ doubles the consonant
        ("マッチ", "matchi"),  # っ before ch → tch
        ("ティッシュ", "tisshu"),
        ("ファン", "fan"),
        ("ウィスキー", "wisuki"),
        ("ｶﾀｶﾅ", "katakana"),  # half-width
    ],
)
def test_romanize(kana: str, romaji: str) -> None:
    assert romanize(kana) == romaji


def test_missing_ja_extra_names_the_extra(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "fugashi", None)  # makes `import fugashi` fail
    tokenize_module._tagger.cache_clear()
    try:
        with pytest.raises(MissingExtraError, match=r"pip install 'cogarch\[ja\]'"):
            tokenize("ボールを掴め")
        assert tokenize("boru wo tsukame") == ["boru", "wo", "tsukame"]  # no extra needed
    finally:
        tokenize_module._tagger.cache_clear()


def test_non_string_is_rejected() -> None:
    with pytest.raises(TypeError, match="str"):
        tokenize(["boru"])  # type: ignore[arg-type]


# --- the spellings people use, all mapped to the lexicon's -----------------------------------

LEXICON_WORDS = frozenset(LEXICON.words)


def test_every_lexicon_word_is_its_own_spelling() -> None:
    for word in LEXICON.words:
        assert tokenize(word) == [word]
        assert tokenize(word.upper(), LEXICON_WORDS) == [word]


@pytest.mark.parametrize(
    ("text", "words"),
    [
        # Hepburn particles as pronounced, fu / shi / chi / tsu / ji
        ("boru o futta", "boru wo hutta"),
        ("sore wa ii ne", "sore ha ii ne"),
        ("nuigurumi o fure", "nuigurumi wo hure"),
        ("shi chi tsu ji", "shi chi tsu ji"),
        # Kunrei / Nihon-shiki: hu, si, ti, tu, zi, sya, tya, zya, du
        ("tukame", "tsukame"),
        ("tumetai supure kan", "tsumetai supure kan"),
        ("si ti tu zi hu", "shi chi tsu ji hu"),
        ("sya tya zya jya", "sha cha ja ja"),
        ("katadukeru", "katazukeru"),
        # long vowels: macron, circumflex, doubled, ou
        ("bōru", "boru"),
        ("bôru", "boru"),
        ("booru", "boru"),
        ("bouru", "boru"),
        ("supuree kan", "supure kan"),
        ("kawaī", "kawaii"),
        # capitals, punctuation (also as a separator), full width
        ("BORU WO NIGITTA!", "boru wo nigitta"),
        ("boru,wo,hutta.", "boru wo hutta"),
        ("supure-kan", "supure kan"),
        ("「boru」wo… tsukame？", "boru wo tsukame"),
        ("ｂｏｒｕ　ｗｏ　ｎｉｇｉｔｔａ", "boru wo nigitta"),
        # n, doubled consonants
        ("tsukanda", "tsukanda"),
        ("nn konnichiha kann kin'en shimbun", "n konnichiha kan kinen shinbun"),
        ("matchi", "matchi"),
    ],
)
def test_romanizations_map_to_the_lexicon_spelling(text: str, words: str) -> None:
    assert tokenize(text, LEXICON_WORDS) == words.split()


@pytest.mark.parametrize(
    ("text", "words"),
    [
        ("ボールを振った", "boru wo hutta"),  # 振っ|た joined
        ("マラカスを握ったよ", "marakasu wo nigitta yo"),
        ("ぬいぐるみを掴んだね", "nuigurumi wo tsukanda ne"),  # 掴ん|だ
        ("スプレー缶を片付けた", "supure kan wo katazuketa"),
        ("ボールを握って", "boru wo nigitte"),  # te-form 握っ|て
        ("ボールを振ったのはいいね", "boru wo hutta no ha ii ne"),
        ("ボールだよ", "boru da yo"),  # the copula だ is a word of its own
        ("ボール o nigitta", "boru wo nigitta"),  # romaji inside Japanese script
    ],
)
def test_japanese_past_and_te_forms_are_one_word(text: str, words: str) -> None:
    assert tokenize(text) == words.split()


def test_doubled_vowels_find_a_known_word_only() -> None:
    assert tokenize("booru") == ["booru"]  # no vocabulary: nothing to find
    assert tokenize("booru", LEXICON_WORDS) == ["boru"]
    assert tokenize("ii", LEXICON_WORDS) == ["ii"]  # a known word is never shortened
    assert tokenize("bouru", {"boru", "booru"}) == ["bouru"]  # two candidates: left unknown


def test_unknown_words_are_kept_for_the_vocabulary_to_report() -> None:
    assert tokenize("robot wo nigitta x1", LEXICON_WORDS) == ["robot", "wo", "nigitta", "x1"]
    vocabulary = Vocabulary(LEXICON.words, tokenizer="japanese")
    with pytest.warns(UnknownWordsWarning, match="robot"):
        encoded = vocabulary.encode("Robot o nigitta")
    assert encoded.unknown == ("robot",)
    assert vocabulary.decode(encoded.ids) == ["wo", "nigitta"]
    assert vocabulary.decode(vocabulary.encode("Bōru o futta!").ids) == ["boru", "wo", "hutta"]


@pytest.mark.parametrize("word", ["kya", "shu", "tsu", "hu", "n", "ja", "matchi", "ryokan"])
def test_romaji_reads_back_to_the_same_word(word: str) -> None:
    kana = romaji_to_kana(word)
    assert kana is not None
    assert romanize(kana) == word


def test_non_romaji_is_not_read() -> None:
    assert romaji_to_kana("robot") is None
    assert romaji_to_kana("x") is None


def test_a_known_word_is_kept_as_typed():
    """The recogniser's filler "e" is a word of the robot's vocabulary: kept, not read as the
    particle "he" spelt as pronounced (which it still is for a vocabulary without it)."""
    assert tokenize("boru wo tsukanda yo e", known={"boru", "wo", "tsukanda", "yo", "e"})[-1] == "e"
    assert tokenize("boru e", known={"boru", "he"}) == ["boru", "he"]

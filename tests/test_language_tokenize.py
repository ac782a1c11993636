"""Tokenizer: romanized whitespace path and the kana / kanji path through MeCab (paper §3.1.1)."""

from __future__ import annotations

import importlib
import sys

import pytest

from cogarch.language import MissingExtraError, romanize, tokenize

# the module, not the function of the same name that the package exports
tokenize_module = importlib.import_module("cogarch.language.tokenize")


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

"""Tokenizers as plug-ins (cogarch.language.tokenize): the platform's Unicode words, the
registry, the entry point that finds the tabletop's Japanese one, and the vocabulary that keeps
its tokenizer's name."""

from __future__ import annotations

import subprocess
import sys

import pytest

from cogarch.errors import ConfigError
from cogarch.language import Vocabulary, get_tokenizer, register_tokenizer, tokenize
from cogarch.language.tokenize import registered_tokenizers


@pytest.mark.parametrize(
    ("text", "words"),
    [
        ("No, that's BAD!", ["no", "that's", "bad"]),
        ("tea time", ["tea", "time"]),  # not romanised: "time" stays "time"
        ("fun with the tuna", ["fun", "with", "the", "tuna"]),
        ("Ｆｕｌｌ-width  ｌｅｔｔｅｒｓ", ["full-width", "letters"]),
        ("Grüße, Straße – café…", ["grüsse", "strasse", "café"]),
        ("it’s a x-ray (again)", ["it's", "a", "x-ray", "again"]),
        ("  ...  ", []),
    ],
)
def test_unicode_words(text: str, words: list[str]) -> None:
    assert tokenize(text) == words


def test_an_unknown_tokenizer_is_a_config_error_naming_the_known_ones() -> None:
    with pytest.raises(ConfigError, match=r"unknown tokenizer 'klingon' \(known: .*unicode"):
        get_tokenizer("klingon")


def test_a_registered_tokenizer_reads_a_vocabulary(tmp_path) -> None:
    @register_tokenizer("reversed-test")
    class Reversed:
        def __call__(self, text: str, known=None) -> list[str]:
            return [w[::-1] for w in text.split()]

    assert "reversed-test" in registered_tokenizers()
    vocabulary = Vocabulary.from_sentences(["abc de"], tokenizer="reversed-test")
    assert vocabulary.words == ("cba", "ed")
    assert vocabulary.encode("de abc").ids.tolist() == [1, 0]
    again = Vocabulary.from_dict(vocabulary.to_dict())
    assert again == vocabulary and again.tokenizer == "reversed-test"
    assert again != Vocabulary(vocabulary.words)  # same words, another tokenizer


def test_the_japanese_tokenizer_is_found_by_its_entry_point_alone() -> None:
    """A saved model naming "japanese" is read without anyone importing the tabletop first."""
    code = (
        "import sys\n"
        "from cogarch.language import tokenize\n"
        "assert 'cogarch.tabletop' not in sys.modules\n"
        "print(' '.join(tokenize('Booru o futta!', {'boru'}, 'japanese')))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["boru", "wo", "hutta"]

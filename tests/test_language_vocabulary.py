"""Vocabulary: ids, bags of words, id sequences, unknown words, JSON round trip."""

from __future__ import annotations

import json

import numpy as np
import pytest

from cogarch.language import UnknownWordsWarning, Vocabulary


@pytest.fixture
def vocabulary() -> Vocabulary:
    sentences = ["boru wo tsukame", "boru wo huru no ha ii ne"]
    return Vocabulary.from_sentences(sentences, tokenizer="japanese")


def test_ids_in_first_seen_order(vocabulary: Vocabulary) -> None:
    assert vocabulary.words == ("boru", "wo", "tsukame", "huru", "no", "ha", "ii", "ne")
    assert vocabulary.word_id("huru") == 3 and vocabulary.word(3) == "huru"
    assert len(vocabulary) == 8 and "ii" in vocabulary and "dame" not in vocabulary
    assert vocabulary.add("dame") == 8 and vocabulary.add("boru") == 0


def test_sequence_and_bag_of_words_agree(vocabulary: Vocabulary) -> None:
    encoded = vocabulary.encode("boru wo huru no ha boru")
    assert encoded.ids.tolist() == [0, 1, 3, 4, 5, 0] and encoded.unknown == ()
    assert vocabulary.decode(encoded.ids) == "boru wo huru no ha boru".split()
    bags = vocabulary.bag_of_words(["boru wo huru no ha boru", ["ii", "ne"]])
    np.testing.assert_array_equal(bags, [[2, 1, 0, 1, 1, 1, 0, 0], [0, 0, 0, 0, 0, 0, 1, 1]])


def test_japanese_script_goes_through_the_tokenizer(vocabulary: Vocabulary) -> None:
    assert vocabulary.encode("ボールを振るのはいいね").ids.tolist() == [0, 1, 3, 4, 5, 6, 7]


def test_unknown_words_are_reported_not_fatal(vocabulary: Vocabulary) -> None:
    with pytest.warns(UnknownWordsWarning, match="marakasu"):
        encoded = vocabulary.encode("marakasu wo huru")
    assert encoded.ids.tolist() == [1, 3] and encoded.unknown == ("marakasu",)
    with pytest.warns(UnknownWordsWarning):
        assert vocabulary.bag_of_words(["marakasu wo"]).sum() == 1


@pytest.mark.parametrize("sentence", ["", "   ", [], "marakasu dame"])
def test_empty_or_all_unknown_sentence_is_an_error(vocabulary: Vocabulary, sentence) -> None:
    with pytest.raises(ValueError, match="empty utterance|no known word"):
        vocabulary.encode(sentence)


@pytest.mark.parametrize("word", ["", "two words", 3])
def test_bad_words_are_rejected(word) -> None:
    with pytest.raises(ValueError, match="non-empty string"):
        Vocabulary([word])


def test_json_round_trip(vocabulary: Vocabulary) -> None:
    assert Vocabulary.from_dict(json.loads(json.dumps(vocabulary.to_dict()))) == vocabulary
    for bad in ({}, {"words": "boru"}, {"words": ["boru", "boru"]}, {"words": [""]}, []):
        with pytest.raises(ValueError):
            Vocabulary.from_dict(bad)

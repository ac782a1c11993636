"""The checks of a person's answer (cogarch.tabletop.teach.feedback): what is taken, what is
refused."""

from __future__ import annotations

import pytest

from cogarch.errors import InputError
from cogarch.language import Vocabulary
from cogarch.tabletop.agent import AGENT
from cogarch.tabletop.teach.feedback import (
    MAX_CHARACTERS,
    MAX_UTTERANCES,
    FeedbackError,
    parse_feedback,
)
from cogarch.tabletop.world.lexicon import LEXICON

VOCABULARY = Vocabulary(LEXICON.words, AGENT.language.tokenizer)


def test_an_answer_is_taken_in_the_lexicon_spelling() -> None:
    feedback = parse_feedback(1, ["  Booru o futta!  ", "ii ne robot"], VOCABULARY)
    assert feedback.reward == 1
    first, second = feedback.utterances
    assert (first.text, first.words) == ("Booru o futta!", ("boru", "wo", "hutta"))
    assert first.unknown == ()
    assert second.words == ("ii", "ne", "robot") and second.unknown == ("robot",)
    assert feedback.heard == ("boru wo hutta", "ii ne")  # what the robot hears: known words
    assert feedback.unknown == ("robot",)
    assert parse_feedback(-1, [], VOCABULARY).utterances == ()


@pytest.mark.parametrize(
    ("reward", "utterances", "message"),
    [
        (2, [], "the reward must be one of -1, 0, 1, got 2"),
        (True, [], "the reward must be one of -1, 0, 1, got True"),
        (0.5, [], "the reward must be one of -1, 0, 1, got 0.5"),
        ("1", [], "the reward must be one of -1, 0, 1, got '1'"),
        (None, [], "the reward must be one of -1, 0, 1, got None"),
        (0, "boru", "utterances must be a list of texts"),
        (0, ["   "], "an utterance is empty; say something or send none"),
        (0, [""], "an utterance is empty"),
        (0, [3], "an utterance must be text, got int"),
        (0, ["a" * (MAX_CHARACTERS + 1)], f"at most {MAX_CHARACTERS} characters, this one has"),
        (0, ["ii"] * (MAX_UTTERANCES + 1), f"at most {MAX_UTTERANCES} utterances per step"),
        (0, ["<script>alert(1)</script> boru"], "plain words: '<' and '>' are not allowed"),
        (0, ["boru\x00wo"], "control characters"),
        (0, ["xyz qqq"], "the robot knows none of the words of 'xyz qqq' (xyz, qqq)"),
        (0, ["!!!"], "the robot knows none of the words of '!!!'"),
    ],
)
def test_a_bad_answer_says_what_to_change(reward: object, utterances: object, message: str):
    with pytest.raises(FeedbackError, match=message.replace("(", r"\(").replace(")", r"\)")):
        parse_feedback(reward, utterances, VOCABULARY)


def test_an_utterance_of_the_longest_length_is_taken() -> None:
    text = ("boru " * 40)[:MAX_CHARACTERS]
    assert len(parse_feedback(0, [text], VOCABULARY).utterances[0].words) == 40
    assert issubclass(FeedbackError, InputError)  # the CLI's one-line errors

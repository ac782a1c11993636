"""Tests of the simulated speech recogniser (paper §3.1.1: speech → words w^w).

The realised word error rate is measured as a speech recogniser's is: the recognised word
sequence is aligned with the spoken one by edit distance, and the substitutions, deletions and
insertions of the alignment are counted per spoken word.
"""

from __future__ import annotations

import numpy as np
import pytest

from cogarch.tabletop.world.lexicon import LEXICON
from cogarch.tabletop.world.partner import Partner
from cogarch.tabletop.world.partner_config import PartnerConfig
from cogarch.tabletop.world.recognizer import (
    INSERTIONS,
    VOCABULARY,
    SpeechRecognizer,
    confusions,
    edit_distance,
    word_error_rate,
)
from test_partner import random_robot


def utterance_pairs(n: int, config: PartnerConfig, seed: int = 0) -> list[tuple[str, str]]:
    """(spoken, recognised) for the partner's first ``n`` utterances to a random robot."""
    partner = Partner(random_state=seed, config=config)
    pairs: list[tuple[str, str]] = []
    for step in random_robot(seed, 10 * n):
        feedback = partner.react(*step)
        pairs += zip(feedback.spoken, feedback.heard, strict=True)
        if len(pairs) >= n:
            return pairs[:n]
    raise AssertionError("the partner spoke too little")


def test_edit_distance() -> None:
    assert edit_distance("kitten", "sitting") == 3
    assert edit_distance("huru", "kuru") == 1
    assert edit_distance("", "abc") == edit_distance("abc", "") == 3
    assert edit_distance("boru wo nigiru".split(), "boru nigiru ne".split()) == 2
    assert word_error_rate([("boru wo nigiru", "boru nigiru ne"), ("ii ne", "ii ne")]) == 0.4


@pytest.mark.parametrize(("seed", "rate"), [(0, 0.15), (1, 0.15), (2, 0.3)])
def test_realised_word_error_rate_is_the_setting(seed: int, rate: float) -> None:
    config = PartnerConfig() if rate == 0.15 else PartnerConfig(word_error_rate=rate)
    assert config.word_error_rate == rate
    pairs = utterance_pairs(2000, config, seed)
    assert word_error_rate(pairs) == pytest.approx(rate, abs=0.02)


def _subsequence(short: list[str], long: list[str]) -> bool:
    words = iter(long)
    return all(w in words for w in short)


def test_each_kind_of_error_does_what_its_name_says() -> None:
    only = {"substitution_share": 0.0, "deletion_share": 0.0, "insertion_share": 0.0}
    for kind in only:
        config = PartnerConfig(**{**only, kind: 1.0}, word_error_rate=0.3)
        pairs = [(s.split(), h.split()) for s, h in utterance_pairs(300, config)]
        assert any(s != h for s, h in pairs), kind
        for spoken, heard in pairs:
            if kind == "substitution_share":
                assert len(heard) == len(spoken)
            elif kind == "deletion_share":
                assert _subsequence(heard, spoken)
            else:
                assert _subsequence(spoken, heard)
                extra = list(heard)
                for word in spoken:
                    extra.remove(word)
                assert set(extra) <= set(INSERTIONS)
    s, d, i = PartnerConfig().error_rates
    assert (s + d + i) == pytest.approx(0.15) and s > d > i > 0


def test_zero_word_error_rate_hears_what_was_said() -> None:
    pairs = utterance_pairs(500, PartnerConfig(word_error_rate=0.0))
    assert all(spoken == heard for spoken, heard in pairs)


def test_substitutions_come_from_the_confusion_set() -> None:
    """A substituted word is one of the ``confusion_size`` nearest words, never itself."""
    config = PartnerConfig(word_error_rate=1.0, deletion_share=0, insertion_share=0)
    recognizer = SpeechRecognizer(config, random_state=0)
    for word in LEXICON.words:
        near, p = confusions(word, config.confusion_size)
        assert len(near) == config.confusion_size and word not in near
        assert p.sum() == pytest.approx(1.0) and np.all(p > 0)
        heard = {recognizer.recognize(word) for _ in range(30)}
        assert heard <= set(near), word
    near, _ = confusions("huru", 3)
    assert set(near) == {"kuru", "haru", "horu"}  # the words one letter away
    assert confusions("nigiru", 1)[0] == ("nigeru",)


def test_confusion_sets_are_the_nearest_words() -> None:
    def relative(a: str, b: str) -> float:
        return edit_distance(a, b) / max(len(a), len(b))

    for word in LEXICON.words:
        near, _ = confusions(word, 3)
        farthest = max(relative(word, w) for w in near)
        assert all(relative(word, w) >= farthest for w in VOCABULARY if w not in {*near, word})


def test_everything_heard_is_in_the_vocabulary() -> None:
    pairs = utterance_pairs(2000, PartnerConfig(word_error_rate=0.5))
    heard = {w for _, h in pairs for w in h.split()}
    assert heard <= set(VOCABULARY)
    assert heard - set(LEXICON.words)  # misheard words the partner never says
    assert set(INSERTIONS) <= set(VOCABULARY)
    assert len(set(VOCABULARY)) == len(VOCABULARY)

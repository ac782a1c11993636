"""Understanding (Fig. 5C): sentence → Eq. 11 → mMLDA from words → object, motion, reward."""

from __future__ import annotations

import numpy as np
import pytest

from cogarch.inference import category_names, understand
from cogarch.language import UnknownWordsWarning
from language_grammar import LABELS, table2, trained


def accuracy(use_bhmm: bool) -> dict[str, float]:
    steps, language, model, names = trained(use_bhmm)
    sentences = table2()
    results = understand(model, language, [s for s, *_ in sentences], names, LABELS)
    return {
        concept: float(
            np.mean(
                [r[concept].label == truth[i] for r, truth in zip(results, sentences, strict=True)]
            )
        )  # fmt: skip
        for i, concept in enumerate(("object", "motion", "reward"), start=1)
    }


def test_model1_understands_every_table2_sentence_even_never_seen_ones() -> None:
    steps, language, model, names = trained(True)
    seen = {(s.category, s.motion, s.sign) for s in steps}
    sentences = table2()
    never_seen = [t for t in sentences if tuple(t[1:]) not in seen]
    assert ("nuigurumi wo huru no ha ii ne", "stuffed_toy", "shake", "positive") in never_seen
    results = understand(model, language, [s for s, *_ in never_seen], names, LABELS)
    for result, (_, category, motion, sign) in zip(results, never_seen, strict=True):
        assert (result["object"].label, result["motion"].label, result["reward"].label) == (
            category, motion, sign)  # fmt: skip
        assert min(result["object"].probability, result["motion"].probability) > 0.5
    assert accuracy(True) == {"object": 1.0, "motion": 1.0, "reward": 1.0}


def test_model1_beats_model2() -> None:
    """The paper: without the BHMM, object and motion accuracy drop (Fig. 12)."""
    model1, model2 = accuracy(True), accuracy(False)
    assert model1["object"] + model1["motion"] > model2["object"] + model2["motion"]
    assert all(model1[c] >= model2[c] for c in model1)


def test_predictions_are_distributions_over_the_canonical_names() -> None:
    _, language, model, names = trained(True)
    (result,) = understand(model, language, ["boru wo nigiru no ha dame desu"], names, LABELS)
    assert set(result.concepts) == {"object", "motion", "reward"}
    assert result["object"].labels == names["object"]
    assert result["motion"].labels == ("pick_up", "grasp", "shake", "clean_up")
    assert result["reward"].labels == ("negative", "zero", "positive")
    for prediction in result.concepts.values():
        assert prediction.distribution.sum() == pytest.approx(1.0)
        assert prediction.probability == prediction.distribution.max()


def test_japanese_script_sentence() -> None:
    _, language, model, names = trained(True)
    (result,) = understand(model, language, ["ぬいぐるみを振るのはいいね"], names, LABELS)
    assert (result["object"].label, result["motion"].label, result["reward"].label) == (
        "stuffed_toy", "shake", "positive")  # fmt: skip


def test_unknown_words_are_reported_and_ignored() -> None:
    _, language, model, names = trained(True)
    with pytest.warns(UnknownWordsWarning, match="akai"):
        (result,) = understand(
            model, language, ["akai boru wo huru no ha dame desu"], names, LABELS
        )
    assert result.unknown_words == ("akai",)
    assert (result["object"].label, result["motion"].label) == ("ball", "shake")


@pytest.mark.parametrize("sentences", [[], "boru wo tsukame", ["akai kuruma"], [""]])
def test_bad_sentences_are_clear_errors(sentences) -> None:
    _, language, model, names = trained(True)
    with pytest.raises(ValueError, match="non-empty list|no known word|empty utterance"):
        understand(model, language, sentences, names, LABELS)


def test_object_names_must_match_the_categories() -> None:
    _, language, model, _ = trained(True)
    (result,) = understand(model, language, ["boru wo tsukame"])
    assert result["object"].label.startswith("category ")
    # without labels, the motion and reward are read by their categories too
    assert result["motion"].label.startswith("category ")
    with pytest.raises(ValueError, match="1 names for the 4 categories of 'object'"):
        understand(model, language, ["boru wo tsukame"], {"object": ["ball"]})
    with pytest.raises(ValueError, match="one label per"):
        category_names(np.ones((2, 4)), ["ball"])


def test_labels_must_match_the_labelled_modality() -> None:
    _, language, model, names = trained(True)
    with pytest.raises(ValueError, match="motion modality has 4 values, not the 3 labels"):
        understand(model, language, ["boru wo tsukame"], names, {"motion": ("a", "b", "c")})

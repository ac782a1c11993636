"""Words on small data (benchmarks/small_data.py, docs/small_data.md): 30 planted scenes whose
place only the words reveal, learnt by the default agent at the documented ω.

Learning from scratch, the concepts wait for the words the BHMM links to them and learn again
when those change (``language.restart_on_links``): the held-out paraphrases are then
understood and the place concept is learnt; Algorithm 1's start from every word (``false``)
leaves the place concept on another concept's words or on the noise of its sensor.
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path
from types import ModuleType

import numpy as np
import pytest

from cogarch.language.coupling import linked_words


def _benchmark() -> ModuleType:
    path = Path(__file__).resolve().parent.parent / "benchmarks" / "small_data.py"
    spec = importlib.util.spec_from_file_location("small_data", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules["small_data"] = module  # dataclasses resolve their module by name
    spec.loader.exec_module(module)
    return module


small = _benchmark()


def test_the_planted_scenes_are_what_the_benchmark_says() -> None:
    data = small.scenes(0)
    assert len(data.paraphrases) == len(data.held_out) == 30
    assert all(len(learnt) == 3 for learnt in data.learnt)
    floor = data.observations["floor"]
    vision = data.observations["vision"]
    # the place's sensor: the mean row of each place is the same distribution (up to noise),
    # where the objects' visions differ by far more
    spread = {
        name: max(
            np.abs(rows[np.asarray(data.labels[c]) == a].mean(0) - rows.mean(0)).max()
            for a in set(data.labels[c])
        )
        for name, rows, c in (("floor", floor, "place"), ("vision", vision, "object"))
    }
    assert spread["vision"] > 3 * spread["floor"]
    # every held-out paraphrase is the template missing from its scene's learnt ones
    for ps, out, learnt in zip(data.paraphrases, data.held_out, data.learnt, strict=True):
        assert ps[out] not in learnt


@pytest.mark.parametrize("seed", [0, 2])
def test_the_default_agent_understands_held_out_paraphrases(seed: int) -> None:
    data = small.scenes(seed)
    model = small.learn(data, small.agent(), seed)
    figures = small.evaluate(data, model)
    for concept in small.WORDS:
        assert figures["held_out"][concept] >= 0.9, figures
        assert figures["accuracy"][concept] >= 0.9, figures
    # each concept is linked to exactly its own words (P4C, Eq. 11)
    words = model.vocabulary.words
    bhmm = model.language_.bhmm
    for concept, synonyms in small.WORDS.items():
        linked = {words[v] for v in np.flatnonzero(linked_words(bhmm, concept))}
        assert linked == {w for pair in synonyms for w in pair} & set(words)


def test_algorithm_1s_start_from_every_word_misses_the_place() -> None:
    data = small.scenes(2)
    model = small.learn(data, small.agent(changes={"language": {"restart_on_links": False}}), 2)
    figures = small.evaluate(data, model)
    assert figures["accuracy"]["object"] == figures["accuracy"]["motion"] == 1.0
    assert figures["held_out"]["place"] < 0.8 and figures["accuracy"]["place"] < 0.8


def test_learning_again_from_scratch_keeps_the_same_seed_the_same_results() -> None:
    data = small.scenes(1)
    first, second = (small.learn(data, small.agent(), 1) for _ in range(2))
    for concept, posterior in first.learnt_posteriors().items():
        np.testing.assert_array_equal(posterior, second.learnt_posteriors()[concept])

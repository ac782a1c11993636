"""The planted-dataset generator (:mod:`cogarch.data.planted`): seeded, in the documented format,
with the structure it claims (category profiles, sensor kinds and scales, words, noise)."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from cogarch.agent_config import AgentConfig
from cogarch.data import read_dataset
from cogarch.data.planted import (
    AGENT_FILE,
    PlantedConcept,
    PlantedSensor,
    PlantedSentence,
    PlantedSpec,
    PlantedSpeech,
    plant,
    toml_text,
    understood,
)
from cogarch.errors import InputError
from cogarch.language import tokenize

WORDS = [["red", "crimson"], ["green"], ["blue"]]


def spec(**changes: object) -> PlantedSpec:
    base = PlantedSpec(
        {
            "colour": PlantedConcept(
                3, {"hue": PlantedSensor(dim=30, noise=0.2)}, words=WORDS, before=("the",)
            ),
            "size": PlantedConcept(
                2,
                {
                    "width": PlantedSensor(dim=10, kind="dense", scale=1e-3, spread=1.0),
                    "click": PlantedSensor(dim=2, kind="onehot", noise=0.0, labelled=True),
                },
                words=[["small"], ["big"]],
                names=("small", "big"),
            ),
            "sound": PlantedConcept(2, {"mic": PlantedSensor(dim=8, kind="dense", scale=1e4)}),
        },
        n_rows=400,
        n_episodes=3,
        speech=PlantedSpeech(noise_words=("um",), noise_probability=0.5),
    )
    return replace(base, **changes)


def test_the_same_seed_gives_the_same_data_and_another_seed_other_data() -> None:
    a, b, c = plant(spec(), 3), plant(spec(), 3), plant(spec(), 4)
    for name, values in a.dataset.observations.items():
        assert np.array_equal(values, b.dataset.observations[name])
        assert not np.array_equal(values, c.dataset.observations[name])
    assert a.dataset.utterances == b.dataset.utterances != c.dataset.utterances
    assert a.sentences(20, 1) == b.sentences(20, 1) != a.sentences(20, 2)


def test_the_directory_reads_back_with_its_agent(tmp_path: Path) -> None:
    planted = plant(spec(), 0)
    root = planted.write(tmp_path / "data", fmt="csv")
    names = sorted(p.name for p in root.iterdir())
    assert names == sorted(
        [AGENT_FILE, "click.csv", "episodes.txt", "hue.csv", "labels.csv", "mic.csv",
         "utterances.txt", "width.csv"]
    )  # fmt: skip
    agent = AgentConfig.load(root / AGENT_FILE)
    assert agent == planted.agent
    assert agent.concepts["colour"].modalities == {"hue": 100.0, "words": 50.0}
    assert agent.concepts["sound"].word_modality is None  # no words listed: none read
    assert agent.labels == {"click": ("small", "big")} and agent.language.enabled
    data = read_dataset(root, agent.sensor_modalities(), list(agent.concepts))
    for name, values in planted.dataset.observations.items():
        assert np.array_equal(data.observations[name], values)  # dense values exactly
    assert data.utterances == planted.dataset.utterances
    assert data.episodes.tolist() == [1] * 134 + [2] * 133 + [3] * 133
    for concept, truth in planted.categories.items():
        assert data.labels[concept] == [planted.names[concept][k] for k in truth]


def test_a_written_directory_is_refused_again(tmp_path: Path) -> None:
    plant(spec(), 0).write(tmp_path / "data")
    with pytest.raises(InputError, match="already exists"):
        plant(spec(), 1).write(tmp_path / "data")


def _own_share(values: np.ndarray, truth: np.ndarray, k: int) -> float:
    """The mean share of a row's mass on the columns its category owns most (by the data)."""
    shares = values / values.sum(axis=1, keepdims=True)
    means = np.stack([shares[truth == c].mean(axis=0) for c in range(k)])
    owner = means.argmax(axis=0)
    return float(np.mean([shares[j, owner == truth[j]].sum() for j in range(len(truth))]))


def test_sensors_have_their_kind_scale_and_planted_profiles() -> None:
    planted = plant(spec(), 0)
    obs, truth = planted.dataset.observations, planted.categories
    hue = obs["hue"]
    assert np.array_equal(hue, np.round(hue)) and 25 <= hue.sum(axis=1).min()
    assert hue.sum(axis=1).max() <= 75
    # noise 0.2 spread over 30 columns: a row's own columns hold 0.8 + 0.2 / 3 of it
    assert _own_share(hue, truth["colour"], 3) == pytest.approx(0.8 + 0.2 / 3, abs=0.03)
    width = obs["width"].max(axis=1)  # scale 1e-3, spread one order either way
    assert 1e-4 <= width.min() < 2e-4 and 5e-3 < width.max() <= 1e-2
    assert np.allclose(obs["mic"].max(axis=1), 1e4)
    assert _own_share(obs["mic"], truth["sound"], 2) > 0.85
    assert np.array_equal(obs["click"], np.eye(2)[truth["size"]])  # onehot without noise


def test_a_noisy_onehot_sensor_lies_at_its_noise_rate() -> None:
    click = PlantedSensor(dim=2, kind="onehot", noise=0.4)
    planted = plant(PlantedSpec({"a": PlantedConcept(2, {"click": click})}, 2000), 0)
    wrong = planted.dataset.observations["click"].argmax(axis=1) != planted.categories["a"]
    assert wrong.mean() == pytest.approx(0.4 / 2, abs=0.03)  # a random value is right half


def test_utterances_name_the_planted_categories() -> None:
    planted = plant(spec(), 0)
    colour = planted.categories["colour"]
    size = planted.categories["size"]
    noise, spoken = 0, 0
    for j, row in enumerate(planted.dataset.utterances):
        if not row:
            continue  # no concept named (each is, 9 times in 10)
        (text,) = row
        spoken += 1
        words = text.split()
        noise += "um" in words
        words = [w for w in words if w not in ("um", "the")]
        colours = [w for w in words if w in sum(WORDS, [])]
        sizes = [w for w in words if w in ("small", "big")]
        assert len(colours) <= 1 and len(sizes) <= 1 and len(words) == len(colours) + len(sizes)
        if colours:
            assert colours[0] in WORDS[colour[j]]
        if sizes:
            assert sizes[0] == ("small", "big")[size[j]]
    assert spoken / len(colour) == pytest.approx(1 - 0.1**2, abs=0.02)
    assert noise / spoken == pytest.approx(0.5, abs=0.07)


def test_word_errors_silence_and_the_clean_sentences() -> None:
    speech = PlantedSpeech(word_error_rate=0.5, silence_probability=0.3, mention_probability=1)
    planted = plant(spec(speech=speech), 0)
    rows = planted.dataset.utterances
    assert np.mean([row == () for row in rows]) == pytest.approx(0.3, abs=0.06)
    right = [
        row[0].split()[-2] in WORDS[k]
        for row, k in zip(rows, planted.categories["colour"], strict=True)
        if row and row[0].split()[-2] != "the"
    ]
    # half the words misheard as one of the 8 words, which is right 1 time in 8
    assert np.mean(right) == pytest.approx(0.5 + 0.5 / 8, abs=0.08)
    for sentence in planted.sentences(50, 0):
        words = [w for w in sentence.text.split() if w != "the"]
        assert sentence.meaning and len(words) == len(sentence.meaning)
        if "colour" in sentence.meaning:
            k = planted.names["colour"].index(sentence.meaning["colour"])
            assert words[0] in WORDS[k]


def test_without_speech_or_words_there_is_no_language() -> None:
    wordless = {"sound": PlantedConcept(2, {"mic": PlantedSensor(dim=8)})}
    for planted in (plant(spec(speech=None), 0), plant(spec(concepts=wordless), 0)):
        assert planted.dataset.utterances is None
        assert not planted.agent.language.enabled and planted.agent.word_modality is None
        with pytest.raises(InputError, match="no words"):
            planted.sentences(3)


def test_kana_sentences_join_without_spaces_and_segment_back() -> None:
    pytest.importorskip("fugashi")
    concept = PlantedConcept(
        2, {"v": PlantedSensor(dim=4)}, words=[["ボール"], ["マラカス"]], after=("を",)
    )
    speech = PlantedSpeech("japanese", joiner="", function_probability=1.0)
    act = PlantedConcept(2, {"m": PlantedSensor(dim=4)}, words=[["振る"], ["握る"]])
    planted = plant(PlantedSpec({"toy": concept, "act": act}, 20, speech=speech), 0)
    assert planted.agent.language.tokenizer == "japanese"
    for sentence in planted.sentences(10, 0):
        assert " " not in sentence.text
        words = tokenize(sentence.text, None, "japanese")
        if set(sentence.meaning) == {"toy", "act"}:
            assert len(words) == 3 and words[1] == "wo"


@pytest.mark.parametrize(
    ("changes", "match"),
    [
        ({"concepts": {}}, "at least one concept"),
        ({"n_episodes": 500}, "at least one row per episode"),
        ({"concepts": {"top": PlantedConcept()}}, "the top concept's"),
        ({"concepts": {"a": PlantedConcept(), "b": PlantedConcept()}}, "used once"),
        ({"concepts": {"a": PlantedConcept(2, words=[["x"]])}}, "word list per category"),
        ({"concepts": {"a": PlantedConcept(2, names=("x", "x"))}}, "2 distinct names"),
        ({"concepts": {"a": PlantedConcept(3, {"s": PlantedSensor(dim=2)})}}, "dim >= 3"),
        ({"concepts": {"a": PlantedConcept(2, {"s": PlantedSensor(kind="onehot")})}}, "one column"),
        ({"concepts": {"a": PlantedConcept(2, {"s": PlantedSensor(labelled=True)})}}, "onehot"),
        ({"concepts": {"a": PlantedConcept(2, {"s": PlantedSensor(kind="wave")})}}, "kind must"),
        ({"concepts": {"a": PlantedConcept(2, {"words": PlantedSensor()})}}, "used once"),
    ],
)
def test_a_bad_spec_is_one_error_naming_it(changes: dict, match: str) -> None:
    with pytest.raises(InputError, match=match):
        plant(spec(**changes), 0)


def test_toml_text_reads_back() -> None:
    mapping = {
        "concepts": {"色": {"n_categories": 2, "modalities": {"a b": 1e-05, "words": 50.0}}},
        "top": {"n_categories": 3},
        "language": {"enabled": True, "tokenizer": 'quo"te'},
        "labels": {"a b": ["x", "ü"]},
    }
    path_text = toml_text(mapping)
    import tomllib

    assert tomllib.loads(path_text) == mapping
    assert '[concepts."色"]' in path_text and "[top]\nn_categories = 3" in path_text


def test_understood_scores_each_named_concept_and_whole_sentences() -> None:
    said = {"red big": {"colour": "red", "size": "big"}, "blue": {"colour": "blue"}}
    heard = {"red big": {"colour": "red", "size": "small"}, "blue": {"colour": "blue"}}

    class Model:
        def understand(self, texts: list[str]) -> list[dict]:
            return [{c: SimpleNamespace(label=v) for c, v in heard[text].items()} for text in texts]

    sentences = [PlantedSentence(text, meaning) for text, meaning in said.items()]
    assert understood(Model(), sentences) == {"colour": 1.0, "size": 0.0, "all": 0.5}  # type: ignore[arg-type]
    with pytest.raises(InputError, match="no sentence"):
        understood(Model(), [])  # type: ignore[arg-type]


def test_more_rows_come_from_the_same_profiles() -> None:
    planted = plant(spec(), 0)
    fresh = planted.more(300, 9)
    assert fresh.spec.n_rows == 300 and fresh.dataset.episodes.tolist() == [1] * 300
    for modality, profile in planted.profiles.items():
        assert np.array_equal(fresh.profiles[modality], profile)
    # the same columns carry each category in the old rows and the new
    for rows in (planted, fresh):
        hue, truth = rows.dataset.observations["hue"], rows.categories["colour"]
        shares = hue / hue.sum(axis=1, keepdims=True)
        means = np.stack([shares[truth == k].mean(axis=0) for k in range(3)])
        assert np.abs(means - planted.profiles["hue"]).max() < 0.03
    other = plant(spec(), 1).profiles["hue"]
    assert np.abs(other - planted.profiles["hue"]).max() > 0.1

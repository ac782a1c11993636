"""The dataset shapes a lab has, as planted datasets (:mod:`cogarch.data.planted`): one table
that the shape tests (tests/test_data_shapes.py) and the benchmark (benchmarks/datasets.py)
share. Each shape builds its :class:`~cogarch.data.planted.PlantedSpec` for a number of rows.

- ``no_language``: three sensor-only concepts, no utterances, no language module;
- ``some_words``: words for two of three concepts (the third lists none);
- ``task_names``: concepts and sensors named ``object``, ``motion`` and ``reward``, the motion a
  25-value histogram without labels, the reward a one-hot named in ``[labels]``;
- ``single``: one concept alone, without a top (``[top] enabled = false``);
- ``six``: six concepts under a top;
- ``scales``: dense features in [0, 1e-3] and in [0, 1e4], rows spread over orders of
  magnitude, beside counts;
- ``rows_20`` and ``rows_large``: 20 rows, and many (the benchmark's 20,000);
- ``english``, ``romaji``, ``kana``: utterances in English (tokenizer "unicode") and in
  Japanese, romanized or in kana and kanji (the tabletop task's tokenizer "japanese").
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

from cogarch.data.planted import PlantedConcept, PlantedSensor, PlantedSpec, PlantedSpeech

#: Sampler settings small enough for tests and the benchmark, large enough to learn the shapes.
FAST: dict[str, Any] = {
    "sampler": {"n_iter": 30, "n_init": 2, "n_rounds": 3, "refit_episodes": 2},
    "language": {"n_states": 12, "n_iter": 30},
}


def _counts(dim: int = 24, **kw: Any) -> PlantedSensor:
    return PlantedSensor(dim=dim, kind="counts", **kw)


def _spec(
    concepts: Mapping[str, PlantedConcept],
    n_rows: int,
    speech: PlantedSpeech | None = None,
    n_episodes: int = 1,
    top: int = 12,
    agent: Mapping[str, Any] | None = None,
) -> PlantedSpec:
    merged = {s: {**v, **(agent or {}).get(s, {})} for s, v in FAST.items()}
    merged.update({s: v for s, v in (agent or {}).items() if s not in FAST})
    return PlantedSpec(concepts, n_rows, n_episodes, speech, top, merged)


ENGLISH_SPEECH = PlantedSpeech(
    noise_words=("um", "well", "okay"),
    noise_probability=0.2,
    word_error_rate=0.03,
    silence_probability=0.05,
)


def english_concepts() -> dict[str, PlantedConcept]:
    """An action, a thing and a verdict, said as "shake the red ball, good"."""
    return {
        "action": PlantedConcept(
            3,
            {"joints": _counts(30)},
            words=[["shake", "wave"], ["push"], ["lift"]],
            names=("shake", "push", "lift"),
        ),
        "thing": PlantedConcept(
            4,
            {"camera": _counts(40)},
            words=[["ball"], ["doll", "teddy"], ["cup"], ["car"]],
            before=("the", "a", "this"),
            names=("ball", "doll", "cup", "car"),
        ),
        "verdict": PlantedConcept(
            3,
            {"buzzer": PlantedSensor(dim=3, kind="onehot", noise=0.02)},
            words=[["good", "great"], ["bad"], ["fine"]],
            before=("that's", "very"),
            names=("good", "bad", "fine"),
        ),
    }


def no_language(n_rows: int = 150) -> PlantedSpec:
    concepts = {
        "colour": PlantedConcept(3, {"hue": _counts(18)}, names=("red", "green", "blue")),
        "shape": PlantedConcept(
            4,
            {"contour": _counts(32), "depth": _counts(16)},
            names=("cube", "ball", "cone", "ring"),
        ),
        "weight": PlantedConcept(
            2, {"load": PlantedSensor(dim=8, kind="dense", scale=5.0)}, names=("light", "heavy")
        ),
    }
    return _spec(concepts, n_rows)


def some_words(n_rows: int = 150) -> PlantedSpec:
    concepts = english_concepts()
    concepts["action"] = PlantedConcept(3, {"joints": _counts(30)})  # no words
    return _spec(concepts, n_rows, ENGLISH_SPEECH)


def task_names(n_rows: int = 150) -> PlantedSpec:
    """The paper's concept and modality names as plain sensors of another robot."""
    concepts = {
        "object": PlantedConcept(
            4,
            {"object": _counts(40)},
            words=[["ball"], ["doll"], ["cup"], ["car"]],
            before=("the",),
        ),
        "motion": PlantedConcept(
            4,
            {"motion": PlantedSensor(dim=25, kind="dense", scale=1.0)},
            words=[["shake"], ["grasp"], ["lift"], ["drop"]],
        ),
        "reward": PlantedConcept(
            3,
            {"reward": PlantedSensor(dim=3, kind="onehot", noise=0.0, labelled=True)},
            words=[["bad"], ["fine"], ["good"]],
            names=("negative", "zero", "positive"),
        ),
    }
    return _spec(concepts, n_rows, ENGLISH_SPEECH)


def single(n_rows: int = 100) -> PlantedSpec:
    concepts = {
        "gesture": PlantedConcept(
            4, {"imu": _counts(32)}, words=[["wave"], ["point"], ["clap"], ["nod"]]
        )
    }
    return _spec(concepts, n_rows, PlantedSpeech(), top=4, agent={"top": {"enabled": False}})


def six(n_rows: int = 200) -> PlantedSpec:
    concepts = {
        f"c{i}": PlantedConcept(
            k, {f"s{i}": _counts(6 * k)}, words=[[f"w{i}{j}"] for j in range(k)]
        )
        for i, k in enumerate((2, 3, 4, 3, 2, 3))
    }
    return _spec(concepts, n_rows, PlantedSpeech(mention_probability=0.6), top=16)


def scales(n_rows: int = 150) -> PlantedSpec:
    concepts = {
        "tiny": PlantedConcept(
            3, {"current": PlantedSensor(dim=20, kind="dense", scale=1e-3, spread=2.0)}
        ),
        "huge": PlantedConcept(
            3, {"pressure": PlantedSensor(dim=20, kind="dense", scale=1e4, spread=2.0)}
        ),
        "count": PlantedConcept(3, {"events": _counts(20, scale=8.0)}),
    }
    return _spec(concepts, n_rows)


def rows_20(n_rows: int = 20) -> PlantedSpec:
    concepts = english_concepts()
    del concepts["verdict"]
    concepts["action"] = PlantedConcept(
        2, {"joints": _counts(20, noise=0.05)}, words=[["shake"], ["push"]]
    )
    concepts["thing"] = PlantedConcept(
        2, {"camera": _counts(20, noise=0.05)}, words=[["ball"], ["cup"]], before=("the",)
    )
    return _spec(concepts, n_rows, PlantedSpeech(), top=4)


def rows_large(n_rows: int = 2000) -> PlantedSpec:
    concepts = english_concepts()
    online = {"sampler": {"n_iter": 20, "n_init": 3, "n_rounds": 2, "refit_episodes": 0}}
    return _spec(concepts, n_rows, ENGLISH_SPEECH, n_episodes=10, agent=online)


def english(n_rows: int = 150) -> PlantedSpec:
    return _spec(english_concepts(), n_rows, ENGLISH_SPEECH, n_episodes=3)


def _japanese_concepts(
    objects: list[list[str]], motions: list[list[str]], rewards: list[list[str]], kana: bool
) -> dict[str, PlantedConcept]:
    particles = {
        "object": ("を",) if kana else ("wo",),
        "motion": ("のは",) if kana else ("no ha",),
        "reward": ("ね", "よ", "ですね") if kana else ("ne", "yo", "desu ne"),
    }
    return {
        "object": PlantedConcept(
            4, {"vision": _counts(40)}, words=objects, after=particles["object"]
        ),
        "motion": PlantedConcept(3, {"arm": _counts(24)}, words=motions, after=particles["motion"]),
        "reward": PlantedConcept(
            3,
            {"buzzer": PlantedSensor(dim=3, kind="onehot", noise=0.02, labelled=True)},
            words=rewards,
            after=particles["reward"],
            names=("negative", "zero", "positive"),
        ),
    }


def romaji(n_rows: int = 150) -> PlantedSpec:
    concepts = _japanese_concepts(
        [["boru"], ["nuigurumi"], ["marakasu"], ["supure kan"]],
        [["huru", "hutta"], ["nigiru"], ["tsukamu"]],
        [["dame"], ["hutsuu"], ["ii"]],
        kana=False,
    )
    speech = PlantedSpeech("japanese", noise_words=("ano", "eto"), noise_probability=0.2)
    return _spec(concepts, n_rows, speech)


def kana(n_rows: int = 150) -> PlantedSpec:
    concepts = _japanese_concepts(
        [["ボール"], ["ぬいぐるみ"], ["マラカス"], ["スプレー缶"]],
        [["振る"], ["握る"], ["掴む"]],
        [["だめ"], ["ふつう"], ["いい"]],
        kana=True,
    )
    # the particles always said: MeCab segments the words of a sentence by them
    speech = PlantedSpeech("japanese", joiner="", function_probability=1.0)
    return _spec(concepts, n_rows, speech)


@dataclass(frozen=True)
class Shape:
    """A dataset shape: its planted spec for ``n_rows`` (its default without)."""

    name: str
    build: Callable[..., PlantedSpec]

    def spec(self, n_rows: int | None = None) -> PlantedSpec:
        return self.build() if n_rows is None else self.build(n_rows)


SHAPES = {
    s.__name__: Shape(s.__name__, s)
    for s in (
        no_language, some_words, task_names, single, six, scales, rows_20, rows_large,
        english, romaji, kana,
    )
}  # fmt: skip

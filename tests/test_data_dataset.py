"""Dataset directories: round trips, the example dataset, and one DataError per kind of bad data."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from cogarch.data import Dataset, read_dataset, write_dataset
from cogarch.data.dataset import modality_files
from cogarch.errors import DataError

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "tabletop_dataset"
CONCEPTS = ("object", "motion", "reward")


def _dataset() -> Dataset:
    rng = np.random.default_rng(3)
    return Dataset(
        observations={
            "vision": rng.integers(0, 9, size=(5, 6)).astype(float),
            "touch": rng.random((5, 2)) * 1e-3 + np.array([0.0, 1e12]),
        },
        utterances=[("boru wo tsukame",), (), ("ボールを振る", "ii ne"), ("  dame desu ",), ()],
        episodes=np.array([-2, -2, 0, 0, 7]),
        labels={"object": ["ball", "ball", "", "maraca", "maraca, red"]},
        extra={"object_id": ["b1", "b1", "b2", 'm "1"', "m2"]},
    )


def _assert_equal(a: Dataset, b: Dataset) -> None:
    assert list(a.observations) == list(b.observations)
    for name in a.observations:
        np.testing.assert_array_equal(a.observations[name], b.observations[name])
    assert a.utterances == b.utterances
    np.testing.assert_array_equal(a.episodes, b.episodes)
    assert a.labels == b.labels
    assert a.extra == b.extra


@pytest.mark.parametrize("fmt", ["txt", "csv", "npy"])
def test_round_trip(tmp_path: Path, fmt: str) -> None:
    original = _dataset()
    out = write_dataset(original, tmp_path / "data", fmt=fmt)
    assert sorted(p.name for p in out.iterdir()) == sorted(
        [f"touch.{fmt}", f"vision.{fmt}", "episodes.txt", "labels.csv", "utterances.txt"]
    )
    back = read_dataset(out, modalities=["vision", "touch"], concepts=CONCEPTS)
    _assert_equal(original, back)
    assert back.observations["vision"].dtype == np.float64
    assert back.episode_slices() == [slice(0, 2), slice(2, 4), slice(4, 5)]


def test_round_trip_without_optional_files(tmp_path: Path) -> None:
    original = Dataset({"m": np.eye(3)})
    back = read_dataset(write_dataset(original, tmp_path / "d"))
    _assert_equal(original, back)
    assert back.utterances is None and back.episodes is None and back.labels is None
    assert back.episode_slices() == [slice(0, 3)]


def test_write_refuses_a_non_empty_directory_and_fills_an_empty_one(tmp_path: Path) -> None:
    (tmp_path / "full").mkdir()
    (tmp_path / "full" / "keep.txt").write_text("mine")
    with pytest.raises(DataError, match="full already exists and is not an empty directory"):
        write_dataset(_dataset(), tmp_path / "full")
    assert [p.name for p in (tmp_path / "full").iterdir()] == ["keep.txt"]
    (tmp_path / "empty").mkdir()
    write_dataset(_dataset(), tmp_path / "empty")
    assert (tmp_path / "empty" / "vision.txt").is_file()


def test_a_failed_write_leaves_nothing(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    def broken(*args: object, **kwargs: object) -> None:
        raise OSError("disk full")

    monkeypatch.setattr(np, "save", broken)
    with pytest.raises(OSError, match="disk full"):
        write_dataset(_dataset(), tmp_path / "data", fmt="npy")
    assert list(tmp_path.iterdir()) == []


def test_example_dataset() -> None:
    data = read_dataset(EXAMPLE, concepts=CONCEPTS)
    assert data.dims["motion"] == 4 and data.dims["reward"] == 3 and data.dims["vision"] > 10
    assert data.n_rows == 120 and len(data.episode_slices()) == 4
    np.testing.assert_array_equal(data.observations["motion"].sum(axis=1), 1.0)
    assert set(data.labels) == set(CONCEPTS) and list(data.extra) == ["object_id"]
    assert set(data.labels["reward"]) == {"negative", "zero", "positive"}
    assert any(len(u) == 2 for u in data.utterances) and any(not u for u in data.utterances)
    assert sum(p.stat().st_size for p in EXAMPLE.iterdir()) < 200_000


def _write(root: Path, files: dict[str, str | bytes | np.ndarray]) -> Path:
    root.mkdir()
    for name, content in files.items():
        if isinstance(content, np.ndarray):
            np.save(root / name, content)
        elif isinstance(content, bytes):
            (root / name).write_bytes(content)
        else:
            (root / name).write_text(content, encoding="utf-8")
    return root


GOOD = {"vision.txt": "1 2 3\n4 5 6\n7 8 9\n", "motion.csv": "1,0\n0,1\n1,0\n"}
BAD = {
    "rows disagree": ({"motion.csv": "1,0\n0,1\n"}, "motion.csv: 2 rows, but", "row 3 is missing"),
    "negative": (
        {"vision.txt": "1 2 3\n4 5 -6\n7 8 9\n"},
        "vision.txt row 2, column 3",
        "-6 is negative",
    ),
    "nan": (
        {"vision.txt": "1 2 3\nnan 5 6\n7 8 9\n"},
        "vision.txt row 2, column 1",
        "not a finite",
    ),
    "inf": ({"motion.csv": "1,0\n0,1\n1,inf\n"}, "motion.csv row 3, column 2", "not a finite"),
    "non-numeric": (
        {"vision.txt": "1 2 3\n4 x 6\n7 8 9\n"},
        "vision.txt row 2, column 2",
        "'x' is not a number",
    ),
    "header": (
        {"motion.csv": "a,b\n1,0\n0,1\n1,0\n"},
        "motion.csv row 1, column 1",
        "no header row",
    ),
    "empty value": (
        {"motion.csv": "1,0\n0,\n1,0\n"},
        "motion.csv row 2, column 2",
        "'' is not a number",
    ),
    "empty file": ({"vision.txt": ""}, "vision.txt is empty", ""),
    "blank row": ({"vision.txt": "1 2 3\n\n7 8 9\n"}, "vision.txt row 2", "empty row"),
    "ragged row": (
        {"vision.txt": "1 2 3\n4 5 6\n7 8\n"},
        "vision.txt row 3, column 3",
        "2 values, but row 1 has 3",
    ),
    "long row": ({"motion.csv": "1,0\n0,1,1\n1,0\n"}, "motion.csv row 2, column 3", "3 values"),
    "npy nan": (
        {"vision.txt": None, "vision.npy": np.array([[1.0, np.nan]] * 3)},
        "vision.npy row 1, column 2",
        "not a finite",
    ),
    "npy 1-D": ({"vision.txt": None, "vision.npy": np.ones(3)}, "vision.npy", "2-D"),
    "two files": (
        {"vision.npy": np.ones((3, 3))},
        "two files for modality 'vision'",
        "vision.npy and vision.txt",
    ),
    "episodes not integer": (
        {"episodes.txt": "1\n1.5\n2\n"},
        "episodes.txt row 2, column 1",
        "'1.5' is not an integer",
    ),
    "episodes decrease": ({"episodes.txt": "1\n2\n1\n"}, "episodes.txt row 3", "must not decrease"),
    "episodes rows": ({"episodes.txt": "1\n1\n1\n1\n"}, "episodes.txt: 4 rows", "row 4 is extra"),
    "utterances rows": ({"utterances.txt": "a\n"}, "utterances.txt: 1 rows", "row 2 is missing"),
    "empty utterance": (
        {"utterances.txt": "a\nb\t\tc\n\n"},
        "utterances.txt row 2, column 2",
        "empty utterance",
    ),
    "not utf-8": ({"utterances.txt": b"a\nb\xff\n\n"}, "utterances.txt row 2, byte 2", "not UTF-8"),
    "label case": (
        {"labels.csv": "Object,id\na,1\nb,2\nc,3\n"},
        "labels.csv row 1, column 1",
        "did you mean 'object'",
    ),
    "no concept column": (
        {"labels.csv": "colour\nred\nred\nblue\n"},
        "labels.csv: no column names a concept",
        "",
    ),
    "label ragged": (
        {"labels.csv": "object,id\na,1\nb\nc,3\n"},
        "labels.csv row 3, column 2",
        "1 values",
    ),
    "label rows": (
        {"labels.csv": "object\na\nb\n"},
        "labels.csv (after the header): 2 rows",
        "row 3 is missing",
    ),
    "reserved name": ({"labels.txt": "a\nb\nc\n"}, "labels.txt", "go in labels.csv"),
}


@pytest.mark.parametrize("case", list(BAD))
def test_bad_data_names_file_row_and_column(tmp_path: Path, case: str) -> None:
    changes, where, problem = BAD[case]
    files = {name: content for name, content in {**GOOD, **changes}.items() if content is not None}
    root = _write(tmp_path / "data", files)
    with pytest.raises(DataError) as error:
        read_dataset(root, concepts=CONCEPTS)
    assert where in str(error.value) and problem in str(error.value)


def test_a_needed_modality_without_a_file(tmp_path: Path) -> None:
    root = _write(tmp_path / "data", GOOD)
    with pytest.raises(DataError, match="no file for modality 'reward'.*found: motion, vision"):
        read_dataset(root, modalities=["vision", "reward"])
    data = read_dataset(root, modalities=["vision"])  # other files are not read
    assert list(data.observations) == ["vision"]


def test_separators_line_ends_and_byte_order_mark(tmp_path: Path) -> None:
    root = _write(
        tmp_path / "data",
        {
            "a.txt": "1, 2\r\n3 ,4\r\n",
            "b.txt": "\ufeff1\t2\n  3   4",
            "utterances.txt": "\ufeffboru\r\n\r\n",
            "labels.csv": '\ufeffobject,note\r\nball,"x, y"\r\nball,\r\n',
        },
    )
    data = read_dataset(root, concepts=CONCEPTS)
    np.testing.assert_array_equal(data.observations["a"], [[1, 2], [3, 4]])
    np.testing.assert_array_equal(data.observations["b"], [[1, 2], [3, 4]])
    assert data.utterances == [("boru",), ()]
    assert data.labels == {"object": ["ball", "ball"]} and data.extra == {"note": ["x, y", ""]}


def test_constructor_checks_values() -> None:
    with pytest.raises(DataError, match=r"observations\['v'\] row 1, column 2: -1 is negative"):
        Dataset({"v": np.array([[0.0, -1.0]])})
    with pytest.raises(DataError, match=r"utterances row 1, column 1: an utterance cannot hold"):
        Dataset({"v": np.ones((1, 2))}, utterances=[("a\tb",)])
    with pytest.raises(DataError, match=r"labels\['object'\]: 2 rows"):
        Dataset({"v": np.ones((1, 2))}, labels={"object": ["a", "b"]})


def test_modality_files_ignores_other_files(tmp_path: Path) -> None:
    root = _write(tmp_path / "d", {**GOOD, "README.md": "x", ".hidden.txt": "x", "agent.toml": ""})
    assert list(modality_files(root)) == ["motion", "vision"]

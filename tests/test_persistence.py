"""Tests of ``cogarch.persistence``: atomic directories and files, versions, corrupt files."""

from __future__ import annotations

import dataclasses
import json
import os
from pathlib import Path

import numpy as np
import pytest

from cogarch import persistence
from cogarch.agent_config import SamplerConfig, TopConfig
from cogarch.concepts import MLDA, ConceptSpec, MultilayerMLDA
from cogarch.persistence import (
    FORMAT_VERSION,
    as_generator,
    generator_from_state,
    generator_state,
    load_directory,
    save_directory,
    write_atomically,
)
from planted import multilayer_corpus, planted_corpus


def mlda(seed: int = 0, n_iter: int = 10, weights=(40.0, 15.0)) -> tuple[MLDA, list[np.ndarray]]:
    X = planted_corpus(seed).X
    return MLDA(3, weights=list(weights), n_iter=n_iter, random_state=seed).fit(X), X


def mmlda(seed: int = 0) -> tuple[MultilayerMLDA, dict[str, np.ndarray]]:
    concepts = {
        "object": ConceptSpec(4, ("vision", "words"), (40.0, 12.0)),
        "motion": ConceptSpec(4, ("motion", "words"), (10.0, 12.0)),
        "reward": ConceptSpec(3, ("reward", "words"), (10.0, 12.0)),
    }
    data = multilayer_corpus(seed, repeats=3).data
    model = MultilayerMLDA(
        concepts,
        top=TopConfig(n_categories=6, weight=20.0),
        sampler=SamplerConfig(n_rounds=2, n_iter=10, n_init=1),
        random_state=seed,
    )
    return model.fit(data), data


def leftovers(parent: Path) -> list[str]:
    """Temporary or backup directories that an interrupted save might leave behind."""
    return sorted(p.name for p in parent.rglob("*") if ".tmp-" in p.name or ".old-" in p.name)


def assert_same_mlda(a: MLDA, b: MLDA) -> None:
    np.testing.assert_array_equal(a.theta_, b.theta_)
    for pa, pb in zip(a.phi_, b.phi_, strict=True):
        np.testing.assert_array_equal(pa, pb)
    (ta, za), (tb, zb) = a.assignments_(), b.assignments_()
    for name in ("doc", "feat", "mod"):
        np.testing.assert_array_equal(getattr(ta, name), getattr(tb, name))
    np.testing.assert_array_equal(za, zb)
    assert a.log_likelihood_ == b.log_likelihood_


# ---------------------------------------------------------------------- round trips
def test_mlda_round_trip_gives_identical_predictions(tmp_path: Path) -> None:
    model, X = mlda()
    model.save(tmp_path / "m")
    assert sorted(p.name for p in (tmp_path / "m").iterdir()) == ["arrays.npz", "model.json"]
    loaded = MLDA.load(tmp_path / "m")
    assert_same_mlda(model, loaded)
    np.testing.assert_array_equal(loaded._n_dk, model._n_dk)
    np.testing.assert_array_equal(loaded._n_wk, model._n_wk)
    np.testing.assert_array_equal(loaded._n_mk, model._n_mk)
    # Both carry the same generator state, so they continue the same random stream.
    np.testing.assert_array_equal(loaded.transform(X), model.transform(X))
    np.testing.assert_array_equal(
        loaded.predict_modality(1, loaded.transform([X[0], None])),
        model.predict_modality(1, model.transform([X[0], None])),
    )
    assert leftovers(tmp_path) == []


def test_mlda_round_trip_continues_learning_identically(tmp_path: Path) -> None:
    model, X = mlda(1)
    new = planted_corpus(2).X
    model.partial_fit(new)
    model.save(tmp_path / "m")
    loaded = MLDA.load(tmp_path / "m")
    assert loaded.n_active_docs_ == model.n_active_docs_ == 60
    model.resample(n_iter=3)
    loaded.resample(n_iter=3)
    assert_same_mlda(model, loaded)
    model.partial_fit(X)
    loaded.partial_fit(X)
    assert_same_mlda(model, loaded)


def test_mlda_with_raw_count_modality_round_trips(tmp_path: Path) -> None:
    model, X = mlda(weights=(40.0, None))
    model.save(tmp_path / "m")
    loaded = MLDA.load(tmp_path / "m")
    assert loaded.weights == [40.0, None]
    np.testing.assert_array_equal(loaded.transform(X), model.transform(X))


def test_mmlda_round_trip_gives_identical_predictions(tmp_path: Path) -> None:
    model, data = mmlda()
    model.save(tmp_path / "mm")
    loaded = MultilayerMLDA.load(tmp_path / "mm")
    assert loaded.concept_specs_ == model.concept_specs_
    # The concept order is the order of the top's modalities (Eq. 8); it is not alphabetical.
    assert (
        list(loaded.concept_specs_) == list(model.concept_specs_) == ["object", "motion", "reward"]
    )
    assert list(loaded.lower_) == list(model.lower_)
    assert loaded.vocabulary_size_ == model.vocabulary_size_ == 12
    for name in model.lower_:
        assert_same_mlda(model.lower_[name], loaded.lower_[name])
    assert_same_mlda(model.top_, loaded.top_)
    for observed in (data, {"words": data["words"]}, {"vision": data["vision"]}):
        a, b = model.transform(observed), loaded.transform(observed)
        assert set(a) == set(b)
        for key in a:
            np.testing.assert_array_equal(a[key], b[key])
    assert leftovers(tmp_path) == []


def test_mmlda_round_trip_continues_learning_identically(tmp_path: Path) -> None:
    model, _ = mmlda(1)
    model.save(tmp_path / "mm")
    loaded = MultilayerMLDA.load(tmp_path / "mm")
    new = multilayer_corpus(9, repeats=1).data
    model.partial_fit(new)
    loaded.partial_fit(new)
    np.testing.assert_array_equal(model.top_.theta_, loaded.top_.theta_)


def test_overwrite_replaces_the_model(tmp_path: Path) -> None:
    first, X = mlda(0)
    second, _ = mlda(5)
    first.save(tmp_path / "m")
    second.save(tmp_path / "m")
    assert_same_mlda(MLDA.load(tmp_path / "m"), second)
    assert leftovers(tmp_path) == []


# ---------------------------------------------------------------------- interrupted saves
def boom(*args, **kwargs):
    raise OSError("disk full (simulated)")


def test_interrupted_array_write_keeps_the_old_model(tmp_path: Path, monkeypatch) -> None:
    old, _ = mlda(0)
    old.save(tmp_path / "m")
    new, _ = mlda(5)
    monkeypatch.setattr(persistence.np, "savez", boom)
    with pytest.raises(OSError, match="simulated"):
        new.save(tmp_path / "m")
    monkeypatch.undo()
    assert_same_mlda(MLDA.load(tmp_path / "m"), old)
    assert leftovers(tmp_path) == []


def test_interrupted_first_save_leaves_nothing(tmp_path: Path, monkeypatch) -> None:
    model, _ = mlda(0)
    monkeypatch.setattr(persistence.np, "savez", boom)
    with pytest.raises(OSError):
        model.save(tmp_path / "m")
    assert list(tmp_path.iterdir()) == []


def test_interrupted_child_save_keeps_the_old_mmlda(tmp_path: Path, monkeypatch) -> None:
    old, data = mmlda(0)
    old.save(tmp_path / "mm")
    expected = old.transform(data)  # continues the stream saved with the model
    new, _ = mmlda(3)
    monkeypatch.setattr(new.top_, "save", boom)  # the top is written last
    with pytest.raises(OSError, match="simulated"):
        new.save(tmp_path / "mm")
    loaded = MultilayerMLDA.load(tmp_path / "mm")
    for name in old.lower_:
        assert_same_mlda(loaded.lower_[name], old.lower_[name])
    assert_same_mlda(loaded.top_, old.top_)
    got = loaded.transform(data)
    for key, value in expected.items():
        np.testing.assert_array_equal(got[key], value)
    assert leftovers(tmp_path) == []


def test_interrupted_swap_keeps_the_old_model(tmp_path: Path, monkeypatch) -> None:
    """A crash between moving the old directory aside and moving the new one in."""
    old, _ = mlda(0)
    old.save(tmp_path / "m")
    new, _ = mlda(5)
    real_replace = os.replace
    calls = []

    def second_replace_fails(src, dst):
        calls.append((src, dst))
        if len(calls) == 2:
            raise OSError("power cut (simulated)")
        real_replace(src, dst)

    monkeypatch.setattr(persistence.os, "replace", second_replace_fails)
    with pytest.raises(OSError, match="simulated"):
        new.save(tmp_path / "m")
    monkeypatch.undo()
    assert_same_mlda(MLDA.load(tmp_path / "m"), old)
    assert leftovers(tmp_path) == []


def test_write_atomically_replaces_the_file_or_leaves_it(tmp_path: Path, monkeypatch) -> None:
    path = tmp_path / "sub" / "results.json"
    assert write_atomically(path, b"first") == path and path.read_bytes() == b"first"
    inode = path.stat().st_ino
    write_atomically(path, b"second")
    assert path.read_bytes() == b"second" and path.stat().st_ino != inode
    assert path.stat().st_mode & 0o777 == 0o644

    def failing_replace(src, dst):
        raise OSError("disk full (simulated)")

    monkeypatch.setattr(persistence.os, "replace", failing_replace)
    with pytest.raises(OSError, match="simulated"):
        write_atomically(path, b"third")
    assert path.read_bytes() == b"second"
    assert sorted(p.name for p in path.parent.iterdir()) == ["results.json"]


# ---------------------------------------------------------------------- damaged files
@pytest.fixture()
def saved(tmp_path: Path) -> Path:
    model, _ = mlda(0, n_iter=2)
    model.save(tmp_path / "m")
    return tmp_path / "m"


def edit_meta(path: Path, change) -> None:
    meta = json.loads((path / "model.json").read_text())
    change(meta)
    (path / "model.json").write_text(json.dumps(meta))


def test_truncated_arrays(saved: Path) -> None:
    data = (saved / "arrays.npz").read_bytes()
    (saved / "arrays.npz").write_bytes(data[: len(data) // 2])
    with pytest.raises(ValueError, match=r"arrays.npz: corrupt array file"):
        MLDA.load(saved)


def test_flipped_bytes_in_arrays(saved: Path) -> None:
    data = bytearray((saved / "arrays.npz").read_bytes())
    middle = len(data) // 3
    data[middle : middle + 64] = bytes(64)
    (saved / "arrays.npz").write_bytes(bytes(data))
    with pytest.raises(ValueError, match=r"corrupt"):
        MLDA.load(saved)


@pytest.mark.parametrize("text", ["{not json", "", "\xff\xfe garbage", "[1, 2, 3]", '"MLDA"'])
def test_garbage_json(saved: Path, text: str) -> None:
    (saved / "model.json").write_bytes(text.encode("latin-1"))
    with pytest.raises(ValueError, match=r"model.json: corrupt model file"):
        MLDA.load(saved)


@pytest.mark.parametrize("version", [FORMAT_VERSION + 1, 0, "1", None])
def test_wrong_version(saved: Path, version) -> None:
    edit_meta(saved, lambda meta: meta.__setitem__("format_version", version))
    with pytest.raises(ValueError, match=r"format version .* is not supported"):
        MLDA.load(saved)


def test_wrong_kind(saved: Path) -> None:
    with pytest.raises(ValueError, match=r"holds a 'MLDA', not a 'MultilayerMLDA'"):
        MultilayerMLDA.load(saved)


def test_missing_files(tmp_path: Path, saved: Path) -> None:
    with pytest.raises(ValueError, match=r"not a saved MLDA"):
        MLDA.load(tmp_path / "nowhere")
    (saved / "arrays.npz").unlink()
    with pytest.raises(ValueError, match=r"missing model.json or arrays.npz"):
        MLDA.load(saved)


@pytest.mark.parametrize(
    "change",
    [
        lambda meta: meta.pop("params"),
        lambda meta: meta["params"].__setitem__("colour", "blue"),
        lambda meta: meta.__setitem__("params", [1, 2]),
        lambda meta: meta.__setitem__("dims", "twelve"),
        lambda meta: meta.__setitem__("n_docs", 3),
        lambda meta: meta.__setitem__("rng", {"bit_generator": "NoSuchGenerator"}),
        lambda meta: meta.__setitem__("rng", "seed"),
        lambda meta: meta.pop("first_active_doc"),
    ],
)
def test_structurally_wrong_meta(saved: Path, change) -> None:
    edit_meta(saved, change)
    with pytest.raises(ValueError):
        MLDA.load(saved)


@pytest.mark.parametrize(
    ("name", "value"),
    [("doc", -1), ("doc", 10**6), ("feat", -3), ("feat", 10**6), ("mod", 7), ("mod", -1), ("z", 3)],
)
def test_out_of_range_token_arrays(saved: Path, name: str, value: int) -> None:
    with np.load(saved / "arrays.npz") as archive:
        arrays = {k: archive[k].copy() for k in archive.files}
    arrays[name][5] = value
    np.savez(saved / "arrays.npz", **arrays)
    with pytest.raises(ValueError, match="out of range"):
        MLDA.load(saved)


def test_disagreeing_token_arrays(saved: Path) -> None:
    with np.load(saved / "arrays.npz") as archive:
        arrays = {k: archive[k].copy() for k in archive.files}
    arrays["z"] = arrays["z"][:-1]
    np.savez(saved / "arrays.npz", **arrays)
    with pytest.raises(ValueError, match="disagree in length"):
        MLDA.load(saved)


def test_pickled_arrays_are_refused(saved: Path) -> None:
    with np.load(saved / "arrays.npz") as archive:
        arrays = {k: archive[k].copy() for k in archive.files}
    arrays["doc"] = np.array([{"evil": 1}], dtype=object)
    np.savez(saved / "arrays.npz", **arrays)
    with pytest.raises(ValueError, match="corrupt array file"):
        MLDA.load(saved)


def test_mmlda_damage(tmp_path: Path) -> None:
    model, _ = mmlda(0)
    model.save(tmp_path / "mm")
    path = tmp_path / "mm"
    edit_meta(path, lambda meta: meta.__setitem__("format_version", 99))
    with pytest.raises(ValueError, match="format version 99 is not supported"):
        MultilayerMLDA.load(path)
    edit_meta(path, lambda meta: meta.__setitem__("format_version", FORMAT_VERSION))
    MultilayerMLDA.load(path)
    for change in (
        lambda meta: meta.__setitem__("concepts", ["object"]),
        lambda meta: meta["concepts"][0].pop("modalities"),
        lambda meta: meta.__setitem__("concepts", {"object": {}}),
        lambda meta: meta["sampler"].__setitem__("colour", 1),
        lambda meta: meta["top"].__setitem__("n_categories", 0),
        lambda meta: meta.pop("top"),
        lambda meta: meta["models"].pop("top"),
    ):
        model.save(path)
        edit_meta(path, change)
        with pytest.raises(ValueError, match="corrupt MultilayerMLDA"):
            MultilayerMLDA.load(path)
    model.save(path)
    edit_meta(path, lambda meta: meta["concepts"][2].__setitem__("n_categories", 5))
    with pytest.raises(ValueError, match="the saved models do not match the concepts"):
        MultilayerMLDA.load(path)
    model.save(path)
    data = (path / "top" / "arrays.npz").read_bytes()
    (path / "top" / "arrays.npz").write_bytes(data[:100])
    with pytest.raises(ValueError, match=r"top.arrays.npz: corrupt array file"):
        MultilayerMLDA.load(path)
    model.save(path)
    (path / "lower_motion" / "model.json").write_text("garbage")
    with pytest.raises(ValueError, match=r"lower_motion.model.json: corrupt model file"):
        MultilayerMLDA.load(path)


def test_an_mmlda_saved_with_its_settings_flat_still_loads(tmp_path: Path) -> None:
    """A model saved before the top and sampler sections were kept whole (their settings
    flat in ``params``, the top's as ``n_top``, ``top_weight``, ``top_model``, ``max_top``)."""
    model, data = mmlda(0)
    model.save(tmp_path / "mm")
    top, sampler = model.top, model.sampler

    def flatten(meta: dict) -> None:
        meta.pop("top"), meta.pop("sampler")
        meta["params"] = {
            "n_top": top.n_categories, "top_weight": top.weight, "top_model": top.model,
            "max_top": top.max_categories,
            **{k: v for k, v in dataclasses.asdict(sampler).items() if k != "refit_episodes"},
        }  # fmt: skip

    edit_meta(tmp_path / "mm", flatten)
    loaded = MultilayerMLDA.load(tmp_path / "mm")
    assert loaded.top == top and loaded.sampler == sampler
    for name, posterior in model.posteriors().items():
        np.testing.assert_array_equal(loaded.posteriors()[name], posterior)


def test_saving_an_unfitted_model() -> None:
    with pytest.raises(ValueError, match="not fitted"):
        MLDA(3).save("unused")
    with pytest.raises(ValueError, match="not fitted"):
        MultilayerMLDA({}).save("unused")


# ---------------------------------------------------------------------- the helpers
def test_save_directory_round_trip(tmp_path: Path) -> None:
    arrays = {"a": np.arange(5), "b": np.eye(2)}
    save_directory(tmp_path / "x", "Thing", {"answer": 42}, arrays)
    meta, loaded = load_directory(tmp_path / "x", "Thing")
    assert meta["answer"] == 42 and meta["kind"] == "Thing"
    assert meta["format_version"] == FORMAT_VERSION
    for key, value in arrays.items():
        np.testing.assert_array_equal(loaded[key], value)


def test_generator_state_round_trip() -> None:
    rng = np.random.default_rng(3)
    rng.random(10)
    state = json.loads(json.dumps(generator_state(rng)))
    copy = generator_from_state(state)
    np.testing.assert_array_equal(copy.random(5), rng.random(5))
    with pytest.raises(ValueError, match="corrupt random-generator state"):
        generator_from_state({"bit_generator": "PCG64", "state": "nope"})


def test_as_generator() -> None:
    rng = np.random.default_rng(0)
    assert as_generator(rng) is rng
    assert as_generator(np.int64(4)).random() == np.random.default_rng(4).random()
    assert isinstance(as_generator(None), np.random.Generator)
    with pytest.raises(ValueError, match="random_state must be an int"):
        as_generator("seed")

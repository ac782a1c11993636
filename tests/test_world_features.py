"""The crop features separate the categories and are deterministic from the seed."""

import cv2
import numpy as np
import pytest

from cogarch.tabletop.world.dataset import LabelledCrops, render_crops
from cogarch.tabletop.world.env import fit_default_extractor
from cogarch.tabletop.world.features import (
    BovwColourExtractor,
    FeatureExtractor,
    dense_sift,
    kmeans,
)
from cogarch.tabletop.world.perception import TabletopSegmenter
from cogarch.tabletop.world.scene import Scene
from cogarch.tabletop.world.separability import distance_ratio, nearest_centroid_accuracy


@pytest.fixture(scope="module")
def extractor(scene: Scene, segmenter: TabletopSegmenter) -> BovwColourExtractor:
    return fit_default_extractor(scene, segmenter, random_state=0)


@pytest.fixture(scope="module")
def crops(scene: Scene, segmenter: TabletopSegmenter) -> dict[str, LabelledCrops]:
    rng = np.random.default_rng(2024)
    return {
        "train": render_crops(scene, segmenter, ("data1", "data2"), 4, rng),
        "test": render_crops(scene, segmenter, ("test",), 5, rng),
    }


def test_features_separate_the_categories(
    extractor: BovwColourExtractor, crops: dict[str, LabelledCrops], record_property
) -> None:
    train, test = crops["train"], crops["test"]
    assert len(train.crops) == 64 and len(test.crops) == 40
    xa, xb = extractor.transform(train.crops), extractor.transform(test.crops)
    accuracy = nearest_centroid_accuracy(xa, train.categories, xb, test.categories)
    ratio = distance_ratio(np.vstack([xa, xb]), train.categories + test.categories)
    record_property("nearest_centroid_accuracy", accuracy)
    record_property("distance_ratio", ratio)
    print(f"nearest-centroid accuracy on test crops: {accuracy:.3f}, within/between {ratio:.3f}")
    # Three base shapes per category, jittered views and partial occlusion: 0.825 for seed 0
    # (the single-shape world of before reached 0.95); chance is 0.25.
    assert accuracy >= 0.75
    assert ratio < 0.75


def test_features_are_count_histograms(
    extractor: BovwColourExtractor, crops: dict[str, LabelledCrops]
) -> None:
    assert isinstance(extractor, FeatureExtractor)
    x = extractor.transform(crops["test"].crops[:8])
    assert x.shape == (8, extractor.dim) and x.dtype == np.int64 and x.min() >= 0
    grey, relief = extractor.n_words, extractor.n_relief_words
    assert np.all(x[:, :grey].sum(axis=1) == 49)  # 7 x 7 grid on a 64-pixel crop
    assert np.all(x[:, grey : grey + relief].sum(axis=1) == 169)  # 13 x 13 grid
    assert np.all(x[:, grey + relief :].sum(axis=1) == extractor.colour_counts)


def test_codebook_and_features_are_deterministic_from_the_seed(
    scene: Scene,
    segmenter: TabletopSegmenter,
    extractor: BovwColourExtractor,
    crops: dict[str, LabelledCrops],
) -> None:
    again = fit_default_extractor(scene, segmenter, random_state=0)
    assert np.array_equal(again.codebook_, extractor.codebook_)
    assert np.array_equal(again.relief_codebook_, extractor.relief_codebook_)
    sample = crops["test"].crops[:4]
    assert np.array_equal(again.transform(sample), extractor.transform(sample))
    other = fit_default_extractor(scene, segmenter, random_state=1)
    assert not np.array_equal(other.codebook_, extractor.codebook_)


def test_dense_sift_descriptors() -> None:
    flat = np.full((64, 64), 100, dtype=np.uint8)
    d = dense_sift(flat, 8, 4)
    assert d.shape == (49, 128) and not d.any()  # no contrast, no descriptor
    edge = flat.copy()
    edge[:, 32:] = 220  # brighter to the right: gradients point along +x (orientation bin 0)
    d = dense_sift(edge, 8, 4)
    norms = np.linalg.norm(d, axis=1)
    assert np.allclose(norms[norms > 0], 1.0, atol=1e-5)
    assert np.all(d.reshape(len(d), 16, 8).sum(axis=1)[norms > 0].argmax(axis=1) == 0)
    d = dense_sift(edge.T.copy(), 8, 4)  # brighter downwards: gradients along +rows (bin 2)
    norms = np.linalg.norm(d, axis=1)
    assert np.all(d.reshape(len(d), 16, 8).sum(axis=1)[norms > 0].argmax(axis=1) == 2)


def test_kmeans_finds_separated_clusters() -> None:
    rng = np.random.default_rng(0)
    centres = np.array([[0.0, 0.0], [10.0, 0.0], [0.0, 10.0]])
    data = np.vstack([c + rng.normal(0, 0.1, (50, 2)) for c in centres])
    found = kmeans(data, 3, np.random.default_rng(1))
    assert np.allclose(np.sort(found, axis=0), np.sort(centres, axis=0), atol=0.1)
    assert np.array_equal(found, kmeans(data, 3, np.random.default_rng(1)))
    threads = cv2.getNumThreads()
    cv2.setNumThreads(1)  # the codebook must not depend on OpenCV's thread count
    try:
        assert np.array_equal(found, kmeans(data, 3, np.random.default_rng(1)))
    finally:
        cv2.setNumThreads(threads)
    with pytest.raises(ValueError, match="at least k=3 points"):
        kmeans(data[:2], 3, rng)


def test_extractor_errors_are_clear(crops: dict[str, LabelledCrops]) -> None:
    with pytest.raises(ValueError, match="not fitted"):
        BovwColourExtractor().transform(crops["test"].crops[:1])
    with pytest.raises(ValueError, match="at least one crop"):
        BovwColourExtractor().fit([])
    with pytest.raises(ValueError, match="n_words"):
        BovwColourExtractor(n_words=0)


def test_default_codebooks_are_kept_on_disk(
    scene: Scene, segmenter: TabletopSegmenter, tmp_path, monkeypatch
) -> None:
    """Learnt once per seed, read back without a render; a corrupt entry is learnt again."""
    monkeypatch.setenv("COGARCH_CACHE", str(tmp_path))
    first = fit_default_extractor(scene, segmenter, 3, n_layouts=1)
    (entry,) = (tmp_path / "codebooks").iterdir()

    def no_render(*args, **kwargs):
        raise AssertionError("rendered although the codebooks are cached")

    with monkeypatch.context() as m:
        m.setattr("cogarch.tabletop.world.env.render_crops", no_render)
        again = fit_default_extractor(scene, segmenter, 3, n_layouts=1)
        with pytest.raises(AssertionError, match="rendered"):
            fit_default_extractor(scene, segmenter, 4, n_layouts=1)  # another seed: not cached
    np.testing.assert_array_equal(again.codebook_, first.codebook_)
    np.testing.assert_array_equal(again.relief_codebook_, first.relief_codebook_)
    entry.write_bytes(b"not a codebook")
    rebuilt = fit_default_extractor(scene, segmenter, 3, n_layouts=1)
    np.testing.assert_array_equal(rebuilt.relief_codebook_, first.relief_codebook_)
    with np.load(entry) as stored:  # rewritten whole
        np.testing.assert_array_equal(stored["codebook_"], first.codebook_)

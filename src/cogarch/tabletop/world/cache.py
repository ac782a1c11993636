"""The default world's feature codebooks, learnt once per seed and kept on disk.

Learning the codebooks of :func:`~cogarch.tabletop.world.env.fit_default_extractor` renders
six layouts and runs k-means: seconds for every world built. Its result depends only on what
this key holds: the camera and segmenter configurations, the extractor's parameters, the
number of layouts, the seed, the source of every module that makes the crops and the
codebooks (objects, scene, arm, camera, perception, features, dataset) and the versions of
numpy, scipy, OpenCV and pybullet. A codebook is kept under that key's SHA-256 in the cache
directory: ``$COGARCH_CACHE`` if set, else ``$XDG_CACHE_HOME/cogarch``, else
``~/.cache/cogarch``. Entries are written atomically
(:func:`cogarch.persistence.write_atomically`); an entry that cannot be read or does not have
the expected shapes is learnt again and rewritten, and a cache directory that cannot be
written to is not used.
"""

from __future__ import annotations

import hashlib
import io
import json
import os
import zipfile
from collections.abc import Callable
from dataclasses import asdict
from importlib import metadata
from pathlib import Path

import numpy as np

from cogarch.persistence import write_atomically
from cogarch.tabletop.world import arm, camera, dataset, features, objects, perception, scene
from cogarch.tabletop.world.camera import CameraConfig
from cogarch.tabletop.world.features import BovwColourExtractor
from cogarch.tabletop.world.perception import SegmenterConfig

__all__ = ["cache_dir", "cached_codebooks", "codebook_key"]

_SOURCES = (objects, scene, arm, camera, perception, features, dataset)
_LIBRARIES = ("numpy", "scipy", "opencv-python-headless", "opencv-python", "pybullet")


def cache_dir() -> Path:
    """Where cached codebooks live (the module docstring)."""
    if os.environ.get("COGARCH_CACHE"):
        return Path(os.environ["COGARCH_CACHE"])
    xdg = os.environ.get("XDG_CACHE_HOME")
    return (Path(xdg) if xdg else Path.home() / ".cache") / "cogarch"


def _version(name: str) -> str | None:
    try:
        return metadata.version(name)
    except metadata.PackageNotFoundError:
        return None


def codebook_key(
    seed: int,
    camera_config: CameraConfig,
    segmenter_config: SegmenterConfig,
    extractor: BovwColourExtractor,
    n_layouts: int,
) -> str:
    """The SHA-256 of everything the default codebooks depend on (the module docstring)."""
    sources = hashlib.sha256()
    for module in _SOURCES:
        assert module.__file__ is not None
        sources.update(Path(module.__file__).read_bytes())
    parameters = {k: v for k, v in vars(extractor).items() if k != "random_state"}
    described = {
        "seed": int(seed),
        "n_layouts": int(n_layouts),
        "camera": asdict(camera_config),
        "segmenter": asdict(segmenter_config),
        "extractor": parameters,
        "sources": sources.hexdigest(),
        "libraries": {name: _version(name) for name in _LIBRARIES},
    }
    return hashlib.sha256(json.dumps(described, sort_keys=True).encode()).hexdigest()


def cached_codebooks(
    key: str, extractor: BovwColourExtractor, fit: Callable[[], BovwColourExtractor]
) -> BovwColourExtractor:
    """``extractor`` with the codebooks kept under ``key``, or ``fit()``'s, which are then kept.

    ``fit`` learns the codebooks (it returns a fitted extractor of ``extractor``'s parameters).
    """
    path = cache_dir() / "codebooks" / f"{key}.npz"
    expected = {"codebook_": (extractor.n_words, 128)}
    if extractor.n_relief_words:
        expected["relief_codebook_"] = (extractor.n_relief_words, 128)
    try:
        with np.load(path) as stored:
            found = {name: np.asarray(stored[name]) for name in expected}
        if all(found[n].shape == s and found[n].dtype == np.float32 for n, s in expected.items()):
            for name, value in found.items():
                setattr(extractor, name, value)
            return extractor
    except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile):  # unreadable: learn again
        pass
    fitted = fit()
    buffer = io.BytesIO()
    np.savez(buffer, **{name: getattr(fitted, name) for name in expected})
    try:
        write_atomically(path, buffer.getvalue())
    except OSError:  # a read-only or full cache: learn every time
        pass
    return fitted

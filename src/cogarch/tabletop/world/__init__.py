"""The simulated world: tabletop scene, perception, human partner, environment.

Names are loaded on first use, so importing the light modules (e.g. :mod:`.partner`) does not
pull in pybullet and OpenCV. The import registers the environment with Gymnasium as
``"cogarch/Tabletop-v0"`` (:mod:`.registration`).
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from cogarch.tabletop.world.registration import ENV_ID, register

if TYPE_CHECKING:  # explicit re-exports for type checkers; loaded lazily at run time
    from cogarch.tabletop.world.camera import Camera as Camera
    from cogarch.tabletop.world.camera import CameraConfig as CameraConfig
    from cogarch.tabletop.world.camera import Frame as Frame
    from cogarch.tabletop.world.env import TabletopEnv as TabletopEnv
    from cogarch.tabletop.world.env import fit_default_extractor as fit_default_extractor
    from cogarch.tabletop.world.features import BovwColourExtractor as BovwColourExtractor
    from cogarch.tabletop.world.features import FeatureExtractor as FeatureExtractor
    from cogarch.tabletop.world.objects import CATALOGUE as CATALOGUE
    from cogarch.tabletop.world.objects import Toy as Toy
    from cogarch.tabletop.world.objects import group_toys as group_toys
    from cogarch.tabletop.world.objects import toy as toy
    from cogarch.tabletop.world.partner import Feedback as Feedback
    from cogarch.tabletop.world.partner import Partner as Partner
    from cogarch.tabletop.world.partner import parse as parse
    from cogarch.tabletop.world.partner import reward_for as reward_for
    from cogarch.tabletop.world.partner import table2_sentences as table2_sentences
    from cogarch.tabletop.world.partner_config import PartnerConfig as PartnerConfig
    from cogarch.tabletop.world.perception import Candidate as Candidate
    from cogarch.tabletop.world.perception import Crop as Crop
    from cogarch.tabletop.world.perception import SegmenterConfig as SegmenterConfig
    from cogarch.tabletop.world.perception import TabletopSegmenter as TabletopSegmenter
    from cogarch.tabletop.world.recognizer import SpeechRecognizer as SpeechRecognizer
    from cogarch.tabletop.world.scene import Scene as Scene

_EXPORTS = {
    "Camera": "camera",
    "CameraConfig": "camera",
    "Frame": "camera",
    "TabletopEnv": "env",
    "fit_default_extractor": "env",
    "BovwColourExtractor": "features",
    "FeatureExtractor": "features",
    "CATALOGUE": "objects",
    "Toy": "objects",
    "group_toys": "objects",
    "toy": "objects",
    "Feedback": "partner",
    "Partner": "partner",
    "parse": "partner",
    "reward_for": "partner",
    "table2_sentences": "partner",
    "PartnerConfig": "partner_config",
    "Candidate": "perception",
    "Crop": "perception",
    "SegmenterConfig": "perception",
    "TabletopSegmenter": "perception",
    "SpeechRecognizer": "recognizer",
    "Scene": "scene",
}

__all__ = ["ENV_ID", *sorted(_EXPORTS)]

register()


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'cogarch.tabletop.world' has no attribute {name!r}")
    value = getattr(importlib.import_module(f"cogarch.tabletop.world.{module}"), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))

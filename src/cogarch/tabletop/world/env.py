"""The simulated experiment as a Gymnasium environment (paper §4.1, Figs. 6–7).

One step of the paper's interaction (Fig. 7B):

- **not holding** -- object selection: the action's candidate index chooses one of the objects
  detected on the desk and the robot picks it up. The motion is *forced* to ``pick_up`` (the
  paper's robot only selects objects when its hand is empty), so the action's motion index is
  ignored; ``info["motion"]`` reports what was done. An index beyond the detected candidates
  raises :class:`~cogarch.errors.InputError`.
- **holding** -- motion selection: the action's motion index (in :data:`cogarch.names.MOTIONS`
  order) is executed on the held object and the candidate index is ignored. ``pick_up`` does
  nothing (and the partner says nothing), ``grasp`` and ``shake`` keep the object in the hand,
  ``clean_up`` puts it in the box.

After the motion the partner (:class:`~cogarch.tabletop.world.partner.Partner`) gives a reward,
which is the environment's reward, and speaks; the robot then looks at the desk again. Desk
protocol: when a clean-up empties the desk, the other learning group is laid out (data1 <-> data2);
a test desk is laid out again with the test group.

Observation (a ``Dict`` space; ``D = feature_dim``, ``N = max_candidates``):

- ``candidates`` (N, D) int64: the feature histogram of every candidate on the desk, ordered
  left to right in the image, zero rows after the last one;
- ``mask`` (N,) int8: 1 for the rows that are real candidates;
- ``held`` (D,) int64: the features of the held object, taken when it was picked up (zero when
  not holding; while it is held, w^O_t = w^O_{t-1});
- ``holding`` int: 1 while an object is held.

``info`` carries ``observations`` (the row of every sensor modality,
:mod:`cogarch.tabletop.world.sensors`; the motion's is a histogram of ``trajectory``, what the
arm's encoders recorded of the motion executed, with execution noise),
``reward_sign`` (canonical), ``utterances`` (tuple of str: what the robot's speech recogniser
heard), and, for evaluation only, the ground truth: ``spoken`` (what the partner said),
``object_id``, ``category`` and ``motion`` of the step, ``truth`` (the true category of each of
the paper's concepts: object, motion, reward), the ``group`` on the desk and ``candidate_ids``
(the toy under every candidate). The episode never terminates;
wrap it in ``gymnasium.wrappers.TimeLimit`` for the paper's 50-step episodes.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, SupportsFloat

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from cogarch.errors import InputError
from cogarch.tabletop.names import GROUPS, MOTIONS, reward_sign
from cogarch.tabletop.world.arm import Execution, execute
from cogarch.tabletop.world.cache import cached_codebooks, codebook_key
from cogarch.tabletop.world.camera import CameraConfig, Frame, View
from cogarch.tabletop.world.dataset import render_crops
from cogarch.tabletop.world.features import BovwColourExtractor, FeatureExtractor
from cogarch.tabletop.world.lexicon import toy_attributes
from cogarch.tabletop.world.objects import toy
from cogarch.tabletop.world.partner import Feedback, Partner
from cogarch.tabletop.world.partner_config import PartnerConfig
from cogarch.tabletop.world.perception import Candidate, SegmenterConfig, TabletopSegmenter
from cogarch.tabletop.world.scene import Scene
from cogarch.tabletop.world.sensors import (
    DEFAULT_SENSORS,
    LabelledSensor,
    StepFacts,
    check_sensors,
    make_sensor,
)

__all__ = ["TabletopEnv", "fit_default_extractor"]

_NEXT_GROUP = {"data1": "data2", "data2": "data1", "test": "test"}
_MAX_COUNT = np.iinfo(np.int32).max
_LOOKS_KEPT = 48  # renders of changed desks kept (about 1.4 MB each)


def fit_default_extractor(
    scene: Scene,
    segmenter: TabletopSegmenter,
    random_state: int | np.random.Generator | None = None,
    n_layouts: int = 3,
) -> BovwColourExtractor:
    """A :class:`BovwColourExtractor` with codebooks learnt from renders of data1 + data2 only.

    Each learning group is laid out ``n_layouts`` times with the generator made from
    ``random_state`` (which also seeds k-means), so the same seed gives the same codebooks.
    With an int seed the codebooks are learnt once and kept on disk
    (:mod:`cogarch.tabletop.world.cache`); the desk is then left as it was.
    """

    def fit() -> BovwColourExtractor:
        rng = np.random.default_rng(random_state)
        crops = render_crops(scene, segmenter, ("data1", "data2"), n_layouts, rng)
        return BovwColourExtractor(random_state=rng).fit(crops.crops)

    if not isinstance(random_state, int | np.integer):
        return fit()
    extractor = BovwColourExtractor(random_state=int(random_state))
    key = codebook_key(
        int(random_state), scene.camera.config, segmenter.config, extractor, n_layouts
    )
    return cached_codebooks(key, extractor, fit)


@dataclass(frozen=True)
class _Look:
    """What the robot made of one render of the desk ``key`` (:meth:`Scene.view_key`)."""

    key: tuple[object, ...]
    frame: Frame
    candidates: tuple[Candidate, ...]
    features: np.ndarray
    ids: tuple[str, ...]
    """The toy under each candidate (ground truth: the nearest on that desk)."""


class TabletopEnv(gym.Env[dict[str, Any], np.ndarray]):
    """Robot, desk, toys and partner of the paper's experiment (see the module docstring).

    Args:
        random_state: seed or Generator for learning the default feature extractor's codebook.
            Layouts and utterances come from ``reset(seed=...)`` (Gymnasium's ``np_random``).
        extractor: an already fitted :class:`FeatureExtractor`; by default one is learnt from
            data1 + data2 renders (:func:`fit_default_extractor`).
        camera: head camera configuration.
        segmenter: segmentation parameters.
        max_candidates: rows of the candidate observation (the desk holds 8 toys).
        partner: how the partner speaks and the robot hears
            (:class:`~cogarch.tabletop.world.partner_config.PartnerConfig`; the realistic default).
        render_mode: ``None`` or ``"rgb_array"`` (the head camera's last image).
        sensors: the modalities the robot records each step (:mod:`cogarch.tabletop.world.sensors`);
            their rows are ``info["observations"]``.
        execution: how the arm executes its motions and records them, with the execution
            noise drawn from ``np_random`` (:class:`~cogarch.tabletop.world.arm.Execution`).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 4}

    def __init__(
        self,
        random_state: int | np.random.Generator | None = None,
        extractor: FeatureExtractor | None = None,
        camera: CameraConfig | None = None,
        segmenter: SegmenterConfig | None = None,
        max_candidates: int = 8,
        partner: PartnerConfig | None = None,
        render_mode: str | None = None,
        sensors: tuple[str, ...] = DEFAULT_SENSORS,
        execution: Execution | None = None,
    ) -> None:
        if max_candidates < 8:
            raise InputError(
                f"max_candidates must be at least 8 (a full desk), got {max_candidates}"
            )
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise InputError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        check_sensors(sensors)  # before seconds of rendering
        self.render_mode = render_mode
        self.max_candidates = max_candidates
        self.partner_config = PartnerConfig() if partner is None else partner
        self.scene = Scene(camera)
        self.segmenter = TabletopSegmenter(self.scene.camera, segmenter)
        self.extractor: FeatureExtractor = (
            extractor
            if extractor is not None
            else fit_default_extractor(self.scene, self.segmenter, random_state)
        )
        self.feature_dim = int(self.extractor.dim)
        d, n = self.feature_dim, max_candidates
        self.observation_space = spaces.Dict(
            {
                "candidates": spaces.Box(0, _MAX_COUNT, (n, d), np.int64),
                "mask": spaces.MultiBinary(n),
                "held": spaces.Box(0, _MAX_COUNT, (d,), np.int64),
                "holding": spaces.Discrete(2),
            }
        )
        self.action_space = spaces.MultiDiscrete([n, len(MOTIONS)])
        self._partner: Partner | None = None
        self._group = "data1"
        self._frame: Frame | None = None
        #: The view of the latest look at an unchanged desk, whose frame (a re-jittered view of
        #: the last render) is made only when asked for (:attr:`frame`): the robot's senses
        #: read the render's candidates and features, not that image.
        self._unseen_view: View | None = None
        self._look: _Look | None = None
        #: The looks of changed desks, by desk and view, the oldest forgotten first: the same
        #: desk seen from the same view (a reset with the same seed, the same step from the same
        #: state) is not rendered again.
        self._looks: dict[tuple[tuple[object, ...], View], _Look] = {}
        self._held_features = np.zeros(d, dtype=np.int64)
        self._motions_done: list[str] = []
        self.execution = Execution() if execution is None else execution
        #: The nominal recorded trajectory of each motion (the robot's motor repertoire).
        self.repertoire = {
            m: execute(path, self.execution) for m, path in self.scene.motor_programs().items()
        }
        self.sensors = {name: make_sensor(name, self) for name in sensors}

    # -- Gymnasium API -----------------------------------------------------------------------

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, Any], dict[str, Any]]:
        """Empty the hand and lay out ``options["group"]`` (default ``"data1"``) on the desk."""
        super().reset(seed=seed)
        group = (options or {}).get("group", "data1")
        if group not in GROUPS:
            raise InputError(f"unknown group {group!r} in reset options; expected one of {GROUPS}")
        self._partner = Partner(random_state=self.np_random, config=self.partner_config)
        if self.scene.held is not None:
            self.scene.clean_up()
        self._held_features = np.zeros(self.feature_dim, dtype=np.int64)
        self._motions_done = []
        self._look = None  # a new episode looks afresh, whatever the desk was before
        self._lay_out(group)
        return self._observation(), {"group": self._group, "candidate_ids": self._candidate_ids()}

    def step(
        self, action: np.ndarray
    ) -> tuple[dict[str, Any], SupportsFloat, bool, bool, dict[str, Any]]:
        """One step of Fig. 7B; see the module docstring for the action's meaning."""
        if self._partner is None:
            raise InputError("call reset() before step()")
        index, motion_index = self._parse_action(action)
        was_holding = self.scene.held is not None
        laid_out = False
        seen = self._held_features.copy()  # w^O_t of a motion on the held toy
        if not was_holding:
            if index >= len(self._candidates):
                raise InputError(
                    f"candidate index {index} is out of range: "
                    f"{len(self._candidates)} candidates on the desk"
                )
            motion = "pick_up"
            object_id = self._candidate_ids()[index]
            feedback = self._react(object_id, motion, was_holding)
            with self.scene.arm.recording() as path:
                self.scene.pick_up(object_id)
            self._held_features = self._features[index].copy()
            seen = self._held_features.copy()
            self._motions_done = []
        else:
            motion = MOTIONS[motion_index]
            object_id = self.scene.held
            assert object_id is not None
            feedback = self._react(object_id, motion, was_holding)
            with self.scene.arm.recording() as path:  # pick-up while holding: no motion
                if motion in ("grasp", "shake"):
                    getattr(self.scene, motion)()
                    self._motions_done.append(motion)
                elif motion == "clean_up":
                    self.scene.clean_up()
                    self._held_features = np.zeros(self.feature_dim, dtype=np.int64)
                    self._motions_done = []
        trajectory = execute(path, self.execution, self.np_random)  # what the encoders recorded
        if motion == "clean_up" and not self.scene.on_desk():
            self._lay_out(_NEXT_GROUP[self._group])
            laid_out = True
        if not laid_out:
            self._observe()
        info = {
            "reward_sign": reward_sign(feedback.reward),
            "utterances": feedback.utterances,
            "spoken": feedback.spoken,
            "object_id": object_id,
            "category": toy(object_id).category,
            "motion": motion,
            "was_holding": was_holding,
            "group": self._group,
            "candidate_ids": self._candidate_ids(),
            "truth": {
                "object": toy(object_id).category,
                "motion": motion,
                "reward": reward_sign(feedback.reward),
            },
            "trajectory": trajectory,
            "observations": self.sense(
                StepFacts(object_id, motion, float(feedback.reward), seen, was_holding, trajectory)
            ),
        }
        return self._observation(), float(feedback.reward), False, False, info

    def render(self) -> np.ndarray | None:  # type: ignore[override]
        """The head camera's last RGB image (H, W, 3) in ``rgb_array`` mode, else None."""
        frame = self.frame
        if self.render_mode != "rgb_array" or frame is None:
            return None
        return frame.rgb.copy()

    def close(self) -> None:
        """Shut the simulator down (idempotent)."""
        self.scene.close()

    # -- extra API ---------------------------------------------------------------------------

    @property
    def holding(self) -> str | None:
        """Id of the held toy, or None (ground truth)."""
        return self.scene.held

    @property
    def group(self) -> str:
        """The group currently on the desk."""
        return self._group

    @property
    def frame(self) -> Frame | None:
        """The head camera's last image (colour and depth), or None before the first ``reset``:
        on an unchanged desk a new jittered view of the last render (:meth:`_observe`), made
        at the first call after that look."""
        if self._unseen_view is not None and self._look is not None:
            self._frame = self.scene.camera.rejitter(self._look.frame, self._unseen_view)
            self._unseen_view = None
        return self._frame

    @property
    def sensed_frame(self) -> Frame | None:
        """The image the candidates and their features were computed from (the last render;
        :attr:`frame` on a desk that just changed), or None before the first ``reset``."""
        return None if self._look is None else self._look.frame

    @property
    def candidate_boxes(self) -> tuple[tuple[int, int, int, int], ...]:
        """The image box (row0, col0, row1, col1, exclusive) of every candidate on the desk, in
        the order of the observation's ``candidates`` rows (to show a person what was chosen)."""
        return tuple(c.bbox for c in self._candidates)

    def sense(self, facts: StepFacts) -> dict[str, np.ndarray]:
        """Every sensor's row for a step (``info["observations"]``)."""
        return {name: sensor.read(facts) for name, sensor in self.sensors.items()}

    def label_rows(self) -> dict[str, tuple[tuple[str, ...], np.ndarray]]:
        """For every sensor whose rows stand for named values without being one-hots of them
        (the motion's joint histogram), the names and the noise-free row of each value
        (:class:`~cogarch.tabletop.world.sensors.LabelledSensor`): what the agent needs to read a
        motion off a predicted histogram (``AgentConfig.label_rows``)."""
        return {
            name: (sensor.labels, sensor.label_rows)
            for name, sensor in self.sensors.items()
            if isinstance(sensor, LabelledSensor)
        }

    def observe_object(self, object_id: str, yaw: float = 0.0) -> np.ndarray:
        """Features (feature_dim,) int64 of ``object_id`` rendered alone on the desk.

        The robot looks at that toy by itself at the desk centre, turned by ``yaw``; the desk
        is restored afterwards. Used to describe a named object (``cogarch describe``).
        """
        with self.scene.alone(object_id, yaw):
            found = self.segmenter.segment(self.scene.render())
        if len(found) != 1:
            raise RuntimeError(
                f"expected one candidate for {object_id!r} alone, found {len(found)}"
            )
        return self.extractor.transform([found[0].crop])[0]

    # -- internals ---------------------------------------------------------------------------

    def _parse_action(self, action: np.ndarray) -> tuple[int, int]:
        a = np.asarray(action)
        if a.shape != (2,) or not np.issubdtype(a.dtype, np.integer):
            raise InputError(
                f"action must be two integers (candidate index, motion index), got {action!r}"
            )
        index, motion_index = int(a[0]), int(a[1])
        if not 0 <= index < self.max_candidates:
            raise InputError(f"candidate index {index} is out of range [0, {self.max_candidates})")
        if not 0 <= motion_index < len(MOTIONS):
            raise InputError(f"motion index {motion_index} is out of range [0, {len(MOTIONS)})")
        return index, motion_index

    def _react(self, object_id: str, motion: str, was_holding: bool) -> Feedback:
        assert self._partner is not None
        held = toy(object_id)
        return self._partner.react(
            held.category,
            motion,
            was_holding,
            tuple(self._motions_done),
            toy_attributes(held, self._partner.lexicon),
        )

    def _lay_out(self, group: str) -> None:
        self.scene.lay_out(group, self.np_random)
        self._group = group
        self._observe()

    @property
    def _candidates(self) -> tuple[Candidate, ...]:
        return () if self._look is None else self._look.candidates

    @property
    def _features(self) -> np.ndarray:
        if self._look is None:
            return np.zeros((0, self.feature_dim), dtype=np.int64)
        return self._look.features

    def _observe(self) -> None:
        """Look at the desk (docs/world.md, "Head camera"): the head's pose and the light are
        drawn anew at every look; only when the desk changed since the last look (a toy taken,
        a new layout, :meth:`Scene.view_key`) is it rendered, segmented and its candidates'
        features computed. On an unchanged desk the frame is the last render seen from the new
        view (:meth:`Camera.rejitter`) and the candidates and features are those of that render.
        """
        view = self.scene.camera.config.draw(self.np_random)
        key = self.scene.view_key()
        if self._look is not None and self._look.key == key:
            self._frame, self._unseen_view = None, view  # made when asked for (:attr:`frame`)
            return
        look = self._looks.pop((key, view), None)
        if look is None:
            look = self._perceive(key, view)
            if len(self._looks) >= _LOOKS_KEPT:
                del self._looks[next(iter(self._looks))]
        self._looks[key, view] = look
        self._look, self._frame, self._unseen_view = look, look.frame, None

    def _perceive(self, key: tuple[object, ...], view: View) -> _Look:
        """Render the desk from ``view``, segment it, compute every candidate's features.

        A toy partly hidden behind another can fall apart into two regions; when that makes
        more regions than ``max_candidates`` (a full desk's toys), the smallest are fragments
        and are left out (the others keep their left-to-right order).
        """
        frame = self.scene.camera.render_view(view)
        candidates = self.segmenter.segment(frame)
        if len(candidates) > self.max_candidates:
            areas = np.array([c.mask.sum() for c in candidates])
            keep = np.sort(np.argsort(-areas, kind="stable")[: self.max_candidates])
            candidates = [candidates[i] for i in keep]
        crops = [c.crop for c in candidates]
        features = (
            self.extractor.transform(crops)
            if crops
            else np.zeros((0, self.feature_dim), dtype=np.int64)
        )
        ids = tuple(self.scene.nearest_on_desk(c.centroid) for c in candidates)
        return _Look(key, frame, tuple(candidates), features, ids)

    def _candidate_ids(self) -> tuple[str, ...]:
        return () if self._look is None else self._look.ids

    def _observation(self) -> dict[str, Any]:
        n, d = self.max_candidates, self.feature_dim
        candidates = np.zeros((n, d), dtype=np.int64)
        candidates[: len(self._features)] = self._features
        mask = np.zeros(n, dtype=np.int8)
        mask[: len(self._features)] = 1
        return {
            "candidates": candidates,
            "mask": mask,
            "held": self._held_features.copy(),
            "holding": int(self.scene.held is not None),
        }

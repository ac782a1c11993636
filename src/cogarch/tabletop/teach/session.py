"""The teaching loop: the robot acts, a person answers, the robot learns after each episode.

The experiment's protocol (paper §4.1, Fig. 7B) with a person as the partner. Each step the
robot decides with its current policy (:func:`~cogarch.tabletop.experiment.protocol.decide`, Fig.
5B) and acts in the simulated world; the person sees the camera image with the chosen toy, the
motion and what the robot says about it, and answers with a reward (+1 / 0 / −1, typed as in the
paper) and zero or more utterances. The answer is recorded at once
(:mod:`cogarch.tabletop.teach.store`), the reward is what the robot senses as ``w^R`` and learns
from (Eq. 6), and the robot infers ``ẑ_t`` and predicts ``z̄_{t+1}``
(:func:`~cogarch.tabletop.experiment.protocol.predict_next`). After ``steps_per_episode`` steps it
learns the episode online (Algorithm 1) and says what it now knows
(:mod:`cogarch.tabletop.teach.knowledge`). When it picks up a toy whose object concept is uncertain
it asks its question (:attr:`Session.question`, "kore ha nani?" in Japanese, "what is this?" in
English); the answer is an utterance like any other. The person speaks the session's
``language``; the robot's vocabulary is that language's lexicon.

Resume. The world is deterministic given the seed and the actions, and so is the robot given its
saved state and what it heard, so a session is rebuilt from the database: the world replays
every recorded action, the robot is loaded as saved after its last learnt episode (``model/``),
and the steps after that are replayed through the same loop (each decision checked against the
record). The session then continues from the last answered step, as if never stopped.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from cogarch.agent import IntegratedModel
from cogarch.errors import InputError, ModelFileError
from cogarch.experience import Episode
from cogarch.results_schema import write_results
from cogarch.tabletop.experiment.protocol import decide, make_world, predict_next, sensed_config
from cogarch.tabletop.teach.config import TeachConfig
from cogarch.tabletop.teach.feedback import Feedback, parse_feedback
from cogarch.tabletop.teach.knowledge import StepReading, desk_categories, read_step
from cogarch.tabletop.teach.results import EpisodeReport, TeachResults
from cogarch.tabletop.teach.speech import Voice
from cogarch.tabletop.teach.store import DATABASE, StepRecord, Store
from cogarch.tabletop.world import TabletopEnv
from cogarch.tabletop.world.lexicon import lexicon
from cogarch.tabletop.world.partner_config import PartnerConfig
from cogarch.tabletop.world.sensors import StepFacts

if TYPE_CHECKING:
    from cogarch.tabletop.bags.write import BagRecorder

__all__ = ["MODEL_DIR", "Answered", "EpisodeReport", "Pending", "Session"]

#: The sensor modality that holds the reward's sign (``cogarch.tabletop.world.sensors``).
REWARD_MODALITY = "reward"
MODEL_DIR = "model"

Box = tuple[int, int, int, int]


@dataclass(frozen=True)
class Pending:
    """The step the robot has just done, waiting for the person's answer.

    ``frame`` and ``box``: the camera image the robot chose from and the chosen toy's box in it
    (for a motion, the image of when the held toy was picked up). ``features``: ``w^O_t``;
    ``trajectory``: what the arm's encoders recorded (the motion sensed).
    """

    episode: int
    step: int
    action: tuple[int, int]
    object_id: str
    category: str
    motion: str
    was_holding: bool
    features: np.ndarray
    trajectory: np.ndarray
    frame: np.ndarray | None
    box: Box | None
    reading: StepReading
    asked: bool
    shown_at: float


@dataclass(frozen=True)
class Answered:
    """The outcome of an answer: the step recorded, the words the robot did not know, and the
    episode's report when the answer completed an episode."""

    record: StepRecord
    unknown: tuple[str, ...]
    report: EpisodeReport | None


@dataclass
class _Buffer:
    """The current episode's steps, as the robot will learn them."""

    rows: dict[str, list[np.ndarray]] = field(default_factory=dict)
    heard: list[tuple[str, ...]] = field(default_factory=list)
    rewards: list[float] = field(default_factory=list)
    questions: int = 0
    unknown: dict[str, None] = field(default_factory=dict)

    def episode(self) -> Episode:
        observations = {m: np.stack(r) for m, r in self.rows.items()}
        return Episode(observations, self.heard, np.asarray(self.rewards))


Progress = Callable[[str], None]


def _silent(message: str) -> None:
    del message


class Session:
    """A teaching session in a run directory; build it with :meth:`start`."""

    def __init__(
        self,
        out_dir: Path,
        store: Store,
        env: TabletopEnv,
        model: IntegratedModel,
        voice: Voice | None,
    ) -> None:
        self.out = out_dir
        self.store = store
        self.config = store.config
        self.lexicon = lexicon(self.config.language)
        """The person's language: the robot's words, its question, the page's hints."""
        self.env = env
        self.model = model
        self.voice = voice
        self.reports: list[EpisodeReport] = []
        self.episode = 0
        self._buffer = _Buffer()
        self._obs, _ = env.reset(seed=self.config.seed)
        self._z_bar = model.next_concept(None)
        self._held: tuple[np.ndarray | None, Box | None] = (None, None)
        self._replaying = False
        self.recorder: BagRecorder | None = None  # --record-bag: the session as a ROS bag
        self.pending: Pending

    @property
    def question(self) -> str:
        """What the robot asks about a toy it cannot place, in the person's language."""
        return self.lexicon.question

    # ------------------------------------------------------------------ building
    @classmethod
    def start(
        cls,
        out_dir: str | Path,
        settings: Mapping[str, Any] | None = None,
        resume: bool = False,
        voice: bool = False,
        progress: Progress = _silent,
        record_bag: str | Path | None = None,
    ) -> Session:
        """Start a session in ``out_dir``, or with ``resume`` continue the one it holds.

        ``settings`` are :class:`TeachConfig` fields; on resume they must agree with the
        session's own (an InputError names the first that does not). ``record_bag``: record
        the new session as a ROS bag there (:mod:`cogarch.tabletop.bags.write`).
        """
        out = Path(out_dir)
        if record_bag is not None and resume:
            raise InputError("--record-bag records a session from its start; not with --resume")
        settings = dict(settings or {})
        if resume:
            store = Store.open(out)
            stored = store.config.to_dict()
            for key, value in settings.items():
                if TeachConfig.from_dict({**stored, key: value}) != store.config:
                    store.close()
                    raise InputError(
                        f"{out} was taught with {key} = {stored.get(key)!r}, not {value!r}; "
                        "resume without it or use a new --out"
                    )
        else:
            store = Store.create(out, TeachConfig.from_dict(settings))
        config = store.config
        speaker = Voice(out, lexicon(config.language).voice) if voice else None
        progress("building the world")
        partner = PartnerConfig(language=config.language)
        env = make_world(config.seed, config.agent, partner, render_mode="rgb_array")
        model_dir = out / MODEL_DIR
        if resume and model_dir.is_dir():
            model = IntegratedModel.load(model_dir)
        else:
            agent = sensed_config(config.agent, env)  # with the arm's motor repertoire
            words = lexicon(config.language).words
            model = IntegratedModel(words, agent, random_state=config.seed)
        session = cls(out, store, env, model, speaker)
        if record_bag is not None:
            from cogarch.tabletop.bags.write import BagRecorder

            session.recorder = BagRecorder(record_bag, env, model.config)
        records = store.steps()
        if records:
            progress(f"replaying {len(records)} recorded steps")
        session._replay(records)
        session._announce()
        return session

    def _replay(self, records: list[StepRecord]) -> None:
        """Bring world and robot to where the records end (see the module docstring)."""
        n = self.config.steps_per_episode
        learnt = len(self.model.episodes_)
        if learnt * n > len(records):
            raise ModelFileError(
                f"{self.out / MODEL_DIR} learnt {learnt} episodes, but {self.out / DATABASE} "
                f"records only {len(records)} steps"
            )
        for record in records[: learnt * n]:  # the saved robot has learnt these: world only
            self._act(record.action)
        self.episode = learnt
        self.reports = [
            EpisodeReport.from_dict(r, f"{self.out / DATABASE}: episode {i + 1}")
            for i, (_, r) in enumerate(self.store.episodes()[:learnt])
        ]
        self._begin_step()
        self._replaying = True  # what the robot says while replaying was said before
        try:
            for record in records[learnt * n :]:
                p = self.pending
                if (p.action, p.object_id) != (record.action, record.object_id):
                    raise ModelFileError(
                        f"{self.out}: the session did not replay (episode {record.episode + 1} "
                        f"step {record.step + 1} was {record.action}, the robot now chose "
                        f"{p.action})"
                    )
                feedback = Feedback(record.reward, record.utterances)
                self._take(record, feedback)
        finally:
            self._replaying = False

    # ------------------------------------------------------------------ the loop
    def _act(self, action: tuple[int, int]) -> tuple[dict[str, Any], dict[str, Any], np.ndarray]:
        """Do ``action`` in the world; the observation it was chosen from, the world's info and
        the features of the toy acted on (``w^O_t``)."""
        before = self._obs
        if before["holding"]:
            features = before["held"].copy()
        else:
            features = before["candidates"][action[0]].copy()
            self._held = (self.env.render(), self.env.candidate_boxes[action[0]])
        if self.recorder is None:
            self._obs, _, _, _, info = self.env.step(np.asarray(action, dtype=np.int64))
        else:
            self._obs, _, _, _, info = self.recorder.act(self.env, action, self.episode)
        return before, info, features

    def _begin_step(self) -> None:
        """Decide and act; what the robot makes of it is the pending step."""
        action = decide(self.model, self._z_bar, self._obs)
        before, info, features = self._act(action)
        was_holding = bool(before["holding"])
        sensed = self.env.sense(
            StepFacts(
                info["object_id"], info["motion"], 0.0, features, was_holding, info["trajectory"]
            )
        )
        sensed.pop(REWARD_MODALITY, None)  # the person has not answered yet
        reading = read_step(self.model, sensed)
        asked = not was_holding and reading.object_entropy > self.config.ask_entropy
        frame, box = self._held
        step = len(self._buffer.rewards)
        self.pending = Pending(
            self.episode,
            step,
            (int(action[0]), int(action[1])),
            info["object_id"],
            info["category"],
            info["motion"],
            was_holding,
            features,
            info["trajectory"],
            frame,
            box,
            reading,
            asked,
            time.time(),
        )

    def answer(self, reward: object, utterances: object) -> Answered:
        """The person's answer to the pending step (checked: a FeedbackError says what is
        wrong and nothing changes); recorded at once, then the robot goes on."""
        feedback = parse_feedback(reward, utterances, self.model.vocabulary)
        p = self.pending
        record = StepRecord(
            p.episode,
            p.step,
            p.action,
            p.object_id,
            p.category,
            p.motion,
            p.was_holding,
            self.env.sense(
                StepFacts(
                    p.object_id,
                    p.motion,
                    float(feedback.reward),
                    p.features,
                    p.was_holding,
                    p.trajectory,
                )
            ),
            feedback.reward,
            feedback.utterances,
            p.asked,
            p.shown_at,
            time.time(),
        )
        self.store.record_step(record)
        if self.recorder is not None:
            self.recorder.heard(feedback.reward, [" ".join(u.words) for u in feedback.utterances])
        outcome = self._take(record, feedback)
        self._announce()
        return outcome

    def _announce(self) -> None:
        """Speak the pending step's question, if the robot asks one (with a voice)."""
        p = self.pending
        if p.asked and self.voice is not None:
            self.voice.say(self.question, f"e{p.episode + 1:03d}_s{p.step + 1:03d}_question")

    def _take(self, record: StepRecord, feedback: Feedback) -> Answered:
        """Everything after the record: the robot hears, infers, learns at the episode's end."""
        buffer = self._buffer
        observations = record.observations
        for modality, row in observations.items():
            buffer.rows.setdefault(modality, []).append(row)
        buffer.heard.append(feedback.heard)
        buffer.rewards.append(float(feedback.reward))
        buffer.questions += int(record.asked)
        buffer.unknown.update(dict.fromkeys(feedback.unknown))
        report = None
        if len(buffer.rewards) == self.config.steps_per_episode:
            report = self._learn(observations)
            self._z_bar = self.model.next_concept(None)  # an episode starts without ẑ_0
        else:
            self._z_bar = predict_next(self.model, observations, feedback.heard)
        self._begin_step()
        return Answered(record, feedback.unknown, report)

    def _learn(self, last: dict[str, np.ndarray]) -> EpisodeReport:
        """Algorithm 1 on the episode, then what the robot now knows; saved before going on."""
        buffer = self._buffer
        start = time.perf_counter()
        self.model.learn_episode(buffer.episode())
        learn_s = time.perf_counter() - start
        reading = read_step(self.model, last)
        desk = desk_categories(self.model, self._obs["candidates"][self._obs["mask"] == 1])
        report = EpisodeReport(
            self.episode + 1,
            float(sum(buffer.rewards)),
            buffer.questions,
            list(buffer.unknown),
            learn_s,
            reading.sentence,
            reading.confidence,
            desk,
        )
        self.reports.append(report)
        self.store.record_episode(self.episode, learn_s, report.to_dict())
        self.model.save(self.out / MODEL_DIR)
        self._write_results()
        if report.sentence is not None and self.voice is not None and not self._replaying:
            self.voice.say(report.sentence, f"e{self.episode + 1:03d}_learnt")
        self.episode += 1
        self._buffer = _Buffer()
        return report

    # ------------------------------------------------------------------ reporting
    @property
    def episode_reward(self) -> float:
        """The rewards given so far in the current episode."""
        return float(sum(self._buffer.rewards))

    def results(self) -> TeachResults:
        """``results.json`` of the session (kind ``teach``)."""
        return TeachResults(config=self.config.to_dict(), episodes=list(self.reports))

    def _write_results(self) -> None:
        write_results(self.results(), self.out)

    def close(self) -> None:
        """Wait for the voice, close the world and the database."""
        if self.voice is not None:
            self.voice.close()
        if self.recorder is not None:
            self.recorder.close()
        self.env.close()
        self.store.close()

"""The paper's experiment (paper §4): online learning, test episode, evaluation.

1. ``episodes`` × ``steps`` steps on data1 / data2 (desk protocol of the world); after each
   episode the robot learns it (Algorithm 1, online rule) and a checkpoint is written.
2. An extra episode on the test group with the learnt model, action selection only.
3. Models 1 and 2 (with and without the BHMM) learnt offline on all training steps, for the
   evaluations of Table 2, Figs. 10–13.
4. Instruction following on the test toys by planning (§6), against the policy alone.

A killed run resumes from its last checkpoint: the model is loaded and the world is brought back
to the same state by replaying the recorded actions (the world is deterministic given its seed),
so a resumed run ends with the same ``results.json`` as an uninterrupted one, but for timings.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np

from cogarch.agent import AgentConfig, IntegratedModel
from cogarch.config import bounded, check, from_mapping, to_mapping
from cogarch.errors import ConfigError, InputError, ModelFileError
from cogarch.experience import Episode
from cogarch.persistence import load_directory, save_directory
from cogarch.results_schema import write_results
from cogarch.tabletop.agent import AGENT, onto_agent, reading
from cogarch.tabletop.experiment import evaluate
from cogarch.tabletop.experiment.instructions import evaluate_instructions
from cogarch.tabletop.experiment.report import write_report
from cogarch.tabletop.experiment.results import (
    ConceptSpaceByModel,
    ExperimentResults,
    ExperimentTiming,
    LogLikelihoodByModel,
    UnderstandingByModel,
)
from cogarch.tabletop.world import TabletopEnv
from cogarch.tabletop.world.lexicon import instruction_sentences, lexicon, parse, table2_sentences
from cogarch.tabletop.world.partner_config import PartnerConfig
from cogarch.tabletop.world.recognizer import vocabulary

_CHECKPOINT = "Checkpoint"
_EPISODE_LOG = "EpisodeLog"

#: ``progress(event, **details)``: events ``episode`` (index, total), ``step``, ``phase`` (name).
Progress = Callable[..., None]


def _silent(event: str, **details: Any) -> None:
    del event, details


@dataclass(frozen=True)
class ExperimentConfig:
    """The protocol's settings (§4.1: 10 episodes of 50 steps); ``agent`` holds the model's,
    ``partner`` the simulated partner's (how it speaks, how the robot hears it). The robot reads
    the partner's language: the agent's tokenizer follows it
    (:func:`~cogarch.tabletop.agent.reading`).

    ``instruction_layouts`` desk layouts of the test toys, each trial at most
    ``instruction_steps`` steps, evaluate instruction following after the test episode
    (:func:`cogarch.tabletop.experiment.instructions.evaluate_instructions`; 0 layouts: none).
    """

    seed: int = bounded(0, low=0)
    episodes: int = bounded(10, low=1)
    steps: int = bounded(50, low=2)
    agent: AgentConfig = field(default_factory=lambda: AGENT)
    partner: PartnerConfig = field(default_factory=PartnerConfig)
    instruction_layouts: int = bounded(3, low=0)
    instruction_steps: int = bounded(6, low=1)

    def __post_init__(self) -> None:
        check(self)
        object.__setattr__(self, "agent", reading(self.agent, self.partner.language))

    def to_dict(self) -> dict[str, Any]:
        return to_mapping(self)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> ExperimentConfig:
        """Build from a mapping (``agent`` and ``partner`` mappings too); a bad key is a
        ConfigError. ``agent`` holds changes to the tabletop robot (:data:`AGENT`), merged as
        every configuration file is (:func:`~cogarch.agent_config.merge_agent`)."""
        return from_mapping(cls, onto_agent(data))


@dataclass
class EpisodeLog:
    """One episode as it happened: the robot's record, the actions and the ground truth."""

    episode: Episode
    actions: list[tuple[int, int]]
    truth: dict[str, list[str]]  # the true category of each concept at each step
    decision_ms: list[float]
    was_holding: list[bool]  # whether a toy was in the hand before each step (Fig. 7B)

    def to_state(self, prefix: str) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
        meta, arrays = self.episode.to_state(prefix)
        meta = {
            **meta,
            "truth": self.truth,
            "decision_ms": self.decision_ms,
            "was_holding": self.was_holding,
        }
        arrays[f"{prefix}actions"] = np.asarray(self.actions, dtype=np.int64).reshape(-1, 2)
        return meta, arrays

    @classmethod
    def from_state(cls, meta: dict[str, Any], arrays: dict[str, np.ndarray], prefix: str):
        episode = Episode.from_state(meta, arrays, prefix)
        actions = [tuple(int(v) for v in a) for a in arrays[f"{prefix}actions"]]
        truth = {c: list(v) for c, v in meta["truth"].items()}
        was_holding = [bool(h) for h in meta["was_holding"]]
        return cls(episode, actions, truth, list(meta["decision_ms"]), was_holding)


def make_world(
    seed: int,
    config: AgentConfig | None = None,
    partner: PartnerConfig | None = None,
    render_mode: str | None = None,
) -> TabletopEnv:
    """The simulated world of the experiment, its feature codebook learnt with ``seed``, with a
    sensor for every modality the agent's concepts read (but the words, which come from
    speech) and the partner ``partner``; ``render_mode="rgb_array"`` keeps the head camera's
    image (for a person)."""
    config = AGENT if config is None else config
    sensors = tuple(config.sensor_modalities())
    return TabletopEnv(random_state=seed, sensors=sensors, partner=partner, render_mode=render_mode)


def decide(model: IntegratedModel, z_bar: np.ndarray, obs: dict[str, Any]) -> tuple[int, int]:
    """Fig. 5B on the world's observation: the object on the desk or the motion to do next."""
    holding = bool(obs["holding"])
    candidates = obs["candidates"][obs["mask"] == 1]
    return model.act(z_bar, None if holding else candidates, holding)


def observe_step(
    model: IntegratedModel,
    observations: dict[str, np.ndarray],
    utterances: tuple[str, ...],
    previous: np.ndarray | None = None,
) -> tuple[np.ndarray | None, np.ndarray]:
    """``(ẑ_t, z̄_{t+1})``: infer ``ẑ_t`` from the step's observations and speech (Eq. 3;
    ``previous``, ``ẑ_{t−1}``, for the temporal module's prior), then the policy's prediction
    (Eq. 4); no state and a uniform prediction while nothing is learnt."""
    if not model.is_fitted:
        return None, model.next_concept(None)
    z_hat = model.state(observations, utterances, previous=previous)
    return z_hat, model.next_concept(z_hat)


def predict_next(
    model: IntegratedModel, observations: dict[str, np.ndarray], utterances: tuple[str, ...]
) -> np.ndarray:
    """``z̄_{t+1}`` of :func:`observe_step` (a step on its own, no step before it)."""
    return observe_step(model, observations, utterances)[1]


def sensed_config(config: AgentConfig, env: TabletopEnv) -> AgentConfig:
    """``config`` with the noise-free rows of the world's labelled sensors: for the motion, the
    joint histogram of each of the arm's motor programs (the robot knows its own repertoire),
    with which the agent reads a motion off a predicted histogram (Eq. 1,
    :func:`cogarch.inference.label_distribution`)."""
    rows = {}
    for modality, (labels, values) in env.label_rows().items():
        if tuple(config.labels.get(modality, ())) != labels:
            raise ConfigError(
                f"labels.{modality}: the world's {modality} sensor stands for "
                f"{', '.join(labels)}, in that order"
            )
        rows[modality] = values.tolist()
    return config.with_changes({"label_rows": rows}) if rows else config


def run_episode(
    env: TabletopEnv,
    model: IntegratedModel,
    steps: int,
    obs: dict[str, Any],
    progress: Progress = _silent,
) -> tuple[EpisodeLog, dict[str, Any]]:
    """Fig. 7B for ``steps`` steps: decide, act, hear the partner, infer ``ẑ_t``, predict."""
    rows: dict[str, list[np.ndarray]] = {}
    rewards, utterances = [], []
    truth: dict[str, list[str]] = {}
    actions: list[tuple[int, int]] = []
    decision_ms: list[float] = []
    was_holding: list[bool] = []
    z_bar = model.next_concept(None)
    z_hat: np.ndarray | None = None  # ẑ_{t−1}, the temporal module's context
    for _ in range(steps):
        start = time.perf_counter()
        action = decide(model, z_bar, obs)
        decision_ms.append((time.perf_counter() - start) * 1e3)
        obs, reward, _, _, info = env.step(np.asarray(action, dtype=np.int64))
        for modality, row in info["observations"].items():
            rows.setdefault(modality, []).append(row)
        rewards.append(float(reward))
        utterances.append(tuple(info["utterances"]))
        for concept, label in info["truth"].items():
            truth.setdefault(concept, []).append(label)
        actions.append((int(action[0]), int(action[1])))
        was_holding.append(bool(info["was_holding"]))
        start = time.perf_counter()
        z_hat, z_bar = observe_step(model, info["observations"], info["utterances"], z_hat)
        decision_ms[-1] += (time.perf_counter() - start) * 1e3
        progress("step")
    episode = Episode({m: np.stack(r) for m, r in rows.items()}, utterances, rewards)
    return EpisodeLog(episode, actions, truth, decision_ms, was_holding), obs


def _replay(env: TabletopEnv, logs: list[EpisodeLog]) -> dict[str, Any]:
    """Bring the world back to where the logged run left it, by replaying its actions."""
    obs = None
    for log in logs:
        for action, reward in zip(log.actions, log.episode.reward, strict=True):
            obs, got, *_ = env.step(np.asarray(action, dtype=np.int64))
            if got != reward:
                raise ModelFileError(
                    "the world did not replay the checkpointed run (reward differs)"
                )
    assert obs is not None
    return obs


class Experiment:
    """One run of the protocol in ``out_dir`` (checkpoints, model, results, report)."""

    def __init__(
        self,
        out_dir: str | Path,
        config: ExperimentConfig | None = None,
        record_bag: str | Path | None = None,
    ) -> None:
        self.out = Path(out_dir)
        self.config = ExperimentConfig() if config is None else config
        #: Record the learning episodes as a ROS bag there (:mod:`cogarch.tabletop.bags.write`).
        self.record_bag = record_bag
        self.lexicon = lexicon(self.config.partner.language)
        """The partner's language: Table 2, the judge of generation, the instructions."""
        self.vocabulary = vocabulary(self.lexicon)
        """The robot's words: what its recogniser can hear of the partner."""

    @property
    def checkpoint_dir(self) -> Path:
        return self.out / "checkpoints"

    def _save_checkpoint(self, model: IntegratedModel, logs: list[EpisodeLog], learn_s: list):
        meta: dict[str, Any] = {"config": self.config.to_dict(), "learn_s": learn_s, "logs": []}
        arrays: dict[str, np.ndarray] = {}
        for i, log in enumerate(logs):
            m, a = log.to_state(f"e{i}_")
            meta["logs"].append(m)
            arrays.update(a)
        path = self.checkpoint_dir / f"episode_{len(logs):03d}"
        save_directory(path, _CHECKPOINT, meta, arrays, {"model": model.save})

    def checkpoints(self) -> list[Path]:
        """The per-episode checkpoints written so far, oldest first."""
        if not self.checkpoint_dir.is_dir():
            return []
        return sorted(p for p in self.checkpoint_dir.glob("episode_*") if p.is_dir())

    def _latest_checkpoint(self) -> tuple[IntegratedModel, list[EpisodeLog], list] | None:
        done = self.checkpoints()
        if not done:
            return None
        meta, arrays = load_directory(done[-1], _CHECKPOINT)
        try:
            config = ExperimentConfig.from_dict(meta["config"])
            logs = [EpisodeLog.from_state(m, arrays, f"e{i}_") for i, m in enumerate(meta["logs"])]
            learn_s = [float(s) for s in meta["learn_s"]]
        except (KeyError, TypeError) as exc:  # a ValueError names its problem already
            raise ModelFileError(f"{done[-1]}: corrupt checkpoint ({exc!r})") from exc
        if config != self.config:
            raise InputError(
                f"{done[-1]} was written with another configuration; resume with the same "
                "--seed/--episodes/--steps/--agent/--partner or use a new --out"
            )
        return IntegratedModel.load(done[-1] / "model"), logs, learn_s

    def run(self, resume: bool = False, progress: Progress = _silent) -> dict[str, Any]:
        """Run (or resume) the whole protocol; returns the results dictionary."""
        cfg = self.config
        if not resume and (self.checkpoint_dir.exists() or (self.out / "results.json").exists()):
            raise InputError(f"{self.out} already holds a run; use --resume or another --out")
        if resume and self.record_bag is not None:
            raise InputError("--record-bag records a run from its start; not with --resume")
        t0 = time.perf_counter()
        # Before the world is built (seconds of rendering): a checkpoint of another
        # configuration must fail at once.
        state = self._latest_checkpoint() if resume else None
        progress("phase", name="world")
        env = make_world(cfg.seed, cfg.agent, cfg.partner)
        agent = sensed_config(cfg.agent, env)
        obs, _ = env.reset(seed=cfg.seed)
        if state is None:
            model = IntegratedModel(self.vocabulary, agent, random_state=cfg.seed)
            logs: list[EpisodeLog] = []
            learn_s: list[float] = []
        else:
            model, logs, learn_s = state
            obs = _replay(env, logs)
        recorder = None
        if self.record_bag is not None:
            from cogarch.tabletop.bags.write import BagRecorder

            recorder = BagRecorder(self.record_bag, env, agent)
        for e in range(len(logs), cfg.episodes):
            progress("episode", index=e, total=cfg.episodes)
            world = env if recorder is None else recorder.world(env, e)
            log, obs = run_episode(world, model, cfg.steps, obs, progress)
            start = time.perf_counter()
            progress("phase", name=f"learning episode {e + 1}")
            model.learn_episode(log.episode)
            learn_s.append(time.perf_counter() - start)
            logs.append(log)
            self._save_checkpoint(model, logs, learn_s)
        if recorder is not None:
            recorder.close()
        progress("phase", name="test episode")
        obs, _ = env.reset(options={"group": "test"})
        test_log, _ = run_episode(env, model, cfg.steps, obs, progress)
        evaluations, offline = self._evaluate(model, agent, logs, test_log, progress)
        instructions_start = time.perf_counter()
        instructions = None
        if cfg.instruction_layouts:  # after _evaluate, which names the object categories
            progress("phase", name="instructions")
            layouts = range(cfg.instruction_layouts)
            sentences = instruction_sentences(self.lexicon)
            instructions = evaluate_instructions(
                env, model, layouts, cfg.instruction_steps, sentences
            )
        instructions_s = time.perf_counter() - instructions_start
        env.close()
        timing = ExperimentTiming(
            total_s=time.perf_counter() - t0,
            learn_s_per_episode=learn_s,
            decision_ms_median=float(
                np.median([d for log in [*logs, test_log] for d in log.decision_ms])
            ),
            instructions_s=instructions_s,
        )
        results = ExperimentResults(**evaluations, instructions=instructions, timing=timing)
        return self._write(model, offline, test_log, results)

    def _evaluate(
        self,
        model: IntegratedModel,
        agent: AgentConfig,
        logs: list[EpisodeLog],
        test_log: EpisodeLog,
        progress: Progress,
    ) -> tuple[dict[str, Any], dict[str, IntegratedModel]]:
        """Every evaluation of the paper, as the fields of :class:`ExperimentResults` but for the
        instructions and the timing; also returns the offline models 1 and 2 (``agent``: the
        robot's configuration, with and without the BHMM)."""
        cfg = self.config
        train_truth = {c: [label for log in logs for label in log.truth[c]] for c in logs[0].truth}
        test_truth = test_log.truth
        test_post = model.categorize(test_log.episode)
        table1, names = evaluate.table1(
            model, model.learnt_posteriors(), train_truth, test_post, test_truth
        )
        evaluate.name_unlabelled(model, names)
        object_accuracy = None
        if "object" in names:
            splits = {
                "train": (
                    [log.episode for log in logs],
                    model.learnt_posteriors()["object"],
                    train_truth["object"],
                    [h for log in logs for h in log.was_holding],
                ),
                "test": (
                    [test_log.episode],
                    test_post["object"],
                    test_truth["object"],
                    test_log.was_holding,
                ),
            }
            object_accuracy = evaluate.object_accuracy(model, splits, names["object"])
        motion_accuracy = None
        if "motion" in names and agent.action.take_motion is not None:
            motion_splits = {
                "train": (
                    model.learnt_posteriors()["motion"],
                    train_truth["motion"],
                    [h for log in logs for h in log.was_holding],
                ),
                "test": (test_post["motion"], test_truth["motion"], test_log.was_holding),
            }
            motion_accuracy = evaluate.motion_accuracy(
                motion_splits, names["motion"], agent.action.take_motion
            )
        sentences = table2_sentences(self.lexicon)
        heard = {u for log in logs for step in log.episode.utterances for u in step}
        progress("phase", name="offline models")
        offline = self._fit_offline(agent, [log.episode for log in logs])
        for m in offline.values():
            posts = m.learnt_posteriors()
            evaluate.name_unlabelled(m, evaluate.concept_names(m, posts, train_truth))
        progress("phase", name="evaluation")
        model1 = offline["model1"]
        evaluations = {
            "seed": cfg.seed,
            "config": cfg.to_dict(),
            "concept_accuracy": table1,
            "object_accuracy": object_accuracy,
            "motion_accuracy": motion_accuracy,
            "n_categories_in_use": model.concepts_.n_categories_in_use_,
            "episode_rewards": [float(log.episode.reward.sum()) for log in logs],
            "test_episode_reward": float(test_log.episode.reward.sum()),
            "understanding": UnderstandingByModel(
                **{
                    k: evaluate.understanding(m, sentences, heard)
                    for k, m in {**offline, "online": model}.items()
                }
            ),
            "generation": evaluate.generation(
                model1, test_log.episode, test_log.truth, partial(parse, lexicon=self.lexicon)
            ),
            "log_likelihood": LogLikelihoodByModel(
                **{k: m.log_likelihood_ for k, m in offline.items()}
            ),
            "concept_space": ConceptSpaceByModel(
                **{k: evaluate.concept_space(m, sentences) for k, m in offline.items()}
            ),
            "bhmm_graph": evaluate.bhmm_graph(model1.language_.bhmm, model1.vocabulary.words),
        }
        return evaluations, offline

    def _fit_offline(
        self, agent: AgentConfig, episodes: Sequence[Episode]
    ) -> dict[str, IntegratedModel]:
        """Models 1 and 2 (``agent`` with and without the BHMM) learnt from scratch on
        ``episodes``, in two threads at once. Each starts from its own seed and shares nothing
        it writes to (the vocabulary is only read), and the Gibbs kernels release the GIL, so
        the models are those learnt one after the other, in about half the time on two
        cores (the top concept and the BHMM of one model run while the other's lower concepts
        sample)."""
        seed = self.config.seed + 1

        def fit(language: bool) -> IntegratedModel:
            offline_agent = agent.with_changes({"language": {"enabled": language}})
            return IntegratedModel(self.vocabulary, offline_agent, random_state=seed).fit(episodes)

        with ThreadPoolExecutor(2, thread_name_prefix="cogarch-offline") as pool:
            futures = {key: pool.submit(fit, key == "model1") for key in ("model1", "model2")}
            return {key: future.result() for key, future in futures.items()}

    def _write(
        self,
        model: IntegratedModel,
        offline: dict[str, IntegratedModel],
        test_log: EpisodeLog,
        results: ExperimentResults,
    ) -> dict[str, Any]:
        """``model/`` (the robot), ``model1/`` and ``model2/`` (offline), ``test_episode/``,
        ``results.json`` and the report; returns the results as written."""
        model.save(self.out / "model")
        for key, m in offline.items():
            m.save(self.out / key)
        meta, arrays = test_log.to_state("")
        save_directory(self.out / "test_episode", _EPISODE_LOG, meta, arrays)
        written = write_results(results, self.out)
        write_report(written, self.out)
        return written

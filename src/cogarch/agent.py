"""The integrated cognitive architecture: mMLDA + BHMM + REINFORCE on one graph (paper §2–3).

:class:`IntegratedModel` joins the concept formation (:class:`~cogarch.concepts.MultilayerMLDA`),
the language module (:class:`~cogarch.language.Language` with its BHMM, coupled to the lower
concepts by P3C / P4C) and decision making (:class:`~cogarch.policy.Reinforce`, fed the top
concept by P5). It offers the four uses of Fig. 5: categorize (A), act (B), understand (C) and
describe (D), and learns online, episode by episode, with Algorithm 1.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import asdict, dataclass, fields
from pathlib import Path
from typing import Any

import numpy as np

from cogarch.concepts import ConceptSpec, MultilayerMLDA
from cogarch.decision import choose_object, motion_distribution
from cogarch.experience import Episode
from cogarch.language import BHMM, Description, Language, Understanding, Vocabulary
from cogarch.language import describe as describe_sentences
from cogarch.language import understand as understand_sentences
from cogarch.names import MOTIONS, REWARD_SIGNS, reward_sign
from cogarch.persistence import (
    as_generator,
    generator_from_state,
    generator_state,
    load_directory,
    save_directory,
)
from cogarch.policy import Reinforce

_KIND = "IntegratedModel"


@dataclass(frozen=True)
class AgentConfig:
    """Hyperparameters of the whole architecture (paper-notes §5.6; defaults are the paper's).

    ``lower_weight``, ``word_weight`` and ``top_weight`` are the token masses ω of the lower
    sensors, of the words and of the top's inputs. paper-notes §2 reports 1000 in the author's
    configuration files and 50 or 100 in other scripts of his; we take ω = 100 for the sensors
    and 50 for the words (measured on the simulated run, see docs/tuning.md): with 1000 tokens a
    document is so sticky that Gibbs rarely leaves a bad mode, and with words as heavy as the
    sensor the motion and reward concepts split by sentence template instead of by motion.
    ``language=False`` builds the paper's model 2 (no BHMM: ``w^{wC} = w^w``). ``n_init`` is
    the number of chains each MLDA runs when it starts from scratch, keeping the most probable
    (:class:`~cogarch.concepts.MLDA`; 1 = the paper). The REINFORCE step η is unknown in the
    paper; with Eq. 6's sum over every transition of the episodes so far, η = 1 makes the reward
    rise within the 10 episodes, 0.1 barely moves it and 2 is unstable (docs/tuning.md).
    """

    n_object: int = 4
    n_motion: int = 4
    n_reward: int = 3
    n_top: int = 24
    n_bhmm_states: int = 24
    n_iter: int = 100
    n_recognition_iter: int = 20
    n_rounds: int = 5
    n_recognition_rounds: int = 2
    bhmm_iter: int = 100
    alpha: float = 1.0
    beta: float = 1.0
    lower_weight: float = 100.0
    word_weight: float = 50.0
    top_weight: float = 100.0
    learning_rate: float = 1.0
    mi_threshold: float = 0.008
    n_init: int = 4
    retain_word_mass: bool = False
    language: bool = True

    def __post_init__(self) -> None:
        """Check every field: counts positive ``int``, reals positive and finite, switches ``bool``.

        A wrong value or type (from a JSON file or a caller) is a ``ValueError`` naming the
        field here, not a failure deep inside a sampler.
        """
        for f in fields(self):
            value = getattr(self, f.name)
            if f.type == "bool" and not isinstance(value, bool | np.bool_):
                raise ValueError(f"{f.name} must be true or false, got {value!r}")
            if f.type not in ("int", "float"):
                continue
            kinds = (int, np.integer) if f.type == "int" else (int, float, np.integer, np.floating)
            if (
                isinstance(value, bool | np.bool_)
                or not isinstance(value, kinds)
                or not (np.isfinite(value) and value > 0)
            ):
                kind = "integer" if f.type == "int" else "finite number"
                raise ValueError(f"{f.name} must be a positive {kind}, got {value!r}")

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> AgentConfig:
        """Build from a mapping; unknown keys are a ``ValueError`` naming them."""
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(data) - known)
        if unknown:
            raise ValueError(f"unknown configuration keys {unknown}; known: {sorted(known)}")
        return cls(**data)

    def concepts(self) -> dict[str, ConceptSpec]:
        """The lower concepts: each its sensor modality plus the words (Fig. 4A)."""
        w, keep = (self.lower_weight, self.word_weight), self.retain_word_mass
        return {
            "object": ConceptSpec(self.n_object, ("vision", "words"), w, "words", keep),
            "motion": ConceptSpec(self.n_motion, ("motion", "words"), w, "words", keep),
            "reward": ConceptSpec(self.n_reward, ("reward", "words"), w, "words", keep),
        }


def _observations(episode: Episode, words: np.ndarray) -> dict[str, np.ndarray]:
    return {
        "vision": episode.vision,
        "motion": episode.motion_onehot,
        "reward": episode.reward_onehot,
        "words": words,
    }


class IntegratedModel:
    """The robot's mind: concepts, grammar and policy learnt together (Fig. 4, Algorithm 1).

    Parameters
    ----------
    vocabulary:
        The words the robot's speech recogniser can output (the size of the word modality).
        Words outside it are left out with a warning.
    config:
        :class:`AgentConfig`; ``config.language=False`` is model 2.
    random_state:
        Seed or generator; every module gets its own stream spawned from it, so a saved model
        continues exactly where it stopped.
    """

    def __init__(
        self,
        vocabulary: Vocabulary | Sequence[str],
        config: AgentConfig | None = None,
        random_state: int | np.random.Generator | None = None,
    ) -> None:
        self.config = AgentConfig() if config is None else config
        self.vocabulary = (
            vocabulary if isinstance(vocabulary, Vocabulary) else Vocabulary(vocabulary)
        )
        self.random_state = random_state
        self._reset(as_generator(random_state))

    def _reset(self, rng: np.random.Generator) -> None:
        c = self.config
        concepts_rng, bhmm_rng, policy_rng, self._rng = rng.spawn(4)
        self.concepts_ = MultilayerMLDA(
            c.concepts(), c.n_top, c.top_weight, c.n_rounds, c.n_iter, c.n_recognition_iter,
            c.n_recognition_rounds, c.alpha, c.beta, concepts_rng, n_init=c.n_init,
        )  # fmt: skip
        bhmm = (
            BHMM(c.n_bhmm_states, n_iter=c.bhmm_iter, random_state=bhmm_rng) if c.language else None
        )
        self.language_ = Language(self.vocabulary, bhmm, threshold=c.mi_threshold)
        self.policy_ = Reinforce(c.n_top, c.learning_rate, random_state=policy_rng)
        self.episodes_: list[Episode] = []
        self.object_names_: tuple[str, ...] | None = None

    # ------------------------------------------------------------------ learning
    @property
    def is_fitted(self) -> bool:
        """Whether at least one episode has been learnt."""
        return bool(self.episodes_)

    def learn_episode(self, episode: Episode) -> IntegratedModel:
        """Algorithm 1 on one episode with the paper's online rule, then the policy update.

        The mMLDA keeps the assignments of earlier episodes fixed and samples this episode's
        data; the BHMM is re-learnt on every utterance heard; REINFORCE then takes one step on
        the transitions of all episodes so far (Eqs. 6–7).
        """
        if not self.episodes_:
            return self.fit([episode])
        words = self.language_.learn(episode.utterances)
        self.concepts_.partial_fit(_observations(episode, words), self._couplings())
        self.episodes_.append(episode)
        self._update_policy()
        return self

    def fit(self, episodes: Sequence[Episode]) -> IntegratedModel:
        """Learning from scratch on every step of ``episodes`` at once (the evaluation models)."""
        self._reset(self._rng)
        everything = Episode.concatenate(episodes)
        words = self.language_.learn(everything.utterances)
        self.concepts_.fit(_observations(everything, words), self._couplings())
        self.episodes_ = list(episodes)
        self._update_policy()
        return self

    def _couplings(self) -> list[Language]:
        return [self.language_]

    def _update_policy(self) -> None:
        """P5 then Eqs. 6–7: ``ẑ_t`` of every step learnt so far, transitions within episodes."""
        theta = self.concepts_.top_.theta_
        states, nexts, rewards = [], [], []
        start = 0
        for episode in self.episodes_:
            stop = start + len(episode)
            states.append(theta[start : stop - 1])
            nexts.append(theta[start + 1 : stop])
            rewards.append(episode.reward[1:])
            start = stop
        if start != theta.shape[0]:
            raise ValueError(f"{start} steps recorded but the top MLDA holds {theta.shape[0]}")
        if sum(len(r) for r in rewards):
            self.policy_.update(
                np.concatenate(states), np.concatenate(nexts), np.concatenate(rewards)
            )

    # ------------------------------------------------------------------ Fig. 5A / 5B
    def categorize(self, episode: Episode) -> dict[str, np.ndarray]:
        """Posteriors of every concept and the top for each step of ``episode`` (Fig. 5A)."""
        self._check_fitted()
        words, _ = self.language_.encode(episode.utterances)
        return self.concepts_.transform(_observations(episode, words), self._couplings())

    def state(
        self, vision: np.ndarray, motion: int, reward: float, utterances: Sequence[str] = ()
    ) -> np.ndarray:
        """``ẑ_t`` (Eq. 3): the top-concept posterior of one step's observations."""
        step = Episode(np.asarray(vision)[None, :], [motion], [reward], [tuple(utterances)])
        return self.categorize(step)["top"][0]

    def next_concept(self, state: np.ndarray | None) -> np.ndarray:
        """``z̄_{t+1} = π(· | ẑ_t)`` (Eq. 4); uniform at an episode's first step (no ``ẑ_0``)."""
        if state is None or not self.is_fitted:
            return np.full(self.config.n_top, 1.0 / self.config.n_top)
        return self.policy_.policy(state)

    def act(
        self, z_bar: np.ndarray, candidates: np.ndarray | None, holding: bool
    ) -> tuple[int, int]:
        """Fig. 5B: ``(candidate index, motion index)`` for the next step.

        Holding: the motion is sampled from Eq. 1. Not holding: the object is chosen by Eq. 2
        and picked up. Before anything is learnt, and from a uniform ``z̄``, the object is
        chosen at random (paper-notes §4).
        """
        if holding:
            if not self.is_fitted:
                return 0, int(self._rng.integers(len(MOTIONS)))
            p = motion_distribution(self.concepts_, z_bar)
            return 0, int(self._rng.choice(len(MOTIONS), p=p))
        if candidates is None or len(candidates) == 0:
            raise ValueError("not holding and no candidate object on the desk")
        uniform = np.allclose(z_bar, z_bar[0])
        if not self.is_fitted or uniform:
            return int(self._rng.integers(len(candidates))), MOTIONS.index("pick_up")
        index, _ = choose_object(self.concepts_, z_bar, candidates)
        return index, MOTIONS.index("pick_up")

    # ------------------------------------------------------------------ Fig. 5C / 5D
    def understand(self, sentences: str | Sequence[str]) -> list[Understanding]:
        """Fig. 5C: object category, motion and reward sign meant by each sentence."""
        self._check_fitted()
        batch = [sentences] if isinstance(sentences, str) else list(sentences)
        return understand_sentences(self.concepts_, self.language_, batch, self.object_names_)

    def describe(self, vision: np.ndarray, motion: int, reward: float) -> Description:
        """Fig. 5D: the robot's sentence about one observation (object, motion, reward)."""
        self._check_fitted()
        sign = np.eye(len(REWARD_SIGNS))[REWARD_SIGNS.index(reward_sign(reward))]
        observation = {
            "vision": np.asarray(vision)[None, :],
            "motion": np.eye(len(MOTIONS))[[motion]],
            "reward": sign[None, :],
        }
        return describe_sentences(
            self.concepts_, self.language_, observation, random_state=self._rng
        )[0]

    def name_objects(self, names: Sequence[str]) -> None:
        """Name the object categories (for reports; the robot itself never needs names)."""
        if len(names) != self.config.n_object:
            raise ValueError(f"{len(names)} names for {self.config.n_object} object categories")
        self.object_names_ = tuple(names)

    def _check_fitted(self) -> None:
        if not self.is_fitted:
            raise ValueError("the model has learnt nothing yet; call learn_episode or fit first")

    # ------------------------------------------------------------------ persistence
    def save(self, path: str | os.PathLike[str]) -> None:
        """Save as a model directory: ``model.json`` + concepts/, language/, policy/."""
        self._check_fitted()
        meta: dict[str, Any] = {
            "config": asdict(self.config),
            "vocabulary": self.vocabulary.to_dict(),
            "object_names": None if self.object_names_ is None else list(self.object_names_),
            "rng": generator_state(self._rng),
            "episodes": [e.to_state()[0] for e in self.episodes_],
        }
        arrays = {}
        for i, episode in enumerate(self.episodes_):
            for key, value in episode.to_state()[1].items():
                arrays[f"episode{i}_{key}"] = value
        children = {
            "concepts": self.concepts_.save,
            "language": self.language_.save,
            "policy": self.policy_.save,
        }
        save_directory(path, _KIND, meta, arrays, children)

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> IntegratedModel:
        """Load a model saved by :meth:`save` (``ValueError`` for a corrupt or foreign one)."""
        meta, arrays = load_directory(path, _KIND)
        root = Path(path)
        try:
            config = AgentConfig.from_dict(meta["config"])
            model = cls(Vocabulary.from_dict(meta["vocabulary"]), config)
            model._rng = generator_from_state(meta["rng"])
            names = meta["object_names"]
            model.object_names_ = None if names is None else tuple(names)
            model.episodes_ = [
                Episode.from_state(
                    state, {k: arrays[f"episode{i}_{k}"] for k in ("vision", "motion", "reward")}
                )
                for i, state in enumerate(meta["episodes"])
            ]
        except (KeyError, TypeError) as exc:
            raise ValueError(f"{path}: corrupt IntegratedModel ({exc!r})") from exc
        model.concepts_ = MultilayerMLDA.load(root / "concepts")
        model.language_ = Language.load(root / "language")
        model.vocabulary = model.language_.vocabulary
        model.policy_ = Reinforce.load(root / "policy")
        steps = sum(len(e) for e in model.episodes_)
        if steps != model.concepts_.top_.n_docs_:
            raise ValueError(
                f"{path}: corrupt IntegratedModel ({steps} steps recorded, the concepts learnt "
                f"{model.concepts_.top_.n_docs_})"
            )
        return model

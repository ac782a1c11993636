"""The integrated cognitive architecture: mMLDA + BHMM + REINFORCE on one graph (paper §2–3).

:class:`IntegratedModel` joins the concept formation (:class:`~cogarch.concepts.MultilayerMLDA`),
the language module (:class:`~cogarch.language.Language` with its BHMM, coupled to the lower
concepts by P3C / P4C) and decision making (:class:`~cogarch.policy.Reinforce`, fed the top
concept by P5). It offers the four uses of Fig. 5: categorize (A), act (B), understand (C) and
describe (D), and learns online, episode by episode, with Algorithm 1. The temporal module of
§6 (:mod:`cogarch.temporal`: transitions between top concepts) joins the graph when configured,
and a task's planner reads its transitions (:meth:`IntegratedModel.transitions`).
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from cogarch.agent_config import AgentConfig, Credit, RefitSweeps, section_keywords
from cogarch.concepts import ConceptFactory, ConceptSpec, MultilayerMLDA, concept_model_class
from cogarch.errors import ConfigError, InputError, InternalError, ModelFileError, NotFittedError
from cogarch.experience import Episode
from cogarch.inference import (
    Description,
    Understanding,
    choose_object,
    mixture_shares,
    motion_distribution,
)
from cogarch.inference import describe as describe_sentences
from cogarch.inference import understand as understand_sentences
from cogarch.inference.understand import sentence_posteriors
from cogarch.inference.words import WordLink, category_labels, word_links
from cogarch.language import BHMM, Language, Vocabulary
from cogarch.names import TOP
from cogarch.persistence import (
    as_generator,
    generator_from_state,
    generator_state,
    load_directory,
    save_directory,
)
from cogarch.policy import Reinforce
from cogarch.temporal import Temporal, Transitions

__all__ = ["AgentConfig", "IntegratedModel"]

_KIND = "IntegratedModel"


def concept_specs(config: AgentConfig) -> dict[str, ConceptSpec]:
    """The lower concepts of a configuration as the mMLDA's specs (Fig. 4A)."""
    keep = config.language.retain_word_mass
    return {
        name: ConceptSpec(
            c.n_categories,
            tuple(c.modalities),
            tuple(c.modalities.values()),
            c.word_modality,
            keep and c.word_modality is not None,
            c.model,
            c.max_categories,
        )
        for name, c in config.concepts.items()
    }


class IntegratedModel:
    """The robot's mind: concepts, grammar and policy learnt together (Fig. 4, Algorithm 1).

    Parameters
    ----------
    vocabulary:
        The words the robot's speech recogniser can output (the size of the word modality).
        Words outside it are left out with a warning. Empty when no concept reads words.
    config:
        :class:`~cogarch.agent_config.AgentConfig`: the concepts and every module's settings;
        ``config.language.enabled = False`` is the paper's model 2.
    random_state:
        Seed or generator; every module gets its own stream spawned from it, so a saved model
        continues exactly where it stopped.
    lower_factory, top_factory:
        Optional factories of the concept models (:class:`~cogarch.concepts.MultilayerMLDA`);
        by default each concept's configured ``model`` is looked up in the registry.
    """

    def __init__(
        self,
        vocabulary: Vocabulary | Sequence[str],
        config: AgentConfig,
        random_state: int | np.random.Generator | None = None,
        *,
        lower_factory: ConceptFactory | None = None,
        top_factory: ConceptFactory | None = None,
    ) -> None:
        self.config = config
        self.vocabulary = (
            vocabulary
            if isinstance(vocabulary, Vocabulary)
            else Vocabulary(vocabulary, self.config.language.tokenizer)
        )
        if config.word_modality is not None and not len(self.vocabulary):
            raise InputError(
                f"the vocabulary is empty, but the concepts read words ({config.word_modality!r})"
            )
        self.random_state = random_state
        self.lower_factory = lower_factory
        self.top_factory = top_factory
        self._reset(as_generator(random_state))

    def _reset(self, rng: np.random.Generator) -> None:
        c = self.config
        models = [spec.model for spec in c.concepts.values()]
        for model in [*models, c.top.model] if c.top.enabled else models:
            concept_model_class(model)  # an unknown name fails now, not at the first episode
        concepts_rng, bhmm_rng, policy_rng, self._rng, self._refit_rng = rng.spawn(5)
        self.concepts_ = MultilayerMLDA(
            concept_specs(c),
            top=c.top,
            sampler=c.sampler,
            random_state=concepts_rng,
            lower_factory=self.lower_factory,
            top_factory=self.top_factory,
        )
        self.language_ = self._language(bhmm_rng)
        self.policy_: Reinforce | None = (
            Reinforce.from_config(c.top.n_slots, c.policy, policy_rng) if c.top.enabled else None
        )
        self.temporal_ = self._new_temporal()
        self.episodes_: list[Episode] = []
        self._motion_shares: list[np.ndarray] = []  # per learnt episode, :meth:`_shares`
        self.category_names_: dict[str, tuple[str, ...]] = {}

    def _new_temporal(self) -> Temporal | None:
        """The temporal module with no transition counted yet (none when not enabled)."""
        c = self.config
        return self._temporal(Transitions(c.top.n_slots, gamma=c.temporal.gamma))

    def _temporal(self, transitions: Transitions) -> Temporal | None:
        """The temporal module (§6) joined to the top concept, or none when not enabled."""
        t = self.config.temporal
        return Temporal(transitions, weight=t.prior_weight) if t.enabled else None

    def _language(self, rng: np.random.Generator) -> Language:
        """The language module: a BHMM over the concepts that hold words, or none (model 2)."""
        c, lang = self.config, self.config.language
        with_words = tuple(n for n, spec in c.concepts.items() if spec.word_modality is not None)
        bhmm = None
        if lang.enabled and with_words:
            bhmm = BHMM.from_config(lang, with_words, rng)
        return Language.from_config(self.vocabulary, lang, bhmm)

    def _require_top(self, use: str) -> None:
        """A ConfigError naming ``top.enabled`` when there is no top concept for ``use``."""
        if not self.config.top.enabled:
            raise ConfigError(
                f"top.enabled: {use} needs the top concept, and this agent has none "
                "(top.enabled = false)"
            )

    # ------------------------------------------------------------------ learning
    @property
    def is_fitted(self) -> bool:
        """Whether at least one episode has been learnt."""
        return bool(self.episodes_)

    def _observations(self, episode: Episode, words: np.ndarray | None) -> dict[str, np.ndarray]:
        """The episode's rows of every modality the concepts read (the words from speech)."""
        config = self.config
        missing = [m for m in config.sensor_modalities() if m not in episode.observations]
        if missing:
            raise InputError(
                f"the episode has no {', '.join(map(repr, missing))} observations; it records "
                f"{', '.join(episode.modalities)}"
            )
        data = {m: episode.observations[m] for m in config.sensor_modalities()}
        if config.word_modality is not None and words is not None:
            data[config.word_modality] = words
        return data

    def _words(self, episode: Episode, learn: bool) -> np.ndarray | None:
        if self.config.word_modality is None:
            return None
        if learn:
            return self.language_.learn(episode.utterances)
        return self.language_.encode(episode.utterances)[0]

    def learn_episode(self, episode: Episode) -> IntegratedModel:
        """Algorithm 1 on one episode with the paper's online rule, then the policy update.

        Every concept model keeps the assignments of earlier episodes fixed and samples this
        episode's data; REINFORCE then takes one step on the transitions of all episodes so far
        (Eqs. 6–7), when the episode records rewards and there is a top concept (without one,
        ``top.enabled = false``, the rewards are learnt by no policy: REINFORCE's state is the
        top concept). Within the first ``sampler.refit_episodes`` episodes (and, with
        ``sampler.refit_doubling``, at each doubling of them) the concepts are re-learnt
        instead (:meth:`_refit`). The first episode is learnt from scratch with
        streams spawned from the model's own, which continues: unlike :meth:`fit`, online
        learning never starts again from the seed.
        """
        if not self.episodes_:
            return self._learn_from_scratch([episode])
        if self._refits(len(self.episodes_) + 1):
            return self._refit(episode)
        data = self._observations(episode, self._words(episode, learn=True))
        self.concepts_.partial_fit(data, self._couplings([len(episode)]))
        self.episodes_.append(episode)
        self._learn_transitions([episode])
        self._update_policy()
        return self

    def _refits(self, n: int) -> bool:
        """Whether the ``n``-th episode (from 1) re-learns the concepts: within the batch start,
        or with ``sampler.refit_doubling`` at ``refit_episodes × 2^j``
        (:class:`~cogarch.agent_config.SamplerConfig`)."""
        sampler = self.config.sampler
        first = sampler.refit_episodes
        if n <= first:
            return True
        if not sampler.refit_doubling or first == 0 or n % first:
            return False
        times = n // first
        return times & (times - 1) == 0  # a power of two

    def _refit(self, episode: Episode) -> IntegratedModel:
        """o-LDA's batch initialisation (Canini, Shi & Griffiths 2009) for the concepts
        (:class:`~cogarch.agent_config.SamplerConfig`): the mMLDA re-learnt from scratch on
        every step so far, ``episode`` included, with its ``n_init`` chains; its new posteriors
        give the temporal module's counts and the policy's, which is re-learnt from its start
        as the online rule would have learnt it on them (one REINFORCE step after each episode,
        on the episodes up to it). The language module keeps its own rule
        (``language.refit_episodes``); the episode's utterances join it as online.

        With ``sampler.refit_sweeps = "scaled"`` (:class:`~cogarch.agent_config.RefitSweeps`)
        every chain and round sweeps ``ceil(n_iter × s / S)`` times, ``s`` the episode's steps
        and ``S`` all steps so far, so that the re-learning costs what learning the first
        episode did instead of growing with the steps; ``"warm"`` sweeps as many times one
        chain per concept started at the posteriors learnt so far (uniform rows for the
        episode's steps).

        The mMLDA's streams come from a seed drawn from the model's refit stream, which is
        saved with the model, so that a loaded model refits as the one saved would have.
        """
        words = self._words(episode, learn=True)
        episodes = [*self.episodes_, episode]
        everything = Episode.concatenate(episodes)
        data = self._observations(everything, None if words is None else self.language_.bags_)
        self.concepts_.random_state = int(self._refit_rng.integers(2**63))
        self.temporal_ = self._new_temporal()
        sampler = self.config.sampler
        n_iter, start = None, None
        if sampler.refit_sweeps is not RefitSweeps.FULL:
            n_iter = max(1, math.ceil(sampler.n_iter * len(episode) / len(everything)))
        if sampler.refit_sweeps is RefitSweeps.WARM:
            start = {
                name: np.vstack([rows, np.ones((len(episode), rows.shape[1]))])
                for name, rows in self.concepts_.posteriors().items()
            }
        self.concepts_.fit(data, self._couplings([len(e) for e in episodes]), n_iter, start)
        self.episodes_ = episodes
        self._learn_transitions(episodes)
        if self.policy_ is not None:
            self.policy_.reinitialise()
            for n in range(1, len(episodes) + 1):
                self._update_policy(n)
        return self

    def fit(self, episodes: Sequence[Episode]) -> IntegratedModel:
        """Learning from scratch on every step of ``episodes`` at once (the evaluation models).

        With an int ``random_state`` every call starts from that seed, as scikit-learn's
        estimators do: the same episodes give the same model, whatever was learnt before. A
        generator (or ``None``) is drawn on, so each call continues its stream.
        """
        if isinstance(self.random_state, int | np.integer):
            self._reset(as_generator(self.random_state))  # the constructor's streams again
        return self._learn_from_scratch(episodes)

    def _learn_from_scratch(self, episodes: Sequence[Episode]) -> IntegratedModel:
        """Every module built anew from streams spawned from the model's stream, then Algorithm 1
        on every step of ``episodes`` and the policy update."""
        self._reset(self._rng)
        everything = Episode.concatenate(episodes)
        data = self._observations(everything, self._words(everything, learn=True))
        self.concepts_.fit(data, self._couplings([len(e) for e in episodes]))
        self.episodes_ = list(episodes)
        self._learn_transitions(self.episodes_)
        self._update_policy()
        return self

    def _couplings(
        self, lengths: Sequence[int], previous: np.ndarray | None = None
    ) -> list[Language | Temporal]:
        """The modules joined to the mMLDA for rows that form sequences of ``lengths``."""
        out: list[Language | Temporal] = []
        if self.config.word_modality is not None:
            out.append(self.language_)
        if self.temporal_ is not None:
            self.temporal_.stage(lengths, previous)
            out.append(self.temporal_)
        return out

    def _learn_transitions(self, episodes: Sequence[Episode]) -> None:
        """The temporal module counts the learnt episodes' transitions (after Algorithm 1)."""
        if self.temporal_ is not None:
            n = sum(len(e) for e in episodes)
            theta = self.concepts_.posteriors()[TOP][-n:]
            self.temporal_.learn(theta, [len(e) for e in episodes])

    def transitions(self) -> Transitions:
        """The transitions between top concepts (§6): the temporal module's when it is
        enabled, otherwise counted now from every learnt step's posterior (the same counts,
        since the online rule keeps a step's posterior fixed once learnt)."""
        self._check_fitted()
        self._require_top("the transitions between top concepts")
        if self.temporal_ is not None:
            return self.temporal_.transitions
        c = self.config
        counted = Transitions(c.top.n_slots, gamma=c.temporal.gamma)
        return counted.fit(self.concepts_.posteriors()[TOP], [len(e) for e in self.episodes_])

    def _update_policy(self, n_episodes: int | None = None) -> None:
        """P5 then Eqs. 6–7: ``ẑ_t`` of every step learnt so far, transitions within episodes
        (of the first ``n_episodes`` episodes learnt, when given). Nothing without rewards
        (recorded data) or without a top concept (no state to reinforce); a ConfigError for
        ``policy.credit = "action"`` in an agent that names no action (no motion to credit)."""
        if self.policy_ is None or any(e.reward is None for e in self.episodes_):
            return
        theta = self.concepts_.posteriors()[TOP]
        steps = sum(len(e) for e in self.episodes_)
        if steps != theta.shape[0]:
            raise InternalError(
                f"{steps} steps recorded but the top concept holds {theta.shape[0]}"
            )
        episodes = self.episodes_[:n_episodes]
        states, nexts, rewards = [], [], []
        start = 0
        for episode in episodes:
            stop = start + len(episode)
            states.append(theta[start : stop - 1])
            nexts.append(theta[start + 1 : stop])
            assert episode.reward is not None
            rewards.append(episode.reward[1:])
            start = stop
        if sum(len(r) for r in rewards):
            likelihood = None
            if self.config.policy.credit is Credit.ACTION:
                if not self.config.action.acts:
                    raise ConfigError(
                        "policy.credit: 'action' credits the motion done, and this agent names "
                        "no action (set action.*, or policy.credit = 'concept')"
                    )
                likelihood = self._motion_likelihood(len(episodes))
            self.policy_.update(
                np.concatenate(states),
                np.concatenate(nexts),
                np.concatenate(rewards),
                n_episodes=len(episodes),
                action_likelihood=likelihood,
            )

    def _motion_likelihood(self, n_episodes: int) -> np.ndarray:
        """``P(w^M_t | z = k)`` of the motion done at every step after the first of each of
        the first ``n_episodes`` episodes learnt, from every top concept (Eq. 1), ``(n, K)``:
        what :attr:`Credit.ACTION` credits.

        Eq. 1 is linear in ``z̄``, so ``P(w^M_t | z̄) = Σ_k z̄_k P(w^M_t | k)``. The motion
        modality's row is the one-hot motion done, or, sensed as a histogram, read as its
        mixture of the motor repertoire's rows (:func:`~cogarch.inference.mixture_shares`). A
        step that sensed no motion (a pick-up while holding moves nothing) is read as uniform
        over the motions, so its responsibilities equal π and it credits nothing."""
        action = self.config.action
        eye = np.eye(self.config.top.n_slots)
        table = motion_distribution(self.concepts_, eye, action, self.config.motion_repertoire)
        return np.concatenate([self._shares(i) for i in range(n_episodes)]) @ table.T

    def _shares(self, index: int) -> np.ndarray:
        """The motion done at every step after the first of learnt episode ``index`` as its
        shares of the motions, ``(n, L)`` (:meth:`_motion_likelihood`).

        A step's row never changes once recorded, so each episode's shares are computed once,
        from its own rows, when a policy update first needs them, and kept: the policy update
        after every episode then reads them instead of solving the mixture of every step learnt
        again (that cost grew with the steps learnt, and the mixture's EM iterations with it).
        A loaded model computes them again the same way, so it continues as the saved one."""
        while len(self._motion_shares) <= index:
            episode = self.episodes_[len(self._motion_shares)]
            rows = self.config.motion_repertoire
            done = episode.observations[str(self.config.action.motion_modality)][1:]
            n_labels = done.shape[1] if rows is None else len(rows)  # Eq. 1's values
            totals = done.sum(axis=1, keepdims=True)
            moved = totals[:, 0] > 0
            shares = np.full((len(done), n_labels), 1.0 / n_labels)
            sensed = done[moved] / totals[moved]
            if rows is None:
                shares[moved] = sensed
            elif moved.any():
                shares[moved] = mixture_shares(sensed, np.asarray(rows, dtype=np.float64))
            self._motion_shares.append(shares)
        return self._motion_shares[index]

    # ------------------------------------------------------------------ Fig. 5A / 5B
    def categorize(
        self, episode: Episode, previous: np.ndarray | None = None
    ) -> dict[str, np.ndarray]:
        """Posteriors of every concept and the top for each step of ``episode`` (Fig. 5A); no
        ``"top"`` entry without a top concept (``top.enabled = false``).

        Modalities the episode lacks are left out (recognition from the others). The steps are
        one sequence; ``previous`` is ``ẑ`` of the step before its first, if known (the temporal
        module, when enabled, predicts each step's top concept from the step before)."""
        self._check_fitted()
        seen = [m for m in self.config.sensor_modalities() if m in episode.observations]
        data = {m: episode.observations[m] for m in seen}
        words = self._words(episode, learn=False)
        if words is not None:
            data[str(self.config.word_modality)] = words
        return self.concepts_.transform(data, self._couplings([len(episode)], previous))

    def learnt_posteriors(self) -> dict[str, np.ndarray]:
        """``P(z | step)`` of every step learnt, per lower concept and for the top (if any)."""
        self._check_fitted()
        return self.concepts_.posteriors()

    def predict_modalities(
        self, episode: Episode, posterior: Mapping[str, np.ndarray] | None = None
    ) -> dict[str, np.ndarray]:
        """``P(w^m | observed)`` of every modality of the concepts, for each step of ``episode``.

        ``posterior`` is :meth:`categorize`'s result for ``episode`` when the caller has it
        already (recognition is not repeated, and the predictions agree with it). A modality
        read by several concepts (the words) is predicted by the mean of their predictions.
        """
        if posterior is None:
            posterior = self.categorize(episode)
        sums: dict[str, list[np.ndarray]] = {}
        for concept, spec in self.concepts_.concept_specs_.items():
            for modality in spec.modalities:
                p = self.concepts_.predict_modality(concept, modality, posterior[concept])
                sums.setdefault(modality, []).append(p)
        return {m: np.mean(ps, axis=0) for m, ps in sums.items()}

    def state(
        self,
        observation: Mapping[str, np.ndarray],
        utterances: Sequence[str] = (),
        previous: np.ndarray | None = None,
    ) -> np.ndarray:
        """``ẑ_t`` (Eq. 3): the top-concept posterior of one step's observations (``previous``:
        ``ẑ_{t−1}``, for the temporal module's prior); a ConfigError without a top concept."""
        self._require_top("the state of Eq. 3")
        rows = {m: np.asarray(v, dtype=np.float64)[None, :] for m, v in observation.items()}
        return self.categorize(Episode(rows, [tuple(utterances)]), previous)[TOP][0]

    def next_concept(self, state: np.ndarray | None) -> np.ndarray:
        """``z̄_{t+1} = π(· | ẑ_t)`` (Eq. 4); uniform at an episode's first step (no ``ẑ_0``).
        A ConfigError without a top concept (the policy is over it)."""
        self._require_top("the policy of Eq. 4")
        k = self.config.top.n_slots
        if state is None or not self.is_fitted:
            return np.full(k, 1.0 / k)
        assert self.policy_ is not None  # a top concept has its policy
        return self.policy_.policy(state)

    def act(
        self, z_bar: np.ndarray, candidates: np.ndarray | None, holding: bool
    ) -> tuple[int, int]:
        """Fig. 5B: ``(candidate index, motion index)`` for the next step.

        Holding: the motion is sampled from Eq. 1. Not holding: the object is chosen by Eq. 2
        and taken by ``action.take_motion``. Before anything is learnt, and from a uniform
        ``z̄``, the object is chosen at random (the robot has no preference yet). A
        :class:`~cogarch.errors.ConfigError` if the configuration names no action, or has no
        top concept (``z̄`` is over it).
        """
        action = self.config.action
        if not action.acts:
            raise ConfigError(
                "action: this agent does not act (set action.motion_concept, motion_modality, "
                "object_concept, object_modality and take_motion)"
            )
        self._require_top("acting (Eqs. 1-2)")
        motions = self.config.motions
        take = motions.index(str(action.take_motion))
        if holding:
            if not self.is_fitted:
                return 0, int(self._rng.integers(len(motions)))
            p = motion_distribution(self.concepts_, z_bar, action, self.config.motion_repertoire)
            return 0, int(self._rng.choice(len(p), p=p))
        if candidates is None or len(candidates) == 0:
            raise InputError("not holding and no candidate object on the desk")
        uniform = np.allclose(z_bar, z_bar[0])
        if not self.is_fitted or uniform:
            return int(self._rng.integers(len(candidates))), take
        index, _ = choose_object(self.concepts_, z_bar, candidates, action)
        return index, take

    # ------------------------------------------------------------------ Fig. 5C / 5D
    def understand(self, sentences: str | Sequence[str]) -> list[Understanding]:
        """Fig. 5C: what each sentence means for every lower concept."""
        self._check_fitted()
        batch = [sentences] if isinstance(sentences, str) else list(sentences)
        return understand_sentences(
            self.concepts_,
            self.language_,
            batch,
            self.category_names_,
            self.config.labels,
            self.config.label_rows,
        )

    def sentence_posteriors(self, sentences: Sequence[str]) -> dict[str, np.ndarray]:
        """Every concept's posterior from the words of each sentence alone (Fig. 13's ``z*``)."""
        self._check_fitted()
        return sentence_posteriors(self.concepts_, self.language_, list(sentences))[0]

    def describe(
        self,
        observation: Mapping[str, np.ndarray],
        posterior: Mapping[str, np.ndarray] | None = None,
    ) -> Description:
        """Fig. 5D: the robot's sentence about one observation (a row per sensor modality).

        ``posterior`` is :meth:`categorize`'s result for that observation when the caller has
        it already (recognition is not repeated, and the sentence speaks of those categories).
        """
        self._check_fitted()
        rows = {m: np.asarray(v, dtype=np.float64)[None, :] for m, v in observation.items()}
        return describe_sentences(
            self.concepts_,
            self.language_,
            rows,
            random_state=self._rng,
            posterior=posterior,
            **section_keywords(describe_sentences, self.config.generation),
        )[0]

    def word_links(self, words: Sequence[str] | None = None) -> list[WordLink]:
        """Per-word diagnostics (:mod:`cogarch.inference.words`): what each word tells about
        every lower concept's category, the concepts it names, and its BHMM state's link."""
        self._check_fitted()
        if self.config.word_modality is None:
            raise InputError("this model learnt no words")
        learnt = self.learnt_posteriors()
        posteriors = {c: learnt[c] for c in self.config.concepts}
        names = {
            c: category_labels(
                self.concepts_, c, self.category_names_, self.config.labels, self.config.label_rows
            )
            for c in posteriors
        }
        return word_links(
            self.language_, posteriors, names, self.config.language.link_threshold, words
        )

    def name_categories(self, concept: str, names: Sequence[str]) -> None:
        """Name a concept's categories (for reports; the robot itself never needs names)."""
        if concept not in self.config.concepts:
            raise InputError(f"unknown concept {concept!r}")
        k = self.config.concepts[concept].n_slots
        if len(names) != k:
            raise InputError(f"{len(names)} names for the {k} categories of {concept!r}")
        self.category_names_[concept] = tuple(names)

    @property
    def log_likelihood_(self) -> dict[str, list[float]]:
        """Per sweep, the log joint of every concept model and the BHMM's (Fig. 11)."""
        out = self.concepts_.log_likelihood_
        if self.language_.bhmm is not None:
            out["bhmm"] = list(self.language_.log_likelihood_)
        return out

    def _check_fitted(self) -> None:
        if not self.is_fitted:
            raise NotFittedError(
                "the model has learnt nothing yet; call learn_episode or fit first"
            )

    # ------------------------------------------------------------------ persistence
    def save(self, path: str | os.PathLike[str]) -> None:
        """Save as a model directory: ``model.json`` + concepts/, language/, and policy/ (with
        a top concept) and temporal/ (when the temporal module is enabled)."""
        self._check_fitted()
        meta: dict[str, Any] = {
            "config": self.config.to_dict(),
            "vocabulary": self.vocabulary.to_dict(),
            "category_names": {c: list(n) for c, n in self.category_names_.items()},
            "rng": generator_state(self._rng),
            "refit_rng": generator_state(self._refit_rng),
            "episodes": [e.to_state()[0] for e in self.episodes_],
        }
        arrays = {}
        for i, episode in enumerate(self.episodes_):
            arrays.update(episode.to_state(f"episode{i}_")[1])
        children = {"concepts": self.concepts_.save, "language": self.language_.save}
        if self.policy_ is not None:
            children["policy"] = self.policy_.save
        if self.temporal_ is not None:
            children["temporal"] = self.temporal_.transitions.save
        save_directory(path, _KIND, meta, arrays, children)

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> IntegratedModel:
        """Load a model saved by :meth:`save` (ModelFileError for a corrupt or foreign one)."""
        meta, arrays = load_directory(path, _KIND)
        root = Path(path)
        try:
            config = AgentConfig.from_dict(meta["config"])
            model = cls(Vocabulary.from_dict(meta["vocabulary"]), config)
            model._rng = generator_from_state(meta["rng"])
            # a model saved before the refit stream existed refits, if ever, from a fixed one
            refit = meta.get("refit_rng")
            model._refit_rng = (
                np.random.default_rng(0) if refit is None else generator_from_state(refit)
            )
            model.category_names_ = {c: tuple(n) for c, n in meta["category_names"].items()}
            model.episodes_ = [
                Episode.from_state(state, arrays, f"episode{i}_")
                for i, state in enumerate(meta["episodes"])
            ]
        except (KeyError, TypeError, ValueError) as exc:
            raise ModelFileError(f"{path}: corrupt IntegratedModel ({exc})") from exc
        model.concepts_ = MultilayerMLDA.load(root / "concepts")
        model.language_ = Language.load(root / "language")
        model.vocabulary = model.language_.vocabulary
        if model.policy_ is not None:
            model.policy_ = Reinforce.load(root / "policy")
        if model.temporal_ is not None:
            model.temporal_ = model._temporal(Transitions.load(root / "temporal"))
        steps = sum(len(e) for e in model.episodes_)
        if steps != model.concepts_.n_docs_:
            raise ModelFileError(
                f"{path}: corrupt IntegratedModel ({steps} steps recorded, the concepts learnt "
                f"{model.concepts_.n_docs_})"
            )
        return model

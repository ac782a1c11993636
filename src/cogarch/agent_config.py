"""The architecture's configuration: concepts declared as data, and every setting of the modules.

The concepts are the user's: the platform declares none (a task declares its own, as data).
Every module's settings default to the paper's model (§4 and Algorithm 1 for the sampler) with the
departures that docs/tuning.md measures; each default lives here, in its section, and the
modules are built from these sections. A configuration loads from TOML or JSON
(:meth:`AgentConfig.load`); an unknown key, a wrong type or an out-of-range value is a
:class:`~cogarch.errors.ConfigError` naming the key. Example (``examples/*/agent.toml`` hold
whole ones)::

    [concepts.shape]
    n_categories = 4          # or "auto": found by the model, at most max_categories (20)
    modalities = { contour = 100.0, depth = 100.0, words = 50.0 }

    [language]
    enabled = false
"""

from __future__ import annotations

import dataclasses
import inspect
from collections.abc import Callable
from dataclasses import dataclass
from enum import StrEnum
from pathlib import Path
from typing import Any, Literal

from cogarch.config import bounded, check, from_mapping, load_config, merge_mapping, to_mapping
from cogarch.errors import ConfigError
from cogarch.names import AUTO, DEFAULT_TOKENIZER, TOP, WORDS

__all__ = [
    "ActionConfig",
    "AgentConfig",
    "Averaging",
    "ConceptConfig",
    "Credit",
    "GenerationConfig",
    "LanguageConfig",
    "PolicyConfig",
    "RefitSweeps",
    "SamplerConfig",
    "Start",
    "TemporalConfig",
    "TopConfig",
    "section_keywords",
]


@dataclass(frozen=True)
class ConceptConfig:
    """A lower concept: categories, modalities with their token mass ω, and its model.

    ``modalities`` maps each modality to ω: a row of that modality is normalised and scaled to
    ω tokens (Eq. 8's input; docs/tuning.md for the values); ω = 0 leaves the modality out (so
    an override file can remove one, e.g. the words of the object concept for a vision-only
    ablation). ``word_modality`` names the one that holds the words (re-weighted by Eq. 11),
    or is ``None``, as it becomes when the words are left out by ω = 0 or, for the default
    ``"words"``, not listed (a concept without words). ``model`` names a registered
    concept model (:func:`cogarch.concepts.register_concept_model`; ``"mlda"`` by default).
    ``n_categories = "auto"`` lets the model find how many categories the data need, at most
    ``max_categories`` (the MLDA by a weak-limit HDP prior, :mod:`cogarch.concepts.weights`;
    the paper's §6 names the fixed number as a limitation).
    """

    n_categories: int | Literal["auto"] = bounded(4, low=1)
    modalities: dict[str, float] = bounded({}, low=0.0)
    word_modality: str | None = WORDS
    model: str = "mlda"
    max_categories: int = bounded(20, low=1)

    def __post_init__(self) -> None:
        check(self)
        given = self.modalities
        object.__setattr__(self, "modalities", {m: w for m, w in given.items() if w > 0})
        left_out = self.word_modality in given or self.word_modality == WORDS
        if left_out and self.word_modality not in self.modalities:
            # the words not listed (a concept without words), or left out by ω = 0
            object.__setattr__(self, "word_modality", None)
        if not self.modalities:
            raise ConfigError("modalities: a concept needs at least one modality")
        if self.word_modality is not None and self.word_modality not in self.modalities:
            raise ConfigError(
                f"word_modality: {self.word_modality!r} is not among the modalities "
                f"{', '.join(self.modalities)}"
            )

    @property
    def n_slots(self) -> int:
        """The width of the concept's posteriors: K, or ``max_categories`` under ``"auto"``."""
        return self.max_categories if self.n_categories == AUTO else int(self.n_categories)


@dataclass(frozen=True)
class TopConfig:
    """The top-level concept (Eq. 8): its categories, the ω of each lower posterior, its model.

    ``n_categories = "auto"`` as for :class:`ConceptConfig`, at most ``max_categories``.
    ``enabled = false`` builds the mMLDA without it: the lower concepts then learn alone, none
    sends or receives a message of Eqs. 8–9 (sensible with one concept; with several, each is
    an MLDA of its own, joined to the others only through the language module's words).
    Learning, categorising (no ``"top"`` posterior), understanding and describing work; acting,
    REINFORCE and the temporal module, whose state is the top concept, do not
    (:class:`~cogarch.agent.IntegratedModel`).
    """

    n_categories: int | Literal["auto"] = bounded(24, low=1)
    weight: float = bounded(100.0, low=0.0, strict=True)
    model: str = "mlda"
    max_categories: int = bounded(20, low=1)
    enabled: bool = True

    def __post_init__(self) -> None:
        check(self)

    @property
    def n_slots(self) -> int:
        """The width of the top posterior (the policy's state): K, or ``max_categories``."""
        return self.max_categories if self.n_categories == AUTO else int(self.n_categories)


class RefitSweeps(StrEnum):
    """How many sweeps the batch start's re-learning of the concepts takes
    (:attr:`SamplerConfig.refit_sweeps`)."""

    FULL = "full"  #: ``n_iter`` per chain and round, as learning from scratch: its cost grows
    SCALED = "scaled"  #: ``n_iter`` × the episode's steps / the steps so far: a constant cost
    #: as ``"scaled"``, from one chain started at the previous re-learning's posteriors
    WARM = "warm"


@dataclass(frozen=True)
class SamplerConfig:
    """Gibbs settings of every MLDA and of the message passing (Algorithm 1, Appendix B).

    ``n_init`` chains from random starts, keeping the most probable, where an MLDA learns from
    scratch (1 = the paper; docs/tuning.md shows why 4). ``gamma`` is γ, the concentration of
    the global category weights of a concept with ``n_categories = "auto"``
    (:class:`cogarch.concepts.weights.WeakLimitPrior`; there ``alpha`` is the document
    concentration α₀), ``seat_sweeps`` the sweeps of the document-level sampler that seats such
    a concept's documents before its token sampler runs (:meth:`cogarch.concepts.MLDA._seat`),
    and ``split_merge`` whether such a concept splits and merges categories when it learns
    from scratch (:meth:`cogarch.concepts.MLDA._revise_categories`; docs/nonparametric.md).
    ``refit_episodes``: after each of the first ``refit_episodes`` episodes the whole mMLDA is
    re-learnt from scratch on every step so far (with its ``n_init`` chains), and the policy
    and the temporal module on its new posteriors; the paper's online rule takes over after
    them. This is o-LDA's batch initialisation (Canini, Shi & Griffiths 2009), as
    ``language.refit_episodes`` is for the BHMM: online, the first episodes' assignments are
    made while the concepts are poor and are never revisited (motions sensed as histograms merge
    there); :meth:`cogarch.agent.IntegratedModel.learn_episode`, docs/tuning.md.
    ``refit_sweeps`` (:class:`RefitSweeps`): with ``"full"`` (the default) each such
    re-learning sweeps every step so far ``n_iter`` times per chain and per round, so the k-th
    costs k times the first and several times an online episode; ``"scaled"`` gives each
    chain and round ``ceil(n_iter × s / S)`` sweeps, ``s`` the new episode's steps and ``S``
    all steps so far, so that every re-learning samples as many tokens as learning the first
    episode did; ``"warm"`` gives as many, to one chain started at the posteriors of the
    re-learning before (each earlier step's tokens drawn from its posterior, the new episode's
    uniformly; :meth:`cogarch.concepts.MLDA.fit`), so that its sweeps revise a seating instead
    of finding one, with the words linked from the first round as online.
    ``"full"`` stays the default because on the tuning seeds 0–4 ``"scaled"`` cut
    the dearest re-learning from 4.5 to 1.5 times the online episodes after it but left Table
    2's model 1 short on two seeds (reward 4 of 24, motion 16 of 24, where ``"full"`` has 24 of
    24 on every seed) and the train object accuracy lower by about its sd; ``"warm"`` costs
    1.07 ± 0.04 times an online episode at its dearest (target 1.5) and keeps Table 2 at 24 of
    24, but the planner's instruction following falls from 0.904 ± 0.096 to 0.781 ± 0.241
    (seed 0 understands 8 of the 16 instructions), by more than its sd (docs/tuning.md,
    "Cost of the batch start").
    ``refit_doubling``: after the batch start, the mMLDA is also re-learnt from scratch each
    time the episodes learnt reach ``refit_episodes × 2^j`` (10, 20, 40, … with 5), so that the
    early seatings the online rule never revisits are revised at a cost that, spread over the
    episodes, stays constant (each re-learning costs about as many episodes as came since the
    last, as a growing array's copies do), at the price of one dear round at each doubling. Off by
    default: it reads every instruction on every tuning and reporting seed where the online rule
    misses one category's noun, but on one reporting seed its re-learning seated the positive
    and negative steps in one reward category (a mode more probable than the online chain's),
    and it costs a re-learning of every step at episode 10 (docs/instructions.md).
    """

    alpha: float = bounded(1.0, low=0.0, strict=True)
    beta: float = bounded(1.0, low=0.0, strict=True)
    n_iter: int = bounded(100, low=1)
    n_recognition_iter: int = bounded(20, low=1)
    n_rounds: int = bounded(5, low=1)
    n_recognition_rounds: int = bounded(2, low=1)
    n_init: int = bounded(4, low=1)
    gamma: float = bounded(1.0, low=0.0, strict=True)
    seat_sweeps: int = bounded(10, low=1)
    split_merge: bool = True
    refit_episodes: int = bounded(5, low=0)
    refit_sweeps: RefitSweeps = RefitSweeps.FULL
    refit_doubling: bool = False

    def __post_init__(self) -> None:
        check(self)


@dataclass(frozen=True)
class LanguageConfig:
    """The language module: the BHMM (§3.4.2), P3C (§3.4.1) and the Eq. 11 weighting (§3.4.3).

    ``enabled = false`` is the paper's model 2 (no BHMM). ``tokenizer`` names the registered
    tokenizer that reads the utterances (:mod:`cogarch.language.tokenize`; ``"unicode"``
    words, or a registered plug-in). ``gamma`` ``None`` takes
    ``0.1 / (S + 2)``. ``weighting`` is ``"state"`` (the probability that a word is in a state of
    the concept) or ``"word"`` (the emission probability of the concept's states).
    ``retain_word_mass`` keeps the share of a sentence's ω that the weights retain instead of
    normalising each weighted row back to ω (:class:`cogarch.concepts.ConceptSpec`).
    ``online`` learns the BHMM by the paper's online rule (earlier sentences keep their states,
    ``n_rejuvenate`` of them are resampled per sweep; :meth:`cogarch.language.BHMM.partial_fit`)
    instead of re-learning it on every sentence heard at every round; with ``online``, the
    first ``refit_episodes`` episodes are still re-learnt (o-LDA's batch initialisation,
    :class:`cogarch.language.Language`). docs/tuning.md measures the cost and quality of each.
    ``restart_on_links``: learning from scratch, the concepts first learn without their words
    and learn again from scratch whenever the words the BHMM links to them change, instead of
    Algorithm 1's start from every word (:class:`cogarch.language.Language`;
    docs/small_data.md).
    """

    enabled: bool = True
    word_modality: str = WORDS
    tokenizer: str = DEFAULT_TOKENIZER
    n_states: int = bounded(24, low=1)
    n_iter: int = bounded(100, low=1)
    gamma: float | None = bounded(None, low=0.0, strict=True)
    delta: float = bounded(0.1, low=0.0, strict=True)
    n_type_moves: int = bounded(2, low=0)
    mi_threshold: float = bounded(0.008, low=0.0)
    weighting: str = bounded("state", choices=("state", "word"))
    epsilon: float = bounded(0.01, low=0.0, strict=True)
    link_threshold: float = bounded(0.5, low=0.0, high=1.0)
    retain_word_mass: bool = False
    online: bool = True
    n_rejuvenate: int = bounded(50, low=0)
    refit_episodes: int = bounded(5, low=0)
    restart_on_links: bool = True

    def __post_init__(self) -> None:
        check(self)


@dataclass(frozen=True)
class GenerationConfig:
    """Sentence generation (Fig. 5D): n-best words per state, samples, draws per transition."""

    n_best: int = bounded(10, low=1)
    n_samples: int = bounded(30, low=1)
    n_draws: int = bounded(1, low=1)
    max_length: int = bounded(20, low=1)

    def __post_init__(self) -> None:
        check(self)


class Averaging(StrEnum):
    """How Eq. 6's sum over the episodes learnt so far is scaled."""

    SUM = "sum"  #: the sum, as printed in Eq. 6
    EPISODES = "episodes"  #: the sum divided by the number of episodes (the Monte Carlo mean)


class Start(StrEnum):
    """Where each episode's step of Eq. 6 starts from."""

    PREVIOUS = "previous"  #: λ after the previous episode (steps accumulate)
    INITIAL = "initial"  #: λ's random initial value (Algorithm 1 sets it before the update)


class Credit(StrEnum):
    """Which action of a step REINFORCE's gradient credits (Eq. 7)."""

    CONCEPT = "concept"  #: the top concept the step fell in, ``k_t = argmax ẑ_t`` (Eq. 7)
    ACTION = "action"  #: the motion Eq. 1 sampled, by each top concept's likelihood of it


@dataclass(frozen=True)
class PolicyConfig:
    """REINFORCE (Eqs. 4–7): the step η, the scale of λ's random initialisation, and the
    departures from Eq. 7 that docs/tuning.md measures.

    ``credit`` is :attr:`Credit.ACTION`: the gradient is REINFORCE's on the motion the robot
    sampled (Eq. 1), not on the top concept the step fell in. ``credit = "concept"`` with
    ``learning_rate = 1.0`` is Eq. 7 as printed. ``averaging``, ``start`` and
    ``entropy_weight`` (:class:`~cogarch.policy.Reinforce`) keep the paper's rule by default.
    """

    learning_rate: float = bounded(2.0, low=0.0, strict=True)
    init_scale: float = bounded(0.01, low=0.0)
    averaging: Averaging = Averaging.SUM
    start: Start = Start.PREVIOUS
    entropy_weight: float = bounded(0.0, low=0.0)
    credit: Credit = Credit.ACTION

    def __post_init__(self) -> None:
        check(self)


@dataclass(frozen=True)
class TemporalConfig:
    """The temporal module (paper §6): transitions between top concepts, and the planner.

    ``enabled`` learns the transitions online and joins them to the top concept, whose prior at
    each step becomes their prediction from the step before (:mod:`cogarch.temporal`), raised
    to ``prior_weight``. Disabled, the planner still has the transitions: it counts them from
    the learnt steps when it needs them (:meth:`cogarch.agent.IntegratedModel.transitions`),
    which gives the same counts, since the online rule keeps each step's posterior fixed once
    learnt. ``gamma`` is the Dirichlet concentration of each transition row. A planner
    looks ``horizon`` steps ahead and weighs the policy's
    log-probability of each step by ``policy_weight``; docs/tuning.md measures the defaults.
    """

    enabled: bool = False
    gamma: float = bounded(0.01, low=0.0, strict=True)
    prior_weight: float = bounded(1.0, low=0.0, strict=True)
    horizon: int = bounded(6, low=1)
    policy_weight: float = bounded(0.0, low=0.0)

    def __post_init__(self) -> None:
        check(self)


@dataclass(frozen=True)
class ActionConfig:
    """Which concepts and modalities choose the robot's actions (Eqs. 1–2).

    The motion is drawn from ``P(motion_modality | z̄)`` through ``motion_concept`` (Eq. 1);
    the object is the candidate whose ``object_modality`` is closest, through
    ``object_concept``, to the predicted object concept (Eq. 2), and taken by the motion
    ``take_motion`` (a label of ``motion_modality``: the one motion an empty hand can do, Fig.
    5B). Unset (``None``, the default), the agent learns and understands but does not act.
    """

    motion_concept: str | None = None
    motion_modality: str | None = None
    object_concept: str | None = None
    object_modality: str | None = None
    take_motion: str | None = None
    motion_exploration: float = bounded(0.0, low=0.0, high=1.0)

    def __post_init__(self) -> None:
        check(self)

    @property
    def acts(self) -> bool:
        """Whether every concept and modality of Eqs. 1–2 is named."""
        names = (self.motion_concept, self.motion_modality, self.object_concept)
        return None not in (*names, self.object_modality, self.take_motion)


@dataclass(frozen=True)
class AgentConfig:
    """Everything the architecture needs: the concepts and the settings of every module.

    ``labels`` names the values of labelled modalities (the motion done, the reward's sign):
    acting (Eq. 1) and understanding (Fig. 5C) read a concept's meaning as the predicted value
    of such a modality, and a concept without one by its category names. A labelled modality is
    a one-hot of its values unless ``label_rows`` gives, for each value in ``labels`` order, the
    noise-free row it produces (a motion sensed as a histogram of joint angles: the robot's
    motor repertoire; :func:`cogarch.inference.label_distribution`).
    """

    concepts: dict[str, ConceptConfig] = bounded({})
    top: TopConfig = bounded(TopConfig())
    sampler: SamplerConfig = bounded(SamplerConfig())
    language: LanguageConfig = bounded(LanguageConfig())
    generation: GenerationConfig = bounded(GenerationConfig())
    policy: PolicyConfig = bounded(PolicyConfig())
    temporal: TemporalConfig = bounded(TemporalConfig())
    action: ActionConfig = bounded(ActionConfig())
    labels: dict[str, tuple[str, ...]] = bounded({})
    label_rows: dict[str, tuple[tuple[float, ...], ...]] = bounded({})

    def __post_init__(self) -> None:
        check(self)
        if not self.concepts:
            raise ConfigError("concepts: at least one lower concept is needed ([concepts.NAME])")
        if TOP in self.concepts:
            raise ConfigError(f"concepts.{TOP}: the name {TOP!r} is the top concept's")
        words = {c.word_modality for c in self.concepts.values()} - {None}
        if len(words) > 1:
            raise ConfigError(f"concepts: word modalities disagree: {sorted(words)}")
        if words and words != {self.language.word_modality}:
            raise ConfigError(
                f"language.word_modality: {self.language.word_modality!r}, but the concepts' "
                f"word modality is {words.pop()!r}"
            )
        if self.temporal.enabled and not self.top.enabled:
            raise ConfigError(
                "temporal.enabled: the temporal module learns transitions between top concepts, "
                "and top.enabled = false leaves none"
            )
        for modality, names in self.labels.items():
            if not all(isinstance(n, str) for n in names) or len(set(names)) != len(names):
                raise ConfigError(f"labels.{modality}: must be distinct strings")
        for modality, rows in self.label_rows.items():
            _check_label_rows(modality, rows, self.labels.get(modality))
        _check_action(self)

    @property
    def word_modality(self) -> str | None:
        """The modality that holds the words, or ``None`` when no concept has words."""
        words = {c.word_modality for c in self.concepts.values()} - {None}
        return words.pop() if words else None

    def modalities(self) -> list[str]:
        """Every modality the concepts read, in order of first mention (the words included)."""
        seen: dict[str, None] = {}
        for concept in self.concepts.values():
            seen.update(dict.fromkeys(concept.modalities))
        return list(seen)

    def sensor_modalities(self) -> list[str]:
        """The modalities that come from sensors (all but the words)."""
        return [m for m in self.modalities() if m != self.word_modality]

    @property
    def motion_repertoire(self) -> tuple[tuple[float, ...], ...] | None:
        """The noise-free row of each motion (``label_rows`` of ``action.motion_modality``),
        or ``None`` when that modality is a one-hot of the motions (the paper's)."""
        modality = self.action.motion_modality
        return None if modality is None else self.label_rows.get(modality)

    @property
    def motions(self) -> tuple[str, ...]:
        """The labels of ``action.motion_modality`` (the robot's motions, in w^M's order)."""
        modality = self.action.motion_modality
        return () if modality is None else self.labels.get(modality, ())

    def to_dict(self) -> dict[str, Any]:
        """Plain values, for JSON and TOML."""
        return to_mapping(self)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> AgentConfig:
        """Build from nested mappings; a bad key is a ConfigError naming its path."""
        return from_mapping(cls, data)

    @classmethod
    def load(cls, path: str | Path, base: AgentConfig | None = None) -> AgentConfig:
        """Load a ``.toml`` or ``.json`` file; errors name the file and the key.

        With ``base``, the file holds overrides of it (:func:`merge_agent`) instead of a whole
        configuration.
        """
        return load_config(cls, path, base, merge_agent)

    def with_changes(self, overrides: dict[str, Any]) -> AgentConfig:
        """A copy with ``overrides`` merged in (:func:`merge_agent`)."""
        return AgentConfig.from_dict(merge_agent(self.to_dict(), overrides))


def section_keywords(target: Callable[..., Any], section: Any, **renamed: str) -> dict[str, Any]:
    """The settings of a configuration ``section`` that ``target`` takes, as its keywords.

    A parameter of ``target`` takes the field of the same name, or the field ``renamed`` maps
    it to (``threshold="mi_threshold"``); how a module is built from its section
    (``from_config``), so that no setting is copied by hand on the way.
    """
    fields = {f.name for f in dataclasses.fields(section)}
    wanted = {p: renamed.get(p, p) for p in inspect.signature(target).parameters}
    return {p: getattr(section, f) for p, f in wanted.items() if f in fields}


#: Tables of a configuration that a file gives as a whole: a ``[concepts]`` table declares
#: every lower concept (those of the defaults are dropped), and ``labels`` / ``label_rows``
#: name the values of the modalities it declares.
WHOLE_TABLES: tuple[str, ...] = ("concepts", "labels", "label_rows")


def merge_agent(base: dict[str, Any], overrides: dict[str, Any]) -> dict[str, Any]:
    """``base`` with ``overrides`` merged in, as every command reads a configuration file:
    sections merge key by key (``[sampler] n_iter = 50`` keeps the other sampler settings),
    and a table of :data:`WHOLE_TABLES` replaces the default's as a whole."""
    merged = merge_mapping(base, {k: v for k, v in overrides.items() if k not in WHOLE_TABLES})
    merged.update({k: v for k, v in overrides.items() if k in WHOLE_TABLES})
    return merged


def _check_action(config: AgentConfig) -> None:
    """``action``: the concepts and modalities it names exist, and ``take_motion`` is a motion."""
    action = config.action
    for key in ("motion_concept", "object_concept"):
        name = getattr(action, key)
        if name is not None and name not in config.concepts:
            raise ConfigError(f"action.{key}: {name!r} is not among the concepts")
    if action.take_motion is not None and action.take_motion not in config.motions:
        raise ConfigError(
            f"action.take_motion: {action.take_motion!r} is not a label of "
            f"{action.motion_modality!r} (labels.{action.motion_modality})"
        )


def _check_label_rows(
    modality: str, rows: tuple[tuple[float, ...], ...], labels: tuple[str, ...] | None
) -> None:
    """``label_rows.<modality>``: one non-negative, non-zero row per label, of equal lengths."""
    path = f"label_rows.{modality}"
    if labels is None:
        raise ConfigError(f"{path}: {modality!r} has no labels (add labels.{modality})")
    if len(rows) != len(labels):
        raise ConfigError(f"{path}: needs one row per label ({len(labels)}), got {len(rows)}")
    if len({len(r) for r in rows}) != 1 or not rows[0]:
        raise ConfigError(f"{path}: the rows must be non-empty and of one length")
    for label, row in zip(labels, rows, strict=True):
        if min(row) < 0.0 or sum(row) <= 0.0:
            raise ConfigError(f"{path}: the row of {label!r} must be non-negative and not all 0")

"""What a concept model must offer the mMLDA graph, and the registry that names the models.

A lower or top concept of the mMLDA (Fig. 4A, Eqs. 8–10) is any :class:`ConceptModel`: it
learns new rows online, resamples them given a prior message over its categories (Eq. 10),
recognises new rows, predicts a modality from a category posterior, reports its log-likelihood
after each sweep (Fig. 11) and saves itself as a model directory. :class:`~cogarch.concepts.MLDA`
is the paper's model; :func:`register_concept_model` adds another (a Gaussian mixture over a
continuous sensor, a neural topic model) under a name that a configuration can use
(``model = "..."`` of a concept), with no edit elsewhere in the package.

A concept's number of categories is a fixed K or :data:`AUTO`: the model then finds how many
it needs, up to ``max_categories`` (the MLDA by a weak-limit HDP prior,
:mod:`cogarch.concepts.weights`).
"""

from __future__ import annotations

import inspect
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, Protocol, Self, runtime_checkable

import numpy as np

from cogarch.agent_config import ConceptConfig, LanguageConfig, SamplerConfig
from cogarch.errors import ConfigError
from cogarch.names import AUTO

__all__ = [
    "ConceptFactory",
    "ConceptSpec",
    "ConceptModel",
    "concept_model_class",
    "register_concept_model",
    "registered_concept_models",
    "registered_name",
    "registry_factory",
]

Rows = Sequence[np.ndarray | None]


@runtime_checkable
class ConceptModel(Protocol):
    """A concept over one or more modalities, with categories shared by all of them.

    ``X`` is a list with one ``(n, dim_m)`` array per modality, in the order of the concept's
    modalities (``None`` marks a modality missing from recognition); ``prior`` an ``(n, K)``
    message over the categories (Eq. 10), uniform when ``None``.
    """

    n_categories: int | str
    log_likelihood_: list[float]

    def partial_fit(self, X: Rows, prior: np.ndarray | None = None) -> Self:
        """Learn new rows; earlier rows keep their latent variables (the paper's online rule).

        The first call learns from scratch."""
        ...

    def resample(self, prior: np.ndarray | None = None) -> Self:
        """Resample the rows of the latest learning call given a new prior message."""
        ...

    def replace_modality(self, m: int, X_m: np.ndarray) -> Self:
        """Replace modality ``m`` of the latest rows (new Eq. 11 weights, new lower posteriors)."""
        ...

    def posterior(self, latest: bool = False) -> np.ndarray:
        """``P(z | row)`` of every row learnt (or of the latest call's rows only), ``(n, K)``."""
        ...

    def transform(self, X: Rows, prior: np.ndarray | None = None) -> np.ndarray:
        """Recognise new rows with frozen parameters: ``P(z | observed)``, ``(n, K)``."""
        ...

    def predict_modality(self, m: int, posterior: np.ndarray) -> np.ndarray:
        """``P(w^m | ·) = Σ_k P(w^m | z = k) posterior_k`` for ``(n, K)`` posteriors."""
        ...

    def modality_counts(self, m: int) -> np.ndarray:
        """``N_mkw`` of a count modality, ``(K, dim_m)`` (the word counts of P3C)."""
        ...

    @property
    def n_docs_(self) -> int:
        """Rows learnt so far."""
        ...

    def save(self, path: str | os.PathLike[str]) -> None:
        """Save as a model directory, atomically."""
        ...

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> Self:
        """Load what :meth:`save` wrote (ModelFileError for a corrupt or foreign directory)."""
        ...


#: Builds the model of one concept: ``factory(name, spec, sampler, rng)``, with ``sampler`` the
#: :class:`~cogarch.agent_config.SamplerConfig` every concept model of the mMLDA shares.
ConceptFactory = Callable[[str, "ConceptSpec", SamplerConfig, np.random.Generator], ConceptModel]


@dataclass(frozen=True)
class ConceptSpec:
    """One concept: its category count, its modalities (in order), their ω, and its model.

    ``n_categories`` is K or :data:`AUTO`, which lets the model find how many categories the
    data need, at most ``max_categories``; :attr:`n_slots` is the width of the concept's
    posteriors either way. ``word_modality`` names the modality that holds the words
    (re-weighted by Eq. 11), or ``None`` for a concept without words. ``model`` names a
    registered concept model.

    ``retain_word_mass`` decides how the Eq. 11 weights ``w^{wC} = w^w · weight`` become tokens.
    The authors' code normalises each weighted row back to ω tokens, so only the relative
    weights within a sentence count and a sentence with no word of concept C ("sore ha ii ne"
    for the motion) still gives C ω tokens of its least unlikely word. With
    ``retain_word_mass`` a row keeps the share of its mass that the weights retain, ``ω Σ_v w_v
    weight_v / Σ_v w_v`` tokens: the expected number of concept-C words, as ``weight_v =
    P(s_C | v)`` is the probability that word v belongs to concept C. Without a weight message
    both agree. The authors' normalisation is the default: on the simulated run it gave the
    better object concept (docs/tuning.md).
    """

    n_categories: int | str
    modalities: tuple[str, ...]
    weights: tuple[float, ...] | None = None
    word_modality: str | None = ConceptConfig.word_modality
    retain_word_mass: bool = LanguageConfig.retain_word_mass
    model: str = ConceptConfig.model
    max_categories: int = ConceptConfig.max_categories

    def __post_init__(self) -> None:
        if self.word_modality is not None and self.word_modality not in self.modalities:
            raise ConfigError(
                f"word modality {self.word_modality!r} is not among {self.modalities}"
            )
        if self.weights is not None and len(self.weights) != len(self.modalities):
            raise ConfigError(f"{len(self.weights)} weights for {len(self.modalities)} modalities")
        if self.retain_word_mass and self.word_modality is not None and self.weights is None:
            raise ConfigError("retain_word_mass needs weights (the word modality's ω)")

    @property
    def auto(self) -> bool:
        """Whether the model finds the number of categories (``n_categories = "auto"``)."""
        return self.n_categories == AUTO

    @property
    def n_slots(self) -> int:
        """The categories the concept's model holds (the width of its posteriors and
        messages): K, or ``max_categories`` under ``"auto"``."""
        return int(self.max_categories if self.auto else self.n_categories)

    @property
    def word_index(self) -> int:
        """Index of the word modality among ``modalities``."""
        assert self.word_modality is not None
        return self.modalities.index(self.word_modality)

    @property
    def word_tokens(self) -> float:
        """ω of the word modality."""
        assert self.weights is not None
        return self.weights[self.word_index]

    @property
    def model_weights(self) -> tuple[float | None, ...] | None:
        """The ω the concept's model applies itself (none on words scaled beforehand)."""
        if self.weights is None or self.word_modality is None or not self.retain_word_mass:
            return self.weights
        return tuple(None if i == self.word_index else w for i, w in enumerate(self.weights))


_REGISTRY: dict[str, type] = {}


def register_concept_model(name: str) -> Callable[[type], type]:
    """Class decorator: make a concept model available as ``model = name`` in configurations.

    The class needs ``from_settings(n_categories, weights, sampler, random_state)`` (``sampler``
    the :class:`~cogarch.agent_config.SamplerConfig` of the whole mMLDA) and
    ``load(path)`` besides the :class:`ConceptModel` methods; a class that offers
    ``n_categories = "auto"`` takes ``max_categories`` and ``seat_on`` (the modalities other
    than the words, :class:`~cogarch.concepts.MLDA`) too, as keywords of ``from_settings``,
    and ``n_iter`` (0: only seat the new rows) as a keyword of ``partial_fit``.
    """

    def register(cls: type) -> type:
        for method in ("from_settings", "load"):
            if not callable(getattr(cls, method, None)):
                raise TypeError(f"concept model {cls.__name__} has no {method}()")
        _REGISTRY[name] = cls
        return cls

    return register


def registered_name(model: object) -> str:
    """The name ``model``'s class is registered under (saved, so that loading finds the class)."""
    for name, cls in _REGISTRY.items():
        if type(model) is cls:
            return name
    raise ConfigError(
        f"concept model class {type(model).__name__} is not registered; decorate it with "
        "@register_concept_model(name) so that it can be saved and loaded"
    )


def registered_concept_models() -> tuple[str, ...]:
    """The names a configuration may give as a concept's model."""
    return tuple(sorted(_REGISTRY))


def concept_model_class(name: str) -> Any:
    """The class registered as ``name`` (ConfigError naming the known ones)."""
    try:
        return _REGISTRY[name]
    except KeyError:
        known = ", ".join(registered_concept_models())
        raise ConfigError(f"unknown concept model {name!r}; known: {known}") from None


def registry_factory(
    name: str, spec: ConceptSpec, sampler: SamplerConfig, rng: np.random.Generator
) -> ConceptModel:
    """The default factory: ``from_settings`` of the class registered as ``spec.model``."""
    cls = concept_model_class(spec.model)
    if not spec.auto:
        return cls.from_settings(spec.n_categories, spec.model_weights, sampler, rng)
    if "max_categories" not in inspect.signature(cls.from_settings).parameters:
        raise ConfigError(
            f"concept {name!r}: the concept model {spec.model!r} does not offer "
            f"n_categories = {AUTO!r}"
        )
    sensors = [i for i, m in enumerate(spec.modalities) if m != spec.word_modality]
    return cls.from_settings(
        AUTO,
        spec.model_weights,
        sampler,
        rng,
        max_categories=spec.max_categories,
        seat_on=sensors or None,
    )

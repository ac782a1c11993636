"""The MLDAs of the mMLDA as modules of the message-passing graph (paper Eqs. 8–10).

Ports of a lower concept module (object, motion, reward):

- in ``prior`` (categorical, ``(n, K_C)``, optional): Eq. 9's top-down prediction, used as the
  Eq. 10 prior; absent before the first top update (uniform);
- in ``word_weights`` (weights, ``(V,)``, optional): the per-word factor of Eq. 11, so that the
  concept's word modality becomes ``w^{wC} = w^w · weight``; absent means ``w^{wC} = w^w``;
- out ``posterior`` (categorical, ``(n, K_C)``): Eq. 8's ``ẑ^C`` of the documents being learnt or
  recognised (message P1C);
- out ``word_counts`` (counts, ``(V, K_C)``): ``N_vk`` of the word modality, for P3C (sent
  while learning; recognition leaves the counts as they are).

The top module has one input and one output per lower concept: in, the lower posterior (P1C);
out, ``P(z^C | ẑ^O, ẑ^M, ẑ^R) = Σ_z φ^{top,C}_{zk} θ^{top}_z`` (Eq. 9, message P2C).

A module is told what to do before the graph runs: :meth:`learn` stages an episode's data (the
first update learns it with ``partial_fit``, later rounds resample with the new messages, warm),
:meth:`recognize` stages data for recognition with frozen parameters (Appendix B).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from cogarch.concepts.mlda import MLDA
from cogarch.concepts.tokens import scale_counts
from cogarch.graph import Message, Module, Port
from cogarch.names import TOP


@dataclass(frozen=True)
class ConceptSpec:
    """One lower concept: its category count, its modalities (in order) and their weights ω.

    ``word_modality`` names the modality that holds the words (re-weighted by Eq. 11), or
    ``None`` for a concept without words.

    ``retain_word_mass`` decides how the Eq. 11 weights ``w^{wC} = w^w · weight`` become tokens.
    The author's code normalises each weighted row back to ω tokens, so only the relative weights
    within a sentence count and a sentence with no word of concept C ("sore ha ii ne" for the
    motion) still gives C ω tokens of its least unlikely word. With ``retain_word_mass`` a row
    keeps the share of its mass that the weights retain, ``ω Σ_v w_v weight_v /
    Σ_v w_v`` tokens: the expected number of concept-C words, as ``weight_v = P(s_C | v)`` is
    the probability that word v belongs to concept C. Without a weight message both agree.
    The author's normalisation is the default: on the simulated run it gave the better object
    concept (docs/tuning.md).
    """

    n_categories: int
    modalities: tuple[str, ...]
    weights: tuple[float, ...] | None = None
    word_modality: str | None = "words"
    retain_word_mass: bool = False

    def __post_init__(self) -> None:
        if self.word_modality is not None and self.word_modality not in self.modalities:
            raise ValueError(f"word modality {self.word_modality!r} is not among {self.modalities}")
        if self.weights is not None and len(self.weights) != len(self.modalities):
            raise ValueError(f"{len(self.weights)} weights for {len(self.modalities)} modalities")
        if self.retain_word_mass and self.word_modality is not None and self.weights is None:
            raise ValueError("retain_word_mass needs weights (the word modality's ω)")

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


Observations = Mapping[str, np.ndarray | None]


def n_docs(data: Observations) -> int:
    """The number of documents of a set of observations (all given modalities must agree)."""
    sizes = {np.shape(block)[0] for block in data.values() if block is not None}
    if len(sizes) != 1:
        raise ValueError(
            "observations must give at least one modality and agree in their number of "
            f"documents, got {sorted(sizes)}"
        )
    return sizes.pop()


class _Staged:
    """What a module is asked to do in the next graph run."""

    def __init__(self, mode: str, data: list[np.ndarray | None], n_docs: int) -> None:
        self.mode = mode  # "learn" (first update pending), "resample", or "recognize"
        self.data = data
        self.n_docs = n_docs


class LowerConceptModule(Module):
    """A lower MLDA_C on the graph (Eqs. 8 and 10)."""

    def __init__(self, name: str, spec: ConceptSpec, model: MLDA, vocabulary_size: int | None):
        self.name = name
        self.spec = spec
        self.model = model
        k = spec.n_categories
        self.inputs = {"prior": Port("prior", "categorical", (None, k), required=False)}
        self.outputs = {"posterior": Port("posterior", "categorical", (None, k))}
        if spec.word_modality is not None and vocabulary_size is not None:
            v = vocabulary_size
            self.inputs["word_weights"] = Port("word_weights", "weights", (v,), required=False)
            self.outputs["word_counts"] = Port("word_counts", "counts", (v, k))
        self._staged: _Staged | None = None
        self._applied_weights: np.ndarray | None = None

    def _select(self, data: Observations, allow_missing: bool) -> list[np.ndarray | None]:
        out = []
        for modality in self.spec.modalities:
            block = data.get(modality)
            if block is None and not allow_missing:
                raise ValueError(f"concept {self.name!r} needs modality {modality!r}")
            out.append(block)
        return out

    def learn(self, data: Observations) -> None:
        """Stage an episode's observations: the next update learns them (partial_fit)."""
        self._staged = _Staged("learn", self._select(data, allow_missing=False), n_docs(data))
        self._applied_weights = None

    def recognize(self, data: Observations) -> None:
        """Stage observations for recognition with frozen parameters (missing modalities ok)."""
        self._staged = _Staged("recognize", self._select(data, allow_missing=True), n_docs(data))

    def _weighted(self, data: list[np.ndarray | None], weights: np.ndarray | None) -> list:
        """The observations with ``w^{wC} = w^w · weight`` (Eq. 11), see :class:`ConceptSpec`.

        With ``retain_word_mass`` the word modality is turned into token counts here (its MLDA
        takes them as they are), otherwise the MLDA normalises the weighted row to ω.
        """
        spec = self.spec
        if spec.word_modality is None:
            return data
        m = spec.word_index
        out = list(data)
        if out[m] is None:
            return out
        raw = np.asarray(out[m], dtype=np.float64)
        weighted = raw if weights is None else raw * weights[None, :]
        if not spec.retain_word_mass:
            out[m] = weighted
            return out
        sums = raw.sum(axis=1)
        retained = np.divide(weighted.sum(axis=1), sums, out=np.zeros_like(sums), where=sums > 0)
        out[m] = scale_counts(weighted, spec.word_tokens, retained)
        return out

    @staticmethod
    def mlda_weights(spec: ConceptSpec) -> tuple[float | None, ...] | None:
        """The ω the concept's MLDA applies itself (none on pre-scaled words)."""
        if spec.weights is None or spec.word_modality is None or not spec.retain_word_mass:
            return spec.weights
        return tuple(None if i == spec.word_index else w for i, w in enumerate(spec.weights))

    def update(self, inbox: Mapping[str, Message]) -> Mapping[str, np.ndarray]:
        if self._staged is None:
            raise ValueError(f"module {self.name!r} has no data staged (call learn or recognize)")
        prior = inbox["prior"].data if "prior" in inbox else None
        weights = inbox["word_weights"].data if "word_weights" in inbox else None
        staged = self._staged
        if staged.mode == "recognize":
            data = self._weighted(staged.data, weights)
            if prior is None and all(block is None for block in data):
                prior = np.ones((staged.n_docs, self.spec.n_categories))
            return {"posterior": self.model.transform(data, prior)}
        if staged.mode == "learn":
            self.model.partial_fit(self._weighted(staged.data, weights), prior)
            staged.mode = "resample"
        else:
            if weights is not None and self._applied_weights is not weights:
                m = self.spec.word_index
                self.model.replace_modality(m, self._weighted(staged.data, weights)[m])
            self.model.resample(prior)
        self._applied_weights = weights
        sent = {"posterior": self.model.active_theta_}
        if "word_counts" in self.outputs:  # P3C, for the BHMM's learning
            sent["word_counts"] = self.model.modality_counts(self.spec.word_index).T
        return sent


class TopConceptModule(Module):
    """The top MLDA on the graph: lower posteriors in (P1C), Eq. 9 predictions out (P2C)."""

    def __init__(self, model: MLDA, concepts: Mapping[str, int], name: str = TOP):
        self.name = name
        self.model = model
        self.concepts = tuple(concepts)
        self.inputs = {c: Port(c, "categorical", (None, k)) for c, k in concepts.items()}
        self.outputs = {c: Port(c, "categorical", (None, k)) for c, k in concepts.items()}
        self._mode: str | None = None

    def learn(self) -> None:
        """The next update learns the incoming posteriors as new documents (partial_fit)."""
        self._mode = "learn"

    def recognize(self) -> None:
        """The next updates recognise the incoming posteriors with frozen parameters."""
        self._mode = "recognize"

    def update(self, inbox: Mapping[str, Message]) -> Mapping[str, np.ndarray]:
        if self._mode is None:
            raise ValueError(f"module {self.name!r} has no task staged (call learn or recognize)")
        data: Sequence[np.ndarray] = [inbox[c].data for c in self.concepts]
        if self._mode == "recognize":
            theta = self.model.transform(data)
        elif self._mode == "learn":
            self.model.partial_fit(data)
            self._mode = "resample"
            theta = self.model.active_theta_
        else:
            for m, block in enumerate(data):
                self.model.replace_modality(m, block)
            self.model.resample()
            theta = self.model.active_theta_
        self.last_theta_ = theta
        return {c: theta @ phi for c, phi in zip(self.concepts, self.model.phi_, strict=True)}

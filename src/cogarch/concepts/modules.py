"""The concept models of the mMLDA as modules of the message-passing graph (paper Eqs. 8–10).

Ports of a lower concept module (object, motion, reward):

- in ``prior`` (categorical, ``(n, K_C)``, optional): Eq. 9's top-down prediction, used as the
  Eq. 10 prior; absent before the first top update (uniform);
- in ``word_weights`` (weights, ``(V,)``, optional): the per-word factor of Eq. 11, so that the
  concept's word modality becomes ``w^{wC} = w^w · weight``; absent means ``w^{wC} = w^w``;
- in ``word_links`` (weights, ``(V,)`` of 0 and 1, optional): the words linked to the concept
  (:func:`cogarch.language.coupling.linked_words`); learning from scratch with a ``restart``
  factory, the model learns again from scratch whenever they change (:meth:`learn`);
- out ``posterior`` (categorical, ``(n, K_C)``): Eq. 8's ``ẑ^C`` of the documents being learnt or
  recognised (message P1C);
- out ``word_counts`` (counts, ``(V, K_C)``): ``N_vk`` of the word modality, for P3C (sent
  while learning; recognition leaves the counts as they are).

The top module has one input and one output per lower concept: in, the lower posterior (P1C);
out, ``P(z^C | ẑ^O, ẑ^M, ẑ^R) = Σ_z φ^{top,C}_{zk} θ^{top}_z`` (Eq. 9, message P2C). It also has
an optional input ``prior`` (categorical, ``(n, K)``: a prior over the top concept of each row,
used like Eq. 10's, e.g. the temporal module's prediction from the step before, paper §6) and
an output ``posterior`` (``(n, K)``: ``ẑ`` of the rows, Eq. 3).

A module is told what to do before the graph runs: :meth:`learn` stages an episode's data (the
first update learns it with ``partial_fit``, later rounds resample with the new messages, warm),
:meth:`recognize` stages data for recognition with frozen parameters (Appendix B).
"""

from __future__ import annotations

import inspect
from collections.abc import Callable, Mapping, Sequence
from enum import StrEnum
from typing import Any

import numpy as np

from cogarch.concepts.base import ConceptModel, ConceptSpec
from cogarch.concepts.tokens import scale_counts
from cogarch.errors import ConfigError, InputError, InternalError
from cogarch.graph import Message, Module, Port
from cogarch.names import TOP

Observations = Mapping[str, np.ndarray | None]


def n_docs(data: Observations) -> int:
    """The number of documents of a set of observations (all given modalities must agree)."""
    sizes = {np.shape(block)[0] for block in data.values() if block is not None}
    if len(sizes) != 1:
        raise InputError(
            "observations must give at least one modality and agree in their number of "
            f"documents, got {sorted(sizes)}"
        )
    return sizes.pop()


def sweeps(model: ConceptModel, n_iter: int | None) -> dict[str, Any]:
    """The keywords that give ``model``'s learning calls ``n_iter`` sweeps instead of its own:
    none when ``n_iter`` is ``None`` or the model's ``partial_fit`` and ``resample`` take no
    ``n_iter`` (a registered model need not; :func:`~cogarch.concepts.register_concept_model`)."""
    calls = (model.partial_fit, model.resample)
    if n_iter is None or any("n_iter" not in inspect.signature(c).parameters for c in calls):
        return {}
    return {"n_iter": n_iter}


def warm_start(model: ConceptModel, start: np.ndarray | None) -> dict[str, Any]:
    """The keyword that starts ``model``'s learning from scratch at ``start`` (the rows of
    category probabilities of :meth:`~cogarch.concepts.MLDA.fit`): none without one; a
    ConfigError for a model whose ``partial_fit`` takes no ``start``."""
    if start is None:
        return {}
    if "start" not in inspect.signature(model.partial_fit).parameters:
        raise ConfigError(
            f"sampler.refit_sweeps: {type(model).__name__} takes no warm start (its partial_fit "
            "has no start keyword); use 'full' or 'scaled'"
        )
    return {"start": start}


class Task(StrEnum):
    """What a module does at its next update."""

    LEARN = "learn"  # learn the staged rows (partial_fit); later updates resample them
    SEAT = "seat"  # the same, but the first update only seats the rows (partial_fit, 0 sweeps)
    RESAMPLE = "resample"
    RECOGNIZE = "recognize"


class _Staged:
    """What a module is asked to do in the next graph run."""

    def __init__(
        self,
        task: Task,
        data: list[np.ndarray | None],
        n_docs: int,
        restart: Callable[[], ConceptModel] | None = None,
        n_iter: int | None = None,
        start: np.ndarray | None = None,
    ) -> None:
        self.task = task
        self.data = data
        self.n_docs = n_docs
        self.restart = restart
        self.n_iter = n_iter  # the sweeps of each learning call, when not the model's own
        self.start = start  # a warm start of learning from scratch (warm_start)
        self.links: np.ndarray | None = None  # the word links of the model's latest start


class LowerConceptModule(Module):
    """A lower concept model (MLDA_C in the paper) on the graph (Eqs. 8 and 10).

    ``last_posterior_`` is the posterior of its latest update (what it sent as P1C)."""

    def __init__(
        self, name: str, spec: ConceptSpec, model: ConceptModel, vocabulary_size: int | None
    ) -> None:
        self.name = name
        self.spec = spec
        self.model = model
        k = spec.n_slots
        self.inputs = {"prior": Port("prior", "categorical", (None, k), required=False)}
        self.outputs = {"posterior": Port("posterior", "categorical", (None, k))}
        if spec.word_modality is not None and vocabulary_size is not None:
            v = vocabulary_size
            self.inputs["word_weights"] = Port("word_weights", "weights", (v,), required=False)
            self.inputs["word_links"] = Port("word_links", "weights", (v,), required=False)
            self.outputs["word_counts"] = Port("word_counts", "counts", (v, k))
        self._staged: _Staged | None = None
        self._applied_weights: np.ndarray | None = None

    def _select(self, data: Observations, allow_missing: bool) -> list[np.ndarray | None]:
        out = []
        for modality in self.spec.modalities:
            block = data.get(modality)
            if block is None and not allow_missing:
                raise InputError(f"concept {self.name!r} needs modality {modality!r}")
            out.append(block)
        return out

    def learn(
        self,
        data: Observations,
        seat_only: bool = False,
        restart: Callable[[], ConceptModel] | None = None,
        n_iter: int | None = None,
        start: np.ndarray | None = None,
    ) -> None:
        """Stage an episode's observations: the next update learns them (partial_fit), and
        every update samples ``n_iter`` sweeps where given (:func:`sweeps`); a model learning
        from scratch starts at ``start`` where given (:func:`warm_start`).

        With ``seat_only`` (an online episode of a concept with ``n_categories = "auto"``),
        that update only seats the rows (:meth:`~cogarch.concepts.MLDA.partial_fit` with no
        sweep) and the later ones sample them. The first update of an episode has neither the
        top's message (Eq. 10) nor the Eq. 11 word weights, with which the earlier rows were
        learnt: sampled then, a sentence's words that those weights give to other concepts
        are explained by no category in use, and open categories of their own.

        ``restart`` (learning from scratch, a concept with words: a fresh, unfitted model of
        the concept) replaces Algorithm 1's start ``w^{wC} ← w^w``: the first update learns
        the rows without their words (no word is known yet to be the concept's), and whenever
        the ``word_links`` received differ from those of the model's latest start, the
        concept is learnt again (:meth:`_relearn`: a fresh model from ``restart`` against the
        current one) on the words as the Eq. 11 weights give them and without the top's
        message, which the top learnt from the categories being replaced (Eq. 10 multiplies it
        into every token, so it would hold each row where it was). The later updates resample
        as usual.
        """
        task = Task.SEAT if seat_only else Task.LEARN
        rows = self._select(data, allow_missing=False)
        self._staged = _Staged(task, rows, n_docs(data), restart, n_iter, start)
        self._applied_weights = None

    def recognize(self, data: Observations) -> None:
        """Stage observations for recognition with frozen parameters (missing modalities ok)."""
        self._staged = _Staged(Task.RECOGNIZE, self._select(data, allow_missing=True), n_docs(data))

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

    def _relearn(self, staged: _Staged, weights: np.ndarray | None) -> ConceptModel:
        """The concept learnt again on the rows with their words as ``weights`` give them
        (:meth:`learn`): a fresh model from ``staged.restart`` (its own chains), or the current
        one resampled on those words, whichever ends with the higher log joint (both without
        the top's message, on the same tokens). A concept that its sensors already categorise
        thus keeps its categories when no fresh start finds better ones."""
        assert staged.restart is not None
        rows = self._weighted(staged.data, weights)
        fresh = staged.restart()
        fresh.partial_fit(rows, None, **sweeps(fresh, staged.n_iter))
        m = self.spec.word_index
        self.model.replace_modality(m, rows[m])
        self.model.resample(None, **sweeps(self.model, staged.n_iter))
        return fresh if fresh.log_likelihood_[-1] > self.model.log_likelihood_[-1] else self.model

    def update(self, inbox: Mapping[str, Message]) -> Mapping[str, np.ndarray]:
        if self._staged is None:
            raise InternalError(
                f"module {self.name!r} has no data staged (call learn or recognize)"
            )
        prior = inbox["prior"].data if "prior" in inbox else None
        weights = inbox["word_weights"].data if "word_weights" in inbox else None
        staged = self._staged
        if staged.task is Task.RECOGNIZE:
            data = self._weighted(staged.data, weights)
            if prior is None and all(block is None for block in data):
                prior = np.ones((staged.n_docs, self.spec.n_slots))
            self.last_posterior_ = self.model.transform(data, prior)
            return {"posterior": self.last_posterior_}
        links = inbox["word_links"].data > 0 if "word_links" in inbox else None
        if staged.task is Task.LEARN:
            if staged.restart is not None:  # no word is the concept's yet
                n_words = np.shape(staged.data[self.spec.word_index])[1]
                staged.links, weights = np.zeros(n_words, dtype=np.bool_), np.zeros(n_words)
            data = self._weighted(staged.data, weights)
            start = warm_start(self.model, staged.start)
            self.model.partial_fit(data, prior, **sweeps(self.model, staged.n_iter), **start)
            staged.task = Task.RESAMPLE
        elif (
            staged.restart is not None
            and links is not None
            and not np.array_equal(links, staged.links)
        ):
            self.model = self._relearn(staged, weights)
            staged.links = links
        elif staged.task is Task.SEAT:
            self.model.partial_fit(self._weighted(staged.data, weights), prior, n_iter=0)
            staged.task = Task.RESAMPLE
        else:
            if weights is not None and self._applied_weights is not weights:
                m = self.spec.word_index
                self.model.replace_modality(m, self._weighted(staged.data, weights)[m])
            self.model.resample(prior, **sweeps(self.model, staged.n_iter))
        self._applied_weights = weights
        self.last_posterior_ = self.model.posterior(latest=True)
        sent = {"posterior": self.last_posterior_}
        if "word_counts" in self.outputs:  # P3C, for the BHMM's learning
            sent["word_counts"] = self.model.modality_counts(self.spec.word_index).T
        return sent


class TopConceptModule(Module):
    """The top concept model on the graph: lower posteriors in (P1C), Eq. 9 predictions out (P2C).

    Its modalities are the lower concepts' posteriors, in the order of ``concepts``.
    """

    def __init__(self, model: ConceptModel, concepts: Mapping[str, int], name: str = TOP) -> None:
        clash = {"prior", "posterior"} & set(concepts)
        if clash:
            raise InputError(f"a lower concept may not be called {sorted(clash)[0]!r}")
        self.name = name
        self.model = model
        self.concepts = tuple(concepts)
        k = model.n_categories
        self.inputs = {c: Port(c, "categorical", (None, n)) for c, n in concepts.items()}
        self.inputs["prior"] = Port("prior", "categorical", (None, k), required=False)
        self.outputs = {c: Port(c, "categorical", (None, n)) for c, n in concepts.items()}
        self.outputs["posterior"] = Port("posterior", "categorical", (None, k))
        self._task: Task | None = None
        self._n_iter: int | None = None
        self._start: np.ndarray | None = None

    def learn(self, n_iter: int | None = None, start: np.ndarray | None = None) -> None:
        """The next update learns the incoming posteriors as new documents (partial_fit), and
        every update samples ``n_iter`` sweeps where given (:func:`sweeps`); a model learning
        from scratch starts at ``start`` where given (:func:`warm_start`)."""
        self._task = Task.LEARN
        self._n_iter = n_iter
        self._start = start

    def recognize(self) -> None:
        """The next updates recognise the incoming posteriors with frozen parameters."""
        self._task = Task.RECOGNIZE

    def update(self, inbox: Mapping[str, Message]) -> Mapping[str, np.ndarray]:
        if self._task is None:
            raise InternalError(
                f"module {self.name!r} has no task staged (call learn or recognize)"
            )
        data: Sequence[np.ndarray] = [inbox[c].data for c in self.concepts]
        prior = inbox["prior"].data if "prior" in inbox else None
        if self._task is Task.RECOGNIZE:
            theta = self.model.transform(data, prior)
        elif self._task is Task.LEARN:
            start = warm_start(self.model, self._start)
            self.model.partial_fit(data, prior, **sweeps(self.model, self._n_iter), **start)
            self._task = Task.RESAMPLE
            theta = self.model.posterior(latest=True)
        else:
            for m, block in enumerate(data):
                self.model.replace_modality(m, block)
            self.model.resample(prior, **sweeps(self.model, self._n_iter))
            theta = self.model.posterior(latest=True)
        self.last_theta_ = theta
        sent = {c: self.model.predict_modality(m, theta) for m, c in enumerate(self.concepts)}
        return {**sent, "posterior": theta}

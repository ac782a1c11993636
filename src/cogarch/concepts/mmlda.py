"""Multilayer multimodal LDA (mMLDA) by message passing (paper Eqs. 8–10, Algorithm 1).

Lower MLDAs (object, motion, reward by default) categorise their own modalities; a top MLDA
takes their posteriors as its modalities (Eq. 8) and sends each lower concept its prediction back
(Eq. 9), which the lower MLDA multiplies into its Gibbs conditional (Eq. 10). The modules are
joined by a :class:`~cogarch.graph.Graph`; a round updates the lower modules, then the top, then
any coupled modules (the BHMM of the language module), and ``n_rounds`` rounds make one learning
or recognition call. Sampler state is kept across rounds (warm start).
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from dataclasses import asdict
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from cogarch.concepts.mlda import MLDA
from cogarch.concepts.modules import ConceptSpec, LowerConceptModule, Observations, TopConceptModule
from cogarch.graph import Graph, Module
from cogarch.names import TOP
from cogarch.persistence import as_generator, load_directory, save_directory

_KIND = "MultilayerMLDA"

#: The paper's three lower concepts (paper-notes §1.2, §5.6): 4 objects, 4 motions, 3 rewards;
#: sensors scaled to ω = 100 tokens and words to 50 (see :class:`cogarch.agent.AgentConfig`).
DEFAULT_CONCEPTS: Mapping[str, ConceptSpec] = {
    "object": ConceptSpec(4, ("vision", "words"), (100.0, 50.0)),
    "motion": ConceptSpec(4, ("motion", "words"), (100.0, 50.0)),
    "reward": ConceptSpec(3, ("reward", "words"), (100.0, 50.0)),
}


class Coupling(Protocol):
    """Extra modules joined to the mMLDA graph (the BHMM and its messages, for instance).

    ``modules(phase)`` gives the modules for ``phase`` ("learn" or "recognize"), ``edges()``
    the ``(name, source, target)`` edges that join them to the lower and top modules, and
    ``schedule(phase)`` the coupled modules to update in every round: after the top when
    learning, before the lower modules when recognising (so that, e.g., the Eq. 11 word weights
    reach the lower MLDAs before they read the words).
    """

    def modules(self, phase: str) -> Sequence[Module]: ...

    def edges(self) -> Sequence[tuple[str, str, str]]: ...

    def schedule(self, phase: str) -> Sequence[str]: ...


class MultilayerMLDA:
    """mMLDA: lower MLDAs + a top MLDA on a message-passing graph (Eqs. 8–10).

    Parameters
    ----------
    concepts:
        Lower concepts by name (``DEFAULT_CONCEPTS``: object / motion / reward).
    n_top:
        Categories of the top-level concept (24 in the paper).
    top_weight:
        ω of each top modality: a lower posterior is scaled to this many tokens. paper-notes §2
        proposes 100–1000; 100 already resolves a posterior to 1 % and makes the top, which
        has the most categories, ten times cheaper than 1000.
    n_rounds:
        Whole-model message-passing updates per learning call (n = 5 in Algorithm 1).
    n_iter, n_recognition_iter:
        Gibbs sweeps per module update in learning (100) and in recognition (20).
    n_recognition_rounds:
        Lower ↔ top alternations in recognition.
    alpha, beta:
        Dirichlet hyperparameters of every MLDA.
    random_state:
        Seed or generator. Each MLDA gets its own child stream spawned from it.
    n_jobs:
        Threads for the lower MLDAs, which update concurrently (they are independent given the
        top's message); ``None`` uses every core. Results do not depend on it.
    n_init:
        Chains each MLDA runs when it learns from scratch (:class:`MLDA`); the best is kept.
    """

    def __init__(
        self,
        concepts: Mapping[str, ConceptSpec] | None = None,
        n_top: int = 24,
        top_weight: float = 100.0,
        n_rounds: int = 5,
        n_iter: int = 100,
        n_recognition_iter: int = 20,
        n_recognition_rounds: int = 2,
        alpha: float = 1.0,
        beta: float = 1.0,
        random_state: int | np.random.Generator | None = None,
        n_jobs: int | None = None,
        n_init: int = 1,
    ) -> None:
        self.concepts = concepts
        self.n_top = n_top
        self.top_weight = top_weight
        self.n_rounds = n_rounds
        self.n_iter = n_iter
        self.n_recognition_iter = n_recognition_iter
        self.n_recognition_rounds = n_recognition_rounds
        self.alpha = alpha
        self.beta = beta
        self.random_state = random_state
        self.n_jobs = n_jobs
        self.n_init = n_init

    # ------------------------------------------------------------------ construction
    @property
    def concept_specs_(self) -> Mapping[str, ConceptSpec]:
        """The lower concepts in use."""
        return dict(DEFAULT_CONCEPTS if self.concepts is None else self.concepts)

    def _build(self) -> None:
        specs = self.concept_specs_
        if not specs:
            raise ValueError("at least one lower concept is needed")
        if self.n_rounds < 1 or self.n_recognition_rounds < 1:
            raise ValueError("n_rounds and n_recognition_rounds must be >= 1")
        streams = as_generator(self.random_state).spawn(len(specs) + 1)
        self.lower_ = {
            name: MLDA(
                spec.n_categories,
                LowerConceptModule.mlda_weights(spec),
                self.alpha,
                self.beta,
                self.n_iter,
                streams[i],
                self.n_recognition_iter,
                self.n_init,
            )  # fmt: skip
            for i, (name, spec) in enumerate(specs.items())
        }
        self.top_ = MLDA(
            self.n_top, [self.top_weight] * len(specs), self.alpha, self.beta, self.n_iter,
            streams[-1], self.n_recognition_iter, self.n_init,
        )  # fmt: skip
        self.vocabulary_size_: int | None = None

    def _graph(
        self, phase: str, couplings: Sequence[Coupling]
    ) -> tuple[Graph, list, dict[str, LowerConceptModule], TopConceptModule]:
        """The graph of Fig. 4A for ``phase`` ('learn' or 'recognize'), its round schedule, and
        its lower and top modules."""
        specs = self.concept_specs_
        graph = Graph(max_workers=self.n_jobs or os.cpu_count() or 1)
        lower = {
            name: LowerConceptModule(name, spec, self.lower_[name], self.vocabulary_size_)
            for name, spec in specs.items()
        }
        top = TopConceptModule(self.top_, {n: s.n_categories for n, s in specs.items()})
        for module in [*lower.values(), top]:
            graph.add(module)
        for name in specs:
            graph.connect(f"P1{name}", f"{name}.posterior", f"top.{name}")
            graph.connect(f"P2{name}", f"top.{name}", f"{name}.prior")
        before: list[str] = []
        after: list[str] = []
        for coupling in couplings:
            for module in coupling.modules(phase):
                graph.add(module)
            for edge in coupling.edges():
                graph.connect(*edge)
            if phase == "learn":
                after.extend(coupling.schedule(phase))
            else:
                before.extend(coupling.schedule(phase))
        return graph, [*before, tuple(specs), "top", *after], lower, top

    def _check_words(self, data: Observations) -> None:
        sizes = {
            np.shape(data[s.word_modality])[1]
            for s in self.concept_specs_.values()
            if s.word_modality is not None and data.get(s.word_modality) is not None
        }
        if len(sizes) > 1:
            raise ValueError(f"word modalities disagree in vocabulary size: {sorted(sizes)}")
        if sizes:
            size = sizes.pop()
            if self.vocabulary_size_ is not None and size != self.vocabulary_size_:
                raise ValueError(
                    f"words have vocabulary size {size}, the model was learnt with "
                    f"{self.vocabulary_size_}"
                )
            self.vocabulary_size_ = size

    # ------------------------------------------------------------------ learning
    def fit(self, data: Observations, couplings: Sequence[Coupling] = ()) -> MultilayerMLDA:
        """Learn from scratch: Algorithm 1's ``n_rounds`` rounds on ``data``.

        ``data`` maps a modality name (``vision``, ``motion``, ``reward``, ``words``, …) to an
        ``(n_docs, dim)`` array; a modality shared by several concepts (the words) is given once.
        """
        self._build()
        return self.partial_fit(data, couplings)

    def partial_fit(self, data: Observations, couplings: Sequence[Coupling] = ()) -> MultilayerMLDA:
        """Online learning of one episode: earlier documents stay fixed in every MLDA."""
        if not hasattr(self, "lower_"):
            self._build()
        self._check_words(data)
        graph, schedule, lower, top = self._graph("learn", couplings)
        for module in lower.values():
            module.learn(data)
        top.learn()
        graph.run(schedule, self.n_rounds)
        return self

    # ------------------------------------------------------------------ recognition
    def transform(
        self, data: Observations, couplings: Sequence[Coupling] = ()
    ) -> dict[str, np.ndarray]:
        """Posteriors of every concept and of the top for new data (frozen parameters).

        Lower and top alternate ``n_recognition_rounds`` times (paper-notes §3.3), each lower
        update using the top's latest Eq. 9 prediction as its Eq. 10 prior; a lower concept whose
        modalities are all missing therefore returns the top's prediction, which is how words
        alone predict an object, or vision alone predicts words.
        Returns ``{concept: (n, K_C), "top": (n, n_top)}``.
        """
        self._check_fitted()
        self._check_words(data)
        graph, schedule, lower, top = self._graph("recognize", couplings)
        for module in lower.values():
            module.recognize(data)
        top.recognize()
        graph.run(schedule, self.n_recognition_rounds)
        out = {name: graph.message(f"P1{name}").data for name in self.concept_specs_}
        out[TOP] = top.last_theta_
        return out

    def predict_modality(self, data: Observations, concept: str, modality: str) -> np.ndarray:
        """``P(w^m | observed)`` of one lower concept's modality after message passing."""
        posterior = self.transform(data)[concept]
        spec = self.concept_specs_[concept]
        if modality not in spec.modalities:
            raise ValueError(f"concept {concept!r} has no modality {modality!r}")
        return posterior @ self.lower_[concept].phi_[spec.modalities.index(modality)]

    def _check_fitted(self) -> None:
        if not hasattr(self, "lower_") or not hasattr(self.top_, "_tokens"):
            raise ValueError("this MultilayerMLDA is not fitted yet; call fit first")

    @property
    def log_likelihood_(self) -> dict[str, list[float]]:
        """The log joint of every MLDA after each of its sweeps (Fig. 11)."""
        self._check_fitted()
        out = {name: list(model.log_likelihood_) for name, model in self.lower_.items()}
        out[TOP] = list(self.top_.log_likelihood_)
        return out

    # ------------------------------------------------------------------ persistence
    def _params(self) -> dict[str, Any]:
        return {
            "n_top": self.n_top,
            "top_weight": self.top_weight,
            "n_rounds": self.n_rounds,
            "n_iter": self.n_iter,
            "n_recognition_iter": self.n_recognition_iter,
            "n_recognition_rounds": self.n_recognition_rounds,
            "alpha": self.alpha,
            "beta": self.beta,
            "n_init": self.n_init,
        }

    def save(self, path: str | os.PathLike[str]) -> None:
        """Save as a model directory: ``model.json`` + ``lower_<concept>/`` + ``top/``."""
        self._check_fitted()
        # A list, not a mapping: the JSON is written with sorted keys, and the order of the
        # concepts is the order of the top MLDA's modalities (Eq. 8).
        concepts = [{"name": name, **asdict(spec)} for name, spec in self.concept_specs_.items()]
        meta = {
            "params": self._params(),
            "concepts": concepts,
            "vocabulary_size": self.vocabulary_size_,
        }
        children = {f"lower_{name}": model.save for name, model in self.lower_.items()}
        children["top"] = self.top_.save
        save_directory(path, _KIND, meta, {}, children)

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> MultilayerMLDA:
        """Load a model saved by :meth:`save` (``ValueError`` for a corrupt or foreign one)."""
        meta, _ = load_directory(path, _KIND)
        try:
            concepts = {
                str(c["name"]): ConceptSpec(
                    int(c["n_categories"]),
                    tuple(c["modalities"]),
                    None if c["weights"] is None else tuple(c["weights"]),
                    c["word_modality"],
                    bool(c["retain_word_mass"]),
                )
                for c in meta["concepts"]
            }
            model = cls(concepts=concepts, **meta["params"])
            model.vocabulary_size_ = meta["vocabulary_size"]
        except (KeyError, TypeError, AttributeError) as exc:
            raise ValueError(f"{path}: corrupt MultilayerMLDA model ({exc!r})") from exc
        root = Path(path)
        model.lower_ = {name: MLDA.load(root / f"lower_{name}") for name in concepts}
        model.top_ = MLDA.load(root / "top")
        sizes = [spec.n_categories for spec in concepts.values()]
        if model.top_.dims_.tolist() != sizes or any(
            model.lower_[name].n_categories != spec.n_categories for name, spec in concepts.items()
        ):
            raise ValueError(
                f"{path}: corrupt MultilayerMLDA model (the saved MLDAs do not match the concepts)"
            )
        return model

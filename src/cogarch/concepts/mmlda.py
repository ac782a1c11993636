"""Multilayer multimodal LDA (mMLDA) by message passing (paper Eqs. 8–10, Algorithm 1).

Lower concept models (object, motion, reward by default; MLDAs in the paper, any registered
:class:`~cogarch.concepts.ConceptModel` here) categorise their own modalities; a top MLDA
takes their posteriors as its modalities (Eq. 8) and sends each lower concept its prediction back
(Eq. 9), which the lower MLDA multiplies into its Gibbs conditional (Eq. 10). The modules are
joined by a :class:`~cogarch.graph.Graph`; a round updates the lower modules, then the top, then
any coupled modules (the BHMM of the language module), and ``n_rounds`` rounds make one learning
or recognition call. Sampler state is kept across rounds (warm start).
"""

from __future__ import annotations

import os
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from cogarch.concepts.base import (
    ConceptFactory,
    ConceptModel,
    ConceptSpec,
    SamplerSettings,
    concept_model_class,
    registered_name,
    registry_factory,
)
from cogarch.concepts.modules import LowerConceptModule, Observations, TopConceptModule
from cogarch.errors import ConfigError, InputError, ModelFileError, NotFittedError
from cogarch.graph import Graph, Module, Phase
from cogarch.names import AUTO, TOP
from cogarch.persistence import as_generator, load_directory, save_directory

_KIND = "MultilayerMLDA"


class Coupling(Protocol):
    """Extra modules joined to the mMLDA graph (the BHMM and its messages, for instance).

    ``modules(phase)`` gives the modules for ``phase`` (:class:`~cogarch.graph.Phase`), ``edges()``
    the ``(name, source, target)`` edges that join them to the lower and top modules, and
    ``schedule(phase)`` the coupled modules to update in every round: after the top when
    learning, before the lower modules when recognising (so that, e.g., the Eq. 11 word weights
    reach the lower MLDAs before they read the words).
    """

    def modules(self, phase: Phase) -> Sequence[Module]: ...

    def edges(self) -> Sequence[tuple[str, str, str]]: ...

    def schedule(self, phase: Phase) -> Sequence[str]: ...


class MultilayerMLDA:
    """mMLDA: lower concept models + a top one on a message-passing graph (Eqs. 8–10).

    Parameters
    ----------
    concepts:
        Lower concepts by name (the paper's are object, motion and reward); each spec's
        ``model`` names its registered concept model.
    n_top:
        Categories of the top-level concept (24 in the paper), or ``"auto"`` (at most
        ``max_top``; :class:`~cogarch.concepts.ConceptSpec`).
    top_weight:
        ω of each top modality: a lower posterior is scaled to this many tokens. The authors'
        scripts use 100–1000; 100 already resolves a posterior to 1 % and makes the top, which
        has the most categories, ten times cheaper than 1000.
    n_rounds:
        Whole-model message-passing updates per learning call (n = 5 in Algorithm 1).
    n_iter, n_recognition_iter:
        Gibbs sweeps per module update in learning (100) and in recognition (20).
    n_recognition_rounds:
        Lower ↔ top alternations in recognition.
    alpha, beta:
        Dirichlet hyperparameters of every MLDA.
    gamma:
        γ of the global category weights of every concept with ``n_categories = "auto"``.
    max_top:
        The truncation level of the top concept under ``n_top = "auto"``.
    seat_sweeps:
        Document-level Gibbs sweeps that seat the documents of every concept with
        ``n_categories = "auto"`` (:class:`~cogarch.concepts.MLDA`).
    split_merge:
        Whether such a concept splits and merges categories when it learns from scratch
        (:class:`~cogarch.concepts.MLDA`).
    random_state:
        Seed or generator. Each MLDA gets its own child stream spawned from it.
    n_jobs:
        Threads for the lower MLDAs, which update concurrently (they are independent given the
        top's message); ``None`` uses every core. Results do not depend on it.
    n_init:
        Chains each MLDA runs when it learns from scratch (:class:`MLDA`); the best is kept.
    top_model:
        The registered concept model of the top concept (``"mlda"``, the paper's).
    lower_factory, top_factory:
        Build a concept's model, ``factory(name, spec, settings, rng)``; by default the class
        registered under the spec's ``model`` name (:func:`~cogarch.concepts.registry_factory`).
        A factory's models are saved with their class's registered name, so that
        :meth:`load` finds the class again.
    """

    def __init__(
        self,
        concepts: Mapping[str, ConceptSpec],
        *,
        n_top: int | str = 24,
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
        top_model: str = "mlda",
        lower_factory: ConceptFactory | None = None,
        top_factory: ConceptFactory | None = None,
        gamma: float = 1.0,
        max_top: int = 20,
        seat_sweeps: int = 10,
        split_merge: bool = True,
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
        self.top_model = top_model
        self.lower_factory = lower_factory
        self.top_factory = top_factory
        self.gamma = gamma
        self.max_top = max_top
        self.seat_sweeps = seat_sweeps
        self.split_merge = split_merge

    # ------------------------------------------------------------------ construction
    @property
    def concept_specs_(self) -> Mapping[str, ConceptSpec]:
        """The lower concepts in use."""
        return dict(self.concepts)

    @property
    def top_spec_(self) -> ConceptSpec:
        """The top concept: its modalities are the lower concepts' posteriors (Eq. 8)."""
        names = tuple(self.concept_specs_)
        return ConceptSpec(
            self.n_top,
            names,
            (self.top_weight,) * len(names),
            None,
            model=self.top_model,
            max_categories=self.max_top,
        )

    @property
    def settings_(self) -> SamplerSettings:
        """The sampler settings every concept model is built with."""
        return SamplerSettings(
            self.alpha,
            self.beta,
            self.n_iter,
            self.n_recognition_iter,
            self.n_init,
            self.gamma,
            self.seat_sweeps,
            self.split_merge,
        )

    def _build(self) -> None:
        specs = self.concept_specs_
        if not specs:
            raise ConfigError("at least one lower concept is needed")
        if self.n_rounds < 1 or self.n_recognition_rounds < 1:
            raise ConfigError("n_rounds and n_recognition_rounds must be >= 1")
        streams = as_generator(self.random_state).spawn(len(specs) + 1)
        lower_factory = self.lower_factory or registry_factory
        top_factory = self.top_factory or registry_factory
        settings = self.settings_
        self.lower_: dict[str, ConceptModel] = {
            name: lower_factory(name, spec, settings, streams[i])
            for i, (name, spec) in enumerate(specs.items())
        }
        # the streams of the models that learn a concept again from scratch (LowerConceptModule)
        self._restart_streams = {name: streams[i].spawn(1)[0] for i, name in enumerate(specs)}
        self.top_: ConceptModel = top_factory(TOP, self.top_spec_, settings, streams[-1])
        self.vocabulary_size_: int | None = None
        self._fitted = False  # the first learning call after a build learns from scratch

    def _graph(
        self, phase: Phase, couplings: Sequence[Coupling]
    ) -> tuple[Graph, list, dict[str, LowerConceptModule], TopConceptModule]:
        """The graph of Fig. 4A for ``phase``, its round schedule, and its lower and top
        modules."""
        specs = self.concept_specs_
        graph = Graph(max_workers=self.n_jobs or os.cpu_count() or 1)
        lower = {
            name: LowerConceptModule(name, spec, self.lower_[name], self.vocabulary_size_)
            for name, spec in specs.items()
        }
        top = TopConceptModule(self.top_, {n: s.n_slots for n, s in specs.items()})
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
            if phase is Phase.LEARN:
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
            raise InputError(f"word modalities disagree in vocabulary size: {sorted(sizes)}")
        if sizes:
            size = sizes.pop()
            if self.vocabulary_size_ is not None and size != self.vocabulary_size_:
                raise InputError(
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
        """Online learning of one episode: earlier documents stay fixed in every MLDA.

        A lower concept with ``n_categories = "auto"`` only seats the episode's documents in
        the first round and samples them from the second (:meth:`LowerConceptModule.learn`).
        Learning from scratch, a concept to which a coupling sends the words linked to it (the
        language module's, :class:`~cogarch.language.Language` ``restart_on_links``) first
        learns without its words and learns again from scratch, by a fresh model of its kind,
        whenever those links change (:meth:`LowerConceptModule.learn`).
        """
        if not hasattr(self, "lower_"):
            self._build()
        self._check_words(data)
        graph, schedule, lower, top = self._graph(Phase.LEARN, couplings)
        online = getattr(self, "_fitted", False)
        linked = {
            target.partition(".")[0]
            for coupling in couplings
            for _, _, target in coupling.edges()
            if target.partition(".")[2] == "word_links"
        }
        for name, module in lower.items():
            restart = None if online or name not in linked else self._restarter(name)
            module.learn(data, seat_only=online and module.spec.auto, restart=restart)
        top.learn()
        graph.run(schedule, self.n_rounds)
        self.lower_.update({name: module.model for name, module in lower.items()})
        self._fitted = True
        return self

    def _restarter(self, name: str) -> Callable[[], ConceptModel]:
        """A factory of fresh models of lower concept ``name``, to learn it again from scratch
        when the words linked to it change (:meth:`LowerConceptModule.learn`); each draws its
        stream from the concept's restart stream."""
        factory = self.lower_factory or registry_factory
        spec, settings, stream = (
            self.concept_specs_[name],
            self.settings_,
            self._restart_streams[name],
        )
        return lambda: factory(name, spec, settings, stream.spawn(1)[0])

    # ------------------------------------------------------------------ recognition
    def transform(
        self, data: Observations, couplings: Sequence[Coupling] = ()
    ) -> dict[str, np.ndarray]:
        """Posteriors of every concept and of the top for new data (frozen parameters).

        Lower and top alternate ``n_recognition_rounds`` times (Appendix B), each lower
        update using the top's latest Eq. 9 prediction as its Eq. 10 prior; a lower concept whose
        modalities are all missing therefore returns the top's prediction, which is how words
        alone predict an object, or vision alone predicts words.
        Returns ``{concept: (n, K_C), "top": (n, K)}`` (K_max columns under ``"auto"``).
        """
        self._check_fitted()
        self._check_words(data)
        graph, schedule, lower, top = self._graph(Phase.RECOGNIZE, couplings)
        for module in lower.values():
            module.recognize(data)
        top.recognize()
        graph.run(schedule, self.n_recognition_rounds)
        out = {name: graph.message(f"P1{name}").data for name in self.concept_specs_}
        out[TOP] = top.last_theta_
        return out

    def predict_modality(self, concept: str, modality: str, posterior: np.ndarray) -> np.ndarray:
        """``P(w^m | ·)`` of one modality of a lower concept, from a posterior over its
        categories (Appendix B step 5), ``(n, dim_m)``."""
        return self.lower_[concept].predict_modality(self._index(concept, modality), posterior)

    def predict_concept(self, concept: str, top_posterior: np.ndarray) -> np.ndarray:
        """``P(z^C | z̄) = Σ_k z̄_k φ^{top,C}_k`` (Eq. 9; Eq. 1's and Eq. 2's inner term)."""
        return self.top_.predict_modality(self._concept_index(concept), top_posterior)

    def recognize_concept(self, concept: str, data: Observations) -> np.ndarray:
        """``P(z^C | observed)`` of one lower concept from its own modalities alone, without the
        top's message (Eq. 2's ``ẑ^O_ID``); missing modalities are left out."""
        self._check_fitted()
        modalities = self.concept_specs_[self._concept(concept)].modalities
        return self.lower_[concept].transform([data.get(m) for m in modalities])

    def posteriors(self) -> dict[str, np.ndarray]:
        """``P(z | row)`` of every row learnt, per lower concept and for the top, ``(n, K)``."""
        self._check_fitted()
        out = {name: model.posterior() for name, model in self.lower_.items()}
        out[TOP] = self.top_.posterior()
        return out

    def _concept(self, concept: str) -> str:
        """``concept`` itself, or an InputError naming the known concepts."""
        if concept not in self.concept_specs_:
            known = ", ".join(self.concept_specs_)
            raise InputError(f"unknown concept {concept!r}; known: {known}")
        return concept

    def _concept_index(self, concept: str) -> int:
        """The index of a lower concept among the top's modalities (Eq. 8's order)."""
        return list(self.concept_specs_).index(self._concept(concept))

    def _index(self, concept: str, modality: str) -> int:
        """The index of ``modality`` among a lower concept's modalities."""
        modalities = self.concept_specs_[self._concept(concept)].modalities
        if modality not in modalities:
            raise InputError(f"concept {concept!r} has no modality {modality!r}")
        return modalities.index(modality)

    def _check_fitted(self) -> None:
        if not hasattr(self, "lower_") or not getattr(self, "_fitted", False):
            raise NotFittedError("this MultilayerMLDA is not fitted yet; call fit first")

    @property
    def n_categories_in_use_(self) -> dict[str, int]:
        """Per lower concept and for the top, the categories in use: those holding a token
        (:attr:`MLDA.n_categories_in_use_`), or for a concept model without that notion, those
        that are the most probable category of a row learnt."""
        self._check_fitted()
        models = {**self.lower_, TOP: self.top_}
        out = {}
        for name, model in models.items():
            used = getattr(model, "n_categories_in_use_", None)
            if used is None:
                used = np.unique(model.posterior().argmax(axis=1)).size
            out[name] = int(used)
        return out

    def summary(self) -> str:
        """One line per concept and the top: its categories in use out of those it holds."""
        specs = {**self.concept_specs_, TOP: self.top_spec_}
        lines = []
        for name, used in self.n_categories_in_use_.items():
            spec = specs[name]
            held = f"at most {spec.n_slots} (auto)" if spec.auto else f"{spec.n_slots}"
            lines.append(f"{name}: {used} categories in use of {held}")
        return "\n".join(lines)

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
            "top_model": self.top_model,
            "gamma": self.gamma,
            "max_top": self.max_top,
            "seat_sweeps": self.seat_sweeps,
            "split_merge": self.split_merge,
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
        meta["models"] = {name: registered_name(m) for name, m in self.lower_.items()}
        meta["models"][TOP] = registered_name(self.top_)
        children = {f"lower_{name}": model.save for name, model in self.lower_.items()}
        children["top"] = self.top_.save
        save_directory(path, _KIND, meta, {}, children)

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> MultilayerMLDA:
        """Load a model saved by :meth:`save` (ModelFileError for a corrupt or foreign one)."""
        meta, _ = load_directory(path, _KIND)
        try:
            concepts = {
                str(c["name"]): ConceptSpec(
                    c["n_categories"] if c["n_categories"] == AUTO else int(c["n_categories"]),
                    tuple(c["modalities"]),
                    None if c["weights"] is None else tuple(c["weights"]),
                    c["word_modality"],
                    bool(c["retain_word_mass"]),
                    str(c["model"]),
                    int(c["max_categories"]),
                )
                for c in meta["concepts"]
            }
            model = cls(concepts, **meta["params"])
            model.vocabulary_size_ = meta["vocabulary_size"]
            classes = {name: concept_model_class(kind) for name, kind in meta["models"].items()}
        except (KeyError, TypeError, AttributeError, ValueError) as exc:
            raise ModelFileError(f"{path}: corrupt MultilayerMLDA model ({exc})") from exc
        root = Path(path)
        model.lower_ = {name: classes[name].load(root / f"lower_{name}") for name in concepts}
        model.top_ = classes[TOP].load(root / "top")
        model._fitted = True
        if model.top_.n_categories != model.n_top or any(
            model.lower_[name].n_categories != spec.n_categories for name, spec in concepts.items()
        ):
            raise ModelFileError(
                f"{path}: corrupt MultilayerMLDA model (the saved models do not match the concepts)"
            )
        return model

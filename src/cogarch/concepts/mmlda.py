"""Multilayer multimodal LDA (mMLDA) by message passing (paper Eqs. 8–10, Algorithm 1).

Lower concept models (the paper's object, motion and reward; MLDAs in the paper, any registered
:class:`~cogarch.concepts.ConceptModel` here) categorise their own modalities; a top MLDA
takes their posteriors as its modalities (Eq. 8) and sends each lower concept its prediction back
(Eq. 9), which the lower MLDA multiplies into its Gibbs conditional (Eq. 10). The modules are
joined by a :class:`~cogarch.graph.Graph`; a round updates the lower modules, then the top, then
any coupled modules (the BHMM of the language module), and ``n_rounds`` rounds make one learning
or recognition call. Sampler state is kept across rounds (warm start). Without the top concept
(``TopConfig.enabled = false``) the lower concepts learn alone, with only the coupled modules
between them.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from cogarch.agent_config import SamplerConfig, TopConfig
from cogarch.concepts.base import (
    ConceptFactory,
    ConceptModel,
    ConceptSpec,
    concept_model_class,
    registered_name,
    registry_factory,
)
from cogarch.concepts.modules import (
    LowerConceptModule,
    Observations,
    TopConceptModule,
    n_docs,
    warm_start,
)
from cogarch.config import from_mapping, to_mapping
from cogarch.errors import ConfigError, InputError, ModelFileError, NotFittedError
from cogarch.graph import Graph, Module, Phase
from cogarch.names import AUTO, TOP
from cogarch.persistence import as_generator, load_directory, save_directory

_KIND = "MultilayerMLDA"
#: Recognition of fewer rows than this runs the lower MLDAs one after the other: their 20
#: sweeps of a few rows cost less than handing them to threads (a step's recognition 4.6 ms
#: alone against 6.3 ms threaded; even at 50 rows threads gain nothing, at 500 about 8 %).
_THREADED_ROWS = 64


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


_TOP = TopConfig()
_SAMPLER = SamplerConfig()
#: The top concept's settings as a model saved before the sections were kept whole names them.
_FLAT_TOP = {"n_top": "n_categories", "top_weight": "weight", "top_model": "model",
             "max_top": "max_categories"}  # fmt: skip


def _sections(meta: Mapping[str, Any]) -> tuple[TopConfig, SamplerConfig]:
    """The top and sampler sections of a saved mMLDA's ``model.json``; a model saved before
    they were kept whole has their settings flat in ``params``."""
    if "params" in meta:
        sampler = dict(meta["params"])
        top = {new: sampler.pop(old) for old, new in _FLAT_TOP.items()}
    else:
        sampler, top = meta["sampler"], meta["top"]
    return from_mapping(TopConfig, top, "top."), from_mapping(SamplerConfig, sampler, "sampler.")


class MultilayerMLDA:
    """mMLDA: lower concept models + a top one on a message-passing graph (Eqs. 8–10).

    Parameters
    ----------
    concepts:
        Lower concepts by name (the paper's are object, motion and reward); each spec's
        ``model`` names its registered concept model.
    top:
        :class:`~cogarch.agent_config.TopConfig`: the top concept's categories (24 in the
        paper, or ``"auto"``, at most ``max_categories``), the ω of each of its modalities
        (``weight``: a lower posterior is scaled to this many tokens), its registered model,
        and whether there is one (``enabled``; without it each lower concept learns alone,
        nothing is sent between them, and no ``"top"`` posterior is given).
    sampler:
        :class:`~cogarch.agent_config.SamplerConfig`: the rounds of message passing per
        learning call (``n_rounds``, 5 in Algorithm 1) and per recognition
        (``n_recognition_rounds``), and the settings every concept model is built with
        (``alpha``, ``beta``, ``n_iter``, ``n_recognition_iter``, ``n_init``, ``gamma``,
        ``seat_sweeps``, ``split_merge``; :class:`~cogarch.concepts.MLDA`). Its
        ``refit_episodes`` is the agent's (:class:`~cogarch.agent.IntegratedModel`).
    random_state:
        Seed or generator. Each concept model gets its own child stream spawned from it; with
        an int, every :meth:`fit` starts from it (the same data give the same model).
    n_jobs:
        Threads for the lower MLDAs, which update concurrently (they are independent given the
        top's message); ``None`` uses every core; a recognition of fewer than 64 rows uses one.
        Results do not depend on it.
    lower_factory, top_factory:
        Build a concept's model, ``factory(name, spec, sampler, rng)``; by default the class
        registered under the spec's ``model`` name (:func:`~cogarch.concepts.registry_factory`).
        A factory's models are saved with their class's registered name, so that
        :meth:`load` finds the class again.
    """

    def __init__(
        self,
        concepts: Mapping[str, ConceptSpec],
        *,
        top: TopConfig = _TOP,
        sampler: SamplerConfig = _SAMPLER,
        random_state: int | np.random.Generator | None = None,
        n_jobs: int | None = None,
        lower_factory: ConceptFactory | None = None,
        top_factory: ConceptFactory | None = None,
    ) -> None:
        self.concepts = concepts
        self.top = top
        self.sampler = sampler
        self.random_state = random_state
        self.n_jobs = n_jobs
        self.lower_factory = lower_factory
        self.top_factory = top_factory

    # ------------------------------------------------------------------ construction
    @property
    def concept_specs_(self) -> Mapping[str, ConceptSpec]:
        """The lower concepts in use."""
        return dict(self.concepts)

    @property
    def top_spec_(self) -> ConceptSpec | None:
        """The top concept: its modalities are the lower concepts' posteriors (Eq. 8); ``None``
        without one (``top.enabled = false``)."""
        if not self.top.enabled:
            return None
        names = tuple(self.concept_specs_)
        return ConceptSpec(
            self.top.n_categories,
            names,
            (self.top.weight,) * len(names),
            None,
            model=self.top.model,
            max_categories=self.top.max_categories,
        )

    def _build(self) -> None:
        specs = self.concept_specs_
        if not specs:
            raise ConfigError("at least one lower concept is needed")
        streams = as_generator(self.random_state).spawn(len(specs) + 1)
        lower_factory = self.lower_factory or registry_factory
        top_factory = self.top_factory or registry_factory
        self.lower_: dict[str, ConceptModel] = {
            name: lower_factory(name, spec, self.sampler, streams[i])
            for i, (name, spec) in enumerate(specs.items())
        }
        # the streams of the models that learn a concept again from scratch (LowerConceptModule)
        self._restart_streams = {name: streams[i].spawn(1)[0] for i, name in enumerate(specs)}
        top_spec = self.top_spec_
        self.top_: ConceptModel | None = (
            None if top_spec is None else top_factory(TOP, top_spec, self.sampler, streams[-1])
        )
        self.vocabulary_size_: int | None = None
        self._fitted = False  # the first learning call after a build learns from scratch

    def _graph(
        self, phase: Phase, couplings: Sequence[Coupling], threaded: bool = True
    ) -> tuple[Graph, list, dict[str, LowerConceptModule], TopConceptModule | None]:
        """The graph of Fig. 4A for ``phase``, its round schedule, and its lower and top
        modules (no top module, and no P1 / P2 edge, without the top concept). Its lower
        modules update in ``n_jobs`` threads, or in one without ``threaded``."""
        specs = self.concept_specs_
        graph = Graph(max_workers=(self.n_jobs or os.cpu_count() or 1) if threaded else 1)
        lower = {
            name: LowerConceptModule(name, spec, self.lower_[name], self.vocabulary_size_)
            for name, spec in specs.items()
        }
        for module in lower.values():
            graph.add(module)
        top = None
        if self.top_ is not None:
            top = TopConceptModule(self.top_, {n: s.n_slots for n, s in specs.items()})
            graph.add(top)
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
        middle = [tuple(specs)] if top is None else [tuple(specs), top.name]
        return graph, [*before, *middle, *after], lower, top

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
    def fit(
        self,
        data: Observations,
        couplings: Sequence[Coupling] = (),
        n_iter: int | None = None,
        start: Mapping[str, np.ndarray] | None = None,
    ) -> MultilayerMLDA:
        """Learn from scratch: Algorithm 1's ``n_rounds`` rounds on ``data``.

        ``data`` maps a modality name (``vision``, ``motion``, ``reward``, ``words``, …) to an
        ``(n_docs, dim)`` array; a modality shared by several concepts (the words) is given once.
        ``n_iter`` replaces, for this fit, the sweeps of every learning call of the concept
        models (each chain's and each round's; ``sampler.n_iter`` by default): the agent's batch
        start gives fewer where it re-learns more steps
        (:attr:`~cogarch.agent_config.SamplerConfig.refit_sweeps`). A concept model whose
        ``partial_fit`` and ``resample`` take no ``n_iter`` keyword learns with its own.
        ``start`` maps every concept and ``"top"`` to the rows of a warm start
        (:meth:`~cogarch.concepts.MLDA.fit`: one chain from them instead of the random
        restarts; the agent's batch start gives the posteriors of its previous re-learning);
        with it, a concept with linked words learns with them from the first round, as
        online, instead of learning again when the links change.
        """
        if start is not None:
            missing = sorted(
                {*self.concept_specs_, *([TOP] if self.top_spec_ else [])} - set(start)
            )
            if missing:
                raise InputError(f"start has no rows for {missing}")
            if hasattr(self, "lower_"):  # a model that takes no start fails before the build
                for name, model in self._models().items():
                    warm_start(model, start[name])
        self._build()
        return self._learn(data, couplings, n_iter, start)

    def partial_fit(self, data: Observations, couplings: Sequence[Coupling] = ()) -> MultilayerMLDA:
        """Online learning of one episode: earlier documents stay fixed in every MLDA.

        A lower concept with ``n_categories = "auto"`` only seats the episode's documents in
        the first round and samples them from the second (:meth:`LowerConceptModule.learn`).
        Learning from scratch, a concept to which a coupling sends the words linked to it (the
        language module's, :class:`~cogarch.language.Language` ``restart_on_links``) first
        learns without its words and learns again from scratch, by a fresh model of its kind,
        whenever those links change (:meth:`LowerConceptModule.learn`).
        """
        return self._learn(data, couplings, None, None)

    def _learn(
        self,
        data: Observations,
        couplings: Sequence[Coupling],
        n_iter: int | None,
        start: Mapping[str, np.ndarray] | None,
    ) -> MultilayerMLDA:
        """The learning call of :meth:`fit` and :meth:`partial_fit` (``n_iter``, ``start``:
        :meth:`fit`)."""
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
        warm = {} if start is None else start
        for name, module in lower.items():
            fresh = not online and start is None and name in linked
            restart = self._restarter(name) if fresh else None
            module.learn(data, online and module.spec.auto, restart, n_iter, warm.get(name))
        if top is not None:
            top.learn(n_iter, warm.get(TOP))
        graph.run(schedule, self.sampler.n_rounds)
        self.lower_.update({name: module.model for name, module in lower.items()})
        self._fitted = True
        return self

    def _restarter(self, name: str) -> Callable[[], ConceptModel]:
        """A factory of fresh models of lower concept ``name``, to learn it again from scratch
        when the words linked to it change (:meth:`LowerConceptModule.learn`); each draws its
        stream from the concept's restart stream."""
        factory = self.lower_factory or registry_factory
        spec, sampler, stream = self.concept_specs_[name], self.sampler, self._restart_streams[name]
        return lambda: factory(name, spec, sampler, stream.spawn(1)[0])

    # ------------------------------------------------------------------ recognition
    def transform(
        self, data: Observations, couplings: Sequence[Coupling] = ()
    ) -> dict[str, np.ndarray]:
        """Posteriors of every concept and of the top for new data (frozen parameters).

        Lower and top alternate ``sampler.n_recognition_rounds`` times (Appendix B), each lower
        update using the top's latest Eq. 9 prediction as its Eq. 10 prior; a lower concept whose
        modalities are all missing therefore returns the top's prediction, which is how words
        alone predict an object, or vision alone predicts words.
        Returns ``{concept: (n, K_C), "top": (n, K)}`` (K_max columns under ``"auto"``).
        Without the top concept, each lower concept recognises its own modalities once (there
        is no message to alternate with; one with none observed gets a uniform posterior), and
        there is no ``"top"`` entry.
        """
        self._check_fitted()
        self._check_words(data)
        threaded = n_docs(data) >= _THREADED_ROWS
        graph, schedule, lower, top = self._graph(Phase.RECOGNIZE, couplings, threaded)
        for module in lower.values():
            module.recognize(data)
        if top is not None:
            top.recognize()
        graph.run(schedule, 1 if top is None else self.sampler.n_recognition_rounds)
        out = {name: module.last_posterior_ for name, module in lower.items()}
        if top is not None:
            out[TOP] = top.last_theta_
        return out

    def predict_modality(self, concept: str, modality: str, posterior: np.ndarray) -> np.ndarray:
        """``P(w^m | ·)`` of one modality of a lower concept, from a posterior over its
        categories (Appendix B step 5), ``(n, dim_m)``."""
        return self.lower_[concept].predict_modality(self._index(concept, modality), posterior)

    def predict_concept(self, concept: str, top_posterior: np.ndarray) -> np.ndarray:
        """``P(z^C | z̄) = Σ_k z̄_k φ^{top,C}_k`` (Eq. 9; Eq. 1's and Eq. 2's inner term)."""
        return self._top().predict_modality(self._concept_index(concept), top_posterior)

    def _top(self) -> ConceptModel:
        """The learnt top concept model, or a ConfigError when there is none."""
        self._check_fitted()
        if self.top_ is None:
            raise ConfigError(
                "top.enabled: this mMLDA has no top concept (top.enabled = false), so nothing "
                "predicts a lower concept from it"
            )
        return self.top_

    @property
    def n_docs_(self) -> int:
        """Rows learnt so far (every concept model holds each of them)."""
        self._check_fitted()
        return next(iter(self.lower_.values())).n_docs_

    def recognize_concept(self, concept: str, data: Observations) -> np.ndarray:
        """``P(z^C | observed)`` of one lower concept from its own modalities alone, without the
        top's message (Eq. 2's ``ẑ^O_ID``); missing modalities are left out."""
        self._check_fitted()
        modalities = self.concept_specs_[self._concept(concept)].modalities
        return self.lower_[concept].transform([data.get(m) for m in modalities])

    def posteriors(self) -> dict[str, np.ndarray]:
        """``P(z | row)`` of every row learnt, per lower concept and for the top (when there
        is one), ``(n, K)``."""
        return {name: model.posterior() for name, model in self._models().items()}

    def _models(self) -> dict[str, ConceptModel]:
        """Every learnt concept model by name: the lower ones, then the top when there is one."""
        self._check_fitted()
        return {**self.lower_} if self.top_ is None else {**self.lower_, TOP: self.top_}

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
        out = {}
        for name, model in self._models().items():
            used = getattr(model, "n_categories_in_use_", None)
            if used is None:
                used = np.unique(model.posterior().argmax(axis=1)).size
            out[name] = int(used)
        return out

    def summary(self) -> str:
        """One line per concept and the top: its categories in use out of those it holds."""
        specs = {**self.concept_specs_}
        if self.top_spec_ is not None:
            specs[TOP] = self.top_spec_
        lines = []
        for name, used in self.n_categories_in_use_.items():
            spec = specs[name]
            held = f"at most {spec.n_slots} (auto)" if spec.auto else f"{spec.n_slots}"
            lines.append(f"{name}: {used} categories in use of {held}")
        return "\n".join(lines)

    @property
    def log_likelihood_(self) -> dict[str, list[float]]:
        """The log joint of every MLDA after each of its sweeps (Fig. 11)."""
        return {name: list(model.log_likelihood_) for name, model in self._models().items()}

    # ------------------------------------------------------------------ persistence
    def save(self, path: str | os.PathLike[str]) -> None:
        """Save as a model directory: ``model.json`` + ``lower_<concept>/`` + ``top/`` (when
        there is a top concept)."""
        models = self._models()
        # A list, not a mapping: the JSON is written with sorted keys, and the order of the
        # concepts is the order of the top MLDA's modalities (Eq. 8).
        concepts = [{"name": name, **asdict(spec)} for name, spec in self.concept_specs_.items()]
        meta = {
            "top": to_mapping(self.top),
            "sampler": to_mapping(self.sampler),
            "concepts": concepts,
            "vocabulary_size": self.vocabulary_size_,
            "models": {name: registered_name(m) for name, m in models.items()},
        }
        children = {f"lower_{name}": model.save for name, model in self.lower_.items()}
        if self.top_ is not None:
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
            top, sampler = _sections(meta)
            model = cls(concepts, top=top, sampler=sampler)
            model.vocabulary_size_ = meta["vocabulary_size"]
            classes = {name: concept_model_class(kind) for name, kind in meta["models"].items()}
            if set(classes) != {*concepts, *([TOP] if top.enabled else [])}:
                raise ValueError(f"models of {sorted(classes)}")
        except (KeyError, TypeError, AttributeError, ValueError) as exc:
            raise ModelFileError(f"{path}: corrupt MultilayerMLDA model ({exc})") from exc
        root = Path(path)
        model.lower_ = {name: classes[name].load(root / f"lower_{name}") for name in concepts}
        model.top_ = classes[TOP].load(root / "top") if top.enabled else None
        model._fitted = True
        expected = {name: spec.n_categories for name, spec in concepts.items()}
        if top.enabled:
            expected[TOP] = top.n_categories
        if any(m.n_categories != expected[name] for name, m in model._models().items()):
            raise ModelFileError(
                f"{path}: corrupt MultilayerMLDA model (the saved models do not match the concepts)"
            )
        return model

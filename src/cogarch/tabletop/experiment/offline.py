"""Models 1 and 2 (paper §5.2): learnt from scratch on all training steps and evaluated, in the
background of the rest of the protocol.

The paper compares the robot's words with two models learnt offline on every training step:
model 1 with the BHMM, model 2 without it (all words sent to every concept). They serve Table 2
(with the robot's own model), Figs. 10–13 and nothing else: no step of the protocol after them
reads them. So :func:`start` learns and evaluates them in a thread of their own while the robot,
in the caller's thread, follows instructions (§6) with its online model in the world, and
:meth:`OfflineRun.result` waits for them. Nothing is shared that either side writes to: the
offline models start from their own seed, read the training episodes, the test episode and the
vocabulary without changing them, and never touch the online model, the world or their random
streams; the Gibbs kernels release the GIL. The results are therefore those of the models
learnt and evaluated after the instructions, one after the other (tests/test_experiment.py
learns them alone and compares).
"""

from __future__ import annotations

from collections.abc import Callable, Collection, Sequence
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass
from typing import Any

from cogarch.agent import AgentConfig, IntegratedModel
from cogarch.experience import Episode
from cogarch.language.vocabulary import Vocabulary
from cogarch.results_schema import LogLikelihood
from cogarch.tabletop.experiment import evaluate
from cogarch.tabletop.experiment.results import (
    BhmmGraph,
    ConceptSpace,
    Generation,
    Understanding,
)

__all__ = ["OfflineEvaluations", "OfflineRun", "fit_offline", "start"]

#: The offline models, in the order of the paper's figures.
MODELS = ("model1", "model2")


@dataclass(frozen=True)
class OfflineEvaluations:
    """Models 1 and 2 and what the paper reports of them (the fields of ExperimentResults)."""

    models: dict[str, IntegratedModel]
    understanding: dict[str, Understanding]
    generation: Generation
    log_likelihood: dict[str, LogLikelihood]
    concept_space: dict[str, ConceptSpace]
    bhmm_graph: BhmmGraph


def fit_offline(
    vocabulary: Vocabulary, agent: AgentConfig, episodes: Sequence[Episode], seed: int
) -> dict[str, IntegratedModel]:
    """Models 1 and 2 (``agent`` with and without the BHMM) learnt from scratch on ``episodes``
    with ``seed``, in two threads at once. Each starts from the same seed and shares nothing it
    writes to (the vocabulary is only read), and the Gibbs kernels release the GIL, so the models
    are those learnt one after the other, in about half the time on two cores (the top concept
    and the BHMM of one model run while the other's lower concepts sample)."""

    def fit(language: bool) -> IntegratedModel:
        offline_agent = agent.with_changes({"language": {"enabled": language}})
        return IntegratedModel(vocabulary, offline_agent, random_state=seed).fit(episodes)

    with ThreadPoolExecutor(2, thread_name_prefix="cogarch-offline") as pool:
        futures = {key: pool.submit(fit, key == "model1") for key in MODELS}
        return {key: future.result() for key, future in futures.items()}


def evaluate_offline(
    models: dict[str, IntegratedModel],
    train_truth: dict[str, list[str]],
    test_episode: Episode,
    test_truth: dict[str, list[str]],
    sentences: Sequence[tuple[str, str, str, str]],
    heard: Collection[str],
    parse: Callable[[str], Any],
) -> OfflineEvaluations:
    """Table 2 (Fig. 12), Fig. 10 (model 1's sentences of the test episode, judged by
    ``parse``), Fig. 11 and Fig. 13 of the offline ``models``, each model's categories named
    after the training truth first (:func:`cogarch.tabletop.experiment.evaluate.concept_names`)."""
    for m in models.values():
        posts = m.learnt_posteriors()
        evaluate.name_unlabelled(m, evaluate.concept_names(m, posts, train_truth))
    model1 = models["model1"]
    return OfflineEvaluations(
        models=models,
        understanding={k: evaluate.understanding(m, sentences, heard) for k, m in models.items()},
        generation=evaluate.generation(model1, test_episode, test_truth, parse),
        log_likelihood={k: m.log_likelihood_ for k, m in models.items()},
        concept_space={k: evaluate.concept_space(m, sentences) for k, m in models.items()},
        bhmm_graph=evaluate.bhmm_graph(model1.language_.bhmm, model1.vocabulary.words),
    )


class OfflineRun:
    """Models 1 and 2 being learnt and evaluated in a background thread (module docstring)."""

    def __init__(self, future: Future[OfflineEvaluations], pool: ThreadPoolExecutor) -> None:
        self._future = future
        self._pool = pool

    def result(self) -> OfflineEvaluations:
        """Wait for the offline models and their evaluations (re-raises their error)."""
        try:
            return self._future.result()
        finally:
            self._pool.shutdown(wait=False)

    def cancel(self) -> None:
        """Give up on the offline models (the caller failed): the thread finishes its current
        fit, and nothing of it is kept."""
        self._future.cancel()
        self._pool.shutdown(wait=False, cancel_futures=True)


def start(
    vocabulary: Vocabulary,
    agent: AgentConfig,
    episodes: Sequence[Episode],
    seed: int,
    **evaluation: Any,
) -> OfflineRun:
    """Learn models 1 and 2 on ``episodes`` (:func:`fit_offline`) and evaluate them
    (:func:`evaluate_offline`, with ``evaluation`` its other arguments) in a background
    thread; the caller gets the result from :meth:`OfflineRun.result`."""
    pool = ThreadPoolExecutor(1, thread_name_prefix="cogarch-offline-models")

    def learn_and_evaluate() -> OfflineEvaluations:
        models = fit_offline(vocabulary, agent, episodes, seed)
        return evaluate_offline(models, **evaluation)

    return OfflineRun(pool.submit(learn_and_evaluate), pool)

"""The language module on the graph: P3C, BHMM, P4C and Eq. 11 (paper §3.4, Algorithm 1).

P3C (concept → BHMM) is the mutual information between each word and each category of a
concept, computed from the word-modality counts ``N_vk`` of the lower MLDA; it yields the
word → concept map that initialises the BHMM's concept states. P4C (BHMM → concept) is the word
weighting of Eq. 11, ``w^{wC} ∝ w^w P(w^w | s_C)``, which gives each lower MLDA the words of its
own concept. Count matrices are ``(V, K)``, words × categories, as the lower modules send them.

:class:`Language` joins a BHMM to a :class:`~cogarch.concepts.MultilayerMLDA` (it is a
:class:`~cogarch.concepts.Coupling`). Learning follows Algorithm 1: every round the lower MLDAs
update, then the top, then the BHMM module, which reads P3C from the lower modules' word counts,
updates the BHMM and sends P4C back; the lower modules re-weight their words with it in the next
round. The update is online (§4, :meth:`BHMM.partial_fit`): the first round of an episode adds
its utterances to the BHMM, the earlier utterances keeping their states, and the later rounds
continue that sample warm (:meth:`BHMM.resample`); with ``online=False`` every round re-learns
the BHMM from scratch on every utterance so far, from the P3C initialisation (as the author's
code re-initialises it at every outer iteration). In recognition the module only sends the
Eq. 11 weights of the learnt BHMM, before the lower modules update.

Learning from scratch (``restart_on_links``, the default), the module also sends each lower
module the words it links to that module's concept (:func:`linked_words`), and Algorithm 1's
start ``w^{wC} ← w^w`` is replaced: the lower concept models first learn without their words,
and learn again from scratch, without the top's message, whenever the words linked to their
concept change (:class:`~cogarch.concepts.modules.LowerConceptModule`). Started from every
word of a sentence, a concept whose sensor says little takes the word structure that is most
salient (another concept's words) and keeps it: its documents of a hundred tokens and more,
and the top's message multiplied into each of their tokens (Eq. 10), hold every category
where the first round put it (docs/small_data.md).

``Language(vocabulary, bhmm=None)`` is the paper's model 2 (no BHMM, ``w^{wC} = w^w`` in
learning and recognition) from the same code.
"""

from __future__ import annotations

import os
import warnings
from collections.abc import Mapping, Sequence
from enum import StrEnum
from typing import Any

import numpy as np

from cogarch.agent_config import LanguageConfig, section_keywords
from cogarch.errors import InputError, InternalError, ModelFileError
from cogarch.graph import Message, Module, Phase, Port
from cogarch.language.bhmm import BHMM
from cogarch.language.vocabulary import Sentence, UnknownWordsWarning, Vocabulary
from cogarch.persistence import load_directory, save_directory

__all__ = [
    "FUNCTION_WORD",
    "BHMMModule",
    "Language",
    "Weighting",
    "concept_scores",
    "linked_words",
    "mutual_information",
    "word_concepts",
    "word_information",
    "word_weights",
]

#: The concept index :func:`word_concepts` gives a word linked to no concept.
FUNCTION_WORD = -1


class Weighting(StrEnum):
    """The two normalisations of Eq. 11's ``P(w | s_C)`` (:func:`word_weights`)."""

    STATE = "state"
    WORD = "word"


_KIND = "Language"
_LOG_EPSILON = 1e-8  # the author's ε inside the logarithm of §3.4.1


def _weighting(weighting: str) -> Weighting:
    try:
        return Weighting(weighting)
    except ValueError:
        choices = [w.value for w in Weighting]
        raise InputError(f"weighting must be one of {choices}, got {weighting!r}") from None


def _check_counts(counts: np.ndarray) -> np.ndarray:
    n = np.asarray(counts, dtype=np.float64)
    if n.ndim != 2 or not np.all(np.isfinite(n)) or np.any(n < 0):
        raise InputError("word counts must be a finite, non-negative (V, K) array")
    if n.sum() <= 0:
        raise InputError("word counts are all zero: the concept has seen no words")
    return n


def mutual_information(counts: np.ndarray) -> np.ndarray:
    """``I(v; k | C)`` for every word v and category k (§3.4.1), shape ``(V, K)``.

    ``counts`` is the ``(V, K)`` word-modality count matrix ``N_vk`` of a lower MLDA. "The
    token is word v" and "the token is in category k" are two binary events with
    ``p11 = N_vk / N``, ``p01 = (N_·k − N_vk) / N``, ``p10 = (N_v· − N_vk) / N``,
    ``p00 = 1 − p11 − p01 − p10``, and ``I = Σ_ab p_ab log(p_ab / (p_a· p_·b) + ε)`` (ε = 1e-8
    as in the author's code; terms with p_ab = 0 are 0).
    """
    p11 = _check_counts(counts) / np.sum(counts)
    p_word = p11.sum(axis=1, keepdims=True)  # P(token is word v)
    p_cat = p11.sum(axis=0, keepdims=True)  # P(token is in category k)
    p10 = p_word - p11  # word v, another category
    p01 = p_cat - p11  # category k, another word
    p00 = 1.0 - p11 - p10 - p01
    info = np.zeros_like(p11)
    for joint, a, b in (
        (p11, p_word, p_cat),
        (p10, p_word, 1.0 - p_cat),
        (p01, 1.0 - p_word, p_cat),
        (p00, 1.0 - p_word, 1.0 - p_cat),
    ):
        joint = np.clip(joint, 0.0, None)
        ratio = np.divide(joint, a * b, out=np.zeros_like(joint), where=joint > 0)
        info += np.where(joint > 0, joint * np.log(ratio + _LOG_EPSILON), 0.0)
    return info


def concept_scores(
    word_counts: Sequence[np.ndarray], threshold: float = LanguageConfig.mi_threshold
) -> np.ndarray:
    """P3C: ``score_C(v) = max_k I(v; k | C)`` per word and concept, zero below τ (§3.4.1).

    ``word_counts`` holds one ``(V, K_C)`` count matrix per concept. Returns the
    ``(V, n_concepts)`` scores with every score below ``threshold`` (τ, 0.008 as in the author's
    code) set to 0, i.e. the author's list of (score, concept) pairs with score ≥ τ: the BHMM's
    initialisation (:meth:`BHMM.fit`, ``concept_scores``).
    """
    if not threshold >= 0:
        raise InputError(f"threshold must be >= 0, got {threshold!r}")
    _check_vocabulary(word_counts)
    scores = np.stack([mutual_information(c).max(axis=1) for c in word_counts], axis=1)
    return np.where(scores >= threshold, scores, 0.0)


def word_concepts(scores: np.ndarray) -> np.ndarray:
    """The word → concept map ``c*(v) = argmax_C score_C(v)``, or :data:`FUNCTION_WORD` (-1).

    ``scores`` comes from :func:`concept_scores` (already thresholded at τ).
    """
    scores = np.asarray(scores)
    return np.where(scores.max(axis=1) > 0, scores.argmax(axis=1), FUNCTION_WORD)


def word_information(word_counts: Sequence[np.ndarray]) -> np.ndarray:
    """How much each word tells about each concept's category, in [0, 1], shape ``(V, C)``.

    ``1 − H(K | v) / H(K)`` from the word–category counts ``N_vk`` of concept C: the fraction of
    the uncertainty about the category that hearing word v removes (its terms average to the
    mutual information, ``Σ_v P(v) (H(K) − H(K | v)) = I(W; K)``), clipped at 0 for a word
    that leaves the category more uncertain than before. Unlike the binary-event MI of P3C it is
    small for a word that only says "not category k" (a particle absent from one kind of
    sentence) and 1 for a word that names the category. A word never counted gets 0. This is
    what :meth:`BHMM.link_concepts` links states with.
    """
    _check_vocabulary(word_counts)
    columns = []
    for counts in word_counts:
        n = _check_counts(counts)
        n_word = n.sum(axis=1, keepdims=True)
        p_given_word = np.divide(n, n_word, out=np.zeros_like(n), where=n_word > 0)
        h_word = -np.sum(p_given_word * np.log(np.where(p_given_word > 0, p_given_word, 1)), axis=1)
        p_cat = n.sum(axis=0) / n.sum()
        h_cat = -np.sum(p_cat[p_cat > 0] * np.log(p_cat[p_cat > 0]))
        if h_cat <= 0:
            columns.append(np.zeros(n.shape[0]))  # one category: nothing to tell
            continue
        info = np.clip(1.0 - h_word / h_cat, 0.0, 1.0)
        columns.append(np.where(n_word[:, 0] > 0, info, 0.0))
    return np.stack(columns, axis=1)


def _check_vocabulary(word_counts: Sequence[np.ndarray]) -> None:
    if len(word_counts) == 0:
        raise InputError("need the word counts of at least one concept")
    sizes = {np.shape(c)[0] for c in word_counts}
    if len(sizes) != 1:
        raise InputError(f"the concepts' word counts disagree on the vocabulary size: {sizes}")


def word_weights(
    bhmm: BHMM,
    concept: str,
    weighting: Weighting | str = LanguageConfig.weighting,
    epsilon: float = LanguageConfig.epsilon,
) -> np.ndarray:
    """P4C: the per-word factor of Eq. 11, ``w^{wC}_v = w^w_v · weight_v``, shape ``(V,)``.

    With S_C the states linked to concept C (``BHMM.states_of``; its designated state and any
    other state :meth:`BHMM.link_concepts` linked to it) and ``N_sv`` the BHMM's emission counts:

    - ``Weighting.STATE`` (default, the author's code, §3.4.3): the probability that word v is in a
      state of C, ``(Σ_{s∈S_C} N_sv + |S_C| ε) / (Σ_s N_sv + S ε)`` with ε = 0.01 (the sum over
      the S hidden states). Before the BHMM has seen a word, every concept gets the same weight,
      which is Algorithm 1's ``w^{wC} ← w^w``;
    - ``Weighting.WORD``: the emission probability of Eq. A-10, ``P(v | S_C)``, of the states
      of C taken together, ``(Σ_{s∈S_C} N_sv + δ) / (Σ_{s∈S_C} N_s + Vδ)``.

    Only the relative weights within a sentence matter: the lower MLDA normalises each row.
    """
    weighting = _weighting(weighting)
    if not epsilon > 0:
        raise InputError(f"epsilon must be > 0, got {epsilon!r}")
    states = bhmm.states_of(concept)
    counts = bhmm.emission_counts_.astype(np.float64)
    in_concept = counts[states].sum(axis=0)
    if weighting is Weighting.STATE:
        total = counts[1 : bhmm.n_states + 1].sum(axis=0)
        return (in_concept + len(states) * epsilon) / (total + bhmm.n_states * epsilon)
    delta = float(bhmm.delta)
    return (in_concept + delta) / (in_concept.sum() + bhmm.n_words_ * delta)


def linked_words(bhmm: BHMM, concept: str) -> np.ndarray:
    """The words the BHMM links to ``concept``: most of their tokens are in its states (the
    states whose emissions give P4C, §3.4.3).

    A ``(V,)`` array of 0 and 1, ``1`` where ``Σ_{s∈S_C} N_sv > Σ_s N_sv / 2`` (S_C as in
    :func:`word_weights`); a word no sentence holds is linked to no concept.
    """
    counts = bhmm.emission_counts_.astype(np.float64)
    in_concept = counts[bhmm.states_of(concept)].sum(axis=0)
    return (in_concept > counts[1 : bhmm.n_states + 1].sum(axis=0) / 2).astype(np.float64)


class BHMMModule(Module):
    """The BHMM on the message-passing graph (Algorithm 1's "update BHMM", P3C in, P4C out).

    Ports, per concept C: in ``C`` (counts, ``(V, K_C)``, optional): the lower module's word
    counts ``N_vk`` (P3C); in ``C_posterior`` (categorical, ``(n, K_C)``, optional): its category
    posteriors of the episode's documents (the P1C message, also sent to the top), with which the
    words' information about C is measured (:meth:`Language.fit_bhmm`); out ``C`` (weights,
    ``(V,)``): the Eq. 11 factor :func:`word_weights` (P4C); with ``restart_on_links``, out
    ``C_links`` (weights, ``(V,)``, 0 or 1): :func:`linked_words`.
    """

    def __init__(self, language: Language, phase: Phase | str, name: str = "bhmm") -> None:
        self.name = name
        self.language = language
        self.phase = Phase(phase)
        v = len(language.vocabulary)
        self.inputs = {}
        for c in language.concepts:
            self.inputs[c] = Port(c, "counts", (v, None), required=False)
            posterior = f"{c}_posterior"
            self.inputs[posterior] = Port(posterior, "categorical", (None, None), required=False)
        self.outputs = {c: Port(c, "weights", (v,)) for c in language.concepts}
        if language.restart_on_links:
            for c in language.concepts:
                self.outputs[f"{c}_links"] = Port(f"{c}_links", "weights", (v,))

    def update(self, inbox: Mapping[str, Message]) -> Mapping[str, np.ndarray]:
        language = self.language
        if self.phase is Phase.LEARN:
            names = [p for c in language.concepts for p in (c, f"{c}_posterior")]
            missing = [p for p in names if p not in inbox]
            if missing:
                raise InternalError(f"module {self.name!r} has no message yet on {missing}")
            language.fit_bhmm(
                [inbox[c].data for c in language.concepts],
                [inbox[f"{c}_posterior"].data for c in language.concepts],
            )
        if not language.bhmm.is_fitted:
            return {}  # nothing learnt yet: the lower modules keep w^{wC} = w^w
        sent = {c: language.word_weights(c) for c in language.concepts}
        if language.restart_on_links:
            sent.update({f"{c}_links": linked_words(language.bhmm, c) for c in language.concepts})
        return sent


class Language:
    """The language module: vocabulary, data seen, BHMM and its messages (§3.4, §4).

    The defaults are :class:`~cogarch.agent_config.LanguageConfig`'s (:meth:`from_config`).

    Parameters (all but ``vocabulary`` keyword-only)
    ------------------------------------------------
    vocabulary:
        The words (fixed: the word modalities of the mMLDA have its size). Unknown words in
        learning are left out with a warning. Empty only without a BHMM (concepts without
        words).
    bhmm:
        The BHMM to learn (its ``concepts`` name the lower concepts it couples to), or ``None``
        for the paper's model 2.
    threshold:
        τ of the P3C word → concept map (§3.4.1).
    weighting, epsilon:
        The Eq. 11 normalisation (:func:`word_weights`).
    link_threshold:
        Information a non-designated state needs to be linked to a concept
        (:meth:`BHMM.link_concepts`).
    modality:
        Name of the word modality of the mMLDA's observations.
    online:
        Learn the BHMM online (:meth:`fit_bhmm`: the earlier utterances keep their states); False
        re-learns it from scratch on every utterance in every round.
    refit_episodes:
        With ``online``, the first ``refit_episodes`` learning calls still re-learn the BHMM
        from scratch in every round; the online rule takes over after them. This is the batch
        initialisation of o-LDA (Canini, Shi & Griffiths 2009, "Online inference of topics with
        latent Dirichlet allocation"): an online sampler's early assignments are made while the
        concepts are still poor and are never revisited, and a few episodes of sentences cost
        little to re-learn. docs/tuning.md measures it.
    restart_on_links:
        Learning from scratch, the lower concept models first learn without their words and
        learn again from scratch whenever the words the BHMM links to their concept change
        (:func:`linked_words`, sent with P4C); False keeps Algorithm 1's start, every concept
        reading every word (``w^{wC} ← w^w``) until the first P4C message. docs/small_data.md.

    Attributes: ``sequences_`` (every utterance learnt, as word ids), ``bags_`` (the bag of
    words of every document learnt), ``posteriors_`` (per concept, the latest category
    posteriors of those documents), ``log_likelihood_`` (the BHMM's kept ``log P(w, s)`` after
    each of its updates, Fig. 11).
    """

    def __init__(
        self,
        vocabulary: Vocabulary,
        *,
        bhmm: BHMM | None = None,
        threshold: float = LanguageConfig.mi_threshold,
        weighting: Weighting | str = LanguageConfig.weighting,
        epsilon: float = LanguageConfig.epsilon,
        link_threshold: float = LanguageConfig.link_threshold,
        modality: str = LanguageConfig.word_modality,
        online: bool = LanguageConfig.online,
        refit_episodes: int = LanguageConfig.refit_episodes,
        restart_on_links: bool = LanguageConfig.restart_on_links,
    ) -> None:
        if len(vocabulary) == 0 and bhmm is not None:
            raise InputError("the vocabulary is empty: a BHMM needs words to learn")
        self.vocabulary = vocabulary
        self.bhmm = bhmm
        self.threshold = threshold
        self.weighting = _weighting(weighting)
        self.epsilon = epsilon
        self.link_threshold = link_threshold
        self.modality = modality
        self.online = online
        if isinstance(refit_episodes, bool) or not isinstance(refit_episodes, int | np.integer):
            raise InputError(f"refit_episodes must be an integer, got {refit_episodes!r}")
        if refit_episodes < 0:
            raise InputError(f"refit_episodes must be >= 0, got {refit_episodes}")
        self.refit_episodes = int(refit_episodes)
        self.restart_on_links = bool(restart_on_links)
        self._n_episodes = 0  # learning calls so far (the refit_episodes first ones refit)
        self.sequences_: list[np.ndarray] = []
        self._n_learnt = 0  # utterances given to the BHMM (online)
        self._staged = False  # an episode is staged: the next fit_bhmm adds its utterances
        self.bags_ = np.zeros((0, len(vocabulary)))
        self.posteriors_: dict[str, np.ndarray] = {}
        self.log_likelihood_: list[float] = []

    @classmethod
    def from_config(
        cls, vocabulary: Vocabulary, config: LanguageConfig, bhmm: BHMM | None = None
    ) -> Language:
        """The language module of a configuration, learning ``bhmm`` (:meth:`BHMM.from_config`;
        none for model 2)."""
        settings = section_keywords(cls, config, threshold="mi_threshold", modality="word_modality")
        return cls(vocabulary, bhmm=bhmm, **settings)

    @property
    def concepts(self) -> tuple[str, ...]:
        """The concepts the BHMM couples to (none for model 2)."""
        return () if self.bhmm is None else tuple(self.bhmm.concepts)

    # ------------------------------------------------------------------ data
    def encode(self, documents: Sequence[Sequence[Sentence]]) -> tuple[np.ndarray, list]:
        """Documents (each a list of utterances, possibly none) → bags of words, id sequences.

        Returns the ``(n_docs, V)`` matrix w^w (the utterances of a document summed) and the
        word-id sequence of every utterance. An utterance without a known word is left out with
        an :class:`UnknownWordsWarning`.
        """
        if isinstance(documents, str) or not isinstance(documents, Sequence):
            raise InputError("documents must be a list with a list of utterances per document")
        bags = np.zeros((len(documents), len(self.vocabulary)))
        sequences = []
        for j, utterances in enumerate(documents):
            if isinstance(utterances, str):
                raise InputError(f"document {j} must be a list of utterances, not a string")
            for utterance in utterances:
                try:
                    ids = self.vocabulary.encode(utterance).ids
                except ValueError as exc:
                    warnings.warn(f"left out: {exc}", UnknownWordsWarning, stacklevel=2)
                    continue
                bags[j] += self.vocabulary.counts(ids)
                sequences.append(ids)
        return bags, sequences

    def learn(self, documents: Sequence[Sequence[Sentence]]) -> np.ndarray:
        """Stage an episode: keep its utterances for the BHMM, return its bags of words.

        The returned ``(n_docs, V)`` matrix is the ``modality`` entry of the observations given
        to :meth:`MultilayerMLDA.partial_fit` together with this coupling, for the same
        documents in the same order. The next :meth:`fit_bhmm` adds the utterances to the BHMM.
        """
        bags, sequences = self.encode(documents)
        self.sequences_.extend(sequences)
        self.bags_ = np.vstack([self.bags_, bags])
        self._staged = True
        self._n_episodes += 1
        return bags

    # ------------------------------------------------------------------ messages
    def fit_bhmm(self, word_counts: Sequence[np.ndarray], posteriors: Sequence[np.ndarray]) -> None:
        """Algorithm 1's BHMM update (§3.4.2), from the lower modules' messages.

        ``word_counts`` are the lower MLDAs' ``N_vk`` (P3C: the mutual information of
        :func:`concept_scores` initialises the BHMM); ``posteriors`` their category posteriors of
        the latest documents learnt. A concept that holds no word token (it learnt without its
        words, the first round with ``restart_on_links``) gives P3C its expected counts
        ``Σ_j w^w_jv P(k | j)`` instead. Online, the first call after :meth:`learn` adds the staged
        utterances (:meth:`BHMM.partial_fit`, which initialises only words never heard before
        from P3C) and later calls continue warm (:meth:`BHMM.resample`); otherwise the BHMM is
        re-learnt on every utterance (:meth:`BHMM.fit`). The states are then linked to the
        concepts with :func:`word_information` of the expected word–category counts
        ``Σ_j w^w_jv P(k | j)`` over all documents learnt. These use the words as spoken,
        whereas ``N_vk`` counts the words as re-weighted by the previous P4C message (Eq. 11),
        in which a word the BHMM gave a small weight has few tokens and a badly estimated
        ``P(k | v)``.
        """
        bhmm = self._require_bhmm()
        self._record_posteriors(posteriors)
        if not self.sequences_:
            return  # no utterance yet: nothing to learn, the words keep w^{wC} = w^w
        n_words = len(self.vocabulary)
        expected = [self.bags_.T @ self.posteriors_[c] for c in self.concepts]
        counts = [n if np.sum(n) > 0 else e for n, e in zip(word_counts, expected, strict=True)]
        if not self.online or self._n_episodes <= self.refit_episodes:
            bhmm.fit(self.sequences_, n_words, concept_scores(counts, self.threshold))
            self._n_learnt, self._staged = len(self.sequences_), False
        elif self._staged:
            new = self.sequences_[self._n_learnt :]
            bhmm.partial_fit(new, n_words, concept_scores(counts, self.threshold))
            self._n_learnt, self._staged = len(self.sequences_), False
        else:
            bhmm.resample()
        bhmm.link_concepts(word_information(expected), self.link_threshold)
        self.log_likelihood_.append(bhmm.log_likelihood_[bhmm.best_sweep_])

    def _record_posteriors(self, posteriors: Sequence[np.ndarray]) -> None:
        """Keep the posteriors of the latest documents (earlier ones stay as they were).

        Documents that never had a posterior (none arrived in their episode) get uniform rows.
        """
        if len(posteriors) != len(self.concepts):
            raise InputError(f"{len(posteriors)} posteriors for concepts {self.concepts}")
        for concept, posterior in zip(self.concepts, posteriors, strict=True):
            posterior = np.asarray(posterior, dtype=np.float64)
            n_old = len(self.bags_) - len(posterior)
            if n_old < 0:
                raise InputError(f"{len(posterior)} posteriors for {len(self.bags_)} documents")
            k = posterior.shape[1]
            known = self.posteriors_.get(concept, np.zeros((0, k)))[:n_old]
            missing = np.full((n_old - len(known), k), 1.0 / k)
            self.posteriors_[concept] = np.vstack([known, missing, posterior])

    def word_weights(self, concept: str) -> np.ndarray:
        """P4C for ``concept``: the Eq. 11 factor of the learnt BHMM (:func:`word_weights`)."""
        return word_weights(self._require_bhmm(), concept, self.weighting, self.epsilon)

    def _require_bhmm(self) -> BHMM:
        if self.bhmm is None:
            raise InputError("this language module has no BHMM (model 2)")
        return self.bhmm

    # ------------------------------------------------------------------ Coupling protocol
    def modules(self, phase: Phase | str) -> Sequence[Module]:
        """The BHMM module for ``phase`` ('learn' or 'recognize'); none for model 2."""
        return [] if self.bhmm is None else [BHMMModule(self, phase)]

    def edges(self) -> Sequence[tuple[str, str, str]]:
        """P3C (lower word counts and posteriors → BHMM) and P4C (BHMM → lower word weights,
        and with ``restart_on_links`` the words linked to each concept)."""
        edges = []
        for c in self.concepts:
            edges += [
                (f"P3{c}", f"{c}.word_counts", f"bhmm.{c}"),
                (f"P1{c}_bhmm", f"{c}.posterior", f"bhmm.{c}_posterior"),
                (f"P4{c}", f"bhmm.{c}", f"{c}.word_weights"),
            ]
            if self.restart_on_links:
                edges.append((f"P4{c}_links", f"bhmm.{c}_links", f"{c}.word_links"))
        return edges

    def schedule(self, phase: Phase | str) -> Sequence[str]:
        """The BHMM module updates after the top (learning) or before the lower modules."""
        return [] if self.bhmm is None else ["bhmm"]

    # ------------------------------------------------------------------ persistence
    def save(self, path: str | os.PathLike[str]) -> None:
        """Save as a model directory (a learnt BHMM in ``bhmm/``), atomically."""
        meta: dict[str, Any] = {
            "vocabulary": self.vocabulary.to_dict(),
            "params": {
                "threshold": float(self.threshold),
                "weighting": self.weighting,
                "epsilon": float(self.epsilon),
                "link_threshold": float(self.link_threshold),
                "modality": self.modality,
                "online": bool(self.online),
                "refit_episodes": self.refit_episodes,
                "restart_on_links": self.restart_on_links,
            },
            "n_episodes": self._n_episodes,
            "n_learnt": self._n_learnt,
            "staged": self._staged,
            "bhmm_params": None if self.bhmm is None else self.bhmm.get_params(),
            "posterior_concepts": list(self.posteriors_),
            "log_likelihood": [float(v) for v in self.log_likelihood_],
        }
        lengths = np.array([len(q) for q in self.sequences_], dtype=np.int64)
        arrays = {
            "words": np.concatenate([np.zeros(0, dtype=np.int64), *self.sequences_]),
            "lengths": lengths,
            "bags": self.bags_,
            **{f"posterior_{c}": p for c, p in self.posteriors_.items()},
        }
        fitted = self.bhmm is not None and self.bhmm.is_fitted
        children = {"bhmm": self._require_bhmm().save} if fitted else {}
        save_directory(path, _KIND, meta, arrays, children)

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> Language:
        """Load a module saved by :meth:`save`; an error for a corrupt or foreign one."""
        meta, arrays = load_directory(path, _KIND)
        try:
            vocabulary = Vocabulary.from_dict(meta["vocabulary"])
            bhmm_dir, bhmm = os.path.join(path, "bhmm"), None
            if meta["bhmm_params"] is not None:
                fitted = os.path.isdir(bhmm_dir)
                bhmm = BHMM.load(bhmm_dir) if fitted else BHMM(**meta["bhmm_params"])
            language = cls(vocabulary, bhmm=bhmm, **meta["params"])
            words, lengths = arrays["words"].astype(np.int64), arrays["lengths"].astype(np.int64)
            if lengths.sum() != words.size or np.any(lengths < 1):
                raise ValueError("sentence lengths do not match the words")
            if words.size and (words.min() < 0 or words.max() >= len(vocabulary)):
                raise ValueError("word ids outside the vocabulary")
            bags = np.asarray(arrays["bags"], dtype=np.float64)
            if bags.ndim != 2 or bags.shape[1] != len(vocabulary):
                raise ValueError("bags of words do not match the vocabulary")
            posteriors = {c: arrays[f"posterior_{c}"] for c in meta["posterior_concepts"]}
            if any(p.ndim != 2 or len(p) > len(bags) for p in posteriors.values()):
                raise ValueError("posteriors do not match the documents")
            language.sequences_ = np.split(words, np.cumsum(lengths)[:-1]) if words.size else []
            language.bags_, language.posteriors_ = bags, posteriors
            language.log_likelihood_ = [float(v) for v in meta["log_likelihood"]]
            n_learnt = int(meta.get("n_learnt", len(language.sequences_)))
            if not 0 <= n_learnt <= len(language.sequences_):
                raise ValueError(f"n_learnt={n_learnt} for {len(language.sequences_)} utterances")
            language._n_learnt, language._staged = n_learnt, bool(meta.get("staged", False))
            language._n_episodes = int(meta["n_episodes"])
        except (KeyError, TypeError, IndexError, ValueError) as exc:
            raise ModelFileError(f"{path}: corrupt language module ({exc})") from exc
        return language

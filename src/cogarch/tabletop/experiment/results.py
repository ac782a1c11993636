"""The results of ``cogarch experiment`` (kind ``"experiment"``): what each key holds and which
table, figure or equation of the paper it reproduces.

The evaluations of :mod:`cogarch.tabletop.experiment.evaluate` and
:mod:`cogarch.tabletop.experiment.instructions` build these dataclasses and
:class:`~cogarch.tabletop.experiment.protocol.Experiment` writes them
(:func:`cogarch.results_schema.write_results`). The parts every kind of results shares (per
concept scores, log-likelihoods, timing) are the platform's (:mod:`cogarch.results_schema`);
the ones here are the paper's own: Table 1's splits, Table 2's sentences with their labels under
the task's canonical names, Figs. 8-13 and the instructions of §6.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal

from cogarch.results_schema import (
    CategoryCounts,
    ConceptScores,
    LogLikelihood,
    Results,
    Timing,
    register_results,
)

__all__ = ["DOC_NOTES", "ExperimentResults", "Judgement"]

Point3 = tuple[float, float, float]

#: What docs/results.md says of the tabletop task's results, after its introduction.
DOC_NOTES = (
    "`cogarch experiment --out DIR` writes `DIR/results.json` of kind `experiment`;\n"
    "`cogarch learn` writes one of kind `learn`, `cogarch teach` one of kind `teach`.",
    "Names are canonical: objects `stuffed_toy`, `ball`, `maraca`, `spray_can`; motions\n"
    "`pick_up`, `grasp`, `shake`, `clean_up`; reward signs `negative`, `zero`, `positive`.",
)


@dataclass(frozen=True, kw_only=True)
class ConceptAccuracy:
    """Paper Table 1: accuracy of concept formation, categories named on the training steps."""

    train: ConceptScores
    """Table 1, row "Data1,2": per lower concept, the share of the training steps (posteriors of
    the online model) whose category, named by Hungarian matching, is the step's true label."""
    test: ConceptScores
    """Table 1, row "Test data": the same for the test episode, scored with the names of the
    training steps."""
    one_to_one: ConceptScores | None = None
    """The training steps under the one-to-one naming alone: a category beyond the number of
    labels (``n_categories = "auto"``) counts as wrong, where ``train`` names it by the label it
    overlaps most. Equal to ``train`` when a concept has no more categories than labels."""


@dataclass(frozen=True, kw_only=True)
class PickupScores:
    """Table 1's object column with each toy held counted once (beyond the paper)."""

    train: float
    """Share of the training episodes' holdings (a pick-up from an empty hand up to the toy's
    clean-up) whose object category, the argmax of the mean posterior of its steps, is true."""
    n_train: int
    """Number of holdings in the training episodes."""
    test: float
    """The same for the test episode, with the names of the training steps."""
    n_test: int
    """Number of holdings in the test episode."""


@dataclass(frozen=True, kw_only=True)
class SplitScores:
    """One accuracy on the training steps and one on the test episode."""

    train: float
    """Share of the training steps scored right."""
    test: float
    """Share of the test episode's steps scored right (names of the training steps)."""


@dataclass(frozen=True, kw_only=True)
class ObjectAccuracy:
    """The object concept of Table 1 counted in two more ways (beyond the paper)."""

    per_pickup: PickupScores
    """Each toy held counts once, however many steps the robot held it."""
    vision_only: SplitScores
    """The online model's object category of each step from vision alone (no words): what the
    robot knows of a toy by looking at it."""


@dataclass(frozen=True, kw_only=True)
class MotionAccuracy:
    """The motion concept of Table 1 on the steps where the arm moved (beyond the paper).

    A pick-up chosen while the hand holds a toy moves nothing (docs/world.md, "The motion
    sensed"): its joint histogram is empty, and only the motor program the robot ran tells it
    what it did. Table 1 counts every step; this counts only the steps with a trajectory."""

    moved: SplitScores
    """Table 1's motion accuracy (names of the training steps) on the steps where the arm moved."""
    still: SplitScores
    """Share of the steps where the arm did not move (a pick-up chosen while holding)."""


@dataclass(frozen=True, kw_only=True)
class Labels:
    """A label per lower concept: an object, a motion and a reward sign (canonical names)."""

    object: str
    """An object category: stuffed_toy, ball, maraca or spray_can."""
    motion: str
    """A motion: pick_up, grasp, shake or clean_up."""
    reward: str
    """A reward sign: negative, zero or positive."""


@dataclass(frozen=True, kw_only=True)
class LabelProbabilities:
    """Per lower concept, the predicted distribution over label names."""

    object: dict[str, float]
    """P(object label | sentence): probability by object name (categories of one name summed;
    names no category bears are absent)."""
    motion: dict[str, float]
    """P(motion label | sentence): probability by motion name."""
    reward: dict[str, float]
    """P(reward sign | sentence): probability by reward sign."""


@dataclass(frozen=True, kw_only=True)
class UnderstoodSentence:
    """One sentence of paper Table 2 and what the model predicts from its words alone."""

    sentence: str
    """The sentence, as the partner says it (romanised Japanese)."""
    heard: bool
    """Whether the robot heard this very sentence (as recognised) in the training episodes; a
    sentence never heard tests generalisation (paper §6)."""
    truth: Labels
    """The object, motion and reward the sentence speaks of (paper Table 2)."""
    predicted: Labels
    """The most probable label of each concept, predicted from the words (paper Fig. 5C)."""
    probabilities: LabelProbabilities
    """The predicted distributions behind ``predicted``."""


@dataclass(frozen=True, kw_only=True)
class UnderstandingCounts:
    """Correct predictions among some of the sentences of paper Table 2."""

    object: int
    """How many of them have their object predicted right."""
    motion: int
    """How many of them have their motion predicted right."""
    reward: int
    """How many of them have their reward sign predicted right."""
    n: int
    """Number of these sentences."""


@dataclass(frozen=True, kw_only=True)
class Understanding:
    """Language understanding (paper §5.3, Fig. 12): real-world information from sentences."""

    object: float
    """Fig. 12: share of the sentences whose object is predicted right."""
    motion: float
    """Fig. 12: share of the sentences whose motion is predicted right."""
    reward: float
    """Fig. 12: share of the sentences whose reward sign is predicted right."""
    n: int
    """Number of sentences (the 24 of paper Table 2)."""
    heard: UnderstandingCounts
    """The sentences heard verbatim in training (``sentences[].heard``) and how many of them
    are understood right."""
    unheard: UnderstandingCounts
    """The sentences never heard in training and how many of them are understood right."""
    sentences: list[UnderstoodSentence]
    """Each sentence with its truth and prediction, in the order of Table 2."""


@dataclass(frozen=True, kw_only=True)
class UnderstandingByModel:
    """Language understanding of the three models of the experiment."""

    model1: Understanding
    """Model 1 (with the BHMM), learnt offline on all training steps: Fig. 12, left bars."""
    model2: Understanding
    """Model 2 (no BHMM, all words sent to every concept), learnt offline: Fig. 12, right bars."""
    online: Understanding
    """The robot's own model, learnt online episode by episode (paper §5.3)."""


@dataclass(frozen=True, kw_only=True)
class JudgementCounts:
    """How many generated sentences got one concept correct, wrong or left it unsaid."""

    correct: int
    """Sentences that name the observed label (○ in paper Fig. 10A)."""
    wrong: int
    """Sentences that name another label, or several labels at once, or (for the object) an
    attribute not true of the noun (× in Fig. 10A)."""
    missing: int
    """Sentences that say nothing of this concept (Δ in Fig. 10A)."""


Judgement = Literal["correct", "wrong", "missing"]


@dataclass(frozen=True, kw_only=True)
class GeneratedSentence:
    """One step of the test episode described by model 1 and judged (a row of paper Fig. 10A)."""

    observation: Labels
    """The step's true object, motion and reward sign, the input of Fig. 5D."""
    sentence: str
    """The sentence model 1 generates from the step's (w^O, w^M, w^R) (Fig. 5D)."""
    grammatical: bool
    """Whether the partner's grammar parses the sentence (Fig. 10A, "grammar")."""
    object: Judgement
    """Whether the sentence names the observed object."""
    motion: Judgement
    """Whether the sentence names the observed motion."""
    reward: Judgement
    """Whether the sentence names the observed reward sign."""


@dataclass(frozen=True, kw_only=True)
class Generation:
    """Sentence generation (paper §5.3, Fig. 10): one sentence per step of the test episode."""

    n: int
    """Number of generated sentences (one per test step; 50 in the paper)."""
    grammatical: int
    """Fig. 10B: how many of them are grammatical."""
    object: JudgementCounts
    """Fig. 10B: the object judgements."""
    motion: JudgementCounts
    """Fig. 10B: the motion judgements."""
    reward: JudgementCounts
    """Fig. 10B: the reward judgements."""
    examples: list[GeneratedSentence]
    """Every step's sentence and judgement, in step order (Fig. 10A shows six)."""


@dataclass(frozen=True, kw_only=True)
class LogLikelihoodByModel:
    """Paper Fig. 11: the learning curves of the two offline models."""

    model1: LogLikelihood
    """Model 1, with the BHMM: per module (each lower concept's MLDA, ``top`` (paper Eq. A-1)
    and ``bhmm`` (Eq. A-11)), the log-likelihood after each Gibbs sweep of every round."""
    model2: LogLikelihood
    """Model 2, without the BHMM: the same but for the ``bhmm`` curve, which it has not."""


@dataclass(frozen=True, kw_only=True)
class ConceptProjections:
    """Each lower concept's posterior of every sentence, projected to 3-D by its own PCA."""

    object: list[Point3]
    """Fig. 13, object panels: a point per sentence of Table 2."""
    motion: list[Point3]
    """Fig. 13, motion panels: a point per sentence."""
    reward: list[Point3]
    """Fig. 13, reward panels: a point per sentence."""


@dataclass(frozen=True, kw_only=True)
class ConceptSpace:
    """Paper Fig. 13: the concept space z* of the sentences of Table 2, by PCA to 3-D."""

    points: list[Point3]
    """A point per sentence: z* (the object, motion and reward posteriors side by side, from the
    words alone) projected on its first three principal components."""
    by_concept: ConceptProjections
    """The same per concept, so that each panel shows its own clusters."""
    sentences: list[str]
    """The sentences, in the order of the points."""
    object: list[str]
    """Each sentence's true object (the colour of Fig. 13's object panels)."""
    motion: list[str]
    """Each sentence's true motion."""
    reward: list[str]
    """Each sentence's true reward sign."""


@dataclass(frozen=True, kw_only=True)
class ConceptSpaceByModel:
    """Paper Fig. 13 for both offline models."""

    model1: ConceptSpace
    """Model 1, with the BHMM (Fig. 13, top)."""
    model2: ConceptSpace
    """Model 2, without the BHMM (Fig. 13, bottom)."""


@dataclass(frozen=True, kw_only=True)
class BhmmState:
    """A hidden state (a part of speech) of model 1's BHMM: a node of paper Fig. 9."""

    id: int
    """The state's index (0 is the sentence start, ``eos`` the end; these two have no node)."""
    concept: str | None
    """The lower concept the state sends its words to (Eq. 11's link; node colour of Fig. 9),
    or null for a state linked to none."""
    top_words: list[tuple[str, float]]
    """The state's most probable words with their emission probabilities P(w | s) (Eq. A-10)."""


@dataclass(frozen=True, kw_only=True)
class BhmmGraph:
    """Paper Fig. 9: model 1's learnt BHMM as a graph."""

    states: list[BhmmState]
    """The hidden states 1 … S (the nodes)."""
    transitions: list[tuple[int, int, float]]
    """The edges: ``[from, to, P(to | from)]`` for every transition of probability ≥ 0.01."""
    bos: int
    """The index of the sentence-start state."""
    eos: int
    """The index of the sentence-end state."""


@dataclass(frozen=True, kw_only=True)
class ExperimentTiming(Timing):
    """Wall-clock times of the run (not from the paper; they vary between runs)."""

    learn_s_per_episode: list[float]
    """Seconds of online learning (Algorithm 1) after each training episode."""
    decision_ms_median: float
    """Median milliseconds per action choice and state update (Fig. 7B), over all steps."""
    instructions_s: float
    """Seconds of the instruction-following evaluation (0 when it is skipped), within total_s."""


@dataclass(frozen=True, kw_only=True)
class StartScores:
    """A method's success rate from each start of the instruction-following trials."""

    empty: float
    """Share of the trials started with the hand empty that carried the instruction out."""
    holding: float
    """Share of the trials started holding a toy of another category (which the robot must
    put away first) that carried the instruction out."""


@dataclass(frozen=True, kw_only=True)
class FollowingScores:
    """How well one method followed the instructions, judged by the world's ground truth."""

    success: float
    """Share of all trials in which some step did the asked motion on a toy of the asked
    category (a pick-up from the desk for "tsukame")."""
    n: int
    """Number of trials: instructions × desk layouts × starts."""
    by_start: StartScores
    """The success rate from each start."""
    mean_steps: float | None
    """Mean number of steps the successful trials took (null if none succeeded)."""


@dataclass(frozen=True, kw_only=True)
class UnderstoodInstruction:
    """What the robot understood an instruction to ask (paper Fig. 5C)."""

    object: str
    """The object category understood."""
    motion: str
    """The motion understood."""


@dataclass(frozen=True, kw_only=True)
class InstructionResult:
    """One instruction of the evaluation and how each method did on it."""

    sentence: str
    """The instruction (romanised Japanese, an imperative verb form the partner never says)."""
    object: str
    """The object category it asks for."""
    motion: str
    """The motion it asks for."""
    planner: float
    """Share of its trials the planner carried out."""
    baseline: float
    """Share of its trials the policy alone carried out."""
    understood: UnderstoodInstruction | None = None
    """What the robot understood; absent if it could not read the instruction (no word for
    the object or the motion), in which case every trial failed."""


@dataclass(frozen=True, kw_only=True)
class InstructionFollowing:
    """Paper §6: following instructions by planning with the temporal module, on the test toys,
    against acting with the policy alone."""

    layouts: list[int]
    """The desk layouts of the test toys (reset seeds of the world)."""
    max_steps: int
    """Steps a trial may take before it counts as failed."""
    understood: float
    """Share of the instructions whose object and motion were both understood right."""
    planner: FollowingScores
    """Planning by Viterbi over the learnt transitions between top concepts and the hand's
    rules, re-planned after every step (``cogarch instruct``)."""
    baseline: FollowingScores
    """The policy alone: the next concept π(· | ẑ_t) times the instruction's top-concept
    posterior, acted on by Eqs. 1-2."""
    sentences: list[InstructionResult]
    """Every object category × motion instruction (16) and its success rates."""


@register_results
@dataclass(frozen=True, kw_only=True)
class ExperimentResults(Results):
    """The results of ``cogarch experiment``: the protocol of paper §4 and the evaluations of §5."""

    kind: Literal["experiment"] = "experiment"
    """What wrote the file: ``cogarch experiment``."""
    seed: int
    """The run's seed; the same seed gives the same results (but for ``timing``)."""
    config: dict[str, Any]
    """The run's ExperimentConfig (seed, episodes, steps, and the AgentConfig under ``agent``)."""
    concept_accuracy: ConceptAccuracy
    """Paper Table 1: accuracy of the lower concepts on the training and test steps."""
    object_accuracy: ObjectAccuracy | None = None
    """Table 1's object concept per pick-up and from vision alone; absent when the agent has no
    ``object`` concept, and from files written before it was added."""
    motion_accuracy: MotionAccuracy | None = None
    """Table 1's motion concept on the steps where the arm moved; absent when the agent has no
    ``motion`` concept, and from files written before it was added."""
    n_categories_in_use: CategoryCounts | None = None
    """Per lower concept and ``top``, the online model's categories in use (the most probable
    category of at least one step learnt): at most K, or at most ``max_categories`` for a
    concept with ``n_categories = "auto"``; absent from files written before it was added."""
    episode_rewards: list[float]
    """Paper Fig. 8: the reward accumulated in each training episode."""
    test_episode_reward: float
    """Paper Fig. 8, "x": the reward accumulated in the test episode (novel objects)."""
    understanding: UnderstandingByModel
    """Paper Table 2 / Fig. 12: real-world information predicted from the 24 sentences."""
    generation: Generation
    """Paper Fig. 10: sentences model 1 generates for the test episode's steps, judged."""
    log_likelihood: LogLikelihoodByModel
    """Paper Fig. 11: log-likelihood per sweep of each module of models 1 and 2."""
    concept_space: ConceptSpaceByModel
    """Paper Fig. 13: the sentences in the concept space, by PCA to 3-D."""
    bhmm_graph: BhmmGraph
    """Paper Fig. 9: model 1's BHMM states, their words and transitions."""
    instructions: InstructionFollowing | None = None
    """Paper §6: instruction following by planning on the test toys; absent when the run's
    ``instruction_layouts`` is 0."""
    timing: ExperimentTiming
    """Wall-clock times of the run."""

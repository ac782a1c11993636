"""The declared schema of ``results.json``, its version, and the functions that check it.

Three kinds of results share the file name and are told apart by ``kind``:

- ``"experiment"`` — :class:`ExperimentResults`, written by ``cogarch experiment`` (the paper's
  §4 protocol and every evaluation of its §5);
- ``"learn"`` — :class:`LearnResults`, written by ``cogarch learn`` (the architecture learnt
  from a robot's own data directory);
- ``"teach"`` — :class:`TeachResults`, written by ``cogarch teach`` after each episode (a
  person as the partner).

The dataclasses below are declarations only (nothing builds them): each field's docstring says
what the key holds and which table, figure or equation of the paper it reproduces.
:func:`results_json_schema` turns them into the JSON Schema shipped as
``cogarch/schema/results.schema.json`` (``scripts/results_docs.py`` regenerates it and
``docs/results.md``; the tests check both are up to date). :func:`validate_results` checks a
results mapping against the shipped schema, :func:`load_results` reads a file and checks its
version first. A change of a key's meaning or type is a new :data:`RESULTS_VERSION`.
"""

from __future__ import annotations

import functools
import json
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any, Literal

from cogarch.errors import DataError, ModelFileError
from cogarch.schema.generate import json_schema
from cogarch.schema.markdown import schema_markdown
from cogarch.schema.validate import check

#: The version of ``results.json`` this cogarch writes and reads.
RESULTS_VERSION = 1

#: Where the generated schema is shipped, relative to the ``cogarch`` package.
SCHEMA_RESOURCE = ("schema", "results.schema.json")

Point3 = tuple[float, float, float]


# --- the experiment's results ---------------------------------------------------------------


@dataclass(frozen=True)
class ConceptScores:
    """One number per lower concept (object, motion, reward; paper Fig. 6)."""

    object: float
    """Share of steps whose object category, named by Hungarian matching, is the true object."""
    motion: float
    """Share of steps whose motion category, named by Hungarian matching, is the true motion."""
    reward: float
    """Share of steps whose reward category, named by Hungarian matching, is the reward's sign."""


@dataclass(frozen=True)
class ConceptAccuracy:
    """Paper Table 1: accuracy of concept formation, categories named on the training steps."""

    train: ConceptScores
    """Table 1, row "Data1,2": the training episodes (posteriors of the online model)."""
    test: ConceptScores
    """Table 1, row "Test data": the test episode, scored with the names of the training steps."""
    one_to_one: ConceptScores | None = None
    """The training steps under the one-to-one naming alone: a category beyond the number of
    labels (``n_categories = "auto"``) counts as wrong, where ``train`` names it by the label it
    overlaps most. Equal to ``train`` when a concept has no more categories than labels."""


@dataclass(frozen=True)
class PickupScores:
    """Table 1's object column with each toy held counted once (beyond the paper)."""

    train: float
    """Share of the training episodes' holdings (a pick-up from an empty hand up to the toy's
    clean-up) whose object category, the argmax of the mean posterior of its steps, is true."""
    test: float
    """The same for the test episode, with the names of the training steps."""
    n_train: int
    """Number of holdings in the training episodes."""
    n_test: int
    """Number of holdings in the test episode."""


@dataclass(frozen=True)
class SplitScores:
    """One accuracy on the training steps and one on the test episode."""

    train: float
    """Share of the training steps scored right."""
    test: float
    """Share of the test episode's steps scored right (names of the training steps)."""


@dataclass(frozen=True)
class ObjectAccuracy:
    """The object concept of Table 1 counted in two more ways (beyond the paper)."""

    per_pickup: PickupScores
    """Each toy held counts once, however many steps the robot held it."""
    vision_only: SplitScores
    """The online model's object category of each step from vision alone (no words): what the
    robot knows of a toy by looking at it."""


@dataclass(frozen=True)
class Labels:
    """A label per lower concept: an object, a motion and a reward sign (canonical names)."""

    object: str
    """An object category: stuffed_toy, ball, maraca or spray_can."""
    motion: str
    """A motion: pick_up, grasp, shake or clean_up."""
    reward: str
    """A reward sign: negative, zero or positive."""


@dataclass(frozen=True)
class LabelProbabilities:
    """Per lower concept, the predicted distribution over label names."""

    object: dict[str, float]
    """P(object label | sentence): probability by object name (categories of one name summed;
    names no category bears are absent)."""
    motion: dict[str, float]
    """P(motion label | sentence): probability by motion name."""
    reward: dict[str, float]
    """P(reward sign | sentence): probability by reward sign."""


@dataclass(frozen=True)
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


@dataclass(frozen=True)
class UnderstandingCounts:
    """Correct predictions among some of the sentences of paper Table 2."""

    n: int
    """Number of these sentences."""
    object: int
    """How many of them have their object predicted right."""
    motion: int
    """How many of them have their motion predicted right."""
    reward: int
    """How many of them have their reward sign predicted right."""


@dataclass(frozen=True)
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


@dataclass(frozen=True)
class UnderstandingByModel:
    """Language understanding of the three models of the experiment."""

    model1: Understanding
    """Model 1 (with the BHMM), learnt offline on all training steps: Fig. 12, left bars."""
    model2: Understanding
    """Model 2 (no BHMM, all words sent to every concept), learnt offline: Fig. 12, right bars."""
    online: Understanding
    """The robot's own model, learnt online episode by episode (paper §5.3)."""


@dataclass(frozen=True)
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


@dataclass(frozen=True)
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


@dataclass(frozen=True)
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


@dataclass(frozen=True)
class LogLikelihoodTrace:
    """One offline model's log-likelihood per Gibbs sweep, by module (paper Fig. 11)."""

    object: list[float]
    """Fig. 11: the object MLDA's log-likelihood after each sweep of every learning round."""
    motion: list[float]
    """Fig. 11: the motion MLDA's log-likelihood per sweep."""
    reward: list[float]
    """Fig. 11: the reward MLDA's log-likelihood per sweep."""
    top: list[float]
    """Fig. 11: the top MLDA's log-likelihood per sweep (paper Eq. A-1)."""
    bhmm: list[float] | None = None
    """Fig. 11: the BHMM's log-likelihood per sweep (paper Eq. A-11); only for a model with the
    BHMM (model 1), absent for model 2."""


@dataclass(frozen=True)
class LogLikelihoodByModel:
    """Paper Fig. 11: the learning curves of the two offline models."""

    model1: LogLikelihoodTrace
    """Model 1, with the BHMM."""
    model2: LogLikelihoodTrace
    """Model 2, without the BHMM."""


@dataclass(frozen=True)
class ConceptProjections:
    """Each lower concept's posterior of every sentence, projected to 3-D by its own PCA."""

    object: list[Point3]
    """Fig. 13, object panels: a point per sentence of Table 2."""
    motion: list[Point3]
    """Fig. 13, motion panels: a point per sentence."""
    reward: list[Point3]
    """Fig. 13, reward panels: a point per sentence."""


@dataclass(frozen=True)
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


@dataclass(frozen=True)
class ConceptSpaceByModel:
    """Paper Fig. 13 for both offline models."""

    model1: ConceptSpace
    """Model 1, with the BHMM (Fig. 13, top)."""
    model2: ConceptSpace
    """Model 2, without the BHMM (Fig. 13, bottom)."""


@dataclass(frozen=True)
class BhmmState:
    """A hidden state (a part of speech) of model 1's BHMM: a node of paper Fig. 9."""

    id: int
    """The state's index (0 is the sentence start, ``eos`` the end; these two have no node)."""
    concept: str | None
    """The lower concept the state sends its words to (Eq. 11's link; node colour of Fig. 9),
    or null for a state linked to none."""
    top_words: list[tuple[str, float]]
    """The state's most probable words with their emission probabilities P(w | s) (Eq. A-10)."""


@dataclass(frozen=True)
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


@dataclass(frozen=True)
class ExperimentTiming:
    """Wall-clock times of the run (not from the paper; they vary between runs)."""

    total_s: float
    """The whole run, in seconds (a resumed run counts only its own part)."""
    learn_s_per_episode: list[float]
    """Seconds of online learning (Algorithm 1) after each training episode."""
    decision_ms_median: float
    """Median milliseconds per action choice and state update (Fig. 7B), over all steps."""
    instructions_s: float
    """Seconds of the instruction-following evaluation (0 when it is skipped), within total_s."""


@dataclass(frozen=True)
class StartScores:
    """A method's success rate from each start of the instruction-following trials."""

    empty: float
    """Share of the trials started with the hand empty that carried the instruction out."""
    holding: float
    """Share of the trials started holding a toy of another category (which the robot must
    put away first) that carried the instruction out."""


@dataclass(frozen=True)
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


@dataclass(frozen=True)
class UnderstoodInstruction:
    """What the robot understood an instruction to ask (paper Fig. 5C)."""

    object: str
    """The object category understood."""
    motion: str
    """The motion understood."""


@dataclass(frozen=True)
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


@dataclass(frozen=True)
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


@dataclass(frozen=True)
class ExperimentResults:
    """The results of ``cogarch experiment``: the protocol of paper §4 and the evaluations of §5."""

    version: int = field(metadata={"const": RESULTS_VERSION})
    """The version of this file's layout (RESULTS_VERSION of the cogarch that wrote it)."""
    kind: Literal["experiment"]
    """What wrote the file: ``cogarch experiment``."""
    seed: int
    """The run's seed; the same seed gives the same results (but for ``timing``)."""
    config: dict[str, Any]
    """The run's ExperimentConfig (seed, episodes, steps, and the AgentConfig under ``agent``)."""
    concept_accuracy: ConceptAccuracy
    """Paper Table 1: accuracy of the lower concepts on the training and test steps."""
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
    timing: ExperimentTiming
    """Wall-clock times of the run."""
    object_accuracy: ObjectAccuracy | None = None
    """Table 1's object concept per pick-up and from vision alone; absent when the agent has no
    ``object`` concept, and from files written before it was added."""
    n_categories_in_use: dict[str, int] | None = None
    """Per lower concept and ``top``, the online model's categories in use (the most probable
    category of at least one step learnt): at most K, or at most ``max_categories`` for a
    concept with ``n_categories = "auto"``; absent from files written before it was added."""
    instructions: InstructionFollowing | None = None
    """Paper §6: instruction following by planning on the test toys; absent when the run's
    ``instruction_layouts`` is 0."""


# --- the results of learning from a robot's own data ----------------------------------------


@dataclass(frozen=True)
class LearnData:
    """What the data directory held."""

    n_rows: int
    """Number of time steps (rows) learnt from, over all episodes."""
    n_episodes: int
    """Number of episodes."""
    modalities: dict[str, int]
    """Each sensor modality's name and dimension (its number of columns)."""
    has_utterances: bool
    """Whether the data held utterances (words for the language module)."""
    has_labels: bool
    """Whether the data held ground-truth labels (then ``concept_accuracy`` is given)."""


@dataclass(frozen=True)
class LearnTiming:
    """Wall-clock times of the learning (they vary between runs)."""

    total_s: float
    """The whole command, in seconds."""
    learn_s_per_episode: list[float]
    """Seconds of learning (Algorithm 1) for each episode, in order."""


@dataclass(frozen=True)
class LearnResults:
    """The results of ``cogarch learn``: the architecture learnt from a robot's own data."""

    version: int = field(metadata={"const": RESULTS_VERSION})
    """The version of this file's layout (RESULTS_VERSION of the cogarch that wrote it)."""
    kind: Literal["learn"]
    """What wrote the file: ``cogarch learn``."""
    config: dict[str, Any]
    """The AgentConfig learnt with, as a mapping of its fields."""
    data: LearnData
    """The data learnt from."""
    n_categories: dict[str, int]
    """Each concept's number of categories K, by concept name (``max_categories`` for a concept
    with ``n_categories = "auto"``)."""
    log_likelihood: dict[str, list[float]]
    """Paper Fig. 11 for this data: per concept, ``top`` and ``bhmm``, the log-likelihood per
    Gibbs sweep."""
    timing: LearnTiming
    """Wall-clock times of the learning."""
    concept_accuracy: dict[str, float] | None = None
    """Paper Table 1 for this data: per labelled concept, the Hungarian-matched accuracy of its
    categories; present only when the data held labels."""
    category_names: dict[str, list[str]] | None = None
    """Per labelled concept, the label that names each of its categories (Hungarian matching
    on the learnt rows); present only when the data held labels."""
    n_categories_in_use: dict[str, int] | None = None
    """Per concept and ``top``, the categories in use (the most probable category of at least
    one row learnt); absent from files written before it was added."""


# --- the results of a teaching session ------------------------------------------------------


@dataclass(frozen=True)
class DeskToyCategory:
    """A toy on the desk as the robot categorises it after an episode (Fig. 5A)."""

    position: int
    """The toy's place on the desk, counted from the left from 1."""
    category: int
    """The most probable object category (0-based; the robot's own, unnamed)."""
    probability: float
    """That category's posterior probability."""
    word: str | None
    """The word the robot links most to that category (None without words)."""


@dataclass(frozen=True)
class TaughtEpisode:
    """One episode taught by a person and what the robot said it knows after learning it."""

    episode: int
    """The episode, counted from 1."""
    reward: float
    """The rewards the person gave in the episode, summed (Fig. 8's measure)."""
    questions: int
    """How often the robot asked "kore ha nani?" (its object concept being uncertain)."""
    unknown_words: list[str]
    """Words the person said that the robot does not know (left out of what it heard)."""
    learn_s: float
    """Seconds of online learning (Algorithm 1) after the episode."""
    sentence: str | None
    """The robot's sentence (Fig. 5D) about the episode's last step (None without a grammar)."""
    confidence: float | None
    """The product over the lower concepts of the largest posterior for that step (Fig. 5A)."""
    desk: list[DeskToyCategory]
    """The object category of every toy on the desk after learning."""


@dataclass(frozen=True)
class TeachResults:
    """The results of ``cogarch teach``: a person as the partner of the paper's protocol."""

    version: int = field(metadata={"const": RESULTS_VERSION})
    """The version of this file's layout (RESULTS_VERSION of the cogarch that wrote it)."""
    kind: Literal["teach"]
    """What wrote the file: ``cogarch teach``."""
    config: dict[str, Any]
    """The session's TeachConfig (seed, steps_per_episode, ask_entropy, agent)."""
    episodes: list[TaughtEpisode]
    """Every episode learnt so far, in order."""


def results_json_schema() -> dict[str, Any]:
    """The JSON Schema of ``results.json``, generated from the dataclasses above."""
    return json_schema(
        [ExperimentResults, LearnResults, TeachResults],
        title="cogarch results.json",
        description=(
            f"Results of cogarch, version {RESULTS_VERSION}: an experiment's "
            '(kind "experiment"), a learning from a robot\'s own data (kind "learn") or a '
            'teaching session (kind "teach").'
        ),
    )


_DOC_INTRO = """\
<!-- Generated by scripts/results_docs.py from src/cogarch/results_schema.py; do not edit. -->

`cogarch experiment --out DIR` writes `DIR/results.json`; `cogarch learn` and `cogarch teach`
write their own `results.json`. All carry `version` (the layout's version, now {version}) and
`kind`, which says which of the tables below applies. The JSON Schema of the file is shipped as
`cogarch/schema/results.schema.json`; `cogarch.results_schema.load_results(path)` reads a file,
checks its version and validates it.

In key paths, `[]` stands for every item of a list, `<key>` for every key of a mapping and
`{{a,b}}` for each of the keys `a` and `b`.
Names are canonical: objects `stuffed_toy`, `ball`, `maraca`, `spray_can`; motions `pick_up`,
`grasp`, `shake`, `clean_up`; reward signs `negative`, `zero`, `positive`.
"""


def results_markdown(schema: dict[str, Any]) -> str:
    """``docs/results.md``: the key table of each kind of results, generated from ``schema``."""
    return schema_markdown(schema, "`results.json`", _DOC_INTRO.format(version=RESULTS_VERSION))


def schema_text(schema: dict[str, Any]) -> str:
    """A schema as the shipped file spells it: keys in declaration order, indented by two."""
    return json.dumps(schema, indent=2, ensure_ascii=False) + "\n"


@functools.cache
def shipped_schema() -> dict[str, Any]:
    """The JSON Schema shipped with the package (``cogarch/schema/results.schema.json``)."""
    resource = resources.files("cogarch").joinpath(*SCHEMA_RESOURCE)
    return json.loads(resource.read_text(encoding="utf-8"))


def validate_results(results: dict[str, Any], source: str = "results.json") -> None:
    """Check ``results`` against the schema; a :class:`~cogarch.errors.DataError` names the first
    bad key path, e.g. ``results.json: concept_accuracy.train.object: expected a number, got
    'x'``. ``source`` is the name the message starts with."""
    check(results, shipped_schema(), source)


def load_results(path: str | Path) -> dict[str, Any]:
    """Read a ``results.json`` (or a run directory holding one), check its version and validate.

    A missing or unreadable file or another ``version`` is a
    :class:`~cogarch.errors.ModelFileError` naming it; a file that is not JSON or breaks the
    schema is a :class:`~cogarch.errors.DataError`.
    """
    path = Path(path)
    if path.is_dir():
        path = path / "results.json"
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ModelFileError(f"{path}: cannot read the results ({exc.strerror})") from exc
    try:
        results = json.loads(text)
    except json.JSONDecodeError as exc:
        raise DataError(f"{path}: not JSON ({exc})") from exc
    if not isinstance(results, dict):
        raise DataError(f"{path}: expected an object of results, got {type(results).__name__}")
    if "version" not in results:
        raise ModelFileError(f"{path}: no 'version' (written before results were versioned)")
    if results["version"] != RESULTS_VERSION or isinstance(results["version"], bool):
        raise ModelFileError(
            f"{path}: results version {results['version']!r}; this cogarch reads version "
            f"{RESULTS_VERSION}"
        )
    validate_results(results, str(path))
    return results

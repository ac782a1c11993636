"""The experiment's report: one self-contained HTML page from a results dictionary.

:func:`write_report` draws the figures (:mod:`cogarch.tabletop.experiment.figures`) into
``out_dir/figures/`` and writes ``out_dir/report.html`` with every table and figure of the
paper's evaluation (Table 1, Figs. 8–13, Table 2, and the instruction following of §6), the
paper's numbers
(:mod:`cogarch.tabletop.experiment.paper_numbers`) beside the run's, the figures embedded as base64
data URIs and the style inline: the page references nothing outside itself. The page opens with
the answer: one table of the headline results beside the paper's (Table 1, Fig. 8, Table 2,
Fig. 10, the instructions), each linked to its section; the timing and the configuration's
settings (folded away) come last.

The markup lives in the Jinja2 template ``templates/report.html.j2``, rendered with autoescaping
on, so all text from the data is HTML-escaped. This module only turns the results into the
template's tables (:class:`Table` of :class:`Cell`). Sections whose results are absent (a partial
run) say so instead of failing.
"""

from __future__ import annotations

import base64
import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Final

from cogarch.persistence import write_atomically
from cogarch.tabletop.experiment.figures import MODEL_LABELS, MODELS, Results, draw_all
from cogarch.tabletop.experiment.paper_numbers import (
    FIG10_N,
    FIG10B,
    STATED,
    TABLE1,
    TABLE2_MODEL1,
    TABLE2_MODEL2,
    TABLE2_N,
    TRENDS,
    Reference,
)
from cogarch.tabletop.names import CONCEPTS
from cogarch.tabletop.world.lexicon import lexicon, parse
from cogarch.templates import template

REPORT_NAME: Final = "report.html"
FIGURES_DIR: Final = "figures"
TEMPLATE: Final = "report.html.j2"
JUDGEMENT_MARKS: Final = {"correct": "○", "wrong": "×", "missing": "Δ"}
"""Fig. 10A's marks: ○ correct, × wrong, Δ not mentioned."""


@dataclass(frozen=True)
class Cell:
    """One ``<td>``: its text, CSS class, tooltip, the provenance tag of a paper number and the
    page anchor it links to."""

    text: str
    css: str = ""
    title: str = ""
    tag: str = ""
    href: str = ""


@dataclass(frozen=True)
class Table:
    """A table: plain-text header, rows of cells, a caption and summary rows (shown in bold)."""

    header: Sequence[str]
    rows: Sequence[Sequence[Cell]]
    caption: str = ""
    summary: Sequence[Sequence[Cell]] = field(default_factory=tuple)


def _number(value: float) -> str:
    """The report's number format: three decimals."""
    return f"{float(value):.3f}"


def _reference(reference: Reference) -> Cell:
    """A paper number; one the paper states outright shows no tag, an inferred one its tag."""
    tag = "" if reference.tag == STATED else reference.tag
    return Cell(str(reference.value), "num", tag=tag)


# --- header -------------------------------------------------------------------------------------


def _flatten(config: Mapping[str, Any], prefix: str = "") -> list[tuple[str, str]]:
    """Nested configuration as (dotted key, JSON value) pairs, in key order."""
    pairs: list[tuple[str, str]] = []
    for key, value in config.items():
        name = f"{prefix}{key}"
        if isinstance(value, Mapping):
            pairs.extend(_flatten(value, f"{name}."))
        else:
            pairs.append((name, json.dumps(value)))
    return pairs


def _timing(timing: Mapping[str, Any]) -> Table:
    """The run's timing: total, learning per episode, median decision time, instructions."""
    rows = []
    if "total_s" in timing:
        rows.append([Cell("whole run"), Cell(f"{timing['total_s']:.1f} s", "num")])
    learn = timing.get("learn_s_per_episode") or []
    if learn:
        mean = sum(learn) / len(learn)
        text = f"{mean:.2f} s mean, {max(learn):.2f} s max over {len(learn)} episodes"
        rows.append([Cell("learning per episode"), Cell(text, "num")])
    if "decision_ms_median" in timing:
        median = f"{timing['decision_ms_median']:.2f} ms"
        rows.append([Cell("decision (median)"), Cell(median, "num")])
    if timing.get("instructions_s"):
        text = f"{timing['instructions_s']:.1f} s (within the whole run)"
        rows.append([Cell("instruction following (§6)"), Cell(text, "num")])
    return Table(["timing", "value"], rows)


def _config(config: Mapping[str, Any]) -> Table:
    """The run's configuration, one dotted setting per row."""
    return Table(["setting", "value"], [[Cell(k), Cell(v)] for k, v in _flatten(config)])


# --- Table 1 ------------------------------------------------------------------------------------


def _table1(results: Results) -> Table | None:
    """Table 1: concept accuracy on the training data and the test episode, paper beside; the
    object concept also once per pick-up and from vision alone, the motion concept on the steps
    where the arm moved (beyond the paper)."""
    if "concept_accuracy" not in results:
        return None
    ours = results["concept_accuracy"]
    rows = []
    for concept in CONCEPTS:
        row = [Cell(concept)]
        for split in ("train", "test"):
            value = ours.get(split, {}).get(concept)
            row.append(Cell("—" if value is None else _number(value), "num"))
            row.append(Cell(_number(TABLE1[split][concept].value), "num"))
        rows.append(row)
    extra = results.get("object_accuracy")
    if extra:
        for label, scores in (
            ("object, once per pick-up", extra["per_pickup"]),
            ("object, from vision alone", extra["vision_only"]),
        ):
            cells = [Cell(_number(scores[split]), "num") for split in ("train", "test")]
            rows.append([Cell(label), cells[0], Cell("—", "num"), cells[1], Cell("—", "num")])
    motion = results.get("motion_accuracy")
    if motion:
        moved, still = motion["moved"], motion["still"]
        cells = [
            Cell(f"{_number(moved[split])} ({round(100 * still[split])} % of steps still)", "num")
            for split in ("train", "test")
        ]
        label = "motion, steps where the arm moved"
        rows.append([Cell(label), cells[0], Cell("—", "num"), cells[1], Cell("—", "num")])
    header = ["concept", "Data 1, 2 (ours)", "Data 1, 2 (paper)", "test (ours)", "test (paper)"]
    return Table(header, rows)


# --- Fig. 8 -------------------------------------------------------------------------------------


def _rewards_summary(results: Results) -> str | None:
    """Fig. 8's numeric summary: mean reward of the first and last episodes and the test one."""
    rewards = results.get("episode_rewards")
    if not rewards:
        return None
    summary = f"Episodes 1–{min(2, len(rewards))}: mean {sum(rewards[:2]) / len(rewards[:2]):.2f}; "
    late = rewards[-3:]
    summary += f"last {len(late)} episodes: mean {sum(late) / len(late):.2f}"
    if "test_episode_reward" in results:
        summary += f"; test episode: {results['test_episode_reward']:.2f}"
    return summary


# --- Table 2 ------------------------------------------------------------------------------------


def _models(section: Mapping[str, Any]) -> list[str]:
    """The models (model 1, model 2) present in a per-model results section."""
    return [m for m in MODELS if m in section]


_TABLE2_LEAD: Final = ("#", "sentence", "heard in training", "denotes (object / motion / reward)")
"""Table 2's columns before the models' predictions."""
_SPLITS: Final = {"heard": "heard verbatim in training", "unheard": "never heard in training"}
"""The sentence groups Table 2 counts apart: key of the understanding results → row label."""


def _sentence_rows(understanding: Mapping[str, Any], models: Sequence[str]) -> list[dict]:
    """One record per Table 2 sentence: its text, what it denotes, whether the robot heard it
    in training, and each model's entry."""
    records: dict[str, dict[str, Any]] = {}
    for model in models:
        for entry in understanding[model].get("sentences", []):
            record = records.setdefault(
                entry["sentence"], {"truth": entry["truth"], "heard": entry.get("heard")}
            )
            record[model] = entry
    return [{"sentence": s, **r} for s, r in records.items()]


def _prediction_cell(
    entry: Mapping[str, Any] | None, truth: Mapping[str, str], concept: str
) -> Cell:
    """A predicted name with ✓ / ✗ against the sentence's meaning; its probability as a tooltip."""
    if entry is None:
        return Cell("—", "none")
    predicted = entry["predicted"][concept]
    ok = predicted == truth[concept]
    probability = entry.get("probabilities", {}).get(concept, {}).get(predicted)
    tip = f"p = {probability:.3f}" if probability is not None else ""
    return Cell(f"{predicted} {'✓' if ok else '✗'}", "ok" if ok else "bad", tip)


def _heard_cell(heard: bool | None) -> Cell:
    """Whether the robot heard the sentence verbatim in training ("—" for older results)."""
    return Cell("—" if heard is None else ("yes" if heard else "never"))


def _lead(label: str) -> list[Cell]:
    """A summary row's first cells: its label, then blanks up to the models' columns."""
    return [Cell(label)] + [Cell("")] * (len(_TABLE2_LEAD) - 1)


def _accuracy_row(understanding: Mapping[str, Any], models: Sequence[str]) -> list[Cell]:
    """The accuracy row of Table 2: accuracy and correct / n per model and concept."""
    row = _lead("accuracy")
    for model in models:
        result = understanding[model]
        n = int(result.get("n", 0))
        for concept in CONCEPTS:
            accuracy = float(result.get(concept, 0.0))
            row.append(Cell(f"{_number(accuracy)} ({round(accuracy * n)}/{n})", "num"))
    return row


def _split_rows(understanding: Mapping[str, Any], models: Sequence[str]) -> list[list[Cell]]:
    """Correct / n per model and concept among the sentences heard verbatim in training and
    among those never heard (absent from older results)."""
    rows = []
    for key, label in _SPLITS.items():
        if not all(key in understanding[m] for m in models):
            continue
        n = understanding[models[0]][key]["n"]
        row = _lead(f"{label} ({n})")
        for model in models:
            counts = understanding[model][key]
            row += [Cell(f"{counts[c]}/{counts['n']}", "num") for c in CONCEPTS]
        rows.append(row)
    return rows


def _paper_row(models: Sequence[str]) -> list[Cell]:
    """The paper's row of Table 2 / Fig. 12 (model 1: 24 / 24; model 2: direction only)."""
    row = _lead("paper")
    paper = {"model1": TABLE2_MODEL1, "model2": TABLE2_MODEL2}
    for model in models:
        for concept in CONCEPTS:
            reference = paper[model][concept]
            if isinstance(reference.value, int):
                text = f"{reference.value}/{TABLE2_N}"
            else:
                text = str(reference.value)
            row.append(Cell(text, tag=reference.tag))
    return row


def _table2(results: Results) -> Table | None:
    """Table 2: the 24 sentences → predicted object, motion, reward for model 1 and model 2,
    with the correct counts of the sentences heard in training and of the others apart."""
    understanding = results.get("understanding", {})
    models = _models(understanding)
    if not models:
        return None
    header = [*_TABLE2_LEAD] + [f"{MODEL_LABELS[m]}: {c}" for m in models for c in CONCEPTS]
    rows = []
    for index, record in enumerate(_sentence_rows(understanding, models), start=1):
        truth = record["truth"]
        meaning = " / ".join(str(truth[c]) for c in CONCEPTS)
        row = [
            Cell(str(index), "num"),
            Cell(record["sentence"]),
            _heard_cell(record["heard"]),
            Cell(meaning),
        ]
        row += [_prediction_cell(record.get(m), truth, c) for m in models for c in CONCEPTS]
        rows.append(row)
    summary = [
        _accuracy_row(understanding, models),
        *_split_rows(understanding, models),
        _paper_row(models),
    ]
    return Table(header, rows, summary=summary)


# --- Fig. 10 ------------------------------------------------------------------------------------


def _generation_counts(generation: Mapping[str, Any]) -> Table:
    """Fig. 10B as a table: correct / wrong / missing per concept and grammar, paper beside."""
    n = generation["n"]
    rows = []
    for concept in CONCEPTS:
        counts = generation.get(concept)
        if counts is None:
            continue
        paper = FIG10B.get(concept)
        row = [Cell(concept)] + [Cell(str(counts.get(j, 0)), "num") for j in JUDGEMENT_MARKS]
        row += [_reference(paper[j]) if paper else Cell("—", "num") for j in JUDGEMENT_MARKS]
        rows.append(row)
    grammatical = generation["grammatical"]
    rows.append(
        [Cell("grammar"), Cell(str(grammatical), "num"), Cell(str(n - grammatical), "num")]
        + [Cell("—", "num")] * 4
    )
    header = ["", "correct (○)", "wrong (×)", "missing (Δ)"]
    header += [f"paper {h} (of {FIG10_N})" for h in ("correct", "wrong", "missing")]
    return Table(header, rows, f"{n} sentences generated from the test episode's observations")


def _generation_examples(examples: Sequence[Mapping[str, Any]], language: str) -> Table:
    """Fig. 10A: every sentence with the observation, the judgements and the rule of the
    partner's grammar (in ``language``, docs/grammar.md) that accepts it."""
    rows = []
    words = lexicon(language)
    for index, example in enumerate(examples, start=1):
        observation = example["observation"]
        grammatical = example["grammatical"]
        row = [Cell(str(index), "num")]
        row += [Cell(str(observation[c])) for c in CONCEPTS]
        row.append(Cell(example["sentence"]))
        row.append(Cell("○" if grammatical else "×", "ok" if grammatical else "bad"))
        row.append(Cell(parse(example["sentence"], words).rule or "—"))
        for concept in CONCEPTS:
            judgement = example.get(concept, "missing")
            css = {"correct": "ok", "wrong": "bad"}.get(judgement, "none")
            row.append(Cell(JUDGEMENT_MARKS.get(judgement, str(judgement)), css))
        rows.append(row)
    header = ["#", "object", "motion", "reward", "generated sentence", "grammar", "rule"]
    header += [f"{c} judged" for c in CONCEPTS]
    caption = (
        f"Every sentence, judged by the {words.name} grammar of docs/grammar.md (rule: the "
        "template or pattern that accepts it; ○ correct, × wrong, Δ not mentioned)"
    )
    return Table(header, rows, caption)


# --- Fig. 11 ------------------------------------------------------------------------------------


def _log_likelihood(results: Results) -> Table | None:
    """Fig. 11's table: the first and last log-likelihood of every module per model."""
    log_likelihood = results.get("log_likelihood")
    if log_likelihood is None:
        return None
    models = _models(log_likelihood)
    modules = list(dict.fromkeys(k for m in models for k in log_likelihood[m]))
    rows = []
    for module in modules:
        row = [Cell(module)]
        for model in models:
            values = log_likelihood[model].get(module) or []
            text = f"{values[0]:.1f} → {values[-1]:.1f} ({len(values)} sweeps)" if values else "—"
            row.append(Cell(text, "num"))
        rows.append(row)
    return Table(["module", *(f"{MODEL_LABELS[m]}: first → last" for m in models)], rows)


# --- Fig. 12 ------------------------------------------------------------------------------------


def _fig12(results: Results) -> Table | None:
    """Fig. 12's table: understanding accuracy per concept, model 1 vs model 2."""
    understanding = results.get("understanding", {})
    models = _models(understanding)
    if not models:
        return None
    rows = [
        [Cell(MODEL_LABELS[m])]
        + [Cell(_number(understanding[m].get(c, 0.0)), "num") for c in CONCEPTS]
        for m in models
    ]
    return Table(["model", *CONCEPTS], rows)


def _instructions(results: Results) -> tuple[Table, Table] | None:
    """§6's tables: the success of the planner and of the policy alone, by start, and per
    instruction."""
    following = results.get("instructions")
    if not following:
        return None
    methods = {"planner": "planner (Viterbi)", "baseline": "policy alone"}
    summary = []
    for key, label in methods.items():
        m = following[key]
        steps = "—" if m["mean_steps"] is None else f"{m['mean_steps']:.2f}"
        summary.append(
            [Cell(label), Cell(_number(m["success"]), "num")]
            + [Cell(_number(m["by_start"][s]), "num") for s in ("empty", "holding")]
            + [Cell(steps, "num"), Cell(str(m["n"]), "num")]
        )
    caption = (
        f"Desk layouts {following['layouts']} of the test toys, at most "
        f"{following['max_steps']} steps a trial; instructions understood right: "
        f"{_number(following['understood'])}."
    )
    header = ["method", "success", "hand empty", "holding another toy", "mean steps", "trials"]
    rows = []
    for r in following["sentences"]:
        understood = r.get("understood")
        said = (
            "not read" if understood is None else f"{understood['object']}, {understood['motion']}"
        )
        right = understood is not None and (understood["object"], understood["motion"]) == (
            r["object"],
            r["motion"],
        )
        rows.append(
            [
                Cell(r["sentence"]),
                Cell(f"{r['object']}, {r['motion']}"),
                Cell(said, "ok" if right else "bad"),
                Cell(_number(r["planner"]), "num"),
                Cell(_number(r["baseline"]), "num"),
            ]
        )
    per_sentence = Table(["instruction", "asks", "understood", *methods.values()], rows)
    return Table(header, summary, caption), per_sentence


# --- the results first ------------------------------------------------------------------------


def _glance_row(result: str, ours: str, paper: str, anchor: str, tag: str = "") -> list[Cell]:
    """One line of the summary: what (linked to its section), this run's figure, the paper's."""
    return [Cell(result, href=f"#{anchor}"), Cell(ours, "num"), Cell(paper, "num", tag=tag)]


def _glance(results: Results) -> Table | None:
    """The page's first table: the run's headline figures beside the paper's (Table 1, Fig. 8,
    Table 2, Fig. 10, the instructions of §6), each linked to the section below that details it.
    None when the results hold none of them."""
    rows: list[list[Cell]] = []
    accuracy = results.get("concept_accuracy", {})
    for concept in CONCEPTS:
        if concept in accuracy.get("train", {}) and concept in accuracy.get("test", {}):
            ours = f"{_number(accuracy['train'][concept])} / {_number(accuracy['test'][concept])}"
            paper = " / ".join(_number(TABLE1[split][concept].value) for split in ("train", "test"))
            rows.append(_glance_row(f"Table 1: {concept} (train / test)", ours, paper, "table1"))
    rewards = results.get("episode_rewards")
    if rewards:
        ours = f"{rewards[0]:.1f} → {rewards[-1]:.1f}"
        if "test_episode_reward" in results:
            ours += f" (test {results['test_episode_reward']:.1f})"
        label = "Fig. 8: reward, first → last episode"
        rows.append(_glance_row(label, ours, "rises", "fig8", TRENDS["fig8"][0].tag))
    model1 = results.get("understanding", {}).get("model1")
    if model1:
        n = int(model1.get("n", TABLE2_N))
        ours = " / ".join(f"{round(float(model1[c]) * n)}/{n}" for c in CONCEPTS)
        paper = " / ".join(f"{TABLE2_MODEL1[c].value}/{TABLE2_N}" for c in CONCEPTS)
        label = f"Table 2, {MODEL_LABELS['model1']}: {' / '.join(CONCEPTS)}"
        rows.append(_glance_row(label, ours, paper, "table2"))
    generation = results.get("generation")
    if generation:
        n = generation["n"]
        for concept in CONCEPTS:
            if concept in generation:
                paper = FIG10B.get(concept)
                said = f"{paper['correct'].value}/{FIG10_N}" if paper else "nearly all (no count)"
                ours = f"{generation[concept]['correct']}/{n}"
                rows.append(_glance_row(f"Fig. 10: {concept} correct", ours, said, "fig10"))
        ours = f"{generation['grammatical']}/{n}"
        rows.append(_glance_row("Fig. 10: grammatical", ours, "nearly all (no count)", "fig10"))
    following = results.get("instructions")
    if following:
        ours = (
            f"{_number(following['planner']['success'])} "
            f"(policy alone {_number(following['baseline']['success'])})"
        )
        rows.append(_glance_row("§6: instructions carried out", ours, "not run", "instructions"))
        understood = _number(following["understood"])
        rows.append(
            _glance_row("§6: instructions understood", understood, "not run", "instructions")
        )
    if not rows:
        return None
    return Table(["result", "this run", "paper"], rows)


# --- page ---------------------------------------------------------------------------------------


def _data_uri(path: Path) -> str:
    """A PNG file as a base64 data URI."""
    return "data:image/png;base64," + base64.b64encode(Path(path).read_bytes()).decode("ascii")


def render_html(results: Results, figures: Mapping[str, Path]) -> str:
    """The report page for ``results``, embedding the PNGs of ``figures`` (key → path)."""
    generation = results.get("generation")
    return template("cogarch.tabletop.experiment", TEMPLATE).render(
        seed=results.get("seed"),
        figures={key: _data_uri(path) for key, path in figures.items()},
        trends=TRENDS,
        glance=_glance(results),
        timing=_timing(results.get("timing", {})),
        config=_config(results.get("config", {})),
        table1=_table1(results),
        rewards_summary=_rewards_summary(results),
        table2=_table2(results),
        generation_counts=None if generation is None else _generation_counts(generation),
        generation_examples=(
            None
            if generation is None
            else _generation_examples(
                generation.get("examples", []),
                results.get("config", {}).get("partner", {}).get("language", "ja"),
            )
        ),
        log_likelihood=_log_likelihood(results),
        fig12=_fig12(results),
        instructions=_instructions(results),
    )


def write_report(results: Results, out_dir: Path) -> Path:
    """Write ``out_dir/report.html`` (self-contained) and ``out_dir/figures/*.png``; the page path.

    The page is written atomically (:func:`cogarch.persistence.write_atomically`).
    """
    figures_dir = Path(out_dir) / FIGURES_DIR
    figures_dir.mkdir(parents=True, exist_ok=True)
    figures = draw_all(results, figures_dir)
    page = render_html(results, figures)
    return write_atomically(Path(out_dir) / REPORT_NAME, page.encode("utf-8"))

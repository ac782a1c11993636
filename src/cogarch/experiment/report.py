"""The experiment's report: one self-contained HTML page from a results dictionary.

:func:`write_report` draws the figures (:mod:`cogarch.experiment.figures`) into
``out_dir/figures/`` and writes ``out_dir/report.html`` with every table and figure of the
paper's evaluation (Table 1, Figs. 8–13, Table 2), the paper's numbers
(:mod:`cogarch.experiment.paper_numbers`) beside the run's, the figures embedded as base64 data
URIs and the style inline: the page references nothing outside itself. All text from the data is
HTML-escaped. Sections whose results are absent (a partial run) say so instead of failing.
"""

from __future__ import annotations

import base64
import html
import json
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any, Final

from cogarch.experiment.figures import MODEL_LABELS, MODELS, Results, draw_all, write_atomically
from cogarch.experiment.paper_numbers import (
    FACT,
    FIG10_N,
    FIG10B,
    TABLE1,
    TABLE2_MODEL1,
    TABLE2_MODEL2,
    TABLE2_N,
    TRENDS,
    Reference,
)
from cogarch.names import CONCEPTS

REPORT_NAME: Final = "report.html"
FIGURES_DIR: Final = "figures"
JUDGEMENT_MARKS: Final = {"correct": "○", "wrong": "×", "missing": "Δ"}
"""Fig. 10A's marks: ○ correct, × wrong, Δ not mentioned."""

STYLE: Final = """
body { font-family: system-ui, sans-serif; margin: 0; color: #222; background: #fafafa; }
main { max-width: 1100px; margin: 0 auto; padding: 1.5em; background: #fff; }
h1 { margin-bottom: 0.2em; } h2 { border-bottom: 1px solid #ddd; padding-bottom: 0.2em; }
table { border-collapse: collapse; margin: 0.8em 0; font-size: 0.9em; }
th, td { border: 1px solid #ccc; padding: 0.25em 0.6em; text-align: left; vertical-align: top; }
th { background: #f0f0f0; } td.num { text-align: right; font-variant-numeric: tabular-nums; }
td.ok { background: #e8f5e9; } td.bad { background: #ffebee; } td.none { background: #f5f5f5; }
tr.summary td { font-weight: bold; background: #fffde7; }
figure { margin: 1em 0; } figure img { max-width: 100%; border: 1px solid #eee; }
figcaption { font-size: 0.9em; color: #555; }
ul.paper { font-size: 0.9em; color: #444; } .tag { font-size: 0.75em; color: #888; }
p.missing { color: #b71c1c; font-style: italic; } code { background: #f3f3f3; padding: 0 0.2em; }
"""


def _esc(value: object) -> str:
    """HTML-escape any value's text (quotes included)."""
    return html.escape(str(value), quote=True)


def _number(value: float) -> str:
    """The report's number format: three decimals."""
    return f"{float(value):.3f}"


def _cell(content: str, css: str = "") -> str:
    """One ``<td>``; ``content`` is markup already escaped by the caller."""
    return f'<td class="{css}">{content}</td>' if css else f"<td>{content}</td>"


def _table(
    header: Sequence[str],
    rows: Iterable[Sequence[str]],
    caption: str = "",
    summary: Iterable[Sequence[str]] = (),
) -> str:
    """A table; ``header`` is plain text, ``rows`` and ``summary`` rows are ``<td>`` markup."""
    head = "".join(f"<th>{_esc(h)}</th>" for h in header)
    body = "\n".join(f"<tr>{''.join(row)}</tr>" for row in rows)
    body += "".join(f'<tr class="summary">{"".join(row)}</tr>' for row in summary)
    title = f"<caption>{_esc(caption)}</caption>" if caption else ""
    return f"<table>{title}<thead><tr>{head}</tr></thead><tbody>\n{body}\n</tbody></table>"


def _section(anchor: str, title: str, *parts: str) -> str:
    """A titled section of the report."""
    return f'<section id="{anchor}">\n<h2>{_esc(title)}</h2>\n' + "\n".join(parts) + "\n</section>"


def _absent(what: str) -> str:
    """The note shown in place of a section whose results this run does not have."""
    return f'<p class="missing">Not in this run ({_esc(what)} absent from the results).</p>'


def _paper(references: Iterable[Reference]) -> str:
    """The paper's findings as a list, each with its provenance tag."""
    items = "".join(
        f'<li>{_esc(r.value)} <span class="tag">[{_esc(r.tag)}]</span></li>' for r in references
    )
    return f'<ul class="paper"><li><b>Paper:</b></li>{items}</ul>'


def _reference(reference: Reference) -> str:
    """A paper number; a FACT-inferred one carries its tag (paper-notes §6)."""
    if reference.tag == FACT:
        return _esc(reference.value)
    return f'{_esc(reference.value)} <span class="tag">[{_esc(reference.tag)}]</span>'


def _figure(figures: Mapping[str, Path], key: str, caption: str) -> str:
    """A figure embedded as a base64 PNG data URI, with its caption and the paper's trend."""
    if key not in figures:
        return ""
    data = base64.b64encode(Path(figures[key]).read_bytes()).decode("ascii")
    return (
        f'<figure><img alt="{_esc(caption)}" src="data:image/png;base64,{data}">'
        f"<figcaption>{_esc(caption)}</figcaption></figure>" + _paper(TRENDS.get(key, ()))
    )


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


def _timing(timing: Mapping[str, Any]) -> str:
    """The run's timing: total, learning per episode, median decision time."""
    rows = []
    if "total_s" in timing:
        rows.append([_cell("whole run"), _cell(f"{timing['total_s']:.1f} s", "num")])
    learn = timing.get("learn_s_per_episode") or []
    if learn:
        mean = sum(learn) / len(learn)
        text = f"{mean:.2f} s mean, {max(learn):.2f} s max over {len(learn)} episodes"
        rows.append([_cell("learning per episode"), _cell(_esc(text), "num")])
    if "decision_ms_median" in timing:
        median = f"{timing['decision_ms_median']:.2f} ms"
        rows.append([_cell("decision (median)"), _cell(median, "num")])
    return _table(["timing", "value"], rows)


def _header(results: Results) -> str:
    """Title, seed, configuration and timing."""
    seed = results.get("seed", "?")
    config = _flatten(results.get("config", {}))
    config_table = _table(
        ["setting", "value"], ([_cell(_esc(k)), _cell(_esc(v))] for k, v in config)
    )
    return (
        f"<h1>cogarch experiment — seed {_esc(seed)}</h1>\n"
        "<p>Re-implementation of Miyazawa, Horii, Aoki &amp; Nagai (2019), “Integrated Cognitive "
        "Architecture for Robot Learning of Action and Language”, on the simulated world. "
        "The paper's numbers are shown beside this run's.</p>\n"
        + _timing(results.get("timing", {}))
        + f"\n<details open><summary>Configuration ({len(config)} settings)</summary>"
        + f"{config_table}</details>"
    )


# --- Table 1 ------------------------------------------------------------------------------------


def _table1(results: Results) -> str:
    """Table 1: concept accuracy on the training data and the test episode, paper beside."""
    if "concept_accuracy" not in results:
        return _section("table1", "Table 1 — concept formation (accuracy)", _absent("Table 1"))
    ours = results["concept_accuracy"]
    rows = []
    for concept in CONCEPTS:
        row = [_cell(concept)]
        for split in ("train", "test"):
            value = ours.get(split, {}).get(concept)
            row.append(_cell("—" if value is None else _number(value), "num"))
            row.append(_cell(_number(TABLE1[split][concept].value), "num"))
        rows.append(row)
    header = ["concept", "Data 1, 2 (ours)", "Data 1, 2 (paper)", "test (ours)", "test (paper)"]
    return _section(
        "table1",
        "Table 1 — concept formation (accuracy)",
        "<p>Hungarian-matched accuracy of the lower-level concepts against the ground truth, on "
        "the training data and on the test episode 11.</p>",
        _table(header, rows),
    )


# --- Fig. 8 -------------------------------------------------------------------------------------


def _fig8(results: Results, figures: Mapping[str, Path]) -> str:
    """Fig. 8: accumulated reward per episode, with a numeric summary."""
    title = "Fig. 8 — action learning"
    rewards = results.get("episode_rewards")
    if not rewards:
        return _section("fig8", title, _absent("episode_rewards"))
    summary = f"Episodes 1–{min(2, len(rewards))}: mean {sum(rewards[:2]) / len(rewards[:2]):.2f}; "
    late = rewards[-3:]
    summary += f"last {len(late)} episodes: mean {sum(late) / len(late):.2f}"
    if "test_episode_reward" in results:
        summary += f"; test episode: {results['test_episode_reward']:.2f}"
    caption = "Accumulated reward per episode; × = test episode (novel objects)."
    return _section("fig8", title, _figure(figures, "fig8", caption), f"<p>{_esc(summary)}.</p>")


# --- Fig. 9 -------------------------------------------------------------------------------------


def _fig9(figures: Mapping[str, Path]) -> str:
    """Fig. 9: the learnt BHMM graph."""
    title = "Fig. 9 — learnt language model (BHMM)"
    if "fig9" not in figures:
        return _section("fig9", title, _absent("bhmm_graph"))
    caption = (
        "Hidden states (POS) with their most probable words; edge width ∝ transition "
        "probability; red / green / blue states are linked to the object / motion / reward "
        "concepts. Bars: output probabilities of the concept-linked states' top words."
    )
    return _section("fig9", title, _figure(figures, "fig9", caption))


# --- Table 2 ------------------------------------------------------------------------------------


def _sentence_rows(understanding: Mapping[str, Any], models: Sequence[str]) -> list[dict]:
    """One record per Table 2 sentence: its text, what it denotes, and each model's entry."""
    records: dict[str, dict[str, Any]] = {}
    for model in models:
        for entry in understanding[model].get("sentences", []):
            record = records.setdefault(entry["sentence"], {"truth": entry["truth"]})
            record[model] = entry
    return [{"sentence": s, **r} for s, r in records.items()]


def _prediction_cell(
    entry: Mapping[str, Any] | None, truth: Mapping[str, str], concept: str
) -> str:
    """A predicted name with ✓ / ✗ against the sentence's meaning; its probability as a tooltip."""
    if entry is None:
        return _cell("—", "none")
    predicted = entry["predicted"][concept]
    ok = predicted == truth[concept]
    probability = entry.get("probabilities", {}).get(concept, {}).get(predicted)
    tip = f' title="p = {probability:.3f}"' if probability is not None else ""
    mark = "✓" if ok else "✗"
    return f'<td class="{"ok" if ok else "bad"}"{tip}>{_esc(predicted)} {mark}</td>'


def _accuracy_row(understanding: Mapping[str, Any], models: Sequence[str]) -> list[str]:
    """The accuracy row of Table 2: accuracy and correct / n per model and concept."""
    row = [_cell("accuracy"), _cell(""), _cell("")]
    for model in models:
        result = understanding[model]
        n = int(result.get("n", 0))
        for concept in CONCEPTS:
            accuracy = float(result.get(concept, 0.0))
            row.append(_cell(f"{_number(accuracy)} ({round(accuracy * n)}/{n})", "num"))
    return row


def _paper_row(models: Sequence[str]) -> list[str]:
    """The paper's row of Table 2 / Fig. 12 (model 1: 24 / 24; model 2: direction only)."""
    row = [_cell("paper"), _cell(""), _cell("")]
    paper = {"model1": TABLE2_MODEL1, "model2": TABLE2_MODEL2}
    for model in models:
        for concept in CONCEPTS:
            reference = paper[model][concept]
            if isinstance(reference.value, int):
                text = f"{reference.value}/{TABLE2_N}"
            else:
                text = str(reference.value)
            row.append(_cell(f'{_esc(text)} <span class="tag">[{_esc(reference.tag)}]</span>'))
    return row


def _table2(results: Results) -> str:
    """Table 2: the 24 sentences → predicted object, motion, reward for model 1 and model 2."""
    title = "Table 2 — language understanding of the 24 evaluation sentences"
    understanding = results.get("understanding", {})
    models = [m for m in MODELS if m in understanding]
    if not models:
        return _section("table2", title, _absent("understanding"))
    header = ["#", "sentence", "denotes (object / motion / reward)"] + [
        f"{MODEL_LABELS[m]}: {c}" for m in models for c in CONCEPTS
    ]
    rows = []
    for index, record in enumerate(_sentence_rows(understanding, models), start=1):
        truth = record["truth"]
        meaning = " / ".join(str(truth[c]) for c in CONCEPTS)
        row = [_cell(str(index), "num"), _cell(_esc(record["sentence"])), _cell(_esc(meaning))]
        row += [_prediction_cell(record.get(m), truth, c) for m in models for c in CONCEPTS]
        rows.append(row)
    summary = [_accuracy_row(understanding, models), _paper_row(models)]
    body = _table(header, rows, summary=summary)
    return _section(
        "table2",
        title,
        "<p>Each sentence is recognised from its words alone; ✓ when the predicted name matches "
        "what the sentence denotes (hover a cell for the predicted name's probability).</p>",
        body,
    )


# --- Fig. 10 ------------------------------------------------------------------------------------


def _generation_counts(generation: Mapping[str, Any]) -> str:
    """Fig. 10B as a table: correct / wrong / missing per concept and grammar, paper beside."""
    n = generation["n"]
    rows = []
    for concept in CONCEPTS:
        counts = generation.get(concept)
        if counts is None:
            continue
        paper = FIG10B.get(concept)
        row = [_cell(concept)] + [_cell(str(counts.get(j, 0)), "num") for j in JUDGEMENT_MARKS]
        row += [_cell(_reference(paper[j]) if paper else "—", "num") for j in JUDGEMENT_MARKS]
        rows.append(row)
    grammatical = generation["grammatical"]
    rows.append(
        [_cell("grammar"), _cell(str(grammatical), "num"), _cell(str(n - grammatical), "num")]
        + [_cell("—", "num")] * 4
    )
    header = ["", "correct (○)", "wrong (×)", "missing (Δ)"]
    header += [f"paper {h} (of {FIG10_N})" for h in ("correct", "wrong", "missing")]
    caption = f"{n} sentences generated from the test episode's observations"
    return _table(header, rows, caption)


def _generation_examples(examples: Sequence[Mapping[str, Any]]) -> str:
    """Fig. 10A: example sentences with the observation and the judgements."""
    rows = []
    for index, example in enumerate(examples, start=1):
        observation = example["observation"]
        row = [_cell(str(index), "num")]
        row += [_cell(_esc(observation[c])) for c in CONCEPTS]
        row.append(_cell(_esc(example["sentence"])))
        row.append(
            _cell("○" if example["grammatical"] else "×", "ok" if example["grammatical"] else "bad")
        )
        for concept in CONCEPTS:
            judgement = example.get(concept, "missing")
            css = {"correct": "ok", "wrong": "bad"}.get(judgement, "none")
            row.append(_cell(JUDGEMENT_MARKS.get(judgement, _esc(judgement)), css))
        rows.append(row)
    header = ["#", "object", "motion", "reward", "generated sentence", "grammar"]
    header += [f"{c} judged" for c in CONCEPTS]
    return _table(header, rows, "Examples (○ correct, × wrong, Δ not mentioned)")


def _fig10(results: Results, figures: Mapping[str, Path]) -> str:
    """Fig. 10: sentence generation — the summary chart, the counts and example sentences."""
    title = "Fig. 10 — sentence generation"
    generation = results.get("generation")
    if generation is None:
        return _section("fig10", title, _absent("generation"))
    caption = "Judgements of the generated sentences; dashed: the paper's correct counts."
    return _section(
        "fig10",
        title,
        _figure(figures, "fig10", caption),
        _generation_counts(generation),
        _generation_examples(generation.get("examples", [])),
    )


# --- Fig. 11 ------------------------------------------------------------------------------------


def _fig11(results: Results, figures: Mapping[str, Path]) -> str:
    """Fig. 11: log-likelihood per module, with the first and last values per model."""
    title = "Fig. 11 — log-likelihood during learning"
    log_likelihood = results.get("log_likelihood")
    if log_likelihood is None:
        return _section("fig11", title, _absent("log_likelihood"))
    models = [m for m in MODELS if m in log_likelihood]
    modules = list(dict.fromkeys(k for m in models for k in log_likelihood[m]))
    rows = []
    for module in modules:
        row = [_cell(_esc(module))]
        for model in models:
            values = log_likelihood[model].get(module) or []
            text = f"{values[0]:.1f} → {values[-1]:.1f} ({len(values)} sweeps)" if values else "—"
            row.append(_cell(text, "num"))
        rows.append(row)
    table = _table(["module", *(f"{MODEL_LABELS[m]}: first → last" for m in models)], rows)
    caption = "Log-likelihood of each module per Gibbs sweep, over all learning calls."
    return _section("fig11", title, _figure(figures, "fig11", caption), table)


# --- Fig. 12 ------------------------------------------------------------------------------------


def _fig12(results: Results, figures: Mapping[str, Path]) -> str:
    """Fig. 12: understanding accuracy per concept, model 1 vs model 2."""
    title = "Fig. 12 — understanding accuracy, model 1 vs model 2"
    understanding = results.get("understanding", {})
    models = [m for m in MODELS if m in understanding]
    if not models:
        return _section("fig12", title, _absent("understanding"))
    rows = [
        [_cell(_esc(MODEL_LABELS[m]))]
        + [_cell(_number(understanding[m].get(c, 0.0)), "num") for c in CONCEPTS]
        for m in models
    ]
    caption = "Accuracy of the object, motion and reward predicted from the 24 sentences."
    return _section(
        "fig12", title, _figure(figures, "fig12", caption), _table(["model", *CONCEPTS], rows)
    )


# --- Fig. 13 ------------------------------------------------------------------------------------


def _fig13(figures: Mapping[str, Path]) -> str:
    """Fig. 13: the concept space of the 24 sentences (PCA, 3-D)."""
    title = "Fig. 13 — concept space of the Table 2 sentences"
    if "fig13" not in figures:
        return _section("fig13", title, _absent("concept_space"))
    caption = (
        "3-D PCA of the concept posteriors z* of the 24 sentences; rows: model 1, model 2; "
        "columns: coloured by the object, motion and reward the sentence names."
    )
    return _section("fig13", title, _figure(figures, "fig13", caption))


# --- page ---------------------------------------------------------------------------------------


def render_html(results: Results, figures: Mapping[str, Path]) -> str:
    """The report page for ``results``, embedding the PNGs of ``figures`` (key → path)."""
    seed = results.get("seed", "N")
    reproduce = _section(
        "reproduce",
        "How to reproduce",
        f"<p><code>cogarch experiment --out DIR --seed {_esc(seed)}</code></p>",
    )
    parts = [
        _header(results),
        _table1(results),
        _fig8(results, figures),
        _fig9(figures),
        _table2(results),
        _fig10(results, figures),
        _fig11(results, figures),
        _fig12(results, figures),
        _fig13(figures),
        reproduce,
    ]
    return (
        '<!DOCTYPE html>\n<html lang="en">\n<head>\n<meta charset="utf-8">\n'
        f"<title>cogarch experiment — seed {_esc(seed)}</title>\n<style>{STYLE}</style>\n"
        "</head>\n<body>\n<main>\n" + "\n".join(parts) + "\n</main>\n</body>\n</html>\n"
    )


def write_report(results: Results, out_dir: Path) -> Path:
    """Write ``out_dir/report.html`` (self-contained) and ``out_dir/figures/*.png``; the page path.

    The page is written atomically: a temporary file in ``out_dir``, then ``os.replace``.
    """
    figures_dir = Path(out_dir) / FIGURES_DIR
    figures_dir.mkdir(parents=True, exist_ok=True)
    figures = draw_all(results, figures_dir)
    page = render_html(results, figures)
    return write_atomically(Path(out_dir) / REPORT_NAME, page.encode("utf-8"))

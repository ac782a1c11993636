"""``report.html`` of a ``learn`` run: one self-contained page from its results dictionary.

The page shows the data learnt, the categories of each concept, the concept accuracies (when
the dataset had labels) and the log-likelihood curves of every module (as in the paper's
Fig. 11), drawn with matplotlib's Agg canvas and embedded as a base64 PNG data URI. Every text
from the data or the configuration is HTML-escaped.
"""

from __future__ import annotations

import base64
import html
import io
import json
import math
from collections.abc import Mapping, Sequence
from typing import Any

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

__all__ = ["render_report"]

_STYLE = (
    "body{font-family:system-ui,sans-serif;max-width:1000px;margin:1.5em auto;color:#222}"
    "table{border-collapse:collapse;margin:.8em 0}th,td{border:1px solid #ccc;padding:.25em .6em;"
    "text-align:left}th{background:#f0f0f0}td.num{text-align:right}img{max-width:100%}"
    "pre{background:#f6f6f6;padding:.6em;overflow-x:auto}"
)


def _esc(value: object) -> str:
    return html.escape(str(value), quote=True)


def _table(header: Sequence[str], rows: Sequence[Sequence[object]]) -> str:
    head = "".join(f"<th>{_esc(h)}</th>" for h in header)
    body = "".join(
        "<tr>"
        + "".join(
            f'<td class="num">{v:.3f}</td>' if isinstance(v, float) else f"<td>{_esc(v)}</td>"
            for v in row
        )
        + "</tr>"
        for row in rows
    )
    return f"<table><tr>{head}</tr>{body}</table>"


def _curves(log_likelihood: Mapping[str, Sequence[float]]) -> str:
    """The log-likelihood of every module per sweep, as an ``<img>`` with a data URI."""
    modules = [name for name, values in log_likelihood.items() if values]
    if not modules:
        return "<p>No log-likelihood was recorded.</p>"
    columns = min(3, len(modules))
    rows = math.ceil(len(modules) / columns)
    figure = Figure(figsize=(4.0 * columns, 2.8 * rows), layout="constrained")
    FigureCanvasAgg(figure)
    for index, name in enumerate(modules):
        ax = figure.add_subplot(rows, columns, index + 1)
        values = log_likelihood[name]
        ax.plot(range(1, len(values) + 1), values)
        ax.set_title(name)
        ax.set_xlabel("sweep")
        ax.set_ylabel("log-likelihood")
        ax.grid(alpha=0.3)
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=90)
    data = base64.b64encode(buffer.getvalue()).decode("ascii")
    return f'<img alt="log-likelihood of each module" src="data:image/png;base64,{data}">'


def render_report(results: Mapping[str, Any]) -> str:
    """The HTML page of a ``learn`` run's ``results`` (see :func:`cogarch.data.learn`)."""
    data = results["data"]
    summary = _table(
        ["rows", "episodes", "modalities (columns)", "utterances", "labels"],
        [
            [
                data["n_rows"],
                data["n_episodes"],
                ", ".join(f"{m} ({d})" for m, d in data["modalities"].items()),
                "yes" if data["has_utterances"] else "no",
                "yes" if data["has_labels"] else "no",
            ]
        ],
    )
    accuracy = results.get("concept_accuracy")
    rows = [[c, k, accuracy[c] if accuracy and c in accuracy else "–"]
            for c, k in results["n_categories"].items()]  # fmt: skip
    timing = results["timing"]
    per_episode = timing["learn_s_per_episode"]
    parts = [
        "<h1>cogarch learn</h1>",
        "<h2>Data</h2>",
        summary,
        "<h2>Concepts</h2>",
        "<p>Accuracy: share of labelled rows whose category, named by the one-to-one matching "
        "of categories to labels that agrees most (Hungarian), equals the label.</p>",
        _table(["concept", "categories", "accuracy"], rows),
        "<h2>Log-likelihood during learning</h2>",
        "<p>Per sweep of each module's sampler, episode after episode: each new episode adds "
        "rows, so the log joint steps down where it starts.</p>",
        _curves(results["log_likelihood"]),
        "<h2>Timing</h2>",
        _table(
            ["total (s)", "episodes learnt", "learning per episode, mean (s)"],
            [[timing["total_s"], len(per_episode), sum(per_episode) / max(1, len(per_episode))]],
        ),
        "<h2>Configuration</h2>",
        f"<pre>{_esc(json.dumps(results['config'], indent=1, sort_keys=True))}</pre>",
    ]
    body = "\n".join(parts)
    return (
        '<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
        f"<title>cogarch learn</title><style>{_STYLE}</style></head>\n<body>\n{body}\n"
        "</body></html>\n"
    )

"""``report.html`` of a ``learn`` run: one self-contained page from its results dictionary.

The page shows the data learnt, the categories of each concept, the concept accuracies (when
the dataset had labels) and the log-likelihood curves of every module (as in the paper's
Fig. 11), drawn with matplotlib's Agg canvas and embedded as a base64 PNG data URI. Every text
from the data or the configuration is escaped by the template (autoescaping).
"""

from __future__ import annotations

import base64
import io
import json
import math
from collections.abc import Mapping, Sequence
from typing import Any

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from cogarch.templates import template

__all__ = ["render_report"]


def _curves(log_likelihood: Mapping[str, Sequence[float]]) -> str | None:
    """The log-likelihood of every module per sweep, as a PNG data URI (``None`` if empty)."""
    modules = [name for name, values in log_likelihood.items() if values]
    if not modules:
        return None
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
    return "data:image/png;base64," + base64.b64encode(buffer.getvalue()).decode("ascii")


def render_report(results: Mapping[str, Any]) -> str:
    """The HTML page of a ``learn`` run's ``results`` (see :func:`cogarch.data.learn`),
    from ``templates/learn_report.html.j2`` with autoescaping."""
    data = results["data"]
    accuracy = results.get("concept_accuracy") or {}
    timing = results["timing"]
    per_episode = timing["learn_s_per_episode"]
    return template("cogarch.data", "learn_report.html.j2").render(
        data_row=[
            data["n_rows"],
            data["n_episodes"],
            ", ".join(f"{m} ({d})" for m, d in data["modalities"].items()),
            "yes" if data["has_utterances"] else "no",
            "yes" if data["has_labels"] else "no",
        ],
        concept_rows=[[c, k, accuracy.get(c, "–")] for c, k in results["n_categories"].items()],
        curves=_curves(results["log_likelihood"]),
        timing_row=[
            timing["total_s"],
            len(per_episode),
            sum(per_episode) / max(1, len(per_episode)),
        ],
        config=json.dumps(results["config"], indent=1, sort_keys=True),
    )

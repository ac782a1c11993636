"""``sweep.html``: one self-contained page of a sweep's figures.

A table metric × condition (mean ± sd over the seeds, and the number of runs), the paper's value
beside each metric, and a strip plot of every metric across the seeds (one dot per run, the
condition's mean as a bar, the paper's value dashed), embedded as a PNG data URI, and each failed
run's one-line error with a link to its traceback. Rendered from ``templates/sweep.html.j2``
with autoescaping (:func:`cogarch.templates.template`).
"""

from __future__ import annotations

import base64
import io
import math
from collections.abc import Mapping
from typing import Any, Final

from matplotlib.figure import Figure

from cogarch.persistence import write_atomically
from cogarch.sweep.runner import Sweep
from cogarch.templates import template

__all__ = ["render_html", "render_markdown", "write_html"]

PAGE_FILE: Final = "sweep.html"
PLOT_COLUMNS: Final = 4
DPI: Final = 90

Summary = Mapping[str, Any]


def _cell(stats: Mapping[str, Any] | None) -> str:
    if stats is None:
        return "–"
    digits = 3 if abs(stats["mean"]) < 10 else 1  # accuracies to 0.001, counts and seconds to 0.1
    sd = "" if stats["sd"] is None else f" ± {stats['sd']:.{digits}f}"
    return f"{stats['mean']:.{digits}f}{sd} (n={stats['n']})"


def _shown_metrics(summary: Summary) -> list[str]:
    """The metrics at least one condition has a value of, in the summary's order."""
    conditions = summary["conditions"].values()
    return [key for key in summary["metrics"] if any(key in c["metrics"] for c in conditions)]


def _table(summary: Summary) -> list[dict[str, Any]]:
    rows = []
    for key in _shown_metrics(summary):
        meta = summary["metrics"][key]
        rows.append(
            {
                "label": meta["label"],
                "key": key,
                "paper": "" if meta["paper"] is None else f"{meta['paper']:g}",
                "cells": [_cell(c["metrics"].get(key)) for c in summary["conditions"].values()],
            }
        )
    return rows


def render_markdown(summary: Summary) -> str:
    """The table of ``sweep.html`` as a Markdown table (for a README or a paper's draft)."""
    names = list(summary["conditions"])
    lines = [
        "| metric | paper | " + " | ".join(names) + " |",
        "|---|---|" + "---|" * len(names),
    ]
    for row in _table(summary):
        lines.append(
            f"| {row['label']} | {row['paper'] or '–'} | " + " | ".join(row["cells"]) + " |"
        )
    return "\n".join(lines) + "\n"


def strip_plots(summary: Summary) -> bytes:
    """Every metric across the seeds, one panel each: a PNG."""
    keys = _shown_metrics(summary)
    names = list(summary["conditions"])
    rows = max(1, math.ceil(len(keys) / PLOT_COLUMNS))
    width = max(2.6, 0.5 + 0.55 * len(names))
    figure = Figure(figsize=(width * PLOT_COLUMNS, 2.3 * rows), layout="constrained")
    for i, key in enumerate(keys):
        ax = figure.add_subplot(rows, PLOT_COLUMNS, i + 1)
        for x, name in enumerate(names):
            stats = summary["conditions"][name]["metrics"].get(key)
            if stats is None:
                continue
            values = list(stats["values"].values())
            spread = 0.3 / len(values)  # dots side by side, in seed order
            xs = [x + (j - (len(values) - 1) / 2) * spread for j in range(len(values))]
            ax.scatter(xs, values, s=14, color="#1e88e5", zorder=3)
            ax.hlines(stats["mean"], x - 0.3, x + 0.3, color="#222", linewidth=1.5)
        paper = summary["metrics"][key]["paper"]
        if paper is not None:
            ax.axhline(paper, color="#e53935", linestyle="--", linewidth=1, label="paper")
        ax.set_title(summary["metrics"][key]["label"], fontsize=8)
        ax.set_xticks(range(len(names)), names, fontsize=7, rotation=20)
        ax.set_xlim(-0.6, len(names) - 0.4)
        ax.tick_params(axis="y", labelsize=7)
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=DPI)
    return buffer.getvalue()


def render_html(summary: Summary) -> str:
    """The page for a summary (:func:`cogarch.sweep.aggregate.sweep_summary`)."""
    plots = base64.b64encode(strip_plots(summary)).decode("ascii")
    return template("cogarch.sweep", "sweep.html.j2").render(
        seeds=summary["seeds"],
        conditions=summary["conditions"],
        rows=_table(summary),
        failed=summary["failed"],
        plots="data:image/png;base64," + plots,
    )


def write_html(sweep: Sweep, summary: Summary) -> None:
    """Write ``sweep.html`` atomically."""
    write_atomically(sweep.out / PAGE_FILE, render_html(summary).encode("utf-8"))

"""The experiment's figures (paper Figs. 8–13) as pure functions of a results dictionary.

Every ``plot_*`` function takes the results dictionary (what ``results.json`` holds;
docs/architecture.md) and a PNG path, draws one figure with matplotlib's Agg canvas (no display,
no pyplot state) and writes it atomically. Parts of a figure whose data is absent from a partial
run (e.g. model 2, the BHMM log-likelihood) are left out; :func:`draw_all` draws every figure
whose top-level key is present.
"""

from __future__ import annotations

import io
import math
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import Any, Final

import numpy as np
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import Patch

from cogarch.persistence import write_atomically
from cogarch.tabletop.experiment.paper_numbers import FIG10B
from cogarch.tabletop.names import CATEGORIES, CONCEPTS, MOTIONS, REWARD_SIGNS

Results = dict[str, Any]
Edges = dict[tuple[int, int], float]
"""Fig. 9 transitions shown: (from state, to state) → probability."""
Layers = list[list[int]]
"""Fig. 9 layout: columns of state ids, left to right."""

DPI: Final = 110
MODELS: Final = ("model1", "model2")
MODEL_LABELS: Final = {"model1": "model 1 (with BHMM)", "model2": "model 2 (no BHMM)"}
MODEL_COLOURS: Final = {"model1": "tab:blue", "model2": "tab:orange"}
CONCEPT_COLOURS: Final = {"object": "#e57373", "motion": "#81c784", "reward": "#64b5f6"}
"""Fig. 9's convention: red, green and blue nodes are linked to object, motion and reward."""
UNLINKED_COLOUR: Final = "#eeeeee"
JUDGEMENT_COLOURS: Final = {"correct": "#43a047", "wrong": "#e53935", "missing": "#bdbdbd"}
CONCEPT_VALUES: Final = {"object": CATEGORIES, "motion": MOTIONS, "reward": REWARD_SIGNS}
LL_MODULES: Final = ("object", "motion", "reward", "top", "bhmm")
NODE_WORDS: Final = 3
NODE_HEIGHT: Final = 0.85
"""Inches per node in a Fig. 9 column (an id and three words)."""
STAGGER: Final = 0.3
"""Horizontal zigzag of the nodes within a Fig. 9 column, so that edges between them show."""
BAR_WORDS: Final = 10
MAX_BAR_PANELS: Final = 6


def _new_figure(width: float, height: float, layout: str | None = "constrained") -> Figure:
    """A figure on its own Agg canvas (no pyplot, no display); ``layout`` is matplotlib's
    layout engine (``None``: the figure places its axes itself)."""
    figure = Figure(figsize=(width, height), layout=layout)
    FigureCanvasAgg(figure)
    return figure


def _save(figure: Figure, path: Path) -> Path:
    """Render ``figure`` as PNG and write it atomically to ``path``."""
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=DPI)
    return write_atomically(Path(path), buffer.getvalue())


def _models(section: dict[str, Any]) -> list[str]:
    """The models (model 1, model 2) present in a per-model results section."""
    return [m for m in MODELS if m in section]


# --- Fig. 8 -------------------------------------------------------------------------------------


def plot_rewards(results: Results, path: Path) -> Path:
    """Fig. 8: accumulated reward per training episode; the test episode (novel objects) as ×."""
    rewards = results["episode_rewards"]
    episodes = np.arange(1, len(rewards) + 1)
    figure = _new_figure(6.0, 3.6)
    ax = figure.add_subplot()
    ax.plot(episodes, rewards, "o-", color="tab:blue", label="training episodes (data 1, 2)")
    if "test_episode_reward" in results:
        ax.plot(
            [len(rewards) + 1],
            [results["test_episode_reward"]],
            "x",
            color="tab:red",
            markersize=12,
            markeredgewidth=2.5,
            label="test episode (novel objects)",
        )
    ax.set_xticks(np.arange(1, len(rewards) + 2))
    ax.set_xlabel("episode")
    ax.set_ylabel("accumulated reward")
    ax.set_title("Fig. 8 — accumulated reward per episode")
    ax.grid(alpha=0.3)
    ax.legend(loc="best", fontsize="small")
    return _save(figure, path)


# --- Fig. 9 -------------------------------------------------------------------------------------


def _shown_edges(transitions: Iterable[Sequence[float]], eos: int, threshold: float) -> Edges:
    """Edges drawn in Fig. 9: those with probability ≥ ``threshold`` and each state's best one.

    Keeping every state's most probable successor keeps the graph connected along the most
    probable paths even when the transitions are diffuse. Returns ``{(from, to): probability}``;
    nothing leaves EOS.
    """
    edges = {(int(a), int(b)): float(p) for a, b, p in transitions if int(a) != eos}
    best: dict[int, tuple[int, int]] = {}
    for (a, b), p in edges.items():
        if a not in best or p > edges[best[a]]:
            best[a] = (a, b)
    return {e: p for e, p in edges.items() if p >= threshold or best[e[0]] == e}


def _layers(bos: int, eos: int, edges: Iterable[tuple[int, int]]) -> Layers:
    """Layered layout: a state's column is its shortest distance from BOS; EOS comes last.

    States not reachable from BOS through the shown edges are left out.
    """
    successors: dict[int, list[int]] = {}
    for a, b in edges:
        if a != b:
            successors.setdefault(a, []).append(b)
    depth = {bos: 0}
    frontier = [bos]
    while frontier:
        following = []
        for a in frontier:
            for b in sorted(successors.get(a, [])):
                if b not in depth and b != eos:
                    depth[b] = depth[a] + 1
                    following.append(b)
        frontier = following
    columns = [
        sorted(s for s, d in depth.items() if d == k) for k in range(max(depth.values()) + 1)
    ]
    return [*columns, [eos]]


def _node_label(state: dict[str, Any] | None, node: int, bos: int, eos: int) -> str:
    """The text of a Fig. 9 node: its id (or BOS / EOS) and its most probable words."""
    if node == bos:
        return "BOS"
    if node == eos:
        return "EOS"
    words = [str(w) for w, _ in (state or {}).get("top_words", [])[:NODE_WORDS]]
    return "\n".join([f"s{node}", *words])


def _graph_layout(graph: dict[str, Any], threshold: float) -> tuple[Edges, Layers]:
    """The edges shown in Fig. 9 and the layers of the states they reach from BOS."""
    edges = _shown_edges(graph["transitions"], int(graph["eos"]), threshold)
    return edges, _layers(int(graph["bos"]), int(graph["eos"]), edges)


def _draw_graph(
    ax: Axes, graph: dict[str, Any], edges: Edges, layers: Layers, threshold: float
) -> None:
    """Fig. 9's graph: nodes in BFS layers from BOS, edge widths ∝ transition probability."""
    states = {int(s["id"]): s for s in graph["states"]}
    bos, eos = int(graph["bos"]), int(graph["eos"])
    position = {
        node: (x + STAGGER * (y % 2 - 0.5) * (len(column) > 1), (len(column) - 1) / 2 - y)
        for x, column in enumerate(layers)
        for y, node in enumerate(column)
    }
    boxes = {}
    for node, (x, y) in position.items():
        concept = states.get(node, {}).get("concept")
        label = _node_label(states.get(node), node, bos, eos)
        if edges.get((node, node), 0.0) >= threshold:
            label += f"\n↻ {edges[(node, node)]:.2f}"
        boxes[node] = ax.text(
            x,
            y,
            label,
            ha="center",
            va="center",
            fontsize=7,
            zorder=3,
            bbox={
                "boxstyle": "round,pad=0.4",
                "facecolor": CONCEPT_COLOURS.get(concept, UNLINKED_COLOUR),
                "edgecolor": "#555555",
            },
        )
    for (a, b), p in edges.items():
        if a == b or a not in position or b not in position:
            continue
        ax.annotate(
            "",
            xy=position[b],
            xytext=position[a],
            zorder=2,
            arrowprops={
                "arrowstyle": "-|>",
                "linewidth": 0.4 + 4.0 * p,
                "color": "#444444",
                "alpha": 0.75,
                "connectionstyle": "arc3,rad=0.12",
                "patchA": boxes[a].get_bbox_patch(),
                "patchB": boxes[b].get_bbox_patch(),
            },
        )
    ax.set_xlim(-0.6, len(layers) - 0.4)
    tallest = max(len(column) for column in layers)
    ax.set_ylim(-tallest / 2 - 0.1, tallest / 2 + 0.1)
    ax.set_axis_off()
    shown = sum(1 for node in position if node in states and node not in (bos, eos))
    ax.set_title(f"Fig. 9 — learnt BHMM: {shown} of {len(states)} states reached from BOS", pad=24)
    ax.legend(
        handles=[
            Patch(facecolor=c, edgecolor="#555555", label=k) for k, c in CONCEPT_COLOURS.items()
        ]
        + [Patch(facecolor=UNLINKED_COLOUR, edgecolor="#555555", label="not linked")],
        loc="lower center",
        bbox_to_anchor=(0.5, 1.0),
        fontsize="small",
        ncols=4,
        frameon=False,
    )


def _draw_word_bars(ax: Axes, state: dict[str, Any]) -> None:
    """Fig. 9's bar graph: output probabilities of a concept-linked state's top words."""
    words = state.get("top_words", [])[:BAR_WORDS]
    labels = [str(w) for w, _ in words][::-1]
    ax.barh(labels, [float(p) for _, p in words][::-1], color=CONCEPT_COLOURS[state["concept"]])
    ax.set_title(f"s{state['id']} ({state['concept']})", fontsize="small")
    ax.tick_params(labelsize=7)
    ax.set_xlabel("P(word | state)", fontsize=7)


def plot_bhmm_graph(results: Results, path: Path, *, threshold: float = 0.1) -> Path:
    """Fig. 9: the learnt BHMM — states (POS) with their top words, transitions, concept links.

    Nodes are laid out left to right by their distance from BOS; concept-linked nodes are red
    (object), green (motion) and blue (reward) as in the paper. Below the graph, a bar chart per
    concept-linked state shows the output probabilities of its top words.
    """
    graph = results["bhmm_graph"]
    linked = sorted(
        (s for s in graph["states"] if s.get("concept") in CONCEPTS and s.get("top_words")),
        key=lambda s: (CONCEPTS.index(s["concept"]), s["id"]),
    )[:MAX_BAR_PANELS]
    columns = max(1, len(linked))
    edges, layers = _graph_layout(graph, threshold)
    graph_height = max(4.0, NODE_HEIGHT * max(len(column) for column in layers))
    bars_height = 2.5 if linked else 0.0
    width = max(9.0, 2.2 * columns, 1.3 * len(layers))
    figure = _new_figure(width, graph_height + bars_height)
    ratios = [graph_height, bars_height] if linked else [1.0]
    grid = figure.add_gridspec(len(ratios), columns, height_ratios=ratios)
    _draw_graph(figure.add_subplot(grid[0, :]), graph, edges, layers, threshold)
    for column, state in enumerate(linked):
        _draw_word_bars(figure.add_subplot(grid[1, column]), state)
    return _save(figure, path)


# --- Fig. 10 ------------------------------------------------------------------------------------


def plot_generation(results: Results, path: Path) -> Path:
    """Fig. 10B: judgements of the generated sentences — correct / wrong / missing per concept.

    The grammar bar splits the sentences into grammatical (drawn as correct) and not. Dashed
    lines mark the paper's correct counts (object 25 / 50, motion 43 / 50).
    """
    generation = results["generation"]
    n = generation["n"]
    bars = [c for c in CONCEPTS if c in generation]
    counts = {c: generation[c] for c in bars}
    counts["grammar"] = {
        "correct": generation["grammatical"],
        "wrong": n - generation["grammatical"],
    }
    figure = _new_figure(6.0, 4.0)
    ax = figure.add_subplot()
    labels = list(counts)
    bottom = np.zeros(len(labels))
    for judgement, colour in JUDGEMENT_COLOURS.items():
        heights = np.array([counts[k].get(judgement, 0) for k in labels], dtype=float)
        bar = ax.bar(labels, heights, bottom=bottom, color=colour, label=judgement, width=0.6)
        ax.bar_label(bar, labels=[f"{h:g}" if h else "" for h in heights], label_type="center")
        bottom += heights
    for i, concept in enumerate(labels):
        if concept in FIG10B:
            paper = FIG10B[concept]["correct"].value
            ax.hlines(paper, i - 0.4, i + 0.4, colors="black", linestyles="dashed")
    ax.plot([], [], "k--", label="paper: correct")
    ax.set_ylim(0, n * 1.05)
    ax.set_ylabel(f"sentences (of {n})")
    ax.set_title("Fig. 10B — judgements of the generated sentences")
    ax.legend(loc="upper left", bbox_to_anchor=(1.0, 1.0), fontsize="small")
    return _save(figure, path)


# --- Fig. 11 ------------------------------------------------------------------------------------


def plot_log_likelihood(results: Results, path: Path) -> Path:
    """Fig. 11: log-likelihood of each module per Gibbs sweep, model 1 vs model 2."""
    log_likelihood = results["log_likelihood"]
    models = _models(log_likelihood)
    modules = [m for m in LL_MODULES if any(m in log_likelihood[k] for k in models)]
    columns = min(3, max(1, len(modules)))
    rows = max(1, math.ceil(len(modules) / columns))
    figure = _new_figure(4.0 * columns, 3.0 * rows)
    for index, module in enumerate(modules):
        ax = figure.add_subplot(rows, columns, index + 1)
        for model in models:
            values = log_likelihood[model].get(module)
            if values:
                sweeps = np.arange(1, len(values) + 1)
                ax.plot(sweeps, values, color=MODEL_COLOURS[model], label=MODEL_LABELS[model])
        ax.set_title(module if module in ("top", "bhmm") else f"{module} (lower MLDA)")
        ax.set_xlabel("Gibbs sweep")
        ax.set_ylabel("log-likelihood")
        ax.grid(alpha=0.3)
        ax.legend(fontsize="x-small")
    figure.suptitle("Fig. 11 — log-likelihood of each module during learning")
    return _save(figure, path)


# --- Fig. 12 ------------------------------------------------------------------------------------


def plot_understanding(results: Results, path: Path) -> Path:
    """Fig. 12: accuracy of predicting object, motion and reward from the 24 Table 2 sentences."""
    understanding = results["understanding"]
    models = _models(understanding)
    figure = _new_figure(6.0, 3.8)
    ax = figure.add_subplot()
    x = np.arange(len(CONCEPTS))
    width = 0.8 / max(1, len(models))
    for i, model in enumerate(models):
        accuracy = [float(understanding[model].get(c, 0.0)) for c in CONCEPTS]
        offset = (i - (len(models) - 1) / 2) * width
        bar = ax.bar(
            x + offset, accuracy, width, color=MODEL_COLOURS[model], label=MODEL_LABELS[model]
        )
        ax.bar_label(bar, fmt="%.2f", fontsize="small")
    ax.axhline(1.0, color="grey", linestyle="dashed", linewidth=1, zorder=0, label="paper: model 1")
    ax.set_xticks(x, CONCEPTS)
    ax.set_ylim(0, 1.12)
    ax.set_ylabel("accuracy")
    ax.set_title("Fig. 12 — understanding of the Table 2 sentences")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.08), ncols=3, fontsize="small")
    return _save(figure, path)


# --- Fig. 13 ------------------------------------------------------------------------------------


def _ordered_values(concept: str, values: Sequence[str]) -> list[str]:
    """The names occurring in ``values``, in canonical order (unknown names after, sorted)."""
    canonical = [v for v in CONCEPT_VALUES[concept] if v in values]
    return canonical + sorted(set(values) - set(canonical))


def _scatter_3d(ax: Axes, space: dict[str, Any], concept: str) -> None:
    """One Fig. 13 panel: a model's PCA points coloured by the ``concept`` each sentence names.

    The points are the projection of that concept's own posterior when the results have it
    (``by_concept``), else of ``z*``. Sentences with the same posterior coincide.
    """
    own = space.get("by_concept", {}).get(concept)
    points = np.asarray(space["points"] if own is None else own, dtype=float).reshape(-1, 3)
    names = [str(v) for v in space[concept]]
    for k, value in enumerate(_ordered_values(concept, names)):
        mask = np.array([n == value for n in names])
        ax.scatter(*points[mask].T, color=f"C{k}", label=value, s=28, depthshade=False)
    ax.set_xlabel("PC1", fontsize=7)
    ax.set_ylabel("PC2", fontsize=7)
    ax.set_zlabel("PC3", fontsize=7)
    ax.tick_params(labelsize=6)
    ax.set_box_aspect(None, zoom=0.85)
    ax.legend(fontsize=6, loc="upper left")


def plot_concept_space(results: Results, path: Path) -> Path:
    """Fig. 13: 3-D PCA of the concept posteriors z* of the 24 Table 2 sentences.

    One row per model (model 1 above model 2); the three columns colour the sentences by the
    object, the motion and the reward they name (each column projecting that concept's
    posterior when the results hold it).
    """
    space = results["concept_space"]
    models = _models(space)
    # A fixed grid instead of the constrained layout, which measures every 3-D axes' ticks
    # and labels in a drawing pass of its own (a third of the report's drawing time).
    figure = _new_figure(12.0, 4.0 * max(1, len(models)), layout=None)
    figure.subplots_adjust(left=0.0, right=0.97, bottom=0.02, top=0.9, wspace=0.05, hspace=0.12)
    for row, model in enumerate(models):
        for column, concept in enumerate(CONCEPTS):
            ax = figure.add_subplot(
                len(models), len(CONCEPTS), row * len(CONCEPTS) + column + 1, projection="3d"
            )
            _scatter_3d(ax, space[model], concept)
            ax.set_title(f"{MODEL_LABELS[model]} — by {concept}", fontsize="small")
    figure.suptitle("Fig. 13 — concept space of the Table 2 sentences (PCA, 3-D)")
    return _save(figure, path)


# --- all ----------------------------------------------------------------------------------------

FIGURES: Final[dict[str, tuple[str, str, Callable[[Results, Path], Path]]]] = {
    "fig8": ("episode_rewards", "fig08_rewards.png", plot_rewards),
    "fig9": ("bhmm_graph", "fig09_bhmm_graph.png", plot_bhmm_graph),
    "fig10": ("generation", "fig10_generation.png", plot_generation),
    "fig11": ("log_likelihood", "fig11_log_likelihood.png", plot_log_likelihood),
    "fig12": ("understanding", "fig12_understanding.png", plot_understanding),
    "fig13": ("concept_space", "fig13_concept_space.png", plot_concept_space),
}
"""Figure key → (results key it needs, file name, drawing function)."""


def draw_all(results: Results, directory: Path) -> dict[str, Path]:
    """Draw every figure whose data is in ``results`` into ``directory``; key → PNG path."""
    directory = Path(directory)
    return {
        key: draw(results, directory / filename)
        for key, (needed, filename, draw) in FIGURES.items()
        if needed in results
    }

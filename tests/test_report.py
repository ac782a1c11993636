"""The experiment's figures and report (paper Table 1, Table 2, Figs. 8–13) from a results dict.

The results are synthetic — drawn from a small seeded generator in the schema of
docs/results.md — because these tests check the renderer, not the model.
"""

from __future__ import annotations

import base64
import copy
import io
import os
import re
from html.parser import HTMLParser
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from matplotlib.image import imread

from cogarch import persistence
from cogarch.tabletop.experiment import figures, report
from cogarch.tabletop.experiment.figures import FIGURES, draw_all
from cogarch.tabletop.experiment.report import FIGURES_DIR, render_html, write_report
from cogarch.tabletop.names import CATEGORIES, CONCEPTS, MOTIONS, REWARD_SIGNS
from cogarch.tabletop.world.lexicon import table2_sentences

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
EVIL = "<script>alert('x')</script> wo tsukame"
VOID = {"meta", "img", "br", "hr", "link", "input"}
VALUES = {"object": CATEGORIES, "motion": MOTIONS, "reward": REWARD_SIGNS}
VOCABULARY = ("nuigurumi", "boru", "wo", "tsukame", "huru", "no", "ha", "ii", "ne", "dame", "sore")


def _probabilities(rng: np.random.Generator, concept: str, peak: str) -> dict[str, float]:
    weights = rng.dirichlet(np.ones(len(VALUES[concept])))
    weights[VALUES[concept].index(peak)] += 2.0
    return {v: float(w) for v, w in zip(VALUES[concept], weights / weights.sum(), strict=True)}


def _understanding(rng: np.random.Generator, error: float) -> dict[str, Any]:
    sentences = []
    for index, (sentence, category, motion, sign) in enumerate(table2_sentences()):
        truth = {"object": category, "motion": motion, "reward": sign}
        predicted = {
            c: str(rng.choice(VALUES[c])) if rng.random() < error else truth[c] for c in CONCEPTS
        }
        sentences.append(
            {
                "sentence": sentence,
                "heard": index % 3 == 0,
                "truth": truth,
                "predicted": predicted,
                "probabilities": {c: _probabilities(rng, c, predicted[c]) for c in CONCEPTS},
            }
        )
    sentences[0]["sentence"] = EVIL
    accuracy = {
        c: sum(s["predicted"][c] == s["truth"][c] for s in sentences) / len(sentences)
        for c in CONCEPTS
    }
    splits = {
        key: {"n": len(rows)}
        | {c: sum(s["predicted"][c] == s["truth"][c] for s in rows) for c in CONCEPTS}
        for key, rows in (
            ("heard", [s for s in sentences if s["heard"]]),
            ("unheard", [s for s in sentences if not s["heard"]]),
        )
    }
    return {**accuracy, "n": len(sentences), **splits, "sentences": sentences}


def _generation(rng: np.random.Generator) -> dict[str, Any]:
    examples = []
    for step in range(50):
        observation = {c: str(rng.choice(VALUES[c])) for c in CONCEPTS}
        judged = {c: str(rng.choice(["correct", "correct", "wrong", "missing"])) for c in CONCEPTS}
        sentence = " ".join(rng.choice(VOCABULARY, size=4))
        examples.append(
            {
                "observation": observation,
                "sentence": EVIL if step == 3 else sentence,
                "grammatical": bool(rng.random() < 0.9),
                **judged,
            }
        )
    counts = {
        c: {j: sum(e[c] == j for e in examples) for j in ("correct", "wrong", "missing")}
        for c in CONCEPTS
    }
    grammatical = sum(e["grammatical"] for e in examples)
    return {"n": 50, "grammatical": grammatical, **counts, "examples": examples}


def _curve(rng: np.random.Generator, length: int = 200) -> list[float]:
    return list(-5000.0 + np.cumsum(rng.exponential(5.0, length)) + rng.normal(0, 3, length))


def _concept_space(rng: np.random.Generator, sentences: list[dict[str, Any]]) -> dict[str, Any]:
    return {
        "points": rng.normal(size=(24, 3)).tolist(),
        "sentences": [s["sentence"] for s in sentences],
        **{c: [s["truth"][c] for s in sentences] for c in CONCEPTS},
    }


def _bhmm_graph(rng: np.random.Generator, states: int = 24) -> dict[str, Any]:
    linked = {3: "object", 5: "motion", 9: "reward", 10: "reward"}
    nodes = []
    for s in range(1, states + 1):
        probabilities = np.sort(rng.dirichlet(np.ones(len(VOCABULARY)) * 0.3))[::-1][:5]
        words = rng.permutation(VOCABULARY)[:5]
        nodes.append(
            {
                "id": s,
                "concept": linked.get(s),
                "top_words": [
                    [str(w), float(p)] for w, p in zip(words, probabilities, strict=True)
                ],
            }
        )
    transitions = rng.dirichlet(np.ones(states + 1) * 0.2, size=states + 1)
    triples = [
        [a, b + 1, float(transitions[a, b])]
        for a in range(states + 1)
        for b in range(states + 1)
        if transitions[a, b] > 1e-3
    ]
    return {"states": nodes, "transitions": triples, "bos": 0, "eos": states + 1}


def _following(rng: np.random.Generator) -> dict[str, Any]:
    def method() -> dict[str, Any]:
        by_start = {s: float(rng.uniform(0.3, 1.0)) for s in ("empty", "holding")}
        success = sum(by_start.values()) / 2
        return {"success": success, "by_start": by_start, "mean_steps": 2.5, "n": 96}

    sentences = [
        {
            "sentence": f"{c} wo {m}",
            "object": c,
            "motion": m,
            "understood": {"object": c, "motion": m},
            "planner": float(rng.uniform()),
            "baseline": float(rng.uniform()),
        }
        for c in CATEGORIES
        for m in MOTIONS
    ]
    return {
        "layouts": [0, 1, 2],
        "max_steps": 6,
        "understood": 0.9375,
        "planner": method(),
        "baseline": method(),
        "sentences": sentences,
    }


def make_results(seed: int = 3) -> dict[str, Any]:
    """A plausible results dictionary in the schema of docs/results.md."""
    rng = np.random.default_rng(seed)
    model1, model2 = _understanding(rng, 0.05), _understanding(rng, 0.4)
    return {
        "seed": seed,
        "config": {"episodes": 10, "steps": 50, "mlda": {"sweeps": 100, "categories": [4, 4, 3]}},
        "concept_accuracy": {
            split: {c: float(rng.uniform(0.6, 1.0)) for c in CONCEPTS}
            for split in ("train", "test")
        },
        "episode_rewards": list(np.linspace(5, 40, 10) + rng.normal(0, 3, 10)),
        "test_episode_reward": 37.5,
        "understanding": {"model1": model1, "model2": model2},
        "generation": _generation(rng),
        "log_likelihood": {
            "model1": {m: _curve(rng) for m in ("object", "motion", "reward", "top", "bhmm")},
            "model2": {m: _curve(rng) for m in ("object", "motion", "reward", "top")},
        },
        "concept_space": {
            "model1": _concept_space(rng, model1["sentences"]),
            "model2": _concept_space(rng, model2["sentences"]),
        },
        "bhmm_graph": _bhmm_graph(rng),
        "instructions": _following(rng),
        "timing": {"total_s": 95.2, "learn_s_per_episode": [6.1] * 10, "decision_ms_median": 2.3},
    }


class _TagChecker(HTMLParser):
    """Records unbalanced tags and every src / href attribute value."""

    def __init__(self) -> None:
        super().__init__()
        self.stack: list[str] = []
        self.errors: list[str] = []
        self.links: list[str] = []
        self.tags: list[str] = []

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        self.tags.append(tag)
        self.links += [v or "" for k, v in attrs if k in ("src", "href")]
        if tag not in VOID:
            self.stack.append(tag)

    def handle_endtag(self, tag: str) -> None:
        if not self.stack or self.stack.pop() != tag:
            self.errors.append(tag)


def _check_png(data: bytes) -> None:
    assert data.startswith(PNG_SIGNATURE)
    image = imread(io.BytesIO(data), format="png")
    assert image.shape[0] > 200 and image.shape[1] > 200
    assert float(np.ptp(image)) > 0  # not a blank canvas


@pytest.fixture(scope="module")
def results() -> dict[str, Any]:
    return make_results()


@pytest.fixture(scope="module")
def rendered(results: dict[str, Any], tmp_path_factory: pytest.TempPathFactory) -> Path:
    return write_report(results, tmp_path_factory.mktemp("run"))


def drawn(rendered: Path) -> dict[str, Path]:
    """The figures :func:`rendered` drew (key → PNG), for pages of changed results whose
    figures are not what a test looks at (the page embeds them all the same)."""
    return {key: rendered.parent / FIGURES_DIR / name for key, (_, name, _) in FIGURES.items()}


def test_every_figure_is_a_valid_png(rendered: Path) -> None:
    pngs = sorted((rendered.parent / "figures").glob("*.png"))
    assert [p.name for p in pngs] == sorted(f for _, f, _ in FIGURES.values())
    for png in pngs:
        _check_png(png.read_bytes())


def test_report_is_balanced_html_with_no_external_resources(rendered: Path) -> None:
    page = rendered.read_text(encoding="utf-8")
    checker = _TagChecker()
    checker.feed(page)
    checker.close()
    assert checker.errors == [] and checker.stack == []
    assert {"html", "head", "body", "main", "table", "style"} <= set(checker.tags)
    images = [link for link in checker.links if not link.startswith("#")]
    assert all(link.startswith("data:image/png;base64,") for link in images)
    assert len(images) == len(FIGURES)
    anchors = set(re.findall(r'<section id="([^"]+)">', page))
    assert {link[1:] for link in checker.links if link.startswith("#")} <= anchors
    assert not re.search(r"(https?:)?//[\w.-]+\.\w+/|@import|url\(", page)


def test_report_embeds_every_figure(rendered: Path) -> None:
    page = rendered.read_text(encoding="utf-8")
    for png in (rendered.parent / "figures").glob("*.png"):
        assert base64.b64encode(png.read_bytes()).decode("ascii") in page
    for uri in re.findall(r'src="data:image/png;base64,([^"]+)"', page):
        _check_png(base64.b64decode(uri))


def test_report_has_every_table_with_the_papers_numbers(
    rendered: Path, results: dict[str, Any]
) -> None:
    page = rendered.read_text(encoding="utf-8")
    for split in ("train", "test"):
        for concept in CONCEPTS:
            assert f"{results['concept_accuracy'][split][concept]:.3f}" in page
    assert "0.818" in page and "0.700" in page and "24/24" in page
    for anchor in ("table1", "fig8", "fig9", "table2", "fig10", "fig11", "fig12", "fig13"):
        assert f'<section id="{anchor}">' in page
    model1 = results["understanding"]["model1"]
    assert f"{model1['object']:.3f} ({round(model1['object'] * 24)}/24)" in page
    assert "nuigurumi wo huru no ha dame desu" in page  # a Table 2 row
    assert page.count(" ✓</td>") + page.count(" ✗</td>") == 24 * 6
    example = results["generation"]["examples"][1]
    assert example["sentence"] in page
    assert "cogarch experiment --out DIR --seed 3" in page


def test_report_opens_with_the_results_against_the_papers(
    rendered: Path, results: dict[str, Any]
) -> None:
    page = rendered.read_text(encoding="utf-8")
    first = page.index('<section id="results">')
    assert first < page.index('<section id="table1">')
    glance = page[first : page.index("</section>", first)]
    accuracy = results["concept_accuracy"]
    train, test = accuracy["train"]["object"], accuracy["test"]["object"]
    assert f"{train:.3f} / {test:.3f}" in glance and "0.818 / 0.700" in glance
    generation = results["generation"]
    assert f"{generation['motion']['correct']}/{generation['n']}" in glance and "43/50" in glance
    assert f"{results['instructions']['planner']['success']:.3f}" in glance
    for anchor in ("table1", "fig8", "table2", "fig10", "instructions"):
        assert f'href="#{anchor}"' in glance
    # the settings come last, folded away
    assert page.index("<details><summary>Configuration") > page.index('<section id="fig13">')


def test_table2_marks_the_sentences_heard_in_training(
    rendered: Path, results: dict[str, Any]
) -> None:
    page = rendered.read_text(encoding="utf-8")
    table2 = page.split('<section id="table2">')[1].split("</section>")[0]
    assert "<th>heard in training</th>" in table2
    assert table2.count("<td>yes</td>") == 8 and table2.count("<td>never</td>") == 16
    for key, label in (("heard", "heard verbatim"), ("unheard", "never heard")):
        row = table2.split(f"{label} in training ({results['understanding']['model1'][key]['n']})")
        assert len(row) == 2, key
        cells = re.findall(r">(\d+/\d+)<", row[1].split("</tr>")[0])
        expected = [
            f"{results['understanding'][m][key][c]}/{results['understanding'][m][key]['n']}"
            for m in ("model1", "model2")
            for c in CONCEPTS
        ]
        assert cells == expected, key


def test_results_without_the_heard_marks_still_render(
    results: dict[str, Any], rendered: Path
) -> None:
    older = copy.deepcopy(results)
    for model in older["understanding"].values():
        del model["heard"], model["unheard"]
        for sentence in model["sentences"]:
            del sentence["heard"]
    page = render_html(older, drawn(rendered))
    table2 = page.split('<section id="table2">')[1].split("</section>")[0]
    assert "never heard in training (" not in table2 and "<td>never</td>" not in table2


ESCAPED_EVIL = "&lt;script&gt;alert(&#39;x&#39;)&lt;/script&gt; wo tsukame"


def test_sentences_from_the_data_are_escaped(rendered: Path) -> None:
    page = rendered.read_text(encoding="utf-8")
    assert "<script" not in page
    assert page.count(ESCAPED_EVIL) == 2  # the Table 2 row and the Fig. 10A example


def test_every_text_from_the_results_is_escaped(results: dict[str, Any], rendered: Path) -> None:
    hostile = copy.deepcopy(results)
    hostile["seed"] = EVIL
    hostile["config"] = {EVIL: EVIL}
    hostile["generation"]["examples"][0]["observation"]["object"] = EVIL
    hostile["log_likelihood"]["model1"][EVIL] = [-3.0, -2.0]
    page = render_html(hostile, drawn(rendered))
    checker = _TagChecker()
    checker.feed(page)
    checker.close()
    assert "script" not in checker.tags and checker.errors == [] and checker.stack == []
    # title, heading, reproduce line, config key and value, Table 2, Fig. 10A (twice), Fig. 11
    assert page.count(ESCAPED_EVIL) == 9


def test_partial_results_still_render(results: dict[str, Any], tmp_path: Path) -> None:
    partial = copy.deepcopy(results)
    del partial["bhmm_graph"], partial["test_episode_reward"], partial["generation"]
    for section in ("understanding", "log_likelihood", "concept_space"):
        del partial[section]["model2"]
    del partial["log_likelihood"]["model1"]["bhmm"]
    path = write_report(partial, tmp_path)
    page = path.read_text(encoding="utf-8")
    table2 = page.split('<section id="table2">')[1].split("</section>")[0]
    assert "Not in this run" in page and "model 1" in table2 and "model 2" not in table2
    drawn = {p.name for p in (tmp_path / "figures").glob("*.png")}
    assert "fig09_bhmm_graph.png" not in drawn and "fig10_generation.png" not in drawn
    for png in (tmp_path / "figures").glob("*.png"):
        _check_png(png.read_bytes())


def test_draw_all_skips_absent_figures(tmp_path: Path) -> None:
    drawn = draw_all({"episode_rewards": [1.0, 2.0, 4.0]}, tmp_path)
    assert list(drawn) == ["fig8"]
    _check_png(drawn["fig8"].read_bytes())


def test_writing_twice_replaces_the_report_atomically(
    results: dict[str, Any], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    small = {key: results[key] for key in ("seed", "config", "concept_accuracy", "timing")}
    first = write_report(small, tmp_path)
    inode = first.stat().st_ino
    second = write_report({**small, "seed": 11}, tmp_path)
    assert second == first and second.stat().st_ino != inode
    assert "seed 11" in second.read_text(encoding="utf-8")

    def failing_replace(source: str, target: os.PathLike[str]) -> None:
        raise OSError("disk full")

    monkeypatch.setattr(persistence.os, "replace", failing_replace)
    with pytest.raises(OSError, match="disk full"):
        report.write_report({**small, "seed": 12}, tmp_path)
    assert "seed 11" in first.read_text(encoding="utf-8")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["figures", "report.html"]
    assert list((tmp_path / "figures").iterdir()) == []


def test_bhmm_layout_follows_the_most_probable_path_from_bos() -> None:
    graph = {
        "states": [{"id": s, "concept": None, "top_words": []} for s in (1, 2, 3)],
        "transitions": [[0, 1, 0.9], [0, 3, 0.1], [1, 2, 0.95], [1, 3, 0.05], [2, 4, 1.0]],
        "bos": 0,
        "eos": 4,
    }
    edges, layers = figures._graph_layout(graph, threshold=0.2)
    assert layers == [[0], [1], [2], [4]]
    assert (1, 3) not in edges and edges[(2, 4)] == 1.0


def test_the_first_screen_of_the_page_holds_the_results(rendered: Path, tmp_path: Path) -> None:
    """In a real browser at a laptop's window size, the whole results table is on screen."""
    from browser import chromium_page

    with chromium_page(tmp_path / "profile", width=1280, height=800) as page:
        page.goto(rendered.as_uri())
        box = page.locator("#results table").bounding_box()
        rows = page.locator("#results table tbody tr").count()
    assert box is not None and rows >= 10
    assert box["y"] >= 0 and box["y"] + box["height"] <= 800

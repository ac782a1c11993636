"""docs/grammar.md: every sentence it says the judge accepts is grammatical, every one it says
the judge rejects is not, and its rules are the lexicon files' templates and patterns."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from cogarch.tabletop.world.lexicon import LANGUAGES, lexicon, parse

DOC = Path(__file__).resolve().parents[1] / "docs" / "grammar.md"
_SECTION = re.compile(r"^## .*\(`(\w+)\.toml`\)$", re.MULTILINE)
_EXAMPLE = re.compile(r"`([^`]+)`")


def documented() -> dict[str, list[tuple[str, str, list[str], list[str]]]]:
    """Language → rows (rule, pattern, accepted sentences, rejected sentences)."""
    text = DOC.read_text(encoding="utf-8")
    marks = list(_SECTION.finditer(text))
    out: dict[str, list[tuple[str, str, list[str], list[str]]]] = {}
    for mark, following in zip(marks, [*marks[1:], None], strict=True):
        end = following.start() if following else len(text)
        body = text[mark.end() : end].split("\n## ")[0]
        rows = []
        for line in body.splitlines():
            cells = [c.strip() for c in line.strip().strip("|").split("|")]
            if len(cells) == 4 and cells[0] not in ("rule", "---"):
                rule, pattern, accepts, rejects = cells
                rows.append(
                    (
                        rule,
                        pattern.strip("`"),
                        _EXAMPLE.findall(accepts),
                        _EXAMPLE.findall(rejects),
                    )
                )
        out[mark.group(1)] = rows
    return out


def test_the_doc_covers_every_language_and_rule() -> None:
    rows = documented()
    assert set(rows) == set(LANGUAGES)
    for language, table in rows.items():
        words = lexicon(language)
        assert {r: p for r, p, *_ in table} == {**words.templates, **words.patterns}


@pytest.mark.parametrize("language", LANGUAGES)
def test_the_doc_examples_are_judged_as_it_says(language: str) -> None:
    words = lexicon(language)
    for rule, _, accepts, rejects in documented()[language]:
        assert accepts and rejects, rule
        for sentence in accepts:
            assert parse(sentence, words).rule == rule, sentence
        for sentence in rejects:
            assert not parse(sentence, words).grammatical, sentence

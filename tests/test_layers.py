"""The two layers (docs/architecture.md, "Two layers"): the platform knows nothing of the task.

Every module of ``cogarch`` outside ``cogarch.tabletop`` and ``cogarch.cli`` is read as source:
it may not import the task package (nor the command line above both), and no string in its code
(docstrings and comments aside) may be a name of the tabletop task: a motion, an object
category, a reward sign, a concept of the paper, a sensor of the simulated robot, or the
Japanese tokenizer.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

import cogarch
from cogarch.tabletop import names as task_names
from cogarch.tabletop.agent import AGENT

PACKAGE = Path(cogarch.__file__).parent
ABOVE = ("tabletop", "cli")

TASK_STRINGS = frozenset(
    {
        *task_names.MOTIONS,
        *task_names.CATEGORIES,
        *task_names.REWARD_SIGNS,
        *task_names.CONCEPTS,
        *AGENT.sensor_modalities(),
        AGENT.language.tokenizer,
    }
)


#: Strings the platform uses in a meaning of its own, by module: the scalar reward R_t of Eq. 6
#: (REINFORCE's signal, an array of a checkpoint), and JSON Schema's type "object".
OWN_MEANING = {"experience.py": {"reward"}, "schema": {"object"}}


def platform_modules() -> list[Path]:
    return sorted(
        p
        for p in PACKAGE.rglob("*.py")
        if p.relative_to(PACKAGE).parts[0] not in ABOVE and p.stem not in ("cli", "__main__")
    )


def _imports(tree: ast.AST) -> list[str]:
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out.extend(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module:
            out.append(node.module)
    return out


def _docstrings(tree: ast.AST) -> set[int]:
    """ids of the constant nodes that are docstrings or bare string statements."""
    return {
        id(node.value)
        for node in ast.walk(tree)
        if isinstance(node, ast.Expr) and isinstance(node.value, ast.Constant)
    }


def _json_schema_types(tree: ast.AST) -> set[int]:
    """ids of the values of ``"type"`` keys in dict literals (JSON Schema's ``"object"``)."""
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Dict):
            for key, value in zip(node.keys, node.values, strict=True):
                if isinstance(key, ast.Constant) and key.value == "type":
                    out.add(id(value))
    return out


def task_strings_in(source: str, own: frozenset[str] = frozenset()) -> list[str]:
    tree = ast.parse(source)
    skipped = _docstrings(tree) | _json_schema_types(tree)
    return sorted(
        {
            node.value
            for node in ast.walk(tree)
            if isinstance(node, ast.Constant)
            and isinstance(node.value, str)
            and id(node) not in skipped
            and node.value in TASK_STRINGS - own
        }
    )


def test_the_platform_has_modules_and_the_task_is_above_it() -> None:
    modules = {p.relative_to(PACKAGE).parts[0] for p in platform_modules()}
    assert {"agent.py", "concepts", "language", "data", "sweep"} <= modules
    assert not modules & set(ABOVE)


@pytest.mark.parametrize("path", platform_modules(), ids=lambda p: str(p.relative_to(PACKAGE)))
def test_a_platform_module_imports_neither_the_task_nor_the_cli(path: Path) -> None:
    imported = _imports(ast.parse(path.read_text(encoding="utf-8")))
    above = [
        m for m in imported if m.split(".")[:2] in (["cogarch", "tabletop"], ["cogarch", "cli"])
    ]
    assert above == [], f"{path.name} imports {above}"


@pytest.mark.parametrize("path", platform_modules(), ids=lambda p: str(p.relative_to(PACKAGE)))
def test_a_platform_module_names_no_constant_of_the_task(path: Path) -> None:
    relative = path.relative_to(PACKAGE).parts
    own = frozenset(OWN_MEANING.get(relative[0], set()))
    assert task_strings_in(path.read_text(encoding="utf-8"), own) == []


def test_the_check_finds_a_task_import_and_a_task_name() -> None:
    """The two checks above can fail: a module written as the task would write it fails both."""
    source = 'from cogarch.tabletop.names import MOTIONS\nTAKE = "pick_up"\n'
    assert _imports(ast.parse(source)) == ["cogarch.tabletop.names"]
    assert task_strings_in(source) == ["pick_up"]
    assert task_strings_in('"""The pick_up motion."""\nSCHEMA = {"type": "object"}\n') == []

"""Errors and warnings as a user of the command line and of the library meets them.

The command's entry point (:func:`cogarch.cli.main`) turns exactly the
:class:`~cogarch.errors.CogarchError` family into one ``error: ...`` line with status 2; any
other exception is a bug and keeps its traceback (status 1). These are tested by replacing a
command's internals (the toy lookup of ``describe``) in a fresh interpreter, so the exit status
and the stderr seen are the real ones. The raise sites a user can reach (model directories,
vocabularies, the tokenizer, the world) are checked to raise the right class; a broken invariant
(a NaN message inside the graph, a policy state the code cannot reach) is an
:class:`~cogarch.errors.InternalError`, which is no CogarchError: a bug, with its traceback.
"""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap
import warnings
from pathlib import Path

import numpy as np
import pytest

from cogarch.agent import IntegratedModel
from cogarch.agent_config import AgentConfig
from cogarch.data import Dataset, write_dataset
from cogarch.errors import (
    CogarchError,
    CogarchWarning,
    ConfigError,
    InputError,
    InternalError,
    ModelFileError,
)
from cogarch.experience import Episode
from cogarch.language import UnknownWordsWarning, Vocabulary
from cogarch.persistence import FORMAT_VERSION, as_generator, load_directory, save_directory
from cogarch.tabletop.language.japanese import MissingExtraError
from cogarch.tabletop.world.objects import toy
from cogarch.tabletop.world.partner import reward_for

pytest_plugins = ["experiment_fixtures"]  # the shared small run (fixture small_run)

DESCRIBE = ["describe", "no_run", "--object", "ball_1", "--motion", "grasp"]


def run_main(patch: str, argv: list[str]) -> subprocess.CompletedProcess[str]:
    """``cogarch *argv`` in a fresh interpreter after running ``patch`` (Python code)."""
    script = "\n".join(
        [
            "import sys, warnings",
            "import cogarch.tabletop.world.objects as objects",
            "from cogarch.errors import CogarchWarning, InputError, InternalError",
            textwrap.dedent(patch),
            f"sys.argv = ['cogarch', *{argv!r}]",
            "from cogarch.cli import main",
            "main()",
        ]
    )
    return subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, timeout=120
    )


# ---------------------------------------------------------------------------- the CLI's one path


def test_a_cogarch_error_is_one_line_with_status_2():
    result = run_main(
        """
        def toy(object_id):
            raise InputError("first line\\n   second   line")
        objects.toy = toy
        """,
        DESCRIBE,
    )
    assert result.returncode == 2, result.stderr
    assert result.stderr == "error: first line second line\n"
    assert result.stdout == ""


@pytest.mark.parametrize(
    ("bug", "last_line"),
    [
        ("RuntimeError", "RuntimeError: boom"),
        ("InternalError", "cogarch.errors.InternalError: boom"),  # a broken invariant
        ("ValueError", "ValueError: boom"),  # not a CogarchError: a bug, whatever its type
        ("KeyError", "KeyError: 'boom'"),
        ("OSError", "OSError: boom"),
    ],
)
def test_any_other_exception_is_a_bug_with_its_traceback(bug, last_line):
    result = run_main(
        f"""
        def toy(object_id):
            raise {bug}("boom")
        objects.toy = toy
        """,
        DESCRIBE,
    )
    assert result.returncode == 1, result.stderr
    assert result.stderr.startswith("Traceback (most recent call last):")
    assert result.stderr.splitlines()[-1] == last_line
    assert "error: " not in result.stderr


def test_cogarch_warnings_are_one_plain_line_others_keep_their_format():
    result = run_main(
        """
        def toy(object_id):
            warnings.warn("left out:\\n  two words", CogarchWarning)
            warnings.warn("a library's warning", UserWarning)
            raise InputError("stop here")
        objects.toy = toy
        """,
        DESCRIBE,
    )
    lines = result.stderr.splitlines()
    assert result.returncode == 2, result.stderr
    assert lines[0] == "warning: left out: two words"
    assert any("UserWarning: a library's warning" in line for line in lines[1:-1])
    assert lines[-1] == "error: stop here"


def test_a_broken_invariant_deep_in_learning_exits_1_with_its_traceback(tmp_path):
    """``cogarch learn`` with a concept model that sends NaN posteriors (a bug planted in the
    MLDA): the graph's check of the message raises an InternalError, not a one-line error."""
    rng = np.random.default_rng(0)
    write_dataset(Dataset({"colour": rng.integers(0, 5, size=(12, 6))}), tmp_path / "data")
    config = tmp_path / "agent.toml"
    config.write_text(
        "[concepts.hue]\nn_categories = 2\nmodalities = { colour = 10.0 }\n\n"
        "[top]\nn_categories = 2\n\n[sampler]\nn_iter = 2\nn_rounds = 1\nn_init = 1\n",
        encoding="utf-8",
    )
    result = run_main(
        """
        import numpy as np
        from cogarch.concepts import MLDA
        MLDA.posterior = lambda self, latest=False: np.full((12, 2), np.nan)
        """,
        ["learn", "--data", str(tmp_path / "data"), "--config", str(config),
         "--out", str(tmp_path / "run")],
    )  # fmt: skip
    assert result.returncode == 1, result.stderr
    assert result.stderr.startswith("Traceback (most recent call last):")
    last = result.stderr.splitlines()[-1]
    assert last.startswith("cogarch.errors.InternalError: edge 'P1hue' (hue.posterior -> top.hue)")
    assert last.endswith("message contains NaN or infinite values")
    assert "error: " not in result.stderr and not (tmp_path / "run").exists()


def test_an_internal_error_is_a_bug_not_a_users_mistake():
    assert issubclass(InternalError, RuntimeError)
    assert not issubclass(InternalError, CogarchError | ValueError)


def test_a_policy_state_that_cannot_happen_is_an_internal_error():
    """REINFORCE's states are the top posteriors of the steps learnt; steps recorded that the
    concepts never learnt are no input of the user's but a broken model."""
    config = AgentConfig.from_dict(
        {
            "concepts": {"hue": {"n_categories": 2, "modalities": {"colour": 10.0}}},
            "top": {"n_categories": 2},
            "sampler": {"n_iter": 2, "n_rounds": 1, "n_init": 1},
        }
    )
    rows = {"colour": np.random.default_rng(0).integers(0, 5, size=(6, 4))}
    rewarded = [Episode(rows, [], np.zeros(6))]
    with pytest.raises(ConfigError, match="^policy.credit: 'action' credits the motion done"):
        IntegratedModel([], config, random_state=0).fit(rewarded)  # a mistake: no action
    config = config.with_changes({"policy": {"credit": "concept"}})
    model = IntegratedModel([], config, random_state=0).fit(rewarded)
    model.episodes_.append(Episode(rows, [], np.zeros(6)))  # recorded, never learnt
    with pytest.raises(InternalError, match="12 steps recorded but the top concept holds 6"):
        model._update_policy()


def test_mistakes_of_configuration_and_usage_are_cogarch_errors():
    with pytest.raises(ConfigError, match="^top.enabled: acting"):
        config = AgentConfig.from_dict(
            {
                "concepts": {"hue": {"n_categories": 2, "modalities": {"colour": 10.0}}},
                "top": {"enabled": False},
                "action": {"motion_concept": "hue", "motion_modality": "colour",
                           "object_concept": "hue", "object_modality": "colour",
                           "take_motion": "a"},
                "labels": {"colour": ["a", "b", "c", "d"]},
            }
        )  # fmt: skip
        IntegratedModel([], config).act(np.full(2, 0.5), None, holding=True)
    words = {"hue": {"n_categories": 2, "modalities": {"colour": 10.0, "words": 5.0}}}
    with pytest.raises(InputError, match="the vocabulary is empty, but the concepts read words"):
        IntegratedModel([], AgentConfig.from_dict({"concepts": words}))


def test_missing_ja_extra_is_one_line_saying_how_to_install_it(small_run):
    result = run_main("sys.modules['fugashi'] = None", ["understand", str(small_run.out), "ボール"])
    assert result.returncode == 2, result.stderr
    (line,) = result.stderr.splitlines()
    assert line.startswith("error: ") and "pip install 'cogarch[ja]'" in line


# ---------------------------------------------------------------------------- raise sites


@pytest.fixture
def model_dir(tmp_path: Path) -> Path:
    return save_directory(tmp_path / "model", "toy_model", {"n": 1}, {"x": np.arange(3)})


def test_model_directories_that_cannot_be_read_are_model_file_errors(model_dir: Path):
    assert load_directory(model_dir, "toy_model")[0]["n"] == 1
    with pytest.raises(ModelFileError, match="holds a 'toy_model', not a 'other'"):
        load_directory(model_dir, "other")
    with pytest.raises(ModelFileError, match="missing"):
        load_directory(model_dir.parent / "nothing", "toy_model")
    meta = json.loads((model_dir / "model.json").read_text())
    (model_dir / "model.json").write_text(
        json.dumps({**meta, "format_version": FORMAT_VERSION + 1})
    )
    with pytest.raises(ModelFileError, match="format version"):
        load_directory(model_dir, "toy_model")
    (model_dir / "model.json").write_text("{ not json")
    with pytest.raises(ModelFileError, match="corrupt model file"):
        load_directory(model_dir, "toy_model")
    (model_dir / "model.json").write_text(json.dumps(meta))
    (model_dir / "arrays.npz").write_bytes(b"not a zip archive")
    with pytest.raises(ModelFileError, match="corrupt array file"):
        load_directory(model_dir, "toy_model")
    with pytest.raises(InputError, match="random_state"):
        as_generator("seven")


def test_vocabulary_input_errors_and_warning():
    vocabulary = Vocabulary(["boru", "wo", "tsukame"])
    for sentence, match in [("", "empty utterance"), ("xyzzy plugh", "no known word")]:
        with pytest.raises(InputError, match=match):
            vocabulary.encode(sentence)
    with pytest.raises(InputError, match="not in the vocabulary"):
        vocabulary.word_id("xyzzy")
    with pytest.raises(InputError, match="out of range"):
        vocabulary.word(3)
    with pytest.raises(ModelFileError, match="corrupt vocabulary"):
        Vocabulary.from_dict({"words": ["boru", "boru"]})
    assert issubclass(UnknownWordsWarning, CogarchWarning)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        assert vocabulary.encode("boru wo xyzzy").unknown == ("xyzzy",)
    assert [w.category for w in caught] == [UnknownWordsWarning]


def test_missing_extra_is_a_cogarch_error_and_an_import_error():
    assert issubclass(MissingExtraError, CogarchError)
    assert issubclass(MissingExtraError, ImportError)


def test_world_input_errors():
    with pytest.raises(InputError, match="unknown object id 'ball_99'"):
        toy("ball_99")
    with pytest.raises(InputError, match="unknown motion 'throw'"):
        reward_for("ball", "throw", True, ())
    with pytest.raises(InputError, match="invalid when not holding"):
        reward_for("ball", "shake", False, ())

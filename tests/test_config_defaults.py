"""One source of each default: the configuration sections of :mod:`cogarch.agent_config`.

Every module that a configuration section builds takes its defaults from that section (the
estimators stay usable alone with a few keywords, ``MLDA(3, n_iter=5)``), and every setting of
a section reaches the module built from it. Read by introspection, as scikit-learn reads an
estimator's parameters back from its signature: a module that restated a default, and let it
drift, fails :func:`test_every_module_default_is_its_configurations`, and
:func:`test_a_drifted_default_is_caught` shows that it would.
"""

from __future__ import annotations

import dataclasses
import inspect
from collections.abc import Callable

import pytest

from cogarch.agent import IntegratedModel
from cogarch.agent_config import (
    Averaging,
    ConceptConfig,
    GenerationConfig,
    LanguageConfig,
    PolicyConfig,
    SamplerConfig,
    Start,
    TemporalConfig,
    TopConfig,
)
from cogarch.concepts import MLDA, ConceptSpec, MultilayerMLDA
from cogarch.inference import describe
from cogarch.language import BHMM, Language, Vocabulary, concept_scores, word_weights
from cogarch.policy import Reinforce
from cogarch.temporal import Temporal, Transitions
from test_agent import CONFIG

Row = tuple[Callable, str, type, str | None]


def same_names(module: Callable, section: type, names: str) -> list[Row]:
    """Rows of parameters of ``module`` (``names``, space-separated) that take the fields of
    ``section`` of their name."""
    return [(module, name, section, name) for name in names.split()]


#: (module, its parameter, the configuration section, the section's field); a field of ``None``
#: means the parameter is the whole section.
DEFAULTS: list[Row] = [
    *same_names(
        MLDA, SamplerConfig, "alpha beta n_iter n_recognition_iter n_init gamma seat_sweeps"
    ),
    (MLDA, "split_merge", SamplerConfig, "split_merge"),
    (MLDA, "max_categories", ConceptConfig, "max_categories"),
    (MLDA.from_settings, "max_categories", ConceptConfig, "max_categories"),
    *same_names(ConceptSpec, ConceptConfig, "word_modality model max_categories"),
    (ConceptSpec, "retain_word_mass", LanguageConfig, "retain_word_mass"),
    (MultilayerMLDA, "top", TopConfig, None),
    (MultilayerMLDA, "sampler", SamplerConfig, None),
    *same_names(BHMM, LanguageConfig, "n_states gamma delta n_iter n_type_moves n_rejuvenate"),
    (BHMM.link_concepts, "threshold", LanguageConfig, "link_threshold"),
    (Language, "threshold", LanguageConfig, "mi_threshold"),
    (Language, "modality", LanguageConfig, "word_modality"),
    *same_names(
        Language,
        LanguageConfig,
        "weighting epsilon link_threshold online refit_episodes restart_on_links",
    ),
    (concept_scores, "threshold", LanguageConfig, "mi_threshold"),
    *same_names(word_weights, LanguageConfig, "weighting epsilon"),
    (Vocabulary, "tokenizer", LanguageConfig, "tokenizer"),
    *same_names(Reinforce, PolicyConfig, "learning_rate init_scale averaging start entropy_weight"),
    (Transitions, "gamma", TemporalConfig, "gamma"),
    (Temporal, "weight", TemporalConfig, "prior_weight"),
    *same_names(describe, GenerationConfig, "n_best n_samples n_draws max_length"),
]


def drifted(table: list[Row]) -> list[str]:
    """Every row of ``table`` whose parameter default is not its configuration's."""
    out = []
    for module, parameter, section, field in table:
        default = inspect.signature(module).parameters[parameter].default
        fields = {f.name: f.default for f in dataclasses.fields(section)}
        expected = section() if field is None else fields[field]
        if default is inspect.Parameter.empty or default != expected:
            out.append(
                f"{module.__qualname__}({parameter}={default!r}), but "
                f"{section.__name__}{'' if field is None else '.' + field} is {expected!r}"
            )
    return out


def test_every_module_default_is_its_configurations() -> None:
    assert drifted(DEFAULTS) == []


def test_every_parameter_named_like_a_setting_is_in_the_table() -> None:
    """A module's new parameter named as a field of its section must be read from it too."""
    sections = {
        MLDA: SamplerConfig,
        BHMM: LanguageConfig,
        Language: LanguageConfig,
        Reinforce: PolicyConfig,
        Transitions: TemporalConfig,
        describe: GenerationConfig,
    }
    listed = {(module, parameter) for module, parameter, *_ in DEFAULTS}
    for module, section in sections.items():
        fields = {f.name for f in dataclasses.fields(section)}
        shared = set(inspect.signature(module).parameters) & fields
        assert shared and {(module, p) for p in shared} <= listed, module


def test_a_drifted_default_is_caught() -> None:
    class Drifted(Reinforce):
        """REINFORCE as it was: a step of its own, 0.1, beside the configuration's."""

        def __init__(self, n_states: int, *, learning_rate: float = 0.1, **kwargs) -> None:
            super().__init__(n_states, learning_rate=learning_rate, **kwargs)

    row = (Drifted, "learning_rate", PolicyConfig, "learning_rate")
    assert drifted([row]) == [
        "test_a_drifted_default_is_caught.<locals>.Drifted(learning_rate=0.1), but "
        "PolicyConfig.learning_rate is 2.0"
    ]
    assert drifted([(MultilayerMLDA, "random_state", TopConfig, None)])  # no section's default


# ---------------------------------------------------------------------------- every setting flows
SAMPLER = SamplerConfig(
    alpha=0.5, beta=0.7, n_iter=3, n_recognition_iter=4, n_rounds=2, n_recognition_rounds=3,
    n_init=2, gamma=0.3, seat_sweeps=2, split_merge=False, refit_episodes=1,
)  # fmt: skip
TOP = TopConfig(n_categories=5, weight=30.0, max_categories=7)
LANGUAGE = dataclasses.replace(
    CONFIG.language,
    n_states=9, n_iter=7, gamma=0.02, delta=0.3, n_type_moves=1, mi_threshold=0.01,
    weighting="word", epsilon=0.05, link_threshold=0.6, online=False, n_rejuvenate=5,
    refit_episodes=2,
)  # fmt: skip
POLICY = PolicyConfig(
    learning_rate=0.7, init_scale=0.2, averaging=Averaging.EPISODES, start=Start.INITIAL,
    entropy_weight=0.1,
)  # fmt: skip
TEMPORAL = TemporalConfig(enabled=True, gamma=0.2, prior_weight=0.5)


def rows_of(module: Callable) -> list[tuple[str, type, str | None]]:
    return [(p, s, f) for m, p, s, f in DEFAULTS if m is module and f is not None]


def check_built(module: object, cls: Callable, configs: dict[type, object]) -> None:
    """Every parameter of ``cls`` in :data:`DEFAULTS` holds its configuration's setting."""
    rows = rows_of(cls)
    assert rows
    for parameter, section, field in rows:
        if section in configs:
            assert getattr(module, parameter) == getattr(configs[section], field), parameter


def test_every_setting_reaches_the_modules_of_the_agent() -> None:
    config = dataclasses.replace(
        CONFIG, sampler=SAMPLER, top=TOP, language=LANGUAGE, policy=POLICY, temporal=TEMPORAL
    )
    model = IntegratedModel(["boru", "wo", "nigiru"], config, random_state=0)
    assert model.concepts_.sampler is SAMPLER and model.concepts_.top is TOP
    model.concepts_._build()
    for name, lower in model.concepts_.lower_.items():
        check_built(lower, MLDA, {SamplerConfig: SAMPLER})
        assert lower.max_categories == config.concepts[name].max_categories
    check_built(model.language_.bhmm, BHMM, {LanguageConfig: LANGUAGE})
    check_built(model.language_, Language, {LanguageConfig: LANGUAGE})
    assert model.language_.threshold == LANGUAGE.mi_threshold
    check_built(model.policy_, Reinforce, {PolicyConfig: POLICY})
    assert model.policy_.n_states == TOP.n_slots
    assert model.temporal_.weight == TEMPORAL.prior_weight
    assert model.temporal_.transitions.gamma == TEMPORAL.gamma


@pytest.mark.parametrize(
    ("build", "cls", "configs"),
    [
        (lambda: MLDA.from_settings(3, None, SAMPLER), MLDA, {SamplerConfig: SAMPLER}),
        (lambda: BHMM.from_config(LANGUAGE, ("a",)), BHMM, {LanguageConfig: LANGUAGE}),
        (
            lambda: Language.from_config(Vocabulary(["a"]), LANGUAGE),
            Language,
            {LanguageConfig: LANGUAGE},
        ),
        (lambda: Reinforce.from_config(4, POLICY), Reinforce, {PolicyConfig: POLICY}),
    ],
)
def test_from_config_passes_every_setting(build, cls, configs) -> None:
    check_built(build(), cls, configs)

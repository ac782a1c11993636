"""From an instruction to a goal concept: what the sentence asks the robot to do (paper §6).

An instruction ("boru wo hure", "shake the ball") is understood like any sentence (Fig. 5C,
:func:`~cogarch.inference.understand`): from its words alone the mMLDA predicts the object
category and the motion. Its verb may be a form the robot never heard ("hure", "katazukete",
"shakes"), or one it heard but learnt little from. A word that names neither the object nor
the motion (below) is read as the heard form of the same verb that tells most about the motion,
among the forms that name it (the verb forms of the language the robot's tokenizer reads,
:func:`~cogarch.tabletop.language.forms.heard_forms`); if none names it, an unheard word is read
as the heard form sharing the longest beginning with it, and a heard one stays as it is. A word
that names what it says stays too: forms that only look like a verb's, the English "maraca" and
"maracas" (heard once, by a recognition error, so that it seems to tell everything), must not
replace a noun. Which form was heard matters: the forms
of one verb are heard on different steps, and one may tell much less about the motion than
another (on the README's seed 103, 80 % of the hearings of "nigiru" fell on steps of the grasp
category, 93 % of those of "nigitta": they tell 0.48 and 0.79 of it; ``cogarch words``).

An instruction must name an object and a motion. A word *names* a concept when it tells much
about that concept's category: its information ``1 − H(K | v) / H(K)``
(:func:`~cogarch.language.coupling.word_information`, over the words heard at every learnt step
weighted by the step's category posterior) is at least the configured ``link_threshold``, the
bar the BHMM's states must pass to be linked to a concept. Object nouns name the object; verbs
name the motion ("tsukame" as much as "nigiru"); particles, "ii" and "sore" name neither. A
sentence without a word for the object or for the motion is an
:class:`~cogarch.errors.InputError`.

The goal is the understood object category and motion
(:class:`~cogarch.tabletop.planning.plan.Goal`): the planner reaches it with a step of a top
concept whose motion is the understood one, done on a toy of the understood category. (A top
concept that means both need not exist: the 24 top concepts are fewer than the kinds of step, and a
rare one, such as grasping a maraca, which the robot soon learns not to do, shares a concept with a
commoner one.)
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from cogarch.errors import InputError
from cogarch.inference.words import word_information_by_concept
from cogarch.names import TOP
from cogarch.tabletop.language.forms import heard_forms
from cogarch.tabletop.planning.plan import Goal

if TYPE_CHECKING:
    from cogarch.agent import IntegratedModel

__all__ = ["Instruction", "naming_words", "read_instruction"]


@dataclass(frozen=True)
class Instruction:
    """An instruction as the robot understood it, and the goal it sets."""

    sentence: str
    words: tuple[str, ...]
    """The words understood: known words, and verb forms read as other heard forms of the
    same verb (module docstring)."""
    read_as: dict[str, str]
    """Each word that was read as another heard form of the same verb, and that form."""
    unknown: tuple[str, ...]
    """Words of the sentence the robot does not know (left out)."""
    goal: Goal
    """The understood object category and motion: what the robot is to do."""
    prior: np.ndarray
    """The sentence's top-concept posterior from its words (Fig. 5C): what the robot would
    expect next without a plan."""


def naming_words(model: IntegratedModel, concept: str) -> np.ndarray:
    """A ``(V,)`` mask of the vocabulary words that name ``concept`` (module docstring)."""
    return word_information(model, concept) >= model.config.language.link_threshold


def word_information(model: IntegratedModel, concept: str) -> np.ndarray:
    """Every vocabulary word's information about the category of ``concept``, ``(V,)``
    (:func:`~cogarch.inference.words.word_information_by_concept`)."""
    if concept not in model.config.concepts:
        raise InputError(f"unknown concept {concept!r}")
    posterior = model.learnt_posteriors()[concept]
    return word_information_by_concept(model.language_, {concept: posterior})[concept]


def read_instruction(model: IntegratedModel, sentence: str) -> Instruction:
    """Understand ``sentence`` as an instruction and set its goal (module docstring).

    :class:`~cogarch.errors.InputError` for an empty sentence, one without a known word, or
    one that names no object or no motion the robot knows.
    """
    if model.config.word_modality is None:
        raise InputError("this model learnt no words, so it cannot read an instruction")
    words = model.vocabulary.tokenize(sentence)
    if not words:
        raise InputError("the instruction is empty")
    vocabulary = model.vocabulary
    tokenizer = model.config.language.tokenizer
    action = model.config.action
    needed = ((action.object_concept, "object"), (action.motion_concept, "motion"))
    learnt = model.learnt_posteriors()
    information = word_information_by_concept(
        model.language_, {concept: learnt[concept] for concept, _ in needed}
    )
    motion = information[action.motion_concept]
    threshold = model.config.language.link_threshold

    def names(word: str) -> bool:
        return any(told[vocabulary.word_id(word)] >= threshold for told in information.values())

    def read(word: str) -> str | None:
        forms = heard_forms(word, vocabulary.words, tokenizer)
        if not forms or (forms[0] == word and names(word)):
            return forms[0] if forms else None  # unknown, or a word that names what it says
        naming = [f for f in forms if motion[vocabulary.word_id(f)] >= threshold]
        if not naming:
            return forms[0]
        return max(naming, key=lambda f: motion[vocabulary.word_id(f)])

    forms = [read(w) for w in words]
    known = tuple(f for f in forms if f is not None)
    unknown = tuple(w for w, f in zip(words, forms, strict=True) if f is None)
    read_as = {w: f for w, f in zip(words, forms, strict=True) if f is not None and f != w}
    unheard = f" (unknown words: {', '.join(unknown)})" if unknown else ""
    if not known:
        raise InputError(f"the robot knows no word of {sentence!r}{unheard}")
    ids = [vocabulary.word_id(w) for w in known]
    for concept, what in needed:
        told = information[concept][ids]
        if not (told >= threshold).any():
            best = int(np.argmax(told))
            raise InputError(
                f"{sentence!r} names no {what} the robot knows{unheard}: its most telling word, "
                f"{known[best]!r}, tells {told[best]:.2f} of the {what} category, "
                f"below the link threshold {threshold:.2f} (`cogarch words` shows each word's ties)"
            )
    text = " ".join(known)
    (understood,) = model.understand(text)
    goal = Goal(understood[action.object_concept].label, understood[action.motion_concept].label)
    prior = model.sentence_posteriors([text])[TOP][0]
    return Instruction(sentence, known, read_as, unknown, goal, prior)

"""Inflected Japanese verbs → the forms the robot has heard (romanized, as in paper Table 2).

The robot's vocabulary holds the verb forms its partner used ("huru", "hutta", "tsukame"), but an
instruction asks with other forms: the imperative "hure" (shake!), the request "katazukete"
(clean it up, please), "nigitte", "tsukande". In the paper the words come from MeCab, which
segments the inflection off; romanized input has no such analysis, so these rules do a small
part of it: :func:`dictionary_forms` undoes the common endings of the two regular conjugations
(godan, by the stem's last consonant, and ichidan, after a stem in -e / -i) to candidate
dictionary forms and :func:`inflections` conjugates each candidate again;
:func:`cogarch.tabletop.language.forms.known_form` keeps the forms the vocabulary knows.
"""

from __future__ import annotations

__all__ = ["dictionary_forms", "inflections"]

# Godan verbs, by the dictionary form's last mora: (imperative / e-row, te-form, past).
_GODAN: dict[str, tuple[str, str, str]] = {
    "ru": ("re", "tte", "tta"),
    "tsu": ("te", "tte", "tta"),
    "u": ("e", "tte", "tta"),
    "mu": ("me", "nde", "nda"),
    "bu": ("be", "nde", "nda"),
    "nu": ("ne", "nde", "nda"),
    "ku": ("ke", "ite", "ita"),
    "gu": ("ge", "ide", "ida"),
    "su": ("se", "shite", "shita"),
}
# The i-row stem of the polite, request and wish forms ("hurimasu", "hurinasai"), by last mora.
_GODAN_I: dict[str, str] = {
    "ru": "ri",
    "tsu": "chi",
    "u": "i",
    "mu": "mi",
    "bu": "bi",
    "nu": "ni",
    "ku": "ki",
    "gu": "gi",
    "su": "shi",
}
_I_ENDINGS = ("masu", "mashita", "nasai", "tai")
# Ichidan verbs (-eru / -iru) drop "ru" and add these.
_ICHIDAN = ("te", "ta", "ro", "yo", "masu", "mashita", "nasai", "tai", "nai")


def inflections(lemma: str) -> set[str]:
    """The forms of the verb whose dictionary form is ``lemma``, in either regular conjugation
    that fits its ending (``lemma`` included)."""
    forms = {lemma}
    for ending, (imperative, te, past) in _GODAN.items():
        if lemma.endswith(ending) and len(lemma) > len(ending):
            stem = lemma[: -len(ending)]
            if ending == "u" and stem[-1] not in "aiueo":
                continue  # "ru", "mu", ... are handled by their own rows
            forms |= {stem + imperative, stem + te, stem + past}
            forms |= {stem + _GODAN_I[ending] + e for e in _I_ENDINGS}
    if lemma.endswith(("eru", "iru")):
        forms |= {lemma[:-2] + e for e in _ICHIDAN}
    return forms


def dictionary_forms(word: str) -> set[str]:
    """Every dictionary form ``word`` could be an inflection of, by the rules of
    :func:`inflections` run backwards (``word`` itself included)."""
    lemmas = {word}
    for ending, (imperative, te, past) in _GODAN.items():
        endings = (imperative, te, past, *(_GODAN_I[ending] + e for e in _I_ENDINGS))
        for inflected in endings:
            if word.endswith(inflected) and len(word) > len(inflected):
                lemmas.add(word[: -len(inflected)] + ending)
    for inflected in _ICHIDAN:
        stem = word[: -len(inflected)]
        if word.endswith(inflected) and stem.endswith(("e", "i")) and len(stem) > 1:
            lemmas.add(stem + "ru")
    return {lemma for lemma in lemmas if word in inflections(lemma)}

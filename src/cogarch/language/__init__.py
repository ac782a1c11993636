"""Language: tokenizer, vocabulary, BHMM grammar and its coupling to the concepts (§3.4–3.5)."""

from cogarch.language.bhmm import BHMM
from cogarch.language.coupling import (
    BHMMModule,
    Language,
    Weighting,
    concept_scores,
    mutual_information,
    word_concepts,
    word_information,
    word_weights,
)
from cogarch.language.tokenize import MissingExtraError, romanize, tokenize
from cogarch.language.vocabulary import Encoded, Sentence, UnknownWordsWarning, Vocabulary

__all__ = [
    "BHMM",
    "BHMMModule",
    "Encoded",
    "Language",
    "MissingExtraError",
    "Sentence",
    "UnknownWordsWarning",
    "Vocabulary",
    "Weighting",
    "concept_scores",
    "mutual_information",
    "romanize",
    "tokenize",
    "word_concepts",
    "word_information",
    "word_weights",
]

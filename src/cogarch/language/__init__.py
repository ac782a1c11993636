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
from cogarch.language.generate import Description, describe, word_bigram
from cogarch.language.tokenize import MissingExtraError, romanize, tokenize
from cogarch.language.understand import Prediction, Understanding, category_names, understand
from cogarch.language.vocabulary import Encoded, Sentence, UnknownWordsWarning, Vocabulary

__all__ = [
    "BHMM",
    "BHMMModule",
    "Description",
    "Encoded",
    "Language",
    "MissingExtraError",
    "Prediction",
    "Sentence",
    "Understanding",
    "UnknownWordsWarning",
    "Vocabulary",
    "Weighting",
    "category_names",
    "concept_scores",
    "describe",
    "mutual_information",
    "romanize",
    "tokenize",
    "understand",
    "word_bigram",
    "word_concepts",
    "word_information",
    "word_weights",
]

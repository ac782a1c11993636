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
from cogarch.language.tokenize import (
    Tokenizer,
    UnicodeWords,
    get_tokenizer,
    register_tokenizer,
    tokenize,
)
from cogarch.language.vocabulary import Encoded, Sentence, UnknownWordsWarning, Vocabulary

__all__ = [
    "BHMM",
    "BHMMModule",
    "Encoded",
    "Language",
    "Sentence",
    "Tokenizer",
    "UnicodeWords",
    "UnknownWordsWarning",
    "Vocabulary",
    "Weighting",
    "concept_scores",
    "get_tokenizer",
    "mutual_information",
    "register_tokenizer",
    "tokenize",
    "word_concepts",
    "word_information",
    "word_weights",
]

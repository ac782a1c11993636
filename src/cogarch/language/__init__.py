"""Language: tokenizer, vocabulary, BHMM grammar and its coupling to the concepts (§3.4–3.5)."""

from cogarch.language.tokenize import MissingExtraError, romanize, tokenize
from cogarch.language.vocabulary import Encoded, Sentence, UnknownWordsWarning, Vocabulary

__all__ = [
    "Encoded",
    "MissingExtraError",
    "Sentence",
    "UnknownWordsWarning",
    "Vocabulary",
    "romanize",
    "tokenize",
]

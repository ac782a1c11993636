"""The platform's own reserved names: the top concept and the "find the count" setting."""

from typing import Final

TOP: Final = "top"
#: ``n_categories = AUTO``: the concept's model finds how many categories the data need.
AUTO: Final = "auto"
#: The default name of the modality that holds the words (``[language] word_modality``).
WORDS: Final = "words"
#: The default tokenizer (``[language] tokenizer``; :mod:`cogarch.language.tokenize`).
DEFAULT_TOKENIZER: Final = "unicode"

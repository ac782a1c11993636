"""The platform's own reserved names: the top concept, the "find the count" setting, the
default word modality and the built-in tokenizer."""

from typing import Final

TOP: Final = "top"
#: ``n_categories = AUTO``: the concept's model finds how many categories the data need.
AUTO: Final = "auto"
#: The default name of the modality that holds the words (``[language] word_modality``).
WORDS: Final = "words"
#: The name of the built-in tokenizer (:class:`cogarch.language.UnicodeWords`), the default of
#: ``[language] tokenizer``.
DEFAULT_TOKENIZER: Final = "unicode"

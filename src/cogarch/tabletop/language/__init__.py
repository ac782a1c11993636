"""The partner's language: the Japanese tokenizer (registered as ``"japanese"``) and inflection."""

from cogarch.language.tokenize import register_tokenizer
from cogarch.tabletop.language.japanese import JapaneseWords

register_tokenizer("japanese")(JapaneseWords)

"""The partner's languages: the Japanese tokenizer (registered as ``"japanese"``) and the
English one (``"english"``), and their verb forms (:mod:`.forms`)."""

from cogarch.language.tokenize import register_tokenizer
from cogarch.tabletop.language.english import EnglishWords
from cogarch.tabletop.language.japanese import JapaneseWords

register_tokenizer("japanese")(JapaneseWords)
register_tokenizer("english")(EnglishWords)

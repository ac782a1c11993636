"""The uses of a learnt model, in one place, through the modules' public calls only.

- :mod:`~cogarch.inference.act`: categorise and act (Fig. 5B; Eqs. 1–2), and read a labelled
  modality's value (the motion) from a concept's posterior;
- :mod:`~cogarch.inference.understand`: understand a sentence (Fig. 5C);
- :mod:`~cogarch.inference.describe`: describe an observation in a sentence (Fig. 5D);
"""

from cogarch.inference.act import (
    choose_object,
    label_distribution,
    mixture_shares,
    motion_distribution,
)
from cogarch.inference.describe import Description, describe, word_bigram
from cogarch.inference.understand import Prediction, Understanding, category_names, understand

__all__ = [
    "Description",
    "Prediction",
    "Understanding",
    "category_names",
    "choose_object",
    "describe",
    "label_distribution",
    "mixture_shares",
    "motion_distribution",
    "understand",
    "word_bigram",
]

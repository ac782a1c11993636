"""The uses of a learnt model, in one place, through the modules' public calls only.

- :mod:`~cogarch.inference.act`: categorise and act (Fig. 5B; Eqs. 1–2), and read a labelled
  modality's value (the motion) from a concept's posterior;
- :mod:`~cogarch.inference.understand`: understand a sentence (Fig. 5C);
- :mod:`~cogarch.inference.describe`: describe an observation in a sentence (Fig. 5D);
- :mod:`~cogarch.inference.plan`: plan toward a goal by Viterbi (§6);
- :mod:`~cogarch.inference.instruct`: an instruction's object, motion and goal (§6).
"""

from cogarch.inference.act import (
    choose_object,
    label_distribution,
    mixture_shares,
    motion_distribution,
)
from cogarch.inference.describe import Description, describe, word_bigram
from cogarch.inference.instruct import Instruction, read_instruction
from cogarch.inference.plan import Goal, Plan, PlannedStep, plan, plan_from, planned_action
from cogarch.inference.understand import Prediction, Understanding, category_names, understand

__all__ = [
    "Description",
    "Goal",
    "Instruction",
    "Plan",
    "PlannedStep",
    "Prediction",
    "Understanding",
    "category_names",
    "choose_object",
    "describe",
    "label_distribution",
    "mixture_shares",
    "motion_distribution",
    "plan",
    "plan_from",
    "planned_action",
    "read_instruction",
    "understand",
    "word_bigram",
]

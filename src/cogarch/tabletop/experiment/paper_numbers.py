"""The paper's reference results as data, each tagged stated or inferred.

Miyazawa et al. (2019) report Table 1 (concept accuracy), Table 2 / Fig. 12 (understanding of 24
sentences) and Fig. 10B (judgements of 50 generated sentences) with numbers; Figs. 8, 9, 11 and 13
only as trends. Every value here carries a tag: ``stated`` (stated in the paper)
or ``inferred`` (follows from stated facts, e.g. 50 − 25 − 10 = 15 objects not mentioned).
The report (:mod:`cogarch.tabletop.experiment.report`) puts these beside the run's numbers.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Final, Literal

Tag = Literal["stated", "inferred"]
STATED: Final[Tag] = "stated"
INFERRED: Final[Tag] = "inferred"


@dataclass(frozen=True)
class Reference:
    """One number or statement of the paper with its provenance tag."""

    value: float | int | str
    tag: Tag
    note: str = ""


TABLE1: Final[dict[str, dict[str, Reference]]] = {
    "train": {
        "object": Reference(0.818, STATED),
        "motion": Reference(1.00, STATED),
        "reward": Reference(1.00, STATED),
    },
    "test": {
        "object": Reference(0.700, STATED),
        "motion": Reference(1.00, STATED),
        "reward": Reference(1.00, STATED),
    },
}
"""Table 1: classification accuracy on Data 1, 2 (training) and on episode 11 (test data)."""

TABLE2_N: Final = 24
"""Table 2: number of evaluation sentences."""

TABLE2_MODEL1: Final[dict[str, Reference]] = {
    "object": Reference(24, STATED, "all 24 sentences predicted correctly"),
    "motion": Reference(24, STATED, "all 24 sentences predicted correctly"),
    "reward": Reference(24, STATED, "all 24 sentences predicted correctly"),
}
"""Table 2 / Fig. 12, model 1: correct predictions out of :data:`TABLE2_N`."""

TABLE2_MODEL2: Final[dict[str, Reference]] = {
    "object": Reference("drops below model 1 (number not given)", STATED),
    "motion": Reference("drops below model 1 (number not given)", STATED),
    "reward": Reference("not reported as dropping", INFERRED),
}
"""Fig. 12, model 2 (no BHMM): only the direction of the change is reported."""

FIG10_N: Final = 50
"""Fig. 10B: number of generated sentences (the 50 steps of episode 11)."""

FIG10B: Final[dict[str, dict[str, Reference]]] = {
    "object": {
        "correct": Reference(25, STATED),
        "wrong": Reference(10, STATED, "balls confused with maracas or stuffed toys"),
        "missing": Reference(15, INFERRED, "50 − 25 − 10"),
    },
    "motion": {
        "correct": Reference(43, STATED),
        "wrong": Reference(0, INFERRED, "the 7 others are all not mentioned"),
        "missing": Reference(7, STATED, "pick-up chosen while already holding: no utterance"),
    },
}
"""Fig. 10B: judgements of the 50 generated sentences (grammar and reward: "nearly correct")."""

TRENDS: Final[dict[str, tuple[Reference, ...]]] = {
    "fig8": (
        Reference("The accumulated reward per episode rises over episodes 1-10.", STATED),
        Reference(
            "The test episode (novel objects, marked ×) reaches a value similar to the late "
            "training episodes.",
            STATED,
        ),
    ),
    "fig9": (
        Reference(
            "Words attach to the correct concept nodes; the POS transitions are close to "
            "Japanese grammar.",
            STATED,
        ),
        Reference(
            'Errors: "sore" (it) is the most probable word of the motion node; the particles '
            '"da", "yo", "ne" sit in the reward node.',
            STATED,
        ),
    ),
    "fig10": (Reference("Grammar and reward are nearly correct (counts not given).", STATED),),
    "fig11": (
        Reference(
            "The lower-level log-likelihood increases in model 1 and ends higher than in model 2.",
            STATED,
        ),
        Reference(
            "The top-level log-likelihood increases with mutual learning in both models.", STATED
        ),
    ),
    "fig12": (
        Reference("Model 1 predicts all 24 sentences correctly.", STATED),
        Reference("Model 2's accuracy drops for object and motion.", STATED),
    ),
    "fig13": (
        Reference(
            "Model 1's sentence-conditioned concept posteriors form clean clusters per concept.",
            STATED,
        ),
        Reference("Model 2 mixes up object and motion.", STATED),
    ),
}
"""The paper's qualitative findings per figure (§4.2), keyed ``fig8`` … ``fig13``."""

"""Concept formation: multimodal LDA, the multilayer mMLDA, and the concept-model protocol.

Paper §3.1–3.3: MLDA (Nakamura et al. 2009) per concept and the mMLDA's Eqs. 8–10.
"""

from cogarch.concepts.base import (
    ConceptFactory,
    ConceptModel,
    ConceptSpec,
    concept_model_class,
    register_concept_model,
    registered_concept_models,
)
from cogarch.concepts.mlda import MLDA
from cogarch.concepts.mmlda import Coupling, MultilayerMLDA
from cogarch.concepts.modules import LowerConceptModule, TopConceptModule

__all__ = [
    "MLDA",
    "ConceptFactory",
    "ConceptModel",
    "ConceptSpec",
    "Coupling",
    "LowerConceptModule",
    "MultilayerMLDA",
    "TopConceptModule",
    "concept_model_class",
    "register_concept_model",
    "registered_concept_models",
]

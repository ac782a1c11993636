"""Concept formation: multimodal LDA and the multilayer mMLDA (paper-notes §3.1–3.3)."""

from cogarch.concepts.mlda import MLDA
from cogarch.concepts.mmlda import DEFAULT_CONCEPTS, Coupling, MultilayerMLDA
from cogarch.concepts.modules import ConceptSpec, LowerConceptModule, TopConceptModule

__all__ = [
    "DEFAULT_CONCEPTS",
    "MLDA",
    "ConceptSpec",
    "Coupling",
    "LowerConceptModule",
    "MultilayerMLDA",
    "TopConceptModule",
]

"""Decision making: REINFORCE over the top-level concept (paper Eqs. 4–7)."""

from cogarch.policy.reinforce import Reinforce

__all__ = ["Reinforce"]

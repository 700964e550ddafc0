"""Controller design on the generalised plant of a :class:`DesignProblem`."""
from .problem import DesignProblem
from .weights import DesignWeights, weights_from

__all__ = ["DesignProblem", "DesignWeights", "weights_from"]

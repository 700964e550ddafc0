"""Controller design on the generalised plant of a :class:`DesignProblem`."""
from .lqg import kalman, lqg, lqr
from .problem import DesignProblem
from .result import Design
from .schedule import SCHEDULE_RULE, ScheduledController
from .weights import DesignWeights, weights_from

__all__ = ["SCHEDULE_RULE", "Design", "DesignProblem", "DesignWeights", "ScheduledController",
           "kalman", "lqg", "lqr", "weights_from"]

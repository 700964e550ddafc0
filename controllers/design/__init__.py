"""Controller design on the generalised plant of a :class:`DesignProblem`: classical loop
shaping, LQR (a bound), Kalman/LQG, H2 and H∞; every design returns a :class:`Design`."""
from .classical import loop_shaping
from .fixed import fixed_structured, structured_law
from .hinf import SynthesisError, h2, hinf
from .lpv_synthesis import scheduled
from .lqg import kalman, lqg, lqr
from .problem import DesignProblem
from .reduce import reduce_order
from .washout import wash_out
from .result import Design
from ..scheduled import SCHEDULE_RULE, ScheduledController
from .weights import DesignWeights, weights_from

__all__ = ["SCHEDULE_RULE", "Design", "DesignProblem", "DesignWeights", "ScheduledController",
           "SynthesisError", "fixed_structured", "h2", "hinf", "kalman", "loop_shaping", "lqg", "lqr", "reduce_order", "scheduled", "structured_law", "wash_out", "weights_from"]

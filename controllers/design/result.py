"""A design is a value: its controller, the problem it solved, how, and what it achieved."""
from __future__ import annotations

from dataclasses import dataclass, field

import control as ct


@dataclass(frozen=True, eq=False)
class Design:
    """The result of a design routine.

    Attributes
    ----------
    controller : control.StateSpace
        Inputs named after the plant's sensors, outputs after its actuators, u = K y (no
        hidden sign) — it closes with the plant by name, like
        :func:`controllers.relative_steering_controller`.  For a full-state design
        (``implementable = False``) the inputs are the design plant's states.
    method : str
        'loop_shaping', 'lqr', 'lqg', 'h2', 'hinf', 'file', ...
    problem : DesignProblem or None
    info : dict
        Weights, norms achieved (each re-checked by a second computation, with both
        numbers), solver and status.
    implementable : bool
        False for a bound (full state, including the rail ahead): it is not a controller a
        vehicle can carry and is scored on its design model only.
    """

    controller: ct.StateSpace
    method: str
    problem: object = None
    info: dict = field(default_factory=dict)
    implementable: bool = True
    name: str = ""

    def __post_init__(self):
        if not self.name:
            object.__setattr__(self, "name", self.method)

    @property
    def speed_m_s(self):
        return None if self.problem is None else self.problem.speed

    def to_dict(self) -> dict:
        K = self.controller
        return {"name": self.name, "method": self.method, "implementable": self.implementable,
                "states": K.nstates, "inputs": list(K.input_labels), "outputs": list(K.output_labels),
                "speed_m_s": self.speed_m_s,
                "problem": None if self.problem is None else self.problem.to_dict(), "info": self.info}

    def save(self, path):
        """Write the controller to ``.mat`` (MATLAB) or ``.npz`` (see :mod:`controllers.io`)."""
        from ..io import save_controller
        cfg = {} if self.problem is None else self.problem.config
        return save_controller(path, self.controller, method=self.method, speed_m_s=self.speed_m_s, **cfg)

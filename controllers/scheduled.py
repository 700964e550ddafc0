"""A controller scheduled on the measured speed: matrices affine in θ = 1/V between two
vertex controllers (θ₁ = 1/V_hi, θ₂ = 1/V_lo).  At speed V,

    K(V) = K₁ + (θ − θ₁)/(θ₂ − θ₁)·(K₂ − K₁),   θ = 1/V  (each of A, B, C, D),

the rule written into the saved vertex files (``schedule = "affine in 1/V"``)."""
from __future__ import annotations

import control as ct
import numpy as np

from plants import ModelError
from plants.units import speed_to_si

SCHEDULE_RULE = "affine in 1/V"


class ScheduledController:
    """``controller(speed)`` → ``control.StateSpace`` (named like its vertices).

    A :class:`controllers.protocol.Controller`: ``at(speed)`` is ``controller(speed)``.

    Parameters
    ----------
    vertices : sequence of two (float, control.StateSpace)
        (θ, controller) pairs, θ = 1/V in s/m; both with the same signal names and order.
    name : str
        The controller's name.
    outside : {'clamp', 'extrapolate', 'error'}
        What a speed outside [1/θ₂, 1/θ₁] gets: ``'clamp'`` (default: the nearest vertex's
        controller, the scheduling variable saturates, as an implementation would),
        ``'extrapolate'`` (the affine rule continued) or ``'error'``.
    meta : mapping, optional
        What is known about the law (see :mod:`controllers.protocol`); ``method`` is
        ``'scheduled'`` unless given, ``schedule`` the rule.
    """

    scheduled = True

    def __init__(self, vertices, *, name: str = "scheduled", outside: str = "clamp", meta=None):
        vs = sorted(((float(t), K) for t, K in vertices), key=lambda v: v[0])
        if len(vs) != 2 or not (0 < vs[0][0] < vs[1][0]):
            raise ModelError("a scheduled controller needs two vertices with 0 < θ₁ < θ₂ (θ = 1/V, s/m)")
        (t1, K1), (t2, K2) = vs
        if (list(K1.input_labels) != list(K2.input_labels) or list(K1.output_labels) != list(K2.output_labels)
                or K1.nstates != K2.nstates):
            raise ModelError("the vertex controllers must have the same inputs, outputs and number of states")
        self.theta = (t1, t2)
        self.vertices = (K1, K2)
        self.mats = [tuple(np.asarray(getattr(K, m), float) for m in "ABCD") for K in (K1, K2)]
        self.name = name
        if outside not in ("clamp", "extrapolate", "error"):
            raise ModelError(f"outside = {outside!r}: expected 'clamp', 'extrapolate' or 'error'")
        self.outside = outside
        self.meta = {"method": "scheduled", "schedule": SCHEDULE_RULE, **dict(meta or {})}

    def with_meta(self, extra) -> "ScheduledController":
        """The same law with ``extra`` entries in its ``meta``."""
        out = ScheduledController(zip(self.theta, self.vertices), name=self.name, outside=self.outside,
                                  meta={**self.meta, **dict(extra)})
        return out

    @property
    def speed_range_m_s(self):
        """(V_lo, V_hi) = (1/θ₂, 1/θ₁) of the vertices, m/s."""
        return (1.0 / self.theta[1], 1.0 / self.theta[0])

    @property
    def input_labels(self):
        """Sensor names, in the order of the inputs (both vertices)."""
        return list(self.vertices[0].input_labels)

    @property
    def output_labels(self):
        """Actuator names, in the order of the outputs (both vertices)."""
        return list(self.vertices[0].output_labels)

    @property
    def nstates(self):
        """Number of controller states (both vertices)."""
        return self.vertices[0].nstates

    def matrices(self, speed):
        """(A, B, C, D) at ``speed`` (m/s or a quantity string)."""
        V = speed_to_si(speed)
        if not V > 0:
            raise ModelError(f"speed = {speed!r}: must be > 0 (m/s)")
        th = 1.0 / V
        t1, t2 = self.theta
        if not (t1 * (1 - 1e-12) <= th <= t2 * (1 + 1e-12)):
            if self.outside == "error":
                lo, hi = self.speed_range_m_s
                raise ModelError(f"speed {V:.6g} m/s is outside the schedule's {lo:.6g}–{hi:.6g} m/s")
            if self.outside == "clamp":
                th = min(max(th, t1), t2)
        x = (th - t1) / (t2 - t1)
        return tuple(a + x * (b - a) for a, b in zip(*self.mats))

    def __call__(self, speed) -> ct.StateSpace:
        A, B, C, D = self.matrices(speed)
        K1 = self.vertices[0]
        return ct.ss(A, B, C, D, inputs=list(K1.input_labels), outputs=list(K1.output_labels),
                     states=list(K1.state_labels), name=self.name)

    at = __call__

    def __reduce__(self):
        # python-control's StateSpace does not pickle (#1162): the vertices travel as plain data
        from .plain import system_to_plain
        return (_scheduled_from_plain, ([(t, system_to_plain(K)) for t, K in zip(self.theta, self.vertices)],
                                        self.name, self.outside, dict(self.meta)))


def _scheduled_from_plain(vertices, name, outside, meta):
    from .plain import system_from_plain
    return ScheduledController([(t, system_from_plain(d)) for t, d in vertices], name=name, outside=outside,
                               meta=meta)

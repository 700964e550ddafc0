"""A sensor wash-out on a single-speed design, so that it keeps the passive vehicle's steady
curving: every input of the controller through s/(s + ω_w) (first order, unit gain at high
frequency).  A steady curve reads constant offsets on relative sensors, −Vκ on gyros and the
cant deficiency on accelerometers (Jeffcoat §10.1: only a law with no gain at DC on them
leaves steady curving alone); the wash-out removes exactly that, and the closed loop's facts
on the design model are recomputed for the washed law."""
from __future__ import annotations

import math

import control as ct
import numpy as np

from plants import ModelError
from plants import validation

from .check import achieved
from .result import Design

__all__ = ["wash_out"]


def washout_matrices(A, B, C, D, hz):
    """(A, B, C, D) of K(s)·diag(s/(s + ω)) on every input, ω = 2π·hz: the wash-out states
    z' = −ω z + y feed the law with y − ω z."""
    A, B, C, D = (np.atleast_2d(np.asarray(x, float)) for x in (A, B, C, D))
    ny = D.shape[1]
    n = A.shape[0] if A.size else 0
    A, B, C = A.reshape(n, n), B.reshape(n, ny), C.reshape(D.shape[0], n)
    w = 2 * math.pi * hz
    Aw = np.block([[-w * np.eye(ny), np.zeros((ny, n))], [-w * B, A]])
    Bw = np.vstack([np.eye(ny), B])
    Cw = np.hstack([-w * D, C])
    return Aw, Bw, Cw, D


def wash_out(design: Design, hz: float) -> Design:
    """``design`` with a first-order wash-out at ``hz`` (Hz) on every sensor.

    Parameters
    ----------
    design : Design
        A single-speed design (LQG, H2, H∞, ...) with its design problem.
    hz : float
        Wash-out corner, Hz (> 0); well below the loop's crossover (0.05 Hz on the thesis
        baseline, as the whole-range laws).

    Returns
    -------
    Design
        Same method and problem; the controller has one more state per sensor; ``info``
        has ``washout_hz`` and the design-model facts (:func:`controllers.design.check.achieved`)
        of the washed law, which replace the synthesis's.
    """
    if not isinstance(design, Design) or design.problem is None:
        raise ModelError("wash_out: expected a single-speed Design with its design problem (lqg, h2, hinf)")
    if not design.implementable:
        raise ModelError("wash_out: a full-state bound is not a controller a vehicle carries")
    hz = validation.positive(hz, "washout_hz", "Hz")
    K = design.controller
    A, B, C, D = washout_matrices(K.A, K.B, K.C, K.D, hz)
    ins = list(K.input_labels)
    states = [f"washout_{y}" for y in ins] + list(K.state_labels)
    Kw = ct.ss(A, B, C, D, inputs=ins, outputs=list(K.output_labels), states=states, name=K.name)
    info = dict(design.info)
    info.update(achieved(design.problem, Kw))
    info["washout_hz"] = hz
    return Design(Kw, design.method, design.problem, info, design.implementable, design.name)

"""Exact-delay frequency response of the second-order model, batched over speed and frequency.

Solves (M s² + C(V) s + K) Q = (F0 + s F1(V)) w(s) + G u at s = jω with
w_k(s) = e^{-s x_k/V} y_rf, for all (V, ω) in one batched LAPACK call.
"""
from __future__ import annotations

import numpy as np

from .errors import ModelError, SignalError
from .model import Output

RAIL_INPUT = "y_rf"


def solve(model, speeds, omega, inputs=(RAIL_INPUT,), *, delays: bool = True):
    """Generalised coordinates per unit input: Q of shape (n_V, n_ω, n_dof, n_in),
    and the axle shape d = w/y_rf of shape (n_V, n_ω, n_w).  ``delays=False`` is
    the envelope approximation of §3.8 (all axles see y_rf at once)."""
    V = np.atleast_1d(np.asarray(speeds, dtype=float))
    w = np.atleast_1d(np.asarray(omega, dtype=float))
    if np.any(~(V > 0)):
        raise ModelError("speeds must be > 0 (m/s)")
    if w.ndim != 1 or not np.all(np.isfinite(w)):
        raise ModelError("omega: expected a 1-D array of finite frequencies in rad/s")
    s = (1j * w)[None, :, None, None]
    Z = model.M * s * s + (model.C0 + model.C1 / V[:, None, None, None]) * s + model.K
    if delays:
        d = np.exp(-1j * w[None, :, None] * model.axle_offsets[None, None, :] / V[:, None, None])
    else:
        d = np.ones((len(V), len(w), len(model.axle_offsets)), dtype=complex)
    cols = []
    for name in inputs:
        if name == RAIL_INPUT:
            F = model.F0 + s * model.F1 / V[:, None, None, None]          # (nV, nω, n, nw)
            cols.append(np.einsum("vfnw,vfw->vfn", F, d))
        elif name in model.actuators:
            g = model.G[:, model.actuators.index(name)]
            cols.append(np.broadcast_to(g, (len(V), len(w), model.n_dof)).astype(complex))
        else:
            raise SignalError(f"unknown input {name!r}; expected {[RAIL_INPUT] + list(model.actuators)}")
    Q = np.linalg.solve(Z, np.stack(cols, axis=-1))
    return Q, d


def output_response(o: Output, Q, d, omega, inputs=(RAIL_INPUT,)):
    """y = (q_row + s v_row + s² a_row)·Q + w_row·d (rail input only); shape (n_V, n_ω, n_in)."""
    s = 1j * np.asarray(omega, dtype=float)
    row = o.q_row + s[:, None] * o.v_row + (s * s)[:, None] * o.a_row        # (nω, n)
    y = np.einsum("fn,vfni->vfi", row, Q)
    if np.any(o.w_row):
        for j, name in enumerate(inputs):
            if name == RAIL_INPUT:
                y[..., j] += d @ o.w_row
    return y

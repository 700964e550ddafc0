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
    s = 1j * w
    n = model.n_dof
    names = list(inputs)
    for name in names:
        if name != RAIL_INPUT and name not in model.actuators:
            raise SignalError(f"unknown input {name!r}; expected {[RAIL_INPUT] + list(model.actuators)}")
    d = np.ones((len(V), len(w), len(model.axle_offsets)), dtype=complex)
    if delays:
        for k, x in enumerate(model.axle_offsets):
            if x != 0.0:                                   # the leading axle is undelayed
                d[..., k] = np.exp((-1j * x) * (w[None, :] / V[:, None]))
    sv = s[None, :] / V[:, None]                                                      # (nV, nω)
    # speed-independent part once per frequency: Zw = K + s C0 + s² M
    Zw = model.K + s[:, None, None] * (model.C0 + s[:, None, None] * model.M)      # (nω, n, n)
    # B: the DOFs the speed or the rail touches (trucks); A: the rest (carbody, junction
    # nodes).  Z_AA, Z_AB, Z_BA do not depend on V, so A is eliminated once per frequency
    # (Schur complement) and only the smaller B system is solved per (V, ω).
    touched = (np.any(model.C1, axis=0) | np.any(model.C1, axis=1)
               | np.any(model.F0, axis=1) | np.any(model.F1, axis=1))
    B = np.flatnonzero(touched)
    A = np.flatnonzero(~touched)
    rail_rhs = _rail_rhs(model, d, sv, B)                                            # (nV, nω, nB)
    G_in = np.stack([model.G[:, model.actuators.index(nm)] if nm != RAIL_INPUT else np.zeros(n)
                     for nm in names], axis=-1)                                     # (n, nin)
    Q = np.empty((len(V), len(w), n, len(names)), dtype=complex)
    good = np.ones(len(w), dtype=bool)
    if len(A):
        ZAA = Zw[:, A][:, :, A]
        good = np.linalg.cond(ZAA) < 1e8          # near-singular carbody block: solve directly
    if len(A) and good.any():
        g = np.flatnonzero(good)
        ZAA, ZAB = Zw[g][:, A][:, :, A], Zw[g][:, A][:, :, B]
        ZBA, ZBB = Zw[g][:, B][:, :, A], Zw[g][:, B][:, :, B]
        P = np.linalg.solve(ZAA, ZAB)                                                # (ng, nA, nB)
        yA = np.linalg.solve(ZAA, np.broadcast_to(G_in[A], (len(g),) + G_in[A].shape))
        S = np.empty((len(V), len(g), len(B), len(B)), dtype=complex)
        S[...] = ZBB - ZBA @ P
        _add_speed_terms(S, model.C1[np.ix_(B, B)], sv[:, g])
        rhsB = np.empty((len(V), len(g), len(B), len(names)), dtype=complex)
        rhsB[...] = G_in[B] - ZBA @ yA
        for k, nm in enumerate(names):
            if nm == RAIL_INPUT:
                rhsB[..., k] = rail_rhs[:, g]
        QB = np.linalg.solve(S, rhsB)
        QA = yA - np.einsum("fab,vfbi->vfai", P, QB)
        if len(g) == len(w):
            Q[:, :, B], Q[:, :, A] = QB, QA
        else:
            Q[:, g[:, None], B[None, :]] = QB
            Q[:, g[:, None], A[None, :]] = QA
    bad = np.flatnonzero(~good) if len(A) else np.arange(len(w))
    if len(bad):
        Z = np.empty((len(V), len(bad), n, n), dtype=complex)
        Z[...] = Zw[bad]
        _add_speed_terms(Z, model.C1, sv[:, bad])
        rhs = np.empty((len(V), len(bad), n, len(names)), dtype=complex)
        rhs[...] = G_in
        for k, nm in enumerate(names):
            if nm == RAIL_INPUT:
                rhs[..., k] = 0
                rhs[:, :, B, k] = rail_rhs[:, bad]
        Q[:, bad] = np.linalg.solve(Z, rhs)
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


def _add_speed_terms(Z, C1, sv):
    """Z[..., i, j] += (s/V)·C1[i, j] for the few nonzero creep entries."""
    for i, j in zip(*np.nonzero(C1)):
        Z[:, :, i, j] += sv * C1[i, j]


def _rail_rhs(model, d, sv, B):
    """(F0 + s F1/V)·d restricted to the rows B, from the nonzero entries only."""
    out = np.zeros(d.shape[:2] + (len(B),), dtype=complex)
    for bi, r in enumerate(B):
        for a in range(d.shape[-1]):
            f0, f1 = model.F0[r, a], model.F1[r, a]
            if f1:
                out[..., bi] += (f0 + f1 * sv) * d[..., a]
            elif f0:
                out[..., bi] += f0 * d[..., a]
    return out

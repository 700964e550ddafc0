"""Exact-delay frequency response of the second-order model, batched over speed and frequency.

Solves (M s² + C(V) s + K) Q = (F0 + s F1(V)) w(s) + G u at s = jω with
w_k(s) = e^{-s x_k/V} y_rf, for all (V, ω) in one batched LAPACK call.
"""
from __future__ import annotations

import dataclasses
import weakref

import numpy as np

from .errors import ModelError, SignalError
from .model import Output

RAIL_INPUT = "y_rf"


def controller_dofs(model) -> np.ndarray:
    """Indices of the degrees of freedom that are states of closed controllers."""
    names = [x for c in (model.closure or {}).get("controllers", []) for x in c["states"]]
    return np.array([model.dofs.index(x) for x in names], dtype=int)


_SPLITS = weakref.WeakKeyDictionary()


def _controller_split(model, ctrl):
    """What the elimination needs of a closed model, computed once per model: the vehicle
    sub-model, the controller's eigendecomposition and the coupling blocks."""
    got = _SPLITS.get(model)
    if got is not None:
        return got
    n = model.n_dof
    veh = np.setdiff1d(np.arange(n), ctrl)
    for X in (model.M, model.C1):
        if np.any(X[np.ix_(veh, ctrl)]) or np.any(X[np.ix_(ctrl, veh)]) or np.any(X[np.ix_(ctrl, ctrl)]):
            raise ModelError("internal: controller states carry mass or speed-dependent damping")
    if np.any(model.C0[np.ix_(veh, ctrl)]) or not np.array_equal(model.C0[np.ix_(ctrl, ctrl)], np.eye(len(ctrl))):
        raise ModelError("internal: controller rows are not first order")
    Ak = -model.K[np.ix_(ctrl, ctrl)]
    blocks = (model.K[np.ix_(veh, ctrl)], model.K[np.ix_(ctrl, veh)], model.C0[np.ix_(ctrl, veh)])
    lam, W = np.linalg.eig(Ak)
    modal = None
    if np.linalg.cond(W) < 1e9:
        Wi = np.linalg.inv(W)
        modal = (lam, W, blocks[0] @ W, Wi @ blocks[1], Wi @ blocks[2])
    sub = dataclasses.replace(
        model, dofs=tuple(model.dofs[i] for i in veh), massless=model.massless[veh],
        M=model.M[np.ix_(veh, veh)], C0=model.C0[np.ix_(veh, veh)], C1=model.C1[np.ix_(veh, veh)],
        K=model.K[np.ix_(veh, veh)], F0=model.F0[veh], F1=model.F1[veh], G=model.G[veh],
        closure=None, outputs={}, U=())
    got = (veh, Ak, blocks, modal, sub)
    _SPLITS[model] = got
    return got


def _solve_with_controller(model, ctrl, speeds, omega, inputs, delays):
    """Eliminate the controller states first: their rows are (sI − A_k) x̃ = Z_kv(s) q
    with no rail or actuator input, so with A_k = W Λ W⁻¹ (one eigendecomposition) the
    controller is a frequency-dependent stiffness −Z_vk (sI − A_k)⁻¹ Z_kv(s) on the
    vehicle's own (small) system, which is then solved as usual."""
    n = model.n_dof
    veh, Ak, (Kvk, Kkv, Ckv), modal, sub = _controller_split(model, ctrl)
    s = 1j * np.atleast_1d(np.asarray(omega, dtype=float))
    if modal is not None:
        lam, W, Lm, R0, R1 = modal
        inv = 1.0 / (s[:, None] - lam[None, :])                                   # (nω, nk)
        Xk = inv[:, :, None] * (R0[None] + s[:, None, None] * R1[None])          # (sI − Λ)⁻¹ W⁻¹ Z_kv
        nk, nv = Xk.shape[1:]
        # one GEMM each instead of n_ω small products
        dZ = -(Lm @ Xk.transpose(1, 0, 2).reshape(nk, -1)).reshape(nv, len(s), nv).transpose(1, 0, 2)

        def back(Qv):                                                             # x̃ = −back(q)
            y = np.einsum("wkj,vwji->vwki", Xk, Qv, optimize=True)
            return np.moveaxis(np.tensordot(W, y, axes=([1], [2])), 0, 2)
    else:
        Zkk = s[:, None, None] * np.eye(len(ctrl)) - Ak
        X = np.linalg.solve(Zkk, Kkv[None] + s[:, None, None] * Ckv[None])
        dZ = -Kvk @ X
        back = lambda Qv: X @ Qv
    Qv, d = solve(sub, speeds, omega, inputs, delays=delays, extra_stiffness=dZ)
    Q = np.empty(Qv.shape[:2] + (n,) + Qv.shape[3:], dtype=complex)
    Q[:, :, veh] = Qv
    # (sI − A_k) x̃ + Z_kv q = 0 in the model's sign convention (K_kk = −A_k, K_kv = −B S_q, …)
    Q[:, :, ctrl] = -back(Qv)
    return Q, d


def solve(model, speeds, omega, inputs=(RAIL_INPUT,), *, delays: bool = True, extra_stiffness=None):
    """Generalised coordinates per unit input: Q of shape (n_V, n_ω, n_dof, n_in),
    and the axle shape d = w/y_rf of shape (n_V, n_ω, n_w).  ``delays=False`` is
    the envelope approximation of §3.8 (all axles see y_rf at once).
    ``extra_stiffness`` (n_ω, n, n) is added to the speed-independent dynamic stiffness
    (used to fold in the states of closed controllers, see :func:`_solve_with_controller`)."""
    ctrl = controller_dofs(model)
    if ctrl.size:
        return _solve_with_controller(model, ctrl, speeds, omega, inputs, delays)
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
    if extra_stiffness is not None:
        Zw = Zw + extra_stiffness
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
        # near-singular carbody (or controller) block: solve those frequencies directly;
        # 1-norm condition number from the inverse, which the elimination then reuses
        ZAA = Zw[:, A][:, :, A]
        with np.errstate(all="ignore"):
            try:
                ZAAi = np.linalg.inv(ZAA)
            except np.linalg.LinAlgError:
                ZAAi = np.stack([np.linalg.pinv(z) for z in ZAA])
            cond = np.abs(ZAA).sum(axis=-2).max(axis=-1) * np.abs(ZAAi).sum(axis=-2).max(axis=-1)
        good = np.isfinite(cond) & (cond < 1e8)
    if len(A) and good.any():
        g = np.flatnonzero(good)
        ZAB = Zw[g][:, A][:, :, B]
        ZBA, ZBB = Zw[g][:, B][:, :, A], Zw[g][:, B][:, :, B]
        P = ZAAi[g] @ ZAB                                                             # (ng, nA, nB)
        yA = ZAAi[g] @ G_in[A]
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

"""Closed loops of the generalised plant and their norms, each by two independent paths.

H2 norm of a stable, strictly proper G = (A, B, C): ‖G‖₂² = trace(C P Cᵀ) with the
controllability Gramian A P + P Aᵀ + B Bᵀ = 0 (Lyapunov), and independently
‖G‖₂² = (1/π) ∫₀^∞ ‖G(jω)‖_F² dω (frequency integration).  With unit-intensity white
noise in, ‖G‖₂² is the output's mean square.
"""
from __future__ import annotations

import control as ct
import numpy as np
import scipy.linalg as sl
from scipy.optimize import minimize_scalar

from plants import ModelError
from plants.numerics.balancing import balance_matrix, similar
from plants.numerics.lti_response import Response


def closed_loop(blocks, Ak, Bk, Ck, Dk):
    """(A, B, C, D) from w to z of the plant blocks (A, B1, B2, C1, C2, D11, D12, D21, D22)
    closed with u = C_k x_k + D_k y, ẋ_k = A_k x_k + B_k y (the static loop through D22
    solved exactly)."""
    A, B1, B2, C1, C2, D11, D12, D21, D22 = blocks
    nk = Ak.shape[0]
    E = np.eye(B2.shape[1]) - Dk @ D22
    if np.linalg.cond(E) > 1e12:
        raise ModelError("the controller's feedthrough makes I − D_k D22 singular (an ill-posed loop)")
    Ei = np.linalg.inv(E)                       # u = Ei (C_k x_k + D_k C2 x + D_k D21 w)
    Fu_x, Fu_k, Fu_w = Ei @ Dk @ C2, Ei @ Ck, Ei @ Dk @ D21
    y_x, y_k, y_w = C2 + D22 @ Fu_x, D22 @ Fu_k, D21 + D22 @ Fu_w
    Acl = np.block([[A + B2 @ Fu_x, B2 @ Fu_k], [Bk @ y_x, Ak + Bk @ y_k]]) if nk else A + B2 @ Fu_x
    Bcl = np.vstack([B1 + B2 @ Fu_w, Bk @ y_w]) if nk else B1 + B2 @ Fu_w
    Ccl = np.hstack([C1 + D12 @ Fu_x, D12 @ Fu_k]) if nk else C1 + D12 @ Fu_x
    Dcl = D11 + D12 @ Fu_w
    return Acl, Bcl, Ccl, Dcl


def h2_lyapunov(A, B, C, D=None) -> float:
    """‖(A, B, C)‖₂ from the controllability Gramian; inf if A is not Hurwitz or D ≠ 0."""
    if D is not None and np.any(np.abs(D) > 0):
        return float("inf")
    if np.linalg.eigvals(A).real.max() >= 0:
        return float("inf")
    P = sl.solve_continuous_lyapunov(A, -B @ B.T)
    return float(np.sqrt(max(np.trace(C @ P @ C.T), 0.0)))


def h2_frequency(A, B, C, *, n: int = 2000) -> float:
    """‖(A, B, C)‖₂ by integrating ‖G(jω)‖_F² on a log grid packed around the poles, with
    the tails in closed form (G(jω) ≈ G(0) below the grid, ≈ CB/(jω) above it)."""
    lam = np.linalg.eigvals(A)
    if lam.real.max() >= 0:
        return float("inf")
    lo = 1e-3 * max(np.abs(lam).min(), 1e-6)
    hi = 1e3 * np.abs(lam).max()
    w = np.logspace(np.log10(lo), np.log10(hi), n)
    osc = lam[lam.imag > 0]
    pts = (osc.imag[:, None] + np.abs(osc.real)[:, None] * np.tan(np.linspace(-1.55, 1.55, 41))).ravel()
    w = np.unique(np.concatenate([w, pts[(pts > lo) & (pts < hi)]]))
    G = Response(A, B, C, np.zeros((C.shape[0], B.shape[1])))(w)
    f = np.sum(np.abs(G) ** 2, axis=(1, 2))
    G0 = C @ np.linalg.solve(-A, B)
    total = np.trapezoid(f * w, np.log(w)) + np.sum(np.abs(G0) ** 2) * w[0] + np.sum(np.abs(C @ B) ** 2) / w[-1]
    return float(np.sqrt(total / np.pi))


def rms_per_output(A, B, C) -> np.ndarray:
    """RMS of each output row for unit white noise in (Lyapunov); inf if unstable."""
    if np.linalg.eigvals(A).real.max() >= 0:
        return np.full(C.shape[0], np.inf)
    P = sl.solve_continuous_lyapunov(A, -B @ B.T)
    return np.sqrt(np.maximum(np.einsum("ij,jk,ik->i", C, P, C), 0.0))


def balanced(A, B, C):
    """(A, B, C) under the diagonal similarity that balances A (LAPACK gebal, no
    permutation; :mod:`plants.numerics.balancing`)."""
    return similar(A, B, C, balance_matrix(A))


def hinf_norm(A, B, C, D, *, sweep: bool = True) -> dict:
    """‖G‖∞ of a stable closed loop by SLICOT AB13DD (``control.linfnorm``) and, with
    ``sweep``, independently by the largest singular value on a log grid packed at the
    poles, its maximum refined by bounded minimisation."""
    Ab, Bb, Cb = balanced(A, B, C)
    out = {"slicot_ab13dd": float(ct.linfnorm(ct.ss(Ab, Bb, Cb, D))[0])}
    if not sweep:
        return out
    lam = np.linalg.eigvals(Ab)
    w = np.logspace(-3, np.log10(1e2 * np.abs(lam).max()), 1500)
    osc = lam[lam.imag > 0]
    w = np.unique(np.concatenate([w, (osc.imag[:, None] + np.abs(osc.real)[:, None]
                                      * np.tan(np.linspace(-1.5, 1.5, 21))).ravel().clip(1e-6)]))
    resp = Response(Ab, Bb, Cb, D)
    smax = lambda x: np.linalg.svd(resp(x), compute_uv=False)[:, 0]
    sv = smax(w)
    k = int(np.argmax(sv))
    peak, wpk = float(sv[k]), float(w[k])
    if 0 < k < len(w) - 1:
        r = minimize_scalar(lambda u: -smax([np.exp(u)])[0], bounds=(np.log(w[k - 1]), np.log(w[k + 1])),
                            method="bounded", options={"xatol": 1e-10})
        if -r.fun > peak:
            peak, wpk = float(-r.fun), float(np.exp(r.x))
    out.update(frequency_sweep=peak, peak_freq_rad_s=wpk)
    return out

"""Frequency response of a state space, fast for many frequencies and repeated calls."""
from __future__ import annotations

import numpy as np
import scipy.linalg as sl

#: frequencies per block of the Hessenberg solve (bounds its memory: block·n²·16 bytes)
_BLOCK = 256


def hessenberg_solve(H, B, s):
    """X = (s I − H)⁻¹ B for every s, H upper Hessenberg (n×n), B (n×m): Gaussian
    elimination with adjacent-row partial pivoting vectorised over s (O(n²) per
    frequency instead of O(n³)), then one triangular solve per frequency."""
    n, m = B.shape
    out = np.empty((len(s), n, m), dtype=complex)
    for lo in range(0, len(s), _BLOCK):
        sb = s[lo:lo + _BLOCK]
        M = np.empty((len(sb), n, n), dtype=complex)
        M[:] = -H
        M[:, np.arange(n), np.arange(n)] += sb[:, None]
        R = np.empty((len(sb), n, m), dtype=complex)
        R[:] = B
        for j in range(n - 1):
            swap = (np.abs(M[:, j + 1, j]) > np.abs(M[:, j, j]))[:, None]
            a, b = M[:, j, j:], M[:, j + 1, j:]
            ra, rb = R[:, j], R[:, j + 1]
            top, bot = np.where(swap, b, a), np.where(swap, a, b)
            rtop, rbot = np.where(swap, rb, ra), np.where(swap, ra, rb)
            piv = top[:, 0]
            l = np.divide(bot[:, 0], piv, out=np.zeros_like(piv), where=piv != 0)[:, None]
            M[:, j, j:], M[:, j + 1, j:] = top, bot - l * top
            R[:, j], R[:, j + 1] = rtop, rbot - l * rtop
        X = out[lo:lo + len(sb)]
        for i in range(n - 1, -1, -1):                     # back substitution, vectorised over s
            acc = R[:, i] - (M[:, i, None, i + 1:] @ X[:, i + 1:])[:, 0] if i < n - 1 else R[:, i]
            X[:, i] = acc / M[:, i, i][:, None]
    return out


class Response:
    """Frequency response C (jωI − A)⁻¹ B + D of a state space, shape (n_ω, n_out, n_in).

    Evaluated from the modal form when A's eigenvectors are well conditioned (one
    eigendecomposition, reused for every call — grids and root finding alike); otherwise
    (non-normal A, e.g. a Padé delay cascade) from the Hessenberg form A = Q H Qᵀ, which is
    exact in exact arithmetic and backward stable, at O(n²) per frequency.
    """

    def __init__(self, A, B, C, D):
        A, B, C, D = (np.atleast_2d(np.asarray(m, dtype=float)) for m in (A, B, C, D))
        self.n = n = A.shape[0] if A.size else 0
        self.D = D.reshape(C.shape[0] if n else D.shape[0], -1)
        self.A, self.B, self.C = A, B.reshape(n, -1), C.reshape(-1, n)
        self.modal = self.hess = None
        if n:
            lam, V = np.linalg.eig(A)
            if np.linalg.cond(V) < 1e8:
                Bm, Cm = np.linalg.solve(V, self.B), self.C @ V
                self.modal = (lam, (Cm.T[:, :, None] * Bm[:, None, :]).reshape(n, -1))
            elif n > 16:
                H, Q = sl.hessenberg(A, calc_q=True)
                self.hess = (np.triu(H, -1), Q.T @ self.B, self.C @ Q)

    def __call__(self, omega) -> np.ndarray:
        w = np.atleast_1d(np.asarray(omega, dtype=float))
        p, m = self.D.shape
        if self.n == 0:
            return np.broadcast_to(self.D.astype(complex), (len(w), p, m)).copy()
        if self.modal is not None:
            lam, res = self.modal
            return ((1.0 / (1j * w[:, None] - lam[None, :])) @ res).reshape(len(w), p, m) + self.D
        if self.hess is not None:
            H, Bh, Ch = self.hess
            return Ch @ hessenberg_solve(H, Bh, 1j * w) + self.D
        Z = 1j * w[:, None, None] * np.eye(self.n) - self.A
        return self.C @ np.linalg.solve(Z, np.broadcast_to(self.B, (len(w),) + self.B.shape)) + self.D

"""State balancing: the one diagonal similarity routine of the project.

A diagonal similarity T = diag(s) (s powers of two, so T⁻¹AT is formed without rounding)
brings the rows and columns of a system to comparable norms before an eigenvalue, Riccati,
H∞ or LMI computation:

* :func:`balance_system` — SLICOT TB01ID (job 'A') on the system matrix [A B; C 0]: the
  inputs and outputs weigh in (the design plants before a synthesis);
* :func:`balance_matrix` — LAPACK gebal (no permutation, ``scipy.linalg.matrix_balance``) on
  A alone (closed loops before a norm, sets of vertex matrices via Σ|A_i|);
* :func:`similar` applies a scaling: (T⁻¹AT, T⁻¹B, CT).
"""
from __future__ import annotations

import numpy as np
import scipy.linalg as sl


def balance_matrix(A) -> np.ndarray:
    """Scaling s of gebal's balancing of the square matrix ``A`` (no permutation)."""
    _, (s, _) = sl.matrix_balance(np.asarray(A, dtype=float), permute=False, separate=True)
    return np.asarray(s, dtype=float)


def balance_system(A, B, C):
    """(T⁻¹AT, T⁻¹B, CT, s) of SLICOT TB01ID (job 'A') balancing [A B; C 0]."""
    from slycot import tb01id
    A, B, C = (np.array(x, dtype=float) for x in (A, B, C))
    _, As, Bs, Cs, s = tb01id(A.shape[0], B.shape[1], C.shape[0], 0.0, A, B, C, job="A")
    return As, Bs, Cs, np.asarray(s, dtype=float)


def similar(A, B, C, s):
    """(T⁻¹AT, T⁻¹B, CT) with T = diag(s); A may be batched over leading axes."""
    A = np.asarray(A)
    return A * (1 / s)[:, None] * s[None, :], np.asarray(B) / s[:, None], np.asarray(C) * s[None, :]

"""Balanced truncation of a state space, keeping its unstable and marginal part exactly.

The stable part (poles with Re < −:data:`STABILITY_MARGIN`) is balanced and
truncated by SLICOT's square-root method (``slycot.ab09md``, which splits off
the rest and keeps it exactly, in Schur form); its Hankel singular values come
from the Cholesky factors of the Gramians, never from eig(Wc·Wo).  For a kept
stable order k the a-priori bound (Enns; Glover) is

    ‖G − G_k‖∞ ≤ 2 · Σ_{i>k} σ_i,

which bounds every entry of the error in that entry's own output unit per
input unit.  The feedthrough D is kept, so the bound holds for the whole system.
"""
from __future__ import annotations

import warnings
from typing import NamedTuple

import control as ct
import numpy as np

from plants.errors import ModelError

#: Poles with real part ≥ −STABILITY_MARGIN (rad/s) are kept exactly, not truncated.
#: A Gramian needs a margin from the axis: the v_rf integrator is a pole at 0, and
#: the RPB on RIW trucks without gravitational stiffness has a double one, computed
#: as ±3e-7j.
STABILITY_MARGIN = 1e-6


class Balanced(NamedTuple):
    """Full-order balanced form of a system (see :func:`balanced_realization`)."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    n_unstable: int
    hsv: np.ndarray


def _ab09md():
    try:
        from slycot import ab09md
    except ImportError as exc:  # slycot is a declared dependency; say so if it is missing
        raise ModelError("balanced truncation needs slycot (pip install slycot)") from exc
    return ab09md


def balanced_realization(sys) -> Balanced:
    """Full-order balanced form of ``sys``: (A, B, C, D, n_unstable, hsv).

    A is block diagonal: the ``n_unstable`` leading states hold the poles with
    Re ≥ −STABILITY_MARGIN (upper real Schur form, kept exactly), the rest are
    the stable part's balanced coordinates in decreasing Hankel singular value
    ``hsv`` (all of the stable part, including those below its minimal order).
    Truncating the stable part to order k keeps the leading n_unstable + k states.
    """
    A, B, C, D = (np.asarray(x, dtype=float) for x in (sys.A, sys.B, sys.C, sys.D))
    n, m = B.shape
    p = C.shape[0]
    if n == 0:
        return Balanced(A, B, C, D, 0, np.zeros(0))
    ab09md = _ab09md()
    with warnings.catch_warnings():      # "order > minimal order": nr says what was kept
        warnings.filterwarnings("ignore", message=r"[\s\S]*greater\s+than\s+`nsmin`")
        nr, Ab, Bb, Cb, ns, hsv = ab09md("C", "B", "S", n, m, p, A.copy(), B.copy(), C.copy(),
                                         alpha=-STABILITY_MARGIN, nr=n)
    return Balanced(Ab[:nr, :nr], Bb[:nr], Cb[:, :nr], D, n - ns, np.asarray(hsv[:ns], dtype=float))


def truncate(balanced: Balanced, order: int):
    """(A, B, C, D) of the order-``order`` truncation of a :func:`balanced_realization`."""
    A, B, C, D = balanced.A, balanced.B, balanced.C, balanced.D
    return A[:order, :order], B[:order], C[:, :order], D


def error_bound(hsv, n_unstable: int, order: int) -> float:
    """2·Σ of the Hankel singular values discarded by truncating to ``order`` states."""
    return float(2.0 * np.sum(hsv[max(order - n_unstable, 0):]))


def balanced_truncation(sys, order: int, *, balanced=None):
    """Balanced truncation of ``sys`` to ``order`` states, as a named ``control.StateSpace``.

    Parameters
    ----------
    sys : control.StateSpace
    order : int
        Number of states kept, ≥ the number of poles with Re ≥ −STABILITY_MARGIN
        (those are kept exactly; asking for fewer is a :class:`ModelError`).  The
        result has fewer when the stable part's minimal order is smaller (the
        Hankel singular values below n·eps·σ₁ are then all dropped).
    balanced : tuple, optional
        ``balanced_realization(sys)``, when already computed.

    Returns
    -------
    control.StateSpace
        Same input and output names; states ``xu1…`` (the kept unstable/marginal
        part, Schur coordinates) then ``xb1…`` (balanced).  Attributes
        ``hankel_singular_values`` (the stable part's, decreasing), ``error_bound``
        (a-priori H∞ bound of G − G_r, output unit per input unit), ``order``,
        ``full_order`` and ``n_unstable``.
    """
    if not (isinstance(order, (int, np.integer)) and order >= 0):
        raise ModelError(f"reduced_order = {order!r}: expected an integer >= 0")
    bal = balanced_realization(sys) if balanced is None else balanced
    n_unstable, hsv = bal.n_unstable, bal.hsv
    if order < n_unstable:
        raise ModelError(
            f"reduced_order = {order}: this system has {n_unstable} poles with Re >= "
            f"-{STABILITY_MARGIN:g} rad/s, which are kept exactly; expected reduced_order >= {n_unstable}")
    kept = min(int(order), bal.A.shape[0])
    A, B, C, D = truncate(bal, kept)
    states = [f"xu{k + 1}" for k in range(min(n_unstable, kept))] + \
             [f"xb{k + 1}" for k in range(kept - n_unstable)]
    red = ct.ss(A, B, C, D, inputs=list(sys.input_labels), outputs=list(sys.output_labels),
                states=states, name=f"{sys.name}_bt{kept}")
    red.hankel_singular_values = hsv
    red.error_bound = error_bound(hsv, n_unstable, kept)
    red.order = kept
    red.full_order = sys.nstates
    red.n_unstable = n_unstable
    return red

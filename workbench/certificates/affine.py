"""The pieces of a certificate over θ = 1/V (s/m) and vehicle parameters: speed intervals,
parameter boxes, one balancing similarity and time scale for a set of vertex matrices, and
the multi-affine interpolation whose error :func:`multiaffine_error` measures.

The closed loop's first-order matrix is affine in θ (see :mod:`workbench.closedloop`);
along a vehicle parameter p (creep coefficient f, a stiffness, a mass, …) the second-order
matrices are affine, and A is multi-affine in (θ, p) when p does not enter M.  Nothing here
assumes these structures: :func:`multiaffine_error` measures them.
"""
from __future__ import annotations

import itertools
import math
from collections.abc import Mapping

import numpy as np

from plants import ModelError
from plants.numerics.balancing import balance_matrix
from plants.params import field_names, field_units
from plants.units import speed_to_si, to_si



def speed_interval(speed_range, name: str = "speed_range") -> tuple[float, float]:
    """(V_lo, V_hi) in m/s from two numbers (m/s) or quantity strings ('600 ft/s').

    Raises :class:`plants.ModelError` unless 0 < V_lo < V_hi < ∞.
    """
    try:
        lo, hi = speed_range
    except (TypeError, ValueError):
        raise ModelError(f"{name} = {speed_range!r}: expected two speeds (V_lo, V_hi), m/s or "
                         "quantity strings") from None
    lo, hi = speed_to_si(lo), speed_to_si(hi)
    if not (math.isfinite(lo) and math.isfinite(hi) and 0 < lo < hi):
        raise ModelError(f"{name} = {speed_range!r}: expected finite speeds 0 < V_lo < V_hi "
                         f"(got {lo!r} and {hi!r} m/s)")
    return lo, hi


def parameter_values(changes: Mapping, name: str) -> dict:
    """VehicleParams field → SI value (numbers in SI or quantity strings); unknown names are
    errors naming the valid ones."""
    units = field_units()
    out = {}
    for key, value in changes.items():
        if key not in units or key == "delta_R":
            raise ModelError(f"{name}: unknown parameter {key!r}; valid names are "
                             f"{[k for k in field_names() if k != 'delta_R']}")
        out[key] = to_si(value, units[key], f"{name}[{key!r}]")
    return out


def balancing(matrices) -> tuple[np.ndarray, float]:
    """A diagonal similarity and a time scale for a set of first-order matrices.

    The state scale ``s`` is LAPACK's balancing (``gebal`` through
    :func:`scipy.linalg.matrix_balance`, no permutation) of Σ|A_i|, so one similarity
    T = diag(s) serves every vertex; the time scale ``w0`` (1/s) is the power of two
    nearest to the largest ‖T⁻¹A_iT‖₂.  Both are powers of two, so Â = T⁻¹AT/w0 is
    formed without rounding.
    """
    A = np.asarray(matrices, dtype=float)
    s = balance_matrix(np.abs(A).sum(axis=0))
    norm = max(np.linalg.norm(a, 2) for a in scaled(A, s, 1.0))
    w0 = 2.0 ** round(math.log2(norm)) if norm > 0 else 1.0
    return s, w0


def scaled(A, s, w0):
    """Â = T⁻¹ A T / w0 with T = diag(s) (batched over leading dimensions)."""
    return np.asarray(A) / s[:, None] * s[None, :] / w0


def corner_weights(u) -> np.ndarray:
    """Multilinear interpolation weights of points ``u`` (N, k) in the unit box over its
    2**k corners in ``itertools.product((0, 1), repeat=k)`` order: shape (N, 2**k)."""
    u = np.atleast_2d(np.asarray(u, dtype=float))
    k = u.shape[1]
    corners = np.array(list(itertools.product((0, 1), repeat=k)), dtype=float).reshape(-1, k)
    return np.prod(np.where(corners[None] == 1, u[:, None, :], 1.0 - u[:, None, :]), axis=-1)


def multiaffine_error(values_at_corners, points_u, values_at_points) -> np.ndarray:
    """Relative distance of ``values_at_points`` (N, n, n) from the multilinear interpolation
    of ``values_at_corners`` (2**k, n, n) at ``points_u`` (N, k), each relative to the
    largest 2-norm among the corners: 0 (to round-off) iff the map is multi-affine there."""
    W = corner_weights(points_u)
    interp = np.einsum("pc,cij->pij", W, values_at_corners)
    ref = max(np.linalg.norm(a, 2) for a in values_at_corners)
    return np.linalg.norm(values_at_points - interp, ord=2, axis=(-2, -1)) / ref

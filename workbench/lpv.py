"""The closed loop as a function of θ = 1/V (s/m) and of vehicle parameters.

With the rail delays in the input path only, the closed-loop poles of vehicle +
controller are the eigenvalues of the first-order matrix A of the closed second-order
model, and M, K constant with C = C0 + C1/V make A affine in θ = 1/V.  A fixed controller
closed by :func:`plants.feedback.close` keeps that (its rows carry no speed terms); a
controller scheduled affinely in θ keeps it too as long as it reads no acceleration
sensor.  Along a vehicle parameter p (creep coefficient f, a stiffness, a mass, …) the
second-order matrices are affine, and A is multi-affine in (θ, p) when p does not enter
M.  Nothing here assumes these structures: :func:`multiaffine_error` measures them.

The controller is hardware: a relative-steering law given as ``eps`` in the family is
frozen into its gains D1…D6 at the family's nominal parameters, so a changed creep
coefficient does not re-tune it (:func:`frozen_family`).
"""
from __future__ import annotations

import itertools
import math
from collections.abc import Mapping

import numpy as np
import scipy.linalg as sl

from plants import ModelError
from plants.params import field_names, field_units
from plants.realization import system_matrix
from plants.units import speed_to_si, to_si

from .family import as_model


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


def frozen_family(family) -> dict:
    """``family`` as a mapping with a relative-steering ``eps`` replaced by its gains at the
    family's nominal parameters (the law is hardware: it does not follow a changed f)."""
    if not isinstance(family, Mapping):
        raise ModelError(f"family: expected a mapping of plants.build arguments (params, carbody, "
                         f"truck, …), got {type(family).__name__}")
    fam = dict(family)
    if "eps" in fam:
        if fam.get("gains") is not None:
            raise ModelError("family: give either 'eps' (relative steering) or 'gains', not both")
        from controllers import relative_steering
        fam["gains"] = relative_steering(fam["params"], fam.pop("eps"))
    return fam


def with_controller(family, controller):
    """The family with ``controller`` (None: the family's own gains/controller) and whether
    it is scheduled on the speed (a :class:`controllers.design.ScheduledController`)."""
    fam = frozen_family(family)
    if controller is None:
        inner = getattr(fam.get("controller"), "controller", fam.get("controller"))
        if getattr(inner, "scheduled", False):            # a scheduled design held by the family
            fam.pop("controller")
            return fam, inner
        return fam, None
    if fam.get("controller") is not None:
        raise ModelError("controller: the family already has a 'controller'; give one or the other")
    inner = getattr(controller, "controller", controller)
    if getattr(inner, "scheduled", False):
        return fam, inner
    from controllers import as_controller
    fam["controller"] = as_controller(controller)
    return fam, None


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


def closed_model(family, scheduled=None, *, speed=None, params=None):
    """The closed second-order model of a frozen family (see :func:`with_controller`) with
    parameter ``params`` (field → SI value) changed; a scheduled controller is taken at
    ``speed`` (m/s)."""
    fam = dict(family)
    if params:
        fam["params"] = fam["params"].replace(**params)
    if scheduled is not None:
        fam["controller"] = scheduled(speed)
    return as_model(fam)


def closed_loop_matrices(family, scheduled, speeds, params=None) -> np.ndarray:
    """A(V) of the closed loop (1/s) for each speed (m/s), block order [q, q̇_inertial]:
    one batched call for a fixed controller, one closure per speed for a scheduled one."""
    speeds = np.atleast_1d(np.asarray(speeds, dtype=float))
    if scheduled is None:
        return system_matrix(closed_model(family, params=params), speeds)
    return np.stack([system_matrix(closed_model(family, scheduled, speed=v, params=params), v)
                     for v in speeds])


def state_names(model) -> tuple:
    """Names of the states of :func:`plants.realization.system_matrix` (block order)."""
    return tuple(model.dofs) + tuple(v for v, m in zip(model.velocity_names, model.massless) if not m)


def balancing(matrices) -> tuple[np.ndarray, float]:
    """A diagonal similarity and a time scale for a set of first-order matrices.

    The state scale ``s`` is LAPACK's balancing (``gebal`` through
    :func:`scipy.linalg.matrix_balance`, no permutation) of Σ|A_i|, so one similarity
    T = diag(s) serves every vertex; the time scale ``w0`` (1/s) is the power of two
    nearest to the largest ‖T⁻¹A_iT‖₂.  Both are powers of two, so Â = T⁻¹AT/w0 is
    formed without rounding.
    """
    A = np.asarray(matrices, dtype=float)
    _, (s, _) = sl.matrix_balance(np.abs(A).sum(axis=0), permute=False, separate=True)
    s = np.asarray(s, dtype=float)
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

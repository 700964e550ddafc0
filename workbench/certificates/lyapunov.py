"""Vertex LMIs for a pole region over a box of first-order matrices, and their re-check
in numpy.

Region (Chilali & Gahinet 1996, in the form AᵀP + PA, whose eigenvalues are A's):

* decay rate α (1/s in SI; α̂ = α/w0 in scaled time): L_α(A, P) = AᵀP + PA + 2α̂P ≺ 0
  puts every pole in Re λ < −α;
* damping cone ζ (half-angle ϑ = arccos ζ about the negative real axis):
  L_ζ(A, P) = [[sinϑ·(AᵀP + PA), cosϑ·(AᵀP − PA)], [cosϑ·(PA − AᵀP), sinϑ·(AᵀP + PA)]] ≺ 0
  puts every pole at a damping ratio > ζ.

Both are bilinear in (A, P) plus a part linear in P.  The box: s ∈ [0, 1] along θ and
parameters p in a box, A(s, p) multi-affine; vertices are (θ end v ∈ {0, 1}) × (parameter
corner c), laid out as arrays of shape (2, n_corners, n, n).  P depends on s only:
P(s) = P_0 + s·ΔP (ΔP = 0 for a common P).

For fixed p, each L is quadratic in s with leading coefficient L₂(p) = L^bil(ΔA(p), ΔP),
ΔA(p) = A(1, p) − A(0, p), and exactly

    L(s, p) = (1 − s)·L(0, p) + s·L(1, p) − s(1 − s)·L₂(p);

for fixed s, L and L₂ are multi-affine in p, i.e. convex combinations of their corner
values.  So L ≺ 0 at every vertex and L₂ ⪰ 0 at every parameter corner (multi-convexity;
Gahinet, Apkarian & Chilali 1996) give L ≺ 0 on the whole box, and the re-check uses the
quantitative form λmax L ≤ max_vertices λmax L + max_c max(0, −λmin L₂(c))/4.  With a
common P, L₂ = 0.
"""
from __future__ import annotations

import math
import time
import warnings

import numpy as np

from plants import ModelError

#: Upper bound κ on P in scaled coordinates (I ⪯ P ⪯ κI): keeps the solve bounded; a
#: Lyapunov matrix that needs a condition number above 1e4 after balancing is not
#: found (1e4 gave larger re-checked margins and "optimal" rather than "optimal_inaccurate"
#: from CLARABEL on the thesis vehicles than 1e6 or 1e8).
P_BOUND = 1e4


def require_solver(solver: str) -> None:
    """Raise :class:`plants.ModelError` unless cvxpy and the named back-end are installed."""
    try:
        import cvxpy as cp
    except ImportError:  # pragma: no cover - cvxpy is a dependency
        raise ModelError("solver: cvxpy is not installed (pip install cvxpy)") from None
    if solver not in cp.installed_solvers():
        raise ModelError(f"solver = {solver!r}: not an installed cvxpy solver; installed: "
                         f"{cp.installed_solvers()}")


def _cone_coefficients(zeta):
    """(sin ϑ, cos ϑ) of the damping cone with ζ = cos ϑ."""
    return math.sqrt(max(0.0, 1.0 - zeta * zeta)), float(zeta)


def blocks(A, P, alpha_hat, zeta, bmat, T=lambda X: X.T):
    """{'lyapunov': L_α, 'cone': L_ζ (if ``zeta`` is not None)} for matrices or cvxpy
    expressions (``bmat`` = np.block or cp.bmat)."""
    AtP = T(A) @ P
    PA = P @ A
    out = {"lyapunov": AtP + PA + 2.0 * alpha_hat * P}
    if zeta is not None:
        s, c = _cone_coefficients(zeta)
        out["cone"] = bmat([[s * (AtP + PA), c * (AtP - PA)], [c * (PA - AtP), s * (AtP + PA)]])
    return out


def scales(A, P, alpha_hat, zeta) -> dict:
    """Upper bounds of the norms of the terms forming each LMI matrix (what float64 rounding
    is relative to): 2‖A‖‖P‖ + 2α̂‖P‖ and 2(sinϑ + cosϑ)‖A‖‖P‖ (batched)."""
    a, p = (np.linalg.norm(X, 2, axis=(-2, -1)) for X in (A, P))
    out = {"lyapunov": 2.0 * a * p + 2.0 * abs(alpha_hat) * p}
    if zeta is not None:
        s, c = _cone_coefficients(zeta)
        out["cone"] = 2.0 * (s + c) * a * p
    return out


def _sym(X):
    return 0.5 * (X + (np.swapaxes(X, -1, -2) if isinstance(X, np.ndarray) else X.T))


def _np_blocks(A, P, alpha_hat, zeta):
    return blocks(A, P, alpha_hat, zeta, np.block, T=lambda X: np.swapaxes(X, -1, -2))


def solve(A_vertices, alpha_hat, zeta, form: str, solver: str, *, multiconvexity: bool = True,
          p_bound: float = P_BOUND) -> dict:
    """Solve the vertex LMIs in scaled coordinates.

    ``A_vertices``: shape (2, n_corners, n, n) — θ end × parameter corner (module
    docstring).  Variables: P_0, P_1 (one common P for ``form='common'``) and a scalar t;
    minimise t subject to I ⪯ P_v ⪯ κI (κ = ``p_bound``), L(A_vc, P_v) ⪯ tI at every
    vertex and, for the affine form, L₂(ΔA_c, ΔP) ⪰ 0 at every corner c for each region.
    t < 0 is strict feasibility; maximising the margin keeps P off the boundary where the
    solver's tolerances (≈1e-8) live.

    ``multiconvexity=False`` drops L₂ ⪰ 0 — never for a certificate, only to show that the
    re-check (:func:`vertex_margins`, :func:`grid_margins`) catches its absence.

    Returns dict(P (2, n, n) symmetrised, t, status, solve_time_s).
    """
    import cvxpy as cp
    A_vertices = np.asarray(A_vertices, dtype=float)
    n = A_vertices.shape[-1]
    I = np.eye(n)
    if form == "common":
        distinct = [cp.Variable((n, n), symmetric=True)]
        Ps = distinct * 2
    elif form == "affine":
        distinct = [cp.Variable((n, n), symmetric=True) for _ in range(2)]
        Ps = distinct
    else:
        raise ModelError(f"lyapunov form {form!r}: expected 'common' or 'affine'")
    t = cp.Variable()
    cons = []
    for P in distinct:
        cons += [P >> I, P << p_bound * I]
    for v in range(2):
        for A in A_vertices[v]:
            for L in blocks(A, Ps[v], alpha_hat, zeta, cp.bmat).values():
                cons.append(_sym(L) << t * np.eye(L.shape[0]))
    if form == "affine" and multiconvexity:
        dP = Ps[1] - Ps[0]
        for dA in A_vertices[1] - A_vertices[0]:
            for L2 in blocks(dA, dP, 0.0, zeta, cp.bmat).values():
                cons.append(_sym(L2) >> 0)
    prob = cp.Problem(cp.Minimize(t), cons)
    start = time.perf_counter()
    try:
        with warnings.catch_warnings():      # "solution may be inaccurate": the status says it,
            warnings.simplefilter("ignore")  # and the numpy re-check decides
            prob.solve(solver=solver)
        status = prob.status
    except cp.error.SolverError as exc:
        status = f"solver_error: {exc}"
    elapsed = time.perf_counter() - start
    ok = status in ("optimal", "optimal_inaccurate") and distinct[0].value is not None
    Pv = np.stack([_sym(np.asarray(P.value, float)) for P in Ps]) if ok else None
    return {"P": Pv, "t": float(t.value) if ok else math.nan, "status": status, "solve_time_s": elapsed}


def vertex_margins(A_vertices, P, alpha_hat, zeta, form) -> dict:
    """Relative margins of a solved certificate, recomputed in numpy (positive = holds).

    Keys (v: θ end 0/1, c: parameter corner):

    * ``P@v``: λmin(P_v)/‖P_v‖₂ (``P`` alone for a common P);
    * ``<region>@v,c``: −λmax(L(A_vc, P_v))/scale (scale: :func:`scales`);
    * affine form: ``multiconvexity:<region>@c`` = λmin(L₂(ΔA_c, ΔP))/scale (the LMI asks
      ≥ 0; it may be 0) and ``bound:<region>`` = −[max λmax L + max_c max(0, −λmin L₂)/4]
      divided by the largest vertex scale: the exact bound over the whole box.
    """
    A_vertices = np.asarray(A_vertices, dtype=float)
    out, worst = {}, {}
    for v in range(2) if form == "affine" else range(1):
        ev = np.linalg.eigvalsh(P[v])
        out["P" if form == "common" else f"P@{v}"] = float(ev[0] / max(abs(ev[-1]), abs(ev[0])))
    for v in range(2):
        for c, A in enumerate(A_vertices[v]):
            sc = scales(A, P[v], alpha_hat, zeta)
            for name, L in _np_blocks(A, P[v], alpha_hat, zeta).items():
                lmax = float(np.linalg.eigvalsh(_sym(L))[-1])
                out[f"{name}@{v},{c}"] = -lmax / sc[name]
                w = worst.setdefault(name, [-math.inf, 0.0, 0.0])
                w[0], w[1] = max(w[0], lmax), max(w[1], sc[name])
    if form == "affine":
        dP = P[1] - P[0]
        for c, dA in enumerate(A_vertices[1] - A_vertices[0]):
            sc2 = scales(dA, dP, 0.0, zeta)
            for name, L2 in _np_blocks(dA, dP, 0.0, zeta).items():
                lmin = float(np.linalg.eigvalsh(_sym(L2))[0])
                out[f"multiconvexity:{name}@{c}"] = lmin / sc2[name] if sc2[name] > 0 else 0.0
                worst[name][2] = max(worst[name][2], -lmin)
        for name, (lmax, sc, neg) in worst.items():
            out[f"bound:{name}"] = -(lmax + neg / 4.0) / sc
    return out


def grid_margins(A_grid, P_grid, alpha_hat, zeta) -> dict:
    """min over grid points of −λmax(L)/scale for each region, with the true closed-loop
    matrices ``A_grid`` (N, n, n) and the certificate's P at each point ``P_grid``."""
    sc = scales(A_grid, P_grid, alpha_hat, zeta)
    return {f"grid:{name}": float(np.min(-np.linalg.eigvalsh(_sym(L))[:, -1] / sc[name]))
            for name, L in _np_blocks(A_grid, P_grid, alpha_hat, zeta).items()}

"""A Lyapunov matrix piecewise affine in θ = 1/V from Lyapunov equations: a stability
certificate over a speed interval that needs no SDP solver.

Along the θ segment (coordinate s ∈ [0, 1], A(s) affine) pick breakpoints
0 = s_0 < s_1 < … < s_N = 1 and at each the Lyapunov solution P_k of

    (A_k + α̂I)ᵀP_k + P_k(A_k + α̂I) = −I     (A_k = A(s_k) Hurwitz with margin α̂),

so the decay LMI L(A_k, P_k) = A_kᵀP_k + P_kA_k + 2α̂P_k = −I at every breakpoint.  On a
piece [s_k, s_{k+1}] take P affine between P_k and P_{k+1}; with t the piece's own
coordinate, exactly (the identity of :mod:`workbench.lyapunov`)

    L(t) = (1 − t)·L(A_k, P_k) + t·L(A_{k+1}, P_{k+1}) − t(1 − t)·L₂,
    L₂ = ΔAᵀΔP + ΔPΔA,

so λmax L(t) ≤ max(λmax L_k, λmax L_{k+1}) + max(0, −λmin L₂)/4 for every t; P(t) ≻ 0
because P_k, P_{k+1} ≻ 0.  ΔA and ΔP shrink with the piece, L₂ with its square, so
bisecting the pieces whose bound fails ends with every bound negative whenever A(s) is
Hurwitz on the closed segment (P_k depends smoothly on s).  The re-check is the same
numpy recomputation as for the SDP forms: the bound (λmax of matrices formed from the
stored A_k, P_k), relative to the rounding scale 2‖A‖‖P‖, must exceed the threshold.

What it proves is stability at every constant speed of the interval (as the affine form);
it does not bound the damping cone (the cone LMI is not a Lyapunov equation).
"""
from __future__ import annotations

import time

import numpy as np
import scipy.linalg as sl

from workbench.certificates import lyapunov as lmi

#: Most pieces tried before giving up (each costs one closed-loop matrix and one Lyapunov
#: solve: ≈ 10 ms for the 44-state RPB with a scheduled controller).
MAX_PIECES = 4096


def _lyapunov(A, alpha_hat):
    """P with (A + α̂I)ᵀP + P(A + α̂I) = −I, symmetrised; None unless positive definite."""
    n = A.shape[0]
    Aa = A + alpha_hat * np.eye(n)
    try:
        P = sl.solve_continuous_lyapunov(Aa.T, -np.eye(n))
    except (np.linalg.LinAlgError, ValueError):
        return None
    P = 0.5 * (P + P.T)
    return P if np.all(np.isfinite(P)) and np.linalg.eigvalsh(P)[0] > 0 else None


def _vertex(A, P, alpha_hat):
    """(λmax L(A, P), its scale 2‖A‖‖P‖ + 2α̂‖P‖, λmin P / ‖P‖) recomputed in numpy."""
    L = lmi.blocks(A, P, alpha_hat, None, np.block)["lyapunov"]
    ev = np.linalg.eigvalsh(P)
    return (float(np.linalg.eigvalsh(0.5 * (L + L.T))[-1]), float(lmi.scales(A, P, alpha_hat, None)["lyapunov"]),
            float(ev[0] / ev[-1]))


def _piece_margin(a, b):
    """Relative margin of the bound over one piece from its two vertex records."""
    L2 = lmi.blocks(b["A"] - a["A"], b["P"] - a["P"], 0.0, None, np.block)["lyapunov"]
    neg = max(0.0, -float(np.linalg.eigvalsh(0.5 * (L2 + L2.T))[0]))
    return -(max(a["lmax"], b["lmax"]) + neg / 4.0) / max(a["scale"], b["scale"])


def solve(A_at, alpha_hat, threshold, *, max_pieces=MAX_PIECES) -> dict:
    """Bisect [0, 1] until the bound of every piece exceeds ``threshold``.

    ``A_at(s)``: scaled closed-loop matrices (N, n, n) at points s (N,) of the θ segment
    (0: θ = 1/V_hi, 1: θ = 1/V_lo).  Returns dict(s breakpoints (N+1,), P (N+1, n, n),
    margins {'P', 'lyapunov@breakpoints', 'bound:lyapunov'}, worst_piece (s_a, s_b),
    status, solve_time_s, pieces); P is None when a breakpoint is not Hurwitz (with
    margin α̂) or the pieces ran out (status says which).
    """
    start = time.perf_counter()
    rec, passed = {}, {}                   # breakpoint records; (s_a, s_b) -> margin of a piece that held

    def add(points):
        points = [s for s in points if s not in rec]
        if not points:
            return None
        for s, A in zip(points, A_at(np.asarray(points, float))):
            P = _lyapunov(A, alpha_hat)
            if P is None:
                return s
            lmax, scale, pmin = _vertex(A, P, alpha_hat)
            rec[s] = {"A": A, "P": P, "lmax": lmax, "scale": scale, "pmin": pmin}
        return None

    def out(status, ok, worst=None):
        s = sorted(rec)
        res = {"status": status, "solve_time_s": time.perf_counter() - start, "pieces": len(s) - 1,
               "s": np.array(s), "P": np.stack([rec[x]["P"] for x in s]) if ok else None,
               "worst_piece": worst, "margins": {}}
        if ok:
            worst_piece = min(passed, key=passed.get)
            res["worst_piece"] = worst_piece
            res["margins"] = {"P": min(rec[x]["pmin"] for x in s),
                              "lyapunov@breakpoints": min(-rec[x]["lmax"] / rec[x]["scale"] for x in s),
                              "bound:lyapunov": float(passed[worst_piece])}
        return res

    bad = add([0.0, 1.0])
    todo = [(0.0, 1.0)]
    while bad is None:
        fails = []
        for a, b in todo:
            m = _piece_margin(rec[a], rec[b])
            if m >= threshold:
                passed[(a, b)] = m
            else:
                fails.append((a, b))
        if not fails:
            return out(f"every piece's bound ≥ {threshold:.0e}", True)
        if len(rec) + len(fails) - 1 > max_pieces:
            a, b = min(fails, key=lambda p: p[1] - p[0])
            return out(f"no bound ≥ {threshold:.0e} within {max_pieces} pieces", False, (a, b))
        mids = [0.5 * (a + b) for a, b in fails]
        bad = add(mids)
        todo = [p for (a, b), m in zip(fails, mids) for p in ((a, m), (m, b))]
    return out("a breakpoint is not Hurwitz with the decay rate asked", False, (bad, bad))


def at_points(res, u) -> np.ndarray:
    """P(s) of the solved pieces at points ``u`` (N,) of [0, 1] (affine within each piece)."""
    s, P = res["s"], res["P"]
    j = np.clip(np.searchsorted(s, u, side="right") - 1, 0, len(s) - 2)
    t = ((u - s[j]) / (s[j + 1] - s[j]))[:, None, None]
    return (1.0 - t) * P[j] + t * P[j + 1]


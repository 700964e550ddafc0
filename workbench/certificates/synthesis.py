"""The LPV synthesis's own certificate, re-checked on the workbench's closed loop."""
from __future__ import annotations

import numpy as np

from plants import ModelError

from workbench.closedloop import closed_loop


def synthesis_certificate(family, design, *, threshold=1e-9, n_grid=200) -> dict:
    """Re-check the LPV synthesis's common Lyapunov matrix on the workbench's own closed
    loop (the vehicle model with the implemented controller closed by plants.feedback) at
    both vertices of θ = 1/V, and on a dense θ grid.  Affine A(θ) and one P: negative at the
    vertices means negative at every speed between (the LMI is affine in A).  Relative
    margins −λmax(AᵀP + PA)/‖AᵀP + PA‖ and λmin(P)/‖P‖ must exceed ``threshold``, in the
    synthesis's scaled coordinates A_s = D⁻¹AD (a similarity: the verdict is the same in SI,
    where P_SI = D⁻¹P_sD⁻¹ is merely worse conditioned)."""
    loop = closed_loop({k: v for k, v in dict(family).items() if k != "controller"}, design)
    lyap = design.info.get("lyapunov")
    if design.info.get("trim", 1.0) != 1.0:
        raise ModelError(f"this scheduled design is trimmed (output × {design.info['trim']:g}): the synthesis's "
                         "Lyapunov matrix is for the untrimmed controller; certify it with workbench.certify")
    if lyap is None:
        raise ModelError("this scheduled design carries no synthesis Lyapunov matrix")
    P = np.asarray(lyap["P_scaled"], float)
    dsc = np.asarray(lyap["scale"], float)
    lo, hi = loop.speed_range_m_s
    names = list(loop.state_names(lo))
    try:
        perm = [lyap["states"].index(x) for x in names]
    except ValueError as exc:
        raise ModelError(f"the closed loop's states do not match the synthesis's ({exc})") from None
    Pm = P[np.ix_(perm, perm)]
    d = dsc[perm]                                 # the synthesis's scaling: A_s = D⁻¹ A D
    ev = np.linalg.eigvalsh(Pm)
    out = {"P": float(ev[0] / ev[-1])}
    V = np.concatenate([[hi, lo], np.geomspace(lo, hi, n_grid)])
    A = loop.system_matrices(V)
    worst = -np.inf
    for k, (v, Ak) in enumerate(zip(V, A)):
        As = Ak * (1 / d)[:, None] * d[None, :]
        L = As.T @ Pm + Pm @ As
        m = float(-np.linalg.eigvalsh(0.5 * (L + L.T)).max() / np.abs(L).max())
        if k < 2:
            out[f"lyapunov@{'V_hi' if k == 0 else 'V_lo'}"] = m
        else:
            worst = max(worst, -m)
    out["grid:lyapunov"] = -worst
    ok = all(m > threshold for m in out.values())
    return {"certified": bool(ok), "lyapunov": "common (from the LPV synthesis)", "margins": out,
            "threshold": threshold, "speed_range_m_s": [lo, hi], "cond_P": float(ev[-1] / ev[0]),
            "text": (f"{'certified' if ok else 'NOT certified'} over {lo:.4g}–{hi:.4g} m/s by the synthesis's "
                     f"common Lyapunov matrix, re-checked on the vehicle model: smallest margin "
                     f"{min(out.values()):.3g} (threshold {threshold:.0e}), cond(P) {ev[-1] / ev[0]:.3g}")}

"""The certificates section: every design's closed-loop stability over the certification
range proved by vertex LMIs in θ = 1/V (re-checked in numpy and on a dense eigenvalue
grid, :func:`workbench.certify`), the largest certified damping for the whole-range
designs, and a Monte-Carlo robustness check of those over parameter spreads."""
from __future__ import annotations

from plants import ModelError
from plants.units import FT, MPH

from workbench.certificates.certified_bound import largest_certified
from workbench.certificates.certify import certify
from workbench.certificates.robustness import robustness
from workbench.certificates.synthesis import synthesis_certificate
from workbench.app.report.markdown import fmt, table

#: Illustrative parameter spreads for the robustness check (not data): creep ±50 %,
#: conicity ±50 % around the design value, masses and inertias ±10 %, K_b and B_c ±20 %.
SPREAD = {"f": (0.5, 1.5), "alpha": (0.5, 1.5), "m_b": (0.9, 1.1), "m_c": (0.9, 1.1), "I_b": (0.9, 1.1),
          "I_c": (0.9, 1.1), "K_b": (0.8, 1.2), "B_c": (0.8, 1.2)}
WHOLE_RANGE = ("fixed", "scheduled", "steering")


def _spread(p):
    return {k: (a * getattr(p, k), b * getattr(p, k)) for k, (a, b) in SPREAD.items() if getattr(p, k) > 0}


def design_certificates(d, speed_range):
    """A design's certificates over ``speed_range``: (:func:`workbench.certify`'s
    Certificate, or None with the reason it could not be attempted, and for a scheduled
    design the synthesis's own Lyapunov matrix re-checked on the vehicle model, else None).
    The one path of the report and of ``railwb design``."""
    try:
        cert, why = certify(d.family, speed_range=speed_range), None
    except ModelError as exc:          # e.g. a schedule narrower than the range: not affine there
        cert, why = None, str(exc)
    own = (synthesis_certificate(d.family, d.synthesis)      # (a trimmed controller has none)
           if d.synthesis is not None and d.synthesis.method == "scheduled"
           and d.synthesis.info.get("trim", 1.0) == 1.0 else None)
    return cert, why, own


def certificates(study) -> list:
    """(design name, Certificate, CertifiedBound or None, RobustnessResult or None) per design."""
    lo, hi = study.certify_range
    out = []
    for d in study.designs:
        if d.bound:
            continue
        cert, why, own = design_certificates(d, (lo, hi))
        if cert is None:
            raise ModelError(f"design {d.name!r}: no certificate over the certification range: {why}")
        whole = d.synthesis is not None and d.synthesis.method in WHOLE_RANGE
        bound = rob = None
        if whole:
            bound = largest_certified(d.family, speed_range=(lo, hi), quantity="damping", steps=6, base=cert)
            rob = robustness(d.family, speeds=list(study.speeds), spread=_spread(d.family["params"]),
                             n_samples=study.robustness_samples, seed=0)
        out.append((d.name, cert, bound, rob, own))
    return out


def certificates_md(items, study) -> list:
    lo, hi = study.certify_range
    md = ["## Certificates of stability over the speed range", "",
          f"Closed-loop stability for every speed in {fmt(lo)}–{fmt(hi)} m/s ({fmt(lo / FT)}–{fmt(hi / FT)} ft/s), "
          "by Lyapunov LMIs at the two vertices θ = 1/V_hi, 1/V_lo (common P, else P(θ) affine with "
          "multi-convexity; CLARABEL via cvxpy, states balanced first; where the SDP fails, P(θ) piecewise "
          "affine from Lyapunov equations at bisected breakpoints, each piece's exact bound checked), "
          "every LMI re-checked in numpy "
          "(smallest eigenvalue margin, threshold 1e-9 relative) and the closed loop checked on a dense "
          "eigenvalue grid. 'NOT certified' says why.", ""]
    trims = {d.name: d.synthesis.info.get("trim", 1.0) for d in study.designs
             if d.synthesis is not None and d.synthesis.method == "scheduled"}
    rows = []
    for name, c, b, _, own in items:
        g = c.grid
        yes = c.certified or (own is not None and own["certified"])
        form = c.lyapunov if c.certified else (own["lyapunov"] if own is not None and own["certified"] else c.lyapunov)
        margin = c.min_margin if c.certified or own is None else min(own["margins"].values())
        rows.append([name, "**yes**" if yes else "no", form, fmt(margin, 3),
                     fmt(g["max_real_pole_1_s"], 4), fmt(g["min_damping"], 3),
                     "—" if b is None else fmt(b.value, 3)])
    md.append(table(["design", "certified", "Lyapunov form", "smallest re-checked margin",
                     "grid max Re λ [1/s]", "grid min ζ", "largest certified ζ"], rows))
    md.append("")
    for name, c, b, _, own in items:
        trim = trims.get(name, 1.0)
        md.append(f"- {name}: {c.text()}" + ("" if b is None else f" {b.text()}")
                  + ("" if own is None else f" Synthesis certificate: {own['text']}.")
                  + ("" if trim == 1.0 else f" No synthesis certificate: the implemented law is the synthesised "
                     f"one with its output × {trim:g}, and the synthesis's Lyapunov matrix is for the untrimmed law."))
    md.append("")
    robust = [(n, r) for n, _, _, r, _ in items if r is not None]
    if robust:
        md += ["### Robustness over parameter spreads (Monte Carlo)", "",
               f"{study.robustness_samples:,} samples per speed (seed 0), batched eigenvalues; illustrative "
               "spreads (not data): " + ", ".join(f"{k} ×{a:g}–{b:g}" for k, (a, b) in SPREAD.items()) + ".", ""]
        rows = []
        for n, r in robust:
            for V, fr, w in zip(r.speeds_m_s, r.fraction_stable, r.worst):
                rows.append([n, fmt(V / MPH, 3), fmt(100 * fr, 4), fmt(w["max_real_1_s"], 4),
                             ", ".join(f"{k} {fmt(v, 4)}" for k, v in w["params"].items())])
        md.append(table(["design", "V [mph]", "stable [%]", "worst max Re λ [1/s]", "worst sample (SI)"], rows))
        md.append("")
    return md

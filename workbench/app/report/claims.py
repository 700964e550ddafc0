"""The thesis's stated claims (THESIS_NOTES §3), each computed by the workbench.

Each claim function returns ``(numbers, workbench_text, verdict)``; ``numbers`` is a
flat dict of floats that the replication test recomputes and compares with the
committed report.  Verdicts: 'reproduced', 'reproduced within the chart-reading
tolerance', or 'differs' (with the reason in the text).
"""
from __future__ import annotations

import numpy as np
from scipy.optimize import brentq

import controllers
import plants
from plants.units import FT, INCH, MPH

from workbench.analysis.curving import closed_form_lmo, steady_curving
from workbench.closedloop import as_model
from workbench.analysis.power import control_power
from workbench.analysis.ride import acceleration_psd
from workbench.analysis.stability import critical_speeds, spectral_abscissa
from workbench.analysis.tracking import rms_tracking_error

SLUG_IN2 = 14.593902937206364 * INCH**2
OK, CHART, DIFF = "reproduced", "reproduced within the chart-reading tolerance", "differs"


def _within(x, target, rel):
    return abs(x - target) <= rel * abs(target)


def _vc(fam, hi=1000 * FT, step=0.25):
    return critical_speeds(fam, (0.3, hi), grid_step=step)


def claim_1(p):
    v = _vc(dict(params=p)).first_loss / FT
    return {"vc_ft_s": v}, f"{v:.1f} ft/s", OK if _within(v, 294, 0.02) else DIFF


def claim_2(p):
    cs = _vc(dict(params=p, carbody="rpb"))
    v = cs.first_loss / FT
    lab = cs.crossings[0].mode.label
    txt = f"{v:.1f} ft/s; eigenvector at V_c labelled '{lab}' (energy split)"
    return {"vc_ft_s": v}, txt, (OK if _within(v, 280, 0.03) else DIFF)


def claim_3(p):
    r = plants.thesis_riw_baseline()
    V = np.linspace(1 * FT, 1000 * FT, 2000)
    a = [float(spectral_abscissa(as_model(dict(params=r, carbody=c, truck="riw")), V).max()) for c in ("lmo", "rpb")]
    return ({"max_re_lmo": a[0], "max_re_rpb": a[1]},
            f"max Re λ over 1–1000 ft/s: LMO {a[0]:.4f}, RPB {a[1]:.4f} 1/s", OK if max(a) < 0 else DIFF)


def claim_4(p):
    asd = acceleration_psd(plants.build(p, speed=100 * MPH), np.logspace(-1, 2, 3000))
    f = float(asd.peak((0.3, 3.0))[0][0])
    return {"peak_hz": f}, f"{f:.3f} Hz", OK if 0.9 <= f <= 1.0 else DIFF


def claim_5(p):
    te = float(rms_tracking_error(dict(params=p), [100 * MPH]).rms_inch[0])
    return {"te_in": te}, f"{te:.4f} in", OK if _within(te, 0.14, 0.05) else DIFF


def claim_6(p):
    r = plants.thesis_riw_baseline()
    V = np.linspace(50, 300, 11) * MPH
    vals = []
    for KL in (1.0, 2.0):
        for Kb in (0.0, 1.0):
            fam = dict(params=r.replace(K_L=r.K_L * KL, K_b=r.K_b * Kb), truck="riw")
            vals.append(rms_tracking_error(fam, V).rms_inch)
    vals = np.concatenate(vals)
    lo, hi = float(vals.min()), float(vals.max())
    ok = 0.06 * 0.9 <= lo and hi <= 0.18 * 1.1
    return ({"te_min_in": lo, "te_max_in": hi},
            f"{lo:.3f}–{hi:.3f} in over 50–300 mph, K_L ×1/2, K_b ×0/1", OK if ok else DIFF)


def claim_7(p):
    V = 100 * MPH
    kh = p.k * p.h
    f = np.linspace(20, 60, 40000)
    a = acceleration_psd(plants.build(p, speed=V), f).psd[0]
    from scipy.signal import argrelmin
    mins = f[argrelmin(a)[0]]
    nodes = (2 * np.arange(1, 3) + 1) * V / (4 * kh)
    err = max(float(np.min(np.abs(mins - n)) / n) for n in nodes)
    return ({"node_hz": V / (4 * kh), "max_node_offset": err},
            f"V/(4kh) = {V / (4 * kh):.3f} Hz; ASD minima within {100 * err:.2f} % of 26.8 and 44.7 Hz",
            OK if _within(V / (4 * kh), 8.94, 5e-4) and err < 0.02 else DIFF)


def claim_8(p):
    from plants.realization import system_matrix
    g = controllers.relative_steering(p, (1.3, 0.7, 2.1))
    V = 100 * MPH
    c0 = np.poly(np.linalg.eigvals(system_matrix(plants.assemble(p), V))).real
    c1 = np.poly(np.linalg.eigvals(system_matrix(plants.assemble(p, gains=g), V))).real
    k = 4 * p.f / (p.m_b * p.I_b)
    want = c0.copy()
    want[4] += g["D1"] * k
    want[3] += g["D3"] * k
    want[2] += g["D5"] * k
    err = float(np.max(np.abs(c1 - want) / np.abs(want)))
    return {"max_rel_err": err}, f"max relative error {err:.1e}", OK if err < 1e-9 else DIFF


def claim_9(p):
    a = _vc(dict(params=p, eps=(1, 1, 0))).first_loss / FT
    b = _vc(dict(params=p, eps=(1, 1, 1)), hi=3000 * FT, step=1.0)
    c = _vc(dict(params=p, eps=(1, 0, 0))).first_loss / FT
    ok = _within(a, 600, 0.10) and not b.crossings and b.stable_at_start and c < 294
    return ({"vc_110_ft_s": a, "vc_100_ft_s": c, "n_crossings_111": float(len(b.crossings))},
            f"(1,1,0): {a:.1f} ft/s; (1,1,1): none to 3000 ft/s; (1,0,0): {c:.1f} ft/s", CHART if ok else DIFF)


def claim_10(p):
    out, txt, ok = {}, [], True
    for eps in [(1, 1, 0), (1, 1, 1)]:
        c = _vc(dict(params=p, carbody="rpb", eps=eps), hi=600 * FT, step=0.1).crossings
        lo, hi = c[0].speed_ft_s, c[1].speed_ft_s
        out[f"band_lo_{''.join(map(str, eps))}"], out[f"band_hi_{''.join(map(str, eps))}"] = lo, hi
        txt.append(f"{eps}: unstable {lo:.1f}–{hi:.1f} ft/s")
        ok &= lo < 100 * MPH / FT < hi and 200 < hi < 300
    fam = dict(params=p, carbody="rpb", eps=(1, 0, 0))
    stable = spectral_abscissa(as_model(fam), [100 * MPH])[0] < 0
    ok &= bool(stable)
    txt.append("(1,0,0) stable at 100 mph" if stable else "(1,0,0) UNSTABLE at 100 mph")
    return out, "; ".join(txt) + " (regain below the chart's ≈250 ft/s)", CHART if ok else DIFF


def claim_11(p):
    e = plants.thesis_example_vehicle()
    pa, ga = controllers.passive_asymmetric(e, 0.25, 0.5)
    cs = critical_speeds(dict(params=pa, gains=ga), (0.3, 300 * MPH))
    first = cs.first_loss
    return ({"n_crossings": float(len(cs.crossings))},
            "no stability change 0–300 mph" if first is None else f"loses stability at {first / MPH:.1f} mph",
            OK if first is None else DIFF)


def claim_12(p):
    out = {}
    for eps in [(1, 0, 0), (1, 1, 0), (1, 1, 1)]:
        out["hp_" + "".join(map(str, eps))] = float(control_power(dict(params=p, eps=eps), [100 * MPH]).hp[0])
    txt = ", ".join(f"ε=({','.join(k[3:])}): {v:.3f} hp" for k, v in out.items()) + " at 100 mph (0.3–30 Hz)"
    return out, txt, OK if max(out.values()) <= 0.6 else DIFF


def claim_13(p):
    r = plants.thesis_riw_baseline()
    y0 = steady_curving(dict(params=p), [0.01]).yR[""][0]
    lim = p.r_0 * p.h / p.alpha
    V = np.linspace(50, 200, 3001) * FT
    cross = float(V[np.argmax(closed_form_lmo(r, V, "riw")[0] > closed_form_lmo(p, V, "rc")[0])] / FT)
    thr = 4 * p.f / (1 + p.m_b / p.m_c)
    base = closed_form_lmo(p, 40.0, "rc")[0]
    up = closed_form_lmo(p, 40.0, "rc", 0.5 * thr, 0.5 * thr)[0] > base
    down = closed_form_lmo(p, 40.0, "rc", 1.5 * thr, 1.5 * thr)[0] < base
    ok = _within(y0, lim, 1e-6) and _within(cross, 110, 0.05) and up and down
    return ({"low_speed_ratio": float(y0 / lim), "riw_rc_crossing_ft_s": cross},
            f"V→0: y_b·R/(r_0h/α) = {y0 / lim:.6f}; RIW > RC above {cross:.1f} ft/s; "
            f"iff-threshold 4f/(1+ρ_m) = {thr:.4g} N confirmed on both sides", OK if ok else DIFF)


def claim_14(p):
    v = critical_speeds(dict(params=p.replace(f=1.448e6 * 4.4482216152605)), (1, 300)).first_loss / MPH
    return {"vc_mph": v}, f"{v:.1f} mph", OK if _within(v, 250, 0.05) else DIFF


def claim_15(p):
    q = p.replace(alpha=0.05)
    g = lambda Kb: (critical_speeds(dict(params=q.replace(K_b=Kb)), (1, 250 * MPH)).first_loss
                    or 250 * MPH) - 200 * MPH
    Kb = brentq(g, 4e8 * SLUG_IN2, 3e9 * SLUG_IN2, xtol=1e2) / SLUG_IN2
    return {"K_b_slug_in2_s2": Kb}, f"{Kb:.3e} slug·in²/s²", OK if _within(Kb, 8.1e8, 0.05) else DIFF


def claim_16(p):
    f = np.linspace(60, 100, 40000)
    lmo = acceleration_psd(plants.build(p, speed=100 * MPH), f).psd[0].max()
    rpb = acceleration_psd(plants.build(p, "rpb", speed=100 * MPH), f, location="a_c1").psd[0].max()
    r = float(rpb / lmo)
    return ({"ripple_ratio": r}, f"{r:.3f} (60–100 Hz) vs 1/Ī_c² = {1 / p.normalized_carbody_inertia**2:.3f}",
            OK if _within(r, 1 / p.normalized_carbody_inertia**2, 0.03) else DIFF)


def claim_17(p):
    ve = _vc(dict(params=plants.thesis_example_vehicle())).first_loss / FT
    vb = _vc(dict(params=p)).first_loss / FT
    verdict = OK if (ve < vb and _within(ve, 292, 0.02)) else DIFF
    why = ("" if verdict == OK else
           " — B_b raises V_c in our model although the polynomial equals Table 3-3 with B_b "
           "(see the discrepancy notes)")
    return {"vc_example_ft_s": ve, "vc_baseline_ft_s": vb}, f"example {ve:.1f} ft/s, baseline {vb:.1f} ft/s{why}", verdict


CLAIMS = [
    (1, "RC-LMO baseline critical speed (§4.1, §8.1)", "294 ft/s (±2 %)", claim_1),
    (2, "RC-RPB baseline critical speed, primary 'fishtail' hunting (§9.2)", "280 ft/s (±3 %)", claim_2),
    (3, "RIW-LMO and RIW-RPB stable at every speed (§5.2, §9.3)", "no critical speed", claim_3),
    (4, "RC-LMO 100 mph ASD hunting peak (§4.2)", "0.9–1.0 Hz", claim_4),
    (5, "RMS tracking error, RC-LMO, 100 mph (§4.4)", "≈ 0.14 in (±5 %)", claim_5),
    (6, "RMS tracking error, RIW-LMO, over speed, K_L, K_b (§5.4)", "0.06–0.18 in", claim_6),
    (7, "HF ASD nodes at odd multiples of V/(4kh) (Eq. 4.3.3)", "8.94 Hz at 100 mph", claim_7),
    (8, "Steering adds D·4f/(m_b I_b) to c2, c3, c4 (Eq. 7.3.1)", "exact", claim_8),
    (9, "LMO steering: (1,1,0) V_c ≈ 600 ft/s; (1,1,1) none; (1,0,0) below 294 (§7.2)", "chart ±10 %", claim_9),
    (10, "RPB steering (1,1,0), (1,1,1) unstable at 100 mph, stable above ≈ 250 ft/s; (1,0,0) stable (§9.4)", "chart", claim_10),
    (11, "Asymmetric κ = (0.25, 0.5), example vehicle, LMO stable 0–300 mph (§8.3)", "stable", claim_11),
    (12, "Control power of the steering cases, 0.3–30 Hz (§7.5)", "≤ 0.6 hp", claim_12),
    (13, "Curving: r_0h/(αR) limit; RIW > RC above ≈ 110 ft/s; asymmetry iff D1 < 4f/(1+ρ_m) (§10)", "", claim_13),
    (14, "f = 1.448e6 lbf (Matsudaira): LMO V_c ≈ 250 mph (§3.10)", "±5 %", claim_14),
    (15, "α = 0.05 needs K_b ≈ 8.1e8 slug·in²/s² for V_c = 200 mph (§4.1)", "±5 %", claim_15),
    (16, "RPB HF ripple over the LMO limit 1/Ī_c² (§9.2)", "≈ 1.23", claim_16),
    (17, "Ch. 8 example vehicle V_c vs baseline (§8.1)", "292 vs 294 ft/s", claim_17),
]


def compute_claims(p=None):
    """Every claim: list of dicts with id, claim, thesis, workbench text, verdict, numbers."""
    p = p or plants.thesis_baseline()
    out = []
    for cid, text, thesis, fn in CLAIMS:
        numbers, txt, verdict = fn(p)
        out.append({"id": cid, "claim": text, "thesis": thesis, "workbench": txt, "verdict": verdict,
                    "numbers": {k: float(v) for k, v in numbers.items()}})
    return out

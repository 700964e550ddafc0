"""The thesis's main figures, recomputed: each builder returns (figure, numbers, thesis
statement, workbench text, verdict).  Figures are views; the numbers are the check."""
from __future__ import annotations

import numpy as np

import controllers
import plants

from workbench.app import plotting
from workbench.analysis.curving import closed_form_lmo
from workbench.closedloop import as_model
from workbench.analysis.maps import stability_map
from workbench.analysis.modes import modes
from workbench.analysis.power import control_power
from workbench.analysis.ride import acceleration_psd
from workbench.analysis.rootlocus import root_locus
from workbench.analysis.stability import critical_speeds, spectral_abscissa, stability_status
from workbench.analysis.tracking import rms_tracking_error
from workbench.app.report.claims import CHART, DIFF, OK

plt = plotting.plt
from plants.units import FT, INCH, MPH

F = np.logspace(-1, 2, 1500)
BASE = plants.thesis_baseline
RIW = plants.thesis_riw_baseline
EX = plants.thesis_example_vehicle


def _asd_fig(curves, title, loc="a_c"):
    asds = {label: acceleration_psd(fam, F, [v], location=location or loc)
            for label, (fam, v, location) in curves.items()}
    lines = [(F, a.psd[0], label if a.stable[0] else f"{label}: {a.status[0]}, no ASD")
             for label, a in asds.items()]
    return plotting.line_figure(lines, xlabel="frequency [Hz]", ylabel="lateral acceleration PSD [g²/Hz]",
                                title=title, log=True)


def _peak(fam, v, loc="a_c", band=(0.3, 5.0)):
    a = acceleration_psd(fam, F, [v], location=loc)
    f, p = a.peak(band)
    return float(f[0]), float(p[0])


def _least_damped_vs_speed(fam, V):
    m = as_model(fam)
    least = [modes(m, v)[0] for v in V]
    return np.array([x.damping_ratio for x in least]), np.array([x.natural_frequency for x in least])


def fig_3_13():
    p = BASE().replace(f=1.448e6 * 4.4482216152605)
    V = np.linspace(5, 140, 90)
    tr = dict(params=p.replace(m_c=p.m_c * 1e3, I_c=p.I_c * 1e3))          # translating reference
    labels = {"translating reference (m_c → ∞)": tr, "LMO": dict(params=p), "RPB": dict(params=p, carbody="rpb")}
    zs = [_least_damped_vs_speed(f, V)[0] for f in labels.values()]
    fig = plotting.plot_damping_vs_speed(V, zs, list(labels), title="Fig. 3-13: f = 1.448e6 lbf (Matsudaira)")
    def last_loss(fam):                       # the hunting V_c: the loss not followed by a regain
        c = critical_speeds(fam, (1, 150)).crossings
        return c[-1].speed_m_s if c and c[-1].direction == "loses" else None
    vc = {k: last_loss(f) for k, f in labels.items()}
    nums = {f"vc_mph_{i}": (v or np.nan) / MPH for i, v in enumerate(vc.values())}
    txt = "; ".join(f"{k}: V_c {v / MPH:.0f} mph" if v else f"{k}: stable" for k, v in vc.items())
    ok = all(v and abs(v / MPH - 250) <= 0.05 * 250 for v in vc.values())
    return fig, nums, "the models agree within 5 % on V_c ≈ 250 mph", \
        txt + " (m_c × 1000 emulates the translating reference; its own slow carbody mode adds a " \
        "low-speed band below 20 mph; the thesis's third model also had roll)", CHART if ok else DIFF


def fig_4_1():
    p = BASE()
    fig, axs = plt.subplots(1, 2, figsize=(10, 4))
    nums = {}
    for v in (100 * MPH, 200 * MPH):
        rl = root_locus(dict(params=p), "K_b", p.K_b * np.linspace(0, 10, 80), speed=v)
        b = int(np.argmax(rl.poles[0].real))
        axs[0].plot(rl.poles[:, b].real, rl.poles[:, b].imag, label=f"{v / MPH:.0f} mph")
        nums[f"re_kb0_{v / MPH:.0f}"] = float(rl.poles[0].real.max())
        nums[f"re_kb1_{v / MPH:.0f}"] = float(spectral_abscissa(as_model(dict(params=p)), [v])[0])
    axs[0].axvline(0, color="k", lw=0.6)
    axs[0].set_xlabel("Re s [1/s]")
    axs[0].set_ylabel("Im s [rad/s]")
    axs[0].legend(fontsize=7)
    axs[0].set_title("hunting pole, K_b × 0…10")
    V = np.linspace(5, 130, 80)
    for fac in (0.5, 1.0, 2.0):
        axs[1].plot(V / FT, _least_damped_vs_speed(dict(params=p.replace(K_b=p.K_b * fac)), V)[0], label=f"K_b × {fac}")
    axs[1].axhline(0, color="k", lw=0.6)
    axs[1].set_xlabel("V [ft/s]")
    axs[1].set_ylabel("ζ least damped")
    axs[1].legend(fontsize=7)
    fig.suptitle("Fig. 4-1: root loci against K_b; damping against speed")
    fig.tight_layout()
    ok = nums["re_kb0_100"] > 0 and nums["re_kb0_200"] > 0 and nums["re_kb1_100"] < 0 and nums["re_kb1_200"] < 0
    txt = (f"max Re λ at K_b = 0: {nums['re_kb0_100']:.3f} (100 mph), {nums['re_kb0_200']:.3f} (200 mph) 1/s; "
           f"at baseline K_b: {nums['re_kb1_100']:.3f}, {nums['re_kb1_200']:.4f} 1/s")
    return fig, nums, "both speeds unstable at K_b = 0; the nominal K_b stabilises both, barely at 200 mph", txt, \
        OK if ok else DIFF


def fig_4_2():
    p = BASE()
    fig, ax = plt.subplots(figsize=(6, 4))
    K = np.linspace(0.1, 4, 40)
    nums = {}
    for fac in (0.5, 1.0, 2.0):
        q = p.replace(m_b=p.m_b * fac, I_b=p.I_b * fac)
        vc = [critical_speeds(dict(params=q.replace(K_b=p.K_b * k)), (1, 400 * FT), grid_step=1.0).first_loss
              for k in K]
        vc = np.array([v if v else np.nan for v in vc]) / FT
        ax.plot(K, vc, label=f"m_b, I_b × {fac}")
        i = np.nanargmin(np.abs(vc - 300))
        nums[f"kb_for_300ft_mb{fac}"] = float(K[i])
    ax.set_xlabel("K_b / baseline")
    ax.set_ylabel("V_c [ft/s]")
    ax.set_title("Fig. 4-2: critical speed against K_b and truck inertia")
    ax.grid(True, lw=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    r = nums["kb_for_300ft_mb2.0"] / nums["kb_for_300ft_mb1.0"]
    txt = (f"K_b needed for V_c = 300 ft/s: ×{nums['kb_for_300ft_mb0.5']:.2f}, ×{nums['kb_for_300ft_mb1.0']:.2f}, "
           f"×{nums['kb_for_300ft_mb2.0']:.2f} for m_b × 0.5, 1, 2 (ratio 2:1 → {r:.2f})")
    return fig, nums, "the K_b needed at a given V is roughly proportional to m_b", txt, CHART if 1.4 < r < 2.6 else DIFF


def fig_4_3():
    p = BASE()
    fig = _asd_fig({"RC-LMO, 100 mph": (dict(params=p), 100 * MPH, None)}, "Fig. 4-3: ASD of the baseline at 100 mph")
    f, pk = _peak(dict(params=p), 100 * MPH)
    return fig, {"peak_hz": f, "peak_g2hz": pk}, "strong peak around 0.95 Hz", f"peak {f:.3f} Hz, {pk:.3e} g²/Hz", \
        OK if 0.9 <= f <= 1.0 else DIFF


def fig_4_6():
    p = BASE()
    a = acceleration_psd(dict(params=p), F, [100 * MPH])
    fig = plotting.plot_asd(a, title="Fig. 4-6: ASD with LFA (dotted) and HFE (dashed), 100 mph")
    lo = float(np.max(np.abs(a.psd[0][F < 0.12] / a.lfa[0][F < 0.12] - 1)))
    hi = float(np.max(a.psd[0][F > 30] / a.hfe[0][F > 30]))
    return fig, {"lfa_dev_below_0p1hz": lo, "max_over_hfe_above_30hz": hi}, \
        "deviation from the asymptotes is confined to 0.3–30 Hz", \
        f"at 0.10–0.12 Hz within {100 * lo:.1f} % of the LFA; above 30 Hz at most {hi:.3f} × HFE", \
        OK if lo < 0.1 and hi < 1.03 else DIFF


def fig_4_8():
    p = BASE()
    cur = {f"K_b × {k}": (dict(params=p.replace(K_b=p.K_b * k)), 100 * MPH, None) for k in (0.5, 1.0, 2.0)}
    fig = _asd_fig(cur, "Fig. 4-8: K_b × 0.5, 1, 2 at 100 mph")
    pk = [_peak(f[0], f[1])[1] for f in cur.values()]
    nums = {f"peak_{i}": v for i, v in enumerate(pk)}
    status = {k: stability_status(as_model(f[0]), [f[1]])[1][0] for k, f in cur.items()}
    text = "; ".join(f"{k}: {v:.3e} g²/Hz" if np.isfinite(v) else f"{k}: {status[k]}, no stationary ASD"
                     for k, v in zip(cur, pk))
    # all three must be stable and ordered to reproduce the figure; K_b × 0.5 is not stable
    # at 100 mph (see Discrepancies)
    return fig, nums, "yaw stiffness depresses the hunting peak, asymptotes unchanged", \
        text, OK if pk[0] > pk[1] > pk[2] else DIFF


def fig_4_10():
    p = BASE()
    fam = dict(params=p)
    ex = acceleration_psd(fam, F, [100 * MPH]).psd[0]
    en = acceleration_psd(fam, F, [100 * MPH], approximation="envelope").psd[0]
    fig = plotting.line_figure([(F, ex, "exact delays"), (F, en, "envelope (τ → 0)")], xlabel="frequency [Hz]",
                               ylabel="PSD [g²/Hz]", title="Fig. 4-10: envelope against the full ASD, 100 mph",
                               log=True)
    band = (F > 0.4) & (F < 6)
    dev = float(np.max(np.abs(np.log10(en[band] / ex[band]))))
    low = float(abs(en[0] / ex[0] - 1))
    return fig, {"max_log10_dev_0p4_6hz": dev, "dev_0p1hz": low}, \
        "the envelope is good at the extremes, poor near the hunting peak (0.4–6 Hz)", \
        f"0.4–6 Hz: up to {dev:.2f} decades apart; at 0.1 Hz {100 * low:.2f} %", OK if dev > 0.3 and low < 0.05 else DIFF


def fig_4_11():
    p = BASE()
    V = np.linspace(20, 85, 14)
    res = {}
    for lab, q in {"K_b × 0.5": p.replace(K_b=p.K_b / 2), "baseline": p, "K_b × 2": p.replace(K_b=2 * p.K_b),
                   "K_L = 3.837e4 slug/s²": RIW()}.items():
        Vs = V[spectral_abscissa(as_model(dict(params=q)), V) < -1e-3]
        res[lab] = rms_tracking_error(dict(params=q), Vs)
    fig = plotting.plot_tracking(res, title="Fig. 4-11: RMS tracking error, RC-LMO")
    at = {k: float(np.interp(100 * MPH, r.speeds, r.rms_inch)) for k, r in res.items()}
    nums = {f"te100_{i}": v for i, v in enumerate(at.values())}
    ok = abs(at["baseline"] - 0.14) < 0.007 and at["K_b × 2"] < 0.1 + 0.01 and at["K_L = 3.837e4 slug/s²"] < 0.11
    return fig, nums, "≈ 0.14 in at 100 mph; below 0.1 in with larger K_b or K_L", \
        "at 100 mph: " + ", ".join(f"{k} {v:.3f} in" for k, v in at.items()), OK if ok else CHART


def fig_5_1():
    V = np.linspace(5, 130, 60)
    z, w = _least_damped_vs_speed(dict(params=RIW(), truck="riw"), V)
    zr, wr = _least_damped_vs_speed(dict(params=BASE()), V)
    fig, axs = plt.subplots(1, 2, figsize=(10, 4))
    axs[0].plot(V / FT, w / (2 * np.pi), label="RIW")
    axs[0].plot(V / FT, wr / (2 * np.pi), label="RC")
    axs[0].set_ylabel("natural frequency [Hz]")
    axs[1].plot(V / FT, z, label="RIW")
    axs[1].plot(V / FT, zr, label="RC")
    axs[1].set_ylabel("ζ")
    for ax in axs:
        ax.set_xlabel("V [ft/s]")
        ax.legend(fontsize=7)
        ax.grid(True, lw=0.3)
    fig.suptitle("Fig. 5-1: least-damped mode, RIW-LMO and RC-LMO")
    fig.tight_layout()
    nums = {"riw_fn_spread": float(np.ptp(w) / w.mean()), "riw_zeta_min": float(z.min())}
    return fig, nums, "RIW natural frequency nearly constant; damping falls with V but stays positive", \
        f"RIW f_n varies ±{50 * nums['riw_fn_spread']:.0f} % over 5–130 m/s; min ζ {z.min():.3f}", \
        OK if z.min() > 0 else DIFF


def fig_5_2():
    cur = {"RC-LMO": (dict(params=BASE()), 100 * MPH, None), "RIW-LMO": (dict(params=RIW(), truck="riw"), 100 * MPH, None)}
    fig = _asd_fig(cur, "Fig. 5-2: RIW against RC at 100 mph")
    rc = _peak(*cur["RC-LMO"][:2])[1]
    riw = _peak(*cur["RIW-LMO"][:2])[1]
    a1 = acceleration_psd(cur["RC-LMO"][0], [60.0], [100 * MPH]).psd[0, 0]
    a2 = acceleration_psd(cur["RIW-LMO"][0], [60.0], [100 * MPH]).psd[0, 0]
    nums = {"peak_ratio": riw / rc, "hf_ratio_60hz": float(a2 / a1)}
    return fig, nums, "the 1 Hz hunting peak is gone, the asymptotes are unchanged", \
        f"RIW/RC peak {riw / rc:.3f}; at 60 Hz RIW/RC {a2 / a1:.3f}", OK if riw / rc < 0.2 and abs(a2 / a1 - 1) < 0.1 else DIFF


def fig_5_7():
    r = RIW()
    V = np.linspace(20, 134, 12)
    res = {f"K_L × {kl}, K_b × {kb}": rms_tracking_error(dict(params=r.replace(K_L=r.K_L * kl, K_b=r.K_b * kb), truck="riw"), V)
           for kl in (1.0, 2.0) for kb in (0.0, 1.0)}
    fig = plotting.plot_tracking(res, title="Fig. 5-7: RMS tracking error, RIW-LMO")
    allv = np.concatenate([x.rms_inch for x in res.values()])
    nums = {"min_in": float(allv.min()), "max_in": float(allv.max())}
    return fig, nums, "0.06–0.18 in", f"{allv.min():.3f}–{allv.max():.3f} in", \
        OK if 0.054 <= allv.min() and allv.max() <= 0.198 else DIFF


def fig_7_1():
    p = BASE()
    fam = dict(params=p)
    x = np.linspace(0, 5, 80)
    fn = lambda v: dict(params=p, eps=(v, v, v))
    fn.__name__ = "x in eps=(x,x,x)"
    rl = root_locus(fam, fn, x, speed=100 * MPH)
    osc = [b for b in range(rl.poles.shape[1]) if np.any(np.abs(rl.poles[:, b].imag) > 1e-6)]
    fig = plotting.plot_root_locus(rl, mark=osc, title="Fig. 7-1: ε = (x, x, x), x = 0…5, 100 mph")
    xs = np.linspace(0, 200, 401)
    st = [spectral_abscissa(as_model(fn(v)), [100 * MPH])[0] for v in xs]
    first = next((float(v) for v, a in zip(xs, st) if a > 0), None)
    return fig, {"x_unstable": first if first else np.nan}, "the low-modulus locus becomes unstable around x ≈ 10", \
        (f"first unstable at x = {first}" if first else
         "no oversteer instability found for x up to 200 at 100 mph (the loci of x = 0…5 agree in shape)"), \
        CHART if first and 5 < first < 15 else DIFF


def _planes(carbody, title):
    p = BASE()
    fig, axs = plt.subplots(3, 3, figsize=(10, 8), sharex=True, sharey=True)
    e1 = np.linspace(0, 11, 45)
    V = np.linspace(1, 800 * FT, 120)
    nums = {}
    for i, e2 in enumerate((0, 1, 2)):
        for j, e3 in enumerate((0, 1, 2)):
            m = stability_map(dict(params=p, carbody=carbody, eps=(0, e2, e3)), "eps1", e1, V, mode="adaptive",
                              progress=False)
            ax = axs[i, j]
            ax.contourf(V / FT, e1, (~m.stable).astype(float), levels=[0.5, 1.5], colors=["0.7"])
            ax.set_title(f"ε2 = {e2}, ε3 = {e3}", fontsize=8)
            k = int(np.argmin(np.abs(e1 - 1.0)))
            ch = m.boundary_speeds(k)
            nums[f"first_change_ft_s_e1_1_e2_{e2}_e3_{e3}"] = ch[0][0] / FT if ch else np.nan
    for ax in axs[-1]:
        ax.set_xlabel("V [ft/s]")
    for ax in axs[:, 0]:
        ax.set_ylabel("ε1")
    fig.suptitle(title)
    fig.tight_layout()
    return fig, nums


def fig_7_2():
    fig, nums = _planes("lmo", "Fig. 7-2: stability planes, RC-LMO relative steering (shaded unstable)")
    v110 = nums["first_change_ft_s_e1_1_e2_1_e3_0"]
    v111 = nums["first_change_ft_s_e1_1_e2_1_e3_1"]
    return fig, nums, "(1,1,0): V_c ≈ 600 ft/s; (1,1,1): no V_c", \
        f"ε1 = 1: (ε2, ε3) = (1, 0) first change at {v110:.0f} ft/s; (1, 1) {'none' if np.isnan(v111) else f'{v111:.0f} ft/s'} (grid 6.7 ft/s)", \
        CHART if abs(v110 - 600) < 60 and np.isnan(v111) else DIFF


def fig_7_3():
    p = BASE()
    cur = {str(e): (dict(params=p, eps=e), 100 * MPH, None) for e in [(0, 0, 0), (1, 0, 0), (1, 1, 0), (1, 1, 1)]}
    fig = _asd_fig(cur, "Fig. 7-3: relative steering at 100 mph")
    pk = {k: _peak(v[0], v[1]) for k, v in cur.items()}
    nums = {f"peak_hz_{i}": f for i, (f, _) in enumerate(pk.values())}
    nums.update({f"peak_{i}": v for i, (_, v) in enumerate(pk.values())})
    r = pk["(1, 0, 0)"][1] / pk["(0, 0, 0)"][1]
    ok = r < 0.2 and 1.5 < pk["(1, 0, 0)"][0] < 2.1 and pk["(1, 1, 1)"][1] < pk["(1, 1, 0)"][1] < pk["(1, 0, 0)"][1]
    return fig, nums, "(1,0,0) cuts the peak by an order of magnitude and moves it from ≈1.0 to 1.8 Hz; (1,1,0), (1,1,1) depress it further", \
        f"(1,0,0): peak × {r:.3f} at {pk['(1, 0, 0)'][0]:.2f} Hz; peaks " + ", ".join(f"{v:.2e}" for _, v in pk.values()), \
        OK if ok else CHART


def fig_7_7():
    p = BASE()
    V = np.linspace(20, 130, 12)
    res = {}
    for e in [(0, 0, 0), (1, 0, 0), (1, 1, 0), (1, 1, 1)]:
        fam = dict(params=p, eps=e)
        Vs = V[spectral_abscissa(as_model(fam), V) < -1e-3]
        res[str(e)] = rms_tracking_error(fam, Vs)
    fig = plotting.plot_tracking(res, title="Fig. 7-7: RMS tracking error with relative steering")
    at = {k: float(np.interp(100 * MPH, r.speeds, r.rms_inch)) for k, r in res.items()}
    ok = at["(1, 1, 1)"] < at["(1, 1, 0)"] < at["(0, 0, 0)"]
    return fig, {f"te100_{i}": v for i, v in enumerate(at.values())}, \
        "apart from (1,0,0), more feedback gives progressively smaller RMS error", \
        "at 100 mph: " + ", ".join(f"{k} {v:.3f} in" for k, v in at.items()), OK if ok else DIFF


def fig_7_8():
    p = BASE()
    V = np.array([50, 100, 150]) * MPH
    fig, ax = plt.subplots(figsize=(6, 4))
    nums = {}
    for e in [(1, 0, 0), (1, 1, 0), (1, 1, 1)]:
        fam = dict(params=p, eps=e)
        ok = spectral_abscissa(as_model(fam), V) < 0
        hp = np.where(ok, control_power(fam, V).hp, np.nan)
        ax.plot(V / MPH, hp, "o-", label=str(e))
        for v, h in zip(V, hp):
            nums[f"hp_{''.join(map(str, e))}_{v / MPH:.0f}"] = float(h)
    ax.axhline(0.6, color="k", ls="--", lw=0.8)
    ax.set_xlabel("V [mph]")
    ax.set_ylabel("net control power 0.3–30 Hz [hp]")
    ax.legend(fontsize=7)
    ax.set_title("Fig. 7-8: control power of relative steering")
    fig.tight_layout()
    over = {k: v for k, v in nums.items() if v > 0.6}
    return fig, nums, "in no case does control power exceed 0.6 hp", \
        ("all ≤ 0.6 hp" if not over else "above 0.6 hp: " + ", ".join(f"{k[3:]} {v:.2f} hp" for k, v in over.items())
         + " (the chart's speeds are illegible in the OCR; at 100 mph all are ≤ 0.6 hp)"), \
        OK if not over else DIFF


def _asym_map(carbody, title):
    e = EX()
    V = np.linspace(1, 500 * FT, 120)
    sk = np.linspace(0.0, 1.0, 41)
    fig, axs = plt.subplots(1, 3, figsize=(11, 3.6), sharey=True)
    nums = {}
    for ax, sb in zip(axs, (1.0, 0.5, 0.0)):
        def fam(s, sb=sb):
            pa, ga = controllers.passive_asymmetric(e, float(s), sb)
            return dict(params=pa, gains=ga, carbody=carbody)
        fam.__name__ = "sigma_k"
        m = stability_map(None and {} or {"params": e}, fam, sk, V, mode="adaptive", progress=False)
        ax.contourf(V / FT, sk, (~m.stable).astype(float), levels=[0.5, 1.5], colors=["0.7"])
        ax.set_title(f"σ_b = {sb}", fontsize=9)
        ax.set_xlabel("V [ft/s]")
        nums[f"stable_fraction_sb{sb}"] = float(m.stable.mean())
        nums[f"unstable_at_150ft_sk1_sb{sb}"] = float(not m.stable[-1, np.argmin(np.abs(V - 150 * FT))])
    axs[0].set_ylabel("σ_k")
    fig.suptitle(title)
    fig.tight_layout()
    return fig, nums


def fig_8_1():
    fig, nums = _asym_map("lmo", "Fig. 8-1: RC-LMO passive asymmetric, example vehicle (shaded unstable)")
    e = EX()
    pa, ga = controllers.passive_asymmetric(e, 0.25, 0.5)
    ok = critical_speeds(dict(params=pa, gains=ga), (0.3, 300 * MPH)).first_loss is None
    vc1 = critical_speeds(dict(params=e), (0.3, 300 * MPH)).first_loss / MPH
    nums["vc_symmetric_mph"] = vc1
    return fig, nums, "asymmetry extends V_c well beyond the conventional 200 mph; κ = (0.25, 0.5) stable 0–300 mph", \
        f"symmetric V_c {vc1:.0f} mph; κ = (0.25, 0.5) {'stable 0–300 mph' if ok else 'unstable below 300 mph'}", OK if ok else DIFF


def fig_8_2():
    e = EX()
    cur = {}
    for x in (1.0, 0.5, 0.25, 0.0):
        pa, ga = controllers.passive_asymmetric(e, x, 1.0)
        cur[f"κ = ({x}, 1)"] = (dict(params=pa, gains=ga), 100 * MPH, None)
    fig = _asd_fig(cur, "Fig. 8-2: spring asymmetry at 100 mph (example vehicle)")
    pk = [_peak(v[0], v[1])[1] for v in cur.values()]
    red = 1 - min(pk[1:]) / pk[0]
    return fig, {f"peak_{i}": v for i, v in enumerate(pk)}, "the hunting peak is lowered by as much as 90 %", \
        f"largest reduction {100 * red:.0f} %", CHART if red > 0.8 else DIFF


def fig_8_5():
    e = EX()
    V = np.linspace(20, 134, 12)
    res = {}
    for k in [(1.0, 1.0), (0.25, 0.5)]:
        pa, ga = controllers.passive_asymmetric(e, *k)
        fam = dict(params=pa, gains=ga)
        Vs = V[spectral_abscissa(as_model(fam), V) < -1e-3]
        res[f"κ = {k}"] = rms_tracking_error(fam, Vs)
    fig = plotting.plot_tracking(res, title="Fig. 8-5: RMS tracking error, passive asymmetric")
    a, b = res["κ = (1.0, 1.0)"], res["κ = (0.25, 0.5)"]
    lo = float(np.interp(25.0, b.speeds, b.rms_inch) / np.interp(25.0, a.speeds, a.rms_inch))
    hi = float(np.interp(80.0, b.speeds, b.rms_inch) / np.interp(80.0, a.speeds, a.rms_inch))
    return fig, {"ratio_25ms": lo, "ratio_80ms": hi}, "little effect at low speeds, much smaller error at high V", \
        f"asymmetric/symmetric RMS error: {lo:.2f} at 25 m/s, {hi:.2f} at 80 m/s", OK if hi < lo and hi < 0.8 else CHART


def fig_9_2():
    p = BASE()
    fam = dict(params=p, carbody="rpb")
    cur = {"front (ρ = +1)": (fam, 100 * MPH, "a_c1"), "rear (ρ = −1)": (fam, 100 * MPH, "a_c2")}
    fig = _asd_fig(cur, "Fig. 9-2: RC-RPB baseline at 100 mph, front and rear")
    fr, re = _peak(fam, 100 * MPH, "a_c1")[1], _peak(fam, 100 * MPH, "a_c2")[1]
    return fig, {"rear_over_front_peak": re / fr}, "acceleration more severe at the rear near the hunting frequency", \
        f"rear/front hunting-peak ratio {re / fr:.2f}", OK if re > fr else DIFF


def fig_9_3():
    p = BASE()
    cur = {"RPB rear": (dict(params=p, carbody="rpb"), 100 * MPH, "a_c2"), "LMO": (dict(params=p), 100 * MPH, "a_c")}
    fig = _asd_fig(cur, "Fig. 9-3: RPB rear against the LMO, 100 mph")
    r = _peak(*cur["RPB rear"])[1] / _peak(*cur["LMO"])[1]
    return fig, {"rpb_over_lmo_peak": r}, "the RPB shows a much higher hunting peak than the LMO", \
        f"RPB/LMO peak ratio {r:.1f}", OK if r > 3 else DIFF


def fig_9_7():
    fig, nums = _planes("rpb", "Fig. 9-7: stability planes, RC-RPB relative steering (shaded unstable)")
    return fig, nums, "a second, high-ε1 yaw-mode region merges with the hunting region near 100–200 ft/s", \
        "see the planes; ε1 = 1 first changes: " + ", ".join(
            f"{k.split('_e2_')[1].replace('_e3_', '/')}: {v:.0f}" for k, v in nums.items() if not np.isnan(v)) + " ft/s", CHART


def fig_9_11():
    p = BASE()
    cur = {"no control": (dict(params=p, carbody="rpb"), 100 * MPH, "a_c2"),
           "ε = (1, 0, 0)": (dict(params=p, carbody="rpb", eps=(1, 0, 0)), 100 * MPH, "a_c2")}
    fig = _asd_fig(cur, "Fig. 9-11: RC-RPB rear, relative steering, 100 mph")
    r = _peak(*cur["ε = (1, 0, 0)"])[1] / _peak(*cur["no control"])[1]
    return fig, {"peak_ratio": r}, "steering significantly reduces the hunting peak", f"peak × {r:.4f}", OK if r < 0.1 else DIFF


def fig_9_12():
    fig, nums = _asym_map("rpb", "Fig. 9-12: RC-RPB passive asymmetric (shaded unstable)")
    ok = nums["unstable_at_150ft_sk1_sb0.0"] == 1.0
    return fig, nums, "an extra unstable region near σ_k ≈ 1 and V ≈ 150 ft/s (yaw-mode primary hunting)", \
        f"σ_k = 1, σ_b = 0 unstable at 150 ft/s: {'yes' if ok else 'no'}", OK if ok else DIFF


def _curving_fig(curves, title):
    V = np.linspace(0.1, 134, 80)
    vals = {lab: closed_form_lmo(p, V, truck, D1, D7)[0] / (INCH * FT)
            for lab, (p, truck, D1, D7) in curves.items()}
    fig = plotting.line_figure([(V / FT, y, lab) for lab, y in vals.items()], xlabel="V [ft/s]",
                               ylabel="y_b·R [in·ft]", title=title + " (closed form, Eqs. 10.2.18–20)")
    return fig, vals


def fig_10_3():
    p = BASE()
    fig, v = _curving_fig({f"K_b × {k}": (p.replace(K_b=p.K_b * k), "rc", 0.0, 0.0) for k in (0.5, 1.0, 2.0)},
                          "Fig. 10-3: steady curving, RC-LMO, K_b")
    a, b, c = v.values()
    ok = np.all(a[1:] < b[1:]) and np.all(b[1:] < c[1:]) and abs(a[0] / c[0] - 1) < 1e-3
    return fig, {"yR_inft_100fts": float(np.interp(100, np.linspace(0.1, 134, 80) / FT, b))}, \
        "K_b raises the error at every nonzero speed, not at V = 0", "monotone in K_b; equal at V → 0", OK if ok else DIFF


def fig_10_6():
    fig, v = _curving_fig({"RC": (BASE(), "rc", 0.0, 0.0), "RIW": (RIW(), "riw", 0.0, 0.0)},
                          "Fig. 10-6: steady curving, RC against RIW")
    V = np.linspace(0.1, 134, 80) / FT
    cross = float(V[np.argmax(v["RIW"] > v["RC"])])
    return fig, {"crossing_ft_s": cross}, "RIW error exceeds RC above 110 ft/s", f"crossing at ≈ {cross:.0f} ft/s (grid)", \
        OK if abs(cross - 110) < 10 else DIFF


def fig_10_8():
    p = BASE()
    s = controllers.steering_scale(p)
    fig, v = _curving_fig({f"ε1 = {e}": (p, "rc", e * s, 0.0) for e in (0.0, 1.0, 2.0)},
                          "Fig. 10-8: steady curving with relative steering")
    a, b, c = v.values()
    return fig, {}, "increasing ε1 increases y_b at nonzero speed", "monotone in ε1", \
        OK if np.all(a[1:] < b[1:]) and np.all(b[1:] < c[1:]) else DIFF


FIGURES = [("3-13", fig_3_13), ("4-1", fig_4_1), ("4-2", fig_4_2), ("4-3", fig_4_3), ("4-6", fig_4_6),
           ("4-8", fig_4_8), ("4-10", fig_4_10), ("4-11", fig_4_11), ("5-1", fig_5_1), ("5-2", fig_5_2),
           ("5-7", fig_5_7), ("7-1", fig_7_1), ("7-2", fig_7_2), ("7-3", fig_7_3), ("7-7", fig_7_7),
           ("7-8", fig_7_8), ("8-1", fig_8_1), ("8-2", fig_8_2), ("8-5", fig_8_5), ("9-2", fig_9_2),
           ("9-3", fig_9_3), ("9-7", fig_9_7), ("9-11", fig_9_11), ("9-12", fig_9_12), ("10-3", fig_10_3),
           ("10-6", fig_10_6), ("10-8", fig_10_8)]

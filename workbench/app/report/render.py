"""The pages of one design of a report (its numbers, figures and Markdown; written by
:mod:`workbench.app.report.write`).

Every number of a design comes from its scorecard (:func:`workbench.analysis.scorecard.score`), the
one scoring path for thesis laws and designed controllers alike; the figures are views
drawn from the analyses themselves."""
from __future__ import annotations

import math

import control as ct
import numpy as np

from plants.control_law import GAIN_UNITS
from plants.units import FT, INCH, MPH

from workbench.app import plotting
from workbench.analysis.curving import steady_curving
from workbench.closedloop import as_model
from workbench.analysis.maps import stability_map
from workbench.analysis.margins import broken_loop, siso_response
from workbench.analysis.modes import modes
from workbench.analysis.ride import acceleration_psd
from workbench.analysis.rootlocus import root_locus
from workbench.closedloop import closed_loop
from workbench.analysis.metrics import metric
from workbench.analysis.scorecard import damping_ratios, score
from workbench.analysis.stability import UNSTABLE_TOL, spectral_abscissa
from workbench.analysis.tracking import rms_tracking_error
from workbench.app.report.markdown import fmt, table

F_HZ = np.logspace(-1, 2, 2000)
LOOP_W = np.logspace(-1, 3, 4000)
#: report keys of the per-speed table location: rear carbody end on the RPB (where the
#: thesis's hunting is larger), the centre on the LMO
TABLE_KEYS = ("asd_peak_hz", "asd_peak_g2_per_hz", "rms_g", "iso_awd_m_s2", "iso_comfort", "sperling_wz")
#: the report's ``rms_te_in`` of a row: the worst truck's RMS tracking error in inches
RMS_TE_IN = metric("rms_te_in")


def analyze(design, study):
    """All numbers of one design (plain dict, JSON-able: its scorecard plus the report's
    table columns) and the objects its figures are drawn from."""
    loop = closed_loop(design.family)
    model = loop.model(study.speeds[0])
    loc = "a_c" if model.config["carbody"] == "lmo" else "a_c2"
    sc = score(design.family, speeds=list(study.speeds), speed_range=study.speed_range, name=design.name)
    st = sc.stability
    res = {"name": design.name, "config": {k: v for k, v in model.config.items() if k != "gains"},
           "gains": model.config["gains"], "location": loc, "description": sc.description,
           "critical": {"speed_range_m_s": list(sc.speed_range_m_s), "stable_at_start": st["stable_at_start"],
                        "crossings": st["crossings"]},
           "stability": st}
    rows = []
    for r in sc.rows:
        row = r.to_dict()
        if r.stable:
            row["table"] = {k: r.ride[loc][k] for k in TABLE_KEYS}     # the per-design ride table
            row["rms_te_in"] = RMS_TE_IN.read(r)
        rows.append(row)
    res["speeds"] = rows
    res["stable"] = [r["stable"] for r in rows]
    if design.synthesis is not None:
        res["design"] = {"method": design.synthesis.method, "info": design.synthesis.info,
                         "speed_m_s": design.synthesis.speed_m_s}
        res["facts"] = design.synthesis.facts()
    V = np.array(study.speeds)
    fed = sc.description["fed_actuators"]
    res["steady_curve"] = _steady_curves(design, study, sc)
    if loop.scheduled:               # one closed loop per speed: tables, loops and curving, no single-model figures
        objs = {"model": model, "asd": None, "tracking": None, "scheduled": loop.controller,
                "curving": None if model.config["yaw_secondary"] == "series" else True}
        objs["loops"] = {(a, v): broken_loop(loop.model(v), v, a)[0] for a in fed
                         for v in V if sc.row(v).stable}
        return res, objs
    asd = acceleration_psd(model, F_HZ, V, location=loc)
    objs = {"model": model, "asd": asd, "scheduled": None}
    objs["curving"] = None if model.config["yaw_secondary"] == "series" else True
    Vt = np.linspace(max(study.speed_range[0], 5.0), study.speed_range[1], 8)
    Vt = Vt[spectral_abscissa(model, Vt) < -1e-3]
    te_out = "te" if "te" in model.outputs else "te2"
    objs["tracking"], res["tracking_figure_omits_m_s"] = _tracking_curve(model, Vt, te_out)
    objs["loops"] = {(a, v): broken_loop(model, v, a)[0] for a in fed for v in V
                     if sc.row(v).stable}
    return res, objs


#: Radius of the steady-curve table when the study has no simulated curve (m).
STEADY_CURVE_RADIUS_M = 1000.0


def steady_curve_radius(study) -> float:
    """The radius (m) of the report's steady-curve table: the study's simulated curve's, else
    :data:`STEADY_CURVE_RADIUS_M`."""
    sim = getattr(study, "simulation", None) or {}
    curve = sim.get("curve") if isinstance(sim, dict) else getattr(sim, "curve", None)
    r = (curve or {}).get("radius_m") if isinstance(curve, dict) else getattr(curve, "radius_m", None)
    return float(r) if r else STEADY_CURVE_RADIUS_M


def _steady_curves(design, study, sc):
    """Per study speed where the closed loop is stable: the steady curve of
    :func:`workbench.timedomain.steady.steady_curve` at :func:`steady_curve_radius` (its
    to_dict), or the reason there is none."""
    from plants import ModelError
    from workbench.timedomain.steady import steady_curve
    if design.family.get("yaw_secondary", "parallel") == "series":
        return None
    R = steady_curve_radius(study)
    out = []
    for v in study.speeds:
        if not sc.row(v).stable:
            out.append({"speed_m_s": float(v), "note": "unstable: no steady state"})
            continue
        try:
            out.append(steady_curve(design.family, v, R).to_dict())
        except ModelError as exc:
            out.append({"speed_m_s": float(v), "note": str(exc)})
    return out


def _tracking_curve(model, V, output):
    """(RMS tracking error along the figure's speeds V (m/s), speeds left out).  A speed whose
    integral does not converge — a closed-loop pole so slow (|Re λ| of a few 1e-3 1/s, e.g. a
    high-order H∞ controller at 5 m/s) that the frequency grid cannot resolve it — is left out
    of the figure and named, never drawn with an unconverged number."""
    from plants import ModelError
    try:
        return (rms_tracking_error(model, V, output=output) if len(V) else None), []
    except ModelError:
        pass
    ok = []
    for v in V:
        try:
            rms_tracking_error(model, [v], output=output)
            ok.append(float(v))
        except ModelError:
            continue
    left = [float(v) for v in V if float(v) not in ok]
    return (rms_tracking_error(model, ok, output=output) if ok else None), left


def _figures(design, res, objs, study, figdir, name):
    """Draw and save the design's figures; returns {key: relative path}."""
    out = {}
    model, V = objs["model"], np.array(study.speeds)

    def put(key, fig):
        fname = f"{name}-{key}.png"
        plotting.save(fig, figdir / fname)
        out[key] = f"figures/{fname}"

    sec = set(study.sections)
    if "root_locus" in sec and objs["scheduled"] is None:
        _root_loci(design, study, V, put)
    if "map" in sec and design.synthesis is None:
        _map(design, put)
    if "asd" in sec and objs["asd"] is not None:
        put("asd", plotting.plot_asd(objs["asd"], goals=study.ride_goals,
                                     title=f"{design.name}: ASD at {res['location']}"))
    if "tracking" in sec and objs["tracking"] is not None:
        put("tracking", plotting.plot_tracking({design.name: objs["tracking"]}))
    if "curving" in sec and objs["curving"] is not None:
        put("curving", _curving_figure(design, model, study))
    if "margins" in sec and objs["loops"]:
        put("loop", plotting.plot_loop(
            LOOP_W, {f"{a} {v / MPH:.0f} mph": siso_response(L, LOOP_W) for (a, v), L in objs["loops"].items()},
            title=f"{design.name}: each loop broken at its actuator"))
    return out


def _curving_figure(design, model, study):
    """Steady curving against speed, drawn only where the closed loop is stable, with the
    passive vehicle (same parameters, no control) as a reference; the closed form of
    Eqs. 10.2.18–20 is drawn (and cited) only for a thesis law on the LMO (relative
    sensing through the D gains), the case it was derived for."""
    from workbench.analysis.curving import pure_rolling_yR
    Vc = np.linspace(0.5, study.speed_range[1], 60)
    passive = {k: design.family[k] for k in ("params", "carbody", "truck", "yaw_secondary") if k in design.family}
    is_passive = "controller" not in design.family and not any((model.config.get("gains") or {}).values())
    thesis_law = design.synthesis is None and design.family.get("controller") is None
    ref = None if is_passive else {"passive (same vehicle)": steady_curving(passive, Vc)}
    loop = closed_loop(design.family)
    stable = {design.name: np.linalg.eigvals(loop.system_matrices(Vc)).real.max(axis=-1) <= UNSTABLE_TOL}
    target = pure_rolling_yR(model.params) if model.config["truck"] == "rc" else None
    return plotting.plot_curving({design.name: _curving_over(loop if loop.scheduled else model, Vc)}, stable=stable,
                                 reference=ref, closed_form=thesis_law and model.config["carbody"] == "lmo",
                                 pure_rolling=target, title=f"{design.name}: steady curving error")


def _curving_over(loop_or_model, V):
    """steady_curving over the figure's speeds; where the closed loop has no equilibrium at a
    speed (a singular static stiffness, e.g. a law cancelling the guidance there) that speed
    is NaN — not drawn — instead of the figure failing."""
    from plants import ModelError
    from workbench.analysis.curving import SteadyCurving
    try:
        return steady_curving(loop_or_model, V)
    except ModelError:
        pass
    parts = []
    for v in V:
        try:
            parts.append(steady_curving(loop_or_model, [v]))
        except ModelError:
            parts.append(None)
    ok = next(c for c in parts if c is not None)
    col = lambda key, s: np.array([np.nan if c is None else getattr(c, key)[s][0] for c in parts])
    return SteadyCurving(np.asarray(V, float), ok.trucks, {s: col("yR", s) for s in ok.trucks},
                         {s: col("phiR", s) for s in ok.trucks}, {s: col("y_max_R", s) for s in ok.trucks}, None)


def hunting_branches(rl, model, *, n=4, max_hz=20.0):
    """{branch: label} of the lightly damped oscillatory branches (hunting and yaw modes),
    each labelled by its mode's energy split where it is least damped, and a frame (rad/s)."""
    pick = []
    for b in range(rl.poles.shape[1]):
        p = rl.poles[:, b]
        if not np.any(np.abs(p.imag) > 1e-6) or np.abs(p.imag).max() > 2 * np.pi * max_hz:
            continue
        z = damping_ratios(p)
        pick.append((float(z.min()), b, int(np.argmin(z))))
    pick.sort()
    marks = {}
    for _, b, k in pick[:n]:
        v = rl.values[k] if rl.param == "speed" else rl.speed_m_s
        lam = rl.poles[k, b]
        near = min(modes(model, v), key=lambda m: min(abs(m.pole - lam), abs(m.pole.conjugate() - lam)))
        marks[b] = near.label
    top = max([np.abs(rl.poles[:, b].imag).max() for b in marks] or [2 * np.pi])
    return marks, 2.5 * top


def _root_loci(design, study, V, put):
    Vl = np.linspace(study.speed_range[0], study.speed_range[1], 80)
    rl = root_locus(design.family, "speed", Vl)
    model = as_model(design.family)
    marks, frame = hunting_branches(rl, model)
    put("rootlocus-speed", plotting.plot_root_locus(
        rl, mark=marks, frame=frame, title=f"{design.name}: poles against speed (hunting region)"))
    if design.gain_param:
        g = np.linspace(0.0, max(2.0, 2 * design.gain_value), 60)
        rg = root_locus(design.family | {"gains": None, "eps": tuple(design.controller["eps"])},
                        design.gain_param, g, speed=V[0])
        marks, frame = hunting_branches(rg, model)
        put("rootlocus-gain", plotting.plot_root_locus(
            rg, mark=marks, frame=frame, title=f"{design.name}: poles against ε1 at {V[0] / MPH:.0f} mph"))
    elif design.synthesis is not None and design.synthesis.method == "loop_shaping":
        from controllers.protocol import controller
        K = controller(design.family["controller"]).at(None)      # the law itself (a Design or its plain copy)
        Vd = design.synthesis.speed_m_s
        scaled = lambda f: design.family | {"controller": ct.ss(
            K.A, K.B, f * np.asarray(K.C), f * np.asarray(K.D), inputs=list(K.input_labels),
            outputs=list(K.output_labels), states=list(K.state_labels), name=K.name)}
        rg = root_locus(design.family, scaled, np.linspace(0.0, 3.0, 61), speed=Vd)
        marks, frame = hunting_branches(rg, model)
        put("rootlocus-gain", plotting.plot_root_locus(
            rg, mark=marks, frame=frame,
            title=f"{design.name}: poles against the loop gain (× design gain) at {Vd / MPH:.0f} mph"))


def _map(design, put):
    if design.gain_param:
        smap = stability_map(design.family | {"gains": None, "eps": tuple(design.controller["eps"])},
                             "eps1", np.linspace(0, 11, 56), np.linspace(1.0, 800 * FT, 160),
                             mode="adaptive", progress=False)
        label = "ε1"
    else:
        p = design.family["params"]
        smap = stability_map(design.family, "K_b", p.K_b * np.linspace(0.05, 3.0, 48) if p.K_b > 0
                             else np.linspace(0, 1e7, 48), np.linspace(1.0, 800 * FT, 160),
                             mode="adaptive", progress=False)
        label = "K_b [N·m/rad]"
    put("map", plotting.plot_stability_map(smap, value_label=label, title=f"{design.name}: stability map"))


def _controller_md(res, files):
    d = res["description"].get("controller")
    if d is None:
        if res["gains"]:
            return ["Controller: the thesis law as gains " + ", ".join(
                f"{k} = {fmt(v)} {GAIN_UNITS[k]}" for k, v in res["gains"].items()) + "."]
        return ["No controller (passive)."]
    md = [f"Controller: {d['method']}, {d['states']} states, sensors {', '.join(d['sensors'])} → "
          f"actuators {', '.join(d['actuators'])}."]
    if res.get("facts"):
        md.append("Design: " + "; ".join(res["facts"]) + ".")
    if res["name"] in files:
        paths = files[res["name"]] if isinstance(files[res["name"]], list) else [files[res["name"]]]
        md.append("Saved: " + ", ".join(f"[`{f}`]({f})" for f in paths) + " (u = K y, plant signal names"
                  + ("; the controller at speed V is the vertex matrices interpolated affinely in θ = 1/V)"
                     if len(paths) > 1 else ")") + ".")
    return [" ".join(md)]


def _design_md(res, figs, study, files):
    md = [f"## {res['name']}", ""]
    cfg = res["config"]
    md.append(f"Model: {cfg['carbody'].upper()} carbody, {cfg['truck'].upper()} truck, "
              f"K-B-{cfg['yaw_secondary']} yaw secondary. " + _controller_md(res, files)[0])
    md.append("")
    sec = set(study.sections)
    cs = res["critical"]
    rows = [[fmt(c["speed_m_s"]), fmt(c["speed_ft_s"]), fmt(c["speed_mph"]), c["direction"],
             c["mode"]["label"], fmt(c["mode"]["frequency_hz"])] for c in cs["crossings"]]
    md.append(f"### Critical speeds ({fmt(cs['speed_range_m_s'][0])}–{fmt(cs['speed_range_m_s'][1])} m/s;"
              f" stable at the low end: {fmt(cs['stable_at_start'])})")
    md.append("")
    md.append(table(["V [m/s]", "V [ft/s]", "V [mph]", "stability", "mode", "f [Hz]"], rows)
              if rows else "No stability change in the range.")
    md.append("")
    st = res["stability"]
    md.append(f"Least damping ratio over the range: ζ = {fmt(st['least_damping'])} at "
              f"{fmt(st['least_damping_speed_m_s'])} m/s ({st['grid_points']}-point grid, closed loop).")
    md.append("")
    if {"root_locus", "map"} & sec and figs.keys() & {"rootlocus-speed", "rootlocus-gain", "map"}:
        md.append("### Root loci and stability map")
        md.append("")
    for key, cap in (("rootlocus-speed", "closed-loop poles against speed, framed on the hunting region"),
                     ("rootlocus-gain", "poles against the controller gain"),
                     ("map", "stability map (shaded: unstable)")):
        if key in figs:
            md.append(f"![{cap}]({figs[key]})")
            md.append("")
    if {"asd", "ride"} & sec:
        md += _ride_md(res, figs)
    if {"tracking", "curving", "power"} & sec:
        md += _tracking_md(res, figs)
    if "margins" in sec and any(r["margins"] for r in res["speeds"]):
        md += _margins_md(res, figs)
    return md


def _ride_md(res, figs):
    md = ["### Ride quality", ""]
    if "asd" in figs:
        md += [f"![carbody ASD]({figs['asd']})", ""]
    rows = []
    for r in res["speeds"]:
        if r["stable"]:
            t = r["table"]
            rows.append([fmt(r["speed_m_s"] / MPH, 3), fmt(t["asd_peak_hz"]), fmt(t["asd_peak_g2_per_hz"]),
                         fmt(t["rms_g"]), fmt(t["iso_awd_m_s2"]), t["iso_comfort"], fmt(t["sperling_wz"], 3)])
        else:
            rows.append([fmt(r["speed_m_s"] / MPH, 3), r["status"], "", "", "", "", ""])
    md.append(f"At {res['location']}.")
    md.append("")
    md.append(table(["V [mph]", "ASD peak 0.3–5 Hz [Hz]", "peak [g²/Hz]", "RMS 0.3–30 Hz [g]",
                     "ISO 2631 a_w [m/s²]", "ISO wording", "Sperling W_z"], rows))
    md.append("")
    return md


def _tracking_md(res, figs):
    md = ["### Tracking, curving and control power", ""]
    for key in ("tracking", "curving"):
        if key in figs:
            md.append(f"![{key}]({figs[key]})")
            md.append("")
    left = res.get("tracking_figure_omits_m_s")
    if left:
        md += [f"The tracking figure leaves out {', '.join(f'{v / FT:.0f} ft/s' for v in left)}: the RMS "
               "integral did not converge there to its tolerance (a closed-loop pole too slow for the "
               "frequency grid).", ""]
    rows = []
    for r in res["speeds"]:
        yR = r.get("curving_yR_m2") or {}
        curv = ", ".join(f"{('truck ' + s + ': ') if s else ''}{fmt(v / (INCH * FT))}" for s, v in yR.items())
        if r["stable"]:
            eff = ", ".join(f"{k} {fmt(v['value'])} {v['unit']}" for k, v in r["rms_effort"].items())
            rows.append([fmt(r["speed_m_s"] / MPH, 3), fmt(r["rms_te_in"]), curv or "—",
                         fmt(r["control_power_hp"]), eff or "—"])
        else:
            rows.append([fmt(r["speed_m_s"] / MPH, 3), r["status"], curv or "—", "—", "—"])
    md.append(table(["V [mph]", "RMS tracking error [in]", "steady curving y_b·R [in·ft]",
                     "control power 0.3–30 Hz [hp]", "RMS effort 0.1–50 Hz"], rows))
    md.append("")
    md += _steady_curve_md(res)
    return md


def _steady_curve_md(res):
    """The steady-curve table: per truck y_b·R against pure rolling, per wheelset the angle of
    attack and Tγ, per yaw actuator the torque per unit curvature."""
    runs = [c for c in (res.get("steady_curve") or []) if "yR_m2" in c]
    if not runs:
        return []
    R = runs[0]["radius_m"]
    rows = []
    for c in runs:
        ratio = ", ".join(f"{('truck ' + s + ': ') if s else ''}{fmt(v, 3)}" for s, v in c["pure_rolling_ratio"].items())
        aoa = max(abs(x) for x in c["xi_y_rad"].values())
        tg = ", ".join(fmt(x, 3) for x in c["tgamma_n"].values())
        # below 1 N·m per 1/km is round-off of a law with no gain at DC (its wash-out): 0
        torque = ", ".join(f"{k} {fmt(v * 1e-6 if abs(v) >= 1e3 else 0.0, 3)}"
                           for k, v in c["actuator_per_curvature_si_m"].items() if k.startswith("T")) or "—"
        rows.append([fmt(c["speed_m_s"] / MPH, 3), ratio, fmt(1e3 * aoa, 3), tg, torque])
    notes = [f"{fmt(c['speed_m_s'] / MPH, 3)} mph: {c['note']}" for c in res["steady_curve"] if "note" in c]
    return ([f"Steady curve, R = {fmt(R)} m, no cant (final value of the closed loop's first-order system; "
             f"pure rolling r₀h/α = {fmt(runs[0]['target_yR_m2'], 4)} m², Eq. 10.2.21). Angle of attack: the "
             "largest |ξ_y| over the wheelsets (the linear model gives every wheelset its truck's tangent); "
             "Tγ = 2f(ξ_x² + ξ_y²) per wheelset, front to rear; torque per unit curvature T·R "
             "(kN·m per 1/km).", ""]
            + [table(["V [mph]", "y_b·R / r₀h/α", "angle of attack [mrad]", "Tγ per wheelset [N]",
                      "yaw torque per curvature [kN·m per 1/km]"], rows), ""]
            + ([" ".join(notes), ""] if notes else []))


#: said under every margin table: the conventions of its numbers (plants.numerics.stability_margins.siso_margins)
MARGIN_CONVENTIONS = (
    "Conventions (python-control/MATLAB `margin`): L is the return ratio at the actuator, closed loop "
    "1 + L = 0, every other loop closed. GM: the factor on the loop gain at which stability changes, "
    "with the frequency of its real-axis crossing (DC: L(0); ω→∞: L(∞) = D); 'none': no such gain on "
    "that side. PM: at each gain crossover |L(jω)| = 1 the phase change that puts L on −1 "
    "(L·e^{−j·PM} = −1), wrapped into (−180°, 180°]: positive a lag, negative a lead; the one smallest "
    "in size is shown, at its crossover ω_PM (a stable loop can have a negative PM: a lead of that much "
    "destabilises it). Delay margin: the smallest delay τ = lag/ω over the gain crossovers, the lag taken "
    "in [0°, 360°) since a delay only adds lag, at its own crossover ω_DM, which can differ from ω_PM. "
    "Disk α: balanced disk margin 2/max|S − T| at the frequency of the peak. P/N/Z: open-loop "
    "right-half-plane poles, clockwise encirclements of −1, closed-loop right-half-plane poles.")


def _margins_md(res, figs):
    md = ["### Loop margins at each actuator", ""]
    rows = []
    for r in res["speeds"]:
        for m in r["margins"].values():
            pnz = f"{m['open_loop_rhp']}/{m['encirclements']}/{m['closed_loop_rhp']}"
            if not m["closed_loop_stable"]:
                rows.append([fmt(m["speed_m_s"] / MPH, 3), m["actuator"], m["verdict"], "—", "—", "—", "—", "—",
                             "0", pnz, fmt(m["nyquist_consistent"])])
                continue
            rows.append([fmt(m["speed_m_s"] / MPH, 3), m["actuator"], _gm(m, "upper"), _gm(m, "lower"),
                         fmt(m["phase_margin_deg"]), _w(m["phase_margin_freq"]), fmt(m["delay_margin_s"]),
                         _w(m.get("delay_margin_freq")), f"{fmt(m['disk_alpha'])} ({_w(m['disk_freq'])})",
                         pnz, fmt(m["nyquist_consistent"])])
    md.append(table(["V [mph]", "actuator", "GM upper (factor, dB, at)", "GM lower (factor, dB, at)", "PM [deg]",
                     "ω_PM [rad/s]", "delay margin [s]", "ω_DM [rad/s]", "disk α (at [rad/s])", "P/N/Z",
                     "Nyquist = poles"], rows))
    md.append("")
    md += [MARGIN_CONVENTIONS, ""]
    ml = [(r["speed_m_s"], r["multiloop"]) for r in res["speeds"] if r.get("multiloop")]
    if ml:
        md.append("Multi-loop disk margin (simultaneous changes at every actuator): " + "; ".join(
            f"{fmt(v / MPH, 3)} mph α = {fmt(m['disk_alpha'], 3)}" for v, m in ml) + ".")
        md.append("")
    if "loop" in figs:
        md += [f"![Bode and Nyquist of each loop at each speed]({figs['loop']})", ""]
    return md


def _w(w):
    """A frequency of a margin (rad/s): 'DC', 'ω→∞', '—' (none) or the number."""
    return "—" if w is None else "DC" if w == 0 else "ω→∞" if w in ("inf", math.inf) else fmt(w)


def _gm(m, side):
    """Gain margin factor with where its real-axis crossing is (DC, ω→∞ or rad/s)."""
    g, w = m[f"gain_margin_{side}"], m[f"gain_margin_{side}_freq"]
    if g is None:
        return "none"
    at = _w(w) if w == 0 or w in ("inf", math.inf) else f"{fmt(w)} rad/s"
    return f"{fmt(g)} ({fmt(20 * math.log10(g), 3)} dB, {at})"

"""Markdown + PNG report of a study: per design, then a comparison across designs."""
from __future__ import annotations

import json
import math
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

import numpy as np

from plants.control_law import GAIN_UNITS
from plants.params import field_units

from .. import plotting
from ..curving import steady_curving
from ..family import as_model
from ..maps import stability_map
from ..margins import broken_loop, loop_margins, siso_response
from ..power import control_power
from ..progress import Progress
from ..ride import acceleration_psd, ride_indices
from ..rootlocus import root_locus
from ..stability import critical_speeds, spectral_abscissa
from ..tracking import rms_tracking_error
from .writer import staged_directory

MPH, FT, INCH = 0.44704, 0.3048, 0.0254
F_HZ = np.logspace(-1, 2, 2000)
LOOP_W = np.logspace(-1, 3, 4000)


def fmt(x, sig=4):
    """Deterministic number formatting (significant digits, '—' for missing)."""
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "—"
    if isinstance(x, (bool, np.bool_)):
        return "yes" if x else "no"
    x = float(x)
    if x == 0:
        return "0"
    return f"{x:.{sig}g}"


def _slug(text):
    keep = "".join(c if c.isalnum() else "-" for c in text.lower())
    return "-".join(p for p in keep.split("-") if p)


def _table(header, rows):
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return "\n".join(out)


def analyze(design, study):
    """All numbers of one design (plain dict, JSON-able) and its figures' source objects."""
    model = as_model(design.family)
    te_out = "te" if "te" in model.outputs else "te2"
    loc = "a_c" if model.config["carbody"] == "lmo" else "a_c2"
    V = np.array(study.speeds)
    res = {"name": design.name, "config": {k: v for k, v in model.config.items() if k != "gains"},
           "gains": model.config["gains"], "location": loc}
    cs = critical_speeds(model, study.speed_range)
    res["critical"] = cs.to_dict()
    asd = acceleration_psd(model, F_HZ, V, location=loc)
    stable = asd.stable                       # one rule: no ride, tracking or power number where unstable
    res["stable"] = [bool(s) for s in stable]
    objs = {"critical": cs, "model": model}
    rows = []
    ri = ride_indices(asd)
    fpk, ppk = asd.peak((0.3, 5.0))
    cp = control_power(model, V)
    curv = steady_curving(model, V) if not (model.config["yaw_secondary"] == "series") else None
    for i, v in enumerate(V):
        r = {"speed_m_s": float(v), "stable": bool(stable[i]), "status": asd.status[i]}
        if stable[i]:
            r.update(asd_peak_hz=float(fpk[i]), asd_peak_g2_per_hz=float(ppk[i]),
                     rms_g=float(ri.rms_g[i]), iso_awd_m_s2=float(ri.iso_awd_m_s2[i]),
                     iso_comfort=ri.iso_comfort[i], sperling_wz=float(ri.sperling_wz[i]),
                     rms_te_in=float(rms_tracking_error(model, [v], output=te_out).rms_inch[0]),
                     control_power_hp=float(cp.hp[i]))
        if curv is not None:
            r["curving_yR_m2"] = {s: float(curv.yR[s][i]) for s in curv.trucks}
            r["curving_ymaxR_m2"] = {s: float(curv.y_max_R[s][i]) for s in curv.trucks}
        rows.append(r)
    res["speeds"] = rows
    objs.update(asd=asd, curving=curv)
    # tracking error against speed, over the stable part of the speed range
    Vt = np.linspace(max(study.speed_range[0], 5.0), study.speed_range[1], 12)
    Vt = Vt[spectral_abscissa(model, Vt) < -1e-3]
    objs["tracking"] = rms_tracking_error(model, Vt, output=te_out) if len(Vt) else None
    # margins at the yaw-torque actuator for controlled designs
    act = "T_bc" if "T_bc" in model.actuators else "T_bc1"
    if any(np.any(u[model.actuators.index(act)]) for u in model.U):
        res["margins"] = [loop_margins(model, v, act).to_dict() for v in V]
        objs["loops"] = [broken_loop(model, v, act)[0] for v in V]
        objs["actuator"] = act
    return res, objs


def _figures(design, res, objs, study, figdir, slug):
    """Draw and save the design's figures; returns {key: relative path}."""
    out = {}
    model, V = objs["model"], np.array(study.speeds)

    def put(key, fig):
        name = f"{slug}-{key}.png"
        plotting.save(fig, figdir / name)
        out[key] = f"figures/{name}"

    sec = set(study.sections)
    if "root_locus" in sec:
        _root_loci(design, study, V, put)
    if "map" in sec:
        _map(design, put)
    if "asd" in sec:
        put("asd", plotting.plot_asd(objs["asd"], goals=study.ride_goals,
                                     title=f"{design.name}: ASD at {res['location']}"))
    if "tracking" in sec and objs["tracking"] is not None:
        put("tracking", plotting.plot_tracking({design.name: objs["tracking"]}))
    if "curving" in sec and objs["curving"] is not None:
        Vc = np.linspace(0.5, study.speed_range[1], 60)
        put("curving", plotting.plot_curving({design.name: steady_curving(model, Vc)}))
    if "margins" in sec and objs.get("loops"):
        put("loop", plotting.plot_loop(
            LOOP_W, {f"{v / MPH:.0f} mph": siso_response(L, LOOP_W) for v, L in zip(V, objs["loops"])},
            title=f"{design.name}: loop broken at {objs['actuator']}"))
    return out


def _root_loci(design, study, V, put):
    Vl = np.linspace(study.speed_range[0], study.speed_range[1], 80)
    rl = root_locus(design.family, "speed", Vl)
    hunting = [b for b in range(rl.poles.shape[1]) if "hunting" in rl.labels[b] or "yaw" in rl.labels[b]]
    osc = [b for b in hunting if np.any(np.abs(rl.poles[:, b].imag) > 1e-6)]
    put("rootlocus-speed", plotting.plot_root_locus(rl, mark=osc[:4], title=f"{design.name}: poles against speed"))
    if design.gain_param:
        g = np.linspace(0.0, max(2.0, 2 * design.gain_value), 60)
        rg = root_locus(design.family | {"gains": None, "eps": tuple(design.controller["eps"])},
                        design.gain_param, g, speed=V[0])
        osc = [b for b in range(rg.poles.shape[1]) if np.any(np.abs(rg.poles[:, b].imag) > 1e-6)]
        put("rootlocus-gain", plotting.plot_root_locus(rg, mark=osc[:4],
                                                       title=f"{design.name}: poles against ε1 at {V[0] / MPH:.0f} mph"))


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


def _design_md(res, figs, study):
    md = [f"## {res['name']}", ""]
    cfg = res["config"]
    md.append(f"Model: {cfg['carbody'].upper()} carbody, {cfg['truck'].upper()} truck, "
              f"K-B-{cfg['yaw_secondary']} yaw secondary. "
              + ("Gains: " + ", ".join(f"{k} = {fmt(v)} {GAIN_UNITS[k]}" for k, v in res["gains"].items())
                 if res["gains"] else "No controller gains."))
    md.append("")
    sec = set(study.sections)
    cs = res["critical"]
    rows = [[fmt(c["speed_m_s"]), fmt(c["speed_ft_s"]), fmt(c["speed_mph"]), c["direction"],
             c["mode"]["label"], fmt(c["mode"]["frequency_hz"])] for c in cs["crossings"]]
    md.append(f"### Critical speeds ({fmt(cs['speed_range_m_s'][0])}–{fmt(cs['speed_range_m_s'][1])} m/s;"
              f" stable at the low end: {fmt(cs['stable_at_start'])})")
    md.append("")
    md.append(_table(["V [m/s]", "V [ft/s]", "V [mph]", "stability", "mode", "f [Hz]"], rows)
              if rows else "No stability change in the range.")
    md.append("")
    if {"root_locus", "map"} & sec:
        md.append("### Root loci and stability map")
        md.append("")
    for key, cap in (("rootlocus-speed", "poles against speed (hunting modes highlighted)"),
                     ("rootlocus-gain", "poles against the controller gain ε1"),
                     ("map", "stability map (shaded: unstable)")):
        if key in figs:
            md.append(f"![{cap}]({figs[key]})")
            md.append("")
    if {"asd", "ride"} & sec:
        md += _ride_md(res, figs)
    if {"tracking", "curving", "power"} & sec:
        md += _tracking_md(res, figs)
    if "margins" in sec and res.get("margins"):
        md += _margins_md(res, figs)
    return md


def _ride_md(res, figs):
    md = ["### Ride quality", ""]
    if "asd" in figs:
        md += [f"![carbody ASD]({figs['asd']})", ""]
    rows = []
    for r in res["speeds"]:
        if r["stable"]:
            rows.append([fmt(r["speed_m_s"] / MPH, 3), fmt(r["asd_peak_hz"]), fmt(r["asd_peak_g2_per_hz"]),
                         fmt(r["rms_g"]), fmt(r["iso_awd_m_s2"]), r["iso_comfort"], fmt(r["sperling_wz"], 3)])
        else:
            rows.append([fmt(r["speed_m_s"] / MPH, 3), r["status"], "", "", "", "", ""])
    md.append(_table(["V [mph]", "ASD peak 0.3–5 Hz [Hz]", "peak [g²/Hz]", "RMS 0.3–30 Hz [g]",
                      "ISO 2631 a_w [m/s²]", "ISO wording", "Sperling W_z"], rows))
    md.append("")
    return md


def _tracking_md(res, figs):
    md = ["### Tracking, curving and control power", ""]
    for key in ("tracking", "curving"):
        if key in figs:
            md.append(f"![{key}]({figs[key]})")
            md.append("")
    rows = []
    for r in res["speeds"]:
        yR = r.get("curving_yR_m2", {})
        curv = ", ".join(f"{('truck ' + s + ': ') if s else ''}{fmt(v / (INCH * FT))}" for s, v in yR.items())
        if r["stable"]:
            rows.append([fmt(r["speed_m_s"] / MPH, 3), fmt(r["rms_te_in"]), curv or "—",
                         fmt(r["control_power_hp"])])
        else:
            rows.append([fmt(r["speed_m_s"] / MPH, 3), r["status"], curv or "—", "—"])
    md.append(_table(["V [mph]", "RMS tracking error [in]", "steady curving y_b·R [in·ft]",
                      "control power 0.3–30 Hz [hp]"], rows))
    md.append("")
    return md


def _margins_md(res, figs):
    md = ["### Loop margins at the actuator", ""]
    rows = []
    for m in res["margins"]:
        pnz = f"{m['open_loop_rhp']}/{m['encirclements']}/{m['closed_loop_rhp']}"
        if not m["closed_loop_stable"]:
            rows.append([fmt(m["speed_m_s"] / MPH, 3), m["verdict"], "—", "—", "—", "—", "0", pnz,
                         fmt(m["nyquist_consistent"])])
            continue
        rows.append([fmt(m["speed_m_s"] / MPH, 3), _gm(m, "upper"), _gm(m, "lower"),
                     fmt(m["phase_margin_deg"]), fmt(m["phase_margin_freq"]), fmt(m["delay_margin_s"]),
                     fmt(m["disk_alpha"]), pnz, fmt(m["nyquist_consistent"])])
    md.append(_table(["V [mph]", "GM upper (factor, at)", "GM lower (factor, at)", "PM [deg]",
                      "ω_gc [rad/s]", "delay margin [s]", "disk α", "P/N/Z", "Nyquist = poles"], rows))
    md.append("")
    if "loop" in figs:
        md += [f"![Bode and Nyquist of the loop at each speed]({figs['loop']})", ""]
    return md


def _gm(m, side):
    """Gain margin factor with where its real-axis crossing is (DC, ω→∞ or rad/s)."""
    g, w = m[f"gain_margin_{side}"], m[f"gain_margin_{side}_freq"]
    if g is None:
        return "none"
    at = "DC" if w == 0 else "ω→∞" if w == "inf" else f"{fmt(w)} rad/s"
    return f"{fmt(g)} ({fmt(20 * math.log10(g), 3)} dB, {at})"


COMPARE = [("ASD peak [g²/Hz]", "asd_peak_g2_per_hz", min), ("RMS [g]", "rms_g", min),
           ("ISO a_w [m/s²]", "iso_awd_m_s2", min), ("Sperling W_z", "sperling_wz", min),
           ("RMS TE [in]", "rms_te_in", min), ("power [hp]", "control_power_hp", min)]


def _comparison_md(results, study):
    md = ["## Comparison of designs", "",
          "Best value per column in **bold** (lowest; unstable designs excluded). Critical speed: "
          "the first loss of stability in the study's speed range.", ""]
    for i, v in enumerate(study.speeds):
        md.append(f"### {fmt(v / MPH, 3)} mph ({fmt(v)} m/s)")
        md.append("")
        best = {}
        for _, key, pick in COMPARE:
            vals = [r["speeds"][i][key] for r in results if r["speeds"][i]["stable"]]
            best[key] = pick(vals) if vals else None
        rows = []
        for r in results:
            s = r["speeds"][i]
            first = None
            c = r["critical"]
            if not c["stable_at_start"]:
                first = c["speed_range_m_s"][0]
            else:
                loss = [x["speed_m_s"] for x in c["crossings"] if x["direction"] == "loses"]
                first = loss[0] if loss else None
            row = [r["name"], "yes" if s["stable"] else "**no**", fmt(first) if first else "none"]
            for _, key, _ in COMPARE:
                if not s["stable"]:
                    row.append("—")
                else:
                    txt = fmt(s[key])
                    row.append(f"**{txt}**" if best[key] is not None and s[key] == best[key] else txt)
            rows.append(row)
        md.append(_table(["design", "stable", "V_c [m/s]"] + [h for h, _, _ in COMPARE], rows))
        md.append("")
    return md


def _provenance_md(study):
    try:
        ver = version("railwb")
    except PackageNotFoundError:
        ver = "unknown"
    md = ["## Provenance", "", f"- workbench (railwb) version {ver}",
          f"- study `{study.name}` from `{study.origin}`, SHA-256 `{study.digest}`",
          f"- speeds: {', '.join(fmt(v / MPH, 3) + ' mph' for v in study.speeds)}; critical-speed range "
          f"{fmt(study.speed_range[0])}–{fmt(study.speed_range[1])} m/s",
          "- rail input Φ = A·V/ω², A = 1.2566e-6 ft (Eq. 3.11.3), single-sided per rad/s",
          "- ride goals: " + ("; ".join(f"{g.name} ({g.provenance})" for g in study.ride_goals) or "none given"),
          ""]
    seen, units = [], field_units()
    for d in study.designs:
        p = d.family["params"]
        if p not in seen:
            seen.append(p)
    for k, p in enumerate(seen):
        users = [d.name for d in study.designs if d.family["params"] == p]
        md.append(f"Parameter set {k + 1} (used by: {'; '.join(users)}):")
        md.append("")
        md.append(_table(["parameter", "value (SI)", "unit"],
                         [[n, fmt(v, 6), units[n] or "–"] for n, v in p.to_dict().items() if v is not None]))
        md.append("")
    return md


def write_report(study, out_dir, *, force=False, progress=None, timestamp=None) -> Path:
    """Compute every design of ``study`` and write ``report.md``, ``numbers.json`` and
    ``figures/*.png`` into ``out_dir`` (safely, see :mod:`workbench.report.writer`).
    The Markdown is byte-identical for the same study unless ``timestamp`` is given.
    A study whose sections include 'replication' writes the thesis replication report."""
    if "replication" in study.sections:
        from .replication import write_replication
        return write_replication(study, out_dir, force=force, progress=progress)
    with staged_directory(out_dir, force=force) as tmp:
        figdir = tmp / "figures"
        figdir.mkdir()
        results, md_designs = [], []
        with Progress(len(study.designs), f"report {study.name}", progress) as bar:
            for d in study.designs:
                res, objs = analyze(d, study)
                figs = _figures(d, res, objs, study, figdir, _slug(d.name))
                results.append(res)
                md_designs += _design_md(res, figs, study)
                bar.update()
        md = [f"# {study.title}", ""]
        if timestamp:
            md += [f"Generated {timestamp}.", ""]
        md += [f"{len(study.designs)} designs at {len(study.speeds)} speeds. Units: SI unless stated; "
               "mph, ft/s, inches and hp are given beside them where the thesis uses them.", ""]
        if "comparison" in study.sections:
            md += _comparison_md(results, study)
        md += md_designs
        md += _provenance_md(study)
        (tmp / "report.md").write_text("\n".join(md) + "\n")
        (tmp / "numbers.json").write_text(json.dumps(results, indent=1, sort_keys=True, default=float) + "\n")
    return Path(out_dir)

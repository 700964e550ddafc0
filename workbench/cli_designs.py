"""``railwb design`` and ``railwb compare``: the designed controllers of a study, and every
design's scorecard side by side."""
from __future__ import annotations

from pathlib import Path

from plants.units import INCH, MPH


def _fmt(x, sig=4):
    return "—" if x is None else f"{x:.{sig}g}"


def _design_lines(d) -> list:
    s = d.synthesis
    K = s.controller
    lines = [f"{d.name}:"]
    if not s.implementable:
        lines.append("  full-state bound (the rail ahead included): not implementable, not saved")
    lines.append(f"  method {s.method}, {K.nstates} states; sensors {', '.join(K.input_labels)} → "
                 f"actuators {', '.join(K.output_labels)}"
                 + (f"; design speed {s.speed_m_s / MPH:.0f} mph ({s.speed_m_s:.4g} m/s)" if s.speed_m_s else ""))
    i = s.info
    lines += [f"  {x}" for x in s.facts() if not x.startswith("design speed")]
    if "margins_design_speed" in i:
        for a, m in i["margins_design_speed"].items():
            pm = "none" if m["phase_margin_deg"] is None else f"{m['phase_margin_deg']:.1f} deg"
            lines.append(f"    {a}: PM {pm}, disk α {m['disk_alpha']:.3f}")
    if "rms_design_model" in i:
        lines.append("  RMS on the design model: " + ", ".join(
            f"{k} {_fmt(v['value'])} {v['unit']}" for k, v in i["rms_design_model"].items()))
    return lines


def _certificates(d, study, lines) -> dict:
    """A whole-range design's certificates over the study's ``certify_range``
    (:func:`workbench.report.certificates.design_certificates`), said and as data."""
    from .report.certificates import design_certificates
    c, why, own = design_certificates(d, study.certify_range)
    out = {}
    if c is None:
        lines.append(f"  certificate: not attempted over certify_range: {why}")
        out["vertex_lmi"] = {"certified": False, "reason": why}
    else:
        lines.append(f"  certificate: {c.text()}")
        out["vertex_lmi"] = c.to_dict()
    if own is not None:
        lines.append(f"  synthesis certificate: {own['text']}")
        out["synthesis"] = own
    return out


def cmd_design(args):
    from .cli_support import designs as _designs
    from .cli_support import emit as _emit
    from .cli_support import study_of as _study
    from .report.saved import controller_files
    study = _study(args)
    chosen = [d for d in _designs(study, args.design) if d.synthesis is not None]
    if not chosen:
        raise ValueError(f"{study.origin}: no designed controllers (types loop_shaping, lqr, lqg, h2, hinf, file)"
                         " among the chosen designs")
    data, lines = [], []
    for d in chosen:
        data.append({"design": d.name, **d.synthesis.to_dict()})
        lines += _design_lines(d)
        if d.synthesis.method in ("fixed", "scheduled"):
            data[-1]["certificates"] = _certificates(d, study, lines)
    if args.output:
        out = Path(args.output)
        try:
            out.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise OSError(f"-o/--output {out}: cannot create it ({exc.strerror})") from None
        import dataclasses
        sub = dataclasses.replace(study, designs=chosen)
        files = controller_files(sub, out)
        lines.append(f"wrote {len(files)} controller file(s) under {out / 'controllers'}")
        for rec in data:
            rec["file"] = files.get(rec["design"])
    _emit(args, data, "\n".join(lines))


def cmd_compare(args):
    from .cli_support import designs as _designs
    from .cli_support import emit as _emit
    from .cli_support import study_of as _study
    from .report.comparison import comparison_md
    from .report.render import analyze
    study = _study(args)
    chosen = _designs(study, args.design)
    results = [analyze(d, study)[0] for d in chosen if not d.bound]
    bounds = [d for d in chosen if d.bound]
    if args.json:
        _emit(args, {"scorecards": results,
                     "bounds": [{"design": d.name, **d.synthesis.to_dict()} for d in bounds]}, "")
        return
    lines = []
    for i, v in enumerate(study.speeds):
        lines.append(f"{v / MPH:.0f} mph ({v:.4g} m/s):")
        for r in results:
            s = r["speeds"][i]
            if not s["stable"]:
                lines.append(f"  {r['name']}: {s['status']}")
                continue
            ml = (s.get("multiloop") or {}).get("disk_alpha")
            lines.append(f"  {r['name']}: ISO a_w {s['iso_awd_m_s2']:.4f} m/s², ASD peak "
                         f"{s['asd_peak_g2_per_hz']:.3e} g²/Hz, RMS TE {s['rms_te_in']:.4f} in, power "
                         f"{s['control_power_hp']:.4f} hp" + ("" if ml is None else f", multi-loop disk α {ml:.3f}"))
    for ln in comparison_md(results, study):
        if ln.startswith("At "):
            lines.append(ln)
    for d in bounds:
        rms = d.synthesis.info.get("rms_design_model", {})
        te = max((x["value"] for k, x in rms.items() if k.startswith("te")), default=None)
        lines.append(f"{d.name} (full-state bound, design model): H2 cost "
                     f"{_fmt(d.synthesis.info.get('h2_norm', {}).get('lyapunov'), 6)}"
                     + ("" if te is None else f", RMS TE {te / INCH:.4f} in"))
    _emit(args, None, "\n".join(lines))


def register(sub, common):
    p = sub.add_parser("design", help="the study's designed controllers: method, order, norms, margins")
    common(p)
    p.add_argument("-o", "--output", default=None, help="also write controllers/<design>.mat under this directory")
    p.set_defaults(func=cmd_design)
    p = sub.add_parser("compare", help="every design's scorecard at the study's speeds, side by side")
    common(p)
    p.set_defaults(func=cmd_compare)

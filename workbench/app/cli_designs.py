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
    if "rms_design_model" in i:
        lines.append("  RMS on the design model: " + ", ".join(
            f"{k} {_fmt(v['value'])} {v['unit']}" for k, v in i["rms_design_model"].items()))
    return lines


def _margins(d, study, lines) -> dict:
    """Loop margins of a design at its design speed (the study's first speed for a design
    without one), each loop broken at one actuator the controller drives; said and as data."""
    from workbench.analysis.margins import loop_margins
    from workbench.closedloop import closed_loop
    if d.bound:
        lines.append("  margins: none (a full-state bound is not a controller a vehicle carries)")
        return {}
    V = d.synthesis.speed_m_s or study.speeds[0]
    model = closed_loop(d.family).model(V)
    out = {}
    lines.append(f"  margins at {V / MPH:.0f} mph ({V:.4g} m/s)"
                 + ("" if d.synthesis.speed_m_s else ", the study's first speed") + ":")
    for a in d.synthesis.controller.output_labels:
        if a not in model.actuators:
            continue
        m = loop_margins(model, V, a)
        out[a] = m.to_dict()
        lines.append(f"    {a}: {m.text().split(': ', 1)[1]}")
    return {"speed_m_s": V, "loops": out}


def _write_files(study, chosen, out) -> dict:
    """The chosen designs' controller files under ``out/controllers``, written in a
    temporary directory first and moved into place only when every file is written and
    no two designs map to the same file (which would overwrite one with the other)."""
    import dataclasses
    import os
    import shutil
    import tempfile

    from workbench.app.report.saved import controller_files
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OSError(f"-o/--output {out}: cannot create it ({exc.strerror})") from None
    if not out.is_dir():
        raise OSError(f"-o/--output {out}: not a directory")
    tmp = Path(tempfile.mkdtemp(prefix=".railwb-design.tmp-", dir=out))
    try:
        owner = {}
        for d in chosen:                          # one design at a time: a second one to a path is a clash
            sub = dataclasses.replace(study, designs=[d])
            (tmp / "one").mkdir()
            got = controller_files(sub, tmp / "one")
            for rel in (got.get(d.name) or []) if isinstance(got.get(d.name), list) else [got.get(d.name)]:
                if rel is None:
                    continue
                if rel in owner:
                    raise ValueError(f"-o/--output: designs {owner[rel]!r} and {d.name!r} would both be written to "
                                     f"{rel}; give one of them another name (controllers[].name)")
                owner[rel] = d.name
                (tmp / rel).parent.mkdir(parents=True, exist_ok=True)
                os.replace(tmp / "one" / rel, tmp / rel)
            shutil.rmtree(tmp / "one", ignore_errors=True)
        files = {}
        for rel, name in owner.items():
            (out / rel).parent.mkdir(parents=True, exist_ok=True)
            os.replace(tmp / rel, out / rel)
            if isinstance(files.get(name), list):
                files[name].append(rel)
            elif name in files:
                files[name] = [files[name], rel]
            else:
                files[name] = rel
        return files
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def _certificates(d, study, lines) -> dict:
    """A whole-range design's certificates over the study's ``certify_range``
    (:func:`workbench.app.report.certificates.design_certificates`), said and as data."""
    from workbench.app.report.certificate_section import design_certificates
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
    from workbench.app.cli_support import designs as _designs
    from workbench.app.cli_support import emit as _emit
    from workbench.app.cli_support import study_of as _study
    study = _study(args)
    chosen = [d for d in _designs(study, args.design) if d.synthesis is not None]
    if not chosen:
        raise ValueError(f"{study.origin}: no designed controllers (types loop_shaping, lqr, lqg, h2, hinf, file)"
                         " among the chosen designs")
    data, lines = [], []
    for d in chosen:
        data.append({"design": d.name, **d.synthesis.to_dict()})
        lines += _design_lines(d)
        data[-1]["margins"] = _margins(d, study, lines)
        if d.synthesis.method in ("fixed", "scheduled", "steering"):
            data[-1]["certificates"] = _certificates(d, study, lines)
    if args.output:
        out = Path(args.output)
        files = _write_files(study, chosen, out)
        n = sum(len(v) if isinstance(v, list) else 1 for v in files.values())
        lines.append(f"wrote {n} controller file(s) under {out / 'controllers'}")
        for rec in data:
            rec["file"] = files.get(rec["design"])
    _emit(args, data, "\n".join(lines))


def cmd_compare(args):
    from workbench.app.cli_support import designs as _designs
    from workbench.app.cli_support import emit as _emit
    from workbench.app.cli_support import study_of as _study
    from workbench.app.report.comparison import comparison_md
    from workbench.app.report.render import analyze
    study = _study(args)
    chosen = _designs(study, args.design)
    results = [analyze(d, study)[0] for d in chosen if not d.bound]
    bounds = [d for d in chosen if d.bound]
    if args.json:
        _emit(args, {"scorecards": results,
                     "bounds": [{"design": d.name, **d.synthesis.to_dict()} for d in bounds]}, "")
        return
    from workbench.analysis.metrics import metric
    from workbench.analysis.scorecard import ScorecardRow
    said = [(metric(k), f) for k, f in (("iso_awd_m_s2", ".4f"), ("asd_peak_g2_per_hz", ".3e"), ("rms_te_in", ".4f"),
                                        ("control_power_hp", ".4f"))]
    multiloop = metric("multiloop_disk_alpha")
    lines = []
    for i, v in enumerate(study.speeds):
        lines.append(f"{v / MPH:.0f} mph ({v:.4g} m/s):")
        for r in results:
            s = ScorecardRow.from_dict(r["speeds"][i])
            if not s.stable:
                lines.append(f"  {r['name']}: {s.status}")
                continue
            ml = multiloop.read(s)
            lines.append(f"  {r['name']}: " + ", ".join(f"{m.short} {m.read(s):{f}} {m.unit}" for m, f in said)
                         + ("" if ml is None else f", {multiloop.short} {ml:.3f}"))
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

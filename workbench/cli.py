"""``railwb``: the workbench's command line.

Subcommands: report, stability, asd, sweep, margins, presets (``railwb SUB --help``).
Bad input exits with status 2 and one line on stderr; ``--debug`` shows the traceback.
"""
from __future__ import annotations

import argparse
import json
import sys

import numpy as np

MPH = 0.44704


def _study(args):
    from .study import load_study
    return load_study(args.study)


def _designs(study, which):
    if which is None:
        return study.designs
    out = []
    for w in which:
        if w.isdigit() and int(w) < len(study.designs):
            out.append(study.designs[int(w)])
        else:
            hits = [d for d in study.designs if d.name == w]
            if not hits:
                raise ValueError(f"--design {w!r}: expected an index 0–{len(study.designs) - 1} or one of "
                                 f"{[d.name for d in study.designs]}")
            out += hits
    return out


def _emit(args, data, text):
    if args.json:
        print(json.dumps(data, indent=1, sort_keys=True, default=float))
    else:
        print(text)


def cmd_report(args):
    from .report import write_report
    study = _study(args)
    out = write_report(study, args.output, force=args.force, progress=False if args.no_progress else None,
                       timestamp=args.timestamp)
    name = "replication.md" if "replication" in study.sections else "report.md"
    print(f"wrote {out}/{name}")


def cmd_stability(args):
    from .modes import modes
    from .stability import critical_speeds
    study = _study(args)
    data, lines = [], []
    for d in _designs(study, args.design):
        cs = critical_speeds(d.family, study.speed_range)
        rows = []
        for v in study.speeds:
            from .family import as_model
            m = modes(as_model(d.family), v)[0]
            rows.append({"speed_m_s": v, "least_damped": m.to_dict()})
        data.append({"design": d.name, "critical_speeds": cs.to_dict(), "speeds": rows})
        lines.append(f"{d.name}:")
        if not cs.crossings:
            lines.append(f"  no stability change in {cs.speed_range[0]:g}–{cs.speed_range[1]:g} m/s"
                         + ("" if cs.stable_at_start else " (unstable throughout)"))
        for c in cs.crossings:
            lines.append(f"  {c.direction} stability at {c.speed_m_s:.2f} m/s ({c.speed_ft_s:.1f} ft/s, "
                         f"{c.speed_mph:.1f} mph): {c.mode.label}, {c.mode.frequency_hz:.3f} Hz")
        for r in rows:
            m = r["least_damped"]
            lines.append(f"  {r['speed_m_s'] / MPH:.0f} mph: least damped {m['frequency_hz']:.3f} Hz, "
                         f"ζ = {m['damping_ratio']:.4f} ({m['label']})")
    _emit(args, data, "\n".join(lines))


def cmd_asd(args):
    from .ride import acceleration_psd, ride_indices
    study = _study(args)
    f = np.logspace(np.log10(args.fmin), np.log10(args.fmax), args.n)
    data, lines = [], []
    for d in _designs(study, args.design):
        from .family import as_model
        model = as_model(d.family)
        loc = args.location or ("a_c" if model.config["carbody"] == "lmo" else "a_c2")
        asd = acceleration_psd(model, f, study.speeds, location=loc)
        ri = ride_indices(asd, band_hz=(max(0.3, args.fmin), min(30.0, args.fmax)),
                          iso_band_hz=(max(0.5, args.fmin), min(80.0, args.fmax)))
        fp, pp = asd.peak((0.3, 5.0))
        entry = {"design": d.name, "location": loc, "speeds_m_s": list(study.speeds),
                 "peak_hz": fp.tolist(), "peak_g2_per_hz": pp.tolist(), "ride": ri.to_dict()}
        if args.full:
            entry["asd"] = asd.to_dict()
        data.append(entry)
        lines.append(f"{d.name} (ASD at {loc}):")
        for i, v in enumerate(study.speeds):
            lines.append(f"  {v / MPH:.0f} mph: peak {fp[i]:.3f} Hz, {pp[i]:.3e} g²/Hz; RMS {ri.rms_g[i]:.4f} g;"
                         f" ISO a_w {ri.iso_awd_m_s2[i]:.3f} m/s² ({ri.iso_comfort[i]}); W_z {ri.sperling_wz[i]:.2f}")
    _emit(args, data, "\n".join(lines))


def _range(text, name):
    try:
        lo, hi, n = (float(x) for x in text.split(":"))
        if not (n >= 2 and n == int(n)):
            raise ValueError
        return np.linspace(lo, hi, int(n))
    except ValueError:
        raise ValueError(f"{name} {text!r}: expected LOW:HIGH:COUNT, e.g. 0:11:56") from None


def cmd_sweep(args):
    from .maps import stability_map
    study = _study(args)
    values = _range(args.values, "--values")
    if args.param2:
        if not args.values2 or args.speed is None:
            raise ValueError("--param2 needs --values2 LOW:HIGH:COUNT and --speed (m/s)")
        speeds, values2 = np.array([args.speed]), _range(args.values2, "--values2")
    else:
        speeds, values2 = _range(args.speeds, "--speeds"), None
    data, lines = [], []
    for d in _designs(study, args.design):
        fam = dict(d.family)
        if args.param.startswith("eps"):
            if d.gain_param is None:
                raise ValueError(f"--param {args.param}: design {d.name!r} has no relative-steering gains")
            fam = fam | {"gains": None, "eps": tuple(d.controller["eps"])}
        smap = stability_map(fam, args.param, values, speeds, mode=args.mode,
                             progress=False if args.no_progress else None,
                             param2=args.param2, values2=values2)
        cols = smap.speeds if values2 is None else values2
        unit = "m/s" if values2 is None else "(SI)"
        bounds = []
        for i, v in enumerate(values):
            s_ = smap.stable[i]
            ch = [{"between": [float(cols[j]), float(cols[j + 1])], "direction": "loses" if s_[j] else "regains"}
                  for j in np.flatnonzero(s_[1:] != s_[:-1])]
            bounds.append({"value": float(v), "changes": ch})
        data.append({"design": d.name, "param": args.param, "param2": args.param2 or "speed",
                     "columns_unit": unit, "mode": smap.mode,
                     "evaluated": smap.evaluated, "boundary": bounds,
                     "stable_fraction": float(smap.stable.mean())})
        lines.append(f"{d.name}: {args.param} × {args.param2 or 'V'}, {smap.evaluated} points solved, "
                     f"{100 * smap.stable.mean():.1f} % stable")
        for i, b in enumerate(bounds):
            ch = ", ".join(f"{c['direction']} in {c['between'][0]:.4g}–{c['between'][1]:.4g} {unit}"
                           for c in b["changes"]) or ("stable throughout" if smap.stable[i].all()
                                                      else "unstable throughout")
            lines.append(f"  {args.param} = {b['value']:.4g}: {ch}")
    _emit(args, data, "\n".join(lines))


def cmd_margins(args):
    from .family import as_model
    from .margins import loop_margins
    study = _study(args)
    data, lines = [], []
    for d in _designs(study, args.design):
        model = as_model(d.family)
        act = args.actuator or ("T_bc" if "T_bc" in model.actuators else "T_bc1")
        if act not in model.actuators:
            raise ValueError(f"--actuator {act!r}: design {d.name!r} has actuators {list(model.actuators)}"
                             " (choose designs with --design)")
        fed = [a for a in model.actuators if any(np.any(u[model.actuators.index(a)]) for u in model.U)]
        if act not in fed:
            why = ("passive (no controller)" if not fed
                   else f"no feedback at {act} (this design's feedback acts at {', '.join(fed)})")
            lines.append(f"{d.name}: {why}")
            data.append({"design": d.name, "actuator": act, "margins": None, "verdict": why})
            continue
        ms = [loop_margins(model, v, act) for v in study.speeds]
        data.append({"design": d.name, "actuator": act, "margins": [m.to_dict() for m in ms]})
        lines.append(f"{d.name}, loop broken at {act}:")
        for v, m in zip(study.speeds, ms):
            lines.append(f"  {v / MPH:.0f} mph: {m.text().split(': ', 1)[1]}"
                         + ("" if m.nyquist_consistent else " (Nyquist count disagrees with the poles)"))
    _emit(args, data, "\n".join(lines))


def cmd_presets(args):
    import plants
    from .study import DEFAULT_STUDY
    vehicles = {name: fn().to_dict() for name, fn in plants.PRESETS.items()}
    data = {"vehicles": vehicles, "studies": {"default": DEFAULT_STUDY["study"]["title"]}}
    lines = ["Vehicles (SI values):"]
    for name, p in vehicles.items():
        lines.append(f"  {name}: m_b {p['m_b']:.1f} kg, m_c {p['m_c']:.1f} kg, K_b {p['K_b']:.4g} N*m/rad,"
                     f" B_b {p['B_b']:.4g} N*m*s/rad, K_L {p['K_L']:.4g} N/m, f {p['f']:.4g} N")
    lines.append("Studies:")
    lines.append(f"  default (embedded): {DEFAULT_STUDY['study']['title']}")
    _emit(args, data, "\n".join(lines))


def build_parser():
    ap = argparse.ArgumentParser(prog="railwb", description="Rail-vehicle lateral dynamics workbench")
    ap.add_argument("--debug", action="store_true", help="show tracebacks")
    sub = ap.add_subparsers(dest="command", required=True)

    def common(p, study=True, json_=True, design=True):
        if study:
            p.add_argument("study", nargs="?", default=None, help="study TOML file (default: embedded)")
        if json_:
            p.add_argument("--json", action="store_true", help="machine-readable output")
        if design:
            p.add_argument("--design", action="append", help="design index or name (repeatable)")
        p.add_argument("--debug", action="store_true", help="show tracebacks")

    p = sub.add_parser("report", help="write a Markdown report of a study")
    common(p, json_=False, design=False)
    p.add_argument("-o", "--output", default="report", help="output directory (default ./report)")
    p.add_argument("--force", action="store_true", help="replace an existing report directory")
    p.add_argument("--timestamp", default=None, help="text of a generation stamp to include (default none)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar (it shows only on a terminal)")
    p.set_defaults(func=cmd_report)
    p = sub.add_parser("stability", help="critical speeds and least-damped modes")
    common(p)
    p.set_defaults(func=cmd_stability)
    p = sub.add_parser("asd", help="carbody acceleration spectral density and ride indices")
    common(p)
    p.add_argument("--fmin", type=float, default=0.1, help="Hz")
    p.add_argument("--fmax", type=float, default=100.0, help="Hz")
    p.add_argument("-n", type=int, default=2000, help="number of frequencies")
    p.add_argument("--location", default=None, help="output (a_c, a_c1, a_c2)")
    p.add_argument("--full", action="store_true", help="include the spectra in --json")
    p.set_defaults(func=cmd_asd)
    p = sub.add_parser("sweep", help="stability map over a parameter × speed")
    common(p)
    p.add_argument("--param", default="K_b", help="VehicleParams field, D1…D18 or eps1/eps2/eps3")
    p.add_argument("--values", required=True, help="LOW:HIGH:COUNT (SI)")
    p.add_argument("--speeds", default="1:240:120", help="LOW:HIGH:COUNT in m/s")
    p.add_argument("--param2", default=None, help="second parameter instead of speed (map at --speed)")
    p.add_argument("--values2", default=None, help="LOW:HIGH:COUNT of --param2 (SI)")
    p.add_argument("--speed", type=float, default=None, help="speed of a two-parameter map, m/s")
    p.add_argument("--mode", choices=["full", "adaptive"], default="adaptive")
    p.add_argument("--no-progress", action="store_true", help="no progress bar (it shows only on a terminal)")
    p.set_defaults(func=cmd_sweep)
    p = sub.add_parser("margins", help="loop margins at the actuator")
    common(p)
    p.add_argument("--actuator", default=None, help="T_bc (LMO) or T_bc1/T_bc2 (RPB)")
    p.set_defaults(func=cmd_margins)
    p = sub.add_parser("presets", help="list built-in vehicles and studies")
    common(p, study=False, design=False)
    p.set_defaults(func=cmd_presets)
    return ap


def main(argv=None) -> int:
    ap = build_parser()
    args = ap.parse_args(argv)
    try:
        args.func(args)
    except (ValueError, TypeError, KeyError, OSError) as exc:
        if args.debug:
            raise
        msg = str(exc.args[0]) if isinstance(exc, KeyError) and exc.args else str(exc)
        print(f"railwb: error: {msg.splitlines()[0] if msg else type(exc).__name__}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())

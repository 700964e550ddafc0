"""``railwb``: the workbench's command line.

Subcommands: report, stability, asd, sweep, margins, presets, design, compare, simulate
(``railwb SUB --help``).
Bad input exits with status 2 and one line on stderr; ``--debug`` (anywhere on the line)
shows the traceback.  Ctrl-C and SIGTERM end with one line and status 130 / 143.
"""
from __future__ import annotations

import sys
import traceback

import numpy as np

from plants.units import MPH

from workbench.app import cli_support as cs
from plants import validation
from workbench.app.cli_support import designs as _designs
from workbench.app.cli_support import emit as _emit
from workbench.app.cli_support import study_of as _study
from workbench.analysis.stability import stability_status


def cmd_report(args):
    from workbench.app.report import ReportPathError, write_report
    from workbench.parallel import executor
    try:
        with executor(cs.scheduler_of(args)):            # the study's syntheses and its designs' analyses
            study = _study(args)
            out = write_report(study, args.output, force=args.force,
                               progress=False if args.no_progress else None, timestamp=args.timestamp)
    except ReportPathError as exc:
        raise ReportPathError(f"-o/--output {exc}") from None
    name = "replication.md" if "replication" in study.sections else "report.md"
    print(f"wrote {out}/{name}")


def cmd_stability(args):
    from workbench.closedloop import as_model
    from workbench.analysis.modes import modes
    from workbench.analysis.stability import critical_speeds
    study = _study(args)
    data, lines = [], []
    for d in _designs(study, args.design):
        model = as_model(d.family)
        crit = critical_speeds(model, study.speed_range)
        stable, status = stability_status(model, study.speeds)
        rows = [{"speed_m_s": v, "stable": bool(ok), "status": st, "least_damped": modes(model, v)[0].to_dict()}
                for v, ok, st in zip(study.speeds, stable, status)]
        data.append({"design": d.name, "critical_speeds": crit.to_dict(), "speeds": rows})
        lines.append(f"{d.name}:")
        if not crit.crossings:
            lines.append(f"  no stability change in {crit.speed_range[0]:g}–{crit.speed_range[1]:g} m/s"
                         + (" (stable throughout)" if crit.stable_at_start else " (unstable throughout)"))
        for c in crit.crossings:
            lines.append(f"  {c.direction} stability at {c.speed_m_s:.2f} m/s ({c.speed_ft_s:.1f} ft/s, "
                         f"{c.speed_mph:.1f} mph): {c.mode.label}, {c.mode.frequency_hz:.4g} Hz")
        for r in rows:
            m = r["least_damped"]
            lines.append(f"  {r['speed_m_s'] / MPH:.0f} mph: {'stable' if r['stable'] else 'unstable'}; "
                         f"least damped {m['frequency_hz']:.3f} Hz, ζ = {m['damping_ratio']:.4f} ({m['label']})")
    _emit(args, data, "\n".join(lines))


def cmd_asd(args):
    from plants import ModelError

    from workbench.closedloop import as_model
    from workbench.analysis.response import output_rows
    from workbench.analysis.ride import acceleration_psd, ride_indices
    study = _study(args)
    if not args.fmin < args.fmax:
        raise ValueError(f"--fmin {args.fmin:g} Hz / --fmax {args.fmax:g} Hz: expected --fmin below --fmax")
    validation.check_size(f"asd -n {args.n} frequencies × {len(study.speeds)} speeds", args.n * len(study.speeds),
                      "response_points")
    f = np.logspace(np.log10(args.fmin), np.log10(args.fmax), args.n)
    data, lines = [], []
    for d in _designs(study, args.design):
        model = as_model(d.family)
        loc = args.location or ("a_c" if model.config["carbody"] == "lmo" else "a_c2")
        loc = float(loc) if cs.is_number(loc) else loc            # a carbody position ρ
        try:
            ok = output_rows(model, loc).unit == "m/s**2"
        except ModelError:
            ok = False
        if not ok:
            raise ModelError(f"--location {args.location!r}: expected an acceleration output of design "
                             f"{d.name!r}, one of {[o for o in model.outputs if o.startswith('a_c')]}, "
                             "or a carbody position rho (a number, ±1 at the trucks)")
        asd = acceleration_psd(model, f, study.speeds, location=loc)
        ri = ride_indices(asd)                        # own grid: fixed bands, whatever --fmin/--fmax
        fp, pp = asd.peak((0.3, 5.0))
        entry = {"design": d.name, "location": loc, "speeds_m_s": list(study.speeds),
                 "status": list(asd.status), "peak_hz": validation.nan_to_none(fp),
                 "peak_g2_per_hz": validation.nan_to_none(pp), "ride": ri.to_dict()}
        if args.full:
            entry["asd"] = asd.to_dict()
        data.append(entry)
        lines.append(f"{d.name} (ASD at {loc}):")
        for i, v in enumerate(study.speeds):
            if not asd.stable[i]:
                lines.append(f"  {v / MPH:.0f} mph: {asd.status[i]}: no ASD or ride indices")
                continue
            lines.append(f"  {v / MPH:.0f} mph: peak {fp[i]:.3f} Hz, {pp[i]:.3e} g²/Hz; RMS {ri.rms_g[i]:.4f} g;"
                         f" ISO a_w {ri.iso_awd_m_s2[i]:.3f} m/s² ({ri.iso_comfort[i]}); W_z {ri.sperling_wz[i]:.2f}")
    _emit(args, data, "\n".join(lines))


def _param_unit(param, option="--param"):
    """SI unit of a sweep parameter, for the text output (unknown parameter: error)."""
    from plants.control_law import GAIN_UNITS
    from plants.params import field_names, field_units

    from workbench.analysis.sweep import EPS
    if param in field_names():
        return field_units()[param] or "(dimensionless)"
    if param in GAIN_UNITS:
        return GAIN_UNITS[param]
    if param in EPS:
        return "(dimensionless)"
    raise ValueError(f"{option} {param!r}: expected a VehicleParams field {field_names()}, a gain "
                     "D1…D18 or eps1/eps2/eps3")


def cmd_sweep(args):
    from workbench.parallel import executor
    # the adaptive mode refines cell by cell (no blocks to send): it runs here, without a cluster
    with executor(cs.scheduler_of(args) if args.mode == "full" else None):
        _sweep(args)


def _sweep(args):
    from workbench.analysis.maps import stability_map
    study = _study(args)
    p_unit = _param_unit(args.param)
    values = cs.grid(args.values, "--values")
    if args.param2:
        unit = _param_unit(args.param2, "--param2")
        if not args.values2 or args.speed is None:
            raise ValueError("--param2 needs --values2 LOW:HIGH:COUNT and --speed (m/s)")
        speeds, values2 = np.array([args.speed]), cs.grid(args.values2, "--values2")
    else:
        if args.values2 is not None or args.speed is not None:
            raise ValueError("--values2 and --speed belong to a two-parameter map: give --param2 too")
        speeds, values2, unit = cs.grid(args.speeds, "--speeds", positive=True), None, "m/s"
    data, lines = [], []
    for d in _designs(study, args.design):
        fam = dict(d.family)
        if args.param.startswith("eps") and d.gain_param is not None:
            # the design's own steering gains become the sweep's ε (the others stay 0)
            fam = fam | {"gains": None, "eps": tuple(d.controller["eps"])}
        smap = stability_map(fam, args.param, values, speeds, mode=args.mode,
                             progress=False if args.no_progress else None,
                             param2=args.param2, values2=values2)
        bounds = [{"value": float(v), "changes": [{"between": [lo, hi], "direction": way}
                                                  for lo, hi, way in smap.boundaries(i)]}
                  for i, v in enumerate(smap.values)]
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
            lines.append(f"  {args.param} = {b['value']:.4g} {p_unit}: {ch}")
    _emit(args, data, "\n".join(lines))


def cmd_margins(args):
    from workbench.closedloop import as_model
    from workbench.analysis.margins import loop_margins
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

    from workbench.app.study import DEFAULT_STUDY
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
    ap = cs.OneLineParser(prog="railwb", description="Rail-vehicle lateral dynamics workbench")
    ap.add_argument("--debug", action="store_true", help="show tracebacks")
    sub = ap.add_subparsers(dest="command", required=True)

    def common(p, study=True, json_=True, design=True):
        if study:
            p.add_argument("study", nargs="?", default=None, help="study TOML file (default: embedded)")
        if json_:
            p.add_argument("--json", action="store_true", help="machine-readable output")
        if design:
            p.add_argument("--design", action="append", help="design index or name (repeatable)")
        # accepted after the subcommand too; main() looks for --debug anywhere on the line
        p.add_argument("--debug", action="store_true", help="show tracebacks")

    p = sub.add_parser("report", help="write a Markdown report of a study")
    common(p, json_=False, design=False)
    p.add_argument("-o", "--output", default="report", help="output directory (default ./report)")
    p.add_argument("--force", action="store_true",
                   help="replace an existing report directory written by railwb (never anything else)")
    p.add_argument("--timestamp", default=None, help="text of a generation stamp to include (default none)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar (it shows only on a terminal)")
    p.add_argument("--scheduler", default=None,
                   help="where the designs run: serial, local (a dask LocalCluster) or tcp://HOST:PORT "
                        "(default: the study's study.scheduler, else RAILWB_SCHEDULER, else serial)")
    p.set_defaults(func=cmd_report)
    p = sub.add_parser("stability", help="critical speeds and least-damped modes")
    common(p)
    p.set_defaults(func=cmd_stability)
    p = sub.add_parser("asd", help="carbody acceleration spectral density and ride indices")
    common(p)
    p.add_argument("--fmin", type=cs.frequency_hz, default=0.1, help="lowest frequency of the ASD, Hz")
    p.add_argument("--fmax", type=cs.frequency_hz, default=100.0, help="highest frequency of the ASD, Hz")
    p.add_argument("-n", type=cs.frequency_count, default=2000, help="number of frequencies (>= 2)")
    p.add_argument("--location", default=None, help="output (a_c, a_c1, a_c2)")
    p.add_argument("--full", action="store_true", help="include the spectra in --json")
    p.set_defaults(func=cmd_asd)
    p = sub.add_parser("sweep", help="stability map over a parameter × speed")
    common(p)
    p.add_argument("--param", default="K_b", help="VehicleParams field, D1…D18 or eps1/eps2/eps3")
    p.add_argument("--values", required=True, help="LOW:HIGH:COUNT (SI)")
    p.add_argument("--speeds", default="1:240:120", help="LOW:HIGH:COUNT in m/s (> 0)")
    p.add_argument("--param2", default=None, help="second parameter instead of speed (map at --speed)")
    p.add_argument("--values2", default=None, help="LOW:HIGH:COUNT of --param2 (SI)")
    p.add_argument("--speed", type=cs.speed, default=None,
                   help="speed of a two-parameter map: m/s, or with a unit ('100 mph')")
    p.add_argument("--mode", choices=["full", "adaptive"], default="adaptive")
    p.add_argument("--no-progress", action="store_true", help="no progress bar (it shows only on a terminal)")
    p.add_argument("--scheduler", default=None,
                   help="where the map's blocks run in full mode: serial, local or tcp://HOST:PORT (the "
                        "adaptive mode runs here)")
    p.set_defaults(func=cmd_sweep)
    p = sub.add_parser("margins", help="loop margins at the actuator")
    common(p)
    p.add_argument("--actuator", default=None, help="T_bc (LMO) or T_bc1/T_bc2 (RPB)")
    p.set_defaults(func=cmd_margins)
    p = sub.add_parser("presets", help="list built-in vehicles and studies")
    common(p, study=False, design=False)
    p.set_defaults(func=cmd_presets)
    from workbench.app.cli_designs import register
    register(sub, common)
    from workbench.app.cli_simulate import register as register_simulate
    register_simulate(sub, common)
    return ap


#: Exit statuses: bad input 2; an unexpected failure 1; Ctrl-C 130; SIGTERM 143 (128 + signal).
EXIT_INPUT, EXIT_BUG, EXIT_SIGINT, EXIT_SIGTERM = 2, 1, 130, 143


def _first_line(exc) -> str:
    msg = str(exc.args[0]) if isinstance(exc, KeyError) and exc.args else str(exc)
    return msg.splitlines()[0] if msg.strip() else type(exc).__name__


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    debug = "--debug" in argv[:argv.index("--")] if "--" in argv else "--debug" in argv
    with cs.interrupts_as_exceptions(), cs.one_line_warnings():
        try:
            try:
                args = build_parser().parse_args(argv)
            except SystemExit as exc:                 # usage error (one line printed) or --help
                if exc.code in (0, None):
                    raise
                return EXIT_INPUT
            args.func(args)
        except (KeyboardInterrupt, cs.Terminated) as exc:
            if debug:
                traceback.print_exc()
            term = isinstance(exc, cs.Terminated)
            print(f"railwb: {'terminated (SIGTERM)' if term else 'interrupted (SIGINT)'}", file=sys.stderr)
            return EXIT_SIGTERM if term else EXIT_SIGINT
        except MemoryError:
            if debug:
                raise
            print("railwb: error: out of memory; use coarser grids (see README, Errors and limits)",
                  file=sys.stderr)
            return EXIT_INPUT
        except (ValueError, TypeError, KeyError, OSError) as exc:
            if debug:
                raise
            print(f"railwb: error: {_first_line(exc)}", file=sys.stderr)
            return EXIT_INPUT
        except Exception as exc:                      # a bug: say so in one line
            if debug:
                raise
            print(f"railwb: internal error: {type(exc).__name__}: {_first_line(exc)} "
                  "(run with --debug for the traceback)", file=sys.stderr)
            return EXIT_BUG
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""``railwb simulate``: the study's designs driven down a track (time domain).

    railwb simulate [STUDY] --track random|curve|FILE.csv --speed '100 mph' [--duration 60]
                    [--seed 1] [--dt 0.001] [--sample-rate 500] [--design N] [--json] [-o DIR]

The curve and random tracks are the study's ``[simulation]`` ones
(:mod:`workbench.app.study_simulation`); limits and the sample rate too, unless given here.
``-o DIR`` writes one CSV of every signal per design (units in the header) and
``metrics.json``.
"""
from __future__ import annotations

import csv
import dataclasses
import json
from pathlib import Path

from plants import validation
from plants.units import MPH

from workbench.app import cli_support as cs
from workbench.app.cli_support import designs as _designs
from workbench.app.cli_support import emit as _emit
from workbench.app.cli_support import study_of as _study
from workbench.app.report.markdown import slug


def cmd_simulate(args):
    from workbench.parallel import executor
    with executor(cs.scheduler_of(args)):            # the study's syntheses and one task per design's run
        _simulate(args)


def _simulate(args):
    from workbench.app.study_time import curve_of, random_of
    from workbench.timedomain import tracks as T
    study = _study(args)
    spec = study.simulation
    if args.dt is not None or args.sample_rate is not None:
        spec = dataclasses.replace(spec, dt_s=args.dt if args.dt is not None else spec.dt_s,
                                   sample_rate_hz=args.sample_rate if args.sample_rate is not None
                                   else spec.sample_rate_hz)
    V = args.speed if args.speed is not None else study.speeds[0]
    kind = args.track
    if kind == "random":
        if args.seed is not None:
            spec = dataclasses.replace(spec, random=dict(spec.random, seed=args.seed))
        duration = args.duration if args.duration is not None else spec.random["duration_s"]
        spec = dataclasses.replace(spec, random=dict(spec.random, duration_s=duration))
        track, warm = random_of(spec, V), spec.random["warmup_s"]
    else:
        if args.seed is not None:
            raise ValueError("--seed: only a random track has a seed")
        track = curve_of(spec) if kind == "curve" else T.read_track_csv(kind)
        duration, warm = args.duration, 0.0
    out = Path(args.output) if args.output else None
    if out is not None and out.exists() and any(out.iterdir()) and not args.force:
        raise ValueError(f"-o/--output {out}: the directory exists and is not empty; use --force to write into it")
    from workbench.app.report.design_task import plain_design
    from workbench.parallel import pmap
    lite = dataclasses.replace(study, designs=[])
    tasks = [(plain_design(d), lite, track, V, spec, duration, warm, out is not None)
             for d in _designs(study, args.design)]
    data, lines = [], []
    done = pmap(_run_task, tasks, label="simulate", progress=False)       # one unit of work per design
    for (plain, *_), (row, summary, text) in zip(tasks, done):
        if "fault" in row:
            raise ValueError(f"design {row['design']!r}: {row['fault']}")
        data.append(row)
        lines += summary
        if text is not None:
            out.mkdir(parents=True, exist_ok=True)
            (out / f"{slug(row['design'])}.csv").write_text(text, newline="")
    if out is not None:
        (out / "metrics.json").write_text(json.dumps(validation.json_safe(data), indent=1, sort_keys=True) + "\n")
        lines.append(f"wrote {out}/metrics.json and one CSV per design")
    _emit(args, data, "\n".join(lines))


def _run_task(task):
    """One design's run (a unit of work): ``(plain design, study without designs, track,
    speed, spec, duration, warm-up, with CSV)`` → (its JSON row, summary lines, CSV text or
    None); a run that is not defined is ``{"design", "fault"}``."""
    import io

    from workbench.app.report.design_task import design_of
    from workbench.app.study_time import run, stable_at
    plain, _study, track, V, spec, duration, warm, with_csv = task
    d = design_of(plain)
    if not stable_at(d, V):
        why = "unstable closed loop at this speed: no bounded run"
        return {"design": d.name, "error": why}, [f"{d.name}: {why}"], None
    h = run(d, track, V, spec, duration_s=duration, warmup_s=warm)
    if isinstance(h, str):
        return {"design": d.name, "fault": h}, [], None
    text = None
    if with_csv:
        buf = io.StringIO(newline="")
        _write_csv(h, buf)
        text = buf.getvalue()
    return {"design": d.name, **h.to_dict()}, _summary(d.name, h), text


def _summary(name, h) -> list:
    m = h.metrics
    V = h.settings["speed_m_s"]
    if "tracking" not in m:
        return [f"{name} at {V / MPH:.0f} mph: {m.get('note', 'no metrics')}"]
    te = max(e["rms_m"] for e in m["tracking"].values())
    acc = max(e["rms_m_s2"] for e in m["carbody"].values())
    torque = max([e.get("peak_n_m", 0.0) for e in m["actuators"].values()] or [0.0])
    lines = [f"{name} at {V / MPH:.0f} mph ({V:.4g} m/s), {h.settings['duration_s']:.4g} s, dt "
             f"{h.settings['dt_s']:.3g} s ({h.settings['mode']}):",
             f"  RMS tracking error {1e3 * te:.3f} mm (worst truck); RMS carbody acceleration {acc:.4f} m/s²; "
             f"peak yaw torque {1e-3 * torque:.4g} kN·m"]
    p95 = [e["en12299_p95_m_s2"] for e in m["carbody"].values() if "en12299_p95_m_s2" in e]
    if p95:
        lines.append(f"  EN 12299 lateral a_YP95 {max(p95):.4f} m/s² (worst location)")
    if "curve" in m:
        for t, e in m["curve"]["trucks"].items():
            lines.append(f"  {t}: peak y_b {1e3 * e['peak_y_b_m']:.2f} mm, steady curving {1e3 * e['steady_y_b_m']:.2f} mm"
                         f" (y_b·R {e['steady_y_b_R_m2']:.4g} m²)")
    fl = [e for e in m["wheelsets"].values() if e["flange_contacts"]]
    if fl:
        lines.append(f"  flange contacts: {sum(e['flange_contacts'] for e in fl)}, peak Y/Q "
                     f"{max(e['peak_y_q'] for e in m['wheelsets'].values()):.3f}")
    return lines


def _write_csv(h, fh):
    names = list(h.signals)
    w = csv.writer(fh)
    w.writerow(["t [s]", "x_lead [m]"] + [f"{k} [{h.units[k] or '1'}]" for k in names])
    cols = [h.t_s, h.x_m] + [h.signals[k] for k in names]
    for row in zip(*cols):
        w.writerow([f"{v:.9g}" for v in row])


def register(sub, common):
    """Add ``simulate`` to the subcommands."""
    p = sub.add_parser("simulate", help="time-domain run on a random track, a curve entry or a measured track")
    common(p)
    p.add_argument("--track", default="random",
                   help="random (the study's spectrum), curve (the study's curve entry) or FILE.csv")
    p.add_argument("--speed", type=cs.speed, default=None, help="m/s, or with a unit ('100 mph'); default: "
                   "the study's first speed")
    p.add_argument("--duration", type=_positive("--duration", "s"), default=None,
                   help="recorded duration, s (default: the study's, or to the end of the track)")
    p.add_argument("--seed", type=_whole, default=None, help="seed of the random track")
    p.add_argument("--dt", type=_positive("--dt", "s"), default=None, help="time step, s (default: the step rule)")
    p.add_argument("--sample-rate", type=_positive("--sample-rate", "Hz"), default=None,
                   help="run designed controllers digitally at this rate, Hz")
    p.add_argument("-o", "--output", default=None, help="directory for one CSV per design and metrics.json")
    p.add_argument("--force", action="store_true", help="write into a non-empty --output directory")
    p.add_argument("--scheduler", default=None,
                   help="where the designs' runs go: serial, local (a dask LocalCluster) or tcp://HOST:PORT "
                        "(default: the study's study.scheduler, else RAILWB_SCHEDULER, else serial)")
    p.set_defaults(func=cmd_simulate)


def _positive(option, unit):
    import argparse

    def parse(text):
        v = validation.parse_positive(text)
        if v is None:
            raise argparse.ArgumentTypeError(f"expected a finite number > 0 in {unit}, got {text!r}")
        return v
    parse.__name__ = option
    return parse


def _whole(text):
    import argparse
    try:
        v = int(text)
    except ValueError:
        v = -1
    if v < 0:
        raise argparse.ArgumentTypeError(f"expected a whole number >= 0, got {text!r}")
    return v

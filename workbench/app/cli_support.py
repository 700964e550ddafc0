"""Plumbing of the ``railwb`` command line: a parser whose errors are one line, option
types that name what they expect, one-line warnings, and interrupts (Ctrl-C, SIGTERM)
that end the run cleanly (status 130 / 143) after the report writer has removed its
temporary directory."""
from __future__ import annotations

import argparse
import json
import math
import os
import signal
import sys
import warnings
from contextlib import contextmanager

import numpy as np

from plants.errors import ParameterError
from plants.units import speed_to_si

from plants import validation


class OneLineParser(argparse.ArgumentParser):
    """argparse with its usage errors as one line ``railwb: error: …`` (status 2)."""

    def error(self, message):
        self.exit(2, f"railwb: error: {message} (see '{self.prog} --help')\n")


class Terminated(BaseException):
    """SIGTERM, raised in the main thread so that clean-up code runs (like KeyboardInterrupt)."""


@contextmanager
def interrupts_as_exceptions():
    """SIGINT → KeyboardInterrupt, SIGTERM → :class:`Terminated`; after the first
    signal both are ignored, so a second one cannot cut the clean-up short.  A child
    process forked meanwhile (a SLICOT call) inherits the handler until it installs its
    own; a signal in that window ends the child at once and quietly (status 128 + signal),
    not with the traceback of an exception raised in it."""
    owner = os.getpid()

    def handler(signum, frame):
        if os.getpid() != owner:                # a forked child: not the place for clean-up
            os._exit(128 + signum)
        for s in (signal.SIGINT, signal.SIGTERM):
            signal.signal(s, signal.SIG_IGN)
        raise KeyboardInterrupt if signum == signal.SIGINT else Terminated

    old = {}
    try:
        for s in (signal.SIGINT, signal.SIGTERM):
            old[s] = signal.signal(s, handler)
    except ValueError:                      # not the main thread: leave signals alone
        pass
    try:
        yield
    finally:
        for s, h in old.items():
            signal.signal(s, h)


@contextmanager
def one_line_warnings(stream=None):
    """Show each warning as one line ``railwb: warning: …`` on stderr."""
    def show(message, category, filename, lineno, file=None, line=None):
        print(f"railwb: warning: {str(message).splitlines()[0]}", file=stream or sys.stderr)

    with warnings.catch_warnings():
        warnings.simplefilter("default")
        warnings.showwarning = show
        yield


def frequency_hz(text: str) -> float:
    """Option type: a finite frequency > 0 in Hz, within validation.FREQUENCY_RANGE_HZ."""
    v = validation.parse_positive(text)
    if v is None:
        raise argparse.ArgumentTypeError(f"expected a finite frequency > 0 in Hz, got {text!r}")
    lo, hi = validation.FREQUENCY_RANGE_HZ
    if not lo <= v <= hi:
        raise argparse.ArgumentTypeError(f"expected a frequency in {lo:g}–{hi:g} Hz, got {text!r}")
    return v


def frequency_count(text: str) -> int:
    """Option type: a whole number of frequencies >= 2."""
    try:
        n = int(text)
    except ValueError:
        n = 0
    if n < 2:
        raise argparse.ArgumentTypeError(f"expected a whole number of frequencies >= 2, got {text!r}")
    return n


def speed(text: str) -> float:
    """Option type: a speed > 0, a number in m/s or with its unit ('100 mph')."""
    try:
        return speed_to_si(float(text) if is_number(text) else text, "speed")
    except ParameterError:
        raise argparse.ArgumentTypeError(f"expected a speed > 0 in m/s or with its unit (e.g. '100 mph'), "
                                         f"got {text!r}") from None


def is_number(text) -> bool:
    try:
        float(text)
        return True
    except ValueError:
        return False


def grid(text: str, option: str, *, positive: bool = False) -> np.ndarray:
    """LOW:HIGH:COUNT → COUNT evenly spaced values (finite; > 0 with ``positive``), with
    COUNT within the 'parameter_values' cap."""
    parts = text.split(":")
    try:
        lo, hi, n = (float(x) for x in parts)
    except ValueError:
        raise ValueError(f"{option} {text!r}: expected LOW:HIGH:COUNT, e.g. 0:11:56") from None
    if not (math.isfinite(lo) and math.isfinite(hi)):
        raise ValueError(f"{option} {text!r}: LOW and HIGH must be finite numbers")
    if not (math.isfinite(n) and n >= 2 and n == int(n)):
        raise ValueError(f"{option} {text!r}: COUNT must be a whole number >= 2")
    if lo == hi:
        raise ValueError(f"{option} {text!r}: LOW and HIGH must differ")
    if positive and not (lo > 0 and hi > 0):
        raise ValueError(f"{option} {text!r}: speeds must be > 0 m/s")
    validation.check_size(f"{option} {text!r}", int(n), "parameter_values")
    return np.linspace(lo, hi, int(n))


def study_of(args):
    """The study named on the command line (the embedded default without one)."""
    from workbench.app.study import load_study
    return load_study(args.study)


def scheduler_of(args):
    """The scheduler of a command that reads a study: ``--scheduler``, else the study file's
    ``study.scheduler`` (read before the study, whose syntheses then run on it), else None
    (``RAILWB_SCHEDULER`` or serial).  A malformed file or value is left to the study
    reader, whose error names the key."""
    if getattr(args, "scheduler", None) is not None:
        return args.scheduler
    if getattr(args, "study", None) is None:
        return None
    from plants.loading import read_toml
    from workbench.parallel import scheduler_from
    try:
        value = (read_toml(args.study).get("study") or {}).get("scheduler")
        scheduler_from(value)
    except (ValueError, TypeError, OSError, AttributeError):
        return None
    return value


def designs(study, which):
    """The designs chosen by ``--design`` (indices or names), all without it."""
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


def _jsonable(obj):
    """Objects json cannot write as they are (a Path, a VehicleParams): their text or dict."""
    if hasattr(obj, "to_dict"):
        return validation.json_safe(obj.to_dict())
    try:
        return validation.json_safe(float(obj))
    except (TypeError, ValueError):
        return str(obj)


def emit(args, data, text):
    """``--json``: the data; otherwise the text."""
    if args.json:                 # strict JSON: NaN as null, ±inf as "inf"/"-inf" (validation.json_safe)
        print(json.dumps(validation.json_safe(data), indent=1, sort_keys=True, allow_nan=False, default=_jsonable))
    else:
        print(text)

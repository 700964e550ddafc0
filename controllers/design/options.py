"""Argument checks shared by the design routines: each failure is one
:class:`plants.ModelError` naming the argument, the value and what was expected, raised
before any synthesis starts."""
from __future__ import annotations

import math

import numpy as np

from plants import ModelError, SignalError
from plants.units import speed_to_si, to_si

from . import signals


def error_text(exc) -> str:
    """One line saying what a solver's exception says: its message with the line breaks
    and runs of spaces collapsed (SLICOT's messages start with a newline, so their first
    line is empty), or its type and error code (``info``) when it says nothing."""
    msg = " ".join(str(exc).split())
    if not msg:
        info = getattr(exc, "info", None)
        msg = "no message" + ("" if info is None else f", SLICOT info = {info}")
    return f"{type(exc).__name__}: {msg}"


def number(value, name, *, unit="", lo=None, hi=None, lo_open=True, hi_open=True, allow_none=False):
    """``value`` as a finite float within (lo, hi) (open or closed ends); a string with a
    unit is converted to ``unit`` (SI)."""
    if value is None and allow_none:
        return None
    if isinstance(value, str) and unit:
        value = to_si(value, unit, name)
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ModelError(f"{name} = {value!r}: expected a number{f' ({unit})' if unit else ''}")
    v = float(value)
    bad = not math.isfinite(v)
    if lo is not None:
        bad |= v <= lo if lo_open else v < lo
    if hi is not None:
        bad |= v >= hi if hi_open else v > hi
    if bad:
        rng = (f"{'(' if lo_open else '['}{'-inf' if lo is None else f'{lo:g}'}, "
               f"{'inf' if hi is None else f'{hi:g}'}{')' if hi_open else ']'}")
        raise ModelError(f"{name} = {value!r}: expected a finite number in {rng}{f' {unit}' if unit else ''}")
    return v


def whole(value, name, lo=1):
    """A whole number ≥ ``lo``."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)) or value < lo:
        raise ModelError(f"{name} = {value!r}: expected a whole number ≥ {lo}")
    return int(value)


def flag(value, name):
    if not isinstance(value, (bool, np.bool_)):
        raise ModelError(f"{name} = {value!r}: expected True or False")
    return bool(value)


def names(value, name):
    """A non-empty list of distinct strings (a bare string is refused, not iterated)."""
    if isinstance(value, str) or not hasattr(value, "__iter__"):
        raise ModelError(f"{name} = {value!r}: expected a list of names, e.g. [{value!r}]"
                         if isinstance(value, str) else f"{name} = {value!r}: expected a list of names")
    out = list(value)
    if not out or not all(isinstance(x, str) for x in out) or len(set(out)) != len(out):
        raise ModelError(f"{name} = {value!r}: expected distinct names (text), at least one")
    return out


def speed_pair(value, name):
    """(low, high) in m/s with 0 < low < high."""
    if isinstance(value, str) or not hasattr(value, "__len__") or len(value) != 2:
        raise ModelError(f"{name} = {value!r}: expected (low, high), e.g. ('20 ft/s', '600 ft/s')")
    lo, hi = (speed_to_si(v, f"{name}[{i}]") for i, v in enumerate(value))
    if not 0 < lo < hi:
        raise ModelError(f"{name} = {value!r}: expected 0 < low < high")
    return lo, hi


def speed_list(value, name):
    """A non-empty list of speeds in m/s (a bare string is refused: give a list)."""
    if isinstance(value, str) or not hasattr(value, "__len__") or len(value) == 0:
        raise ModelError(f"{name} = {value!r}: expected a non-empty list of speeds, e.g. ['100 mph']")
    return [speed_to_si(v, f"{name}[{i}]") for i, v in enumerate(value)]


def noise_levels(sensors, noise, name="noise"):
    """{sensor: one-sided noise ASD in SI/√Hz} for ``sensors`` from the user's ``noise``
    (sensor name → number or unit string; keys must be among ``sensors``), defaults from
    :data:`signals.SENSORS`; every level finite and > 0."""
    if noise is None:
        noise = {}
    if not hasattr(noise, "items"):
        raise ModelError(f"{name} = {noise!r}: expected a table {{sensor: level}}")
    unknown = sorted(set(noise) - set(sensors))
    if unknown:
        raise SignalError(f"{name}: {unknown[0]!r} is not one of the problem's sensors {list(sensors)}")
    out = {}
    for s in sensors:
        unit, default, _ = signals.SENSORS[signals.kind(s)]
        v = to_si(noise.get(s, default), f"{unit}/Hz**0.5", f"{name}.{s}")
        if not (math.isfinite(v) and v > 0):
            raise ModelError(f"{name}.{s} = {v!r}: must be finite and > 0 (a noiseless sensor makes the "
                             "estimation problem singular)")
        out[s] = v
    return out

"""Plausibility of vehicle parameters: a warning (not an error) for values orders of
magnitude outside rail practice, which are usually a unit slip (e.g. K_b = 1e300 gives
modes at 1e147 Hz).

"Rail practice" for each field is the thesis's own value (Table 3-5 baseline; for the
fields that are zero there, K_L from Table 3-5's profiled-wheel value and B_b from the
Ch. 8 example vehicle) divided or multiplied by :data:`FACTOR`.  Zero is always
plausible for the fields that may be zero (no spring, no damper, no conicity).
"""
from __future__ import annotations

import sys
import warnings
from functools import lru_cache

from .errors import PlausibilityWarning

#: Width of the plausible range either side of the thesis value (×/÷).
FACTOR = 1e3


@lru_cache(maxsize=4)
def _reference(units: tuple) -> dict:
    from .thesis_values import B_B_EXAMPLE, K_L_RIW, TABLE_3_5
    from .units import to_si
    table = {**TABLE_3_5, "K_L": K_L_RIW, "B_b": B_B_EXAMPLE}
    units = dict(units)
    return {name: to_si(value, units[name], name) for name, value in table.items()}


def reference_values(units: dict) -> dict:
    """Field name -> the thesis's value in SI (see the module docstring), ``units`` the
    fields' SI units (:func:`plants.params.field_units`)."""
    return _reference(tuple(sorted(units.items())))


def plausible_range(name: str, units: dict) -> tuple[float, float]:
    """(low, high) in SI of the field ``name``: the thesis value ÷/× :data:`FACTOR`."""
    ref = reference_values(units)[name]
    return ref / FACTOR, ref * FACTOR


def _outside_level() -> int:
    """stacklevel of the first caller outside this package and ``dataclasses``."""
    level, frame = 1, sys._getframe(1)
    while frame is not None and frame.f_globals.get("__name__", "").split(".")[0] in ("plants", "dataclasses"):
        frame, level = frame.f_back, level + 1
    return level


def warn_implausible(params, units: dict) -> list[str]:
    """Warn (:class:`PlausibilityWarning`) for each nonzero field of ``params`` outside its
    plausible range (``units``: each field's SI unit); returns the messages."""
    out = []
    for name, value in params.to_dict().items():
        if value is None or value == 0.0:
            continue
        lo, hi = plausible_range(name, units)
        if not lo <= value <= hi:
            unit = units[name] or "dimensionless"
            out.append(f"{name} = {value:.4g} {unit} is outside rail practice ({lo:.3g} … {hi:.3g} "
                       f"{unit}: the thesis's value ÷/× {FACTOR:g}); check the value and its unit")
    for msg in out:
        warnings.warn(msg, PlausibilityWarning, stacklevel=_outside_level())
    return out

"""Unit handling at the edges of the workbench (pint).

Inside the workbench every number is SI.  This module is the one place that
turns quantities written in the thesis's units (slug, inch, ft, mph, lbf) or in
a study file into SI floats.
"""
from __future__ import annotations

import math
from numbers import Real

import numpy as np
import pint

from .errors import ParameterError

#: The workbench's single unit registry.  Radians are dimensionless in pint,
#: so a yaw stiffness in ``slug*inch**2/s**2`` converts to ``N*m`` (per rad).
ureg = pint.UnitRegistry()
Q_ = ureg.Quantity

MPH = 0.44704  # m/s per mph, exact
FT = 0.3048  # m per ft, exact
INCH = 0.0254  # m per inch, exact
G_ACCEL = 9.80665  # m/s^2, standard gravity (ISO 80000-3)


def show(value) -> str:
    """``repr`` of a value for an error message, numpy scalars shown as plain numbers."""
    if isinstance(value, np.generic):
        value = value.item()
    return repr(value)


def to_si(value, si_unit: str, name: str) -> float:
    """Convert ``value`` to a float in ``si_unit``.

    ``value`` may be a real number (taken as already SI), a ``pint`` quantity,
    or a string such as ``"1.591e6 slug*inch**2"``.  A wrong dimension, an
    unparsable string or a non-finite number raises :class:`ParameterError`
    naming ``name``.
    """
    if isinstance(value, bool):
        raise ParameterError(f"{name}: expected a number or a quantity with units, got {value!r}")
    if isinstance(value, Real):
        out = float(value)
    else:
        if isinstance(value, str):
            try:
                q = ureg.Quantity(value)
            except Exception as exc:  # pint raises several types for bad strings
                raise ParameterError(
                    f"{name}: cannot read {value!r} as a quantity ({exc}); "
                    + (f"expected something like '1.0 {si_unit}'" if si_unit else "expected a number")
                ) from None
        elif isinstance(value, pint.Quantity):
            q = value
        else:
            raise ParameterError(
                f"{name}: expected a number (SI, {si_unit or 'dimensionless'}) or a quantity with units, got {show(value)}"
            )
        if not isinstance(q, pint.Quantity):  # a bare number written as a string
            q = Q_(float(q), "")
        target = ureg.Unit(si_unit) if si_unit else ureg.dimensionless
        if q.dimensionality != Q_(1, target).dimensionality:
            raise ParameterError(
                f"{name}: {value!r} has dimension {q.dimensionality}, "
                f"expected {Q_(1, target).dimensionality} (e.g. {si_unit or 'dimensionless'})"
            )
        out = float(q.to(target).magnitude)
    if not math.isfinite(out):
        raise ParameterError(f"{name} = {show(value)}: must be finite")
    return out


def speed_to_si(speed, name: str = "speed") -> float:
    """Forward speed in m/s from a number (m/s), a pint quantity or a string ('100 mph').

    The speed must be finite and > 0 (the creep forces go as 1/V); anything else raises
    :class:`ParameterError` naming ``name``.
    """
    v = to_si(speed, "m/s", name)
    if not v > 0:
        raise ParameterError(f"{name} = {show(speed)}: must be > 0 m/s (the creep forces go as 1/V)")
    return v


def speeds_to_si(speeds, name: str = "speeds") -> np.ndarray:
    """Forward speeds in m/s as a 1-D float array.

    ``speeds`` is one speed or a sequence (list, tuple, array) mixing numbers (m/s),
    pint quantities and strings ('100 mph'), or a pint array quantity.  Every speed
    must be finite and > 0; an empty or nested sequence, a wrong dimension, or a bad
    element raises :class:`ParameterError` naming ``name[i]`` and the value.
    """
    if isinstance(speeds, pint.Quantity) and np.ndim(speeds.magnitude) > 0:
        if speeds.dimensionality != Q_(1, "m/s").dimensionality:
            raise ParameterError(f"{name}: {speeds!r} has dimension {speeds.dimensionality}, "
                                 "expected a speed (e.g. m/s or mph)")
        speeds = list(np.asarray(speeds.to("m/s").magnitude, dtype=float).ravel()) \
            if np.ndim(speeds.magnitude) == 1 else speeds.to("m/s").magnitude
    if isinstance(speeds, (str, bytes, pint.Quantity)) or (
            not isinstance(speeds, (list, tuple, np.ndarray)) and np.ndim(speeds) == 0):
        return np.array([speed_to_si(speeds, name)])
    if isinstance(speeds, np.ndarray) and speeds.dtype.kind in "iuf":
        arr = speeds.astype(float)
        if arr.ndim != 1:
            raise ParameterError(f"{name}: expected a 1-D list of speeds, got an array of shape {arr.shape}")
        bad = np.flatnonzero(~(np.isfinite(arr) & (arr > 0)))
        if bad.size:
            speed_to_si(arr[int(bad[0])], f"{name}[{int(bad[0])}]")      # raises, with the same words
    else:
        try:
            items = list(speeds)
        except TypeError:
            raise ParameterError(f"{name}: expected a speed or a list of speeds, got {speeds!r}") from None
        arr = np.empty(len(items))
        for i, v in enumerate(items):
            if isinstance(v, (list, tuple, np.ndarray)):
                raise ParameterError(f"{name}[{i}] = {v!r}: expected one speed, got a sequence")
            arr[i] = speed_to_si(v, f"{name}[{i}]")
    if arr.size == 0:
        raise ParameterError(f"{name}: expected at least one speed, got none")
    return arr

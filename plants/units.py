"""Unit handling at the edges of the workbench (pint).

Inside the workbench every number is SI.  This module is the one place that
turns quantities written in the thesis's units (slug, inch, ft, mph, lbf) or in
a study file into SI floats.
"""
from __future__ import annotations

import math
from numbers import Real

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
                    f"expected something like '1.0 {si_unit}'"
                ) from None
        elif isinstance(value, pint.Quantity):
            q = value
        else:
            raise ParameterError(
                f"{name}: expected a number (SI, {si_unit}) or a quantity with units, got {value!r}"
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
        raise ParameterError(f"{name}: value {value!r} is not finite")
    return out


def speed_to_si(speed) -> float:
    """Forward speed in m/s from a number (m/s), a pint quantity or a string ('100 mph')."""
    return to_si(speed, "m/s", "speed")

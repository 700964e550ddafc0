"""Structure of the thesis's general secondary controller (Eqs. 6.2.1–6.2.2).

For truck *i* (attachment point lateral displacement y_cbi = y_c ± Lφ_c)::

    T_bci = -D1 y_bi + D2 y_cbi - D3 ẏ_bi + D4 ẏ_cbi - D5 ÿ_bi + D6 ÿ_cbi
            - D16 φ_c - D17 φ̇_c - D18 φ̈_c
    F_bci = -D7 φ_bi + D8 φ_c - D9 φ̇_bi + D10 φ̇_c - D11 φ̈_bi + D12 φ̈_c
            - D13 y_cbi - D14 ẏ_cbi - D15 ÿ_cbi

(the dots lost in the OCR restored as in THESIS_NOTES §2).  The actuators are
massless: what acts on the truck acts oppositely on the carbody.  This module
only knows the law's *shape*; named special cases live in ``controllers``.
"""
from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from .errors import ModelError, ParameterError
from .units import to_si

GAIN_NAMES = tuple(f"D{i}" for i in range(1, 19))

#: SI unit of each gain (torque per lateral motion, force per yaw motion, ...).
GAIN_UNITS = {
    "D1": "N", "D2": "N", "D3": "N*s", "D4": "N*s", "D5": "N*s**2", "D6": "N*s**2",
    "D7": "N", "D8": "N", "D9": "N*s", "D10": "N*s", "D11": "N*s**2", "D12": "N*s**2",
    "D13": "N/m", "D14": "N*s/m", "D15": "kg",
    "D16": "N*m", "D17": "N*m*s", "D18": "kg*m**2",
}

#: (actuator, derivative order, sensed signal, sign) for each gain.
#: signal: 'y_b' truck lateral, 'y_cb' carbody at attachment point,
#: 'phi_b' truck yaw, 'phi_c' carbody yaw.
GAIN_TERMS = {
    "D1": ("T", 0, "y_b", -1), "D2": ("T", 0, "y_cb", +1),
    "D3": ("T", 1, "y_b", -1), "D4": ("T", 1, "y_cb", +1),
    "D5": ("T", 2, "y_b", -1), "D6": ("T", 2, "y_cb", +1),
    "D7": ("F", 0, "phi_b", -1), "D8": ("F", 0, "phi_c", +1),
    "D9": ("F", 1, "phi_b", -1), "D10": ("F", 1, "phi_c", +1),
    "D11": ("F", 2, "phi_b", -1), "D12": ("F", 2, "phi_c", +1),
    "D13": ("F", 0, "y_cb", -1), "D14": ("F", 1, "y_cb", -1), "D15": ("F", 2, "y_cb", -1),
    "D16": ("T", 0, "phi_c", -1), "D17": ("T", 1, "phi_c", -1), "D18": ("T", 2, "phi_c", -1),
}


def gain_vector(gains) -> np.ndarray:
    """The 18 gains D1…D18 (SI) as an array.

    ``gains`` may be ``None`` (no control), a mapping ``{"D1": value, ...}``
    (absent gains are zero; a value is a number in SI, a pint quantity or a string with
    its unit, e.g. ``"1e6 N"``), an object with ``to_dict()`` returning such a mapping,
    or a sequence of 18 numbers.  Unknown names raise :class:`ModelError`; values that
    are not numbers, of the wrong dimension or not finite raise :class:`ModelError`
    naming the gain.
    """
    if gains is None:
        return np.zeros(18)
    if not isinstance(gains, Mapping) and hasattr(gains, "to_dict"):
        gains = gains.to_dict()
    if isinstance(gains, Mapping):
        unknown = sorted(set(gains) - set(GAIN_NAMES))
        if unknown:
            raise ModelError(f"gains: unknown gain name(s) {unknown}; valid names are D1…D18")
        try:
            vec = np.array([to_si(gains.get(n, 0.0), GAIN_UNITS[n], f"gains.{n}") for n in GAIN_NAMES])
        except ParameterError as exc:
            raise ModelError(str(exc)) from None
    elif (isinstance(gains, Sequence) and not isinstance(gains, (str, bytes))) or isinstance(gains, np.ndarray):
        try:
            vec = np.asarray(gains, dtype=float).ravel()
        except (TypeError, ValueError):
            raise ModelError(f"gains: expected 18 numbers D1…D18 (SI), got {gains!r}") from None
        if vec.size != 18:
            raise ModelError(f"gains: expected 18 values D1…D18, got {vec.size}")
    else:
        raise ModelError(f"gains: expected a mapping of D1…D18, got {type(gains).__name__}")
    bad = [GAIN_NAMES[i] for i in np.flatnonzero(~np.isfinite(vec))]
    if bad:
        raise ModelError(f"gains: {bad[0]} = {vec[GAIN_NAMES.index(bad[0])]!r} is not finite")
    return vec

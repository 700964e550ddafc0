"""Relative-steering active controller (thesis Ch. 7)."""
from __future__ import annotations

import math

from plants import ModelError

from .gains import GeneralGains


def steering_scale(params) -> float:
    """4 f h α / r_0, N — the unit of ε1 (Eq. 7.1.4)."""
    return 4.0 * params.f * params.h * params.alpha / params.r_0


def relative_steering(params, eps=(1.0, 0.0, 0.0)) -> GeneralGains:
    """Gains of the relative-sensing steering controller, Eqs. 7.1.1–7.1.6.

    D1 = ε1·4fhα/r_0 (N), D3 = ε2·(4fhα/r_0)·0.1 s, D5 = ε3·(4fhα/r_0)·0.01 s²,
    with D2 = D1, D4 = D3, D6 = D5 (relative sensing) and all other gains zero:
    T_bc = −D1 (y_b − y_cb) − D3 (ẏ_b − ẏ_cb) − D5 (ÿ_b − ÿ_cb).
    """
    try:
        e1, e2, e3 = (float(x) for x in eps)
    except (TypeError, ValueError):
        raise ModelError(f"eps = {eps!r}: expected three numbers (ε1, ε2, ε3)") from None
    if not all(math.isfinite(x) for x in (e1, e2, e3)):
        raise ModelError(f"eps = {eps!r}: must be finite")
    s = steering_scale(params)
    D1, D3, D5 = e1 * s, e2 * s * 0.1, e3 * s * 0.01
    return GeneralGains({"D1": D1, "D2": D1, "D3": D3, "D4": D3, "D5": D5, "D6": D5},
                        origin=f"relative steering eps=({e1:g}, {e2:g}, {e3:g})")

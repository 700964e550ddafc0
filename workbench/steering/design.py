"""A steering law as a study design: :func:`workbench.steering.law.steering_law` on a
base design, with the pure-rolling claim re-checked by a second path before it is said."""
from __future__ import annotations

import re

from controllers.design import Design
from plants import ModelError
from plants.units import FT, MPH

from workbench.analysis.curving import steady_curving
from workbench.steering.law import DEFAULT_SEPARATE_HZ, DEFAULT_STEER_HZ, SEPARATED, steering_law

__all__ = ["steering_design", "CHECK_SPEEDS_M_S", "PURE_ROLLING_TOL"]

#: Speeds at which the steady curving of a steering design is re-checked (m/s): 20 ft/s,
#: 100, 150, 200 mph and 600 ft/s.
CHECK_SPEEDS_M_S = (20 * FT, 100 * MPH, 150 * MPH, 200 * MPH, 600 * FT)
#: Relative departure from r₀h/α accepted by the re-check: the two paths (the quasi-static
#: torques solved on the bare vehicle, the closed loop's own equilibrium K q = F) agree to
#: rounding when the base law has no gain at DC on positions and gyros.
PURE_ROLLING_TOL = 1e-6


def steering_design(base, family, *, steer_hz=DEFAULT_STEER_HZ, separate_hz=DEFAULT_SEPARATE_HZ,
                    separate=SEPARATED, fade=True, trim=1.0, name=None) -> Design:
    """``base`` (a :class:`controllers.design.Design`) with a steering path to pure rolling.

    Parameters
    ----------
    base : Design
        The feedback law (a whole-range fixed or scheduled design).
    family : mapping
        The bare vehicle (``params``, ``carbody``, ``truck`` = 'rc', ``yaw_secondary``).
    steer_hz, separate_hz, separate, fade, trim
        As for :func:`workbench.steering.law.steering_law`.
    name : str, optional
        Default: ``"<base name> + steering"``.

    Returns
    -------
    Design
        ``method = 'steering'``; ``info`` holds the corners, the base's name and
        ``pure_rolling``: y_b·R/(r₀h/α) per truck at :data:`CHECK_SPEEDS_M_S` from
        :func:`workbench.analysis.curving.steady_curving` (the closed loop's equilibrium,
        a path independent of the quasi-static solve that set the gains).

    Raises
    ------
    ModelError
        If the closed loop does not curve at r₀h/α within :data:`PURE_ROLLING_TOL` (a base
        law with gain at DC on positions or gyros), naming the worst speed and truck.
    """
    bare = {k: family[k] for k in ("params", "carbody", "truck", "yaw_secondary") if k in family}
    label = name or f"{base.name} + steering"
    K = steering_law(base, bare, steer_hz=steer_hz, separate_hz=separate_hz, separate=separate, fade=fade, trim=trim,
                     name=re.sub(r"[^0-9A-Za-z_]+", "_", label).strip("_") or "steering")
    target = K.meta["pure_rolling_yR_m2"]
    sc = steady_curving(dict(bare, controller=K), list(CHECK_SPEEDS_M_S))
    ratio = {f"truck{s}": [float(x) / target for x in sc.yR[s]] for s in sc.trucks}
    worst = max(abs(r - 1.0) for rs in ratio.values() for r in rs)
    if not worst <= PURE_ROLLING_TOL:
        raise ModelError(f"{label}: steady curving is not pure rolling (worst |y_b·R/(r₀h/α) − 1| = {worst:.3g}); "
                         "the base law has gain at DC on a position or gyro (give it a wash-out)")
    info = {"solver": "closed form (quasi-static torques)", "status": "pure rolling re-checked",
            "base": base.name, "base_method": base.method, "steer_hz": K.meta["steer_hz"],
            "separate_hz": K.meta["separate_hz"], "separate": K.meta["separate"], "fade": K.meta["fade"],
            "trim": K.meta["trim"],
            "steering_gain_per_estimate": K.meta["steering_gain_per_estimate"],
            "pure_rolling": {"target_yR_m2": target, "speeds_m_s": [float(v) for v in CHECK_SPEEDS_M_S],
                             "ratio": ratio, "worst_departure": float(worst)}}
    return Design(K, "steering", None, info, name=label)

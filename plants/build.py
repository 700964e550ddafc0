"""The builder scripts call: ``plants.build(params, carbody=…, truck=…, speed=…)``."""
from __future__ import annotations

from .assembly import assemble
from .plant import Plant


def build(params, carbody: str = "lmo", truck: str = "rc", yaw_secondary: str = "parallel",
          *, speed, gains=None) -> Plant:
    """Build a vehicle plant at forward speed ``speed``.

    Parameters
    ----------
    params : VehicleParams
    carbody : {'lmo', 'rpb'}
    truck : {'rc', 'riw'}
    yaw_secondary : {'parallel', 'series'}
    speed : float (m/s), pint quantity or str such as ``'100 mph'``; must be > 0.
    gains : mapping of D1…D18 in SI (Eqs. 6.2.1–6.2.2), optional.

    Returns
    -------
    Plant
        Holds M q̈ + C q̇ + K q = F0 w + F1 ẇ + G u; see :class:`plants.Plant`.
    """
    return Plant(assemble(params, carbody, truck, yaw_secondary, gains), speed)

"""The measurements a real bogie carries, and the performance signals of a design problem.

Each sensor is a named output of the vehicle model (``plants`` adds the suffix 1/2 per
truck on the RPB).  The default noise levels are *design assumptions* of a typical
sensor class, not measured data — give your own (one-sided amplitude spectral density,
the sensor's unit per √Hz) through ``DesignProblem(noise={...})`` or a study file.
"""
from __future__ import annotations

import math

from plants import ModelError, SignalError
from plants.units import to_si

#: sensor kind -> (SI unit, assumed one-sided noise ASD in unit/√Hz, what it is)
SENSORS = {
    "dy_rel": ("m", 1e-5, "relative truck–carbody lateral displacement (LVDT)"),
    "dv_rel": ("m/s", 1e-4, "relative truck–carbody lateral velocity"),
    "dphi_rel": ("rad", 1e-5, "relative truck–carbody yaw angle (rotary encoder)"),
    "domega_rel": ("rad/s", 2e-4, "relative truck–carbody yaw rate"),
    "omega_b": ("rad/s", 2e-4, "truck yaw-rate gyro (MEMS class, ≈0.01 °/s/√Hz)"),
    "omega_c": ("rad/s", 2e-4, "carbody yaw-rate gyro (MEMS class)"),
    "a_c": ("m/s**2", 1e-3, "carbody lateral accelerometer over the truck (≈100 µg/√Hz)"),
}

#: sensors whose reading does not depend on θ = 1/V through the model's C(θ) (no truck
#: accelerations): what a θ-independent LPV synthesis may use.  Carbody accelerations are
#: θ-independent too (the creep damping acts on the trucks only), checked in the problem.
RATE_AND_POSITION = ("dy_rel", "dv_rel", "dphi_rel", "domega_rel", "omega_b", "omega_c")


def kind(name: str) -> str:
    """Sensor kind of an output name: 'dy_rel2' -> 'dy_rel', 'a_c1' -> 'a_c'."""
    base = name.rstrip("12") if name not in SENSORS else name
    if base not in SENSORS:
        raise ModelError(f"sensor {name!r}: not a bogie measurement; expected one of "
                         f"{sorted(SENSORS)} (with suffix 1/2 per truck on the RPB)")
    return base


def default_sensors(carbody: str) -> tuple:
    """The realistic set: relative displacement, velocity, yaw angle and rate per truck,
    truck and carbody yaw-rate gyros, carbody lateral accelerometers over each truck."""
    if carbody == "lmo":
        return ("dy_rel", "dv_rel", "dphi_rel", "domega_rel", "omega_b", "a_c")
    out = []
    for s in ("1", "2"):
        out += [f"dy_rel{s}", f"dv_rel{s}", f"dphi_rel{s}", f"domega_rel{s}", f"omega_b{s}"]
    return tuple(out) + ("omega_c", "a_c1", "a_c2")


def default_actuators(carbody: str) -> tuple:
    return ("T_bc",) if carbody == "lmo" else ("T_bc1", "T_bc2")


def ride_locations(carbody: str) -> dict:
    """Performance name -> carbody acceleration output (RPB: front, centre, rear)."""
    if carbody == "lmo":
        return {"ride": "a_c"}
    return {"ride_front": "a_c1", "ride_centre": "a_c", "ride_rear": "a_c2"}


def tracking_outputs(carbody: str) -> tuple:
    return ("te",) if carbody == "lmo" else ("te1", "te2")


def noise_levels(sensors, noise, name="noise"):
    """{sensor: one-sided noise ASD in SI/√Hz} for ``sensors`` from the user's ``noise``
    (sensor name → number or unit string; keys must be among ``sensors``), defaults from
    :data:`SENSORS`; every level finite and > 0."""
    if noise is None:
        noise = {}
    if not hasattr(noise, "items"):
        raise ModelError(f"{name} = {noise!r}: expected a table {{sensor: level}}")
    unknown = sorted(set(noise) - set(sensors))
    if unknown:
        raise SignalError(f"{name}: {unknown[0]!r} is not one of the problem's sensors {list(sensors)}")
    out = {}
    for s in sensors:
        unit, default, _ = SENSORS[kind(s)]
        v = to_si(noise.get(s, default), f"{unit}/Hz**0.5", f"{name}.{s}")
        if not (math.isfinite(v) and v > 0):
            raise ModelError(f"{name}.{s} = {v!r}: must be finite and > 0 (a noiseless sensor makes the "
                             "estimation problem singular)")
        out[s] = v
    return out

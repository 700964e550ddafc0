"""Relative-steering active controller (thesis Ch. 7, §9.4): build, close, summarise.

Prints critical speeds, ASD hunting peak, RMS tracking error, control power and the
loop margins at the yaw-torque actuator at 100 and 200 mph, for the LMO and RPB models.
"""
import plants
import workbench
import controllers

from plants.units import MPH
params = plants.thesis_baseline()
eps = (1.0, 1.0, 0.0)                                   # (ε1, ε2, ε3), Eqs. 7.1.4–7.1.6

for carbody in ("lmo", "rpb"):
    gains = controllers.relative_steering(params, eps)
    family = dict(params=params, carbody=carbody, gains=gains)
    # the same law as a python-control system, closed by signal name:
    K = controllers.relative_steering_controller(params, eps, carbody)
    closed = controllers.close_loop(plants.build(params, carbody, speed=100 * MPH), K)
    print(f"{carbody.upper()}: closed loop has {closed.nstates} states "
          f"(vehicle + Padé delays + rail integrator)")
    summary = workbench.design_summary(family, [100 * MPH, 200 * MPH], speed_range=(1.0, 300.0),
                                       name=f"RC-{carbody.upper()} relative steering eps={eps}")
    print(summary.text())

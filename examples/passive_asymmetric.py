"""Passive asymmetric secondary suspension (thesis Ch. 8, §9.5): build and summarise.

The Ch. 8 example vehicle with κ = (σ_k, σ_b) = (0.25, 0.5); prints critical speeds,
ASD hunting peak, RMS tracking error, control power (the 'active' cross-coupling part)
and the loop margins at the yaw-torque input at 100 and 200 mph, LMO and RPB.
"""
import plants
import workbench
import controllers

from plants.units import MPH
vehicle = plants.thesis_example_vehicle()
params, gains = controllers.passive_asymmetric(vehicle, sigma_k=0.25, sigma_b=0.5)
print(gains)

for carbody in ("lmo", "rpb"):
    family = dict(params=params, carbody=carbody, gains=gains)
    summary = workbench.design_summary(family, [100 * MPH, 200 * MPH], speed_range=(1.0, 300.0),
                                       name=f"RC-{carbody.upper()} passive asymmetric kappa=(0.25, 0.5)")
    print(summary.text())

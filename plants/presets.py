"""Built-in vehicles, written in the thesis's own units and converted with pint.

Values are from Jeffcoat, Table 3-5 (baseline, NTL vehicle) and Ch. 8 (example
vehicle).  See ``shared/THESIS_NOTES.md`` §1.
"""
from __future__ import annotations

from .loading import params_from_mapping
from .params import VehicleParams

#: Table 3-5, rigid conventional truck (K_L = 0), in the thesis's units.
TABLE_3_5 = {
    "m_b": "684.05 slug",
    "m_c": "1300 slug",
    "I_b": "1.591e6 slug*inch**2",
    "I_c": "2.112e8 slug*inch**2",
    "h": "29.528 inch",
    "k": 1.6667,
    "r_0": "17.91 inch",
    "alpha": 0.025,
    "L": "25 ft",
    "delta_R": "5 inch",
    "K_b": "4.196e8 slug*inch**2/s**2",
    "B_b": "0 slug*inch**2/s",
    "K_c": "4.834e4 slug/s**2",
    "B_c": "6.714e3 slug/s",
    "K_L": "0 slug/s**2",
    "f": "2.896e6 lbf",
}

#: Table 3-5 gravitational stiffness for profiled (RIW) wheels, ΔR = 5 in.
K_L_RIW = "3.8367e4 slug/s**2"
#: Ch. 8 example vehicle yaw damping, B_b = B_c (kh)^2 (Eq. 8.1.10).
B_B_EXAMPLE = "1.626e7 slug*inch**2/s"
#: Rail roughness parameter for welded rail in good condition (Eq. 3.11.3).
ROUGHNESS_A = "1.2566e-6 ft"
#: Default speed of the thesis's examples (Table 3-5).
DEFAULT_SPEED = "100 mph"


def thesis_baseline() -> VehicleParams:
    """Baseline NTL vehicle with rigid conventional trucks (Table 3-5, K_L = 0)."""
    return params_from_mapping(TABLE_3_5)


def thesis_riw_baseline() -> VehicleParams:
    """Baseline vehicle for independently rotating wheels: K_L = 3.8367e4 slug/s² (Table 3-5)."""
    return params_from_mapping({**TABLE_3_5, "K_L": K_L_RIW})


def thesis_example_vehicle() -> VehicleParams:
    """Ch. 8 example vehicle: the baseline with B_b = 1.626e7 slug·in²/s (Eq. 8.1.10)."""
    return params_from_mapping({**TABLE_3_5, "B_b": B_B_EXAMPLE})


PRESETS = {
    "thesis_baseline": thesis_baseline,
    "thesis_riw_baseline": thesis_riw_baseline,
    "thesis_example_vehicle": thesis_example_vehicle,
}

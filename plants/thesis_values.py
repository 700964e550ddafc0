"""The thesis's parameter values in its own units (Jeffcoat, Table 3-5 and Ch. 8): data
only, so that both the presets and the plausibility check read them without importing
each other."""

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

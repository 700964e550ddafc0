"""Main job on the embedded default: the thesis baseline's poles and critical speeds.

Run ``python -m workbench``.  (The full command line with reports arrives with
the CLI issue.)
"""
from __future__ import annotations

import sys

import plants

from .stability import critical_speeds, least_damped

MPH = 0.44704


def main(argv=None) -> int:
    base = plants.thesis_baseline()
    riw = plants.thesis_riw_baseline()
    print("Thesis baseline vehicle (Jeffcoat, Table 3-5), K-B-parallel yaw secondary")
    for truck, params in (("rc", base), ("riw", riw)):
        for carbody in ("lmo", "rpb"):
            plant = plants.build(params, carbody=carbody, truck=truck, speed=100 * MPH)
            mode = least_damped(plant)
            print(f"\n{carbody.upper()}-{truck.upper()} at 100 mph ({plant.speed:.3f} m/s): "
                  f"{len(plant.state_names)} states")
            for lam in plant.poles():
                if lam.imag >= 0:
                    print(f"  pole {lam.real:+11.4f} {'+' if lam.imag >= 0 else '-'} "
                          f"{abs(lam.imag):9.4f}j  1/s")
            print(f"  least damped: {mode.frequency_hz:.3f} Hz, damping ratio {mode.damping_ratio:.4f}"
                  f" ({mode.label})")
            cs = critical_speeds(dict(params=params, carbody=carbody, truck=truck), (0.5, 310.0))
            if not cs.crossings and cs.stable_at_start:
                print("  critical speed: none in 0.5-310 m/s (stable throughout)")
            for c in cs.crossings:
                print(f"  {c.direction} stability at {c.speed_m_s:.2f} m/s = {c.speed_ft_s:.1f} ft/s"
                      f" = {c.speed_mph:.1f} mph ({c.mode.label}, {c.mode.frequency_hz:.3f} Hz)")
    return 0


if __name__ == "__main__":
    sys.exit(main())

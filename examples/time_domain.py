"""A curve entry and a random-track run for the thesis laws and two designs (RC-RPB).

Run:  python examples/time_domain.py        (about 5 s)

The designs are the design study's saved controllers (reports/designs/controllers): the
single-speed H2 law at 100 mph and the whole-range fixed law.  Every vehicle meets the same
tracks: a 1 km curve entered through a 100 m clothoid (no cant, the thesis's case) and 60 s
of ERRI B176 low-level alignment (wavelengths 3–150 m), 40 s after a 10 s warm-up.
"""
from pathlib import Path

import controllers
import plants
import workbench
from workbench.timedomain import curve_track, random_track, spectrum

SPEED = 44.704                                   # 100 mph, m/s
SAVED = Path(__file__).resolve().parents[1] / "reports" / "designs" / "controllers"

params = plants.presets.thesis_baseline()
vehicle = {"params": params, "carbody": "rpb", "truck": "rc"}
cases = {
    "passive": (vehicle, None),
    "thesis law ε=(1,0,0)": (dict(vehicle, eps=(1.0, 0.0, 0.0)), None),
    "thesis law ε=(1,1,1)": (dict(vehicle, eps=(1.0, 1.0, 1.0)), None),
    "H2 (100 mph design)": (vehicle, controllers.load_controller(SAVED / "rc-rpb-h2-100-mph-order-31-wash-out-0.05-hz.mat")),
    "whole-range fixed": (vehicle, controllers.load_controller(SAVED / "whole-range-fixed-rpb.mat")),
}
curve = curve_track(1000.0, transition_m=100.0, arc_m=400.0)
track = random_track(spectrum("erri-low"), 50.0 + SPEED * 50.0, band_m=(3.0, 150.0), seed=1)

print(f"RC-RPB at {SPEED} m/s; curve R = 1000 m, 100 m clothoid; random: ERRI B176 low, 3-150 m")
print(f"{'':24s} {'curve: peak y_b':>16s} {'steady y_b':>11s} {'peak T':>9s} | {'random: RMS te':>15s} "
      f"{'a_YP95':>8s} {'peak T':>9s}")
for name, (family, K) in cases.items():
    try:
        c = workbench.simulate(family, curve, SPEED, controller=K)
        r = workbench.simulate(family, track, SPEED, controller=K, duration_s=40.0, warmup_s=10.0)
    except ValueError as exc:                    # e.g. ε=(1,1,1) is unstable at 100 mph on the RPB
        print(f"{name:24s} {exc}")
        continue
    if not c.metrics["closed_loop_stable"]:
        print(f"{name:24s} unstable at this speed (max Re λ = {c.settings['closed_loop_max_real_1_s']:.3f} 1/s): "
              "its run diverges")
        continue
    trucks = c.metrics["curve"]["trucks"].values()
    peak = max(e["peak_y_b_m"] for e in trucks)
    steady = max(abs(e["steady_y_b_m"]) for e in trucks)
    torque_c = max([e.get("peak_n_m", 0.0) for e in c.metrics["actuators"].values()])
    te = max(e["rms_m"] for e in r.metrics["tracking"].values())
    p95 = max(e["en12299_p95_m_s2"] for e in r.metrics["carbody"].values())
    torque_r = max([e.get("peak_n_m", 0.0) for e in r.metrics["actuators"].values()])
    print(f"{name:24s} {1e3 * peak:13.1f} mm {1e3 * steady:8.1f} mm {1e-3 * torque_c:6.1f} kNm | "
          f"{1e3 * te:12.2f} mm {p95:6.3f} m/s² {1e-3 * torque_r:5.1f} kNm")

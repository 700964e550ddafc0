"""Benchmark: carbody ASD, 4,000 frequencies × 50 speeds (issue 3).

Prints, in one run: (a) workbench.acceleration_psd; (c) a raw batched
numpy.linalg.solve of the same dynamic-stiffness systems on prebuilt matrices (the
practical limit); (b) a python-control frequency response per speed (build the plant,
its Padé state space, ``frequency_response``).  Targets: (a) ≤ 1.5 × (c), ≥ 20 × faster
than (b).  Each time is the best of 3 runs (benchmarks/timing.py).
"""
import platform

import numpy as np

import plants
import workbench
from timing import best

N_F, N_V = 4000, 50


def run(carbody, location):
    p = plants.thesis_baseline()
    fam = dict(params=p, carbody=carbody)
    model = workbench.as_model(fam)
    f = np.logspace(-1, 2, N_F)
    w = 2 * np.pi * f
    V = np.linspace(20.0, 85.0, N_V)

    t_wb, asd = best(lambda: workbench.acceleration_psd(fam, f, V, location=location))

    s = (1j * w)[None, :, None, None]
    Z = model.M * s * s + (model.C0 + model.C1 / V[:, None, None, None]) * s + model.K
    d = np.exp(-1j * w[None, :, None] * model.axle_offsets / V[:, None, None])
    rhs = np.einsum("vfnw,vfw->vfn", model.F0 + s * model.F1 / V[:, None, None, None], d)[..., None]
    t_raw, _ = best(lambda: np.linalg.solve(Z, rhs))

    def naive():
        for v in V:
            sys = plants.build(p, carbody, speed=v).to_statespace(outputs=[location], inputs=["y_rf"])
            sys.frequency_response(w)
    t_ct, _ = best(naive)
    print(f"{carbody.upper()} {location}: (a) workbench {t_wb:7.3f} s | (c) raw solve {t_raw:7.3f} s | "
          f"(b) python-control per speed {t_ct:7.2f} s | (a)/(c) = {t_wb / t_raw:4.2f} (<= 1.5) | "
          f"(b)/(a) = {t_ct / t_wb:6.1f}x (>= 20)")
    return asd


def main():
    print(f"machine: {platform.machine()}, {platform.system()}, python {platform.python_version()}, "
          f"numpy {np.__version__}; grid {N_F} frequencies x {N_V} speeds")
    run("lmo", "a_c")
    run("rpb", "a_c1")


if __name__ == "__main__":
    main()

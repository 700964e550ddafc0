"""Benchmark: RPB stability map, ε1 × V = 200 × 500 points (issue 3).

Prints, in one run and against baselines measured in the same run:
 (a) workbench.stability_map, full grid and adaptive;
 (b) a naive loop that builds the plant and a control.ss per point and calls .poles()
     (timed on a random sample of points and scaled to the grid: its per-point cost
     does not depend on the point);
 (c) numpy.linalg.eigvals on the same first-order matrices already stacked.
Targets: full ≤ 1.5 × (c); adaptive ≥ 20 × faster than (b), same boundary to one cell.
"""
import platform
import time

import numpy as np

import plants
import workbench
from plants.realization import system_matrix
from workbench.analysis.sweep import stack_models

N_EPS, N_V, SAMPLE = 200, 500, 400


def main():
    p = plants.thesis_baseline()
    fam = dict(params=p, carbody="rpb")
    eps = np.linspace(0.0, 11.0, N_EPS)
    V = np.linspace(1.0, 800 * 0.3048, N_V)

    t = time.perf_counter()
    full = workbench.stability_map(fam, "eps1", eps, V, progress=False)
    t_full = time.perf_counter() - t
    t = time.perf_counter()
    ad = workbench.stability_map(fam, "eps1", eps, V, mode="adaptive", progress=False)
    t_ad = time.perf_counter() - t

    # (c) raw eigvals on prebuilt, stacked matrices (building them is not timed)
    st = stack_models(fam, "eps1", eps)
    C = st.C0[:, None] + st.C1[:, None] / V[None, :, None, None]
    A = system_matrix(st.model, None, M=st.M[:, None], C=C, K=st.K[:, None])
    t = time.perf_counter()
    raw = np.linalg.eigvals(A).real.max(axis=-1)
    t_raw = time.perf_counter() - t
    assert np.array_equal(raw <= 1e-9, full.stable)

    # (b) naive per-point loop, on a sample
    rng = np.random.default_rng(0)
    idx = rng.integers(0, [N_EPS, N_V], size=(SAMPLE, 2))
    from controllers import relative_steering
    t = time.perf_counter()
    for i, j in idx:
        plant = plants.build(p, "rpb", speed=V[j], gains=relative_steering(p, (eps[i], 0, 0)))
        sys = plant.to_statespace(pade_order=0, outputs=["a_c"], inputs=["T_bc1"])
        sys.poles()
    t_naive = (time.perf_counter() - t) / SAMPLE * N_EPS * N_V

    cell_mismatch = int((full.stable != ad.stable).sum())
    print(f"machine: {platform.machine()}, {platform.processor() or platform.system()}, "
          f"python {platform.python_version()}, numpy {np.__version__}")
    print(f"grid {N_EPS} x {N_V} = {N_EPS * N_V} points, RPB 12 states")
    print(f"(a) workbench full grid      {t_full:8.3f} s   ratio to (c) {t_full / t_raw:6.2f}  (target <= 1.5)")
    print(f"(a) workbench adaptive       {t_ad:8.3f} s   {ad.evaluated} points solved, "
          f"{cell_mismatch} cells differ from full; speed-up over (b) {t_naive / t_ad:7.1f}x (target >= 20)")
    print(f"(b) naive build+ss+poles     {t_naive:8.3f} s   (extrapolated from {SAMPLE} points)")
    print(f"(c) raw stacked eigvals      {t_raw:8.3f} s")


if __name__ == "__main__":
    main()

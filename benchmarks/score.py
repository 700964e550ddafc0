"""Benchmark: scoring a design's closed-loop stability over 600 speeds (issue 10).

Prints, in one run, the time of workbench.analysis.scorecard.stability_over_range (system matrices
at 600 speeds, one batched eigenvalue call, least damping, crossings refined by Brent)
against the raw batched numpy.linalg.eigvals of the same 600 closed-loop matrices
(assembled beforehand, not timed), for a passive vehicle, a thesis law and designed
controllers of several orders, and the ratio (target ≤ 2×).  Best of 3 runs each
(benchmarks/timing.py).  Also the full per-speed scorecard row time, for reference.
"""
import platform

import numpy as np

import plants
from controllers.design import DesignProblem, h2, loop_shaping, reduce_order
from plants.realization import system_matrix
from timing import best
from workbench import as_model
from workbench.analysis.scorecard import speed_row, stability_over_range

N = 600


def main():
    p = plants.thesis_baseline()
    print(f"python {platform.python_version()}, numpy {np.__version__}, {platform.machine()}; {N} speeds")
    P = DesignProblem(p, "rpb", speed="100 mph")
    cases = [("passive RC-RPB", dict(params=p, carbody="rpb")),
             ("steering eps=(1,1,1) RC-RPB", dict(params=p, carbody="rpb", eps=(1, 1, 1))),
             ("loop shaping RC-RPB", dict(params=p, carbody="rpb", controller=loop_shaping(P))),
             ("H2 reduced RC-RPB", dict(params=p, carbody="rpb", controller=reduce_order(h2(P)))),
             ("H2 full RC-RPB", dict(params=p, carbody="rpb", controller=h2(P)))]
    rng = (1.0, 150.0)
    V = np.linspace(*rng, N)
    print(f"{'design':32s} {'states':>6s} {'score stability':>16s} {'raw eigvals':>12s} {'ratio':>6s} "
          f"{'one speed row':>14s}")
    for name, fam in cases:
        model = as_model(fam)
        A = system_matrix(model, V)
        t_raw, _ = best(lambda: np.linalg.eigvals(A))
        t_score, st = best(lambda: stability_over_range(model, rng, n_grid=N))
        t_row, _ = best(lambda: speed_row(model, 44.704), repeat=1)
        print(f"{name:32s} {A.shape[-1]:6d} {t_score:15.4f}s {t_raw:11.4f}s {t_score / t_raw:5.2f}× "
              f"{t_row:13.2f}s   ({len(st['crossings'])} crossings)")


if __name__ == "__main__":
    main()

"""Benchmark: vertex LMI certificate over a speed interval vs a dense eigenvalue grid, and
the batched Monte Carlo (issue 11).

Prints, in one run and against baselines measured in the same run:
 (a) workbench.certificates.certify.certify over a speed interval (LMI solve, numpy re-check and its
     own 200-point grid included) for a few closed loops;
 (b) the dense-grid eigenvalue check of the same closed loop: system_matrix at N_GRID
     speeds and one batched numpy.linalg.eigvals (the model is assembled once, not timed);
     the ratio (a)/(b) — the certificate proves every speed, the grid only its points;
 (c) workbench.certificates.robustness.robustness: samples/s, against a loop that assembles each sample
     with plants.assemble and calls eigvals (timed on N_NAIVE samples);
 (d) synthesis times of the whole-range designs on RC-LMO (the fixed structured law tuned
     over a speed grid; the scheduled LPV controller), each against a single-speed H2
     synthesis (control.h2syn) of the same vehicle in the same run, and the certificate of
     the designed fixed law against the dense grid, as in (a)/(b).
 (e) the committed speed-scheduled RC-RPB controller (reports/designs/controllers, a
     44-state closed loop): the piecewise-affine Lyapunov certificate (Lyapunov equations,
     no SDP) against the SDP forms (common, then affine P; CLARABEL) and against the dense
     eigenvalue grid of the same scheduled closed loop at N_GRID speeds.
Each time is the best of 3 runs (benchmarks/timing.py); the Monte Carlo runs once.
`python benchmarks/certify_bench.py e` runs section (e) alone.
"""
import platform
import time

import numpy as np

import plants
from plants.realization import system_matrix
from workbench import as_model
from workbench.certificates.certify import certify
from workbench.certificates.robustness import robustness
from timing import best

N_GRID = 2000
N_MC = 100_000
N_NAIVE = 300


def main():
    p, r = plants.thesis_baseline(), plants.thesis_riw_baseline()
    print(f"python {platform.python_version()}, numpy {np.__version__}, {platform.machine()}")
    cases = [("passive RC-LMO", dict(params=p), (5.0, 80.0)),
             ("passive RIW-LMO", dict(params=r, truck="riw"), (5.0, 150.0)),
             ("steering eps=(1,1,0) LMO", dict(params=p, eps=(1, 1, 0)), (5.0, 150.0)),
             ("passive RC-RPB", dict(params=p, carbody="rpb"), (5.0, 80.0)),
             ("steering eps=(1,1,1) RPB (unstable band)", dict(params=p, carbody="rpb", eps=(1, 1, 1)),
              (50 * 0.3048, 300 * 0.3048))]
    t = time.perf_counter()
    certify(cases[0][1], speed_range=cases[0][2])
    print(f"first certify call of the process (cvxpy import and canonicalisation warm-up): "
          f"{time.perf_counter() - t:.3f} s")
    print(f"\n(a) certify vs (b) eigenvalues on {N_GRID} speeds (same closed loop)")
    print(f"{'closed loop':42s} {'range m/s':>12s} {'verdict':>20s} {'(a) s':>8s} {'(b) s':>8s} {'a/b':>7s}"
          f" {'grid max Re':>12s}")
    for name, fam, rng in cases:
        ta, c = best(lambda: certify(fam, speed_range=rng))
        model = as_model(fam)
        V = np.linspace(*rng, N_GRID)
        tb, lam = best(lambda: np.linalg.eigvals(system_matrix(model, V)))
        verdict = f"{'certified' if c.certified else 'not'} ({c.lyapunov})"
        print(f"{name:42s} {rng[0]:5.1f}–{rng[1]:5.1f} {verdict:>20s} {ta:8.3f} {tb:8.4f} {ta / tb:7.1f}"
              f" {lam.real.max():12.4g}")

    print(f"\n(c) Monte Carlo, default spreads, {N_MC} samples")
    for name, fam, V in [("passive RC-LMO", dict(params=p), [60.0]),
                         ("steering eps=(1,1,0) RPB", dict(params=p, carbody="rpb", eps=(1, 1, 0)), [60.0])]:
        tc, res = best(lambda: robustness(fam, speeds=V, n_samples=N_MC), repeat=1)
        samples = [res.sample(i) for i in range(N_NAIVE)]
        fam0 = {**{k: v for k, v in fam.items() if k != "eps"}}
        if "eps" in fam:
            from controllers import relative_steering
            fam0["gains"] = relative_steering(p, fam["eps"])

        def naive():
            out = []
            for s in samples:
                m = plants.assemble(**{**fam0, "params": p.replace(**s)})
                out.append(np.linalg.eigvals(system_matrix(m, np.array(V))).real.max())
            return np.array(out)

        tn, ref = best(naive, repeat=1)
        agree = np.abs(ref - res.max_real_1_s[0, :N_NAIVE]).max()
        rate, naive_rate = N_MC / tc, N_NAIVE / tn
        print(f"{name:28s} at {V[0]:.0f} m/s: {rate:9.0f} samples/s batched, {naive_rate:7.0f} samples/s "
              f"per-sample assembly ({rate / naive_rate:.1f}×); stable {100 * res.fraction_stable[0]:.2f} %; "
              f"max |Δ max Re λ| on {N_NAIVE} samples {agree:.1e} 1/s")

    print("\n(d) whole-range synthesis on RC-LMO (one run each) against a single-speed H2 synthesis")
    from controllers.design import DesignProblem, fixed_structured, h2, scheduled
    th2, _ = best(lambda: h2(DesignProblem(p, "lmo", speed="100 mph")), repeat=1)
    print(f"{'H2 at 100 mph (baseline, DesignProblem + h2syn)':58s} {th2:8.2f} s")
    tf, Kf = best(lambda: fixed_structured(p, "lmo"), repeat=1)
    print(f"{'fixed structured law, tuned 20-600 ft/s':58s} {tf:8.2f} s  ({tf / th2:.0f}x H2)")
    ts, Ks = best(lambda: scheduled(p, "lmo", speed_range=("20 ft/s", "600 ft/s")), repeat=1)
    print(f"{'scheduled LPV 20-600 ft/s (gamma bisection, CLARABEL)':58s} {ts:8.2f} s  ({ts / th2:.0f}x H2); "
          f"gamma {Ks.info['gamma']:.3g}, {Ks.info['bisection_steps']} bisection steps")
    fam = dict(params=p, controller=Kf)
    rng = (10 * 0.3048, 600 * 0.3048)
    ta, c = best(lambda: certify(fam, speed_range=rng))
    model = as_model(fam)
    V = np.linspace(*rng, N_GRID)
    tb, lam = best(lambda: np.linalg.eigvals(system_matrix(model, V)))
    print(f"certify the fixed law over 10-600 ft/s: {'certified' if c.certified else 'not certified'} "
          f"({c.lyapunov}) {ta:.3f} s vs eigenvalues at {N_GRID} speeds {tb:.4f} s ({ta / tb:.1f}x); "
          f"grid max Re {lam.real.max():.4g} 1/s")

    scheduled_rpb(p)


def scheduled_rpb(p):
    import scipy.io

    from controllers.design import ScheduledController
    from controllers.io import load_controller
    from workbench.closedloop import closed_loop
    path = "reports/designs/controllers/whole-range-scheduled-rpb-vertex{}.mat"
    S = ScheduledController([(float(scipy.io.loadmat(path.format(v))["theta"].squeeze()),
                              load_controller(path.format(v))) for v in (1, 2)])
    fam, rng = dict(params=p, carbody="rpb"), (10 * 0.3048, 600 * 0.3048)
    print("\n(e) the committed scheduled RC-RPB controller over 10-600 ft/s (44-state closed loop)")
    tp, c = best(lambda: certify(fam, S, rng, lyapunov="piecewise"))
    V = np.linspace(*rng, N_GRID)
    tb, lam = best(lambda: np.linalg.eigvals(closed_loop(fam, S).system_matrices(V)))
    print(f"piecewise (Lyapunov equations): {'certified' if c.certified else 'not certified'} over "
          f"{len(c.breakpoints_m_s) - 1} pieces, margin {c.min_margin:.3g}, {tp:.3f} s vs eigenvalues at {N_GRID} "
          f"speeds {tb:.3f} s ({tp / tb:.2f}x); grid max Re {lam.real.max():.4g} 1/s")
    for form in ("common", "affine"):
        ts, cs = best(lambda: certify(fam, S, rng, lyapunov=form), repeat=1)
        print(f"SDP form {form:6s} (CLARABEL): {'certified' if cs.certified else 'not certified'} in {ts:.2f} s "
              f"({ts / tp:.0f}x piecewise): {'; '.join(cs.reasons)[:160]}")


if __name__ == "__main__":
    import sys
    if sys.argv[1:] == ["e"]:            # only section (e): python benchmarks/certify_bench.py e
        scheduled_rpb(plants.thesis_baseline())
    else:
        main()

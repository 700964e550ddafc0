"""Benchmark: time-domain runs (issue 17), ratios against baselines in the same run.

 (a) a linear run (RC-RPB with the design study's 18-state H2 law, 300 s of random track at
     1 ms: 300 001 steps) — workbench.simulate end to end (track, inputs, discretisation,
     the loop, outputs, metrics) and its stepping loop alone — against scipy.signal.dlsim of
     the same discretised closed loop (inputs [d_k, d_{k+1}] for the first-order hold);
     target: simulate ≤ 2× dlsim;
 (b) 300 s of RC-RPB with the study's 46-state H∞ law at 1 kHz with actuator saturation
     (|T| ≤ 20 kN·m), a rate limit and flange contact (the nonlinear, per-step path) —
     target ≤ 20 s on 2 cores — beside the linear run of the same case.
Each time is the best of 3 runs (benchmarks/timing.py); (b) runs once.
"""
import platform
import time
from pathlib import Path

import numpy as np
from scipy.signal import dlsim

import controllers
import plants
from workbench.closedloop import closed_loop
from workbench.timedomain import tracks as T
from workbench.timedomain.discrete import discretise, run_linear
from workbench.timedomain.limits import ActuatorLimits, FlangeContact, Limits
from workbench.timedomain.simulate import _Core, simulate
from workbench.timedomain.spectra import spectrum
from timing import best

V = 44.704
DURATION = 300.0
DT = 1e-3
SAVED = Path(__file__).resolve().parents[1] / "reports" / "designs" / "controllers"


def main():
    print(f"{platform.processor() or platform.machine()}, numpy {np.__version__}")
    p = plants.presets.thesis_baseline()
    fam = {"params": p, "carbody": "rpb"}
    track = T.random_track(spectrum("erri-low"), 50.0 + V * DURATION, band_m=(3.0, 150.0), seed=1)
    # (a)
    loop = closed_loop(fam, controllers.load_controller(SAVED / "rc-rpb-h2-100-mph-order-31-wash-out-0.05-hz.mat"))
    t_sim, _ = best(lambda: simulate(loop, track, V, duration_s=DURATION, dt_s=DT))
    core = _Core(loop.model(V), V, None, Limits(), False)
    n = int(round(DURATION / DT)) + 1
    x_lead = float(np.max(core.model.axle_offsets)) + V * DT * np.arange(n)
    d = core.inputs(track, x_lead)
    disc = discretise(core.fs.A, core.fs.B[:, :core.nd], core.fs.B[:, core.nd:], DT)
    x0 = np.zeros(core.fs.A.shape[0])
    t_loop, _ = best(lambda: run_linear(disc, d, x0, lambda k0, X: X[:, :1]))
    u = np.hstack([d[:-1], d[1:]])
    sysd = (disc.Phi, np.hstack([disc.G0, disc.G1]), np.eye(x0.size), np.zeros((x0.size, u.shape[1])), DT)
    t_dlsim, _ = best(lambda: dlsim(sysd, u))
    print(f"(a) linear run, {n:,} steps, {x0.size} states: simulate {t_sim:.3f} s, its loop {t_loop:.3f} s, "
          f"scipy.signal.dlsim {t_dlsim:.3f} s; ratio simulate/dlsim {t_sim / t_dlsim:.2f} (target ≤ 2), "
          f"loop/dlsim {t_loop / t_dlsim:.2f}")
    # (b)
    hinf = closed_loop(fam, controllers.load_controller(SAVED / "rc-rpb-hinf-100-mph-order-59-wash-out-0.05-hz.mat"))
    lim = Limits(ActuatorLimits(torque_n_m=2.0e4, torque_rate_n_m_s=2.0e6), flange=FlangeContact())
    t0 = time.perf_counter()
    h = simulate(hinf, track, V, duration_s=DURATION, dt_s=DT, limits=lim)
    t_nl = time.perf_counter() - t0
    t_lin, _ = best(lambda: simulate(hinf, track, V, duration_s=DURATION, dt_s=DT))
    sat = np.mean(np.abs(h.signals["T_act1"]) >= 2.0e4 * (1 - 1e-12))
    print(f"(b) 300 s RC-RPB + 46-state H∞ at 1 kHz with saturation, rate limit and flange contact "
          f"({h.settings['steps']:,} steps, {h.signals['T_act1'].size:,} samples, T_act1 at its limit "
          f"{100 * sat:.1f} % of the time): {t_nl:.2f} s (target ≤ 20 s); the linear run of the same case "
          f"{t_lin:.2f} s (ratio {t_nl / t_lin:.1f})")


if __name__ == "__main__":
    main()

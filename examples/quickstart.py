"""Build the RC-LMO baseline at 100 mph, print its poles and least-damped mode,
and export its python-control state space (matrices and signal names) to a file."""
import json
import sys

import numpy as np

import plants
import workbench

params = plants.thesis_baseline()                       # Table 3-5, SI inside
plant = plants.build(params, carbody="lmo", truck="rc", speed="100 mph")

print(plant)
for lam in plant.poles():
    print(f"pole {lam.real:+.4f} {lam.imag:+.4f}j 1/s")

mode = workbench.least_damped(plant)
print(f"least-damped mode: {mode.frequency_hz:.3f} Hz, damping ratio {mode.damping_ratio:.4f} ({mode.label})")

sys_ss = plant.to_statespace()                          # Padé delays, named signals
out = sys.argv[1] if len(sys.argv) > 1 else "rc_lmo_100mph.npz"
np.savez(out, A=sys_ss.A, B=sys_ss.B, C=sys_ss.C, D=sys_ss.D,
         names=json.dumps({"inputs": sys_ss.input_labels, "outputs": sys_ss.output_labels,
                           "states": sys_ss.state_labels}))
print(f"state space: {sys_ss.nstates} states, inputs {sys_ss.input_labels} -> {out}")

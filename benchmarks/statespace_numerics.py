"""Benchmark: numerical health of Plant.to_statespace and its reduced orders (issue 8).

Prints two Markdown tables for the README's state-space section, baseline RC vehicle:
 (a) per carbody and speed: max|A|, 2-norms of A, of the vehicle block, of the Padé
     coupling and of the chain block, the eigenvector condition number, the worst
     relative error of the vehicle poles read from eigvals(A), and the slycot-vs-scipy
     LQR agreement on the actuator inputs (Bryson weights of
     tests/plants/test_statespace_numerics.py: 1 cm / 10 mrad, 0.1 m/s / 0.1 rad/s,
     100 kN / 100 kN·m);
 (b) the balanced-truncation order reduced_order_for picks for 1e-3 and 1e-5 over
     0.1–30 Hz (Padé at 30 Hz) and over 0.1–10 Hz (Padé at 10 Hz).
"""
import control as ct
import numpy as np

import plants
from plants.statespace import reduced_order_for
from plants.units import speed_to_si


def lqr_agreement(plant, real):
    """‖K_slycot − K_scipy‖ / ‖K_scipy‖ on the vehicle columns (Bryson weights)."""
    sys, nx = real.system, real.vehicle_states
    rate = np.array([n.split("_")[0] not in ("y", "phi") for n in plant.state_names])
    Q = np.zeros((sys.nstates,) * 2)
    Q[:nx, :nx] = np.diag(np.where(rate, 1e-1, 1e-2) ** -2.0)
    cols = [sys.input_labels.index(a) for a in plant.model.actuators]
    R = np.eye(len(cols)) * 1e-10
    K1 = ct.lqr(sys.A, sys.B[:, cols], Q, R)[0][:, :nx]
    K2 = ct.lqr(sys.A, sys.B[:, cols], Q, R, method="scipy")[0][:, :nx]
    return np.linalg.norm(K1 - K2) / np.linalg.norm(K2)


def health_row(plant):
    real = plant.realize()
    sys = real.system
    A, nx = sys.A, real.vehicle_states
    ev, V = np.linalg.eig(A)
    pole_err = max(np.min(np.abs(ev - lam)) / max(1.0, abs(lam)) for lam in plant.poles())
    norms = [np.linalg.norm(b, 2) for b in (A, A[:nx, :nx], A[:nx, nx:], A[nx:, nx:])]
    return [sys.nstates, np.abs(A).max(), *norms, np.linalg.cond(V), pole_err, lqr_agreement(plant, real)]


def main():
    p = plants.thesis_baseline()
    print("| plant | states | max abs A | ‖A‖₂ | ‖A_veh‖₂ | ‖coupling‖₂ | ‖A_chain‖₂ "
          "| κ(eigenvectors) | vehicle poles from eigvals | LQR slycot vs scipy |")
    print("|---" * 10 + "|")
    for carbody in ("lmo", "rpb"):
        for mph in (50, 100, 200):
            row = health_row(plants.build(p, carbody, speed=speed_to_si(f"{mph} mph")))
            cells = " | ".join(f"{x:.1e}" for x in row[1:])
            print(f"| {carbody.upper()} {mph} mph | {row[0]} | {cells} |")
    print()
    cases = [((0.1, 30.0), "0.1–30 Hz"), ((0.1, 10.0), "0.1–10 Hz")]
    print("| plant | band (Padé at its upper edge) | full order | order for 1e-3 | order for 1e-5 |")
    print("|---|---|---|---|---|")
    for carbody in ("lmo", "rpb"):
        for mph in (100, 200):
            plant = plants.build(p, carbody, speed=speed_to_si(f"{mph} mph"))
            for band, label in cases:
                cells = []
                for tol in (1e-3, 1e-5):
                    try:
                        r = reduced_order_for(plant, tol, band_hz=band)
                        cells.append(str(r.order))
                        full = r.full_order
                    except plants.ModelError as exc:
                        cells.append(f"— (full errs {str(exc).split('errs by ')[1].split()[0]})")
                print(f"| {carbody.upper()} {mph} mph | {label} | {full} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()

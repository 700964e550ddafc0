"""Scaling of the generalised plant before any Riccati, H∞ or LMI solve, and undoing it.

SI numbers in the plant span about 1e-5 (noise, m) to 1e8 (stiffness terms), so the
solvers see a scaled plant:

* inputs: the disturbances are already unit white noise; each actuator is divided by the
  inverse of its effort weight, so the effort rows of D12 become the identity;
* outputs: the performance signals are already dimensionless; each sensor is divided by
  its noise gain, so the noise block of D21 becomes the identity;
* states: a diagonal similarity T (SLICOT TB01ID balancing of [A B; C 0]) brings rows
  and columns of the system matrix to comparable norms.

A controller K_s designed on the scaled plant (u_s = K_s y_s) is returned in SI as
K = diag(u_ref)·K_s·diag(1/y_ref); the controller's own state coordinates need no undoing.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from plants.numerics.balancing import balance_system


@dataclass(frozen=True, eq=False)
class ScaledPlant:
    """Blocks of the scaled plant and the scalings (x = T x_s, u = u_ref·u_s, y = y_ref·y_s)."""

    A: np.ndarray
    B1: np.ndarray
    B2: np.ndarray
    C1: np.ndarray
    C2: np.ndarray
    D11: np.ndarray
    D12: np.ndarray
    D21: np.ndarray
    D22: np.ndarray
    T: np.ndarray
    u_ref: np.ndarray
    y_ref: np.ndarray

    @property
    def B(self):
        return np.hstack([self.B1, self.B2])

    @property
    def C(self):
        return np.vstack([self.C1, self.C2])

    @property
    def D(self):
        return np.block([[self.D11, self.D12], [self.D21, self.D22]])

    def controller_to_si(self, Ak, Bk, Ck, Dk):
        """(A, B, C, D) of K in SI from K_s (scaled y → scaled u)."""
        return Ak, Bk / self.y_ref[None, :], self.u_ref[:, None] * Ck, self.u_ref[:, None] * Dk / self.y_ref[None, :]

    def state_feedback_to_si(self, Ks):
        """Full-state gain u = −K x in SI from u_s = −K_s x_s."""
        return self.u_ref[:, None] * Ks / self.T[None, :]


def scale(problem) -> ScaledPlant:
    """The scaled plant of ``problem`` (see module docstring)."""
    A, B1, B2, C1, C2, D11, D12, D21, D22 = problem.blocks()
    u_ref = np.array([1.0 / w if w > 0 else 1.0 for w in np.abs(D12).max(axis=0)])
    y_ref = np.array([g if g > 0 else 1.0 for g in np.abs(D21).max(axis=1)])
    B2, D12 = B2 * u_ref, D12 * u_ref
    C2, D21 = C2 / y_ref[:, None], D21 / y_ref[:, None]
    D22 = D22 * u_ref[None, :] / y_ref[:, None]
    B, C = np.hstack([B1, B2]), np.vstack([C1, C2])
    As, Bs, Cs, T = balance_system(A, B, C)
    nw, nz = B1.shape[1], C1.shape[0]
    return ScaledPlant(As, Bs[:, :nw], Bs[:, nw:], Cs[:nz], Cs[nz:], D11, D12, D21, D22,
                       np.asarray(T, float), u_ref, y_ref)

"""First-order (companion) form of the second-order model, batched.

With x = [q, q̇] for inertial degrees of freedom (a massless junction node
contributes its position only, its first-order equation being solved for q̇)::

    ẋ = A x + B_w w + B_ẇ ẇ + B_u u

Used for the poles (eigenvalues of A: the delays sit only in the input path,
so they do not move the poles) and for the python-control state space.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .model import SecondOrderModel


@dataclass(frozen=True, eq=False)
class FirstOrder:
    """ẋ = A x + Bw w + Bwd ẇ + Bu u, and maps from x (and inputs) to q, q̇, q̈.

    ``Cq, Cv, Ca`` map the state to q, q̇, q̈; q̈ also has the feedthroughs
    ``Da_w, Da_wd, Da_u`` (q and q̇ have none).  Arrays may carry leading batch
    dimensions.
    """

    state_names: tuple
    A: np.ndarray
    Bw: np.ndarray
    Bwd: np.ndarray
    Bu: np.ndarray
    Cq: np.ndarray
    Cv: np.ndarray
    Ca: np.ndarray
    Da_w: np.ndarray
    Da_wd: np.ndarray
    Da_u: np.ndarray


def state_order(model: SecondOrderModel) -> tuple[list[str], np.ndarray]:
    """Thesis-style state names (position then velocity per DOF) and the permutation
    from the block order [q, q̇_inertial] to it."""
    inertial = np.flatnonzero(~model.massless)
    n = model.n_dof
    names, perm = [], []
    vel_pos = {i: n + k for k, i in enumerate(inertial)}
    for i, d in enumerate(model.dofs):
        names.append(d)
        perm.append(i)
        if i in vel_pos:
            names.append(model.velocity_names[i])
            perm.append(vel_pos[i])
    return names, np.array(perm)


def system_matrix(model: SecondOrderModel, speed, M=None, C=None, K=None) -> np.ndarray:
    """A(V) in block order [q, q̇_inertial], batched over ``speed`` (or explicit M, C, K stacks)."""
    return _realize(model, speed, M, C, K, inputs=False)[0]


def first_order(model: SecondOrderModel, speed: float) -> FirstOrder:
    """The full first-order realization at one speed, states in thesis order."""
    A, Bw, Bwd, Bu, Cq, Cv, Ca, Daw, Dawd, Dau = _realize(model, speed, None, None, None, inputs=True)
    names, perm = state_order(model)
    A = A[np.ix_(perm, perm)]
    return FirstOrder(tuple(names), A, Bw[perm], Bwd[perm], Bu[perm],
                      Cq[:, perm], Cv[:, perm], Ca[:, perm], Daw, Dawd, Dau)


def _realize(model, speed, M, C, K, inputs):
    mm = ~model.massless
    oo = model.massless
    n = model.n_dof
    M = model.M if M is None else M
    K = model.K if K is None else K
    C = model.damping(speed) if C is None else C
    batch = np.broadcast_shapes(M.shape[:-2], C.shape[:-2], K.shape[:-2])
    M = np.broadcast_to(M, batch + (n, n))
    C = np.broadcast_to(C, batch + (n, n))
    K = np.broadcast_to(K, batch + (n, n))
    nm, no = int(mm.sum()), int(oo.sum())
    Mmm = M[..., mm, :][..., mm]
    Cmm = C[..., mm, :][..., mm]
    Km = K[..., mm, :]
    if no:
        Coo = C[..., oo, :][..., oo]
        Com = C[..., oo, :][..., mm]
        Cmo = C[..., mm, :][..., oo]
        Ko = K[..., oo, :]
        P = -np.linalg.solve(Coo, Com)            # q̇_o = P q̇_m + R q
        R = -np.linalg.solve(Coo, Ko)
        Km = Km + Cmo @ R
        Cmm = Cmm + Cmo @ P
    N = n + nm
    A = np.zeros(batch + (N, N))
    inert = np.flatnonzero(mm)
    A[..., inert, n + np.arange(nm)] = 1.0
    if no:
        mass = np.flatnonzero(oo)
        A[..., mass, :n] = R
        A[..., mass, n:] = P
    rhs = np.concatenate([Km, Cmm], axis=-1)
    A[..., n:, :] = -np.linalg.solve(Mmm, rhs)
    if not inputs:
        return (A,)
    # inputs enter only the inertial rows (massless nodes carry no rail or actuator input)
    F0, F1, G = model.F0, model.rail_velocity_matrix(speed), model.G
    assert not np.any(F0[oo]) and not np.any(F1[oo]) and not np.any(G[oo])
    Minv = np.linalg.inv(Mmm)
    Bw = np.zeros((N, F0.shape[1]))
    Bwd = np.zeros((N, F1.shape[1]))
    Bu = np.zeros((N, G.shape[1]))
    Bw[n:] = Minv @ F0[mm]
    Bwd[n:] = Minv @ F1[mm]
    Bu[n:] = Minv @ G[mm]
    Cq = np.zeros((n, N))
    Cq[:, :n] = np.eye(n)
    Cv = np.zeros((n, N))
    Cv[inert, n + np.arange(nm)] = 1.0
    Ca = np.zeros((n, N))
    Daw = np.zeros((n, F0.shape[1]))
    Dawd = np.zeros((n, F1.shape[1]))
    Dau = np.zeros((n, G.shape[1]))
    Ca[inert] = A[n:]
    Daw[inert], Dawd[inert], Dau[inert] = Bw[n:], Bwd[n:], Bu[n:]
    if no:
        mass = np.flatnonzero(oo)
        Cv[mass] = A[mass]
        # q̈_o = R q̇ + P q̈_m
        Ca[mass] = R @ Cv + P @ Ca[inert]
        Daw[mass], Dawd[mass], Dau[mass] = P @ Daw[inert], P @ Dawd[inert], P @ Dau[inert]
    return A, Bw, Bwd, Bu, Cq, Cv, Ca, Daw, Dawd, Dau

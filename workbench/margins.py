"""Loop margins at the actuator (the steering loop broken at a truck's yaw-torque input)."""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import control as ct
import numpy as np

from plants import ModelError
from plants.realization import first_order, system_matrix
from plants.units import speed_to_si

from .family import as_model


def loop_statespace(model, speed, b, rows, *, input, output, name, sign=1.0):
    """SISO ``control.StateSpace`` of ``model`` (its own M, C, K) from a generalised force
    along ``b`` to y = sign·(r_q q + r_v q̇ + r_a q̈), ``rows = (r_q, r_v, r_a)``."""
    fo = first_order(dataclasses.replace(model, G=np.asarray(b, float)[:, None], actuators=(input,)), speed)
    r_q, r_v, r_a = rows
    C = sign * (r_q @ fo.Cq + r_v @ fo.Cv + r_a @ fo.Ca)
    D = sign * (r_a @ fo.Da_u)
    return ct.ss(fo.A, fo.Bu, C[None, :], D.reshape(1, 1), inputs=[input], outputs=[output],
                 states=list(fo.state_names), name=name)


def broken_loop(family, speed, actuator: str = "T_bc"):
    """The loop transfer L(s) with the feedback broken at ``actuator``.

    The model's own controller (gains) stays closed everywhere except at ``actuator``;
    L is the return ratio: a unit signal injected at the broken input comes back as
    −L(s) (so the closed loop is 1 + L = 0).  Returns ``(L, open_model)`` with L a
    ``control.StateSpace`` and ``open_model`` the vehicle with that loop open.
    """
    model = as_model(family)
    speed = speed_to_si(speed)
    if actuator not in model.actuators:
        raise ModelError(f"actuator {actuator!r}: expected one of {list(model.actuators)}")
    k = model.actuators.index(actuator)
    g = model.G[:, k]
    U = [u[k] for u in model.U]
    if not any(np.any(u) for u in U):
        raise ModelError(f"no feedback reaches {actuator!r} (all its gains are zero)")
    # remove this actuator's feedback: the model holds M - G U2, C - G U1, K - G U0
    open_model = dataclasses.replace(
        model, M=model.M + np.outer(g, U[2]), C0=model.C0 + np.outer(g, U[1]),
        K=model.K + np.outer(g, U[0]), G=g[:, None], actuators=(actuator,))
    # u = U q is the controller's output; the return ratio is its negative
    L = loop_statespace(open_model, speed, g, U, input=actuator, output=f"-{actuator}_return",
                        name=f"L_{actuator}", sign=-1.0)
    return L, open_model


@dataclass(frozen=True)
class LoopMargins:
    """Margins of the loop broken at ``actuator`` at ``speed_m_s``.

    Gain margins are factors on the loop gain: ``gain_margin_upper`` (> 1: how much it may
    grow) and ``gain_margin_lower`` (< 1: how far it may shrink, finite when the open loop
    is unstable), each with its phase-crossover frequency (rad/s); ``phase_margin_deg``: the
    phase change at a gain crossover (|L| = 1, ``phase_margin_freq``) that puts L on −1,
    lag positive, lead negative, the smallest in size over crossovers; ``delay_margin_s``:
    the smallest lag/ω_gc over crossovers (a delay only adds lag); disk margin α (balanced, Blight et al. 1994 / Seiler et al. 2020) with the
    equivalent symmetric gain factor and phase (deg).  ``open_loop_rhp`` (P), Nyquist
    clockwise ``encirclements`` (N) and ``closed_loop_rhp`` (Z = N + P, checked against
    the closed-loop poles: ``nyquist_consistent``).  None where a margin does not exist.
    """

    actuator: str
    speed_m_s: float
    gain_margin_upper: float | None
    gain_margin_upper_freq: float | None
    gain_margin_lower: float | None
    gain_margin_lower_freq: float | None
    phase_margin_deg: float | None
    phase_margin_freq: float | None
    delay_margin_s: float | None
    disk_alpha: float
    disk_gain_factor: float
    disk_phase_deg: float
    disk_freq: float
    open_loop_rhp: int
    encirclements: int
    closed_loop_rhp: int
    nyquist_consistent: bool

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


def siso_response(sys, omega) -> np.ndarray:
    """C (jωI − A)⁻¹ B + D of a SISO state space at ``omega`` (rad/s), one batched solve."""
    w = np.asarray(omega, dtype=float)
    A, B, C, D = (np.asarray(m) for m in (sys.A, sys.B, sys.C, sys.D))
    n = A.shape[0]
    Z = 1j * w[:, None, None] * np.eye(n) - A
    X = np.linalg.solve(Z, np.broadcast_to(B[:, :1], (len(w), n, 1)))
    return (C[:1] @ X)[:, 0, 0] + D[0, 0]


def _crossings(x, y):
    """Indices i where y changes sign between i and i+1, with the interpolated x."""
    i = np.flatnonzero(np.sign(y[1:]) != np.sign(y[:-1]))
    t = y[i] / (y[i] - y[i + 1])
    return i, x[i] + t * (x[i + 1] - x[i])


def loop_margins(family, speed, actuator: str = "T_bc", *, omega=None) -> LoopMargins:
    """Gain (upper and lower), phase, delay and disk margins of the loop broken at
    ``actuator`` (see :func:`broken_loop`), valid for open-loop unstable plants: the
    Nyquist encirclement count N is taken from the winding of 1 + L(jω) over
    ω ∈ (−∞, ∞) and Z = N + P is compared with the closed-loop poles."""
    speed = speed_to_si(speed)
    L, open_model = broken_loop(family, speed, actuator)
    w = np.logspace(-3, 4, 40000) if omega is None else np.asarray(omega, dtype=float)
    H = siso_response(L, w)
    # Nyquist: winding of 1 + L over ω from −∞ to ∞ (conjugate symmetry), L proper
    ret = 1 + np.concatenate([np.conj(H[::-1]), H])
    winding = np.sum(np.diff(np.unwrap(np.angle(ret)))) / (2 * np.pi)
    N = -int(np.round(winding))                        # clockwise encirclements of −1
    P = int(np.sum(np.linalg.eigvals(system_matrix(open_model, speed)).real > 1e-9))
    closed = as_model(family)
    Z_poles = int(np.sum(np.linalg.eigvals(system_matrix(closed, speed)).real > 1e-9))
    Z = N + P
    # phase crossovers: Im L = 0 with Re L < 0  → gain factors 1/|L|
    i, wc = _crossings(w, H.imag)
    re = H.real[i] + (H.real[i + 1] - H.real[i]) * (wc - w[i]) / (w[i + 1] - w[i])
    gm = [(-1.0 / r, f) for r, f in zip(re, wc) if r < 0]
    up = [(g, f) for g, f in gm if g > 1]
    lo = [(g, f) for g, f in gm if g < 1]
    gmu = min(up) if up else (None, None)
    gml = max(lo) if lo else (None, None)
    # gain crossovers: |L| = 1
    j, wg = _crossings(w, np.abs(H) - 1)
    pm, dm, pmf = None, None, None
    for jj, f in zip(j, wg):
        Hc = H[jj] + (H[jj + 1] - H[jj]) * (f - w[jj]) / (w[jj + 1] - w[jj])
        lag = np.angle(-Hc) % (2 * np.pi)              # phase lag that puts L on −1, [0, 2π)
        m = np.degrees(lag) if lag <= np.pi else np.degrees(lag) - 360   # signed: − = lead
        if pm is None or abs(m) < abs(pm):
            pm, pmf = float(m), float(f)
        d = lag / f                                    # a delay only adds lag
        if dm is None or d < dm:
            dm = float(d)
    # balanced disk margin: α = 1/max|S − T|·2 with S = 1/(1+L), T = L/(1+L)
    S = 1 / (1 + H)
    T = H / (1 + H)
    k = int(np.argmax(np.abs(S - T)))
    alpha = float(2 / np.abs(S - T)[k])
    gain = (1 + alpha / 2) / (1 - alpha / 2) if alpha < 2 else float("inf")
    phase = float(np.degrees(2 * np.arctan(alpha / 2)))
    return LoopMargins(actuator, speed, gmu[0], gmu[1], gml[0], gml[1], pm, pmf, dm,
                       alpha, gain, phase, float(w[k]), P, N, Z, Z == Z_poles)

"""Loop margins at an actuator: the loop broken at one input, everything else closed.

:func:`siso_margins` works on any SISO return ratio L (a ``control.StateSpace`` whose
closed loop is 1 + L = 0); :func:`loop_margins` breaks a vehicle's feedback at one
actuator and calls it.  Candidate real-axis crossings are the sign changes of Im L on a
grid *and* the two limits ω = 0 (L(0) is real) and ω → ∞ (L(∞) = D); every crossing,
gain crossover and the disk-margin peak is refined by root finding / bounded
minimisation, not interpolation.  A closed loop that is unstable has no margins: the
result says so (``closed_loop_stable = False``, disk margin 0).
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import control as ct
import numpy as np
from scipy.optimize import brentq, minimize_scalar

from plants import ModelError
from plants.realization import first_order, system_matrix
from plants.units import speed_to_si

from .family import as_model

#: Real parts above this (1/s) count as unstable (as in workbench.stability).
_UNSTABLE = 1e-9


def loop_statespace(model, speed, b, rows, *, input, output, name, sign=1.0):
    """SISO ``control.StateSpace`` of ``model`` (its own M, C, K) from a generalised force
    along ``b`` to y = sign·(r_q q + r_v q̇ + r_a q̈), ``rows = (r_q, r_v, r_a)``."""
    fo = first_order(dataclasses.replace(model, G=np.asarray(b, float)[:, None], actuators=(input,)), speed)
    r_q, r_v, r_a = rows
    C = sign * (r_q @ fo.Cq + r_v @ fo.Cv + r_a @ fo.Ca)
    D = sign * (r_a @ fo.Da_u)
    return ct.ss(fo.A, fo.Bu, C[None, :], D.reshape(1, 1), inputs=[input], outputs=[output],
                 states=list(fo.state_names), name=name)


def feedback_at(model, actuator: str):
    """Row vectors (U0, U1, U2) of the feedback that reaches ``actuator`` (u = U0 q + U1 q̇ + U2 q̈)."""
    if actuator not in model.actuators:
        raise ModelError(f"actuator {actuator!r}: this model's actuators are {list(model.actuators)}")
    k = model.actuators.index(actuator)
    return [u[k] for u in model.U]


def broken_loop(family, speed, actuator: str = "T_bc"):
    """The loop transfer L(s) with the feedback broken at ``actuator``.

    The model's own controller stays closed everywhere except at ``actuator``; L is the
    return ratio: a unit signal injected at the broken input comes back as −L(s) (so the
    closed loop is 1 + L = 0).  Returns ``(L, open_model)`` with L a ``control.StateSpace``
    and ``open_model`` the vehicle with that loop open.
    """
    model = as_model(family)
    speed = _speed(speed)
    U = feedback_at(model, actuator)
    if not any(np.any(u) for u in U):
        raise ModelError(f"no feedback reaches {actuator!r} (all its gains are zero)")
    g = model.G[:, model.actuators.index(actuator)]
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
    """Margins of the loop broken at ``actuator`` at ``speed_m_s`` (None: not defined).

    Gain margins are factors on the loop gain at which the closed loop changes stability:
    ``gain_margin_upper`` (> 1) and ``gain_margin_lower`` (< 1, exists when the open loop
    needs a minimum gain), each with the frequency (rad/s) of the real-axis crossing that
    sets it — 0 for the DC limit L(0), ``inf`` for the high-frequency limit L(∞) = D.
    ``phase_margin_deg``: the phase change at a gain crossover (|L| = 1, at
    ``phase_margin_freq``) that puts L on −1, lag positive, lead negative, the smallest in
    size; ``delay_margin_s``: the smallest lag/ω_gc over crossovers.  Disk margin α
    (balanced, 2/max|S − T|, Blight et al. 1994 / Seiler et al. 2020) with the equivalent
    symmetric gain factor and phase (deg).  ``open_loop_rhp`` (P), clockwise Nyquist
    ``encirclements`` of −1 (N) and ``closed_loop_rhp`` (Z, counted from the closed-loop
    eigenvalues); ``nyquist_consistent``: Z = N + P.  When ``closed_loop_stable`` is
    False there are no margins (all None, disk margin 0) and ``verdict`` says why.
    """

    actuator: str
    speed_m_s: float
    closed_loop_stable: bool
    verdict: str
    gain_margin_upper: float | None
    gain_margin_upper_freq: float | None
    gain_margin_lower: float | None
    gain_margin_lower_freq: float | None
    phase_margin_deg: float | None
    phase_margin_freq: float | None
    delay_margin_s: float | None
    disk_alpha: float
    disk_gain_factor: float | None
    disk_phase_deg: float | None
    disk_freq: float | None
    open_loop_rhp: int
    encirclements: int
    closed_loop_rhp: int
    nyquist_consistent: bool

    @property
    def gain_margin_upper_db(self):
        return None if self.gain_margin_upper is None else 20 * math.log10(self.gain_margin_upper)

    @property
    def gain_margin_lower_db(self):
        return None if self.gain_margin_lower is None else 20 * math.log10(self.gain_margin_lower)

    def text(self) -> str:
        """One line for people, every number with its unit."""
        if not self.closed_loop_stable:
            return f"{self.actuator}: {self.verdict}"
        g = lambda x, u="", f="{:.4g}": "none" if x is None else f.format(x) + u
        where = lambda w: "" if w is None else (" (DC)" if w == 0 else " (ω→∞)" if math.isinf(w)
                                                else f" at {w:.4g} rad/s")
        return (f"{self.actuator}: GM upper {g(self.gain_margin_upper_db, ' dB', '{:+.2f}')}"
                f"{where(self.gain_margin_upper_freq)}, lower {g(self.gain_margin_lower_db, ' dB', '{:+.2f}')}"
                f"{where(self.gain_margin_lower_freq)}; PM {g(self.phase_margin_deg, ' deg', '{:.1f}')}"
                f"{where(self.phase_margin_freq)}; delay margin {g(self.delay_margin_s, ' s')}; "
                f"disk α {self.disk_alpha:.3f} (±{self.disk_phase_deg:.1f} deg); "
                f"P/N/Z {self.open_loop_rhp}/{self.encirclements}/{self.closed_loop_rhp}")

    def to_dict(self) -> dict:
        d = dataclasses.asdict(self)
        return {k: ("inf" if isinstance(v, float) and math.isinf(v) else v) for k, v in d.items()}


def siso_response(sys, omega) -> np.ndarray:
    """C (jωI − A)⁻¹ B + D of a SISO state space at ``omega`` (rad/s), one batched solve."""
    w = np.atleast_1d(np.asarray(omega, dtype=float))
    A, B, C, D = (np.asarray(m) for m in (sys.A, sys.B, sys.C, sys.D))
    n = A.shape[0]
    if n == 0:
        return np.full(len(w), complex(D[0, 0]))
    Z = 1j * w[:, None, None] * np.eye(n) - A
    X = np.linalg.solve(Z, np.broadcast_to(B[:, :1], (len(w), n, 1)))
    return (C[:1] @ X)[:, 0, 0] + D[0, 0]


def _speed(speed):
    v = speed_to_si(speed)
    if not v > 0:
        raise ModelError(f"speed = {speed!r}: must be > 0 (m/s)")
    return v


def _grid(A, cl_poles, omega):
    """Log grid over the loop's dynamics plus points packed around every lightly damped
    open- and closed-loop pole (where the phase of L or of 1 + L turns fast)."""
    lam = np.concatenate([np.linalg.eigvals(A) if A.size else np.zeros(0), cl_poles])
    if omega is not None:
        return np.unique(np.asarray(omega, dtype=float))
    top = max(1e4, 10 * float(np.abs(lam).max(initial=0.0)))
    w = np.logspace(-4, np.log10(top), 20000)
    osc = lam[(lam.imag > 0)]
    pts = (osc.imag[:, None] + np.abs(osc.real)[:, None] * np.tan(np.linspace(-1.5, 1.5, 41))).ravel()
    return np.unique(np.concatenate([w, pts[pts > 0]]))


def _root(f, a, b):
    return brentq(f, a, b, xtol=1e-13 * max(abs(a), abs(b), 1e-12), rtol=4 * np.finfo(float).eps,
                  maxiter=200)


def siso_margins(L, *, actuator: str = "u", speed_m_s: float = float("nan"), closed_poles=None,
                 omega=None) -> LoopMargins:
    """Margins of the return ratio ``L`` (SISO ``control.StateSpace``; closed loop 1 + L = 0).

    ``closed_poles``: the closed-loop poles from an independent model (default: the
    eigenvalues of A − B(1 + D)⁻¹C of L itself); they decide stability and Z.
    """
    A, B, C, D = (np.asarray(m, dtype=float) for m in (L.A, L.B, L.C, L.D))
    d = float(D[0, 0])
    if closed_poles is None:
        if abs(1 + d) < 1e-12:
            raise ModelError("1 + L(∞) = 0: the closed loop is improper (no margins)")
        closed_poles = np.linalg.eigvals(A - B @ C / (1 + d)) if A.size else np.zeros(0)
    closed_poles = np.asarray(closed_poles)
    P = int(np.sum(np.linalg.eigvals(A).real > _UNSTABLE)) if A.size else 0
    Z = int(np.sum(closed_poles.real > _UNSTABLE))
    w = _grid(A, closed_poles, omega)
    H = siso_response(L, w)
    # Nyquist: winding of 1 + L over ω from −∞ to ∞ (conjugate symmetry), L proper
    ret = 1 + np.concatenate([np.conj(H[::-1]), H])
    N = -int(np.round(np.sum(np.diff(np.unwrap(np.angle(ret)))) / (2 * np.pi)))
    if Z > 0:
        return LoopMargins(actuator, speed_m_s, False, f"closed loop unstable (Z = {Z})",
                           None, None, None, None, None, None, None, 0.0, None, None, None,
                           P, N, Z, Z == N + P)
    Lw = lambda x: siso_response(L, [x])[0]
    # real-axis crossings: sign changes of Im L (refined), and the limits ω = 0 and ω → ∞
    cands = []
    for i in np.flatnonzero(np.sign(H.imag[1:]) != np.sign(H.imag[:-1])):
        if H.imag[i] == 0:
            wc = w[i]
        else:
            wc = _root(lambda x: Lw(x).imag, w[i], w[i + 1])
        cands.append((Lw(wc).real, wc))
    if A.size == 0 or np.linalg.cond(A) < 1e13:
        cands.append((float(siso_response(L, [0.0])[0].real), 0.0))
    cands.append((d, math.inf))
    gm = [(-1.0 / r, f) for r, f in cands if r < 0]
    up = [(g, f) for g, f in gm if g > 1]
    lo = [(g, f) for g, f in gm if g < 1]
    gmu = min(up) if up else (None, None)
    gml = max(lo) if lo else (None, None)
    # gain crossovers |L| = 1 (refined)
    pm = dm = pmf = None
    mag = np.abs(H) - 1
    for j in np.flatnonzero(np.sign(mag[1:]) != np.sign(mag[:-1])):
        f = w[j] if mag[j] == 0 else _root(lambda x: abs(Lw(x)) - 1, w[j], w[j + 1])
        lag = np.angle(-Lw(f)) % (2 * np.pi)               # phase lag that puts L on −1, [0, 2π)
        m = np.degrees(lag) if lag <= np.pi else np.degrees(lag) - 360   # signed: − = lead
        if pm is None or abs(m) < abs(pm):
            pm, pmf = float(m), float(f)
        if f > 0 and (dm is None or lag / f < dm):
            dm = float(lag / f)                            # a delay only adds lag
    # balanced disk margin α = 2/max|S − T|, S − T = (1 − L)/(1 + L); peak refined
    st = lambda h: np.abs((1 - h) / (1 + h))
    v = st(H)
    k = int(np.argmax(v))
    peak, wpk = float(v[k]), float(w[k])
    if 0 < k < len(w) - 1:
        r = minimize_scalar(lambda u: -st(Lw(math.exp(u))), bounds=(math.log(w[k - 1]), math.log(w[k + 1])),
                            method="bounded", options={"xatol": 1e-10})
        if -r.fun > peak:
            peak, wpk = float(-r.fun), float(math.exp(r.x))
    for h, f in ((complex(siso_response(L, [0.0])[0]), 0.0), (complex(d), math.inf)):
        if np.isfinite(h) and st(h) > peak:
            peak, wpk = float(st(h)), f
    alpha = 2.0 / peak
    gain = (1 + alpha / 2) / (1 - alpha / 2) if alpha < 2 else math.inf
    phase = float(np.degrees(2 * np.arctan(alpha / 2)))
    return LoopMargins(actuator, speed_m_s, True, "closed loop stable", gmu[0], gmu[1], gml[0], gml[1],
                       pm, pmf, dm, alpha, gain, phase, wpk, P, N, Z, Z == N + P)


def loop_margins(family, speed, actuator: str = "T_bc", *, omega=None) -> LoopMargins:
    """Gain (upper and lower), phase, delay and disk margins of the loop broken at
    ``actuator`` (see :func:`broken_loop`) at ``speed`` (m/s or a quantity string), valid for
    open-loop unstable plants (Nyquist N from the winding of 1 + L(jω)).  Stability and Z
    come from the eigenvalues of the closed-loop model itself; an unstable closed loop
    has no margins."""
    speed = _speed(speed)
    L, _ = broken_loop(family, speed, actuator)
    poles = np.linalg.eigvals(system_matrix(as_model(family), speed))
    return siso_margins(L, actuator=actuator, speed_m_s=speed, closed_poles=poles, omega=omega)

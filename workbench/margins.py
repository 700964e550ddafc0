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
from plants.lti import Response
from plants.realization import first_order, system_matrix
from plants.units import speed_to_si

from .family import as_model

#: Real parts above this (1/s) count as unstable (as in workbench.stability).
_UNSTABLE = 1e-9


def loop_statespace(model, speed, b, rows, *, input, output, name, sign=1.0):
    """``control.StateSpace`` of ``model`` (its own M, C, K) from generalised forces along
    the columns of ``b`` to y = sign·(r_q q + r_v q̇ + r_a q̈), ``rows = (r_q, r_v, r_a)``
    (each a vector, or a matrix with one row per output); ``input``/``output`` a name or a
    list of names."""
    b = np.asarray(b, float)
    b = b[:, None] if b.ndim == 1 else b
    ins = [input] if isinstance(input, str) else list(input)
    outs = [output] if isinstance(output, str) else list(output)
    fo = first_order(dataclasses.replace(model, G=b, actuators=tuple(ins)), speed)
    r_q, r_v, r_a = (np.atleast_2d(r) for r in rows)
    C = sign * (r_q @ fo.Cq + r_v @ fo.Cv + r_a @ fo.Ca)
    D = sign * (r_a @ fo.Da_u)
    return ct.ss(fo.A, fo.Bu, C, D.reshape(len(outs), len(ins)), inputs=ins, outputs=outs,
                 states=list(fo.state_names), name=name)


def fed_actuators(model) -> list:
    """The actuators some feedback (gains or a closed controller) reaches."""
    return [a for a in model.actuators if any(np.any(u[model.actuators.index(a)]) for u in model.U)]


def broken_loops(family, speed, actuators=None):
    """The return-ratio matrix L(s) with the feedback broken at every actuator in
    ``actuators`` at once (default: all fed ones); closed loop det(I + L) = 0."""
    model = as_model(family)
    speed = _speed(speed)
    acts = fed_actuators(model) if actuators is None else list(actuators)
    if not acts:
        raise ModelError("no feedback reaches any actuator (passive vehicle)")
    idx = [model.actuators.index(a) for a in acts]
    G = model.G[:, idx]
    U = [u[idx] for u in model.U]
    open_model = dataclasses.replace(model, M=model.M + G @ U[2], C0=model.C0 + G @ U[1],
                                     K=model.K + G @ U[0], G=G, actuators=tuple(acts))
    return loop_statespace(open_model, speed, G, U, input=acts, output=[f"-{a}_return" for a in acts],
                           name="L_multiloop", sign=-1.0)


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


def freqresp(A, B, C, D, omega) -> np.ndarray:
    """C (jωI − A)⁻¹ B + D at ``omega`` (rad/s), shape (n_ω, n_out, n_in)."""
    return Response(A, B, C, D)(omega)


def siso_response(sys, omega) -> np.ndarray:
    """C (jωI − A)⁻¹ B + D of a SISO state space at ``omega`` (rad/s)."""
    return Response(sys.A, np.asarray(sys.B)[:, :1] if np.size(sys.B) else sys.B,
                    np.asarray(sys.C)[:1], np.asarray(sys.D)[:1, :1])(omega)[:, 0, 0]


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
    w = np.logspace(-4, np.log10(top), 8000)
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
    resp = Response(A, B, C, D)
    H = resp(w)[:, 0, 0]
    # Nyquist: winding of 1 + L over ω from −∞ to ∞ (conjugate symmetry), L proper
    ret = 1 + np.concatenate([np.conj(H[::-1]), H])
    N = -int(np.round(np.sum(np.diff(np.unwrap(np.angle(ret)))) / (2 * np.pi)))
    if Z > 0:
        return LoopMargins(actuator, speed_m_s, False, f"closed loop unstable (Z = {Z})",
                           None, None, None, None, None, None, None, 0.0, None, None, None,
                           P, N, Z, Z == N + P)
    Lw = lambda x: resp([x])[0, 0, 0]
    # real-axis crossings: sign changes of Im L (refined), and the limits ω = 0 and ω → ∞
    cands = []
    for i in np.flatnonzero(np.sign(H.imag[1:]) != np.sign(H.imag[:-1])):
        fa, fb = Lw(w[i]).imag, Lw(w[i + 1]).imag
        if fa == 0 or fb == 0:
            wc = w[i] if fa == 0 else w[i + 1]
        elif fa * fb < 0:
            wc = _root(lambda x: Lw(x).imag, w[i], w[i + 1])
        else:                       # a rounding-level sign flip, not a crossing
            continue
        cands.append((Lw(wc).real, wc))
    if A.size == 0 or np.linalg.cond(A) < 1e13:
        cands.append((float(Lw(0.0).real), 0.0))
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
        ga, gb = abs(Lw(w[j])) - 1, abs(Lw(w[j + 1])) - 1
        if ga * gb > 0:
            continue
        f = w[j] if ga == 0 else w[j + 1] if gb == 0 else _root(lambda x: abs(Lw(x)) - 1, w[j], w[j + 1])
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
    for h, f in ((complex(Lw(0.0)), 0.0), (complex(d), math.inf)):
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


def _mu_upper(Mw, *, sweeps: int = 4, iters: int = 48):
    """Upper bound of the structured singular value of each M (…, m, m) for a diagonal
    complex perturbation: min over positive diagonal D of σ̄(D M D⁻¹), which is convex in
    log D (exact for m ≤ 3).  Vectorised over the leading axis: coordinate-wise ternary
    search on log d_i ∈ [−12, 12], ``sweeps`` passes."""
    Mw = np.asarray(Mw)
    m = Mw.shape[-1]
    if m == 1:
        return np.abs(Mw[:, 0, 0])
    ld = np.zeros((Mw.shape[0], m))
    norm = lambda x: np.linalg.norm(np.exp(x)[:, :, None] * Mw * np.exp(-x)[:, None, :], 2, axis=(-2, -1))
    for _ in range(sweeps if m > 2 else 1):
        for i in range(1, m):
            lo, hi = np.full(len(Mw), -12.0), np.full(len(Mw), 12.0)
            for _ in range(iters):
                a, b = lo + (hi - lo) / 3, hi - (hi - lo) / 3
                xa, xb = ld.copy(), ld.copy()
                xa[:, i], xb[:, i] = a, b
                left = norm(xa) < norm(xb)
                hi = np.where(left, b, hi)
                lo = np.where(left, lo, a)
            ld[:, i] = 0.5 * (lo + hi)
    return np.minimum(norm(ld), norm(np.zeros_like(ld)))


@dataclass(frozen=True)
class MultiLoopDiskMargin:
    """Balanced disk margin for simultaneous, independent gain/phase changes at every
    ``actuators`` input: α = 2/max_ω μ(S − T) (μ upper bound by diagonal scaling, exact for
    up to three loops), with the equivalent gain factor and phase (deg).  0 when the
    closed loop is unstable."""

    actuators: tuple
    speed_m_s: float
    disk_alpha: float
    disk_gain_factor: float | None
    disk_phase_deg: float | None
    disk_freq: float | None
    closed_loop_stable: bool

    def to_dict(self) -> dict:
        d = dataclasses.asdict(self)
        d["actuators"] = list(self.actuators)
        return {k: ("inf" if isinstance(v, float) and math.isinf(v) else v) for k, v in d.items()}


def multiloop_disk_margin(family, speed, actuators=None, *, omega=None) -> MultiLoopDiskMargin:
    """Multi-loop (simultaneous) balanced disk margin at the plant inputs ``actuators``."""
    speed = _speed(speed)
    model = as_model(family)
    L = broken_loops(model, speed, actuators)
    acts = tuple(a.removeprefix("-").removesuffix("_return") for a in L.output_labels)
    poles = np.linalg.eigvals(system_matrix(model, speed))
    if np.any(poles.real > _UNSTABLE):
        return MultiLoopDiskMargin(acts, speed, 0.0, None, None, None, False)
    A, B, C, D = (np.asarray(x, float) for x in (L.A, L.B, L.C, L.D))
    w = _grid(A, poles, omega)
    m = D.shape[0]
    I = np.eye(m)

    resp = Response(A, B, C, D)

    def st(ws):
        S = np.linalg.inv(I + resp(ws))
        return S - (I - S)                                  # S − T, T = I − S

    coarse = w[:: max(1, len(w) // 4000)]
    mu = _mu_upper(st(coarse))
    k = int(np.argmax(mu))
    peak, wpk = float(mu[k]), float(coarse[k])
    if 0 < k < len(coarse) - 1:
        r = minimize_scalar(lambda u: -_mu_upper(st(math.exp(u)))[0],
                            bounds=(math.log(coarse[k - 1]), math.log(coarse[k + 1])), method="bounded",
                            options={"xatol": 1e-8})
        if -r.fun > peak:
            peak, wpk = float(-r.fun), float(math.exp(r.x))
    S_inf = np.linalg.inv(I + D)
    top = float(_mu_upper((S_inf - (I - S_inf))[None])[0])
    if top > peak:
        peak, wpk = top, math.inf
    alpha = 2.0 / peak
    gain = (1 + alpha / 2) / (1 - alpha / 2) if alpha < 2 else math.inf
    return MultiLoopDiskMargin(acts, speed, alpha, gain, float(np.degrees(2 * np.arctan(alpha / 2))), wpk, True)

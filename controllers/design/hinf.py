"""H2 and H∞ synthesis on the generalised plant (SLICOT through slycot, as python-control's
``h2syn``/``hinfsyn`` call it), on the scaled plant of :mod:`.scaling`.

* The accelerometers see the actuators directly (D22 ≠ 0), which SB10HD/SB10AD do not
  take: the controller K₀ is designed for y′ = y − D22·u and returned as
  K = K₀(I + D22 K₀)⁻¹ (exact loop transformation).
* H∞: python-control's ``hinfsyn`` starts SB10AD's γ-iteration at γ = 1e100, which can
  run for minutes or hang (python-control issues #152 and #367).  Here the iteration
  starts from a γ known to be achievable — the H∞ norm of the H2 design's closed loop —
  and every SLICOT call runs in a child process with a time limit; ``method='bisection'``
  bisects γ with SB10FD (one fixed-γ synthesis per step) instead.  A failure says why.
* Achieved norms are recomputed from the returned SI controller: H2 by a Lyapunov
  equation and by frequency integration (:func:`.check.achieved`), the H∞ norm by
  SLICOT AB13DD (``control.linfnorm``) and by a dense frequency sweep.
"""
from __future__ import annotations

import contextlib
import multiprocessing as mp
import os
import signal
import time

import control as ct
import numpy as np

from plants import ModelError

from plants import validation
from .check import achieved
from .lqg import _check_effort
from .norms import closed_loop, hinf_norm  # noqa: F401 (hinf_norm re-exported)
from .result import Design
from .scaling import scale


class SynthesisError(ModelError):
    """A synthesis routine failed, was infeasible or ran out of time (the message says which)."""


def _child(conn, name, args, kwargs):
    import signal
    signal.signal(signal.SIGTERM, signal.SIG_DFL)      # the parent's handlers are not the child's
    signal.signal(signal.SIGINT, signal.SIG_IGN)       # Ctrl-C is the parent's to handle
    try:
        import slycot
        conn.send(("ok", getattr(slycot, name)(*args, **kwargs)))
    except Exception as exc:                                   # reported to the parent
        conn.send(("error", validation.error_text(exc)))             # one line, never empty
    finally:
        conn.close()


class _Child:
    """The SLICOT call's child process: a ``multiprocessing`` fork, or — in a daemonic
    process (a dask worker), which ``multiprocessing`` does not let have children — a
    plain ``os.fork`` that runs the same function and ends with ``os._exit``."""

    def __init__(self, ctx, conn, name, args, kwargs):
        self.proc = self.pid = None
        if not mp.current_process().daemon:
            self.proc = ctx.Process(target=_child, args=(conn, name, args, kwargs), daemon=True)
            self.proc.start()
            return
        pid = os.fork()
        if pid == 0:                                    # the child: never returns
            try:
                _child(conn, name, args, kwargs)
            finally:
                os._exit(0)
        self.pid = pid

    def terminate(self):
        if self.proc is not None:
            self.proc.terminate()
            return
        with contextlib.suppress(ProcessLookupError):
            os.kill(self.pid, signal.SIGTERM)

    def join(self, timeout):
        if self.proc is not None:
            self.proc.join(timeout)
            return
        end = time.monotonic() + timeout
        while True:                                     # reap it (no zombie); kill it if it lingers
            try:
                if os.waitpid(self.pid, os.WNOHANG)[0] != 0:
                    return
            except ChildProcessError:                   # already reaped
                return
            if time.monotonic() > end:
                with contextlib.suppress(ProcessLookupError, ChildProcessError):
                    os.kill(self.pid, signal.SIGKILL)
                    os.waitpid(self.pid, 0)
                return
            time.sleep(0.005)


def run_slicot(name, *args, time_limit_s: float = 60.0, advice: str = "raise time_limit_s", **kwargs):
    """Call ``slycot.<name>(*args)`` in a child process; kill it after ``time_limit_s``
    (``advice``: what the time-out message tells the caller to do — only options it has)."""
    time_limit_s = validation.number(time_limit_s, "time_limit_s", unit="s", lo=0, hi=86400, hi_open=False)
    ctx = mp.get_context("fork")
    parent, child = ctx.Pipe(duplex=False)
    proc = _Child(ctx, child, name, args, kwargs)
    child.close()
    if not parent.poll(time_limit_s):
        proc.terminate()
        proc.join(1.0)
        raise SynthesisError(f"{name} did not finish within {time_limit_s:g} s (SLICOT; see "
                             f"python-control issues #152/#367); {advice}")
    status, value = parent.recv()
    proc.join(1.0)
    if status != "ok":
        raise SynthesisError(f"{name} failed: {value}")
    return value


def _zero_d22(sp):
    """Plant matrices (A, B, C, D) with D22 := 0, and the dimensions."""
    D = sp.D.copy()
    nz, nw = sp.C1.shape[0], sp.B1.shape[1]
    D[nz:, nw:] = 0.0
    return sp.A, sp.B, sp.C, D


def _restore_d22(Ak, Bk, Ck, Dk, D22):
    """K = K₀(I + D22 K₀)⁻¹ for K₀ designed against y′ = y − D22 u."""
    E = np.linalg.inv(np.eye(Dk.shape[0]) + Dk @ D22)
    return (Ak - Bk @ D22 @ E @ Ck, Bk @ (np.eye(D22.shape[0]) - D22 @ E @ Dk), E @ Ck, E @ Dk)


def _controller(problem, sp, Ak, Bk, Ck, Dk, name):
    Ak, Bk, Ck, Dk = _restore_d22(Ak, Bk, Ck, Dk, sp.D22)
    Ak, Bk, Ck, Dk = sp.controller_to_si(Ak, Bk, Ck, Dk)
    return ct.ss(Ak, Bk, Ck, Dk, inputs=list(problem.sensors), outputs=list(problem.actuators),
                 states=[f"{name}_{i + 1}" for i in range(Ak.shape[0])], name=name)


def h2(problem, *, time_limit_s: float = 60.0, name: str = "H2") -> Design:
    """H2-optimal controller (SLICOT SB10HD) of the problem's generalised plant.

    Parameters
    ----------
    problem : DesignProblem
        The generalised plant (vehicle at its design speed, sensors, actuators, weights).
    time_limit_s : float
        Time limit of the SLICOT call (run in a child process), s; in (0, 86400].
    name : str
        The design's name.

    Returns
    -------
    Design
        ``controller``: a named ``control.StateSpace`` (inputs the sensor names, outputs the
        actuator names, u = K y, SI units); ``info``: solver, status, weights and the norms
        recomputed from the SI controller.
        ``info['h2_norm']`` (Lyapunov / frequency integration) and ``info['hinf_norm']``
        (AB13DD / frequency sweep) are dimensionless (the weighted signals are).
    """
    _check_effort(problem)
    sp = scale(problem)
    A, B, C, D = _zero_d22(sp)
    p = problem.partition
    t0 = time.perf_counter()
    Ak, Bk, Ck, Dk, rcond = run_slicot("sb10hd", A.shape[0], B.shape[1], C.shape[0], p["nu"], p["ny"],
                                       A, B, C, D, time_limit_s=time_limit_s)
    K = _controller(problem, sp, Ak, Bk, Ck, Dk, "h2")
    info = {"solver": "slycot sb10hd (SLICOT)", "status": "solved", "solve_time_s": time.perf_counter() - t0,
            "rcond": [float(x) for x in rcond], "weights": problem.weights.to_dict()}
    info.update(achieved(problem, K))
    if not info["closed_loop_stable_design_model"]:
        raise SynthesisError("SB10HD returned a controller that does not stabilise the design model "
                             f"(max Re λ = {info['max_real_pole_per_s']:.3g} 1/s)")
    return Design(K, "h2", problem, info, name=name)


def _gamma_start(problem, sp, time_limit_s, advice="raise time_limit_s"):
    """An achievable γ: the H∞ norm of the H2 design's closed loop (scaled plant)."""
    A, B, C, D = _zero_d22(sp)
    p = problem.partition
    Ak, Bk, Ck, Dk, _ = run_slicot("sb10hd", A.shape[0], B.shape[1], C.shape[0], p["nu"], p["ny"],
                                   A, B, C, D, time_limit_s=time_limit_s, advice=advice)
    return hinf_norm(*_scaled_closed_loop(sp, (Ak, Bk, Ck, Dk)), sweep=False)["slicot_ab13dd"]


def _scaled_closed_loop(sp, K):
    return closed_loop((sp.A, sp.B1, sp.B2, sp.C1, sp.C2, sp.D11, sp.D12, sp.D21, sp.D22),
                       *_restore_d22(*(np.asarray(x, float) for x in K), sp.D22))


def _admissible(sp, K, gamma, *, norm: bool = False):
    """Does K (scaled, for D22 = 0) stabilise the scaled plant (SB10FD does not check
    that itself) — and, with ``norm``, keep ‖T_zw‖∞ ≤ γ (AB13DD)?"""
    Acl, Bcl, Ccl, Dcl = _scaled_closed_loop(sp, K)
    if np.linalg.eigvals(Acl).real.max() >= 0:
        return False, "closed loop unstable"
    if not norm:
        return True, ""
    g = hinf_norm(Acl, Bcl, Ccl, Dcl, sweep=False)["slicot_ab13dd"]
    return (g <= gamma * (1 + 1e-6)), f"‖T_zw‖∞ = {g:.6g} > γ = {gamma:.6g}"


def hinf(problem, *, method: str = "optimal", gamma_tol: float = 1e-2, time_limit_s: float = 60.0,
         name: str = "H∞") -> Design:
    """H∞ (sub)optimal controller of the problem's generalised plant (the weighted
    performance signals and efforts against rail and sensor noise: a mixed-sensitivity
    problem in generalised-plant form).

    ``method='optimal'``: SLICOT SB10AD γ-iteration (bisection, ``job=1``) started from an
    achievable γ; ``'bisection'``: bisection on γ with SB10FD down to relative ``gamma_tol``.
    Each SLICOT call has ``time_limit_s``.  The achieved γ is recomputed two ways.

    Parameters
    ----------
    problem : DesignProblem
        The generalised plant (vehicle at its design speed, sensors, actuators, weights).
    method : {'optimal', 'bisection'}
        SB10AD γ-iteration, or SB10FD bisection.
    gamma_tol : float
        Relative tolerance on γ, in (0, 1).
    time_limit_s : float
        Time limit of each SLICOT call, s; in (0, 86400].
    name : str
        The design's name.

    Returns
    -------
    Design
        ``controller``: a named ``control.StateSpace`` (inputs the sensor names, outputs the
        actuator names, u = K y, SI units); ``info``: solver, status, weights and the norms
        recomputed from the SI controller.
        ``info`` says the achieved γ (dimensionless) two ways, and whether the design fell
        back to bisection.
    """
    if method not in ("optimal", "bisection"):
        raise ModelError(f"method = {method!r}: expected 'optimal' or 'bisection'")
    gamma_tol = validation.number(gamma_tol, "gamma_tol", lo=0, hi=1)
    validation.number(time_limit_s, "time_limit_s", unit="s", lo=0, hi=86400, hi_open=False)
    _check_effort(problem)
    sp = scale(problem)
    A, B, C, D = _zero_d22(sp)
    p = problem.partition
    dims = (A.shape[0], B.shape[1], C.shape[0], p["nu"], p["ny"])
    t0 = time.perf_counter()
    advice = "raise time_limit_s" + (" or use method='bisection'" if method == "optimal" else "")
    g_hi = 1.05 * _gamma_start(problem, sp, time_limit_s, advice)
    note = None
    if method == "optimal":
        out = run_slicot("sb10ad", *dims, g_hi, A, B, C, D, job=1, gtol=gamma_tol, time_limit_s=time_limit_s,
                         advice=advice)
        gamma_solver, (Ak, Bk, Ck, Dk) = float(out[0]), out[1:5]
        steps = None
        ok, why = _admissible(sp, (Ak, Bk, Ck, Dk), max(gamma_solver, 1e-300) * (1 + gamma_tol), norm=True)
        if not ok:
            note = (f"SB10AD reported γ = {gamma_solver:.4g} but its controller fails the re-check ({why}); "
                    "fell back to SB10FD bisection")
            method = "bisection"
    if method == "bisection":
        best, lo, hi, steps = None, 0.0, g_hi, 0
        while hi - lo > gamma_tol * hi and steps < 40:
            g = 0.5 * (lo + hi) if best is not None else hi
            # SB10FD can "succeed" near the optimum with a controller that misses γ (ill-
            # conditioned Riccati equations): every step is re-checked (stability, AB13DD)
            try:
                Ak, Bk, Ck, Dk, _ = run_slicot("sb10fd", *dims, g, A, B, C, D, time_limit_s=time_limit_s)
                ok, why = _admissible(sp, (Ak, Bk, Ck, Dk), g, norm=True)
            except SynthesisError as exc:
                if "did not finish" in str(exc):
                    raise
                ok, why = False, str(exc)
            if ok:
                best, hi = (g, (Ak, Bk, Ck, Dk)), g
            elif best is None:
                raise SynthesisError(f"SB10FD found no admissible controller even at γ = {g:.4g}: {why}")
            else:
                lo = g
            steps += 1
        gamma_solver, (Ak, Bk, Ck, Dk) = best
    K = _controller(problem, sp, np.asarray(Ak), np.asarray(Bk), np.asarray(Ck), np.asarray(Dk), "hinf")
    Acl, Bcl, Ccl, Dcl = closed_loop(problem.blocks(), *(np.asarray(x, float) for x in (K.A, K.B, K.C, K.D)))
    if np.linalg.eigvals(Acl).real.max() >= 0:
        raise SynthesisError("the H∞ controller does not stabilise the design model (recomputed poles)")
    norms = hinf_norm(Acl, Bcl, Ccl, Dcl)
    if norms["slicot_ab13dd"] > gamma_solver * (1 + 1e-6) or abs(norms["frequency_sweep"] / norms["slicot_ab13dd"] - 1) > 1e-4:
        raise SynthesisError(f"the H∞ re-check fails: γ = {gamma_solver:.6g}, recomputed ‖T_zw‖∞ = "
                             f"{norms['slicot_ab13dd']:.6g} (AB13DD) / {norms['frequency_sweep']:.6g} (sweep)")
    info = {"solver": f"slycot {'sb10ad (job=1)' if method == 'optimal' else 'sb10fd bisection'} (SLICOT)",
            "status": "solved" if note is None else "solved (fallback)", "note": note,
            "solve_time_s": time.perf_counter() - t0, "gamma_start": g_hi,
            "gamma_solver": gamma_solver, "gamma_recomputed": norms, "bisection_steps": steps,
            "weights": problem.weights.to_dict()}
    info.update(achieved(problem, K))
    return Design(K, "hinf", problem, info, name=name)

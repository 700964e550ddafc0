"""What a design achieved on its design model, recomputed from the returned SI controller
(not from the solver's own numbers): closed-loop poles, the H2 norm by a Lyapunov
equation and by frequency integration, and the RMS of each performance signal in its
physical unit."""
from __future__ import annotations

import numpy as np

from .norms import balanced, closed_loop, h2_frequency, h2_lyapunov, hinf_norm, rms_per_output  # noqa: F401


def achieved(problem, K) -> dict:
    """Closed-loop facts of controller ``K`` (control.StateSpace, SI, u = K y) on the
    design model of ``problem``; a controller whose signals do not match raises."""
    from plants import SignalError
    if list(K.input_labels) != list(problem.sensors) or list(K.output_labels) != list(problem.actuators):
        raise SignalError(f"controller signals {list(K.input_labels)} -> {list(K.output_labels)} do not match the "
                          f"problem's sensors {list(problem.sensors)} and actuators {list(problem.actuators)}")
    Ak, Bk, Ck, Dk = (np.asarray(x, float) for x in (K.A, K.B, K.C, K.D))
    Ak = Ak.reshape(K.nstates, K.nstates)
    A, B, C, D = closed_loop(problem.blocks(), Ak, Bk.reshape(K.nstates, -1), Ck.reshape(-1, K.nstates), Dk)
    return closed_loop_facts(problem, A, B, C, D)


def closed_loop_facts(problem, A, B, C, D) -> dict:
    """Stability, H2 norm (two ways: Lyapunov, frequency integration), H∞ norm (two ways:
    SLICOT AB13DD, refined frequency sweep) and per-output RMS (physical units) of a closed
    loop (A, B, C, D) from the problem's disturbances to its performance signals — the
    numbers of the controller that is returned, saved and scored (a reduced one's own)."""
    poles = np.linalg.eigvals(A)
    stable = bool(poles.real.max() < 0)
    out = {"closed_loop_stable_design_model": stable,
           "max_real_pole_per_s": float(poles.real.max()),
           "closed_loop_states": int(A.shape[0])}
    if not stable:
        return out
    Ab, Bb, Cb = balanced(A, B, C)
    h_l, h_f = h2_lyapunov(Ab, Bb, Cb, D), h2_frequency(Ab, Bb, Cb)
    rms = rms_per_output(Ab, Bb, Cb)
    out["h2_norm"] = {"lyapunov": h_l, "frequency_integration": h_f,
                      "relative_difference": abs(h_l - h_f) / h_l if h_l else 0.0}
    out["hinf_norm"] = hinf_norm(Ab, Bb, Cb, D)
    out["rms_design_model"] = {
        name: {"value": float(r * problem.performance_scale[name][0]), "unit": problem.performance_scale[name][1]}
        for name, r in zip(problem.partition["performance"], rms)}
    return out

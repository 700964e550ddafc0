"""Exact-delay responses of one output, batched over speeds and frequencies."""
from __future__ import annotations

import numpy as np

from plants import ModelError
from plants.frequency import output_response, solve
from plants.model import Output


def output_rows(model, output):
    """The :class:`plants.Output` for a name, an Output, or a carbody position ρ (float)."""
    from plants.assembly import carbody_point_output
    if isinstance(output, Output):
        return output
    if isinstance(output, (int, float)) and not isinstance(output, bool):
        return carbody_point_output(model, float(output))
    try:
        return model.outputs[output]
    except KeyError:
        raise ModelError(f"unknown output {output!r}; expected one of {list(model.outputs)} "
                         "or a carbody position rho (float)") from None


#: (speed, frequency) points per batched solve: bounds the temporaries (a few kB per point).
CHUNK_POINTS = 50_000


def rail_response(model, output, speeds, omega, *, delays: bool = True, input_name="y_rf"):
    """Complex response of ``output`` per unit ``input_name``, shape (n_speeds, n_omega),
    solved in batches of at most :data:`CHUNK_POINTS` points (same numbers, bounded memory)."""
    o = output_rows(model, output)
    V = np.atleast_1d(np.asarray(speeds, dtype=float))
    w = np.atleast_1d(np.asarray(omega, dtype=float))
    step = max(1, CHUNK_POINTS // max(1, V.size))
    out = np.empty((V.size, w.size), dtype=complex)
    for j in range(0, w.size, step):
        Q, d = solve(model, V, w[j:j + step], (input_name,), delays=delays)
        out[:, j:j + step] = output_response(o, Q, d, w[j:j + step], (input_name,))[..., 0]
    return out


#: total frequencies pole_patch adds per call (split among the poles it keeps)
PATCH_BUDGET = 3000


def pole_patch(model, speeds, w_lo, w_hi, *, n, theta=1.5, max_damping=None, closed=False):
    """Frequencies (rad/s) packed around the oscillatory poles at ``speeds``:
    ω = Im λ + |Re λ|·tan θ for n values of θ in [−theta, theta], which resolves a
    resonance of any sharpness with a fixed number of points.  Poles are kept if
    |Re λ| < max_damping·Im λ, or (``max_damping=None``) if Im λ lies in the band;
    points are kept inside (w_lo, w_hi), or [w_lo, w_hi] when ``closed``."""
    from plants.realization import system_matrix
    lam = np.linalg.eigvals(system_matrix(model, np.atleast_1d(speeds))).ravel()
    lam = lam[lam.imag > 0]
    if max_damping is None:
        lam = lam[(lam.imag > w_lo) & (lam.imag < w_hi)]
    else:
        lam = lam[np.abs(lam.real) < max_damping * lam.imag]
    # a fixed budget of points: a closed-loop model with a high-order controller has many
    # lightly damped poles, and 64 tan-spaced points already resolve one resonance
    n = int(min(n, max(64, PATCH_BUDGET // max(len(lam), 1))))
    pts = (lam.imag[:, None] + np.abs(lam.real)[:, None] * np.tan(np.linspace(-theta, theta, n))).ravel()
    keep = (pts >= w_lo) & (pts <= w_hi) if closed else (pts > w_lo) & (pts < w_hi)
    return pts[keep]

"""Scoring a speed-scheduled controller: at each speed the controller K(V) of the schedule
(:class:`controllers.design.ScheduledController`, affine in 1/V, the nearest vertex's
outside its range) is closed around the vehicle; over a speed range the closed loop's
first-order matrix is affine in θ = 1/V inside the schedule (checked at the midpoint), so
the stability scan stays one batched eigenvalue call."""
from __future__ import annotations

import numpy as np

from plants import ModelError
from plants.realization import system_matrix

from . import lpv
from .stability import UNSTABLE_TOL, CriticalSpeeds, Crossing
from .modes import modes


def closed_model(family, sched, speed):
    """The vehicle with the schedule's controller at ``speed`` closed (a SecondOrderModel)."""
    fam = {k: v for k, v in dict(family).items() if k != "controller"}
    return lpv.closed_model(lpv.frozen_family(fam), sched, speed=speed)


def system_matrices(family, sched, speeds) -> np.ndarray:
    """A(V) of the scheduled closed loop at every speed (m/s), batched."""
    V = np.asarray(speeds, dtype=float)
    lo, hi = sched.speed_range_m_s
    out = np.empty((len(V),) + system_matrix(closed_model(family, sched, lo), lo).shape)
    below, above = V < lo, V > hi
    inside = ~(below | above)
    if below.any():
        out[below] = system_matrix(closed_model(family, sched, lo), V[below])
    if above.any():
        out[above] = system_matrix(closed_model(family, sched, hi), V[above])
    if inside.any():
        A_lo = system_matrix(closed_model(family, sched, lo), lo)
        A_hi = system_matrix(closed_model(family, sched, hi), hi)
        mid = 2.0 / (1.0 / lo + 1.0 / hi)
        A_mid = system_matrix(closed_model(family, sched, mid), mid)
        err = np.abs(A_mid - 0.5 * (A_lo + A_hi)).max() / np.abs(A_lo).max()
        if err > 1e-9:
            raise ModelError(f"the scheduled closed loop is not affine in 1/V (midpoint error {err:.2e}); "
                             "a controller reading acceleration sensors makes it so — score it speed by speed")
        t = (1.0 / V[inside] - 1.0 / hi) / (1.0 / lo - 1.0 / hi)
        out[inside] = A_hi[None] + t[:, None, None] * (A_lo - A_hi)[None]
    return out


def score_scheduled(family, design, V, rng, *, name=None, n_grid=600, margins=True):
    from scipy.optimize import brentq
    from .scoring import Scorecard, _describe, damping_ratios, speed_row
    sched = getattr(design, "controller", design)
    grid = np.linspace(rng[0], rng[1], n_grid)
    ev = np.linalg.eigvals(system_matrices(family, sched, grid))
    a = ev.real.max(axis=-1) - UNSTABLE_TOL
    unstable = a > 0
    f = lambda v: np.linalg.eigvals(system_matrices(family, sched, [v])[0]).real.max() - UNSTABLE_TOL
    crossings = []
    for i in np.flatnonzero(unstable[1:] != unstable[:-1]):
        vc = brentq(f, grid[i], grid[i + 1], xtol=0.01)
        direction = "loses" if unstable[i + 1] else "regains"
        probe = min(vc + 0.01, grid[-1]) if direction == "loses" else max(vc - 0.01, grid[0])
        mode = max(modes(closed_model(family, sched, probe), probe), key=lambda m: m.pole.real)
        crossings.append(Crossing(float(vc), direction, mode))
    cs = CriticalSpeeds((float(grid[0]), float(grid[-1])), float(grid[1] - grid[0]), bool(not unstable[0]),
                        crossings)
    zeta = damping_ratios(ev).min(axis=-1)
    k = int(np.argmin(zeta))
    stab = {"stable_over_range": bool(cs.stable_at_start and not cs.crossings), "stable_at_start": cs.stable_at_start,
            "crossings": [c.to_dict() for c in cs.crossings], "grid_points": int(n_grid),
            "least_damping": float(zeta[k]), "least_damping_speed_m_s": float(grid[k]),
            "max_real_part_per_s": float(ev.real.max())}
    rows = [speed_row(closed_model(family, sched, v), v, margins=margins) for v in V]
    desc = _describe(closed_model(family, sched, V[0]), sched(V[0]))
    desc["controller"]["method"] = "scheduled"
    desc["controller"]["schedule"] = {"rule": "affine in 1/V", "speed_range_m_s": list(sched.speed_range_m_s)}
    return Scorecard(name or getattr(design, "name", "scheduled"), desc, tuple(float(x) for x in rng), stab, rows)

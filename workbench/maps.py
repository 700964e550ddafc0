"""Stability maps over a parameter × speed plane (thesis Figs. 4-2, 7-2, 8-1, 9-7, 9-12)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from plants import ModelError
from plants.realization import system_matrix

from .progress import Progress
from .stability import UNSTABLE_TOL
from .sweep import stack_models


@dataclass(frozen=True, eq=False)
class StabilityMap:
    """Stability over ``values`` (parameter ``param``, SI) × ``speeds`` (m/s).

    ``abscissa[i, j]`` is max Re λ (1/s) at (values[i], speeds[j]) — NaN where the
    adaptive mode did not evaluate; ``stable[i, j]`` is defined everywhere.
    ``evaluated`` counts the eigenvalue problems solved.
    """

    param: str
    values: np.ndarray
    speeds: np.ndarray
    abscissa: np.ndarray
    stable: np.ndarray
    mode: str
    evaluated: int

    def boundary_speeds(self, i: int) -> list[tuple[float, float, str]]:
        """Cells along speed where stability changes for values[i]:
        (speed below, speed above, 'loses'|'regains')."""
        s = self.stable[i]
        out = []
        for j in np.flatnonzero(s[1:] != s[:-1]):
            out.append((float(self.speeds[j]), float(self.speeds[j + 1]),
                        "loses" if s[j] else "regains"))
        return out

    def to_dict(self) -> dict:
        return {"param": str(self.param), "values": self.values.tolist(),
                "speeds_m_s": self.speeds.tolist(), "stable": self.stable.tolist(),
                "abscissa_per_s": np.where(np.isnan(self.abscissa), None, self.abscissa).tolist(),
                "mode": self.mode, "evaluated": self.evaluated}


def _abscissa(stack, rows, cols, speeds):
    """max Re λ at the (rows[k], cols[k]) grid points, batched."""
    m = stack.model
    C = stack.C0[rows] + stack.C1[rows] / speeds[cols][:, None, None]
    A = system_matrix(m, None, M=stack.M[rows], C=C, K=stack.K[rows])
    return np.linalg.eigvals(A).real.max(axis=-1)


def _abscissa_grid(stack, speeds, progress, chunk_points=20000):
    nv, ns = len(stack.values), len(speeds)
    out = np.empty((nv, ns))
    rows_per = max(1, chunk_points // ns)
    m = stack.model
    with progress as bar:
        for i0 in range(0, nv, rows_per):
            sl = slice(i0, min(nv, i0 + rows_per))
            C = stack.C0[sl, None] + stack.C1[sl, None] / speeds[None, :, None, None]
            A = system_matrix(m, None, M=stack.M[sl, None], C=C, K=stack.K[sl, None])
            out[sl] = np.linalg.eigvals(A).real.max(axis=-1)
            bar.update(sl.stop - sl.start)
    return out


def stability_map(family, param, values, speeds, *, mode: str = "full", coarse: int = 8,
                  progress=None) -> StabilityMap:
    """Stable/unstable regions over ``param`` × speed.

    Parameters
    ----------
    family : mapping of ``plants.build`` arguments without ``speed`` (``eps`` allowed)
    param : str or callable — see :mod:`workbench.sweep`
    values : 1-D array, the parameter (SI)
    speeds : 1-D array, m/s (> 0)
    mode : {'full', 'adaptive'}
        'full' solves every grid point: matrices stacked and sent to LAPACK in
        chunks.  'adaptive' solves a lattice of stride ``coarse`` and then only
        the cells whose corners disagree, halving the stride down to one grid
        cell; regions wholly inside one coarse cell (narrower than ``coarse``
        grid steps in both directions) can be missed.
    progress : bool or None — progress bar on stderr; None = only on a terminal
    """
    speeds = np.asarray(speeds, dtype=float)
    if speeds.ndim != 1 or speeds.size < 2 or not np.all(speeds > 0):
        raise ModelError("speeds: expected a 1-D array of at least 2 speeds > 0 (m/s)")
    if mode not in ("full", "adaptive"):
        raise ModelError(f"mode={mode!r}: expected 'full' or 'adaptive'")
    stack = stack_models(family, param, values)
    nv, ns = len(stack.values), len(speeds)
    name = getattr(param, "__name__", param)
    if mode == "full":
        a = _abscissa_grid(stack, speeds, Progress(nv, f"stability map {name}", progress))
        return StabilityMap(name, stack.values, speeds, a, a <= UNSTABLE_TOL, "full", nv * ns)

    a = np.full((nv, ns), np.nan)
    stable = np.zeros((nv, ns), dtype=bool)
    step = max(1, int(coarse))
    ri = np.unique(np.r_[np.arange(0, nv, step), nv - 1])
    ci = np.unique(np.r_[np.arange(0, ns, step), ns - 1])
    R, Cc = np.meshgrid(ri, ci, indexing="ij")
    a[R, Cc] = _abscissa(stack, R.ravel(), Cc.ravel(), speeds).reshape(R.shape)
    count = R.size
    cells = [(r0, r1, c0, c1) for r0, r1 in zip(ri[:-1], ri[1:]) for c0, c1 in zip(ci[:-1], ci[1:])]
    levels = max(1, int(np.ceil(np.log2(step))) + 1)
    with Progress(levels, f"stability map {name} (adaptive)", progress) as bar:
        while cells:
            mixed = []
            for r0, r1, c0, c1 in cells:
                corners = a[[r0, r0, r1, r1], [c0, c1, c0, c1]] <= UNSTABLE_TOL
                if corners.all() or not corners.any():
                    stable[r0:r1 + 1, c0:c1 + 1] = corners[0]     # uniform cell: paint it
                elif r1 - r0 > 1 or c1 - c0 > 1:
                    mixed.append((r0, r1, c0, c1))
            # split every mixed cell at its midpoints and evaluate the new lattice points
            cells, need = [], set()
            for r0, r1, c0, c1 in mixed:
                rr = sorted({r0, (r0 + r1) // 2, r1})
                cc = sorted({c0, (c0 + c1) // 2, c1})
                need.update((r, c) for r in rr for c in cc)
                cells += [(ra, rb, ca, cb) for ra, rb in zip(rr[:-1], rr[1:])
                          for ca, cb in zip(cc[:-1], cc[1:])]
            pts = np.array([rc for rc in need if np.isnan(a[rc])], dtype=int).reshape(-1, 2)
            if len(pts):
                a[pts[:, 0], pts[:, 1]] = _abscissa(stack, pts[:, 0], pts[:, 1], speeds)
                count += len(pts)
            bar.update()
    known = ~np.isnan(a)
    stable[known] = a[known] <= UNSTABLE_TOL
    return StabilityMap(name, stack.values, speeds, a, stable, "adaptive", count)



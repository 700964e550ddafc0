"""Stability maps over a parameter × speed plane (thesis Figs. 4-2, 7-2, 8-1, 9-7, 9-12)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.ndimage import binary_dilation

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
    count = 0

    def lattice(n, stride):
        return np.unique(np.r_[np.arange(0, n, stride), n - 1])

    def evaluate(rr, cc):
        """Evaluate the grid points rr × cc (a lattice) not yet known."""
        R, C = np.meshgrid(rr, cc, indexing="ij")
        evaluate_points(R.ravel(), C.ravel())

    def evaluate_points(R, C):
        nonlocal count
        todo = np.isnan(a[R, C])
        if todo.any():
            pts = np.unique(np.stack([R[todo], C[todo]], axis=1), axis=0)
            a[pts[:, 0], pts[:, 1]] = _abscissa(stack, pts[:, 0], pts[:, 1], speeds)
            count += len(pts)

    def evaluate_cells(mask):
        """Evaluate the four corners of every cell in ``mask`` (one batched call)."""
        i, j = np.nonzero(mask)
        R = np.concatenate([rows[i], rows[i], rows[i + 1], rows[i + 1]])
        C = np.concatenate([cols[j], cols[j + 1], cols[j], cols[j + 1]])
        evaluate_points(R, C)

    stride = 1 << max(0, int(np.floor(np.log2(max(1, int(coarse))))))
    rows, cols = lattice(nv, stride), lattice(ns, stride)
    evaluate(rows, cols)
    candidate = np.ones((len(rows) - 1, len(cols) - 1), dtype=bool)
    with Progress(int(np.log2(stride)) + 1, f"stability map {name} (adaptive)", progress) as bar:
        while True:
            S = a[np.ix_(rows, cols)] <= UNSTABLE_TOL
            mixed = candidate & ((S[:-1, :-1] != S[1:, :-1]) | (S[:-1, :-1] != S[:-1, 1:])
                                 | (S[:-1, :-1] != S[1:, 1:]))
            # refine the mixed cells and their neighbours: a boundary that bulges into
            # a cell next to a mixed one is caught even if that cell's corners agree
            active = binary_dilation(mixed, np.ones((3, 3), dtype=bool)) if mixed.any() else mixed
            missing = active & ~candidate
            if missing.any():                              # evaluate the newly added cells' corners
                evaluate_cells(missing)
                S = a[np.ix_(rows, cols)] <= UNSTABLE_TOL
            for i, j in zip(*np.nonzero(~active & candidate)):   # uniform cells: paint them
                stable[rows[i]:rows[i + 1] + 1, cols[j]:cols[j + 1] + 1] = S[i, j]
            bar.update()
            if stride == 1 or not active.any():
                break
            stride //= 2
            fr, fc = lattice(nv, stride), lattice(ns, stride)
            pr = np.clip(np.searchsorted(rows, fr[:-1], side="right") - 1, 0, len(rows) - 2)
            pc = np.clip(np.searchsorted(cols, fc[:-1], side="right") - 1, 0, len(cols) - 2)
            candidate = active[np.ix_(pr, pc)]
            rows, cols = fr, fc
            evaluate_cells(candidate)
    known = ~np.isnan(a)
    stable[known] = a[known] <= UNSTABLE_TOL
    return StabilityMap(name, stack.values, speeds, a, stable, "adaptive", count)



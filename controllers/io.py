"""Saved controllers, for checking from outside: ``.mat`` (MATLAB, scipy.io.savemat) and
``.npz``.  Contents: ``A``, ``B``, ``C``, ``D`` (empty A/B/C for a static law), ``inputs``
and ``outputs`` (the plant's sensor and actuator names, in column/row order; u = K y, no
hidden sign), ``carbody``, ``truck``, ``yaw_secondary``, ``speed_m_s`` (design speed or
speeds), ``method``; a scheduled controller's vertex files add ``theta`` (1/V of the
vertex, s/m) and ``schedule = "affine in 1/V"``."""
from __future__ import annotations

from pathlib import Path

import control as ct
import numpy as np
import scipy.io

from plants import ModelError

_META = ("carbody", "truck", "yaw_secondary", "method", "schedule")


def save_controller(path, K: ct.StateSpace, *, method: str = "given", speed_m_s=None, carbody=None,
                    truck=None, yaw_secondary=None, **extra) -> Path:
    """Write ``K`` (a named ``control.StateSpace``) to ``path`` (.mat or .npz)."""
    path = Path(path)
    data = {"A": np.asarray(K.A, float).reshape(K.nstates, K.nstates),
            "B": np.asarray(K.B, float).reshape(K.nstates, K.ninputs),
            "C": np.asarray(K.C, float).reshape(K.noutputs, K.nstates),
            "D": np.asarray(K.D, float).reshape(K.noutputs, K.ninputs),
            "inputs": list(K.input_labels), "outputs": list(K.output_labels), "method": method,
            "name": K.name}
    for key, val in (("carbody", carbody), ("truck", truck), ("yaw_secondary", yaw_secondary)):
        if val is not None:
            data[key] = val
    if speed_m_s is not None:
        data["speed_m_s"] = np.atleast_1d(np.asarray(speed_m_s, float))
    for key, val in extra.items():
        data[key] = val
    if path.suffix == ".mat":
        mat = dict(data)
        mat["inputs"] = np.array(data["inputs"], dtype=object)
        mat["outputs"] = np.array(data["outputs"], dtype=object)
        scipy.io.savemat(path, mat, oned_as="column")
    elif path.suffix == ".npz":
        np.savez(path, **{k: (np.array(v) if isinstance(v, (list, str)) else v) for k, v in data.items()})
    else:
        raise ModelError(f"{path}: expected a .mat or .npz file name")
    return path


def _text(x):
    a = np.asarray(x)
    if a.dtype == object or a.size == 1:
        a = a.ravel()
        return str(a[0]) if a.size else ""
    return str(a)


def _names(x, path, key):
    a = np.asarray(x, dtype=object).ravel()
    out = []
    for v in a:
        v = np.asarray(v).ravel()
        out.append(str(v[0]) if v.size else "")
    if not all(out):
        raise ModelError(f"{path}: '{key}' holds an empty name")
    return out


def load_controller(path) -> ct.StateSpace:
    """Read a controller written by :func:`save_controller` (or by MATLAB with the same
    fields: A, B, C, D and cell arrays ``inputs``/``outputs``).  The metadata is attached
    as ``K.meta`` (dict).  Shapes are checked against the names; errors name the file."""
    path = Path(path)
    if not path.exists():
        raise ModelError(f"{path}: no such controller file")
    try:
        if path.suffix == ".mat":
            raw = scipy.io.loadmat(path)
        elif path.suffix == ".npz":
            with np.load(path, allow_pickle=False) as z:
                raw = {k: z[k] for k in z.files}
        else:
            raise ModelError(f"{path}: expected a .mat or .npz file")
    except (ValueError, OSError) as exc:
        raise ModelError(f"{path}: cannot read ({exc})") from None
    for key in ("D", "inputs", "outputs"):
        if key not in raw:
            raise ModelError(f"{path}: missing '{key}' (a controller file needs A, B, C, D, inputs, outputs)")
    ins, outs = _names(raw["inputs"], path, "inputs"), _names(raw["outputs"], path, "outputs")
    D = np.asarray(raw["D"], float).reshape(len(outs), len(ins)) if np.size(raw["D"]) == len(outs) * len(ins) \
        else None
    if D is None:
        raise ModelError(f"{path}: D is {np.shape(raw['D'])}, expected {len(outs)}×{len(ins)} (outputs × inputs)")
    A = np.asarray(raw.get("A", np.zeros((0, 0))), float)
    n = A.shape[0] if A.size else 0
    A = A.reshape(n, n) if n else np.zeros((0, 0))
    B = np.asarray(raw.get("B", np.zeros((0, len(ins)))), float)
    C = np.asarray(raw.get("C", np.zeros((len(outs), 0))), float)
    if n and (B.size != n * len(ins) or C.size != len(outs) * n):
        raise ModelError(f"{path}: B is {B.shape}, C is {C.shape}; expected {n}×{len(ins)} and {len(outs)}×{n}")
    B = B.reshape(n, len(ins))
    C = C.reshape(len(outs), n)
    name = _text(raw["name"]) if "name" in raw else path.stem.replace(".", "_").replace("-", "_")
    K = ct.ss(A, B, C, D, inputs=ins, outputs=outs, name=name.replace(".", "_") or "controller")
    K.meta = {k: _text(raw[k]) for k in _META if k in raw}
    for key in ("speed_m_s", "theta"):
        if key in raw:
            K.meta[key] = np.asarray(raw[key], float).ravel().tolist()
    return K

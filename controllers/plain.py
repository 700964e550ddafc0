"""Controllers as plain data, so that they travel between processes (dask workers, pickles).

python-control's ``StateSpace`` does not pickle (python-control #1162: a lambda in its
``__init__``).  A system travels as its matrices, signal names, name, sampling time and the
``meta`` dict :func:`controllers.load_controller` attaches; rebuilt with ``control.ss`` from
the same arrays it is the same law bit for bit.  :class:`controllers.ScheduledController`,
:class:`controllers.protocol.FixedController`, :class:`controllers.design.Design` and
:class:`controllers.design.DesignProblem` pickle through these functions (their
``__reduce__``), so a synthesis can run as a task and its result come back whole.
"""
from __future__ import annotations

import control as ct
import numpy as np

__all__ = ["system_to_plain", "system_from_plain", "maybe_plain", "from_maybe_plain"]


def system_to_plain(K) -> dict:
    """A ``control.StateSpace`` as plain data (arrays, names, ``dt``, ``meta``).

    Parameters
    ----------
    K : control.StateSpace

    Returns
    -------
    dict
    """
    out = {"A": np.asarray(K.A), "B": np.asarray(K.B), "C": np.asarray(K.C), "D": np.asarray(K.D),
           "inputs": list(K.input_labels), "outputs": list(K.output_labels), "states": list(K.state_labels),
           "name": K.name, "dt": K.dt}
    if hasattr(K, "meta"):
        out["meta"] = dict(K.meta)
    return out


def system_from_plain(d) -> ct.StateSpace:
    """The ``control.StateSpace`` of :func:`system_to_plain`'s data (its ``meta`` attached
    when it had one).

    Parameters
    ----------
    d : dict

    Returns
    -------
    control.StateSpace
    """
    K = ct.ss(d["A"], d["B"], d["C"], d["D"], d.get("dt", 0), inputs=d["inputs"], outputs=d["outputs"],
              states=d["states"], name=d["name"])
    if "meta" in d:
        K.meta = dict(d["meta"])
    return K


def maybe_plain(obj):
    """A ``control.StateSpace`` (exactly that type) as ``("StateSpace", plain)``; anything
    else as it is (it pickles by itself)."""
    if type(obj) is ct.StateSpace:
        return ("StateSpace", system_to_plain(obj))
    return obj


def from_maybe_plain(obj):
    """The inverse of :func:`maybe_plain`."""
    if isinstance(obj, tuple) and len(obj) == 2 and obj[0] == "StateSpace" and isinstance(obj[1], dict):
        return system_from_plain(obj[1])
    return obj

"""Models along one scalar parameter, stacked for batched LAPACK calls.

A parameter is named by a string:

* a :class:`plants.VehicleParams` field (``"K_b"``, ``"f"``, …), value in SI;
* a gain ``"D1"`` … ``"D18"`` (SI), replacing that gain in the family's gains;
* ``"eps1"``, ``"eps2"``, ``"eps3"``: a relative-steering gain (Eqs. 7.1.4–7.1.6),
  the other two ε taken from ``family['eps']`` if given, else 0; the steering gains are
  added to the family's own ``gains`` (see :func:`workbench.as_model`), never replace them;
* ``"speed"`` (root loci only), m/s;

or by a callable ``value -> family mapping`` for anything else (e.g. σ_k of an
asymmetric secondary).  The speed always batches exactly through
C(V) = C0 + C1/V; along the parameter, models are assembled once per value, or
only twice when the matrices are affine in it (checked, not assumed).
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from plants import ModelError
from plants.control_law import GAIN_NAMES
from plants.params import field_names

from plants import validation
from workbench.closedloop import ClosedLoop, as_model

EPS = ("eps1", "eps2", "eps3")


def family_at(family: Mapping, param, value) -> Mapping:
    """The family mapping (or :class:`workbench.ClosedLoop` with a fixed controller) with
    ``param`` set to ``value``."""
    if isinstance(family, ClosedLoop):
        family = family.as_family()
    if callable(param):
        fam = param(value)
        if not isinstance(fam, Mapping):
            raise ModelError("a callable parameter must return a family mapping")
        return fam
    if "params" not in family:
        raise ModelError("family: missing key 'params'")
    fam = dict(family)
    if isinstance(param, str) and param in field_names():
        fam["params"] = fam["params"].replace(**{param: float(value)})
    elif param in GAIN_NAMES:
        gains = dict(fam.get("gains") or {})
        if hasattr(fam.get("gains"), "to_dict"):
            gains = fam["gains"].to_dict()
        gains[param] = float(value)
        fam["gains"] = gains
    elif param in EPS:
        from controllers.steering import eps_triple
        eps = list(eps_triple(fam.get("eps", (0.0, 0.0, 0.0)), "family['eps']"))
        eps[EPS.index(param)] = float(value)
        fam["eps"] = tuple(eps)                  # added to fam['gains'] by as_model
    else:
        raise ModelError(f"parameter {param!r}: expected a VehicleParams field {field_names()}, "
                         "a gain D1…D18, eps1/eps2/eps3 or a callable")
    return fam


@dataclass(frozen=True, eq=False)
class ModelStack:
    """M, C0, C1, K stacked along a parameter: arrays of shape (n_values, n, n)."""

    model: object          # a representative model (structure, names)
    values: np.ndarray
    M: np.ndarray
    C0: np.ndarray
    C1: np.ndarray
    K: np.ndarray
    affine: bool

    def damping(self, speeds):
        """C for every (value, speed): shape (n_values, n_speeds, n, n)."""
        v = np.asarray(speeds, dtype=float)
        return self.C0[:, None] + self.C1[:, None] / v[None, :, None, None]


def stack_models(family, param, values) -> ModelStack:
    """Assemble the family along ``param`` (see module docstring); ``values`` as given
    (the callers make them an ascending grid)."""
    values = validation.real_array(values, f"values of {getattr(param, '__name__', param)!r}")
    validation.check_size(f"values of {getattr(param, '__name__', param)!r}", values.size, "parameter_values")
    if isinstance(family, ClosedLoop):
        family = family.as_family()
    if not isinstance(family, Mapping):
        raise ModelError("family: expected a mapping of plants.build arguments (without speed) or a ClosedLoop")
    build = lambda v: as_model(family_at(family, param, v))
    m0 = build(values[0])
    if values.size >= 3 and values[-1] != values[0]:
        m1 = build(values[-1])
        mid = 0.5 * (values[0] + values[-1])
        mm = build(mid)
        mats = lambda m: (m.M, m.C0, m.C1, m.K)
        affine = all(np.allclose(b, 0.5 * (a + c), rtol=1e-12, atol=1e-12 * max(1.0, np.abs(c).max()))
                     for a, b, c in zip(mats(m0), mats(mm), mats(m1)))
        if affine:
            t = (values - values[0]) / (values[-1] - values[0])
            out = [a[None] + t[:, None, None] * (c - a)[None] for a, c in zip(mats(m0), mats(m1))]
            return ModelStack(m0, values, *out, affine=True)
    models = [m0] + [build(v) for v in values[1:]]
    out = [np.stack([getattr(m, k) for m in models]) for k in ("M", "C0", "C1", "K")]
    return ModelStack(m0, values, *out, affine=False)

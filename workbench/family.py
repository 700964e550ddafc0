"""A plant family: the arguments of ``plants.build`` without the speed."""
from __future__ import annotations

from collections.abc import Mapping

import plants
from plants import ModelError, SecondOrderModel
from plants.control_law import GAIN_NAMES, gain_vector
from plants.feedback import close

_KEYS = ("params", "carbody", "truck", "yaw_secondary", "gains", "controller")
_SWEEP_KEYS = ("eps",)


def as_model(family) -> SecondOrderModel:
    """Return the speed-independent model of ``family``.

    ``family`` is a :class:`plants.SecondOrderModel`, a :class:`plants.Plant`
    (its speed is ignored) or a mapping with ``params`` and optionally
    ``carbody``, ``truck``, ``yaw_secondary`` and ``gains`` (as for
    :func:`plants.build`), and ``eps`` = (ε1, ε2, ε3): relative-steering gains
    (Eqs. 7.1.4–7.1.6) *added to* ``gains`` (so a family with, say, D7/D8 keeps them
    when ε is swept), and optionally ``controller``: a linear controller with named
    sensor inputs and actuator outputs (a ``control.StateSpace``, a
    :class:`controllers.Design`, anything :func:`controllers.as_controller` takes), closed
    around the model by :func:`plants.feedback.close`.  Unknown keys are errors.
    """
    if isinstance(family, SecondOrderModel):
        return family
    if isinstance(family, plants.Plant):
        return family.model
    if isinstance(family, Mapping):
        unknown = sorted(set(family) - set(_KEYS) - set(_SWEEP_KEYS))
        if unknown:
            raise ModelError(f"family: unknown key(s) {unknown}; expected some of {list(_KEYS)} "
                             "(speed is not part of a family)")
        if "params" not in family:
            raise ModelError("family: missing key 'params'")
        fam = dict(family)
        if "eps" in fam:
            from controllers import relative_steering
            steer = relative_steering(fam["params"], fam.pop("eps"))
            base = fam.get("gains")
            fam["gains"] = steer if base is None else dict(zip(GAIN_NAMES, steer.vector + gain_vector(base)))
        controller = fam.pop("controller", None)
        model = plants.assemble(**fam)
        if controller is None:
            return model
        from controllers import as_controller
        K = as_controller(controller)
        return close(model, K.A, K.B, K.C, K.D, K.input_labels, K.output_labels, name=K.name,
                     state_names=[f"{K.name}_{x}" for x in K.state_labels])
    raise ModelError(f"family: expected a mapping of plants.build arguments, a Plant or a "
                     f"SecondOrderModel, got {type(family).__name__}")

"""The one controller type of the workbench.

Every controller — a thesis law, a designed LTI law, a speed-scheduled LPV law, a
controller read from a file — is a :class:`Controller`:

* ``at(speed)`` → the ``control.StateSpace`` acting at that speed (m/s or a quantity
  string): inputs are sensor names, outputs actuator names, u = K y, SI;
* ``scheduled`` — whether ``at`` depends on the speed;
* ``meta`` — what is known about it (``method``, ``carbody``, ``truck``,
  ``yaw_secondary``, ``params_si`` of its vehicle, design ``speed_m_s``…; absent keys are
  unknown), and ``name``.

:func:`controller` turns anything the workbench accepts as a controller into one; it is the
only place that asks what kind of object it was given.  A fixed law is a
:class:`FixedController`; a scheduled law is a :class:`controllers.ScheduledController`.
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import ClassVar, Protocol, runtime_checkable

import control as ct

from plants import ModelError

from .convert import as_controller
from .scheduled import ScheduledController

__all__ = ["Controller", "FixedController", "controller"]


@runtime_checkable
class Controller(Protocol):
    """What every controller answers (see module docstring).

    Attributes
    ----------
    name : str
        A short name (the design's, or the file's).
    scheduled : bool
        Whether :meth:`at` depends on the speed.
    meta : mapping
        What is known about the law: ``method``, ``carbody``, ``truck``, ``yaw_secondary``,
        ``params_si`` of its vehicle (SI), design ``speed_m_s`` (m/s)…; absent keys are unknown.
    """

    name: str
    scheduled: bool
    meta: Mapping

    def at(self, speed) -> ct.StateSpace:
        """The controller acting at ``speed`` (m/s or a quantity string)."""


@dataclass(frozen=True, eq=False)
class FixedController:
    """A controller that does not depend on the speed: ``system`` (u = K y, named signals).

    Parameters
    ----------
    system : control.StateSpace
        The law: inputs sensor names, outputs actuator names, u = K y, SI units.
    meta : mapping
        What is known about it (see :class:`Controller`).
    """

    system: ct.StateSpace
    meta: Mapping = field(default_factory=dict)
    scheduled: ClassVar[bool] = False

    @property
    def name(self) -> str:
        """The system's name."""
        return self.system.name

    @property
    def input_labels(self) -> list:
        """Sensor names, in the order of the system's inputs."""
        return list(self.system.input_labels)

    @property
    def output_labels(self) -> list:
        """Actuator names, in the order of the system's outputs."""
        return list(self.system.output_labels)

    @property
    def nstates(self) -> int:
        """Number of controller states."""
        return self.system.nstates

    def at(self, speed=None) -> ct.StateSpace:
        """The same ``system`` at every speed."""
        return self.system

    def __reduce__(self):
        # python-control's StateSpace does not pickle (#1162): the system travels as plain data
        from .plain import system_to_plain
        return (_fixed_from_plain, (system_to_plain(self.system), dict(self.meta)))


def _fixed_from_plain(system, meta):
    from .plain import system_from_plain
    return FixedController(system_from_plain(system), meta)


def _design_meta(obj) -> dict:
    """Meta of a :class:`controllers.design.Design` (its method and design speed(s))."""
    meta = {"method": obj.method}
    speed = getattr(obj, "speed_m_s", None)
    if speed is not None:
        meta["speed_m_s"] = speed
    config = getattr(getattr(obj, "problem", None), "config", None) or dict(obj.info.get("vehicle") or {})
    meta.update({k: config[k] for k in ("carbody", "truck", "yaw_secondary") if k in config})
    return meta


def controller(obj, *, meta: Mapping | None = None) -> Controller:
    """``obj`` as a :class:`Controller`.

    Accepted: a :class:`Controller` (returned as is), a named ``control.StateSpace`` (its
    ``meta`` dict, as :func:`controllers.load_controller` attaches, is kept), a
    :class:`controllers.design.Design` (fixed or scheduled; its method and design speed go
    into ``meta``).  A full-state bound, a transfer function, a discrete-time system or
    default signal names are refused (:func:`controllers.as_controller`).  ``meta`` adds
    or overrides entries.

    Parameters
    ----------
    obj : Controller, control.StateSpace or controllers.design.Design
        The law.
    meta : mapping, optional
        Entries added to (or overriding) the controller's ``meta``.

    Returns
    -------
    Controller
        A :class:`FixedController` or a :class:`controllers.ScheduledController`;
        ``at(speed)`` gives the ``control.StateSpace`` at a speed (m/s or a string).
    """
    extra = dict(meta or {})
    if isinstance(obj, ScheduledController):
        return obj.with_meta(extra) if extra else obj
    if isinstance(obj, FixedController):
        return FixedController(obj.system, {**obj.meta, **extra}) if extra else obj
    inner = getattr(obj, "controller", None)
    if inner is not None and hasattr(obj, "method"):            # a Design
        if getattr(obj, "implementable", True) is False:
            as_controller(obj)                                  # refuses a full-state bound, naming it
        meta = {**_design_meta(obj), **extra}
        if isinstance(inner, ScheduledController):
            return inner.with_meta(meta)
        return FixedController(as_controller(inner), meta)
    if isinstance(obj, Controller):
        return obj
    if inner is None:
        K = as_controller(obj)
        return FixedController(K, {"method": "given", **dict(getattr(K, "meta", None) or {}), **extra})
    raise ModelError(f"controller: expected a control.StateSpace, a Design or a Controller, "
                     f"got {type(obj).__name__}")

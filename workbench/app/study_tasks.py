"""A study's syntheses as units of work (:mod:`workbench.parallel`): one task per designed
controller × model, sent as plain data (the design table's parsed values, the plant family
with its frozen ``VehicleParams``), returned as the :class:`controllers.design.Design`
(it pickles by its plain data, :mod:`controllers.plain`), its label, the family (a law read
from a file may bring its own vehicle) and the warnings the synthesis raised, which the
study reader says again with the table's key path.  A steering law depends on its base
law's design and is a task of a second wave.  The same function runs serially and on dask
workers, so a study does not depend on where it was synthesised."""
from __future__ import annotations

import warnings

__all__ = ["synthesis_task", "steering_task", "failed"]


def _run(fn, *args):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            out = ("ok",) + tuple(fn(*args))
        except (ValueError, TypeError) as exc:           # a study error; anything else is a fault
            out = ("error", exc)
    return out, [(str(w.message), w.category) for w in caught]


def _synthesise(kind, values, fam, default_speed, own_vehicle):
    from workbench.app import study_synthesis as synthesis
    design, label = synthesis.synthesise(kind, values, fam, default_speed, own_vehicle=own_vehicle)
    return design, label, fam


def synthesis_task(job) -> tuple:
    """One designed controller for one model.

    Parameters
    ----------
    job : tuple
        ``(kind, values, family, default_speed, own_vehicle)`` as for
        :func:`workbench.app.study_synthesis.synthesise`.

    Returns
    -------
    tuple
        ``(("ok", Design, label, family) or ("error", exception), warnings)``, warnings as
        ``(message, category)`` pairs.
    """
    kind, values, fam, default_speed, own_vehicle = job
    return _run(_synthesise, kind, values, dict(fam), default_speed, own_vehicle)


def _steer(values, base, fam):
    from workbench.app import study_synthesis as synthesis
    design, label = synthesis.steering(values, base, fam)
    return design, label, fam


def steering_task(job) -> tuple:
    """One steering law: ``(values, base Design or None, family)``; returns as
    :func:`synthesis_task`.

    Parameters
    ----------
    job : tuple

    Returns
    -------
    tuple
    """
    values, base, fam = job
    return _run(_steer, values, base, dict(fam))


def failed(result) -> bool:
    """Whether a task's result is a study error (serially the work stops at the first)."""
    return result[0][0] == "error"

"""The records of a study and the readers of its tables: the error type, one
:class:`StudyDesign` per model × controller, and the table helpers (errors carry
``FILE: key.path: …``).  The reader (:mod:`.study`) builds on the controller tables
(:mod:`.study_designs`), which build on the designed controllers (:mod:`.study_synthesis`);
all three use these records."""
from __future__ import annotations

import warnings
from contextlib import contextmanager
from dataclasses import dataclass

import plants
from plants import ParameterError


class StudyError(ValueError):
    """A study file is malformed; the message names file, key path and expectation."""


@dataclass(frozen=True)
class StudyDesign:
    """One model × controller of a study: a plant family plus how it was made (its
    ``synthesis`` is the :class:`controllers.design.Design` of a designed controller)."""

    name: str
    family: dict
    model: dict
    controller: dict
    gain_param: str | None          # a scalar the root locus runs over, if any
    gain_value: float | None
    synthesis: object = None        # the controllers.Design of a designed controller
    bound: bool = False             # a full-state bound: scored on its design model only


def _err(where, path, msg):
    return StudyError(f"{where}: {path}: {msg}")


@contextmanager
def _at(where, path):
    """Errors (ValueError, TypeError) and warnings raised inside carry ``where: path:``."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            yield
        except StudyError:
            raise
        except (ValueError, TypeError) as exc:      # chained: --debug shows where it came from
            raise _err(where, path, str(exc)) from exc
    for w in caught:
        warnings.warn(f"{where}: {path}: {w.message}", w.category, stacklevel=4)


def _check_keys(table, allowed, where, path):
    if not isinstance(table, dict):
        raise _err(where, path, f"expected a table, got {type(table).__name__} {table!r}")
    unknown = sorted(set(table) - set(allowed))
    if unknown:
        raise _err(where, f"{path}.{unknown[0]}" if path else unknown[0],
                   f"unknown key; expected one of {sorted(allowed)}")


def _string(table, key, where, path, default=None):
    value = table.get(key, default)
    if value is not None and not (isinstance(value, str) and value.strip()):
        raise _err(where, f"{path}.{key}", f"expected a non-empty string, got {value!r}")
    return value


def _vehicle(table, where, path, base=None):
    _check_keys(table, {"preset", "params", "overrides"}, where, path)
    if "params" in table and "preset" in table:
        raise _err(where, path, "give either 'preset' (with 'overrides') or 'params', not both")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            if "params" in table:
                p = plants.params_from_mapping(table["params"], where=f"{path}.params")
            elif "preset" in table:
                name = table["preset"]
                if not isinstance(name, str) or name not in plants.PRESETS:
                    raise _err(where, f"{path}.preset", f"unknown preset {name!r}; expected one of "
                               f"{sorted(plants.PRESETS)}")
                p = plants.PRESETS[name]()
            elif base is None:
                raise _err(where, path, "expected 'preset' or 'params'")
            else:
                p = base
            if "overrides" in table:
                p = plants.params_from_mapping(table["overrides"], base=p, where=f"{path}.overrides")
        except ParameterError as exc:
            raise StudyError(f"{where}: {exc}") from None
    for w in caught:                              # the parameter's message names the field
        warnings.warn(f"{where}: {path}: {w.message}", w.category, stacklevel=3)
    return p

"""Old module paths kept importable for one release after a module moved.

``register_moved({"old.path": "new.path"})`` makes ``import old.path`` (and ``from
old.path import name``) give the module at ``new.path``, with a ``DeprecationWarning``
naming the new path.  The module object is the new one itself, so nothing is copied.
"""
from __future__ import annotations

import importlib
import importlib.abc
import importlib.util
import sys
import warnings

_MOVED: dict = {}


def _new_name(fullname):
    """The new path of ``fullname`` (a moved module, or a module inside a moved package)."""
    if fullname in _MOVED:
        return _MOVED[fullname]
    for old, new in _MOVED.items():
        if fullname.startswith(old + "."):
            return new + fullname[len(old):]
    return None


class _MovedFinder(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    def find_spec(self, fullname, path, target=None):
        if _new_name(fullname) is not None:
            return importlib.util.spec_from_loader(fullname, self)
        return None

    def create_module(self, spec):
        new = _new_name(spec.name)
        warnings.warn(f"{spec.name} has moved to {new}; import it from there (the old path goes in the "
                      "next release)", DeprecationWarning, stacklevel=2)
        return importlib.import_module(new)

    def exec_module(self, module):
        pass


_FINDER = _MovedFinder()


def register_moved(mapping: dict) -> None:
    """Register old module path → new module path pairs (see module docstring)."""
    _MOVED.update(mapping)
    if _FINDER not in sys.meta_path:
        sys.meta_path.insert(0, _FINDER)            # before any finder that might see an old file

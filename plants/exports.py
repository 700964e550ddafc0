"""How the packages hand out their names: on first use, and from old paths.

* :func:`lazy_exports` gives a package the ``__getattr__``/``__dir__`` of PEP 562, so its
  public names are imported only when asked for — ``import workbench`` and the start-up of
  the ``railwb`` command (which must install its Ctrl-C handler first) stay cheap.
* ``register_moved({"old.path": "new.path"})`` makes ``import old.path`` (and ``from
  old.path import name``, and modules inside a moved package) give the module at
  ``new.path``, with a ``DeprecationWarning`` naming the new path, for one release.  The
  module object is the new one itself, so nothing is copied.

This module imports nothing of the project (importing it runs ``plants/__init__.py``, which
is lazy too).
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


def lazy_exports(package: str, exports: dict):
    """(``__getattr__``, ``__dir__``) for ``package`` whose public names live in submodules:
    ``exports`` maps name → module path; a name that is a subpackage or submodule of
    ``package`` is imported as such."""
    namespace = sys.modules[package].__dict__

    def __getattr__(name):
        if name in exports:
            value = getattr(importlib.import_module(exports[name]), name)
            namespace[name] = value
            return value
        try:
            return importlib.import_module(f"{package}.{name}")
        except ModuleNotFoundError as exc:
            if exc.name != f"{package}.{name}":
                raise
        raise AttributeError(f"module {package!r} has no attribute {name!r}")

    def __dir__():
        return sorted(set(namespace) | set(exports))

    return __getattr__, __dir__

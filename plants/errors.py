"""Exception classes of the workbench.

Every error raised for bad input names the offending key, the value received
and what was expected.  They subclass the built-in ``ValueError``/``TypeError``
so callers that only know the standard library can still catch them.
"""


class ParameterError(ValueError):
    """A vehicle parameter is missing, unknown, of the wrong dimension or out of range."""


class ModelError(ValueError):
    """A model cannot be built or evaluated as asked (bad option, singular matrix, ...)."""


class SignalError(KeyError, ValueError):
    """An input or output signal name is not defined for this plant."""

    def __str__(self):  # KeyError quotes its message; keep it readable
        return str(self.args[0]) if self.args else ""


class PlausibilityWarning(UserWarning):
    """A value is orders of magnitude outside rail practice (a likely unit slip); not an error."""

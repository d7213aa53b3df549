"""Exceptions that reach the user as a clear message instead of a traceback."""

from __future__ import annotations


class FreepistonError(Exception):
    """Base of every error the CLI reports as a message (exit status 2)."""


class EngineInputError(FreepistonError, ValueError):
    """A field of an engine description is missing, unknown or out of range.

    ``field`` is the dotted path (``regenerator.porosity``), ``value`` what was
    given, ``allowed`` what would have been accepted.
    """

    def __init__(self, field: str, value: object, allowed: str, hint: str = ""):
        self.field, self.value, self.allowed, self.hint = field, value, allowed, hint
        message = f"{field}: got {value!r}; {allowed}"
        if hint:
            message += f" ({hint})"
        super().__init__(message)


class SolverError(FreepistonError, RuntimeError):
    """A numerical solve failed; ``status`` says how (``not_converged``, ``nonfinite``...)."""

    def __init__(self, status: str, message: str):
        self.status = status
        super().__init__(f"{status}: {message}")

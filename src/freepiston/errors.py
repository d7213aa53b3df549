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


class FreepistonWarning(UserWarning):
    """Something the user should know that does not stop the run (the CLI prints one line)."""


class EngineWarning(FreepistonWarning):
    """A value is possible but unusual for a real engine."""


class SolverError(FreepistonError, RuntimeError):
    """A numerical solve failed; ``status`` says how (``not_converged``, ``nonfinite``...)."""

    def __init__(self, status: str, message: str):
        self.status = status
        super().__init__(f"{status}: {message}")


def classify(exc: BaseException, command: str = "") -> FreepistonError:
    """The user-facing error for a numerical or file-system failure.

    A singular linear system (``numpy.linalg.LinAlgError``), an overflow or another
    arithmetic failure met by a solver, memory exhausted, and a path that cannot be
    read or written are failures of the run, not defects of the code."""
    import numpy as np

    what = f"`{command}`" if command else "the solve"
    if isinstance(exc, np.linalg.LinAlgError):
        return SolverError("singular", f"{what} met a singular or non-finite linear system "
                           f"({exc}); the engine data are probably far outside a real "
                           "engine's range")
    if isinstance(exc, ArithmeticError):
        return SolverError("nonfinite", f"{what} met an arithmetic failure "
                           f"({type(exc).__name__}: {exc})")
    if isinstance(exc, MemoryError):
        return SolverError("memory", f"{what} ran out of memory; ask for fewer points or "
                           "cycles")
    if isinstance(exc, BrokenPipeError):
        return FreepistonError("the output was closed before the result was written")
    if isinstance(exc, OSError):
        path = exc.filename if exc.filename is not None else "a file"
        return FreepistonError(f"{path}: {exc.strerror or exc}")
    return FreepistonError(f"{what} failed: {type(exc).__name__}: {exc}")

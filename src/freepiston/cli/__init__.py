"""The ``freepiston`` command line.

The command line is the top layer: each module of this package holds the commands of
one part of the toolkit (``engine``: engines, show; ``nodal``: simulate; ``linearized``:
steady, design, critical; ``limit_cycle``: limit-cycle; ``harmonic``: periodic,
convergence; ``studies``: sweep, spre-study, validate, onset; ``equations``) and
registers them through ``register(subparsers)``;
``common`` holds what they share. Nothing below imports this package. A handler
takes the parsed arguments and returns the exit status: 0 for a result (whatever
its physical status: steady, collision, stall), 2 for bad input or a failed solve.
A :class:`~freepiston.errors.FreepistonError` becomes one message on stderr and
exit status 2, never a traceback; so do the numerical and file-system failures of
:func:`freepiston.errors.classify` (singular system, arithmetic failure, out of
memory, a path that cannot be read or written). Any other exception is a defect of
freepiston and keeps its traceback, which is what a bug report needs.
"""

from __future__ import annotations

import argparse
import importlib
import sys
import warnings
from collections.abc import Sequence

import numpy as np

from ..errors import FreepistonError, FreepistonWarning, classify

COMMAND_MODULES = ("engine", "nodal", "linearized", "studies", "limit_cycle", "harmonic",
                   "equations")


def _show_warning(message, category, filename, lineno, file=None, line=None) -> None:
    """Our warnings as one line on stderr; others as Python prints them."""
    if issubclass(category, FreepistonWarning):
        print(f"freepiston: warning: {message}", file=sys.stderr)
    else:
        _python_show_warning(message, category, filename, lineno, file, line)


_python_show_warning = warnings.showwarning


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="freepiston", description="Dynamics of free-piston Stirling engines."
    )
    from .. import __version__

    parser.add_argument("--version", action="version", version=f"freepiston {__version__}")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMAND_MODULES:
        importlib.import_module(f"{__name__}.{name}").register(subparsers)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # argparse's usage error (2), --help or --version (0)
        return exc.code if isinstance(exc.code, int) else 2
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        with warnings.catch_warnings():
            warnings.showwarning = _show_warning
            return int(args.func(args) or 0)
    except FreepistonError as exc:
        print(f"freepiston: error: {exc}", file=sys.stderr)
        return 2
    except (ArithmeticError, MemoryError, OSError, np.linalg.LinAlgError) as exc:
        print(f"freepiston: error: {classify(exc, args.command)}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("freepiston: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())

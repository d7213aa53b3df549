"""The ``freepiston`` command line.

The command line is the top layer: each module of this package holds the commands of
one part of the toolkit (``engine``: engines, show; ``nodal``: simulate; ``linearized``:
steady, design, critical; ``limit_cycle``: limit-cycle; ``harmonic``: periodic,
convergence; ``studies``: sweep, spre-study, validate, onset; ``equations``) and
registers them through ``register(subparsers)``;
``common`` holds what they share. Nothing below imports this package. A handler
takes the parsed arguments and returns the exit status. A
:class:`~freepiston.errors.FreepistonError` becomes one message on stderr and
exit status 2, never a traceback.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

from ..errors import FreepistonError

COMMAND_MODULES = ("engine", "nodal", "linearized", "studies", "limit_cycle", "harmonic",
                   "equations")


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
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        return int(args.func(args) or 0)
    except FreepistonError as exc:
        print(f"freepiston: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("freepiston: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())

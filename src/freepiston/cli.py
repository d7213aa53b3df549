"""The ``freepiston`` command line.

Each subcommand lives with the code it drives and registers itself through a
``register(subparsers)`` function listed in :data:`COMMAND_MODULES`; a handler
takes the parsed arguments and returns the exit status. A
:class:`~freepiston.errors.FreepistonError` becomes one message on stderr and
exit status 2, never a traceback.
"""

from __future__ import annotations

import argparse
import importlib
import json
import sys
from collections.abc import Sequence

from .errors import FreepistonError

COMMAND_MODULES = (
    "freepiston.engine.commands",
    "freepiston.nodal.commands",
    "freepiston.linearized.commands",
    "freepiston.studies.commands",
    "freepiston.limit_cycle.commands",
    "freepiston.harmonic.commands",
)


def add_engine_arguments(parser: argparse.ArgumentParser) -> None:
    """The ENGINE argument and ``--set`` overrides every engine command takes."""
    parser.add_argument("engine", metavar="ENGINE",
                        help="bundled engine name or path to a TOML file")
    parser.add_argument(
        "--set", dest="overrides", action="append", default=[], metavar="PATH=VALUE",
        help='override a field, e.g. --set load.resistance="2 ohm" (repeatable)',
    )


def engine_from_args(args: argparse.Namespace):
    """Load the engine named on the command line, with its ``--set`` overrides."""
    from .engine import load_engine, parse_overrides

    return load_engine(args.engine, overrides=parse_overrides(args.overrides))


def print_json(data: object) -> None:
    """Print one JSON object on stdout (NaN is not allowed: it is not JSON)."""
    print(json.dumps(data, indent=2, allow_nan=False, default=float))


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="freepiston", description="Dynamics of free-piston Stirling engines."
    )
    from . import __version__

    parser.add_argument("--version", action="version", version=f"freepiston {__version__}")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMAND_MODULES:
        try:
            module = importlib.import_module(name)
        except ModuleNotFoundError as exc:
            if not (exc.name and (name + ".").startswith(exc.name + ".")):
                raise  # a missing dependency, not a command not installed
            continue
        module.register(subparsers)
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

"""What every command of the command line shares: the ENGINE argument, loading, JSON."""

from __future__ import annotations

import argparse
import json


def add_engine_arguments(parser: argparse.ArgumentParser) -> None:
    """The ENGINE argument and ``--set`` overrides every engine command takes."""
    parser.add_argument("engine", metavar="ENGINE",
                        help="bundled engine name or path to a TOML file")
    parser.add_argument(
        "--set", dest="overrides", action="append", default=[], metavar="PATH=VALUE",
        help='override a field, e.g. --set load.resistance="2 ohm" (repeatable)',
    )


def engine_from_args(args: argparse.Namespace, solved: dict[str, float] | None = None):
    """Load the engine named on the command line, with its ``--set`` overrides (and the
    fields ``solved`` for operating targets, which win)."""
    from ..engine import load_engine, parse_overrides

    return load_engine(args.engine, overrides={**parse_overrides(args.overrides),
                                               **(solved or {})})


def print_json(data: object) -> None:
    """Print one JSON object on stdout (NaN is not allowed: it is not JSON)."""
    print(json.dumps(data, indent=2, allow_nan=False, default=float))

"""CLI commands on engine descriptions: ``freepiston engines`` and ``freepiston show``."""

from __future__ import annotations

import argparse
import math

from ..engine.kinematic import check_motion
from ..engine.loading import bundled_engines, read_engine_file
from ..engine.model import Engine
from ..engine.schema import SECTIONS
from ..engine.writing import engine_to_raw
from ..physics.derived import OperatingPoint, Quantity, derived_quantities
from ..units import format_quantity
from .common import add_engine_arguments, engine_from_args, option_quantity, print_json


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("engines", help="list the bundled engines")
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p.set_defaults(func=run_engines)

    p = subparsers.add_parser(
        "show", help="print an engine with derived quantities and a Schmidt estimate",
        description="Print the engine (SI values shown with units), derived volumes, "
        "hydraulic diameters, charge mass and a Schmidt-analysis estimate of indicated power "
        "at a stated stroke (default: a crank-driven engine's own motion, else 60%% of each "
        "stroke limit, 60 deg, the piston's natural frequency); for a crank-driven engine "
        "the ideal adiabatic analysis too.",
    )
    add_engine_arguments(p)
    p.add_argument("--piston-amplitude", help="piston amplitude for the Schmidt estimate (m)")
    p.add_argument("--displacer-amplitude", help="displacer amplitude (m)")
    p.add_argument("--phase", help="phase, displacer leading piston (plain number: deg; or "
                   "with a unit, \"1 rad\"; default 60 deg)")
    p.add_argument("--frequency", help="frequency (Hz)")
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p.set_defaults(func=run_show)


def run_engines(args: argparse.Namespace) -> int:
    rows = []
    for name, path in sorted(bundled_engines().items()):
        raw, _ = read_engine_file(path)
        rows.append({"name": name, "description": raw.get("description", ""), "path": str(path)})
    if args.json:
        print_json(rows)
    else:
        width = max(len(r["name"]) for r in rows)
        for r in rows:
            print(f"{r['name']:<{width}}  {r['description']}")
    return 0


def operating_point(args: argparse.Namespace, engine: Engine) -> OperatingPoint:
    """The stated stroke of ``show``: options given on the command line, else defaults."""
    d = OperatingPoint.default(engine)

    def opt(name: str, unit: str, default: float) -> float:
        value = option_quantity(args, name, unit)
        return default if value is None else value

    point = OperatingPoint(
        opt("piston_amplitude", "m", d.piston_amplitude),
        opt("displacer_amplitude", "m", d.displacer_amplitude),
        math.radians(opt("phase", "deg", math.degrees(d.phase))),  # "1 rad" is 57.3 deg
        opt("frequency", "Hz", d.frequency),
    )
    check_motion(engine, point.piston_amplitude, point.displacer_amplitude, point.phase)
    return point


# what a field of the file means where its name alone could mislead
NOTES = {("gas", "mean_pressure"): "at mid-stroke, nominal temperatures; not the cycle mean"}


def ideal_adiabatic_quantities(engine: Engine, point: OperatingPoint) -> list[Quantity]:
    """The ideal adiabatic cycle (Urieli & Berchowitz) at the stated motion."""
    from ..linearized.adiabatic import ideal_adiabatic_cycle

    r = ideal_adiabatic_cycle(engine, point.piston_amplitude, point.displacer_amplitude,
                              point.phase)
    q = Quantity
    return [
        q("adiabatic_net_work", "ideal adiabatic: net work per cycle", r["work"], "J"),
        q("adiabatic_heat_in", "ideal adiabatic: heat in per cycle (= expansion work)",
          r["work_expansion"], "J"),
        q("adiabatic_indicated_power", "ideal adiabatic: indicated power",
          r["work"] * point.frequency, "W"),
        q("adiabatic_efficiency", "ideal adiabatic: efficiency", r["work"] / r["work_expansion"],
          ""),
        q("adiabatic_expansion_temperature", "ideal adiabatic: mean expansion gas temperature",
          r["T_e"], "K"),
        q("adiabatic_compression_temperature",
          "ideal adiabatic: mean compression gas temperature", r["T_c"], "K"),
    ]


def run_show(args: argparse.Namespace) -> int:
    engine = engine_from_args(args)
    point = operating_point(args, engine)
    derived = derived_quantities(engine, point)
    if engine.drive is not None:
        derived += ideal_adiabatic_quantities(engine, point)
    raw = engine_to_raw(engine)
    if args.json:
        print_json({"engine": raw,
                    "derived": {q.key: {"value": q.value, "unit": q.unit} for q in derived}})
        return 0
    print(f"{engine.name}: {engine.description}")
    for section, table in raw.items():
        if isinstance(table, dict) and table:
            print(f"\n[{section}]")
            units = {f.name: f.unit for f in SECTIONS[section]}
            for key, value in table.items():
                note = NOTES.get((section, key))
                print(f"  {key:<28} {_shown(value, units.get(key))}"
                      + (f"  ({note})" if note else ""))
    print("\nderived")
    width = max(len(q.label) for q in derived)
    for q in derived:
        print(f"  {q.label:<{width}} {_shown(q.value, q.unit)}")
    return 0


def _shown(value: object, unit: str | None) -> str:
    if isinstance(value, bool) or not isinstance(value, int | float):
        return str(value)
    if not math.isfinite(value):
        return str(value)
    if unit in (None, "", "dimensionless", "deg", "K", "Hz"):
        suffix = f" {unit}" if unit not in (None, "", "dimensionless") else ""
        return f"{value:.5g}{suffix}"
    return format_quantity(value, unit, 5)

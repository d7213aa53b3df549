"""CLI of the linearized solver: ``steady``, ``design`` and ``critical``.

Exit status 0 for a result, whatever its physical ``status`` (``ok``, ``collision``,
``stall``: read it from the output); 2 for bad input, a failed design/critical solve
or ``not_converged`` (the output still printed), with one message and no traceback.
"""

from __future__ import annotations

import argparse
import math

from ..errors import EngineInputError
from ..linearized.elements import ELEMENT_NAMES, parse_elements
from ..linearized.parameters import METHODS
from ..linearized.results import LinearizedResult
from .common import (
    LOSS_KEYS,
    WALL_KEYS,
    add_engine_arguments,
    engine_from_args,
    option_quantity,
    print_json,
    print_result,
    quantity_line,
    result_status,
    si_unit,
)

ELEMENTS_HELP = ("elements: all, seed (seed 000's seven), none (its linear case) or a comma "
                 "list of " + ",".join(ELEMENT_NAMES))


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("steady", help="periodic steady state and powers",
                              description="Steady oscillation, powers and efficiency by "
                              "equivalent linearization (seed 000); without a steady state "
                              "inside the stroke limits, the status says collision or stall "
                              "with the growth rate. Exit status 0 with the status in the "
                              "output; 2 on bad input or a failed solve.")
    _common(p, default_elements="all")
    from ..studies.targets import add_target_arguments

    add_target_arguments(p)
    p.set_defaults(func=run_steady)

    p = subparsers.add_parser("design", help="load for a given power and frequency",
                              description="Design mode: solve the load and one more field "
                              "for a useful power and frequency; checks restriction (27).")
    _common(p, default_elements="all")
    p.add_argument("--power", required=True, help='useful power, e.g. "12.5 kW"')
    p.add_argument("--frequency", required=True, help='frequency, e.g. "105 Hz"')
    p.add_argument("--unknowns", default=None,
                   help="two dotted fields, comma separated (default: the load field "
                   "[load.resistance or load.damping] and piston.mass)")
    p.add_argument("--basis", choices=["useful", "electric"], default="useful",
                   help="power at the piston (Eq. 41) or delivered to the load resistance")
    p.set_defaults(func=run_design)

    p = subparsers.add_parser("critical", help="critical value of a parameter (linear case)",
                              description="Value of a field where the dominant eigenvalue of "
                              "the linear machine crosses the imaginary axis.")
    _common(p, default_elements="none")
    p.add_argument("--param", required=True, help="dotted field, e.g. load.resistance")
    p.set_defaults(func=run_critical)


def _common(p: argparse.ArgumentParser, default_elements: str) -> None:
    add_engine_arguments(p)
    p.add_argument("--elements", default=default_elements, help=ELEMENTS_HELP)
    p.add_argument("--coefficients", choices=METHODS, default="quadrature",
                   help="a, b coefficients exactly by quadrature (default) or by series")
    p.add_argument("--order", type=int, default=7, help="series order (default 7)")
    p.add_argument("--no-friction", action="store_true",
                   help="no flow friction: the lumped pressure-drop coefficients "
                   "pressure_drop.laminar and .turbulent set to 0")
    p.add_argument("--json", action="store_true", help="machine-readable output")


# the pressure-drop law dp = Psi_lm V' + Psi_tr V'|V'| (seed 000 Eq. 9), switched off
NO_FRICTION = ("pressure_drop.laminar", "pressure_drop.turbulent")


def _no_friction(args: argparse.Namespace) -> None:
    """``--no-friction``: both coefficients of the lumped law set to 0 (refused beside a
    ``--set`` of either)."""
    if not args.no_friction:
        return
    for item in args.overrides:
        path = item.partition("=")[0].strip()
        if path in NO_FRICTION:
            raise EngineInputError("--no-friction", item, f"not with --set {path}: "
                                   "--no-friction sets it to 0")
    args.overrides = [*args.overrides, *(f"{path}=0" for path in NO_FRICTION)]


def run_steady(args: argparse.Namespace) -> int:
    _no_friction(args)
    from ..linearized.solver import steady

    if not (args.targets or args.vary):
        result = steady(engine_from_args(args), parse_elements(args.elements),
                        args.coefficients, args.order)
        _print_result(result, args.json)
        return result_status(result.status, result.message)
    from ..studies.targets import linearized_run, solve_from_args

    solution = solve_from_args(args, linearized_run(args.elements, args.coefficients,
                                                    args.order))
    if args.json:
        print_json({**solution.result, "targets": solution.to_dict()})
        return 0
    print("operating targets met:")
    print("\n".join(solution.lines()))
    _print_result(solution.result, False)
    return 0


def run_design(args: argparse.Namespace) -> int:
    _no_friction(args)
    from ..linearized.solver import design

    engine = engine_from_args(args)
    power = option_quantity(args, "power", "W")
    frequency = option_quantity(args, "frequency", "Hz")
    if power <= 0:
        raise EngineInputError("--power", args.power, "a positive power")
    load_field = "load.resistance" if engine.load.kind == "alternator" else "load.damping"
    unknowns = (tuple(s.strip() for s in args.unknowns.split(","))
                if args.unknowns else (load_field, "piston.mass"))
    d = design(engine, power, frequency, unknowns, parse_elements(args.elements), args.basis,
               args.coefficients, args.order)
    if args.json:
        print_json(d.to_dict())
    else:
        for path, value in d.values.items():
            print(quantity_line(path, value, si_unit(path)))
        print(f"restriction (27): {'holds' if d.result.hurwitz_ok else 'VIOLATED'}")
        _print_result(d.result, False)
    return result_status(d.result.status, d.result.message)


def run_critical(args: argparse.Namespace) -> int:
    _no_friction(args)
    from ..linearized.solver import critical

    engine = engine_from_args(args)
    c = critical(engine, args.param, parse_elements(args.elements))
    if args.json:
        print_json(c.to_dict())
        return 0
    print(f"{c.param} critical = {c.value:.8g} {si_unit(c.param)}  (elements: {c.elements})")
    print(f"frequency {c.omega / (2 * math.pi):.5g} Hz, X_d/X_p {c.amplitude_ratio:.5g}, "
          f"phase {math.degrees(c.phase):.4g} deg")
    for label, (value, eig) in (("below", c.below), ("above", c.above)):
        print(f"{label} ({value:.6g}): " + ", ".join(f"{z:.5g}" for z in eig))
    return 0


def _print_result(result: LinearizedResult | dict, as_json: bool) -> None:
    d = result if isinstance(result, dict) else result.to_dict()
    if as_json:
        print_json(d)
        return
    print(f"status: {d['status']} ({d['message']})")
    print_result(d, TEXT_KEYS)


# the figures ``steady`` and ``design`` print
TEXT_KEYS = ("frequency_hz", "piston_amplitude_m", "displacer_amplitude_m", "stroke_ratio",
             "phase_deg", "power_indicated_w", "power_useful_w", "power_electric_w",
             "power_dissipated_w", "heat_in_w", "heat_conduction_w", *LOSS_KEYS, *WALL_KEYS,
             "efficiency",
             "T_wh_k", "T_wk_k", "growth_rate_per_s")

"""``freepiston limit-cycle ENGINE [--set path=value ...] [--target OUTPUT=VALUE --vary FIELD]
[--compare] [--json]``

Prints the limit cycle found by shooting, its Floquet multipliers and the timing;
``--compare`` also integrates to steady state by brute force and prints both. With
operating targets (:mod:`freepiston.studies.targets`) the fields are solved first,
each shooting warm-started from the previous cycle, and the cycle printed is the
one that meets them. Exit status 0 for a result (``ok``, ``collision``, ``stall``), 2 for
``not_converged`` (the output still printed) or bad input, as every command
(``freepiston.cli``).
"""

from __future__ import annotations

import argparse
import math
import time
import warnings

from ..errors import EngineWarning
from ..limit_cycle.brute_force import steady_by_integration
from ..limit_cycle.shooting import LimitCycle, find_limit_cycle
from .common import LOSS_KEYS, WALL_KEYS, print_result, quantity_line, result_status

KEYS = ("status", "frequency_hz", "piston_amplitude_m", "displacer_amplitude_m",
        "stroke_ratio", "phase_deg", "power_indicated_w", "power_useful_w",
        "power_dissipated_w", "heat_in_w", "heat_conduction_w", *LOSS_KEYS, *WALL_KEYS,
        "efficiency", "floquet_max_abs", "stable")


def _report(cycle: LimitCycle, seconds: float, label: str) -> None:
    data = cycle.to_dict()
    print(f"{label}: {cycle.status} in {seconds:.2f} s ({cycle.message})")
    print_result(data, [key for key in KEYS[1:] if data.get(key) is not None])
    if cycle.floquet is not None:
        print_multipliers(cycle.floquet, digits=9, others=8, mass=True)


def print_multipliers(fl, digits: int, others: int, mass: bool = False) -> None:
    """The phase multiplier (and the mass one: both 1 in exact arithmetic) and the
    largest others of a cycle (a prescribed motion has no phase mode: no line)."""
    if not math.isnan(fl.phase.real):
        print(quantity_line("phase multiplier", f"{fl.phase.real:.{digits}f}  (|mu - 1| = "
                            f"{abs(fl.phase - 1.0):.1e}, eigenvector alignment "
                            f"{fl.phase_alignment:.6f})"))
    if mass:
        print(quantity_line("mass multiplier", f"{fl.mass:.12f}"))
    print(quantity_line("largest others", ", ".join(
        f"{m.real:.5f}" + (f"{m.imag:+.5f}j" if m.imag else "") for m in fl.nontrivial[:others])))


def register(subparsers) -> None:
    """``freepiston limit-cycle``: the nonlinear steady state by shooting."""
    from .common import add_engine_arguments

    p = subparsers.add_parser(
        "limit-cycle", help="periodic steady state of the nodal model by shooting, with Floquet "
        "multipliers",
        description="Newton iteration on the one-period map of the nodal model (slow thermal "
        "states included) after a short free run; prints the cycle, its Floquet multipliers "
        "and the time taken. Cells from the engine's [solver] table or --cells.")
    add_engine_arguments(p, cells=True)
    from ..studies.targets import add_target_arguments

    add_target_arguments(p)
    p.add_argument("--compare", action="store_true",
                   help="also integrate to steady state by brute force and compare")
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p.set_defaults(func=run)


# engine-file fields of simulate's steady-state stop, which shooting does not use
UNUSED_FIELDS = ("solver.max_cycles", "solver.steady_tolerance")


def run(args: argparse.Namespace) -> int:
    from .common import engine_from_args, print_json

    for item in args.overrides:
        path = item.partition("=")[0].strip()
        if path in UNUSED_FIELDS:
            warnings.warn(EngineWarning(
                f"{path} has no effect on limit-cycle: it sets the steady-state stop of "
                "simulate; shooting converges Newton's iteration on the one-period map "
                "instead"), stacklevel=2)
    clock = time.perf_counter()
    solution = None
    if args.targets or args.vary:
        from ..studies.targets import shooting_run, solve_from_args

        solution = solve_from_args(args, shooting_run)
        cycle = solution.state
        engine = engine_from_args(args, solution.fields)
    else:
        engine = engine_from_args(args)
        cycle = find_limit_cycle(engine)
    t_shoot = time.perf_counter() - clock
    reference, t_ref = None, 0.0
    if args.compare:
        clock = time.perf_counter()
        reference = steady_by_integration(engine)
        t_ref = time.perf_counter() - clock
    if args.json:
        out = {"shooting": cycle.to_dict(), "shooting_s": t_shoot}
        if solution is not None:
            out["targets"] = solution.to_dict()
        if reference is not None:
            out.update(brute_force=reference.to_dict(), brute_force_s=t_ref)
        print_json(out)
        return _status(cycle, reference)
    if solution is not None:
        print("operating targets met:")
        print("\n".join(solution.lines()))
    _report(cycle, t_shoot, "shooting")
    if reference is not None:
        _report(reference, t_ref, "brute force")
        if cycle.summary is not None and reference.summary is not None:
            for key in ("piston_amplitude_m", "displacer_amplitude_m"):
                a, b = getattr(cycle.summary, key), getattr(reference.summary, key)
                print(f"  relative difference in {key}: {(a - b) / b:.2e}")
    return _status(cycle, reference)


def _status(cycle: LimitCycle, reference: LimitCycle | None) -> int:
    """2 if shooting (or the brute-force comparison) failed to converge, else 0."""
    code = result_status(cycle.status, f"shooting: {cycle.message}")
    if reference is not None:
        code = max(code, result_status(reference.status, f"brute force: {reference.message}"))
    return code


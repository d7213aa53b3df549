"""``freepiston periodic ENGINE [--harmonics N] [--samples M] [--no-stability] [--json]
[--target OUTPUT=VALUE --vary FIELD] [--continue FIELD --from A --to B --points K]``
and ``freepiston convergence ENGINE [--grids H/R/K,...] [--harmonics N,...] [--json]``

``periodic`` prints the periodic state of the free nodal model found by harmonic
balance: the keys of ``limit-cycle``, the Floquet multipliers from Hill's matrix and the
harmonic content of the body motions and working-space pressures; with operating
targets, the fields that meet them first; with ``--continue``, the branch along a field
by pseudo-arclength continuation, through folds, one row per state. ``convergence``
tabulates power, heat in, amplitudes and frequency against the cell counts (and N) and
names the coarsest grid within 1 %. Exit status 0 for a result (``ok``, ``collision``,
``stall``), 2 on bad input or a failed solve (``not_converged``; for ``convergence``, on
any grid: the table is still printed), as every command (``freepiston.cli``).
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import fields, replace

from ..errors import EngineInputError
from ..harmonic import HarmonicOptions, PeriodicState, find_periodic_state
from ..harmonic.convergence import GRIDS, grid_convergence
from ..results import FAILED_STATUSES
from .common import (
    add_engine_arguments,
    add_physics_arguments,
    engine_from_args,
    physics_settings,
    print_json,
    print_result,
    quantity_line,
    result_status,
)
from .limit_cycle import KEYS, print_multipliers
from .nodal import add_motion_arguments, motion_settings

UNITS = {"piston_m": ("mm", 1e3), "displacer_m": ("mm", 1e3),
         "pressure_expansion_pa": ("kPa", 1e-3), "pressure_compression_pa": ("kPa", 1e-3)}


def register(subparsers: argparse._SubParsersAction) -> None:
    """``freepiston periodic``: the nonlinear periodic state by harmonic balance."""
    p = subparsers.add_parser(
        "periodic", help="periodic state of the nodal model by harmonic balance, with Floquet "
        "multipliers (Hill)",
        description="Solve for the Fourier coefficients of every state of the free nodal model "
        "(alternating frequency-time harmonic balance on the nodal right-hand side), starting "
        "from a short free run; prints the cycle, its Floquet multipliers from Hill's matrix, "
        "the harmonic content of motions and pressures and the time taken. Cells from the "
        "engine's [solver] table (--set solver.regenerator_cells=8). With --target and "
        "--vary, the fields that meet the targets are solved first (each solve warm-started "
        "from the last); with --continue FIELD --from A --to B, the branch is followed "
        "along the field through folds, one row per state with its events (fold, "
        "stability changes, collision, Hopf point).")
    add_engine_arguments(p, cells=True)
    p.add_argument("--harmonics", type=int, default=HarmonicOptions.harmonics, metavar="N",
                   help=f"harmonics retained (1: the equivalent linearization of the nodal "
                   f"model; default {HarmonicOptions.harmonics})")
    p.add_argument("--samples", type=int, metavar="M",
                   help="phases per period at which the right-hand side is evaluated "
                   "(>= 2N + 1; default max(4N, 16))")
    p.add_argument("--no-stability", action="store_true",
                   help="skip the Floquet multipliers (Hill's matrix exponential)")
    from ..studies.targets import add_target_arguments

    add_target_arguments(p)
    p.add_argument("--continue", dest="field", metavar="FIELD",
                   help="follow the periodic state along this engine field (pseudo-arclength "
                   "continuation: folds passed, located and reported) from --from to --to")
    p.add_argument("--from", dest="start", metavar="A",
                   help="first value of --continue (SI number or text with units)")
    p.add_argument("--to", dest="stop", metavar="B", help="last value of --continue")
    p.add_argument("--points", type=int, default=11, metavar="K",
                   help="values of --continue reported, evenly spaced (default %(default)s)")
    add_physics_arguments(p, choices=("full", "matched", "ideal", "adiabatic"))
    add_motion_arguments(p)
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p.set_defaults(func=run)
    register_convergence(subparsers)


def register_convergence(subparsers: argparse._SubParsersAction) -> None:
    """``freepiston convergence``: grid convergence of the periodic state."""
    p = subparsers.add_parser(
        "convergence", help="grid convergence of the nodal periodic state (harmonic balance)",
        description="Solve the periodic state by harmonic balance on each grid of heater/"
        "regenerator/cooler cells (and on the finest at each N), tabulate power, heat in, "
        "amplitudes and frequency with their differences to the finest grid at the largest "
        "N, and name the coarsest grid from which on power and heat in are within the "
        "tolerance.")
    add_engine_arguments(p)
    p.add_argument("--grids", default=",".join("/".join(map(str, g)) for g in GRIDS),
                   help="comma list of HEATER/REGENERATOR/COOLER cell counts, coarse to fine "
                   "(default %(default)s)")
    p.add_argument("--harmonics", default="10", metavar="N,...",
                   help="harmonic counts: the first on every grid, the others on the finest "
                   "(default %(default)s)")
    p.add_argument("--tolerance", type=float, default=0.01,
                   help="relative tolerance in power and heat in (default %(default)s)")
    p.add_argument("--mode", choices=("free", "kinematic"), default="free",
                   help="free (default) or kinematic: both motions prescribed, so that the "
                   "grid's effect on the thermodynamics is seen without the dynamics' "
                   "feedback on the amplitudes")
    for name, text in (("frequency", "Hz (default: the natural-frequency estimate)"),
                       ("piston-amplitude", "m (default: half the stroke limit)"),
                       ("displacer-amplitude", "m (default: half the stroke limit)"),
                       ("phase", "of the displacer ahead of the piston, degrees (default 60)")):
        p.add_argument(f"--{name}", help=f"kinematic: {name.replace('-', ' ')}, {text}")
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p.set_defaults(func=run_convergence)


def _int_list(text: str, name: str, parts: int | None = None, sep: str = ",") -> list:
    """``"1,2"`` -> ``[1, 2]`` (or ``"1/4/1"`` with ``sep="/"``), positive integers."""
    try:
        values = [int(v) for v in text.split(sep)]
    except ValueError:
        values = []
    if not values or min(values) < 1 or (parts is not None and len(values) != parts):
        what = f"{parts} positive integers separated by {sep!r}" if parts else \
            f"positive integers separated by {sep!r}"
        raise EngineInputError(name, text, what)
    return values


def run_convergence(args: argparse.Namespace) -> int:
    grids = [tuple(_int_list(g, "--grids", 3, "/")) for g in args.grids.split(",")]
    harmonics = _int_list(args.harmonics, "--harmonics")
    if not 0.0 < args.tolerance < 1.0:
        raise EngineInputError("--tolerance", args.tolerance, "a number between 0 and 1")
    engine = engine_from_args(args)
    options = HarmonicOptions(harmonics=harmonics[0],  # checks N before any solve
                              **motion_settings(args, engine, modes=("free", "kinematic")))
    study = grid_convergence(engine, grids, harmonics, args.tolerance, options)
    if args.json:
        print_json(study.to_dict())
    else:
        _print_convergence(study)
    failed = [r for r in study.rows if r.status in FAILED_STATUSES or not r.solved]
    if failed:
        print("freepiston: error: harmonic balance found no periodic state on "
              + ", ".join(f"{'/'.join(map(str, r.cells))} cells at N = {r.harmonics} "
                          f"({r.status}: {r.message})" for r in failed), file=sys.stderr)
        return 2
    return 0


def _print_convergence(study) -> None:
    """The convergence table as text."""
    print("cells     N  status       power W   heat in W  x_p mm  x_d mm  f Hz    "
          "d power  d heat    time")
    for r in study.rows:
        f, d = r.figures, r.differences
        grid = "/".join(map(str, r.cells))
        if not r.solved:
            print(f"{grid:8s} {r.harmonics:2d}  {r.status:9s}  no periodic state: "
                  f"{r.message} ({r.seconds:.1f} s)")
            continue
        print(f"{grid:8s} {r.harmonics:2d}  {r.status:9s} "
              f"{f['power_indicated_w']:10.2f} {f['heat_in_w']:10.1f} "
              f"{f['piston_amplitude_m'] * 1e3:7.3f} {f['displacer_amplitude_m'] * 1e3:7.3f} "
              f"{f['frequency_hz']:7.3f} {_share(d['power_indicated_w'])} "
              f"{_share(d['heat_in_w'])} {r.seconds:5.1f} s")
    ref = "/".join(map(str, study.reference.cells))
    print(f"reference: {ref} cells at N = {study.reference.harmonics}")
    if study.converged:
        print(f"within {study.tolerance:.0%} in power and heat in from "
              f"{'/'.join(map(str, study.converged))} on")
    else:
        print(f"no grid coarser than the reference is within {study.tolerance:.0%} in power "
              "and heat in")


def _share(value: float | None) -> str:
    """A relative difference as a signed percentage, ``-`` where there is none."""
    return f"{value:+8.2%}" if value is not None else f"{'-':>8s}"


def report(state: PeriodicState) -> None:
    """The solution as text: the limit-cycle keys, multipliers and harmonic content."""
    data = state.to_dict()
    print(f"harmonic balance (N = {data['harmonics']}, M = {data['samples']}): {state.status} "
          f"in {state.wall_time_s:.2f} s ({state.message})")
    print_result(data, [key for key in KEYS[1:] if data.get(key) is not None])
    if state.spring_charges:
        print(quantity_line("spring charges", ", ".join(
            f"{name.replace('_', ' ')} {p * 1e-3:.6g} kPa"
            for name, p in state.spring_charges.items()) + " (ideal centering)"))
    if state.floquet is not None:
        print_multipliers(state.floquet, digits=6, others=6)
    if state.content:
        print(quantity_line("harmonic amplitudes", "k = 1, 2, 3, ... (share of the "
                            "fundamental)"))
    for name, c in state.content.items():
        unit, factor = UNITS[name]
        first = c["amplitude"][0]
        shares = ", ".join(f"{a / first:.2e}" for a in c["amplitude"][1:6]) if first else ""
        print(f"    {name[:-3] if name.endswith('_pa') else name[:-2]:22s} mean "
              f"{c['mean'] * factor:9.4g} {unit}, |c_1| {first * factor:9.4g} {unit}; "
              f"|c_k|/|c_1| {shares}")
    for line in state.tried:
        print(f"  tried: {line}")


def _grid(engine, options: HarmonicOptions) -> str:
    """``H/R/K``: the cells the solve uses (the options' counts, else the engine file's)."""
    given = (options.heater_cells, options.regenerator_cells, options.cooler_cells)
    return "/".join(str(g or o) for g, o in zip(given, engine.solver.cells, strict=True))


def run(args: argparse.Namespace) -> int:
    physics = physics_settings(args, tuple(f.name for f in fields(HarmonicOptions)))
    engine = engine_from_args(args)
    options = HarmonicOptions(harmonics=args.harmonics, samples=args.samples,
                              stability=not args.no_stability, **physics,
                              **motion_settings(args, engine))
    if args.field or args.start is not None or args.stop is not None:
        return run_continuation(args, options)
    if not args.json and sys.stderr.isatty():  # a solve of seconds or half a minute
        print(f"harmonic balance on {_grid(engine, options)} cells at N = {options.harmonics}"
              + (" with the Floquet multipliers (--no-stability: without them, a second or "
                 "two)" if options.stability else "") + " ...", file=sys.stderr)
    clock = time.perf_counter()
    solution = None
    if args.targets or args.vary:
        from ..studies.targets import harmonic_run, solve_from_args

        # each evaluation without the multipliers; the solved state's once, from itself
        solution = solve_from_args(args, harmonic_run(replace(options, stability=False)))
        state = solution.state
        if options.stability and state.coefficients is not None:
            state = find_periodic_state(engine_from_args(args, solution.fields), options,
                                        guess=state)
    else:
        state = find_periodic_state(engine, options)
    seconds = time.perf_counter() - clock
    if args.json:
        out = {"harmonic_balance": state.to_dict(), "harmonic_balance_s": seconds}
        if solution is not None:
            out["targets"] = solution.to_dict()
        print_json(out)
    else:
        if solution is not None:
            print("operating targets met:")
            print("\n".join(solution.lines()))
        report(state)
    return result_status(state.status, f"harmonic balance: {state.message}")


def run_continuation(args: argparse.Namespace, options: HarmonicOptions) -> int:
    """``periodic --continue FIELD --from A --to B --points K``: the branch, one row a state."""
    from ..harmonic.continuation import continue_periodic_states
    from ..studies.sweep import linear_values
    from .studies import value_range

    if not (args.field and args.start is not None and args.stop is not None):
        raise EngineInputError("--continue/--from/--to", (args.field, args.start, args.stop),
                               "all three: the field and its first and last value")
    if args.targets or args.vary:
        raise EngineInputError("--target", args.targets, "targets or --continue, not both")
    unit, start, stop = value_range(args.field, args.start, args.stop)
    values = linear_values(start, stop, args.points)
    clock = time.perf_counter()
    states = continue_periodic_states(engine_from_args(args), args.field, values, options)
    seconds = time.perf_counter() - clock
    if args.json:
        print_json({"continuation": {
            "field": args.field, "unit": unit, "values": list(values),
            "states": [{**s.to_dict(), "parameter": s.parameter, "events": s.events}
                       for s in states]}, "continuation_s": seconds})
        return 0
    print(f"continuation in {args.field} ({unit}) by harmonic balance (N = "
          f"{options.harmonics}): {len(states)} states in {seconds:.2f} s")
    print(f"{args.field:>16s}  status     f Hz     x_p mm  x_d mm  power W   |mu|max  stable")
    for s in states:
        c = s.summary
        row = (f"{s.parameter:16.6g}  {s.status:9s}")
        if c is not None:
            row += (f" {c.frequency_hz:8.4f} {c.piston_amplitude_m * 1e3:7.3f} "
                    f"{c.displacer_amplitude_m * 1e3:7.3f} {c.power_indicated_w:9.2f} "
                    f"{s.floquet_max_abs:8.5f}  {s.stable}")
        print(row)
        for event in s.events:
            print(f"{'':18s}{event}")
    return 0

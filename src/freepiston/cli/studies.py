"""CLI of the studies: ``freepiston sweep``, ``freepiston spre-study``, ``freepiston validate``."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..units import parse_quantity
from .common import add_engine_arguments, overrides_from_args, print_json


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "sweep", help="sweep one engine field with one or both solvers (CSV + plots)",
        description="Evaluate the engine at N values of one numeric field, with the "
        "linearized and/or the nonlinear solver. Rows are written to DIR/sweep.csv as each "
        "point finishes; the same command after an interruption computes only the missing "
        "points. Strokes and powers are plotted to DIR/stroke.png and DIR/power.png.",
    )
    add_engine_arguments(p, cells=True)
    p.add_argument("--param", metavar="PATH",
                   help="dotted engine field, e.g. load.resistance, heater.wall_temperature "
                   "(omit when the swept quantity is a --target without a value)")
    p.add_argument("--from", dest="start", required=True, metavar="A",
                   help="first value (SI number or text with units)")
    p.add_argument("--to", dest="stop", required=True, metavar="B", help="last value")
    p.add_argument("--points", required=True, type=int, metavar="N", help="number of points")
    p.add_argument("--spacing", choices=("linear", "log"), default="linear",
                   help="even or geometric spacing of the values (default: linear)")
    add_solver_arguments(p)
    from ..studies.targets import add_target_arguments

    add_target_arguments(p, swept=True)
    p.add_argument("--out", metavar="DIR", help="output directory (default out/sweep-ENGINE-PATH)")
    p.add_argument("--overwrite", action="store_true",
                   help="discard the results of a different sweep in DIR (the same one resumes)")
    p.add_argument("--no-plots", action="store_true", help="write the CSV only")
    p.add_argument("--plots", metavar="DIR", help="directory for the PNG plots (default: DIR)")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.set_defaults(func=run_sweep_command)

    p = subparsers.add_parser(
        "spre-study", help="the stability studies of seed 000 (Figs. 1 and 2) on an engine",
        description="Fig. 1: strokes against load resistance with each stabilizing element "
        "alone, all, and none. Fig. 2: all elements for three Psi_tr values, and the "
        "turbulent dissipation. Prints the collision-load table.",
    )
    add_engine_arguments(p, default="spre")
    p.add_argument("--from", dest="start", default="0.5 ohm", help="first load resistance")
    p.add_argument("--to", dest="stop", default="4 ohm", help="last load resistance")
    p.add_argument("--points", type=int, default=121, help="points per curve")
    p.add_argument("--spacing", choices=("linear", "log"), default="linear",
                   help="spacing of the loads (default: linear)")
    p.add_argument("--figure", choices=("1", "2", "both"), default="both",
                   help="which figure to compute (default: both)")
    p.add_argument("--out", metavar="DIR", default="out/spre-study",
                   help="directory for the sweeps, figures and table")
    p.add_argument("--figures", metavar="DIR", help="directory for the PNG figures (default: OUT)")
    p.add_argument("--calibrate", metavar="PATH", default="none",
                   help="solve this field so that the linear machine is critical at the "
                   "engine's design load (e.g. load.emf_constant; default: none)")
    p.add_argument("--workers", type=int, help="local processes (default: cores)")
    p.add_argument("--json", action="store_true", help="print the table as JSON")
    p.set_defaults(func=run_spre_command)

    p = subparsers.add_parser(
        "validate", help="cross-validate the linearized and nonlinear solvers (Markdown report)",
        description="Sweep the load of each ENGINE (default re1000 and spre) with both "
        "solvers, under matched and full physics, and compare both solvers with NASA "
        "RE-1000 test run #1011; write the report OUT/validation.md (figures in "
        "OUT/figures). The project's own report is regenerated with --out docs --sweeps "
        "out/validation.",
    )
    add_engine_arguments(p, default=["re1000", "spre"],
                         what="re1000 and/or spre, the engines the report has cases for")
    p.add_argument("--points", type=int, default=7, help="points per sweep")
    p.add_argument("--out", default="validation", metavar="DIR",
                   help="directory of the report validation.md and its figures (default: "
                   "./validation)")
    p.add_argument("--sweeps", metavar="DIR",
                   help="directory for the sweep files (default: OUT/sweeps)")
    p.add_argument("--workers", type=int, help="local processes (default: cores)")
    p.add_argument("--resume", action="store_true",
                   help="keep the sweep files of an interrupted run (default: recompute all)")
    p.add_argument("--section", dest="sections", action="append", metavar="NAME",
                   help="regenerate only this section of the report, keeping the others: "
                   "solvers (the solvers against each other), re1000-test (NASA test run "
                   "#1011) or harmonic (the lumped model, harmonic balance at N = 1 and "
                   "converged, and shooting side by side); repeatable (default: all)")
    p.set_defaults(func=run_validate_command)

    p = subparsers.add_parser(
        "onset", help="does the engine start? both solvers' linear modes at rest",
        description="The dominant oscillatory mode at vanishing stroke of the linearized "
        "model and of the nodal model linearized about its equilibrium: frequency, growth "
        "rate (> 0: the engine starts by itself), stroke ratio and phase. With --critical, "
        "the value of a field (e.g. the load) at which the growth rate changes sign, by "
        "both solvers.",
    )
    add_engine_arguments(p, cells=True)
    p.add_argument("--elements", default="all",
                   help="linearized elements: all, seed, none or a comma list (default all)")
    p.add_argument("--physics", default="full", choices=("full", "matched"),
                   help="nodal model physics (default full)")
    p.add_argument("--critical", metavar="PATH", help="field to solve for zero growth rate, "
                   "e.g. load.resistance")
    p.add_argument("--from", dest="start", metavar="A", help="bracket of --critical (low)")
    p.add_argument("--to", dest="stop", metavar="B", help="bracket of --critical (high)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run_onset_command)


def add_solver_arguments(p: argparse.ArgumentParser) -> None:
    """Options shared by every command that runs sweeps."""
    p.add_argument("--method", default="linearized",
                   help="linearized; nonlinear (the limit cycle by shooting with continuation, "
                   "or with --physics matched the nodal model run to steady state); both (these "
                   "two); shooting, nodal, integration; harmonic (harmonic balance with "
                   "continuation); or a comma list (default: linearized)")
    p.add_argument("--elements", default="all",
                   help="linearized elements: all, seed, none or a comma list")
    p.add_argument("--physics", default="full", choices=("full", "matched"),
                   help="nonlinear model physics (matched: the linearized model's assumptions)")
    p.add_argument("--workers", type=int, help="local processes (default: cores)")
    p.add_argument("--scheduler", metavar="ADDRESS", help="run on a Dask cluster")
    p.add_argument("--batch-size", type=int, default=0,
                   help="points per continuation chain (default: N/8, rounded up)")
    p.add_argument("--quiet", action="store_true", help="no progress on stderr")


def value_range(param: str, start: str, stop: str, unit: str | None = None
                ) -> tuple[str, float, float]:
    """``(unit, start, stop)`` of ``--from``/``--to`` for the field ``param`` (SI values;
    ``unit`` given for a quantity that is not a field, e.g. a target output)."""
    from ..engine.fields import numeric_field
    unit = unit or numeric_field(param, start).unit or "dimensionless"
    return unit, parse_quantity(start, unit, "--from"), parse_quantity(stop, unit, "--to")


def spec_from_args(args: argparse.Namespace):
    """The :class:`SweepSpec` of ``freepiston sweep`` arguments (input errors raised)."""
    from ..studies.sweep import SweepSpec, linear_values, parse_methods
    from ..studies.targets import swept_output

    overrides = overrides_from_args(args)
    targets = tuple((t.output, t.text) for t in map(_target, args.targets))
    param, unit = swept_output(targets, args.param)
    _, start, stop = value_range(param, args.start, args.stop, unit)
    return SweepSpec(
        engine=args.engine, param=param,
        values=linear_values(start, stop, args.points, args.spacing),
        methods=parse_methods(args.method), elements=args.elements, physics=args.physics,
        overrides=tuple(overrides.items()), batch_size=args.batch_size,
        targets=targets, vary=tuple(args.vary),
    )


def _target(text: str):
    from ..studies.targets import parse_target

    return parse_target(text)


def run_sweep_command(args: argparse.Namespace) -> int:
    from ..studies.summary import summarize
    from ..studies.sweep import run_sweep

    spec = spec_from_args(args)
    out = Path(args.out or f"out/sweep-{Path(args.engine).stem}-{spec.param}")
    result = run_sweep(spec, out, workers=args.workers, scheduler=args.scheduler,
                       progress=not args.quiet, overwrite=args.overwrite)
    plots = [] if args.no_plots else write_plots(result, Path(args.plots or out))
    summary = summarize(result)
    summary["plots"] = [str(p) for p in plots]
    if args.json:
        print_json(summary)
    else:
        print(f"{result.csv_path}: {len(result.rows)} rows ({result.computed} computed now)")
        for line in summary["lines"]:
            print(line)
        for path in plots:
            print(path)
    if summary["failed"]:
        counts = ", ".join(f"{n} {s}" for s, n in sorted(summary["failed"].items()))
        print(f"freepiston: error: points whose solve failed: {counts} (see "
              f"{result.csv_path}; the same command recomputes points in status error)",
              file=sys.stderr)
        return 2
    return 0


def write_plots(result, out: Path) -> list[Path]:
    """``stroke.png`` and ``power.png`` of a finished sweep in ``out``."""
    from ..studies.plots import plot_sweep
    from ..studies.sweep import engine_at

    engine = engine_at(result.spec, result.spec.values[0])
    out.mkdir(parents=True, exist_ok=True)
    unit = str(result.rows[0]["unit"]) if result.rows else ""
    return plot_sweep(result.rows, out, param=result.spec.param, unit=unit,
                      stroke_limits=(engine.piston.stroke_limit, engine.displacer.stroke_limit),
                      methods=result.spec.methods)


def run_spre_command(args: argparse.Namespace) -> int:
    from ..studies.spre import run_spre_study

    table = run_spre_study(args.engine, args.start, args.stop, args.points, Path(args.out),
                           spacing=args.spacing,
                           figures=args.figure, workers=args.workers,
                           figure_dir=Path(args.figures) if args.figures else None,
                           calibrate=args.calibrate, overrides=overrides_from_args(args))
    if args.json:
        print_json(table.to_json())
    else:
        print(table.markdown())
        for path in table.figures:
            print(path)
    return 0


def run_validate_command(args: argparse.Namespace) -> int:
    from ..studies.validation import SECTIONS, run_validation

    out = Path(args.out)
    path = run_validation(args.engine, args.points, out / "validation.md",
                          Path(args.sweeps) if args.sweeps else out / "sweeps",
                          workers=args.workers, resume=args.resume,
                          sections=args.sections or SECTIONS,
                          overrides=overrides_from_args(args))
    print(path, file=sys.stdout)
    return 0


def run_onset_command(args: argparse.Namespace) -> int:
    from ..errors import EngineInputError
    from ..linearized.solver import critical
    from ..nodal import NodalOptions
    from ..studies.onset import compare_onset, nodal_critical
    from .common import engine_from_args

    engine = engine_from_args(args)
    opts = NodalOptions(physics=args.physics)
    data = compare_onset(engine, args.elements, opts).to_dict()
    if args.critical:
        if args.start is None or args.stop is None:
            raise EngineInputError("--from/--to", None, "a bracket for --critical, e.g. "
                                   "--from '1 ohm' --to '4 ohm'")
        unit, low, high = value_range(args.critical, args.start, args.stop)
        bracket = (low, high)
        value, _ = nodal_critical(engine, args.critical, bracket, opts)
        data["critical"] = {"param": args.critical, "unit": unit, "nodal": value,
                            "linearized": critical(engine, args.critical, args.elements,
                                                   bracket=bracket).value}
    if args.json:
        print_json(data)
        return 0
    for solver in ("linearized", "nodal"):
        m = data[solver]
        start = "starts by itself" if m["growth_rate_per_s"] > 0 else "returns to rest"
        print(f"{solver:10s}  f = {m['frequency_hz']:9.4f} Hz  growth = "
              f"{m['growth_rate_per_s']:+9.3f} 1/s  X_d/X_p = {m['stroke_ratio']:.4f}  "
              f"phase = {m['phase_deg']:7.2f} deg  ({start})")
    print(f"difference  frequency {100 * data['frequency_difference']:+.3f} %, growth "
          f"{data['growth_rate_difference_per_s']:+.3f} 1/s, phase "
          f"{data['phase_difference_deg']:+.2f} deg")
    if "critical" in data:
        c = data["critical"]
        print(f"critical {c['param']}: linearized {c['linearized']:.6g}, nodal "
              f"{c['nodal']:.6g} ({c['unit']})")
    return 0

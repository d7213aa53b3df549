"""``freepiston simulate``: run the nodal time-domain model from the command line.

Exit status 0 for a result, whatever its physical ``status`` (``steady``,
``completed``, ``collision``, ``stall``: read it from the output); 2 for bad input,
a numerical failure or ``not_converged`` (no steady state within the cycle budget:
the output is still printed), with a message and no traceback.
"""

from __future__ import annotations

import argparse
import math
import sys
import warnings
from dataclasses import fields

from ..engine.model import Engine
from ..errors import EngineInputError, FreepistonWarning
from ..nodal.cycles import CycleSummary
from ..nodal.layout import METHODS
from ..nodal.model import MODES, THERMAL_MODELS, NodalOptions
from ..results import PERIODIC
from ..studies.progress import StatusLine
from .common import (
    LOSS_KEYS,
    WALL_KEYS,
    add_engine_arguments,
    add_physics_arguments,
    engine_from_args,
    option_quantity,
    physics_settings,
    print_json,
    print_result,
    quantity_line,
    result_status,
)


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "simulate", help="nonlinear time-domain simulation (nodal model)",
        description="Integrate the nodal (energy-state, lumped-volume) model until periodic "
        "steady state, a collision with a stroke limit, a stall, or the cycle budget. Values "
        "accept units (\"5 mm\", \"30 Hz\"); plain numbers are SI (phase: degrees). Exit "
        "status 0 with the run's status in the output; 2 on bad input, numerical failure or no "
        "steady state within the cycles.",
    )
    add_engine_arguments(p, cells=True)
    p.add_argument("--cycles", type=int, help="maximum number of cycles (default: "
                   "engine solver.max_cycles)")
    add_motion_arguments(p)
    p.add_argument("--thermal", choices=THERMAL_MODELS,
                   help="gas-to-wall heat transfer: normal (default), isothermal cells, "
                   "adiabatic, ideal (exchangers at nominal temperature, adiabatic spaces)")
    add_physics_arguments(p)
    p.add_argument("--centering", choices=("none", "ideal"),
                   help="ideal: re-charge the sealed gas spring and bounce space after every "
                   "cycle so that the bodies oscillate about their centres (default: ideal "
                   "with --physics matched, else none)")
    p.add_argument("--integrator", default="dopri5", choices=list(METHODS),
                   help="dopri5 (explicit, default) or rosenbrock (L-stable ROS34PW2, faster "
                   "at loose tolerances: --set solver.rtol=1e-4)")
    p.add_argument("--method", dest="old_integrator", choices=list(METHODS),
                   help=argparse.SUPPRESS)  # the integrator's former name: warned
    p.add_argument("--no-extrapolate", action="store_true",
                   help="do not extrapolate the slow approach of the regenerator matrix "
                   "temperatures (the plain transient, many more cycles to steady state)")
    p.add_argument("--no-steady", action="store_true",
                   help="run all --cycles cycles without the steady-state stop")
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    p.add_argument("--out", metavar="DIR", help="write summary.json, cycles.csv, "
                   "timeseries.csv and plots (PNG) to DIR")
    p.add_argument("--quiet", action="store_true", help="no progress on stderr")
    p.set_defaults(func=run_simulate)


def add_motion_arguments(parser: argparse.ArgumentParser, modes=tuple(MODES)) -> None:
    """``--mode`` and the options of the prescribed motions (``simulate``, ``periodic``)."""
    parser.add_argument("--mode", choices=list(modes),
                        help="free (self-starting), driven (piston locked, displacer "
                        "sinusoidal), driven_pressure (piston locked, gas-spring pressure "
                        "oscillating), kinematic (both motions prescribed); default free, "
                        "kinematic for a crank-driven engine ([kinematic] table)")
    parser.add_argument("--frequency", help="drive frequency, Hz (driven, driven_pressure, "
                        "kinematic; default: the crank's, else the piston natural-frequency "
                        "estimate)")
    parser.add_argument("--piston-amplitude", help="piston amplitude (half stroke), m "
                        "(kinematic; default the crank's, else half the stroke limit)")
    parser.add_argument("--displacer-amplitude", help="displacer amplitude (half stroke), m "
                        "(driven/kinematic; default the crank's, else half the stroke limit)")
    parser.add_argument("--phase", help="phase of the displacer ahead of the piston, degrees "
                        "(kinematic; default the crank's, else 60)")
    parser.add_argument("--drive-pressure", help="gas-spring pressure amplitude, Pa "
                        "(driven_pressure; default 0.1%% of the mean pressure)")


def motion_settings(args: argparse.Namespace, engine: Engine,
                    modes: tuple[str, ...] = tuple(MODES)) -> dict[str, object]:
    """``mode``, ``frequency``, the amplitudes, ``phase`` (rad) and, where ``modes`` (the
    command's) has ``driven_pressure``, ``drive_pressure`` (Pa) from the command line (units
    parsed; an option the mode does not use is refused)."""
    mode = args.mode or ("kinematic" if engine.drive is not None else "free")
    _check_mode_options(args, mode, modes)
    phase = option_quantity(args, "phase", "deg")  # None: the engine's crank phase, else 60
    out = {"mode": mode, "frequency": option_quantity(args, "frequency", "Hz"),
           "piston_amplitude": option_quantity(args, "piston_amplitude", "m"),
           "displacer_amplitude": option_quantity(args, "displacer_amplitude", "m"),
           "phase": None if phase is None else math.radians(phase)}
    if "driven_pressure" in modes:
        drive = option_quantity(args, "drive_pressure", "Pa")
        out["drive_pressure"] = 1e-3 * engine.gas.mean_pressure if drive is None else drive
    return out


# the motion options each mode uses (the others would be silently ignored: refused)
MODE_OPTIONS = {"free": (), "driven": ("frequency", "displacer_amplitude"),
                "driven_pressure": ("frequency", "drive_pressure"),
                "kinematic": ("frequency", "piston_amplitude", "displacer_amplitude", "phase")}


def _check_mode_options(args: argparse.Namespace, mode: str, modes: tuple[str, ...]) -> None:
    used = MODE_OPTIONS[mode]
    for name in ("frequency", "piston_amplitude", "displacer_amplitude", "phase",
                 "drive_pressure"):
        value = getattr(args, name, None)
        if value is not None and name not in used:
            users = [m for m in modes if name in MODE_OPTIONS[m]]
            raise EngineInputError("--" + name.replace("_", "-"), value,
                                   f"not used by --mode {mode}; only by --mode "
                                   + " or ".join(users))


def options_from_args(args: argparse.Namespace, engine: Engine) -> NodalOptions:
    """Nodal options from the command line (units parsed, defaults stated in --help)."""
    if args.cycles is not None and args.cycles < 1:
        raise EngineInputError("--cycles", args.cycles, "allowed: an integer >= 1")
    settings = {"thermal": args.thermal or "normal",
                **physics_settings(args, tuple(f.name for f in fields(NodalOptions)))}
    return NodalOptions(
        max_cycles=args.cycles, stop_at_steady=not args.no_steady, method=_integrator(args),
        extrapolate=not args.no_extrapolate, centering=args.centering,
        **motion_settings(args, engine), **settings,
    )


def _integrator(args: argparse.Namespace) -> str:
    """``--integrator``, or its former name ``--method`` (with a warning)."""
    if args.old_integrator is None:
        return args.integrator
    warnings.warn(FreepistonWarning(
        "simulate --method is deprecated: it names the integrator; use --integrator "
        f"{args.old_integrator}"), stacklevel=2)
    return args.old_integrator


def cycle_line(summary: CycleSummary, wall: float) -> str:
    """The progress line of one cycle."""
    return (f"cycle {summary.index:5d}  f = {summary.frequency_hz:8.3f} Hz  "
            f"X_p = {1e3 * summary.piston_amplitude_m:7.3f} mm  "
            f"X_d = {1e3 * summary.displacer_amplitude_m:7.3f} mm  "
            f"P_ind = {summary.power_indicated_w:9.2f} W  [{wall:6.1f} s]")


def _print_text(data: dict) -> None:
    print(f"status: {data['status']} ({data['message']})")
    keys = ["frequency_hz", "piston_amplitude_m", "displacer_amplitude_m", "stroke_ratio",
            "phase_deg", "power_indicated_w", "power_useful_w", "power_dissipated_w",
            "heat_in_w", "heat_out_w", "heat_conduction_w", *LOSS_KEYS, *WALL_KEYS, "efficiency",
            "energy_closure"]
    if not data["cycles"]:
        return
    if not data["periodic"]:  # a transient's cycle: its ratios are no engine figures
        print(f"  figures of cycle {data['cycles']}, the last complete one: a transient, "
              "not the periodic state")
        keys = keys[:-2]
    print_result(data, keys)
    _print_balance(data.get("balance"))


def _print_balance(balance: dict | None) -> None:
    """What a free engine needs to run the imposed motion (nodal/balance.py)."""
    if not balance:
        return
    print("balance at the imposed motion (what a free engine needs to run it):")
    for body, b in balance.items():
        free = b["free_frequency_hz"]
        print(quantity_line(f"{body} gas stiffness", b["gas_stiffness_n_per_m"], "N/m"))
        print(quantity_line(f"{body} gas power", b["gas_power_w"], "W"))
        if b["required_mass_kg"] > 0:
            print(quantity_line(f"{body} mass needed", b["required_mass_kg"],
                                f"kg  (file {b['mass_kg']:.4g} kg)"))
        else:
            print(quantity_line(f"{body} mass needed", "none: the gas and springs are a "
                                "negative spring"))
        print(quantity_line(f"{body} resonates at", free, "Hz"))  # the file's mass
        print(quantity_line(f"{body} damping needed", b["required_damping_n_s_per_m"],
                            f"N*s/m  (file {b['damping_n_s_per_m']:.4g} N*s/m)"))


def run_simulate(args: argparse.Namespace) -> int:
    from ..nodal.balance import body_balance
    from ..nodal.solver import simulate

    engine = engine_from_args(args)
    options = options_from_args(args, engine)
    line = None if args.quiet else StatusLine(every=2.0)
    progress = None if line is None else (lambda s, wall: line.show(cycle_line(s, wall)))
    result = simulate(engine, options, progress=progress)
    if line is not None:
        line.close()
    data = {**result.to_dict(), "physics_preset": args.physics}
    if result.mode in ("kinematic", "driven") and result.status == PERIODIC and result.series:
        balance = body_balance(engine, result)
        if balance:
            data["balance"] = {k: v.to_dict() for k, v in balance.items()}
    if args.out:
        written = result.save(args.out)
        print(f"wrote {len(written)} files to {args.out}", file=sys.stderr)
    if args.json:
        print_json(data)
    else:
        _print_text(data)
    return result_status(result.status, result.message)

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

from ..engine.model import Engine
from ..errors import EngineInputError
from ..nodal.cycles import CycleSummary
from ..nodal.layout import METHODS
from ..nodal.model import MODES, PHYSICS, THERMAL_MODELS, NodalOptions
from .common import add_engine_arguments, engine_from_args, print_json, result_status


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "simulate", help="nonlinear time-domain simulation (nodal model)",
        description="Integrate the nodal (energy-state, lumped-volume) model until periodic "
        "steady state, a collision with a stroke limit, a stall, or the cycle budget. Values "
        "accept units (\"5 mm\", \"30 Hz\"); plain numbers are SI (phase: degrees). Exit "
        "status 0 with the run's status in the output; 2 on bad input, numerical failure or no "
        "steady state within the cycles.",
    )
    add_engine_arguments(p)
    p.add_argument("--cycles", type=int, help="maximum number of cycles (default: "
                   "engine solver.max_cycles)")
    p.add_argument("--mode", choices=list(MODES),
                   help="free (self-starting), driven (piston locked, displacer sinusoidal), "
                   "driven_pressure (piston locked, gas-spring pressure oscillating), "
                   "kinematic (both motions prescribed); default free, kinematic for a "
                   "crank-driven engine ([kinematic] table)")
    p.add_argument("--frequency", help="drive frequency, Hz (driven, driven_pressure, "
                   "kinematic; default: the crank's, else the piston natural-frequency "
                   "estimate)")
    p.add_argument("--piston-amplitude", help="piston amplitude (half stroke), m "
                   "(kinematic; default the crank's, else half the stroke limit)")
    p.add_argument("--displacer-amplitude", help="displacer amplitude (half stroke), m "
                   "(driven/kinematic; default the crank's, else half the stroke limit)")
    p.add_argument("--phase", help="phase of the displacer ahead of the piston, degrees "
                   "(kinematic; default the crank's, else 60)")
    p.add_argument("--drive-pressure", help="gas-spring pressure amplitude, Pa "
                   "(driven_pressure; default 0.1%% of the mean pressure)")
    p.add_argument("--thermal", default="normal", choices=THERMAL_MODELS,
                   help="gas-to-wall heat transfer: normal, isothermal cells, adiabatic, ideal "
                   "(exchangers at nominal temperature, adiabatic spaces)")
    p.add_argument("--physics", default="full", choices=list(PHYSICS),
                   help="full (the nodal model) or matched (the linearized model's assumptions: "
                   "ideal exchangers, adiabatic or --thermal isothermal spaces, lumped "
                   "pressure-drop law, ideal centering); default full")
    p.add_argument("--centering", choices=("none", "ideal"),
                   help="ideal: re-charge the sealed gas spring and bounce space after every "
                   "cycle so that the bodies oscillate about their centres (default: ideal "
                   "with --physics matched, else none)")
    p.add_argument("--method", default="dopri5", choices=list(METHODS),
                   help="integrator: dopri5 (explicit, default) or rosenbrock (L-stable "
                   "ROS34PW2, faster at loose tolerances: --set solver.rtol=1e-4)")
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


def _quantity(text: str | None, unit: str, name: str) -> float | None:
    if text is None:
        return None
    try:
        return float(text)  # a plain number is SI
    except ValueError:
        pass
    from ..units import parse_quantity

    return parse_quantity(text, unit, name)


def _phase(text: str | None) -> float | None:
    if text is None:
        return None  # the engine's crank phase, else 60 degrees
    try:
        return math.radians(float(text))
    except ValueError:
        return math.radians(_quantity(text, "deg", "phase"))


# the motion options each mode uses (the others would be silently ignored: refused)
MODE_OPTIONS = {"free": (), "driven": ("frequency", "displacer_amplitude"),
                "driven_pressure": ("frequency", "drive_pressure"),
                "kinematic": ("frequency", "piston_amplitude", "displacer_amplitude", "phase")}


def _check_mode_options(args: argparse.Namespace, mode: str) -> None:
    used = MODE_OPTIONS[mode]
    for name in ("frequency", "piston_amplitude", "displacer_amplitude", "phase",
                 "drive_pressure"):
        value = getattr(args, name, None)
        if value is not None and name not in used:
            modes = [m for m, names in MODE_OPTIONS.items() if name in names]
            raise EngineInputError("--" + name.replace("_", "-"), value,
                                   f"not used by --mode {mode}; only by --mode "
                                   + " or ".join(modes))


def options_from_args(args: argparse.Namespace, engine: Engine) -> NodalOptions:
    """Nodal options from the command line (units parsed, defaults stated in --help)."""
    if args.cycles is not None and args.cycles < 1:
        raise EngineInputError("--cycles", args.cycles, "allowed: an integer >= 1")
    mode = args.mode or ("kinematic" if engine.drive is not None else "free")
    _check_mode_options(args, mode)
    mean_pressure = engine.gas.mean_pressure
    drive = _quantity(args.drive_pressure, "Pa", "drive_pressure")
    return NodalOptions(
        mode=mode, max_cycles=args.cycles,
        frequency=_quantity(args.frequency, "Hz", "frequency"),
        piston_amplitude=_quantity(args.piston_amplitude, "m", "piston_amplitude"),
        displacer_amplitude=_quantity(args.displacer_amplitude, "m", "displacer_amplitude"),
        phase=_phase(args.phase), thermal=args.thermal, stop_at_steady=not args.no_steady,
        method=getattr(args, "method", "dopri5"),
        extrapolate=not getattr(args, "no_extrapolate", False),
        physics=getattr(args, "physics", "full"), centering=getattr(args, "centering", None),
        drive_pressure=1e-3 * mean_pressure if drive is None else drive,
    )


def _progress(summary: CycleSummary, wall: float) -> None:
    print(f"\rcycle {summary.index:5d}  f = {summary.frequency_hz:8.3f} Hz  "
          f"X_p = {1e3 * summary.piston_amplitude_m:7.3f} mm  "
          f"X_d = {1e3 * summary.displacer_amplitude_m:7.3f} mm  "
          f"P_ind = {summary.power_indicated_w:9.2f} W  [{wall:6.1f} s]",
          end="", file=sys.stderr, flush=True)


# the second-order losses of docs/physics.md, each on its own line
LOSS_KEYS = ("heat_shuttle_w", "heat_appendix_gap_w", "power_seal_leakage_w",
             "power_seal_drag_w")


def _print_text(data: dict) -> None:
    print(f"status: {data['status']} ({data['message']})")
    keys = ["frequency_hz", "piston_amplitude_m", "displacer_amplitude_m", "stroke_ratio",
            "phase_deg", "power_indicated_w", "power_useful_w", "power_dissipated_w",
            "heat_in_w", "heat_out_w", "heat_conduction_w", *LOSS_KEYS, "efficiency",
            "energy_closure"]
    if not data["cycles"]:
        return
    if not data["periodic"]:  # a transient's cycle: its ratios are no engine figures
        print(f"  figures of cycle {data['cycles']}, the last complete one: a transient, "
              "not the periodic state")
        keys = keys[:-2]
    for key in keys:
        value = data.get(key)
        print(f"  {key:24s} {'-' if value is None else f'{value:.6g}'}")
    _print_balance(data.get("balance"))


def _print_balance(balance: dict | None) -> None:
    """What a free engine needs to run the imposed motion (nodal/balance.py)."""
    if not balance:
        return
    print("balance at the imposed motion (what a free engine needs to run it):")
    for body, b in balance.items():
        free = b["free_frequency_hz"]
        print(f"  {body:9s} gas stiffness {b['gas_stiffness_n_per_m']:.6g} N/m, "
              f"gas power {b['gas_power_w']:.6g} W")
        mass = (f"mass {b['required_mass_kg']:.4g} kg" if b["required_mass_kg"] > 0
                else "no mass resonates (the gas and springs are a negative spring)")
        print(f"  {'':9s} {mass} (file {b['mass_kg']:.4g} kg; the file's body runs at "
              f"{'-' if free is None else f'{free:.4g}'} Hz), "
              f"damping {b['required_damping_n_s_per_m']:.4g} N s/m "
              f"(file {b['damping_n_s_per_m']:.4g} N s/m)")


def run_simulate(args: argparse.Namespace) -> int:
    from ..nodal.balance import body_balance
    from ..nodal.solver import simulate

    engine = engine_from_args(args)
    options = options_from_args(args, engine)
    progress = None if args.quiet else _progress
    result = simulate(engine, options, progress=progress)
    if progress is not None:
        print(file=sys.stderr)
    data = result.to_dict()
    if result.mode in ("kinematic", "driven") and result.status == "steady" and result.series:
        data["balance"] = {k: v.to_dict() for k, v in body_balance(engine, result).items()}
    if args.out:
        written = result.save(args.out)
        print(f"wrote {len(written)} files to {args.out}", file=sys.stderr)
    if args.json:
        print_json(data)
    else:
        _print_text(data)
    return result_status(result.status, result.message)

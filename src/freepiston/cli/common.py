"""What every command of the command line shares: the ENGINE argument, loading, JSON."""

from __future__ import annotations

import argparse
import json
import sys

from ..results import FAILED_STATUSES  # a result that is no result: exit status 2


def add_engine_arguments(parser: argparse.ArgumentParser,
                         default: str | list[str] | None = None,
                         what: str = "bundled engine name or path to a TOML file",
                         cells: bool = False) -> None:
    """The ENGINE argument and ``--set`` overrides every engine command takes (ENGINE
    optional with a ``default``; several ENGINEs with a list as default), and with
    ``cells`` the nodal grid's ``--cells H/R/K``."""
    if default is None:
        parser.add_argument("engine", metavar="ENGINE", help=what)
    else:
        many = isinstance(default, list)
        shown = " ".join(default) if many else default
        parser.add_argument("engine", metavar="ENGINE", nargs="*" if many else "?",
                            default=default, help=f"{what} (default: {shown})")
    parser.add_argument(
        "--set", dest="overrides", action="append", default=[], metavar="PATH=VALUE",
        help='override a field, e.g. --set load.resistance="2 ohm" (repeatable)',
    )
    if cells:
        parser.add_argument(
            "--cells", metavar="H/R/K",
            help="the nodal grid: heater/regenerator/cooler gas cells, e.g. 1/4/1 for a quick "
            "coarse look (default: the engine's [solver] table; the bundled engines' grids are "
            "converged to 1 %% in power and heat in, docs/harmonic.md section 5)")


def overrides_from_args(args: argparse.Namespace) -> dict[str, object]:
    """The ``--set`` overrides (and ``--cells``) as ``{dotted path: value}``."""
    from ..engine.loading import command_overrides

    return command_overrides(args.overrides, getattr(args, "cells", None))


def engine_from_args(args: argparse.Namespace, solved: dict[str, float] | None = None):
    """Load the engine named on the command line, with its ``--set`` overrides (and the
    fields ``solved`` for operating targets, which win)."""
    from ..engine import load_engine

    return load_engine(args.engine, overrides={**overrides_from_args(args), **(solved or {})})


def print_json(data: object) -> None:
    """Print one JSON object on stdout (NaN is not allowed: it is not JSON)."""
    print(json.dumps(data, indent=2, allow_nan=False, default=float))


def result_status(status: str, message: str) -> int:
    """Exit status of a printed result: 2 (and the reason on stderr) if its solve failed."""
    if status in FAILED_STATUSES:
        print(f"freepiston: error: {status}: {message}", file=sys.stderr)
        return 2
    return 0


def option_quantity(args: argparse.Namespace, name: str, unit: str) -> float | None:
    """Option ``--name`` in SI (None when not given), read by the one quantity parser
    (:func:`freepiston.units.parse_quantity`: a plain number is in ``unit``)."""
    from ..units import parse_quantity

    text = getattr(args, name)
    return None if text is None else parse_quantity(text, unit, "--" + name.replace("_", "-"))


# --- printed results: one ``name  value unit`` line per quantity ------------------------
# the unit a result key's suffix names, as printed: (suffix, unit shown, factor from SI)
DISPLAY_UNITS = (("_per_s", "1/s", 1.0), ("_hz", "Hz", 1.0), ("_deg", "deg", 1.0),
                 ("_w", "W", 1.0), ("_pa", "kPa", 1e-3), ("_kg", "g", 1e3), ("_k", "K", 1.0),
                 ("_m", "mm", 1e3), ("_s", "s", 1.0))
# labels that the key does not spell out
# the loss figures every solver's text output gives on their own lines (docs/physics.md)
LOSS_KEYS = ("heat_shuttle_w", "heat_appendix_gap_w", "heat_body_seal_w",
             "power_seal_leakage_w", "power_seal_drag_w", "heat_wall_expansion_w",
             "heat_wall_compression_w", "power_hysteresis_gas_spring_w",
             "power_hysteresis_bounce_w")
# the exchangers' gas-side wall temperatures, shown with their drop from the source (sink)
# where the file gives the wall (a zero drop: the wall held at its temperature)
WALL_KEYS = ("temperature_heater_wall_k", "temperature_drop_heater_wall_k",
             "temperature_cooler_wall_k", "temperature_drop_cooler_wall_k")
LABELS = {"T_wh_k": "heater gas temperature", "T_wk_k": "cooler gas temperature",
          "floquet_max_abs": "largest multiplier", "heat_conduction_w": "heat in by conduction",
          "heat_shuttle_w": "heat in by shuttle", "heat_appendix_gap_w": "heat in by appendix gap",
          "power_seal_leakage_w": "seal leakage loss", "power_seal_drag_w": "seal drag loss",
          "heat_body_seal_w": "enthalpy past displacer",
          "temperature_heater_wall_k": "heater wall temperature",
          "temperature_drop_heater_wall_k": "source to heater wall",
          "temperature_cooler_wall_k": "cooler wall temperature",
          "temperature_drop_cooler_wall_k": "cooler wall to sink",
          "heat_wall_expansion_w": "expansion wall heat",
          "heat_wall_compression_w": "compression wall heat",
          "power_hysteresis_gas_spring_w": "gas spring hysteresis",
          "power_hysteresis_bounce_w": "bounce hysteresis"}


def quantity_line(label: str, value: object, unit: str = "") -> str:
    """``  label                  value unit``: the one style of a printed quantity, in
    the columns of the operating targets' lines (``-`` for a value not available)."""
    if value is None:
        text = "-"
    elif isinstance(value, bool | str):
        text = str(value)
    else:
        text = f"{value:.6g}"
    return f"  {label:<24} {text} {unit}".rstrip()


def result_line(data: dict, key: str) -> str:
    """The line of result key ``key`` (SI, unit from its suffix) in display units."""
    value = data.get(key)
    for suffix, unit, factor in DISPLAY_UNITS:
        if key.endswith(suffix):
            label = LABELS.get(key, key[:-len(suffix)].replace("_", " "))
            shown = value * factor if isinstance(value, int | float) and \
                not isinstance(value, bool) else value
            return quantity_line(label, shown, unit)
    return quantity_line(LABELS.get(key, key.replace("_", " ")), value)


def print_result(data: dict, keys: tuple[str, ...] | list[str]) -> None:
    """The lines of ``keys`` of a result's JSON, one quantity each (a loss of
    :data:`LOSS_KEYS` only where the engine has it: a zero is a loss not modelled)."""
    for key in keys:
        if key in LOSS_KEYS and data.get(key) == 0.0:
            continue
        if key in WALL_KEYS and not data.get(_wall_drop_key(key)):
            continue
        print(result_line(data, key))


def _wall_drop_key(key: str) -> str:
    """The drop key of a wall key of :data:`WALL_KEYS` (itself for a drop key)."""
    return key if "_drop_" in key else key.replace("temperature_", "temperature_drop_")


# --- physics presets of the nodal model ------------------------------------------------
# each preset: the nodal options it sets (docs/nodal.md, "Physics presets")
PHYSICS_PRESETS: dict[str, dict[str, object]] = {
    "full": {},
    "matched": {"physics": "matched"},
    "ideal": {"thermal": "isothermal", "friction_scale": 0.0, "inertance_scale": 1e-2,
              "conduction": False},
    "adiabatic": {"thermal": "ideal", "friction_scale": 0.0, "inertance_scale": 1e-2,
                  "conduction": False},
}
PHYSICS_HELP = ("full (the nodal model); matched (the linearized model's assumptions: ideal "
                "exchangers, adiabatic or --thermal isothermal spaces, lumped pressure-drop "
                "law, ideal centering); ideal (the Schmidt assumptions: isothermal cells, no "
                "flow friction, no static conduction, flow inertance / 100); adiabatic (the "
                "ideal-adiabatic assumptions: exchanger gas at the wall temperatures, "
                "adiabatic spaces, no flow friction, no conduction, inertance / 100); "
                "default full")


def add_physics_arguments(parser: argparse.ArgumentParser, choices=tuple(PHYSICS_PRESETS)
                          ) -> None:
    """``--physics PRESET`` and ``--no-friction`` of the nodal solver commands."""
    parser.add_argument("--physics", default="full", choices=list(choices), help=PHYSICS_HELP)
    parser.add_argument("--no-friction", action="store_true",
                        help="no flow friction (friction_scale = 0), with any --physics")


def physics_settings(args: argparse.Namespace, known: tuple[str, ...]) -> dict[str, object]:
    """The option values of ``--physics`` and ``--no-friction``, for a solver whose options
    are ``known``; ``--thermal`` given with a preset that fixes it is refused."""
    from ..errors import EngineInputError

    settings = dict(PHYSICS_PRESETS[args.physics])
    thermal = getattr(args, "thermal", None)
    if thermal is not None and "thermal" in settings:
        raise EngineInputError("--thermal", thermal, f"not with --physics {args.physics}, "
                               f"which sets thermal = {settings['thermal']}")
    if args.no_friction:
        settings["friction_scale"] = 0.0
    missing = [name for name in settings if name not in known]
    if missing:
        raise EngineInputError("--physics", args.physics, "not available for this solver "
                               f"(it has no {', '.join(missing)} option)")
    return settings


def si_unit(path: str) -> str:
    """The SI unit of the engine field at dotted ``path`` as printed (empty when none)."""
    from ..engine.fields import field_of

    f = field_of(path)
    return "" if f is None or f.unit in (None, "dimensionless") else f.unit

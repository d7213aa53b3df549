"""Physical plausibility of an engine: the ranges a real engine's values lie in.

:func:`freepiston.engine.loading.check_physics` refuses engines that cannot exist
(a rod wider than its displacer); this module refuses engines that could be written
down but are no Stirling engine anyone could build (a 1e30 Pa charge, a 1e-30 kg
piston, a regenerator wire as thick as its housing), and warns about values that
are possible but unusual. Every bound is in the tables below, the one place they
live; ``docs/engine-file.md`` lists them (generated from :func:`markdown_table`).

An out-of-range value raises :class:`~freepiston.errors.EngineInputError` naming the
field, the value and the range; an unusual one emits an
:class:`~freepiston.errors.EngineWarning` (the CLI prints it as one line).
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable
from dataclasses import dataclass

from ..errors import EngineInputError, EngineWarning
from .model import Engine


@dataclass(frozen=True)
class Range:
    """The values of one field a real engine can have (``limits``) and usually has
    (``usual``), in SI ``unit``; ``value(engine)`` is None where the field is unused."""

    field: str
    unit: str
    value: Callable[[Engine], float | None]
    limits: tuple[float, float]
    usual: tuple[float, float]


def _free_casing_mass(e: Engine) -> float | None:
    return None if e.casing.fixed else e.casing.mass


RANGES = (
    Range("gas.mean_pressure", "Pa", lambda e: e.gas.mean_pressure, (1e3, 1e8), (1e5, 3e7)),
    Range("piston.mass", "kg", lambda e: e.piston.mass, (1e-4, 1e5), (1e-2, 1e3)),
    Range("displacer.mass", "kg", lambda e: e.displacer.mass, (1e-4, 1e5), (1e-3, 1e3)),
    Range("casing.mass", "kg", _free_casing_mass, (1e-3, 1e7), (0.1, 1e5)),
    Range("heater.wall_temperature", "K", lambda e: e.heater.wall_temperature, (50.0, 3000.0),
          (350.0, 1400.0)),
    Range("cooler.wall_temperature", "K", lambda e: e.cooler.wall_temperature, (10.0, 1500.0),
          (200.0, 450.0)),
    Range("heater.fluid_inlet_temperature", "K", lambda e: e.heater.fluid_inlet_temperature,
          (50.0, 3000.0), (350.0, 1800.0)),
    Range("cooler.fluid_inlet_temperature", "K", lambda e: e.cooler.fluid_inlet_temperature,
          (10.0, 1500.0), (200.0, 450.0)),
    Range("gas_spring.temperature", "K", lambda e: e.gas_spring.temperature, (10.0, 3000.0),
          (200.0, 600.0)),
    Range("bounce_space.temperature", "K", lambda e: e.bounce_space.temperature, (10.0, 3000.0),
          (200.0, 600.0)),
    Range("regenerator.wire_diameter", "m", lambda e: e.regenerator.wire_diameter,
          (1e-7, 1e-2), (5e-6, 1e-3)),
    Range("piston.diameter", "m", lambda e: _diameter(e.piston.area), (1e-3, 3.0), (5e-3, 1.0)),
    Range("displacer.diameter", "m", lambda e: _diameter(e.displacer.area), (1e-3, 3.0),
          (5e-3, 1.0)),
    Range("piston.stroke_limit", "m", lambda e: e.piston.stroke_limit, (1e-5, 1.0), (1e-3, 0.2)),
    Range("displacer.stroke_limit", "m", lambda e: e.displacer.stroke_limit, (1e-5, 1.0),
          (1e-3, 0.2)),
    Range("seals.piston_gap", "m", lambda e: e.seals.piston_gap, (1e-7, 1e-3), (2e-6, 1e-4)),
    Range("seals.rod_gap", "m", lambda e: e.seals.rod_gap, (1e-7, 1e-3), (2e-6, 1e-4)),
    Range("seals.body_gap", "m", lambda e: e.seals.body_gap, (1e-7, 1e-3), (2e-6, 1e-4)),
    Range("displacer_gap.width", "m", lambda e: e.displacer_gap.width, (1e-6, 0.02),
          (5e-5, 3e-3)),
    *(Range(f"{hx}.wall_thickness", "m", lambda e, hx=hx: _wall(e, hx, "thickness"),
            (1e-6, 0.05), (1e-4, 5e-3)) for hx in ("heater", "cooler")),
    *(Range(f"{hx}.external_film_coefficient", "W/(m^2*K)",
            lambda e, hx=hx: _wall(e, hx, "film_coefficient"), (0.1, 1e7), (5.0, 1e5))
      for hx in ("heater", "cooler")),
)

# geometry consistent with itself (checked by _geometry; the exchangers' passages
# against their free-flow area in freepiston.engine.loading)
MATRIX_WIRES_ACROSS = 10.0  # least housing diameter in wire diameters (else no matrix)
MATRIX_LAYERS = 2.0  # least matrix length in wire diameters (one screen: two wires thick)
NATURAL_FREQUENCY_USUAL = (1.0, 2000.0)  # Hz, the piston on its gas springs
SEAL_GAP_FRACTION = 0.01  # largest seal gap over its diameter (a clearance seal, not a duct)
SEAL_LENGTH_GAPS = 100.0  # least seal length in gaps (the developed laminar gap flow)
GAP_WIDTH_FRACTION = 0.1  # largest displacer gap over the displacer diameter (an annulus)


def _wall(e: Engine, exchanger: str, name: str) -> float | None:
    """A field of an exchanger's source-side wall (None without one)."""
    wall = getattr(e, exchanger).wall
    return None if wall is None else getattr(wall, name)


def _diameter(area: float) -> float:
    return math.sqrt(4.0 * area / math.pi)


def _shown(value: float, unit: str) -> str:
    return f"{value:.6g} {unit}"


def check_plausibility(e: Engine) -> None:
    """Refuse values no real engine has; warn about unusual ones (module docstring)."""
    for r in RANGES:
        value = r.value(e)
        if value is None:
            continue
        low, high = r.limits
        if not low <= value <= high:
            raise EngineInputError(r.field, _shown(value, r.unit),
                                   f"a real engine has {low:g} to {high:g} {r.unit}")
        low, high = r.usual
        if not low <= value <= high:
            warnings.warn(EngineWarning(
                f"{r.field} = {_shown(value, r.unit)} is unusual for a Stirling engine "
                f"(usually {low:g} to {high:g} {r.unit})"), stacklevel=3)
    _geometry(e)
    _seals(e)
    _displacer_gap(e)
    if e.drive is None:  # a crank-driven engine's bodies are nominal
        _frequency(e)


def _geometry(e: Engine) -> None:
    reg = e.regenerator
    housing = _diameter(reg.housing_area)
    for name, value in (("wire_diameter", reg.wire_diameter),
                        ("hydraulic diameter", reg.hydraulic_diameter)):
        if MATRIX_WIRES_ACROSS * value > housing:
            field = "regenerator.wire_diameter" if name == "wire_diameter" else (
                "regenerator.wire_diameter/porosity")
            raise EngineInputError(
                field, _shown(value, "m"), f"the matrix {name} must be below 1/"
                f"{MATRIX_WIRES_ACROSS:g} of the housing diameter {housing:.6g} m")
    if MATRIX_LAYERS * reg.wire_diameter > reg.length:
        raise EngineInputError("regenerator.wire_diameter", _shown(reg.wire_diameter, "m"),
                               f"a matrix of length {reg.length:.6g} m needs wires below "
                               f"{reg.length / MATRIX_LAYERS:.6g} m")
    for name, hx in (("heater", e.heater), ("cooler", e.cooler)):
        if hx.inner_diameter > hx.length:
            warnings.warn(EngineWarning(
                f"{name}: passages of bore {hx.inner_diameter:.6g} m longer than their length "
                f"{hx.length:.6g} m are unusual (the friction and heat-transfer correlations "
                "assume long passages)"), stacklevel=4)


def _seals(e: Engine) -> None:
    """A seal's gap small against its diameter (refused), its length long against the gap
    (warned: the Poiseuille law assumes the developed flow of a long gap)."""
    s = e.seals
    for name, gap, length, diameter in (
            ("piston", s.piston_gap, s.piston_length, _diameter(e.piston.area)),
            ("rod", s.rod_gap, s.rod_length, _diameter(e.displacer.rod_area)),
            ("body", s.body_gap, s.body_length, _diameter(e.displacer.area))):
        if gap is None:
            continue
        if not gap < SEAL_GAP_FRACTION * diameter:
            raise EngineInputError(f"seals.{name}_gap", _shown(gap, "m"),
                                   f"a clearance seal of diameter {diameter:.6g} m needs a gap "
                                   f"below {SEAL_GAP_FRACTION * diameter:.6g} m "
                                   f"({SEAL_GAP_FRACTION:g} of the diameter)")
        if length < SEAL_LENGTH_GAPS * gap:
            warnings.warn(EngineWarning(
                f"seals.{name}_length = {_shown(length, 'm')} is short for its gap "
                f"{_shown(gap, 'm')} (usually over {SEAL_LENGTH_GAPS:g} gaps: the leakage "
                "law assumes the developed flow of a long gap)"), stacklevel=4)


def _displacer_gap(e: Engine) -> None:
    """The displacer gap narrow against the displacer (refused otherwise)."""
    width, d = e.displacer_gap.width, _diameter(e.displacer.area)
    if width is not None and not width < GAP_WIDTH_FRACTION * d:
        raise EngineInputError("displacer_gap.width", _shown(width, "m"),
                               f"an annular gap around a displacer of diameter {d:.6g} m needs "
                               f"a width below {GAP_WIDTH_FRACTION * d:.6g} m "
                               f"({GAP_WIDTH_FRACTION:g} of the diameter)")


def _frequency(e: Engine) -> None:
    from ..physics.derived import piston_natural_frequency

    f = piston_natural_frequency(e)
    low, high = NATURAL_FREQUENCY_USUAL
    if not low <= f <= high:
        warnings.warn(EngineWarning(
            f"the piston's natural frequency on its gas springs is {f:.4g} Hz, unusual for a "
            f"Stirling engine (usually {low:g} to {high:g} Hz): check masses, areas, volumes "
            "and the charge pressure"), stacklevel=4)


def markdown_table() -> str:
    """The ranges as Markdown (for ``docs/engine-file.md``)."""
    lines = ["| field | refused outside | warned outside |", "|---|---|---|"]
    lines += [f"| `{r.field}` | {r.limits[0]:g} to {r.limits[1]:g} {r.unit} | "
              f"{r.usual[0]:g} to {r.usual[1]:g} {r.unit} |" for r in RANGES]
    return "\n".join(lines)

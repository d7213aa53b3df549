"""Wall heat transfer in the gas spaces: expansion and compression spaces, gas spring and
bounce space (docs/physics.md, "Wall heat transfer in the gas spaces").

The gas of a space of volume ``V`` exchanges heat with its wall (area ``A_w``, hydraulic
diameter ``D_h = 4 V / A_w``, temperature ``T_w``) by Kornhauser and Smith's complex
Nusselt number: with ``T`` the gas's bulk temperature, the heat flow into the gas is

    Q = (k A_w / D_h) [Nu_r (T_w - T) - (Nu_i / w) dT/dt],   Nu_r = Nu_i = 0.56 Pe_w^0.69,

``Pe_w = w D_h^2 / (4 alpha)`` (:func:`~freepiston.physics.laws.oscillating_film`). For a
closed space compressed sinusoidally the law gives the complex polytropic index

    n* = 1 + (gamma - 1) / (1 - i eps),   eps = (gamma - 1) T k A_w Nu / (D_h p V w),

adiabatic (``gamma``) as ``Nu -> 0``, isothermal (1) as ``Nu -> inf``; ``Re n*`` sets the
stiffness and ``Im n*`` the hysteresis loss ``pi p |V_1|^2 Im(n*) / V`` per cycle.

The geometry comes from the engine file: each space a cylinder of its face's diameter
(displacer for the expansion space, piston for the compression and bounce spaces, rod
for the gas spring) and length ``V / A``, its whole inner surface (side and both ends) the
wall, unless the file gives ``wall_area`` or ``hydraulic_diameter``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..engine.model import Engine, GasVolume
from . import laws
from .gas import gas_properties

SPACES = ("expansion", "compression", "gas_spring", "bounce")


@dataclass(frozen=True)
class SpaceWall:
    """One gas space's wall: ``area`` (m^2), ``hydraulic_diameter`` (m), ``temperature``
    (K) and the space's mean ``volume`` (m^3)."""

    area: float
    hydraulic_diameter: float
    temperature: float
    volume: float


def wall_geometry(volume: float, face_area: float, wall_area: float | None,
                  hydraulic_diameter: float | None) -> tuple[float, float]:
    """``(A_w, D_h)``: the file's values where given (the other from ``D_h = 4 V / A_w``),
    else those of a cylinder of the face's diameter and length ``V / A`` (side and ends)."""
    if wall_area is None and hydraulic_diameter is None:
        diameter = math.sqrt(4.0 * face_area / math.pi)
        wall_area = math.pi * diameter * volume / face_area + 2.0 * face_area
    if wall_area is None:
        wall_area = 4.0 * volume / hydraulic_diameter
    if hydraulic_diameter is None:
        hydraulic_diameter = 4.0 * volume / wall_area
    return wall_area, hydraulic_diameter


def spring_has_wall_heat(volume: GasVolume) -> bool:
    """Whether the wall heat transfer replaces a gas spring's or bounce space's losses: an
    adiabatic volume without a given ``hysteresis_damping`` (the given damping is the
    override; an isothermal or polytropic law already states the heat exchange)."""
    return (volume.model == "adiabatic" and volume.hysteresis_damping is None
            and volume.mean_volume > 0.0)


def space_walls(engine: Engine) -> dict[str, SpaceWall | None]:
    """The wall of each gas space of :data:`SPACES` (None where the wall heat transfer does
    not apply: a spring with the file's own law or damping, the springs of a crank engine).
    The expansion space's wall is at the heater's temperature, the others at the cooler's,
    the springs' at their ``temperature``."""
    walls: dict[str, SpaceWall | None] = {}
    rows = (("expansion", engine.expansion_space, engine.displacer.area,
             engine.hot_temperature),
            ("compression", engine.compression_space, engine.piston.area,
             engine.cold_temperature))
    for name, space, face, temp in rows:
        vol = space.mid_stroke_volume
        area, d_h = wall_geometry(vol, face, space.wall_area, space.hydraulic_diameter)
        walls[name] = SpaceWall(area, d_h, temp, vol)
    for name, spring, face in (("gas_spring", engine.gas_spring, engine.displacer.rod_area),
                               ("bounce", engine.bounce_space, engine.piston.area)):
        if engine.drive is not None or not spring_has_wall_heat(spring) or face <= 0.0:
            walls[name] = None
            continue
        vol = spring.mean_volume
        area, d_h = wall_geometry(vol, face, spring.wall_area, spring.hydraulic_diameter)
        walls[name] = SpaceWall(area, d_h, spring.temperature, vol)
    return walls


def film(engine: Engine, wall: SpaceWall, omega: float, pressure: float | None = None) -> float:
    """``k A_w Nu_r / D_h`` (W/K) of a space's gas at its wall temperature and the mean
    pressure (or ``pressure``), at angular frequency ``omega``."""
    gas = gas_properties(engine.gas.species)
    p = engine.gas.mean_pressure if pressure is None else pressure
    k = float(gas.conductivity(wall.temperature, p))
    rho = float(gas.density(p, wall.temperature))
    return float(laws.oscillating_film(k, rho, gas.cp, omega, wall.area, wall.hydraulic_diameter,
                                       laws.OSCILLATING_NUSSELT_COEFFICIENT,
                                       laws.OSCILLATING_NUSSELT_EXPONENT))


def peclet(engine: Engine, wall: SpaceWall, omega: float) -> float:
    """``Pe_w = w D_h^2 / (4 alpha)`` of a space at its wall temperature and mean pressure."""
    gas = gas_properties(engine.gas.species)
    p = engine.gas.mean_pressure
    k = float(gas.conductivity(wall.temperature, p))
    rho = float(gas.density(p, wall.temperature))
    return omega * wall.hydraulic_diameter**2 * rho * gas.cp / (4.0 * k)


def space_epsilon(gamma: float, pressure: float, wall: SpaceWall, film_real: float,
                  omega: float) -> complex:
    """``eps = (gamma - 1) T H (1 + i) / (p V w)`` with ``H = k A_w Nu_r / D_h`` (the film,
    ``Nu_i = Nu_r``): the wall's heat capacity rate against the gas's compression work."""
    return (gamma - 1.0) * wall.temperature * film_real * (1.0 + 1j) / (pressure * wall.volume
                                                                       * omega)


def hysteresis_power(pressure: float, volume: float, index: complex, volume_amplitude: float,
                     omega: float) -> float:
    """Mean power (W) a sinusoidal volume swing of ``volume_amplitude`` (m^3) loses to the
    wall: ``w p |V_1|^2 Im(n*) / (2 V)``."""
    return 0.5 * omega * pressure * volume_amplitude**2 * index.imag / volume


def spring_describing(engine: Engine, wall: SpaceWall, omega: float,
                      pressure: float | None = None) -> complex:
    """The complex index ``n*`` of a gas spring or bounce space at ``omega``."""
    gas = gas_properties(engine.gas.species)
    p = engine.gas.mean_pressure if pressure is None else pressure
    h = film(engine, wall, omega, p)
    return laws.complex_index(gas.gamma, space_epsilon(gas.gamma, p, wall, h, omega))

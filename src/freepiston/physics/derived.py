"""Derived quantities of an engine, for ``freepiston show`` and reports.

The natural-frequency estimate treats the power piston as a mass on the
bounce-space spring plus the working-gas spring of the Schmidt model (piston
alone moving, displacer at rest): ``k = n p A_p^2 / V_b + p A_p^2 / (T_k S0)``
with ``S0 = sum V_i/T_i``; ``f = sqrt((k + k_mech) / M_p) / 2 pi``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..engine.kinematic import crank_motion, smallest_volumes
from ..engine.model import Engine, GasVolume
from .correlations import engine_passages, pressure_drop_coefficients
from .gas import gas_properties
from .schmidt import charge_mass, schmidt_cycle


@dataclass(frozen=True)
class Quantity:
    """A labelled value in SI with its unit, for tables and JSON."""

    key: str
    label: str
    value: float
    unit: str


def volume_index(engine: Engine, volume: GasVolume) -> float:
    """Exponent n of ``p V^n = const`` for a gas spring or bounce space."""
    if volume.model == "adiabatic":
        return gas_properties(engine.gas.species).gamma
    if volume.model == "isothermal":
        return 1.0
    return float(volume.polytropic_index)


def piston_natural_frequency(engine: Engine) -> float:
    """Undamped natural frequency of the piston on its gas springs (Hz), see module doc."""
    p, ap = engine.gas.mean_pressure, engine.piston.area
    bounce = volume_index(engine, engine.bounce_space) * p * ap**2 / engine.bounce_space.mean_volume
    working = p * ap**2 / (engine.cold_temperature * engine.reduced_volume())
    k = bounce + working + engine.piston.spring_stiffness
    return math.sqrt(k / engine.piston.mass) / (2.0 * math.pi)


def displacer_natural_frequency(engine: Engine) -> float:
    """Natural frequency of the displacer on its gas spring and mechanical spring (Hz)."""
    gs = engine.gas_spring
    k = (volume_index(engine, gs) * engine.gas.mean_pressure * engine.displacer.rod_area**2
         / gs.mean_volume + engine.displacer.spring_stiffness)
    return math.sqrt(k / engine.displacer.mass) / (2.0 * math.pi)


@dataclass(frozen=True)
class OperatingPoint:
    """The stated stroke at which ``show`` evaluates the Schmidt estimate."""

    piston_amplitude: float
    displacer_amplitude: float
    phase: float  # rad, displacer leading
    frequency: float  # Hz

    @classmethod
    def default(cls, engine: Engine) -> OperatingPoint:
        """A crank-driven engine's own motion; else 60 % of each stroke limit, 60 degrees,
        the piston's natural frequency."""
        if engine.drive is not None:
            m = crank_motion(engine)
            return cls(m.piston_amplitude, m.displacer_amplitude, m.phase, m.frequency)
        return cls(0.6 * engine.piston.stroke_limit, 0.6 * engine.displacer.stroke_limit,
                   math.radians(60.0), piston_natural_frequency(engine))


def body_quantities(engine: Engine, point: OperatingPoint) -> list[Quantity]:
    """Areas and the volumes the stated motion sweeps and leaves; a free-piston engine's
    largest sweeps (to the stops) too. A crank-driven engine's areas are those of square
    cylinders (``freepiston.engine.kinematic``)."""
    q, e = Quantity, engine
    crank = e.drive is not None
    smallest = smallest_volumes(e, point.piston_amplitude, point.displacer_amplitude,
                                point.phase)
    out = [
        q("piston_area", "power piston area" + (" (square cylinder)" if crank else ""),
          e.piston.area, "m^2"),
        q("displacer_area", ("expansion-side" if crank else "displacer") + " area"
          + (" (square cylinder)" if crank else ""), e.displacer.area, "m^2"),
        q("piston_swept_volume", "piston swept volume of the stated motion (2 A_p X_p)",
          2.0 * e.piston.area * point.piston_amplitude, "m^3"),
        q("displacer_swept_volume", "expansion swept volume of the stated motion (2 A_d X_d)",
          2.0 * e.displacer.area * point.displacer_amplitude, "m^3"),
        q("expansion_mid_stroke_volume", "expansion space at mid-stroke",
          e.expansion_space.mid_stroke_volume, "m^3"),
        q("compression_mid_stroke_volume", "compression space at mid-stroke",
          e.compression_space.mid_stroke_volume, "m^3"),
        q("expansion_smallest_volume", "expansion space, smallest over the stated motion",
          smallest["expansion space"], "m^3"),
        q("compression_smallest_volume", "compression space, smallest over the stated motion",
          smallest["compression space"], "m^3"),
    ]
    if not crank:
        out[2:2] = [q("rod_area", "displacer rod area", e.displacer.rod_area, "m^2")]
        out += [q("piston_largest_swept_volume", "piston swept volume to the stops "
                  "(2 A_p x stroke limit)", e.piston_swept_volume, "m^3"),
                q("displacer_largest_swept_volume", "displacer swept volume to the stops "
                  "(2 A_d x stroke limit)", e.displacer_swept_volume, "m^3")]
    return out


def derived_quantities(engine: Engine, point: OperatingPoint) -> list[Quantity]:
    """Swept and dead volumes, hydraulic diameters, charge, ratios and the Schmidt estimate."""
    q = Quantity
    heater, regen, cooler = engine_passages(engine)
    psi_lm, psi_tr = pressure_drop_coefficients(engine)
    out = [
        *body_quantities(engine, point),
        q("heater_volume", "heater gas volume", engine.heater.volume, "m^3"),
        q("regenerator_volume", "regenerator void volume", engine.regenerator.volume, "m^3"),
        q("cooler_volume", "cooler gas volume", engine.cooler.volume, "m^3"),
        q("dead_volume", "dead volume (heater + regenerator + cooler)", engine.dead_volume, "m^3"),
        q("heater_hydraulic_diameter", "heater hydraulic diameter", heater.hydraulic_diameter, "m"),
        q("regenerator_hydraulic_diameter", "regenerator hydraulic diameter",
          regen.hydraulic_diameter, "m"),
        q("cooler_hydraulic_diameter", "cooler hydraulic diameter", cooler.hydraulic_diameter, "m"),
        q("heater_tube_count", "heater tube count (equivalent)", engine.heater.tube_count, ""),
        q("cooler_tube_count", "cooler tube count (equivalent)", engine.cooler.tube_count, ""),
        q("regenerator_matrix_mass", "regenerator matrix mass", engine.regenerator.matrix_mass,
          "kg"),
        q("charge_mass", "working-gas charge", charge_mass(engine), "kg"),
        q("temperature_ratio", "temperature ratio T_h / T_k", engine.temperature_ratio, ""),
        q("regenerator_temperature", "regenerator mean gas temperature (log mean)",
          engine.regenerator_temperature, "K"),
        q("psi_lm", "pressure drop Psi_lm (laminar)", psi_lm, "Pa*s/m^3"),
        q("psi_tr", "pressure drop Psi_tr (turbulent)", psi_tr, "Pa*s^2/m^6"),
    ]
    if engine.drive is None:  # a crank-driven engine's masses and springs are nominal
        out += [q("piston_natural_frequency", "piston natural frequency on gas springs",
                  piston_natural_frequency(engine), "Hz"),
                q("displacer_natural_frequency", "displacer natural frequency on its springs",
                  displacer_natural_frequency(engine), "Hz")]
    return out + schmidt_quantities(engine, point)


def schmidt_quantities(engine: Engine, point: OperatingPoint) -> list[Quantity]:
    """The Schmidt estimate at the stated stroke, with the stroke it was evaluated at."""
    q = Quantity
    cycle = schmidt_cycle(engine, point.piston_amplitude, point.displacer_amplitude,
                          point.phase, point.frequency)
    return [
        q("schmidt_piston_amplitude", "Schmidt: piston amplitude", point.piston_amplitude, "m"),
        q("schmidt_displacer_amplitude", "Schmidt: displacer amplitude",
          point.displacer_amplitude, "m"),
        q("schmidt_phase", "Schmidt: phase, displacer leading", math.degrees(point.phase), "deg"),
        q("schmidt_frequency", "Schmidt: frequency", point.frequency, "Hz"),
        q("schmidt_pressure_amplitude", "Schmidt: pressure amplitude", cycle.pressure_amplitude,
          "Pa"),
        q("schmidt_cycle_mean_pressure", "Schmidt: cycle-mean pressure", cycle.pressure_mean,
          "Pa"),
        q("schmidt_expansion_work", "Schmidt: expansion work per cycle", cycle.expansion_work, "J"),
        q("schmidt_compression_work", "Schmidt: compression work per cycle",
          cycle.compression_work, "J"),
        q("schmidt_net_work", "Schmidt: net work per cycle", cycle.net_work, "J"),
        q("schmidt_indicated_power", "Schmidt: indicated power", cycle.indicated_power, "W"),
        q("schmidt_efficiency", "Schmidt: efficiency (net / expansion work: Carnot's)",
          cycle.net_work / cycle.expansion_work, ""),
    ]

"""The validated engine description, in SI units, with derived geometry.

Every solver takes an :class:`Engine`. It is built from a TOML file by
:func:`freepiston.engine.load_engine`, which converts units and validates; the
dataclasses here hold plain floats in SI units (m, kg, s, K, Pa, ohm, ...).

Sign conventions (see ``docs/conventions.md``): displacements are measured from
mid-stroke, relative to the casing (``y_p = x_p - x_c``, ``y_d = x_d - x_c``), and
the volumes move as

* expansion (hot) space   ``V_e  = V_e0 + A_d y_d``
* compression (cold) space ``V_c  = V_c0 + A_p y_p - (A_d - A_r) y_d``
* displacer gas spring    ``V_gs = V_gs0 - A_r y_d``
* bounce space            ``V_b  = V_b0 - A_p y_p``
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Literal

GasSpecies = Literal["helium", "hydrogen", "nitrogen", "air"]
VolumeModel = Literal["adiabatic", "isothermal", "polytropic"]
MatrixType = Literal["woven_screen", "random_fiber", "tubes"]


def circle_area(diameter: float) -> float:
    """Area of a circle of the given diameter."""
    return math.pi * diameter**2 / 4.0


@dataclass(frozen=True)
class Gas:
    """Working gas and its charge.

    ``mean_pressure`` is the pressure of the working gas with both pistons at
    mid-stroke and every space at its nominal temperature; gas spring and bounce
    space are charged to the same pressure. ``charge_mass`` is derived from it.
    """

    species: GasSpecies
    mean_pressure: float
    real_gas: bool = False


@dataclass(frozen=True)
class Body:
    """A moving body (power piston or displacer).

    ``area`` is the face area, ``rod_area`` the rod's section (displacer only; the
    rod works in the gas spring). ``stroke_limit`` is the clearance to the stops:
    the largest displacement from mid-stroke, relative to the casing, before a
    collision (an amplitude, half the largest stroke).
    """

    mass: float
    area: float
    rod_area: float
    spring_stiffness: float
    damping: float
    stroke_limit: float


@dataclass(frozen=True)
class Casing:
    """The engine casing: fixed to ground, or a mass on a spring-damper mount."""

    fixed: bool
    mass: float
    mount_stiffness: float
    mount_damping: float


@dataclass(frozen=True)
class WorkingSpace:
    """Expansion or compression space: its volume with both bodies at mid-stroke (not the
    clearance volume, the smallest, which depends on the motion). ``wall_area`` and
    ``hydraulic_diameter`` override the wall the wall heat transfer derives from the bore
    and the volume (None: derived; docs/physics.md, "Wall heat transfer in the gas
    spaces")."""

    mid_stroke_volume: float
    wall_area: float | None = None
    hydraulic_diameter: float | None = None


DriveKind = Literal["alpha", "beta", "gamma"]


@dataclass(frozen=True)
class CrankDrive:
    """The prescribed motion of a crank-driven engine, as its ``[kinematic]`` table gives it.

    ``displacer_swept_volume`` is swept in the expansion space (by the displacer of a beta
    or gamma engine, by the expansion piston of an alpha), ``piston_swept_volume`` by the
    power (alpha: compression) piston; the clearance volumes are the smallest volumes of
    the spaces. The expansion side leads the piston by ``phase_deg`` (degrees, as entered).
    ``freepiston.engine.kinematic`` derives areas, amplitudes and mid-stroke volumes.
    """

    kind: DriveKind
    frequency: float
    phase_deg: float
    displacer_swept_volume: float
    piston_swept_volume: float
    expansion_clearance_volume: float
    compression_clearance_volume: float

    @property
    def phase(self) -> float:
        """Phase of the expansion side ahead of the piston, rad."""
        return math.radians(self.phase_deg)


@dataclass(frozen=True)
class ExchangerWall:
    """The path from the source (heater) or sink (cooler) to the gas-side tube wall
    (docs/physics.md, "Heater and cooler walls"): conduction through the tube wall of
    ``thickness`` and ``material`` (None: no wall resistance) in series with an outside film
    of ``film_coefficient`` (W/(m^2 K), on the tubes' outer surface) or a given
    ``external_conductance`` (W/K, the whole exchanger); neither: the source at the tubes'
    outer surface."""

    thickness: float | None = None
    material: MatrixMaterial | None = None
    film_coefficient: float | None = None
    external_conductance: float | None = None


@dataclass(frozen=True)
class HeatExchanger:
    """Heater or cooler: a bundle of parallel tubes.

    The gas-side wall is either held at ``wall_temperature``, or heated (cooled) by an
    external fluid entering at ``fluid_inlet_temperature`` with heat-capacity rate
    ``fluid_heat_capacity_rate``; in that case ``wall_temperature`` is the
    nominal value used to size the charge. With ``wall`` (an :class:`ExchangerWall`),
    ``wall_temperature`` is the source's (sink's) temperature behind the tube wall and
    outside film, and the gas-side wall temperature follows from the heat flux.
    """

    tube_count: float
    inner_diameter: float
    length: float
    wall_temperature: float
    fluid_inlet_temperature: float | None = None
    fluid_heat_capacity_rate: float | None = None
    turbulent_friction_factor: float = 0.03
    wall: ExchangerWall | None = None

    @property
    def free_flow_area(self) -> float:
        return self.tube_count * circle_area(self.inner_diameter)

    @property
    def hydraulic_diameter(self) -> float:
        return self.inner_diameter

    @property
    def volume(self) -> float:
        return self.free_flow_area * self.length

    @property
    def wetted_area(self) -> float:
        return self.tube_count * math.pi * self.inner_diameter * self.length

    @property
    def has_external_fluid(self) -> bool:
        return self.fluid_heat_capacity_rate is not None


@dataclass(frozen=True)
class MatrixMaterial:
    """A solid of the regenerator matrix or of the walls.

    Conductivity ``k(T) = conductivity + conductivity_slope (T - 300 K)`` (the law is
    :func:`freepiston.physics.laws.linear_conductivity`).
    """

    name: str
    density: float
    specific_heat: float
    conductivity: float  # W/(m K) at 300 K
    conductivity_slope: float = 0.0  # W/(m K^2)


@dataclass(frozen=True)
class Conduction:
    """Static conduction paths from the hot to the cold end (docs/physics.md).

    ``matrix_factor`` scales the parallel-slab conductivity ``(1 - porosity) k_s`` of the
    regenerator matrix (1: the upper bound; 0: no matrix conduction). A wall is present when
    its thickness is given: the regenerator housing (its conduction length is the
    regenerator's), and the cylinder and displacer walls over ``wall_length``. An engine
    file without a ``[conduction]`` table has no path (the default here); in the table the
    matrix conducts unless ``matrix_factor = 0``.
    """

    matrix_factor: float = 0.0
    housing_wall_thickness: float | None = None
    housing_material: MatrixMaterial | None = None
    cylinder_wall_thickness: float | None = None
    displacer_wall_thickness: float | None = None
    wall_length: float | None = None
    wall_material: MatrixMaterial | None = None


@dataclass(frozen=True)
class Regenerator:
    """Regenerator: a housing filled with a porous matrix.

    For screens and fibres the hydraulic diameter is
    ``d_h = d_w * porosity / (1 - porosity)`` (4 x void volume / wetted area).
    """

    housing_area: float
    length: float
    matrix: MatrixType
    wire_diameter: float
    porosity: float
    material: MatrixMaterial

    @property
    def free_flow_area(self) -> float:
        return self.porosity * self.housing_area

    @property
    def volume(self) -> float:
        """Void (gas) volume."""
        return self.porosity * self.housing_area * self.length

    @property
    def hydraulic_diameter(self) -> float:
        return self.wire_diameter * self.porosity / (1.0 - self.porosity)

    @property
    def wetted_area(self) -> float:
        return 4.0 * self.volume / self.hydraulic_diameter

    @property
    def matrix_mass(self) -> float:
        return (1.0 - self.porosity) * self.housing_area * self.length * self.material.density

    @property
    def matrix_heat_capacity(self) -> float:
        return self.matrix_mass * self.material.specific_heat


@dataclass(frozen=True)
class Seals:
    """Clearance seals of the bodies: radial gap and axial length of each (docs/physics.md).

    A seal is present when its gap is given: ``piston`` (compression space - bounce space,
    at the piston diameter), ``rod`` (compression space - gas spring, at the displacer rod
    diameter), ``body`` (expansion space - compression space past the displacer body, at the
    displacer diameter; without it an open displacer gap, see
    :func:`freepiston.physics.seals.body_seal_geometry`). ``eccentricity`` is the bodies'
    offset over the gap, ``e = 0`` (concentric) to ``< 1``: it scales the leakage by
    ``1 + 1.5 e^2`` and the drag by ``1/sqrt(1 - e^2)``. An engine file without a
    ``[seals]`` table has no seal (the default here).
    """

    piston_gap: float | None = None
    piston_length: float | None = None
    rod_gap: float | None = None
    rod_length: float | None = None
    body_gap: float | None = None
    body_length: float | None = None
    eccentricity: float = 0.0

    @property
    def present(self) -> bool:
        return self.piston_gap is not None or self.rod_gap is not None


@dataclass(frozen=True)
class DisplacerGap:
    """The annular gap between the displacer and its cylinder over the hot-to-cold length
    (docs/physics.md, "The displacer gap"): radial ``width`` and ``length``; present when the
    width is given (shuttle and appendix-gap losses). None without a ``[displacer_gap]``
    table (the default here)."""

    width: float | None = None
    length: float | None = None
    sealed: bool = True  # False: open at its cold end, a leak past the displacer body


@dataclass(frozen=True)
class GasVolume:
    """Gas spring or bounce space.

    ``model`` is the pressure-volume law, ``p V^n = const`` with ``n = gamma``
    (adiabatic), ``1`` (isothermal) or ``polytropic_index``.
    ``hysteresis_damping`` is the equivalent viscous damping (N s/m) of the
    hysteresis loss, acting on the relative velocity of the body; given, it overrides the
    wall heat transfer (None: not given, the loss follows from the wall's complex Nusselt
    number in an adiabatic volume; docs/physics.md, "Wall heat transfer in the gas
    spaces"). ``wall_area`` and ``hydraulic_diameter`` override the wall derived from the
    face and the volume. ``leak_time_constant`` (s) characterizes a centering port or seal
    leak to the working gas that equalizes the mean pressures; ``None`` means sealed.
    """

    mean_volume: float
    model: VolumeModel
    polytropic_index: float | None
    hysteresis_damping: float | None
    temperature: float
    leak_time_constant: float | None = None
    wall_area: float | None = None
    hydraulic_diameter: float | None = None

    @property
    def damping(self) -> float:
        """The given ``hysteresis_damping`` (N s/m), 0 where not given."""
        return 0.0 if self.hysteresis_damping is None else self.hysteresis_damping


@dataclass(frozen=True)
class PressureDrop:
    """Lumped pressure-drop law ``dp = Psi_lm V' + Psi_tr V'|V'|`` (seed 000 Eq. 9).

    ``None`` means: compute from the exchanger geometry.
    """

    laminar: float | None = None
    turbulent: float | None = None


@dataclass(frozen=True)
class DashpotLoad:
    """Load force ``F = -S y|y|^(nS-1) - D v|v|^(nD-1)`` on the power piston."""

    damping: float
    damping_exponent: float = 1.0
    stiffness: float = 0.0
    stiffness_exponent: float = 1.0
    kind: Literal["dashpot"] = "dashpot"


@dataclass(frozen=True)
class AlternatorLoad:
    """Linear alternator: EMF ``K v``, coil ``R_c``, ``L_c``, optional series
    tuning capacitor ``C`` and resistive load ``R``. Force on the piston ``-K i``.
    """

    emf_constant: float
    coil_resistance: float
    coil_inductance: float
    resistance: float
    tuning_capacitance: float | None = None
    kind: Literal["alternator"] = "alternator"


Load = DashpotLoad | AlternatorLoad


@dataclass(frozen=True)
class SolverSettings:
    """Numerical settings shared by the solvers (each documents its own use)."""

    heater_cells: int = 1
    cooler_cells: int = 1
    regenerator_cells: int = 4
    rtol: float = 1e-7
    atol: float = 1e-10
    max_cycles: int = 400
    steady_tolerance: float = 1e-4
    initial_displacement: float = 1e-4

    @property
    def cells(self) -> tuple[int, int, int]:
        """The nodal grid: heater, regenerator and cooler cells."""
        return self.heater_cells, self.regenerator_cells, self.cooler_cells

    @property
    def grid(self) -> str:
        """The nodal grid as the command line's ``--cells`` writes it, ``H/R/K``."""
        return "/".join(map(str, self.cells))


@dataclass(frozen=True)
class Engine:
    """A single-cylinder beta free-piston Stirling engine, in SI units; with ``drive``, a
    crank-driven alpha, beta or gamma engine in the same geometry (its bodies' masses, buffer
    spaces and load are nominal, see ``freepiston.engine.kinematic``)."""

    name: str
    gas: Gas
    piston: Body
    displacer: Body
    casing: Casing
    expansion_space: WorkingSpace
    compression_space: WorkingSpace
    heater: HeatExchanger
    regenerator: Regenerator
    cooler: HeatExchanger
    gas_spring: GasVolume
    bounce_space: GasVolume
    pressure_drop: PressureDrop
    load: Load
    solver: SolverSettings = field(default_factory=SolverSettings)
    conduction: Conduction = field(default_factory=Conduction)  # none without the table
    seals: Seals = field(default_factory=Seals)  # none without the table
    displacer_gap: DisplacerGap = field(default_factory=DisplacerGap)  # none without the table
    description: str = ""
    drive: CrankDrive | None = None  # a crank-driven engine: its motion is prescribed

    # --- temperatures -------------------------------------------------------
    @property
    def hot_temperature(self) -> float:
        """Nominal heater wall (= hot gas) temperature, K."""
        return self.heater.wall_temperature

    @property
    def cold_temperature(self) -> float:
        """Nominal cooler wall (= cold gas) temperature, K."""
        return self.cooler.wall_temperature

    @property
    def temperature_ratio(self) -> float:
        return self.hot_temperature / self.cold_temperature

    @property
    def regenerator_temperature(self) -> float:
        """Effective regenerator gas temperature for a linear profile (log mean)."""
        th, tk = self.hot_temperature, self.cold_temperature
        return (th - tk) / math.log(th / tk)

    # --- volumes ------------------------------------------------------------
    @property
    def piston_swept_volume(self) -> float:
        """Volume swept by the power piston over its largest stroke (2 x limit)."""
        return 2.0 * self.piston.area * self.piston.stroke_limit

    @property
    def displacer_swept_volume(self) -> float:
        """Volume swept in the expansion space over the displacer's largest stroke."""
        return 2.0 * self.displacer.area * self.displacer.stroke_limit

    @property
    def dead_volume(self) -> float:
        """Heater + regenerator (void) + cooler gas volume."""
        return self.heater.volume + self.regenerator.volume + self.cooler.volume

    @property
    def working_gas_volume(self) -> float:
        """Total working-gas volume with both pistons at mid-stroke."""
        return (
            self.expansion_space.mid_stroke_volume
            + self.compression_space.mid_stroke_volume
            + self.dead_volume
        )

    def reduced_volume(self) -> float:
        """``sum V_i / T_i`` of the working gas at mid-stroke (m^3/K)."""
        return (
            self.expansion_space.mid_stroke_volume / self.hot_temperature
            + self.heater.volume / self.hot_temperature
            + self.regenerator.volume / self.regenerator_temperature
            + self.cooler.volume / self.cold_temperature
            + self.compression_space.mid_stroke_volume / self.cold_temperature
        )

    # --- mass ratios (seed 000 Eq. 4) -----------------------------------------
    @property
    def mu_pc(self) -> float:
        """Piston/casing mass ratio (0 for a fixed casing)."""
        return 0.0 if self.casing.fixed else self.piston.mass / self.casing.mass

    @property
    def mu_dc(self) -> float:
        """Displacer/casing mass ratio (0 for a fixed casing)."""
        return 0.0 if self.casing.fixed else self.displacer.mass / self.casing.mass

    def with_changes(self, **sections: object) -> Engine:
        """A copy with whole sections replaced (``engine.with_changes(load=...)``)."""
        return replace(self, **sections)

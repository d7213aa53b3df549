"""Assembly of the nodal model: cells, flows, thermal nodes and mechanics as flat arrays.

:func:`build_model` turns an :class:`~freepiston.engine.model.Engine` and
:class:`NodalOptions` into a :class:`NodalModel`: the parameter arrays the compiled
right-hand side reads (:mod:`freepiston.nodal.layout`), the initial state, the
nominal magnitude of every state (for the error control) and names for output.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields

import numpy as np

from ..engine.kinematic import Motion, check_motion, crank_motion, require_free_bodies
from ..engine.model import AlternatorLoad, Engine, GasVolume, HeatExchanger
from ..errors import EngineInputError, FreepistonError
from ..physics import correlations, laws
from ..physics.conduction import conduction_paths, kirchhoff_profile
from ..physics.correlations import (
    Passage,
    engine_passages,
    lumped_pressure_drop,
    passage_temperatures,
)
from ..physics.exchanger_walls import wall_conductance
from ..physics.gaps import gap_coefficients
from ..physics.gas import GasProperties, gas_properties
from ..physics.laws import log_mean
from ..physics.schmidt import charge_mass
from ..physics.seals import body_seal_geometry, seal_paths
from ..physics.walls import space_walls
from . import layout as lay

MODES = {"free": lay.MODE_FREE, "driven": lay.MODE_DRIVEN,
         "driven_pressure": lay.MODE_DRIVEN_PRESSURE, "kinematic": lay.MODE_KINEMATIC}
THERMAL_MODELS = ("normal", "isothermal", "adiabatic", "ideal")
FACE_TEMPERATURES = ("upwind", "limited")
PHYSICS = ("full", "matched")
MATCHED_THERMAL = ("ideal", "isothermal")
CENTERING = ("none", "ideal")
BODY_STATES = ("y_p", "v_p", "y_d", "v_d", "x_c", "v_c")  # layout.M_* order
PORT_WIDTH_FRACTION = 0.1  # default centering-port half-width, fraction of the stroke limit


@dataclass(frozen=True)
class NodalOptions:
    """Options of a nodal simulation (SI units: Hz, m, rad, Pa; ``None`` means: from the engine
    file or the default stated in docs/nodal.md).

    ``mode``: ``free`` (self-starting), ``driven`` (piston locked, displacer
    ``y_d = X_d sin wt``), ``driven_pressure`` (piston locked, gas-spring pressure
    oscillating by ``drive_pressure``), ``kinematic`` (``y_d = X_d sin wt``,
    ``y_p = X_p sin(wt - phi)``); ``frequency``, the amplitudes and ``phase`` (rad) default
    to a crank-driven engine's own motion, else to half the stroke limits, 60 degrees and
    the natural-frequency estimate (:func:`prescribed_motion`). ``thermal``: ``normal``,
    ``isothermal`` (every cell held at its nominal temperature: the Schmidt limit) or
    ``adiabatic`` (no wall
    heat transfer). ``face_temperature``: the temperature each flow carries out of its
    upstream cell: ``upwind`` (the cell's own, first order: the seed's switching) or
    ``limited`` (linear inside the upstream exchanger cell, minmod-limited). The
    ``*_scale`` factors multiply friction, inertance and film
    coefficients (1 = the correlations). ``thermal="ideal"``: exchanger and regenerator gas
    held at its nominal temperature, working spaces adiabatic.

    ``physics``: ``full`` (the model above) or ``matched`` (the linearized model's
    assumptions: ``thermal`` ``ideal`` (default) or ``isothermal``, the lumped
    ``Psi_lm``, ``Psi_tr`` law with fixed coefficients, centering ports; docs/nodal.md).
    ``leak_time_constant`` (s) overrides both volumes' ``leak_time_constant`` (``inf``:
    sealed; ``None``: the engine file). ``centering``: ``ideal`` re-sets the charge of
    sealed gas spring and bounce space after every cycle so that the bodies oscillate
    about their centres (the linearized model's equal mean pressures, without a port's
    loss); ``none``; ``None``: ``ideal`` in matched physics with a free body and sealed
    springs, else ``none`` (docs/nodal.md, section 3). ``port_width`` (m):
    half-width of the centering port's opening window; ``None``: ``PORT_WIDTH_FRACTION``
    of the body's stroke limit; ``0``: a plain leak, open at every position.
    ``inertance_scale`` multiplies every flow inertance (1: the passages' own).
    ``method``: the integrator, ``dopri5`` (explicit Dormand-Prince, the default) or
    ``rosenbrock`` (the L-stable ROS34PW2 W-method, for loose tolerances; docs/nodal.md
    section 5).
    ``conduction``: static conduction from the hot to the cold end through the regenerator
    matrix and housing (along the matrix nodes) and the cylinder and displacer walls
    (``engine.conduction``; docs/physics.md, "Static conduction"); ``None``: on in full physics, off
    in matched physics (the linearized model's dynamics have none).
    ``seals``: laminar leakage through the piston and rod clearance seals of
    ``engine.seals`` (docs/physics.md, "Clearance seals"): the gas spring and bounce
    space exchange gas with the compression space (their masses become states), and the
    seal flows set the bodies' mean positions (docs/nodal.md, "Clearance seals");
    ``seal_drag``: the seals' Couette drag, added to the bodies' damping. ``shuttle``,
    ``appendix_gap``: the heat the displacer gap of ``engine.displacer_gap`` carries from the
    hot to the cold end (docs/physics.md, "The displacer gap"), integrated beside the gas.
    ``exchanger_walls``: the heater's and cooler's tube walls and outside films between the
    source (sink) and the gas-side wall (``engine.heater.wall``, ``engine.cooler.wall``;
    docs/physics.md, "Heater and cooler walls"), quasi-steady, in series with the gas-side
    film; off: the gas-side wall at the source's temperature. ``body_seal``: the laminar
    leak past the displacer body from the expansion to the compression space
    (:func:`freepiston.physics.seals.body_seal_geometry`; docs/nodal.md, "Displacer body
    seal").
    ``wall_heat_transfer``: the heat the gas of the expansion and compression spaces, gas
    spring and bounce space exchanges with its wall by the complex Nusselt number
    (docs/physics.md, "Wall heat transfer in the gas spaces"; the springs' entropy factors
    become states; only with ``thermal`` normal).
    ``None`` (each): on in full physics where the file gives the geometry, off in matched
    physics.
    ``extrapolate``: jump the regenerator matrix temperatures to the end of their slow
    geometric approach once it is established (runs reach the periodic state in far
    fewer cycles; the state itself is not moved; docs/nodal.md section 5). Only in runs
    that stop at the steady state: with ``stop_at_steady=False`` the transient is plain.
    """

    mode: str = "free"
    max_cycles: int | None = None
    frequency: float | None = None
    piston_amplitude: float | None = None
    displacer_amplitude: float | None = None
    phase: float | None = None
    drive_pressure: float = 0.0
    heater_cells: int | None = None
    regenerator_cells: int | None = None
    cooler_cells: int | None = None
    thermal: str = "normal"
    face_temperature: str = "limited"
    friction_scale: float = 1.0
    inertance_scale: float = 1.0
    heat_transfer_scale: float = 1.0
    rtol: float | None = None
    atol: float | None = None
    steady_tolerance: float | None = None
    initial_displacement: float | None = None
    min_cycles: int = 4
    stop_at_steady: bool = True
    record_cycles: int = 2
    samples_per_cycle: int = 360
    virial_coefficient: float | None = None  # m^3/kg, real-gas option without CoolProp
    physics: str = "full"
    leak_time_constant: float | None = None
    port_width: float | None = None
    method: str = "dopri5"
    centering: str | None = None
    extrapolate: bool = True
    conduction: bool | None = None
    seals: bool | None = None
    seal_drag: bool | None = None
    shuttle: bool | None = None
    appendix_gap: bool | None = None
    exchanger_walls: bool | None = None
    body_seal: bool | None = None
    wall_heat_transfer: bool | None = None

    def to_dict(self) -> dict:
        return {f.name: getattr(self, f.name) for f in fields(self)}


@dataclass
class NodalModel:
    """The assembled model: parameter arrays, initial state, scales and names."""

    engine: Engine
    options: NodalOptions
    gas: GasProperties
    scal: np.ndarray
    cell: np.ndarray
    ip: np.ndarray
    y0: np.ndarray
    scale: np.ndarray
    state_names: list[str]
    cell_names: list[str]
    charge_mass: float
    frequency_estimate: float
    settings: dict = field(default_factory=dict)

    @property
    def n_cells(self) -> int:
        return int(self.ip[lay.I_N])

    @property
    def mode_is_prescribed(self) -> bool:
        return self.options.mode != "free"

    @property
    def n_physical(self) -> int:
        """Number of physical states (the state vector a one-period map acts on)."""
        return int(self.ip[lay.I_NPHYS])

    @property
    def method_code(self) -> int:
        """The integrator's code for :func:`freepiston.nodal.integrators.advance`."""
        return lay.METHODS[self.options.method]

    def offset(self, name: str) -> int:
        return int(self.ip[{"mass": lay.I_OM, "energy": lay.I_OU, "flow": lay.I_OF,
                            "matrix": lay.I_OT, "mech": lay.I_OMECH, "alt": lay.I_OALT,
                            "springs": lay.I_OSPR, "acc": lay.I_OACC}[name]])

    def body_index(self, name: str) -> int:
        """Index in the state of ``y_p``, ``v_p`` (piston), ``y_d``, ``v_d`` (displacer),
        ``x_c`` or ``v_c`` (casing): positions and velocities relative to the casing."""
        return self.offset("mech") + BODY_STATES.index(name)

    @property
    def accumulators(self) -> slice:
        """The cycle integrals (``layout.ACC_NAMES``) within the state, after the physical
        states."""
        return slice(self.offset("acc"), self.offset("acc") + lay.NACC)

    def accumulator_index(self, name: str) -> int:
        """Index in the state of the cycle integral ``name`` (one of ``layout.ACC_NAMES``)."""
        return self.offset("acc") + lay.ACC_NAMES.index(name)

    @property
    def prescribed_omega(self) -> float:
        """Angular frequency (rad/s) of the prescribed motions (driven and kinematic modes)."""
        return float(self.scal[lay.S_OMEGA])

    def gas_mass_states(self) -> list[int]:
        """Indices of every gas mass whose sum is conserved: the cells, and gas spring and
        bounce space when leaks make them states."""
        om, osp = self.offset("mass"), self.offset("springs")
        return (list(range(om, om + self.n_cells))
                + list(range(osp, osp + int(self.ip[lay.I_NSPR]))))

    def active_states(self) -> np.ndarray:
        """Indices of the physical states that evolve, sorted: states with an identically zero
        derivative (the energies and matrix temperatures of an isothermal model, the casing
        of a fixed engine, the circuit of a dashpot load or its absent parts, the entropy
        factor of a spring without a wall) left out."""
        ip, scal = self.ip, self.scal
        n, nr = self.n_cells, int(ip[lay.I_NR])
        om, ou, of, ot = (self.offset(k) for k in ("mass", "energy", "flow", "matrix"))
        oa = self.offset("alt")
        idx = list(range(om, om + n)) + list(range(of, of + n - 1))
        if scal[lay.S_THERMAL] != lay.THERMAL_ISOTHERMAL:
            idx += list(range(ou, ou + n)) + list(range(ot, ot + nr))
        idx += [self.body_index(k) for k in ("y_p", "v_p", "y_d", "v_d")]
        if scal[lay.S_CASING_FREE] > 0.0:
            idx += [self.body_index("x_c"), self.body_index("v_c")]
        if scal[lay.S_LOAD_KIND] == lay.LOAD_ALTERNATOR:
            if scal[lay.S_ALT_LC] > 0.0:
                idx.append(oa)
            if scal[lay.S_ALT_INVC] > 0.0:
                idx.append(oa + 1)
        idx += self.gas_mass_states()[n:]
        oss = int(ip[lay.I_OSPS])  # the entropy factor of a spring with a wall
        idx += [oss + k for k, area in enumerate((lay.S_WGS_A, lay.S_WB_A))
                if int(ip[lay.I_NSPS]) and scal[area] > 0.0]
        return np.array(sorted(idx), dtype=np.int64)

    @property
    def recentres(self) -> bool:
        """True if the spring charges are re-set after every cycle (ideal centering)."""
        return self.settings.get("centering") == "ideal"

    @property
    def centres(self) -> bool:
        """True if something moves the mean positions cycle by cycle (ports or ideal
        centering), so that they belong to the steady-state metrics."""
        return self.leaks or self.recentres

    @property
    def leaks(self) -> bool:
        """True if gas spring and bounce space exchange gas with the working gas (mass states)."""
        return int(self.ip[lay.I_NSPR]) > 0

    def total_mass(self, y: np.ndarray) -> float:
        """Gas mass of working gas, gas spring and bounce space (conserved with leaks)."""
        total = float(np.sum(y[: self.n_cells]))
        if self.leaks:
            osp = self.offset("springs")
            total += float(np.sum(y[osp:osp + lay.NSPR]))
        return total

    def tolerances(self) -> tuple[float, np.ndarray]:
        """``(rtol, atol vector)``: ``atol`` applies to states scaled by their nominal size."""
        solver = self.engine.solver
        rtol = self.options.rtol if self.options.rtol is not None else solver.rtol
        atol = self.options.atol if self.options.atol is not None else solver.atol
        return rtol, atol * self.scale


def _cells(engine: Engine, opt: NodalOptions, name: str) -> int:
    value = getattr(opt, name)
    return getattr(engine.solver, name) if value is None else value


def _check_options(engine: Engine, opt: NodalOptions) -> None:
    if opt.mode not in MODES:
        raise EngineInputError("mode", opt.mode, f"allowed: {', '.join(MODES)}")
    if opt.thermal not in THERMAL_MODELS:
        raise EngineInputError("thermal", opt.thermal, f"allowed: {', '.join(THERMAL_MODELS)}")
    if opt.physics not in PHYSICS:
        raise EngineInputError("physics", opt.physics, f"allowed: {', '.join(PHYSICS)}")
    if opt.physics == "matched" and effective_thermal(opt) not in MATCHED_THERMAL:
        raise EngineInputError("thermal", opt.thermal, "allowed with physics = matched: "
                               "normal (= ideal), ideal, isothermal")
    for name in ("leak_time_constant", "port_width"):
        value = getattr(opt, name)
        if value is not None and not (value >= 0.0 and (value > 0.0 or name == "port_width")):
            raise EngineInputError(name, value, "allowed: a number > 0 (s; inf = sealed)"
                                   if name == "leak_time_constant" else "allowed: >= 0 (m)")
    if opt.centering is not None and opt.centering not in CENTERING:
        raise EngineInputError("centering", opt.centering, f"allowed: {', '.join(CENTERING)}")
    if opt.method not in lay.METHODS:
        raise EngineInputError("method", opt.method, f"allowed: {', '.join(lay.METHODS)}")
    if opt.face_temperature not in FACE_TEMPERATURES:
        raise EngineInputError("face_temperature", opt.face_temperature,
                               f"allowed: {', '.join(FACE_TEMPERATURES)}")
    if opt.max_cycles is not None and opt.max_cycles < 1:
        raise EngineInputError("cycles", opt.max_cycles, "allowed: an integer >= 1")
    for name in ("heater_cells", "regenerator_cells", "cooler_cells"):
        value = _cells(engine, opt, name)
        if int(value) != value or value < 1:
            raise EngineInputError(f"solver.{name}", value, "allowed: an integer >= 1")
    for name in ("frequency", "piston_amplitude", "displacer_amplitude"):
        value = getattr(opt, name)
        if value is not None and not (math.isfinite(value) and value >= 0.0):
            raise EngineInputError(name, value, "allowed: a finite number >= 0")
    if opt.frequency is not None and opt.frequency == 0.0:
        raise EngineInputError("frequency", opt.frequency, "allowed: a number > 0 (Hz)")
    for name in ("friction_scale", "heat_transfer_scale"):
        if not getattr(opt, name) >= 0.0:
            raise EngineInputError(name, getattr(opt, name), "allowed: a number >= 0")
    if not inertance_scale(opt) > 0.0:
        raise EngineInputError("inertance_scale", opt.inertance_scale, "allowed: a number > 0")
    if opt.samples_per_cycle < 16 or opt.record_cycles < 1:
        raise EngineInputError("samples_per_cycle", opt.samples_per_cycle,
                               "allowed: >= 16 samples and >= 1 recorded cycle")
    if opt.mode != "kinematic":
        require_free_bodies(engine, f"mode {opt.mode!r}")


def inertance_scale(opt: NodalOptions) -> float:
    """Factor on the flow inertances (1: the passages' own, as in both physics)."""
    return float(opt.inertance_scale)


def effective_centering(engine: Engine, opt: NodalOptions, leaks: bool) -> str:
    """``ideal`` or ``none``: the option, else ``ideal`` for matched physics with a free body
    and sealed springs. Ideal centering needs sealed springs (a leak has its own)."""
    free_body = opt.mode in ("free", "driven_pressure")
    if opt.centering is None:
        return "ideal" if opt.physics == "matched" and free_body and not leaks else "none"
    if opt.centering == "ideal" and (leaks or not free_body):
        raise EngineInputError("centering", opt.centering, "allowed only in the free and "
                               "driven_pressure modes with sealed springs (no "
                               "leak_time_constant, no seals: their flows centre the bodies)")
    return opt.centering


def effective_thermal(opt: NodalOptions) -> str:
    """The cell thermal model: ``thermal``, with ``normal`` read as ``ideal`` in matched physics."""
    if opt.physics == "matched" and opt.thermal == "normal":
        return "ideal"
    return opt.thermal


def polytropic_index(volume: GasVolume, gas: GasProperties) -> float:
    """Exponent ``n`` of ``p V^n = const`` for a gas spring or the bounce space."""
    if volume.model == "adiabatic":
        return gas.gamma
    if volume.model == "isothermal":
        return 1.0
    if volume.polytropic_index is None:
        raise EngineInputError("polytropic_index", None, "a number for model = polytropic")
    return float(volume.polytropic_index)


def virial_coefficient(engine: Engine, opt: NodalOptions) -> float:
    """Second virial coefficient ``B`` (m^3/kg) of ``p = rho R T (1 + B rho)``; 0 for ideal gas.

    From CoolProp's compressibility at the mean pressure, averaged over ``T_h`` and
    ``T_k`` (constant ``B`` keeps ``u = c_v T``), unless given in the options.
    """
    if not engine.gas.real_gas:
        return 0.0
    if opt.virial_coefficient is not None:
        return float(opt.virial_coefficient)
    from ..physics.gas import compressibility

    gas = gas_properties(engine.gas.species)
    p = engine.gas.mean_pressure
    values = []
    for temp in (engine.hot_temperature, engine.cold_temperature):
        try:
            z = compressibility(engine.gas.species, p, temp)
        except ImportError as exc:
            raise FreepistonError(
                "gas.real_gas = true needs CoolProp, which is not installed "
                "(pip install 'freepiston[realgas]'), or set gas.real_gas = false"
            ) from exc
        rho = p / (z * gas.gas_constant * temp)
        values.append((z - 1.0) / rho)
    return float(np.mean(values))


def cell_temperatures(engine: Engine, nh: int, nr: int, nk: int) -> np.ndarray:
    """Nominal cell temperatures: T_h hot side, regenerator cells at the log mean of their
    share of a linear profile (so that ``sum V/T`` equals the Schmidt reduced volume)."""
    th, tk = engine.hot_temperature, engine.cold_temperature
    edges = np.linspace(th, tk, nr + 1)
    regen = [log_mean(edges[i], edges[i + 1]) for i in range(nr)]
    return np.array([th] * (1 + nh) + regen + [tk] * (nk + 1))


def _fill_passage(cell: np.ndarray, cols: range, passage: Passage,
                  mults: tuple[float, float, float], ht_mult: float) -> None:
    """Geometry, half-cell friction and inertance of the cells of one passage."""
    n = len(cols)
    lam_mult, tur_mult, i_mult = mults
    a, d = passage.free_flow_area, passage.hydraulic_diameter
    half = 0.5 * passage.length / n
    for i in cols:
        cell[lay.C_V0, i] = passage.volume / n
        cell[lay.C_AW, i] = passage.wetted_area / n
        cell[lay.C_AFLOW, i] = a
        cell[lay.C_DH, i] = d
        cell[lay.C_FLAM, i] = lam_mult * passage.c_lam * half / (2.0 * d * d * a)
        cell[lay.C_FTUR, i] = tur_mult * passage.c_tr * half / (2.0 * d * a * a)
        cell[lay.C_HALF_I, i] = i_mult * half / a
        cell[lay.C_HTMULT, i] = ht_mult
        if passage.kind == "tubes":
            cell[lay.C_HT, i] = lay.HT_TUBE
        else:
            cell[lay.C_HT, i] = lay.HT_MATRIX
            nu_a, nu_b = correlations.MATRIX_NUSSELT[passage.kind]
            cell[lay.C_NUA, i] = nu_a
            cell[lay.C_NUB, i] = passage.porosity**nu_b


def friction_multipliers(engine: Engine, opt: NodalOptions) -> tuple[float, float]:
    """Scale of laminar and turbulent terms: 1, or given lumped Psi over the geometric one."""
    per = lumped_pressure_drop(engine)
    lam, tur = (sum(v[k] for v in per.values()) for k in (0, 1))
    given = engine.pressure_drop
    lam_mult = given.laminar / lam if given.laminar is not None else 1.0
    tur_mult = given.turbulent / tur if given.turbulent is not None else 1.0
    return lam_mult * opt.friction_scale, tur_mult * opt.friction_scale


def _exchanger_wall(cell: np.ndarray, cols: range, hx: HeatExchanger, walls: bool) -> None:
    """Wall model of an exchanger's cells; with ``walls``, each cell's share (by length) of
    the source-to-wall conductance (:func:`freepiston.physics.exchanger_walls.wall_conductance`;
    0 where the file holds the wall)."""
    g = wall_conductance(hx) if walls else math.inf
    for i in cols:
        cell[lay.C_TWALL, i] = hx.wall_temperature
        cell[lay.C_WALL, i] = lay.WALL_FLUID if hx.has_external_fluid else lay.WALL_FIXED
        cell[lay.C_GWALL, i] = 0.0 if math.isinf(g) else g / len(cols)


def build_cells(engine: Engine, opt: NodalOptions, nh: int, nr: int, nk: int) -> np.ndarray:
    """Per-cell parameters (rows ``C_*``) from the exchanger geometry and correlations."""
    n = nh + nr + nk + 2
    cell = np.zeros((lay.NCELL_ROWS, n))
    passages = engine_passages(engine)
    lam, tur = friction_multipliers(engine, opt)
    mults = (lam, tur, inertance_scale(opt))
    thermal = effective_thermal(opt)
    ht = 0.0 if thermal == "adiabatic" else opt.heat_transfer_scale
    hot, mid, cold = range(1, 1 + nh), range(1 + nh, 1 + nh + nr), range(1 + nh + nr, n - 1)
    gas = gas_properties(engine.gas.species)
    for cols, passage, temp in zip((hot, mid, cold), passages, passage_temperatures(engine),
                                   strict=True):
        _fill_passage(cell, cols, passage, mults, ht)
        if opt.physics == "matched":  # fixed coefficients: the lumped law of seed 000 Eq. (9)
            cell[lay.C_FMU, cols] = float(gas.viscosity(temp))
            cell[lay.C_FRHO, cols] = float(gas.density(engine.gas.mean_pressure, temp))
    walls = loss_on(engine, opt, "exchanger_walls") and thermal == "normal"
    _exchanger_wall(cell, hot, engine.heater, walls)
    _exchanger_wall(cell, cold, engine.cooler, walls)
    for k, i in enumerate(mid):
        cell[lay.C_WALL, i] = lay.WALL_MATRIX
        cell[lay.C_MATIDX, i] = k
        cell[lay.C_CM, i] = engine.regenerator.matrix_heat_capacity / nr
    ap, ad, ar = engine.piston.area, engine.displacer.area, engine.displacer.rod_area
    cell[lay.C_V0, 0], cell[lay.C_DVD, 0] = engine.expansion_space.mid_stroke_volume, ad
    cell[lay.C_V0, n - 1] = engine.compression_space.mid_stroke_volume
    cell[lay.C_DVP, n - 1], cell[lay.C_DVD, n - 1] = ap, -(ad - ar)
    cell[lay.C_TNOM] = cell_temperatures(engine, nh, nr, nk)
    cell[lay.C_RECON, 1:n - 1] = 1.0 if opt.face_temperature == "limited" else 0.0
    if thermal == "isothermal":
        cell[lay.C_ISO] = 1.0
    elif thermal == "ideal":
        cell[lay.C_ISO, 1:n - 1] = 1.0
    if thermal in ("isothermal", "ideal"):  # ideal regenerator: faces at the linear profile
        th, tk = engine.hot_temperature, engine.cold_temperature
        cell[lay.C_TFACE, 1:n - 2] = ([th] * nh + list(np.linspace(th, tk, nr + 1)[1:-1])
                                      + [tk] * nk)
        cell[lay.C_RECON, 1:n - 1] = 0.0
    if loss_on(engine, opt, "wall_heat_transfer"):
        _space_walls(cell, engine, opt.heat_transfer_scale)
    acc = [lay.A_QE] + [lay.A_QH] * nh + [lay.A_QR] * nr + [lay.A_QK] * nk + [lay.A_QC]
    cell[lay.C_ACC] = acc
    if conduction_on(opt):
        cell[lay.C_GAX, nh:nh + nr + 1] = axial_conductances(engine, nr)
    return cell


def _space_walls(cell: np.ndarray, engine: Engine, scale: float) -> None:
    """The expansion and compression spaces' walls (``HT_SPACE``): area, hydraulic diameter,
    temperature (physics/walls.py); ``scale`` multiplies their film as the exchangers'."""
    walls = space_walls(engine)
    for i, name in ((0, "expansion"), (cell.shape[1] - 1, "compression")):
        wall = walls[name]
        cell[lay.C_HT, i], cell[lay.C_WALL, i] = lay.HT_SPACE, lay.WALL_FIXED
        cell[lay.C_AW, i], cell[lay.C_DH, i] = wall.area, wall.hydraulic_diameter
        cell[lay.C_TWALL, i], cell[lay.C_HTMULT, i] = wall.temperature, scale


def _wall_scalars(scal: np.ndarray, engine: Engine, opt: NodalOptions, freq: float) -> bool:
    """The correlation's frequency (the prescribed motion's, or in a free engine the
    estimate of its piston's natural frequency: one model for every solver) and
    coefficients, the gas spring's and bounce space's walls; True if either has one (their
    entropy factors become states)."""
    scal[lay.S_WALL_OMEGA] = 2.0 * math.pi * freq
    scal[lay.S_WALL_NU_C] = laws.OSCILLATING_NUSSELT_COEFFICIENT
    scal[lay.S_WALL_NU_E] = laws.OSCILLATING_NUSSELT_EXPONENT
    if not loss_on(engine, opt, "wall_heat_transfer"):
        return False
    walls = space_walls(engine)
    for name, slots in (("gas_spring", (lay.S_WGS_A, lay.S_WGS_D, lay.S_WGS_T)),
                        ("bounce", (lay.S_WB_A, lay.S_WB_D, lay.S_WB_T))):
        wall = walls[name]
        if wall is not None:
            scal[list(slots)] = (opt.heat_transfer_scale * wall.area, wall.hydraulic_diameter,
                                 wall.temperature)
    return bool(scal[lay.S_WGS_A] > 0.0 or scal[lay.S_WB_A] > 0.0)


def conduction_on(opt: NodalOptions) -> bool:
    """Whether the static conduction paths are in (default: full physics)."""
    return opt.physics == "full" if opt.conduction is None else bool(opt.conduction)


def loss_on(engine: Engine, opt: NodalOptions, name: str) -> bool:
    """Whether a loss of the seals (``name``: ``seals``, ``seal_drag``), of the displacer
    gap (``shuttle``, ``appendix_gap``), the leak past the displacer body (``body_seal``),
    the exchangers' walls (``exchanger_walls``) or the gas spaces' wall heat transfer
    (``wall_heat_transfer``: with the normal thermal model only) is in: the option, else
    full physics; never without its geometry in the engine file."""
    value = getattr(opt, name)
    present = (effective_thermal(opt) == "normal" if name == "wall_heat_transfer"
               else loss_present(engine, name))
    return present and (opt.physics == "full" if value is None else bool(value))


def loss_present(engine: Engine, name: str) -> bool:
    """Whether the engine file gives the geometry of loss ``name`` (:func:`loss_on`)."""
    if name == "body_seal":
        return body_seal_geometry(engine) is not None
    if name == "exchanger_walls":
        return engine.heater.wall is not None or engine.cooler.wall is not None
    if name.startswith("seal"):
        return engine.seals.present
    return engine.displacer_gap.width is not None


def axial_conductances(engine: Engine, nr: int) -> np.ndarray:
    """Matrix conductances (W/K) of the ``nr + 1`` links hot wall - matrix nodes - cold wall.

    The end links are open (zero): the matrix touches the heater and cooler at points and
    exchanges heat with the gas over a fin length of a fraction of a millimetre, so a link
    from a wall at ``T_h`` to the first node over half a cell would carry a heat that grows
    with the cell count without limit (docs/nodal.md, section 10). Between nodes, whole
    cells, the conductivity taken at the temperatures of the exact steady profile of a rod
    of the matrix material between the wall temperatures (Kirchhoff's transform:
    ``theta = int k dT`` is linear along the rod), so that a matrix on that profile
    conducts exactly ``(A/L) int k dT`` through every link. The housing bypasses the gas
    (:attr:`~freepiston.physics.conduction.ConductionPaths.bypass`).
    """
    th, tk = engine.hot_temperature, engine.cold_temperature
    regen = engine.regenerator
    x = np.concatenate(([0.0], (np.arange(nr) + 0.5) / nr, [1.0]))  # node positions / L
    temps = kirchhoff_profile(regen.material, th, tk, x)
    t_link = 0.5 * (temps[:-1] + temps[1:])
    k_matrix = laws.linear_conductivity(regen.material.conductivity,
                                        regen.material.conductivity_slope, t_link)
    links = k_matrix * conduction_paths(engine).matrix_area / (np.diff(x) * regen.length)
    links[[0, -1]] = 0.0
    return links


def frequency_estimate(engine: Engine, gas: GasProperties) -> float:
    """Rough natural frequency (Hz) of the piston on adiabatic gas stiffnesses (for time scales)."""
    p, ap = engine.gas.mean_pressure, engine.piston.area
    k = (gas.gamma * p * ap**2 * (1.0 / engine.bounce_space.mean_volume
                                  + 1.0 / engine.working_gas_volume)
         + engine.piston.spring_stiffness)
    return math.sqrt(k / engine.piston.mass) / (2.0 * math.pi)


def _mechanics_scalars(scal: np.ndarray, engine: Engine, opt: NodalOptions,
                       gas: GasProperties) -> None:
    pis, dis, cas = engine.piston, engine.displacer, engine.casing
    scal[lay.S_AP], scal[lay.S_AD], scal[lay.S_AR] = pis.area, dis.area, dis.rod_area
    scal[lay.S_MP], scal[lay.S_MD] = pis.mass, dis.mass
    scal[lay.S_KP], scal[lay.S_KD] = pis.spring_stiffness, dis.spring_stiffness
    scal[lay.S_CPD] = pis.damping + engine.bounce_space.damping
    scal[lay.S_CDD] = dis.damping + engine.gas_spring.damping
    if loss_on(engine, opt, "seal_drag"):
        paths = seal_paths(engine)
        scal[lay.S_CPD] += paths.piston_drag
        scal[lay.S_CDD] += paths.rod_drag
    scal[lay.S_CASING_FREE] = 0.0 if cas.fixed else 1.0
    scal[lay.S_MC] = 1.0 if cas.fixed else cas.mass
    scal[lay.S_KM], scal[lay.S_CMD] = (0.0, 0.0) if cas.fixed else (cas.mount_stiffness,
                                                                 cas.mount_damping)
    scal[lay.S_VGS0] = engine.gas_spring.mean_volume
    scal[lay.S_VB0] = engine.bounce_space.mean_volume
    scal[lay.S_PGS0] = scal[lay.S_PB0] = engine.gas.mean_pressure
    scal[lay.S_NGS] = polytropic_index(engine.gas_spring, gas)
    scal[lay.S_NB] = polytropic_index(engine.bounce_space, gas)
    scal[lay.S_LIM_P], scal[lay.S_LIM_D] = pis.stroke_limit, dis.stroke_limit


def leak_time_constants(engine: Engine, opt: NodalOptions) -> tuple[float | None, float | None]:
    """Leak (centering-port) time constants of gas spring and bounce space; None = sealed."""
    out = []
    for vol in (engine.gas_spring, engine.bounce_space):
        tau = opt.leak_time_constant
        if tau is None:
            tau = vol.leak_time_constant
        out.append(None if tau is None or math.isinf(tau) else float(tau))
    return out[0], out[1]


def _spring_scalars(scal: np.ndarray, engine: Engine, opt: NodalOptions, b: float) -> bool:
    """Charge densities, leak conductances ``G = m_0/(p_m tau)`` and port widths of gas spring
    and bounce space, the seals' geometric conductances; True if either leaks (their masses
    become states)."""
    r = scal[lay.S_R]
    taus = leak_time_constants(engine, opt)
    rows = ((engine.gas_spring, engine.displacer, lay.S_RHO_GS0, lay.S_G_GS, lay.S_PORT_GS),
            (engine.bounce_space, engine.piston, lay.S_RHO_B0, lay.S_G_B, lay.S_PORT_B))
    p_m = engine.gas.mean_pressure
    for (vol, body, i_rho, i_g, i_port), tau in zip(rows, taus, strict=True):
        scal[i_rho] = float(density_at(p_m, np.array([vol.temperature]), r, b)[0])
        scal[i_g] = 0.0 if tau is None else scal[i_rho] * vol.mean_volume / (p_m * tau)
        width = opt.port_width
        scal[i_port] = PORT_WIDTH_FRACTION * body.stroke_limit if width is None else width
    seals = loss_on(engine, opt, "seals")
    if seals:
        paths = seal_paths(engine)
        scal[lay.S_SEAL_GS], scal[lay.S_SEAL_B] = paths.rod, paths.piston
    if loss_on(engine, opt, "body_seal"):
        scal[lay.S_SEAL_BODY] = seal_paths(engine).body
    return seals or any(t is not None for t in taus)


def _gap_scalars(scal: np.ndarray, engine: Engine, opt: NodalOptions) -> None:
    """Coefficients of the displacer gap's shuttle and appendix-gap heats (0: off)."""
    gaps = gap_coefficients(engine)
    scal[lay.S_SHUTTLE] = gaps.shuttle if loss_on(engine, opt, "shuttle") else 0.0
    scal[lay.S_APPENDIX] = gaps.appendix if loss_on(engine, opt, "appendix_gap") else 0.0


def _load_scalars(scal: np.ndarray, engine: Engine) -> None:
    load = engine.load
    if isinstance(load, AlternatorLoad):
        scal[lay.S_LOAD_KIND] = lay.LOAD_ALTERNATOR
        scal[lay.S_ALT_K], scal[lay.S_ALT_RC] = load.emf_constant, load.coil_resistance
        scal[lay.S_ALT_LC], scal[lay.S_ALT_R] = load.coil_inductance, load.resistance
        cap = load.tuning_capacitance
        scal[lay.S_ALT_INVC] = 0.0 if cap is None else 1.0 / cap
        if load.coil_resistance + load.resistance <= 0.0:
            raise EngineInputError("load.resistance", load.resistance, "coil + load > 0 ohm")
    else:
        scal[lay.S_LOAD_KIND] = lay.LOAD_DASHPOT
        scal[lay.S_LD_D], scal[lay.S_LD_ND] = load.damping, load.damping_exponent
        scal[lay.S_LD_S], scal[lay.S_LD_NS] = load.stiffness, load.stiffness_exponent


def _gas_scalars(scal: np.ndarray, engine: Engine, gas: GasProperties, b: float) -> None:
    scal[lay.S_R], scal[lay.S_CV], scal[lay.S_CP] = gas.gas_constant, gas.cv, gas.cp
    scal[lay.S_B] = b
    scal[lay.S_PR] = gas.prandtl
    scal[lay.S_TCOND_H], scal[lay.S_TCOND_K] = engine.hot_temperature, engine.cold_temperature
    # Reynolds number below which Dittus-Boelter is under the laminar 3.66 (kernel shortcut)
    scal[lay.S_RE_LAM] = 0.999 * laws.tube_laminar_reynolds(gas.prandtl)
    scal[[lay.S_VISC_KIND, lay.S_VISC_A, lay.S_VISC_B, lay.S_SUTH_T0, lay.S_SUTH_S]] = (
        gas.viscosity_law.coefficients)
    scal[[lay.S_COND_KIND, lay.S_COND_K0, lay.S_COND_KP, lay.S_COND_E, lay.S_COND_EP]] = (
        gas.conductivity_law.coefficients)
    for hx, tin, crate in ((engine.heater, lay.S_FLUID_TIN_H, lay.S_FLUID_C_H),
                           (engine.cooler, lay.S_FLUID_TIN_K, lay.S_FLUID_C_K)):
        if hx.has_external_fluid:
            scal[tin] = hx.fluid_inlet_temperature or hx.wall_temperature
            scal[crate] = hx.fluid_heat_capacity_rate


def _drive_scalars(scal: np.ndarray, engine: Engine, opt: NodalOptions, f_est: float) -> None:
    scal[lay.S_MODE] = MODES[opt.mode]
    scal[lay.S_THERMAL] = {"isothermal": lay.THERMAL_ISOTHERMAL,
                           "ideal": lay.THERMAL_IDEAL}.get(effective_thermal(opt),
                                                           lay.THERMAL_NORMAL)
    if opt.mode == "free":
        return
    motion = prescribed_motion(engine, opt, f_est)
    scal[lay.S_OMEGA] = 2.0 * math.pi * motion.frequency
    scal[lay.S_XP], scal[lay.S_XD] = motion.piston_amplitude, motion.displacer_amplitude
    scal[lay.S_PHI] = motion.phase
    if opt.mode != "kinematic":
        scal[lay.S_XP] = 0.0
    check_motion(engine, scal[lay.S_XP], scal[lay.S_XD], motion.phase)
    if engine.drive is not None:  # the crank holds the motion: no stops to detect
        scal[lay.S_LIM_P] = scal[lay.S_LIM_D] = 0.0
    if opt.mode == "driven_pressure":
        scal[lay.S_XD] = 0.0
        scal[lay.S_PDRIVE] = opt.drive_pressure


def prescribed_motion(engine: Engine, opt: NodalOptions, f_est: float) -> Motion:
    """The driven or kinematic motion: the options' values, else the crank's (an engine with
    ``[kinematic]``), else half the stroke limits, 60 degrees and ``f_est``."""
    if engine.drive is not None:
        default = crank_motion(engine)
    else:
        default = Motion(f_est, 0.5 * engine.piston.stroke_limit,
                         0.5 * engine.displacer.stroke_limit, math.radians(60.0))
    given = (opt.frequency, opt.piston_amplitude, opt.displacer_amplitude, opt.phase)
    return Motion(*(d if g is None else g for g, d in zip(given, default, strict=True)))


def offsets(nh: int, nr: int, nk: int, leaks: bool = False, walls: bool = False) -> np.ndarray:
    """Integer parameters: counts and offsets of the state blocks (``leaks``: the gas-spring and
    bounce masses are states; ``walls``: their entropy factors)."""
    n = nh + nr + nk + 2
    ip = np.zeros(lay.NIP, dtype=np.int64)
    ip[lay.I_N], ip[lay.I_NH], ip[lay.I_NR], ip[lay.I_NK] = n, nh, nr, nk
    ip[lay.I_OM], ip[lay.I_OU], ip[lay.I_OF], ip[lay.I_OT] = 0, n, 2 * n, 3 * n - 1
    ip[lay.I_OMECH] = ip[lay.I_OT] + nr
    ip[lay.I_OALT] = ip[lay.I_OMECH] + lay.NMECH
    ip[lay.I_OSPR] = ip[lay.I_OALT] + lay.NALT
    ip[lay.I_NSPR] = lay.NSPR if leaks else 0
    ip[lay.I_OSPS] = ip[lay.I_OSPR] + ip[lay.I_NSPR]
    ip[lay.I_NSPS] = lay.NSPS if walls else 0
    ip[lay.I_OACC] = ip[lay.I_OSPS] + ip[lay.I_NSPS]
    ip[lay.I_NPHYS] = ip[lay.I_OACC]
    ip[lay.I_NY] = ip[lay.I_OACC] + lay.NACC
    return ip


def density_at(pressure: float, temperature: np.ndarray, r: float, b: float) -> np.ndarray:
    """Density from ``p = rho R T (1 + B rho)`` (the positive root; ideal gas for B = 0)."""
    c = pressure / (r * temperature)
    if b == 0.0:
        return c
    return (-1.0 + np.sqrt(1.0 + 4.0 * b * c)) / (2.0 * b)


def total_charge(engine: Engine, cell: np.ndarray, r: float, b: float) -> float:
    """Working-gas mass giving ``gas.mean_pressure`` at mid-stroke (Schmidt's charge if ideal)."""
    if b == 0.0:
        return charge_mass(engine)
    rho = density_at(engine.gas.mean_pressure, cell[lay.C_TNOM], r, b)
    return float(np.sum(cell[lay.C_V0] * rho))


def initial_mechanics(model_scal: np.ndarray, opt: NodalOptions, engine: Engine) -> np.ndarray:
    """``[y_p, v_p, y_d, v_d, x_c, v_c]`` at t = 0 for the mode."""
    mech = np.zeros(lay.NMECH)
    w, xp, xd, phi = (model_scal[k] for k in (lay.S_OMEGA, lay.S_XP, lay.S_XD, lay.S_PHI))
    if opt.mode == "free":
        x0 = opt.initial_displacement
        mech[lay.M_YD] = engine.solver.initial_displacement if x0 is None else x0
    elif opt.mode in ("driven", "kinematic"):
        mech[lay.M_YP], mech[lay.M_VP] = -xp * math.sin(phi), xp * w * math.cos(phi)
        mech[lay.M_VD] = xd * w
    return mech


def initial_gas(cell: np.ndarray, mech: np.ndarray, mass: float, r: float, b: float,
                cv: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Masses and energies at uniform pressure and nominal temperatures, and quasi-static flows."""
    from scipy.optimize import brentq

    yp, vp, yd, vd = (mech[k] for k in (lay.M_YP, lay.M_VP, lay.M_YD, lay.M_VD))
    vol = cell[lay.C_V0] + cell[lay.C_DVP] * yp + cell[lay.C_DVD] * yd
    dvol = cell[lay.C_DVP] * vp + cell[lay.C_DVD] * vd
    temp = cell[lay.C_TNOM]
    p_ideal = mass * r / np.sum(vol / temp)
    if b == 0.0:
        p0 = p_ideal
    else:
        p0 = brentq(lambda p: np.sum(vol * density_at(p, temp, r, b)) - mass, 0.2 * p_ideal,
                    5.0 * p_ideal, xtol=1e-12 * p_ideal, rtol=1e-15)
    m = vol * density_at(p0, temp, r, b)
    dp = -p0 * np.sum(dvol / temp) / np.sum(vol / temp)
    dm = (dp * vol + p0 * dvol) / (r * temp)
    mdot = -np.cumsum(dm)[:-1]
    return m, m * cv * temp, mdot


def state_scales(model: NodalModel) -> np.ndarray:
    """Nominal magnitude of every state (masses, energies, flows, K, m, m/s, A, C)."""
    e, ip, y0 = model.engine, model.ip, model.y0
    n, w = model.n_cells, 2.0 * math.pi * model.frequency_estimate
    scale = np.ones(int(ip[lay.I_NY]))
    om, ou, of, ot = (int(ip[k]) for k in (lay.I_OM, lay.I_OU, lay.I_OF, lay.I_OT))
    scale[om:om + n] = y0[om:om + n]
    scale[ou:ou + n] = y0[ou:ou + n]
    scale[of:of + n - 1] = 0.1 * model.charge_mass * w
    scale[ot:ot + int(ip[lay.I_NR])] = e.hot_temperature
    ome, oa = int(ip[lay.I_OMECH]), int(ip[lay.I_OALT])
    lim = max(e.piston.stroke_limit, e.displacer.stroke_limit)
    scale[ome:ome + lay.NMECH] = [lim, w * lim, lim, w * lim, lim, w * lim]
    if isinstance(e.load, AlternatorLoad):
        amp = e.load.emf_constant * w * lim / (e.load.coil_resistance + e.load.resistance)
        scale[oa:oa + 2] = [amp, amp / w]
    osp, nsp = int(ip[lay.I_OSPR]), int(ip[lay.I_NSPR])
    scale[osp:osp + nsp] = y0[osp:osp + nsp]
    return scale


def names(nh: int, nr: int, nk: int, leaks: bool = False,
          walls: bool = False) -> tuple[list[str], list[str]]:
    cells = (["expansion"] + [f"heater_{i}" for i in range(nh)]
             + [f"regenerator_{i}" for i in range(nr)] + [f"cooler_{i}" for i in range(nk)]
             + ["compression"])
    states = ([f"m_{c}" for c in cells] + [f"U_{c}" for c in cells]
              + [f"mdot_{cells[j]}_{cells[j + 1]}" for j in range(len(cells) - 1)]
              + [f"Tm_regenerator_{i}" for i in range(nr)]
              + ["y_p", "v_p", "y_d", "v_d", "x_c", "v_c", "current", "charge"]
              + (["m_gas_spring", "m_bounce"] if leaks else [])
              + (["sigma_gas_spring", "sigma_bounce"] if walls else [])
              + list(lay.ACC_NAMES))
    return states, cells


def build_model(engine: Engine, options: NodalOptions | None = None) -> NodalModel:
    """Assemble the nodal model of an engine (docs/nodal.md lists the equations)."""
    if not isinstance(engine, Engine):
        raise EngineInputError("engine", type(engine).__name__, "an Engine (load_engine(...))")
    opt = options or NodalOptions()
    _check_options(engine, opt)
    nh, nr, nk = (int(_cells(engine, opt, f"{k}_cells")) for k in ("heater", "regenerator",
                                                                   "cooler"))
    gas = gas_properties(engine.gas.species)
    b = virial_coefficient(engine, opt)
    cell = build_cells(engine, opt, nh, nr, nk)
    scal = np.zeros(lay.NSCAL)
    f_est = frequency_estimate(engine, gas)
    _gas_scalars(scal, engine, gas, b)
    _mechanics_scalars(scal, engine, opt, gas)
    _load_scalars(scal, engine)
    _drive_scalars(scal, engine, opt, f_est)
    _gap_scalars(scal, engine, opt)
    freq = f_est if opt.mode == "free" else scal[lay.S_OMEGA] / (2.0 * math.pi)
    leaks = _spring_scalars(scal, engine, opt, b)
    walls = _wall_scalars(scal, engine, opt, freq)
    ip = offsets(nh, nr, nk, leaks, walls)
    mass = total_charge(engine, cell, gas.gas_constant, b)
    mech = initial_mechanics(scal, opt, engine)
    m, u, mdot = initial_gas(cell, mech, mass, gas.gas_constant, b, gas.cv)
    y0 = np.zeros(int(ip[lay.I_NY]))
    n = nh + nr + nk + 2
    y0[:n], y0[n:2 * n], y0[2 * n:3 * n - 1] = m, u, mdot
    y0[int(ip[lay.I_OT]):int(ip[lay.I_OT]) + nr] = cell[lay.C_TNOM, 1 + nh:1 + nh + nr]
    y0[int(ip[lay.I_OMECH]):int(ip[lay.I_OMECH]) + lay.NMECH] = mech
    if leaks:  # charged at the mean pressure with the bodies at mid-stroke
        osp = int(ip[lay.I_OSPR])
        y0[osp + lay.SP_GS] = scal[lay.S_RHO_GS0] * engine.gas_spring.mean_volume
        y0[osp + lay.SP_B] = scal[lay.S_RHO_B0] * engine.bounce_space.mean_volume
    if walls:  # the springs' gas starts at its charge's entropy
        oss = int(ip[lay.I_OSPS])
        y0[oss:oss + lay.NSPS] = 1.0
    states, cells = names(nh, nr, nk, leaks, walls)
    model = NodalModel(engine, opt, gas, scal, cell, ip, y0, np.ones_like(y0), states, cells,
                       mass, freq)
    model.scale = state_scales(model)
    model.settings = {"cells": {"heater": nh, "regenerator": nr, "cooler": nk},
                      "virial_coefficient_m3_per_kg": b, "charge_mass_kg": mass,
                      "friction_multipliers": friction_multipliers(engine, opt),
                      "physics": opt.physics, "thermal": effective_thermal(opt),
                      "inertance_scale": inertance_scale(opt),
                      "leak_time_constants_s": dict(zip(
                          ("gas_spring", "bounce_space"),
                          leak_time_constants(engine, opt), strict=True)),
                      "port_widths_m": [float(scal[lay.S_PORT_GS]), float(scal[lay.S_PORT_B])],
                      "centering": effective_centering(engine, opt, leaks),
                      **{name: loss_on(engine, opt, name)
                         for name in ("seals", "seal_drag", "shuttle", "appendix_gap",
                                      "exchanger_walls", "body_seal",
                                      "wall_heat_transfer")}}
    if opt.mode != "free":  # the prescribed motion as resolved (a crank's, or the defaults)
        model.settings["motion"] = {
            "frequency_hz": float(freq), "piston_amplitude_m": float(scal[lay.S_XP]),
            "displacer_amplitude_m": float(scal[lay.S_XD]),
            "phase_deg": math.degrees(float(scal[lay.S_PHI]))}
    return model

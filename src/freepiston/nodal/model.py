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

from ..engine.model import AlternatorLoad, Engine, GasVolume, HeatExchanger
from ..errors import EngineInputError, FreepistonError
from ..physics import correlations
from ..physics.correlations import Passage, engine_passages, log_mean, lumped_pressure_drop
from ..physics.gas import GasProperties, gas_properties
from ..physics.schmidt import charge_mass
from . import layout as L

MODES = {"free": L.MODE_FREE, "driven": L.MODE_DRIVEN,
         "driven_pressure": L.MODE_DRIVEN_PRESSURE, "kinematic": L.MODE_KINEMATIC}
THERMAL_MODELS = ("normal", "isothermal", "adiabatic")


@dataclass(frozen=True)
class NodalOptions:
    """Options of a nodal simulation (SI units; ``None`` means: from the engine file or default).

    ``mode``: ``free`` (self-starting), ``driven`` (piston locked, displacer
    ``y_d = X_d sin wt``), ``driven_pressure`` (piston locked, gas-spring pressure
    oscillating by ``drive_pressure``), ``kinematic`` (``y_d = X_d sin wt``,
    ``y_p = X_p sin(wt - phi)``). ``thermal``: ``normal``, ``isothermal`` (every cell
    held at its nominal temperature: the Schmidt limit) or ``adiabatic`` (no wall
    heat transfer). The ``*_scale`` factors multiply friction, inertance and film
    coefficients (1 = the correlations).
    """

    mode: str = "free"
    max_cycles: int | None = None
    frequency: float | None = None
    piston_amplitude: float | None = None
    displacer_amplitude: float | None = None
    phase: float = math.radians(60.0)
    drive_pressure: float = 0.0
    heater_cells: int | None = None
    regenerator_cells: int | None = None
    cooler_cells: int | None = None
    thermal: str = "normal"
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
        return int(self.ip[L.I_N])

    @property
    def mode_is_prescribed(self) -> bool:
        return self.options.mode != "free"

    @property
    def n_physical(self) -> int:
        """Number of physical states (the state vector a one-period map acts on)."""
        return int(self.ip[L.I_NPHYS])

    def offset(self, name: str) -> int:
        return int(self.ip[{"mass": L.I_OM, "energy": L.I_OU, "flow": L.I_OF,
                            "matrix": L.I_OT, "mech": L.I_OMECH, "alt": L.I_OALT,
                            "acc": L.I_OACC}[name]])

    def tolerances(self) -> tuple[float, np.ndarray]:
        """``(rtol, atol vector)``: ``atol`` applies to states scaled by their nominal size."""
        solver = self.engine.solver
        rtol = self.options.rtol if self.options.rtol is not None else solver.rtol
        atol = self.options.atol if self.options.atol is not None else solver.atol
        return rtol, atol * self.scale


def _check_options(engine: Engine, opt: NodalOptions) -> None:
    if opt.mode not in MODES:
        raise EngineInputError("mode", opt.mode, f"allowed: {', '.join(MODES)}")
    if opt.thermal not in THERMAL_MODELS:
        raise EngineInputError("thermal", opt.thermal, f"allowed: {', '.join(THERMAL_MODELS)}")
    if opt.max_cycles is not None and opt.max_cycles < 1:
        raise EngineInputError("cycles", opt.max_cycles, "allowed: an integer >= 1")
    for name in ("heater_cells", "regenerator_cells", "cooler_cells"):
        value = getattr(opt, name) or getattr(engine.solver, name)
        if int(value) != value or value < 1:
            raise EngineInputError(f"solver.{name}", value, "allowed: an integer >= 1")
    for name in ("frequency", "piston_amplitude", "displacer_amplitude"):
        value = getattr(opt, name)
        if value is not None and not (math.isfinite(value) and value >= 0.0):
            raise EngineInputError(name, value, "allowed: a finite number >= 0")
    if opt.frequency is not None and opt.frequency == 0.0:
        raise EngineInputError("frequency", opt.frequency, "allowed: a number > 0 (Hz)")
    for name in ("friction_scale", "inertance_scale", "heat_transfer_scale"):
        if not getattr(opt, name) >= 0.0:
            raise EngineInputError(name, getattr(opt, name), "allowed: a number >= 0")
    if not opt.inertance_scale > 0.0:
        raise EngineInputError("inertance_scale", opt.inertance_scale, "allowed: a number > 0")
    if opt.samples_per_cycle < 16 or opt.record_cycles < 1:
        raise EngineInputError("samples_per_cycle", opt.samples_per_cycle,
                               "allowed: >= 16 samples and >= 1 recorded cycle")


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


def _fill_passage(cell: np.ndarray, cols: range, passage: Passage, mults: tuple[float, float, float],
                  ht_mult: float) -> None:
    """Geometry, half-cell friction and inertance of the cells of one passage."""
    n = len(cols)
    lam_mult, tur_mult, i_mult = mults
    a, d = passage.free_flow_area, passage.hydraulic_diameter
    half = 0.5 * passage.length / n
    for i in cols:
        cell[L.C_V0, i] = passage.volume / n
        cell[L.C_AW, i] = passage.wetted_area / n
        cell[L.C_AFLOW, i] = a
        cell[L.C_DH, i] = d
        cell[L.C_FLAM, i] = lam_mult * passage.c_lam * half / (2.0 * d * d * a)
        cell[L.C_FTUR, i] = tur_mult * passage.c_tr * half / (2.0 * d * a * a)
        cell[L.C_HALF_I, i] = i_mult * half / a
        cell[L.C_HTMULT, i] = ht_mult
        if passage.kind == "tubes":
            cell[L.C_HT, i] = L.HT_TUBE
        else:
            cell[L.C_HT, i] = L.HT_MATRIX
            nu_a, nu_b = correlations.MATRIX_NUSSELT[passage.kind]
            cell[L.C_NUA, i] = nu_a
            cell[L.C_NUB, i] = passage.porosity**nu_b


def friction_multipliers(engine: Engine, opt: NodalOptions) -> tuple[float, float]:
    """Scale of laminar and turbulent terms: 1, or given lumped Psi over the geometric one."""
    per = lumped_pressure_drop(engine)
    lam, tur = (sum(v[k] for v in per.values()) for k in (0, 1))
    given = engine.pressure_drop
    lam_mult = given.laminar / lam if given.laminar is not None else 1.0
    tur_mult = given.turbulent / tur if given.turbulent is not None else 1.0
    return lam_mult * opt.friction_scale, tur_mult * opt.friction_scale


def _exchanger_wall(cell: np.ndarray, cols: range, hx: HeatExchanger) -> None:
    for i in cols:
        cell[L.C_TWALL, i] = hx.wall_temperature
        cell[L.C_WALL, i] = L.WALL_FLUID if hx.has_external_fluid else L.WALL_FIXED


def build_cells(engine: Engine, opt: NodalOptions, nh: int, nr: int, nk: int) -> np.ndarray:
    """Per-cell parameters (rows ``C_*``) from the exchanger geometry and correlations."""
    n = nh + nr + nk + 2
    cell = np.zeros((L.NCELL_ROWS, n))
    heater, regen, cooler = engine_passages(engine)
    lam, tur = friction_multipliers(engine, opt)
    mults = (lam, tur, opt.inertance_scale)
    ht = 0.0 if opt.thermal == "adiabatic" else opt.heat_transfer_scale
    hot, mid, cold = range(1, 1 + nh), range(1 + nh, 1 + nh + nr), range(1 + nh + nr, n - 1)
    for cols, passage in ((hot, heater), (mid, regen), (cold, cooler)):
        _fill_passage(cell, cols, passage, mults, ht)
    _exchanger_wall(cell, hot, engine.heater)
    _exchanger_wall(cell, cold, engine.cooler)
    for k, i in enumerate(mid):
        cell[L.C_WALL, i] = L.WALL_MATRIX
        cell[L.C_MATIDX, i] = k
        cell[L.C_CM, i] = engine.regenerator.matrix_heat_capacity / nr
    ap, ad, ar = engine.piston.area, engine.displacer.area, engine.displacer.rod_area
    cell[L.C_V0, 0], cell[L.C_DVD, 0] = engine.expansion_space.clearance_volume, ad
    cell[L.C_V0, n - 1] = engine.compression_space.clearance_volume
    cell[L.C_DVP, n - 1], cell[L.C_DVD, n - 1] = ap, -(ad - ar)
    cell[L.C_TNOM] = cell_temperatures(engine, nh, nr, nk)
    acc = [L.A_QE] + [L.A_QH] * nh + [L.A_QR] * nr + [L.A_QK] * nk + [L.A_QC]
    cell[L.C_ACC] = acc
    return cell


def frequency_estimate(engine: Engine, gas: GasProperties) -> float:
    """Rough natural frequency (Hz) of the piston on adiabatic gas stiffnesses (time scales only)."""
    p, ap = engine.gas.mean_pressure, engine.piston.area
    k = (gas.gamma * p * ap**2 * (1.0 / engine.bounce_space.mean_volume
                                  + 1.0 / engine.working_gas_volume)
         + engine.piston.spring_stiffness)
    return math.sqrt(k / engine.piston.mass) / (2.0 * math.pi)


def _mechanics_scalars(scal: np.ndarray, engine: Engine, gas: GasProperties) -> None:
    pis, dis, cas = engine.piston, engine.displacer, engine.casing
    scal[L.S_AP], scal[L.S_AD], scal[L.S_AR] = pis.area, dis.area, dis.rod_area
    scal[L.S_MP], scal[L.S_MD] = pis.mass, dis.mass
    scal[L.S_KP], scal[L.S_KD] = pis.spring_stiffness, dis.spring_stiffness
    scal[L.S_CPD] = pis.damping + engine.bounce_space.hysteresis_damping
    scal[L.S_CDD] = dis.damping + engine.gas_spring.hysteresis_damping
    scal[L.S_CASING_FREE] = 0.0 if cas.fixed else 1.0
    scal[L.S_MC] = 1.0 if cas.fixed else cas.mass
    scal[L.S_KM], scal[L.S_CMD] = (0.0, 0.0) if cas.fixed else (cas.mount_stiffness,
                                                                 cas.mount_damping)
    scal[L.S_VGS0], scal[L.S_VB0] = engine.gas_spring.mean_volume, engine.bounce_space.mean_volume
    scal[L.S_PGS0] = scal[L.S_PB0] = engine.gas.mean_pressure
    scal[L.S_NGS] = polytropic_index(engine.gas_spring, gas)
    scal[L.S_NB] = polytropic_index(engine.bounce_space, gas)
    scal[L.S_LIM_P], scal[L.S_LIM_D] = pis.stroke_limit, dis.stroke_limit


def _load_scalars(scal: np.ndarray, engine: Engine) -> None:
    load = engine.load
    if isinstance(load, AlternatorLoad):
        scal[L.S_LOAD_KIND] = L.LOAD_ALTERNATOR
        scal[L.S_ALT_K], scal[L.S_ALT_RC] = load.emf_constant, load.coil_resistance
        scal[L.S_ALT_LC], scal[L.S_ALT_R] = load.coil_inductance, load.resistance
        cap = load.tuning_capacitance
        scal[L.S_ALT_INVC] = 0.0 if cap is None else 1.0 / cap
        if load.coil_resistance + load.resistance <= 0.0:
            raise EngineInputError("load.resistance", load.resistance, "coil + load > 0 ohm")
    else:
        scal[L.S_LOAD_KIND] = L.LOAD_DASHPOT
        scal[L.S_LD_D], scal[L.S_LD_ND] = load.damping, load.damping_exponent
        scal[L.S_LD_S], scal[L.S_LD_NS] = load.stiffness, load.stiffness_exponent


def _gas_scalars(scal: np.ndarray, engine: Engine, gas: GasProperties, b: float) -> None:
    scal[L.S_R], scal[L.S_CV], scal[L.S_CP], scal[L.S_B] = gas.gas_constant, gas.cv, gas.cp, b
    scal[L.S_PR] = gas.prandtl
    # Reynolds number below which Dittus-Boelter is under the laminar 3.66 (kernel shortcut)
    scal[L.S_RE_LAM] = 0.999 * (3.66 / (0.023 * gas.prandtl**0.4)) ** 1.25
    if gas.name == "helium":
        scal[L.S_VISC_KIND], scal[L.S_VISC_A], scal[L.S_VISC_B] = 0.0, 3.674e-7, 0.7
    else:
        scal[L.S_VISC_KIND], scal[L.S_VISC_A] = 1.0, gas.sutherland_mu0
        scal[L.S_SUTH_T0], scal[L.S_SUTH_S] = gas.sutherland_t0, gas.sutherland_s
    for hx, tin, crate in ((engine.heater, L.S_FLUID_TIN_H, L.S_FLUID_C_H),
                           (engine.cooler, L.S_FLUID_TIN_K, L.S_FLUID_C_K)):
        if hx.has_external_fluid:
            scal[tin] = hx.fluid_inlet_temperature or hx.wall_temperature
            scal[crate] = hx.fluid_heat_capacity_rate


def _drive_scalars(scal: np.ndarray, engine: Engine, opt: NodalOptions, f_est: float) -> None:
    scal[L.S_MODE] = MODES[opt.mode]
    scal[L.S_THERMAL] = L.THERMAL_ISOTHERMAL if opt.thermal == "isothermal" else L.THERMAL_NORMAL
    if opt.mode == "free":
        return
    freq = opt.frequency if opt.frequency is not None else f_est
    scal[L.S_OMEGA] = 2.0 * math.pi * freq
    xp = opt.piston_amplitude
    xd = opt.displacer_amplitude
    scal[L.S_XP] = 0.5 * engine.piston.stroke_limit if xp is None else xp
    scal[L.S_XD] = 0.5 * engine.displacer.stroke_limit if xd is None else xd
    scal[L.S_PHI] = opt.phase
    if opt.mode != "kinematic":
        scal[L.S_XP] = 0.0
    if opt.mode == "driven_pressure":
        scal[L.S_XD] = 0.0
        scal[L.S_PDRIVE] = opt.drive_pressure


def offsets(nh: int, nr: int, nk: int) -> np.ndarray:
    """Integer parameters: counts and offsets of the state blocks."""
    n = nh + nr + nk + 2
    ip = np.zeros(L.NIP, dtype=np.int64)
    ip[L.I_N], ip[L.I_NH], ip[L.I_NR], ip[L.I_NK] = n, nh, nr, nk
    ip[L.I_OM], ip[L.I_OU], ip[L.I_OF], ip[L.I_OT] = 0, n, 2 * n, 3 * n - 1
    ip[L.I_OMECH] = ip[L.I_OT] + nr
    ip[L.I_OALT] = ip[L.I_OMECH] + L.NMECH
    ip[L.I_OACC] = ip[L.I_OALT] + L.NALT
    ip[L.I_NPHYS] = ip[L.I_OACC]
    ip[L.I_NY] = ip[L.I_OACC] + L.NACC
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
    return float(np.sum(cell[L.C_V0] * density_at(engine.gas.mean_pressure, cell[L.C_TNOM], r, b)))


def initial_mechanics(model_scal: np.ndarray, opt: NodalOptions, engine: Engine) -> np.ndarray:
    """``[y_p, v_p, y_d, v_d, x_c, v_c]`` at t = 0 for the mode."""
    mech = np.zeros(L.NMECH)
    w, xp, xd, phi = (model_scal[k] for k in (L.S_OMEGA, L.S_XP, L.S_XD, L.S_PHI))
    if opt.mode == "free":
        x0 = opt.initial_displacement
        mech[L.M_YD] = engine.solver.initial_displacement if x0 is None else x0
    elif opt.mode in ("driven", "kinematic"):
        mech[L.M_YP], mech[L.M_VP] = -xp * math.sin(phi), xp * w * math.cos(phi)
        mech[L.M_VD] = xd * w
    return mech


def initial_gas(cell: np.ndarray, mech: np.ndarray, mass: float, r: float, b: float,
                cv: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Masses and energies at uniform pressure and nominal temperatures, and quasi-static flows."""
    from scipy.optimize import brentq

    yp, vp, yd, vd = (mech[k] for k in (L.M_YP, L.M_VP, L.M_YD, L.M_VD))
    vol = cell[L.C_V0] + cell[L.C_DVP] * yp + cell[L.C_DVD] * yd
    dvol = cell[L.C_DVP] * vp + cell[L.C_DVD] * vd
    temp = cell[L.C_TNOM]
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
    scale = np.ones(int(ip[L.I_NY]))
    om, ou, of, ot = (int(ip[k]) for k in (L.I_OM, L.I_OU, L.I_OF, L.I_OT))
    scale[om:om + n] = y0[om:om + n]
    scale[ou:ou + n] = y0[ou:ou + n]
    scale[of:of + n - 1] = 0.1 * model.charge_mass * w
    scale[ot:ot + int(ip[L.I_NR])] = e.hot_temperature
    ome, oa = int(ip[L.I_OMECH]), int(ip[L.I_OALT])
    lim = max(e.piston.stroke_limit, e.displacer.stroke_limit)
    scale[ome:ome + L.NMECH] = [lim, w * lim, lim, w * lim, lim, w * lim]
    if isinstance(e.load, AlternatorLoad):
        amp = e.load.emf_constant * w * lim / (e.load.coil_resistance + e.load.resistance)
        scale[oa:oa + 2] = [amp, amp / w]
    return scale


def names(nh: int, nr: int, nk: int) -> tuple[list[str], list[str]]:
    cells = (["expansion"] + [f"heater_{i}" for i in range(nh)]
             + [f"regenerator_{i}" for i in range(nr)] + [f"cooler_{i}" for i in range(nk)]
             + ["compression"])
    states = ([f"m_{c}" for c in cells] + [f"U_{c}" for c in cells]
              + [f"mdot_{cells[j]}_{cells[j + 1]}" for j in range(len(cells) - 1)]
              + [f"Tm_regenerator_{i}" for i in range(nr)]
              + ["y_p", "v_p", "y_d", "v_d", "x_c", "v_c", "current", "charge"]
              + list(L.ACC_NAMES))
    return states, cells


def build_model(engine: Engine, options: NodalOptions | None = None) -> NodalModel:
    """Assemble the nodal model of an engine (docs/nodal.md lists the equations)."""
    opt = options or NodalOptions()
    _check_options(engine, opt)
    nh, nr, nk = (int(getattr(opt, f"{k}_cells") or getattr(engine.solver, f"{k}_cells"))
                  for k in ("heater", "regenerator", "cooler"))
    gas = gas_properties(engine.gas.species)
    b = virial_coefficient(engine, opt)
    cell = build_cells(engine, opt, nh, nr, nk)
    scal = np.zeros(L.NSCAL)
    f_est = frequency_estimate(engine, gas)
    _gas_scalars(scal, engine, gas, b)
    _mechanics_scalars(scal, engine, gas)
    _load_scalars(scal, engine)
    _drive_scalars(scal, engine, opt, f_est)
    ip = offsets(nh, nr, nk)
    mass = total_charge(engine, cell, gas.gas_constant, b)
    mech = initial_mechanics(scal, opt, engine)
    m, u, mdot = initial_gas(cell, mech, mass, gas.gas_constant, b, gas.cv)
    y0 = np.zeros(int(ip[L.I_NY]))
    n = nh + nr + nk + 2
    y0[:n], y0[n:2 * n], y0[2 * n:3 * n - 1] = m, u, mdot
    y0[int(ip[L.I_OT]):int(ip[L.I_OT]) + nr] = cell[L.C_TNOM, 1 + nh:1 + nh + nr]
    y0[int(ip[L.I_OMECH]):int(ip[L.I_OMECH]) + L.NMECH] = mech
    states, cells = names(nh, nr, nk)
    freq = f_est if opt.mode == "free" else scal[L.S_OMEGA] / (2.0 * math.pi)
    model = NodalModel(engine, opt, gas, scal, cell, ip, y0, np.ones_like(y0), states, cells,
                       mass, freq)
    model.scale = state_scales(model)
    model.settings = {"cells": {"heater": nh, "regenerator": nr, "cooler": nk},
                      "virial_coefficient_m3_per_kg": b, "charge_mass_kg": mass,
                      "friction_multipliers": friction_multipliers(engine, opt)}
    return model

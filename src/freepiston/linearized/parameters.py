"""The engine as a flat parameter array for the compiled kernel (SI units).

Indices are module constants so the kernel reads them as compile-time numbers.
:func:`engine_parameters` fills the array from an :class:`~freepiston.engine.model.Engine`
and the chosen elements; :func:`set_fast` changes a field in the array in place.
"""

from __future__ import annotations

import math

import numpy as np

from ..engine.kinematic import require_free_bodies
from ..engine.model import AlternatorLoad, Engine, GasVolume, HeatExchanger
from ..errors import EngineInputError
from ..physics.conduction import conduction_paths
from ..physics.correlations import (
    MATRIX_NUSSELT,
    engine_passages,
    lumped_inertance,
    lumped_pressure_drop,
    passage_temperatures,
    pressure_drop_coefficients,
)
from ..physics.exchanger_walls import wall_conductance
from ..physics.gaps import gap_coefficients
from ..physics.gas import gas_properties
from ..physics.laws import seal_mass_flow
from ..physics.schmidt import charge_mass
from ..physics.seals import seal_paths
from ..physics.walls import film, space_walls
from .elements import ELEMENT_NAMES, Elements

_NAMES = (
    # geometry, masses, mechanical springs and dampers, casing (Eq. 4)
    "AP", "AD", "AR", "MP", "MD", "MUP", "MUD", "KPM", "KDM", "CPM", "CDM", "LIMP", "LIMD",
    # working gas: charge x R, volumes, gamma, source temperatures
    "MR", "VE0", "VC0", "VH", "VR", "VK", "GAMMA", "RGAS", "CP", "THS", "TKS",
    # gas spring and bounce space; their reduced volumes V/T at mid-stroke (m^3/K)
    "PM", "VGS", "NGS", "DGS", "VB", "NB", "DBH", "SGS", "SBS",
    # pressure drop (Eq. 9), gas inertance of the circuit
    "PSILM", "PSITR", "IW",
    # the pressure drop at the gas state: heater, regenerator and cooler weights of the
    # laminar and turbulent terms, the viscosity law (kind, a, b, t0, s)
    "FLH", "FLR", "FLK", "FTH", "FTR", "FTK", "MUKIND", "MUA", "MUB", "MUT0", "MUS",
    # the nominal gas temperatures of heater and cooler the weights were taken at (K)
    "TFH", "TFK",
    # load: kind (0 dashpot, 1 alternator), dashpot S, nS, D, nD, alternator K, Rc, Lc, R, C
    "LKIND", "LS", "LNS", "LD", "LND", "KEMF", "RCOIL", "LCOIL", "RLOAD", "CTUNE",
    # heat transfer: Re per unit mass flow, k A_w / d_h, Pr, fluid capacity rate (0: wall held)
    "REH", "KAH", "CH", "REK", "KAK", "CK", "RER", "KAR", "POR", "NUA", "NUB", "CMAT", "PR",
    # the regenerator gas's properties along its profile: the temperature RER and KAR are
    # taken at (K) and the exponent of its conductivity k ~ T^KEXR
    "TRN", "KEXR",
    # static conduction from the hot to the cold end (W/K): the walls past the gas, the matrix
    "GCOND", "GCONDM",
    # clearance seals: leak conductances kg/(s Pa) and m^3/(s Pa) to bounce space and gas
    # spring, their volumes' dp/dm (Pa/kg), Couette drags of piston and rod (N s/m)
    "GSB", "GSGS", "QSB", "QSGS", "KAPB", "KAPGS", "CSP", "CSR",
    # displacer gap: shuttle C (W/m^2) of C x_d^2, appendix-gap K (W s^2/Pa^2) of K p'^2
    "CSHU", "KAPP",
    # source-to-wall conductances of heater and cooler (W/K; 0: the wall held), volume
    # conductance K/mu of the leak past the displacer body (m^3/(s Pa))
    "GWH", "GWK", "QBS",
    # wall heat transfer of gas spring and bounce space: (gamma - 1) T_w H_1 / V (W/m^3) with
    # H_1 the wall's film k A_w Nu_r / D_h at w = 1 rad/s (0: no wall heat transfer)
    "EGS", "EB",
    # wall heat transfer of the expansion and compression spaces: the wall's film
    # k A_w Nu_r / D_h at w = 1 rad/s (W/K; 0: none) and the wall's temperature (K)
    "HWE", "HWC", "TWE", "TWC",
    # switches (1.0 on), coefficient method (0 quadrature, 1 series) and series order
    *(f"F_{name.upper()}" for name in ELEMENT_NAMES), "METHOD", "ORDER",
)
INDEX = {name: i for i, name in enumerate(_NAMES)}
(
    AP, AD, AR, MP, MD, MUP, MUD, KPM, KDM, CPM, CDM, LIMP, LIMD, MR, VE0, VC0, VH, VR, VK,
    GAMMA, RGAS, CP, THS, TKS, PM, VGS, NGS, DGS, VB, NB, DBH, SGS, SBS, PSILM, PSITR, IW,
    FLH, FLR, FLK, FTH, FTR, FTK, MUKIND, MUA, MUB, MUT0, MUS, TFH, TFK, LKIND, LS, LNS,
    LD, LND, KEMF, RCOIL, LCOIL, RLOAD, CTUNE, REH, KAH, CH, REK, KAK, CK, RER, KAR, POR, NUA,
    NUB, CMAT, PR, TRN, KEXR, GCOND, GCONDM, GSB, GSGS, QSB, QSGS, KAPB, KAPGS, CSP, CSR,
    CSHU, KAPP, GWH, GWK, QBS, EGS, EB, HWE, HWC, TWE, TWC, F_GAS, F_GAS_SPRING, F_BOUNCE,
    F_PRESSURE_DROP, F_LOAD, F_ADIABATIC,
    F_HEAT_TRANSFER, F_GAS_INERTIA, F_THERMAL_LAG, F_CONDUCTION, F_SEAL_LEAKAGE, F_SEAL_DRAG,
    F_SHUTTLE, F_APPENDIX_GAP, F_EXCHANGER_WALLS, F_BODY_SEAL, F_WALL_HEAT_TRANSFER,
    F_FRICTION_STATE, F_CHARGE_EXCHANGE, F_PASSAGE_FLOWS, METHOD, ORDER,
) = range(len(_NAMES))
NPAR = len(_NAMES)

METHODS = ("quadrature", "series")

# model fields (dotted paths) changed in the array without rebuilding it
_FAST_PATHS = {
    "load.damping": "LD", "load.stiffness": "LS", "load.damping_exponent": "LND",
    "load.stiffness_exponent": "LNS", "load.emf_constant": "KEMF",
    "load.coil_resistance": "RCOIL", "load.coil_inductance": "LCOIL",
    "load.resistance": "RLOAD", "load.tuning_capacitance": "CTUNE",
    "pressure_drop.laminar": "PSILM", "pressure_drop.turbulent": "PSITR",
}


def volume_exponent(volume: GasVolume, gamma: float) -> float:
    """Exponent ``n`` of ``p V^n = const`` for a gas spring or bounce space."""
    if volume.model == "adiabatic":
        return gamma
    if volume.model == "isothermal":
        return 1.0
    return float(volume.polytropic_index)


def source_temperature(hx: HeatExchanger) -> float:
    """Hot-source (cold-sink) temperature: the fluid inlet if a fluid is given, else the wall."""
    if hx.has_external_fluid and hx.fluid_inlet_temperature is not None:
        return hx.fluid_inlet_temperature
    return hx.wall_temperature


def engine_parameters(engine: Engine, elements: Elements, method: str = "quadrature",
                      order: int = 7) -> np.ndarray:
    """Flat parameter array of an engine for the kernel (see ``_NAMES``)."""
    if method not in METHODS:
        raise EngineInputError("method", method, "allowed: " + ", ".join(METHODS))
    if int(order) < 1:
        raise EngineInputError("order", order, "a series order >= 1")
    require_free_bodies(engine, "the linearized model")
    gas = gas_properties(engine.gas.species)
    p = np.zeros(NPAR)
    pis, dis = engine.piston, engine.displacer
    p[[AP, AD, AR, MP, MD]] = pis.area, dis.area, dis.rod_area, pis.mass, dis.mass
    p[[MUP, MUD]] = engine.mu_pc, engine.mu_dc
    p[[KPM, KDM, CPM, CDM]] = pis.spring_stiffness, dis.spring_stiffness, pis.damping, dis.damping
    p[[LIMP, LIMD]] = pis.stroke_limit, dis.stroke_limit
    p[MR] = charge_mass(engine) * gas.gas_constant
    p[[VE0, VC0]] = (engine.expansion_space.mid_stroke_volume,
                    engine.compression_space.mid_stroke_volume)
    p[[VH, VR, VK]] = engine.heater.volume, engine.regenerator.volume, engine.cooler.volume
    p[[GAMMA, RGAS, CP]] = gas.gamma, gas.gas_constant, gas.cp
    p[[THS, TKS]] = source_temperature(engine.heater), source_temperature(engine.cooler)
    p[PM] = engine.gas.mean_pressure
    gs, bs = engine.gas_spring, engine.bounce_space
    p[[VGS, NGS, DGS]] = gs.mean_volume, volume_exponent(gs, gas.gamma), gs.damping
    p[[VB, NB, DBH]] = bs.mean_volume, volume_exponent(bs, gas.gamma), bs.damping
    p[[SGS, SBS]] = gs.mean_volume / gs.temperature, bs.mean_volume / bs.temperature
    _fill_spring_walls(p, engine)
    p[[PSILM, PSITR]] = pressure_drop_coefficients(engine)
    p[IW] = lumped_inertance(engine)
    _fill_friction_state(p, engine)
    paths = conduction_paths(engine)
    p[[GCOND, GCONDM]] = paths.bypass, paths.matrix
    _fill_seals(p, engine)
    gaps = gap_coefficients(engine)
    p[[CSHU, KAPP]] = gaps.shuttle, gaps.appendix
    _fill_load(p, engine)
    _fill_heat_transfer(p, engine)
    for name in ELEMENT_NAMES:
        p[INDEX[f"F_{name.upper()}"]] = float(getattr(elements, name))
    p[METHOD] = METHODS.index(method)
    p[ORDER] = int(order)
    return p


def _fill_friction_state(p: np.ndarray, engine: Engine) -> None:
    """Weights that give ``Psi_lm``, ``Psi_tr`` at a gas state (``kernel.state_friction``):
    each passage's share of the nominal coefficients (file mean pressure, source
    temperatures) over its nominal ``mu(T) T/T_ref`` and ``p T/T_ref^2``, so that the
    weighted sums at the nominal state are 1."""
    gas = gas_properties(engine.gas.species)
    per = lumped_pressure_drop(engine)
    t_ref = 0.5 * (engine.hot_temperature + engine.cold_temperature)
    lam, tur = (sum(v[k] for v in per.values()) for k in (0, 1))
    for (lm, tr), t, fl, ft in zip(per.values(), passage_temperatures(engine),
                                   (FLH, FLR, FLK), (FTH, FTR, FTK), strict=True):
        p[fl] = lm / lam / (float(gas.viscosity(t)) * t / t_ref) if lam > 0.0 else 0.0
        p[ft] = tr / tur / (engine.gas.mean_pressure * t / t_ref**2) if tur > 0.0 else 0.0
    p[[MUKIND, MUA, MUB, MUT0, MUS]] = gas.viscosity_law.coefficients
    p[[TFH, TFK]] = engine.hot_temperature, engine.cold_temperature


def _fill_load(p: np.ndarray, engine: Engine) -> None:
    load = engine.load
    if isinstance(load, AlternatorLoad):
        p[LKIND] = 1.0
        p[[KEMF, RCOIL, LCOIL, RLOAD]] = (load.emf_constant, load.coil_resistance,
                                          load.coil_inductance, load.resistance)
        p[CTUNE] = load.tuning_capacitance or 0.0
        p[[LNS, LND]] = 1.0, 1.0
    else:
        p[LKIND] = 0.0
        p[[LS, LNS, LD, LND]] = (load.stiffness, load.stiffness_exponent, load.damping,
                                 load.damping_exponent)


def _fill_spring_walls(p: np.ndarray, engine: Engine) -> None:
    """``(gamma - 1) T_w H_1 / V`` of gas spring and bounce space (physics/walls.py), whose
    ``eps = EGS w^(e - 1) (1 + i) / p`` the kernel takes at its frequency; the film ``H_1``
    and the wall temperature of the expansion and compression spaces (the kernel takes
    ``eps`` at their gas's temperature and pressure)."""
    gamma = gas_properties(engine.gas.species).gamma
    walls = space_walls(engine)
    for name, (i_h, i_t) in (("expansion", (HWE, TWE)), ("compression", (HWC, TWC))):
        wall = walls[name]
        p[[i_h, i_t]] = film(engine, wall, 1.0), wall.temperature
    for name, slot in (("gas_spring", EGS), ("bounce", EB)):
        wall = walls[name]
        if wall is not None:
            p[slot] = (gamma - 1.0) * wall.temperature * film(engine, wall, 1.0) / wall.volume


def _fill_seals(p: np.ndarray, engine: Engine) -> None:
    """Seal leak conductances ``K rho/mu`` (mass) and ``K/mu`` (volume) at the mean pressure
    (the mean density of the compression space at ``T_k`` and of the volume at its
    temperature, the viscosity at their mean temperature), ``dp/dm = n R T/V`` of the
    volumes, Couette drags."""
    gas = gas_properties(engine.gas.species)
    paths = seal_paths(engine)
    tk, r, pm = engine.cold_temperature, gas.gas_constant, engine.gas.mean_pressure
    for k, vol, i_g, i_q, i_kap in ((paths.piston, engine.bounce_space, GSB, QSB, KAPB),
                                    (paths.rod, engine.gas_spring, GSGS, QSGS, KAPGS)):
        mu = float(gas.viscosity(0.5 * (tk + vol.temperature)))
        p[i_g] = seal_mass_flow(k, pm / (r * tk), pm / (r * vol.temperature), mu, 1.0)
        p[i_q] = k / mu
        p[i_kap] = volume_exponent(vol, gas.gamma) * r * vol.temperature / vol.mean_volume
    p[CSP], p[CSR] = paths.piston_drag, paths.rod_drag
    p[QBS] = paths.body / float(gas.viscosity(0.5 * (engine.hot_temperature + tk)))


def _fill_heat_transfer(p: np.ndarray, engine: Engine) -> None:
    """Per-passage constants of the film coefficient at nominal gas properties.

    ``Re = m_dot * d_h / (mu A_free)`` and ``h A_w = Nu * k A_w / d_h``.
    """
    gas = gas_properties(engine.gas.species)
    heater, regen, cooler = engine_passages(engine)
    temps = (engine.hot_temperature, engine.regenerator_temperature, engine.cold_temperature)
    slots = ((REH, KAH), (RER, KAR), (REK, KAK))
    for passage, t, (i_re, i_ka) in zip((heater, regen, cooler), temps, slots, strict=True):
        mu = float(gas.viscosity(t))
        k = float(gas.conductivity(t, engine.gas.mean_pressure))
        p[i_re] = passage.hydraulic_diameter / (mu * passage.free_flow_area)
        p[i_ka] = k * passage.wetted_area / passage.hydraulic_diameter
    p[POR] = engine.regenerator.porosity
    p[[NUA, NUB]] = MATRIX_NUSSELT.get(engine.regenerator.matrix, MATRIX_NUSSELT["woven_screen"])
    p[CMAT] = engine.regenerator.matrix_heat_capacity
    p[PR] = gas.prandtl
    th, tk = engine.hot_temperature, engine.cold_temperature
    p[TRN] = engine.regenerator_temperature
    k_ratio = float(gas.conductivity(th, engine.gas.mean_pressure)
                    / gas.conductivity(tk, engine.gas.mean_pressure))
    p[KEXR] = math.log(k_ratio) / math.log(th / tk) if abs(th - tk) > 1e-9 * th else 0.0
    p[CH] = engine.heater.fluid_heat_capacity_rate or 0.0
    p[CK] = engine.cooler.fluid_heat_capacity_rate or 0.0
    for i, hx in ((GWH, engine.heater), (GWK, engine.cooler)):
        g = wall_conductance(hx)
        p[i] = 0.0 if math.isinf(g) else g


# --- fields the kernel reads directly -------------------------------------------------
def fast_index(path: str) -> int | None:
    """Array index of a field the kernel reads directly, or None."""
    name = _FAST_PATHS.get(path)
    return None if name is None else INDEX[name]


def set_fast(params: np.ndarray, path: str, value: float) -> bool:
    """Set a field in place in the array if it has a fast path; return whether it did."""
    i = fast_index(path)
    if i is None:
        return False
    if path == "load.tuning_capacitance" and not (value and math.isfinite(value)):
        value = 0.0
    params[i] = float(value)
    return True

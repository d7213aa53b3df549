"""Sizing of the bundled SPRE-class engine from its published rows.

Published (``shared/data/engines.md``): helium at 15 MPa, 105 Hz, T_h = 650 K with
temperature ratio 2, 12.5 kWe into a 1.66 ohm load from a linear alternator, a
very large (isothermal) bounce space, a gas-sprung displacer, and
``Psi_tr = 3.6e7 Pa s^2/m^6``. Everything else is estimated by the steps below;
``python -m freepiston.studies.spre_sizing`` prints every step and number, and
``docs/spre-sizing.md`` shows that output. The bundled ``engines/spre.toml`` holds
the rounded results (a test keeps the two in agreement).

1. Power chain: alternator efficiency 0.90 gives the mechanical power into the
   alternator ``P_m = P_e / 0.90``; the coil resistance follows from the same
   efficiency, ``R_c = R_L (1/0.90 - 1)``.
2. Swept volume from the West number ``W_n = 0.25``:
   ``P_m = W_n p f V_sw (T_h - T_k)/(T_h + T_k)``; with the design piston amplitude
   ``X_p = 10 mm`` (stroke 20 mm), ``A_p = V_sw / (2 X_p)``. Displacer bore = piston
   bore; rod/displacer diameter ratio 0.29 (that of the RE-1000).
3. Dead spaces by similarity with the RE-1000: every volume of the RE-1000 is
   scaled by the ratio of swept volumes, keeping exchanger lengths, wire diameter
   and porosity, so that dead-to-swept ratios (hence the pressure ratio) are the
   RE-1000's. The heater and cooler tube diameters are then chosen for a gas-side
   NTU of 3 at the design flow (mean |m'| = (2/pi) rho A_p X_p w, tube correlation
   of ``physics.correlations``): at 12 times the RE-1000's mass flow its tubes
   would leave the SPRE with NTU 1.0 (heater) and 0.1 (cooler).
4. Alternator: current amplitude ``I = sqrt(2 P_e / R_L)``; inductance for an
   electrical phase of ``atan(0.3)`` (``w L_c = 0.3 (R_c + R_L)``); EMF constant
   ``K = I |R_c + R_L + i w L_c| / (w X_p)``.
5. Masses from resonance at 105 Hz: the piston on the bounce space (isothermal,
   10 L), the working-gas spring of the Schmidt model and the alternator's
   stiffness, ``M_p = (k_b + k_w + S_alt) / w^2``; the displacer mass in the
   RE-1000's proportion to the piston's (0.069), and the gas-spring volume that
   puts the displacer's natural frequency on its gas spring at 105 Hz
   (the RE-1000's is at its running frequency).
6. Exchangers for 105 Hz. The RE-1000's passages, scaled in volume only, are
   built for 30 Hz and 7 MPa: at 105 Hz and 15 MPa the regenerator gas would relax
   towards the matrix temperature ten times more slowly relative to the cycle
   (``w tau_r`` 7.8 instead of 0.8), and the displacer would drag along more gas
   than its own mass through the long heater tubes. Both are linear effects of the
   ``thermal_lag`` and ``gas_inertia`` elements, which make the RE-1000-like file
   stall at every load. So: (a) the regenerator wire is scaled for the RE-1000's
   ``w tau_r`` (at its linear frequency) at 105 Hz (``tau_r ~ d^2`` at rest), the
   length with the wire (same laminar friction, ``~ L^2/(d^2 V)``) and the frontal
   area for the same volume; (b) heater and cooler tubes are shortened by one
   factor, volumes kept and diameters re-chosen for NTU 3, until the gas inertia on
   the displacer, ``N_dd = I_w (2 A_d - A_r)^2/4``, is the RE-1000's fraction of the
   displacer mass.
7. Stroke limits at 90 % of the mid-stroke lengths (as for the bundled RE-1000).
8. Design mode with every element on but the working spaces' wall heat transfer, the
   pressure drop at the gas state and the shared charge (:data:`DESIGN_ELEMENTS`; they
   came after the sizing): 12.5 kWe into
   1.66 ohm at 105 Hz,
   with the stroke ratio 1.2 and the phase 45 deg as design targets, for the four
   least-known estimates: the EMF constant, the piston mass, the gas-spring volume
   and the rod area. The steps above give its starting point; the checks solve the
   result again from scratch and give the onset loads. (The targets 1 and 60 deg
   of the linear sizing leave, under ``all``, a gas spring no larger than the rod's
   swept volume at the stroke limit: not a buildable spring.)

The RE-1000 reference is its tabulated input set (``RE1000_TABLE``), not the bundled
``re1000`` file. These are engineering estimates, not the SPRE's drawings.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from scipy.optimize import brentq

from ..engine import load_engine
from ..engine.model import Engine, circle_area
from ..linearized.elements import ELEMENT_NAMES
from ..physics.correlations import MATRIX_NUSSELT, lumped_inertance, regenerator_passage
from ..physics.gas import gas_properties
from ..physics.laws import matrix_nusselt, tube_nusselt

POWER_ELECTRIC = 12.5e3  # W
LOAD_RESISTANCE = 1.66  # ohm
FREQUENCY = 105.0  # Hz
MEAN_PRESSURE = 15e6  # Pa
HOT, COLD = 650.0, 325.0  # K
PSI_TR = 3.6e7  # Pa s^2/m^6
ALTERNATOR_EFFICIENCY = 0.90
WEST_NUMBER = 0.25
PISTON_AMPLITUDE = 0.010  # m
ROD_RATIO = 0.29
INDUCTIVE_RATIO = 0.3
BOUNCE_VOLUME = 10e-3  # m^3
DISPLACER_MASS_RATIO = 0.069
TARGET_NTU = 3.0
DESIGN_UNKNOWNS = ("load.emf_constant", "piston.mass", "gas_spring.mean_volume",
                   "displacer.rod_area")
DESIGN_STROKE_RATIO = 1.2
DESIGN_PHASE_DEG = 45.0
# the elements the file was sized with: every element but three that came after the sizing,
# the working spaces' wall heat transfer (its gas spring keeps its given damping, so the
# element's springs' part is off in it anyway), the pressure drop at the gas state
# (``friction_state``) and the springs' shared charge (``charge_exchange``); with them the
# design load runs otherwise (docs/spre-sizing.md)
DESIGN_ELEMENTS = ",".join(name for name in ELEMENT_NAMES
                           if name not in ("wall_heat_transfer", "friction_state",
                                           "charge_exchange", "passage_flows"))

# The RE-1000 as tabulated in shared/data/engines.md (Majidniya et al. 2019, Table 2),
# with the stroke limits at 90 % of its mid-stroke lengths: the reference of the
# similarity rules, kept here so that the SPRE sizing does not move with the bundled
# re1000 file (which describes a test run, not this table).
RE1000_TABLE = {
    "name": "re1000-table", "gas": {"species": "helium", "mean_pressure": "7.1 MPa"},
    "piston": {"mass": "6.2 kg", "diameter": "57.18 mm", "stroke_limit": "16.5 mm"},
    "displacer": {"mass": "0.426 kg", "diameter": "56.70 mm", "rod_diameter": "16.63 mm",
                  "stroke_limit": "16.7 mm"},
    "casing": {"fixed": True},
    "expansion_space": {"mid_stroke_length": "18.61 mm"},
    "compression_space": {"mid_stroke_length": "18.30 mm"},
    "heater": {"free_flow_area": "1.4898 cm^2", "hydraulic_diameter": "2.362 mm",
               "length": "183.4 mm", "wall_temperature": "814.3 K"},
    "regenerator": {"housing_area": "8.745 cm^2", "length": "64.4 mm",
                    "matrix": "woven_screen", "wire_diameter": "88.9 um", "porosity": 0.759,
                    "material": "stainless_steel"},
    "cooler": {"free_flow_area": "2.6163 cm^2", "wetted_area": "115.2 cm^2",
               "length": "79.2 mm", "wall_temperature": "322.8 K"},
    "gas_spring": {"mean_volume": "37.97 cm^3", "model": "adiabatic"},
    "bounce_space": {"mean_volume": "2615 cm^3", "model": "adiabatic"},
    "load": {"type": "dashpot", "damping": "580 N*s/m"},
}


@dataclass(frozen=True)
class Step:
    label: str
    value: float
    unit: str


def size_spre() -> tuple[dict, list[Step]]:
    """The SPRE-class engine's raw table (SI) and the sizing steps that led to it."""
    steps: list[Step] = []

    def note(label: str, value: float, unit: str) -> float:
        steps.append(Step(label, value, unit))
        return value

    omega = 2 * math.pi * FREQUENCY
    p_mech = note("1. mechanical power into the alternator", POWER_ELECTRIC
                  / ALTERNATOR_EFFICIENCY, "W")
    r_coil = note("1. coil resistance", LOAD_RESISTANCE * (1 / ALTERNATOR_EFFICIENCY - 1), "ohm")
    v_sw = note("2. piston swept volume (West number 0.25)", p_mech / (
        WEST_NUMBER * MEAN_PRESSURE * FREQUENCY * (HOT - COLD) / (HOT + COLD)), "m^3")
    a_p = note("2. piston area", v_sw / (2 * PISTON_AMPLITUDE), "m^2")
    d_p = note("2. piston (= displacer) diameter", math.sqrt(4 * a_p / math.pi), "m")

    ref = load_engine(RE1000_TABLE)
    scale = note("3. volume scale from the RE-1000", v_sw / (2 * ref.piston.area * 0.6
                                                           * ref.piston.stroke_limit), "")
    current = math.sqrt(2 * POWER_ELECTRIC / LOAD_RESISTANCE)
    note("4. current amplitude", current, "A")
    r_total = r_coil + LOAD_RESISTANCE
    l_coil = note("4. coil inductance", INDUCTIVE_RATIO * r_total / omega, "H")
    k_emf = note("4. EMF constant (design start)", current * math.hypot(r_total, omega * l_coil)
                 / (omega * PISTON_AMPLITUDE), "V*s/m")
    s_alt = note("5. alternator stiffness", k_emf**2 * omega**2 * l_coil
                 / (r_total**2 + (omega * l_coil) ** 2), "N/m")

    raw = _similar_engine(ref, scale, a_p, d_p, r_coil, l_coil, k_emf)
    trial = load_engine(raw)
    k_bounce = note("5. bounce-space stiffness (isothermal)",
                    MEAN_PRESSURE * a_p**2 / BOUNCE_VOLUME, "N/m")
    k_gas = note("5. working-gas stiffness (Schmidt, piston alone)",
                 MEAN_PRESSURE * a_p**2 / (COLD * trial.reduced_volume()), "N/m")
    m_p = note("5. piston mass for 105 Hz (design start)",
               (k_bounce + k_gas + s_alt) / omega**2, "kg")
    m_d = note("5. displacer mass", DISPLACER_MASS_RATIO * m_p, "kg")
    gamma = gas_properties("helium").gamma
    a_r = raw["displacer"]["rod_area"]
    v_gs = note("5. gas-spring volume for 105 Hz (design start)", gamma * MEAN_PRESSURE * a_r**2
                / (m_d * omega**2), "m^3")
    raw["piston"]["mass"] = m_p
    raw["displacer"]["mass"] = m_d
    raw["gas_spring"]["mean_volume"] = v_gs
    _regenerator_for_frequency(raw, ref, note)
    _exchanger_lengths_for_inertia(raw, ref, note)
    return _design_refinement(raw, note), steps


def _regenerator_for_frequency(raw: dict, ref, note) -> None:
    """Step 6a: the RE-1000's regenerator lag ``w tau_r`` at 105 Hz, at the same friction.

    At rest ``tau_r = m_r c_p/UA_r`` grows as the square of the wire diameter (the matrix
    Nusselt number is constant and ``UA_r ~ V/d^2``), so the wire is scaled by
    ``sqrt(lag_RE / lag)``. The gas volume is kept (dead-space similarity) and the
    length scaled with the wire, which keeps the laminar friction ``~ L^2/(d^2 V)``.
    """
    target = note("6. regenerator w tau_r, RE-1000 at its frequency",
                  regenerator_lag_number(ref, linear_frequency(ref)), "")
    regen = raw["regenerator"]
    lag = note("6. regenerator w tau_r, RE-1000 matrix at 105 Hz",
               regenerator_lag_number(load_engine(raw), FREQUENCY), "")
    scale = math.sqrt(target / lag)
    gross = regen["housing_area"] * regen["length"]
    regen["wire_diameter"] = note("6. regenerator wire diameter", scale
                                  * regen["wire_diameter"], "m")
    regen["length"] = note("6. regenerator length (friction kept)", scale * regen["length"], "m")
    regen["housing_area"] = note("6. regenerator frontal area (volume kept)",
                                 gross / regen["length"], "m^2")
    note("6. check: regenerator w tau_r at 105 Hz",
         regenerator_lag_number(load_engine(raw), FREQUENCY), "")


def _exchanger_lengths_for_inertia(raw: dict, ref, note) -> None:
    """Step 6b: heater and cooler tubes shortened by one factor, volumes kept and tube
    diameters re-chosen for NTU 3, until the gas inertia on the displacer is the same
    fraction of its mass as in the RE-1000."""
    target = note("6. gas inertia on the displacer / its mass, RE-1000",
                  displacer_inertia(ref) / ref.displacer.mass, "")
    lengths = {name: raw[name]["length"] for name in ("heater", "cooler")}
    volumes = {name: raw[name]["tube_count"] * raw[name]["length"]
               * circle_area(raw[name]["inner_diameter"]) for name in lengths}
    a_p = raw["piston"]["area"]

    def excess(log_factor: float) -> float:
        for name, length in lengths.items():
            hx = raw[name]
            hx["length"] = length * math.exp(log_factor)
            hx["inner_diameter"] = tube_diameter_for_ntu(volumes[name], hx["length"],
                                                         hx["wall_temperature"], a_p)
            hx["tube_count"] = volumes[name] / (hx["length"] * circle_area(hx["inner_diameter"]))
        return displacer_inertia(load_engine(raw)) / raw["displacer"]["mass"] - target

    note("6. same ratio with the RE-1000-length tubes", excess(0.0) + target, "")
    factor = math.exp(brentq(excess, math.log(0.02), 0.0, xtol=1e-10))
    excess(math.log(factor))
    note("6. heater and cooler length factor", factor, "")
    for name in lengths:
        note(f"6. {name} tubes: length", raw[name]["length"], "m")
        note(f"6. {name} tubes: inner diameter (NTU 3)", raw[name]["inner_diameter"], "m")
        note(f"6. {name} tubes: count", raw[name]["tube_count"], "")


def displacer_inertia(engine: Engine) -> float:
    """``N_dd = I_w (2 A_d - A_r)^2/4`` (kg): the circuit gas the displacer accelerates
    (docs/linearized.md, Section 4b)."""
    e = 2 * engine.displacer.area - engine.displacer.rod_area
    return lumped_inertance(engine) * e**2 / 4


def regenerator_lag_number(engine: Engine, frequency: float) -> float:
    """``w tau_r`` of the regenerator gas at rest, ``tau_r = m_r c_p/UA_r`` with the
    laminar limit of the matrix correlation (the ``thermal_lag`` element's relaxation)."""
    gas = gas_properties(engine.gas.species)
    passage = regenerator_passage(engine.regenerator)
    t, p = engine.regenerator_temperature, engine.gas.mean_pressure
    a, b = MATRIX_NUSSELT[passage.kind]
    ua = (matrix_nusselt(0.0, gas.prandtl, passage.porosity, a, b)
          * float(gas.conductivity(t, p)) * passage.wetted_area / passage.hydraulic_diameter)
    mass = float(gas.density(p, t)) * passage.volume
    return 2 * math.pi * frequency * mass * gas.cp / ua


def linear_frequency(engine: Engine) -> float:
    """Frequency (Hz) of the growing or decaying mode of the linear machine at rest."""
    from ..linearized.solver import machine

    return machine(engine, "none").linear_mode()[0].imag / (2 * math.pi)


def _design_refinement(raw: dict, note) -> dict:
    """Step 8: the design mode with every element on settles the four least-known
    estimates at the design load; the checks solve the result again from scratch."""
    from ..linearized import critical, design, steady

    result = design(load_engine(raw), POWER_ELECTRIC, FREQUENCY, DESIGN_UNKNOWNS,
                    elements=DESIGN_ELEMENTS, power_basis="electric",
                    stroke_ratio=DESIGN_STROKE_RATIO, phase_deg=DESIGN_PHASE_DEG)
    for path, unit in zip(DESIGN_UNKNOWNS, ("V*s/m", "kg", "m^3", "m^2"), strict=True):
        section, name = path.split(".")
        raw[section][name] = note(f"8. design mode: {path}", float(result.values[path]), unit)
    engine = load_engine(raw)
    note("8. gas-spring volume / rod volume at stroke limit", engine.gas_spring.mean_volume
         / (engine.displacer.rod_area * engine.displacer.stroke_limit), "")
    run = steady(engine, DESIGN_ELEMENTS).to_dict()
    for key, label, unit in (("frequency_hz", "frequency", "Hz"),
                             ("piston_amplitude_m", "piston amplitude", "m"),
                             ("displacer_amplitude_m", "displacer amplitude", "m"),
                             ("power_electric_w", "electric power", "W"),
                             ("efficiency", "efficiency", "")):
        note(f"8. check (design elements): {label}", run[key], unit)
    for label, elements in (("design elements", DESIGN_ELEMENTS), ("linear", "none")):
        check = critical(engine, "load.resistance", elements).to_dict()
        note(f"8. check: critical load ({label})", check["critical_value"], "ohm")
    return raw


def _similar_engine(ref, scale, a_p, d_p, r_coil, l_coil, k_emf) -> dict:
    """RE-1000 volumes scaled by ``scale``, SPRE bore, temperatures, pressure and load."""
    a_r = circle_area(ROD_RATIO * d_p)
    v_e = scale * ref.expansion_space.mid_stroke_volume
    v_c = scale * ref.compression_space.mid_stroke_volume

    def exchanger(hx, wall):
        volume = scale * hx.volume
        d = tube_diameter_for_ntu(volume, hx.length, wall, a_p)
        return {"tube_count": volume / (hx.length * circle_area(d)), "inner_diameter": d,
                "length": hx.length, "wall_temperature": wall}

    regen = ref.regenerator
    return {
        "name": "spre",
        "description": "SPRE-class 12.5 kWe engine with linear alternator (sized estimate)",
        "gas": {"species": "helium", "mean_pressure": MEAN_PRESSURE},
        "piston": {"mass": 1.0, "area": a_p, "stroke_limit": 0.9 * v_c / a_p},
        "displacer": {"mass": 1.0, "area": a_p, "rod_area": a_r,
                      "stroke_limit": 0.9 * v_e / a_p},
        "casing": {"fixed": True},
        "expansion_space": {"mid_stroke_volume": v_e},
        "compression_space": {"mid_stroke_volume": v_c},
        "heater": exchanger(ref.heater, HOT),
        "regenerator": {"housing_area": scale * regen.housing_area, "length": regen.length,
                        "matrix": regen.matrix, "wire_diameter": regen.wire_diameter,
                        "porosity": regen.porosity, "material": regen.material.name},
        "cooler": exchanger(ref.cooler, COLD),
        # seed 000's design mode takes the hysteresis damping as an input: none (the
        # override, so the wall heat transfer is not in the sizing; docs/spre-sizing.md)
        "gas_spring": {"mean_volume": 1.0, "model": "adiabatic", "hysteresis_damping": 0.0},
        "bounce_space": {"mean_volume": BOUNCE_VOLUME, "model": "isothermal"},
        "pressure_drop": {"turbulent": PSI_TR},
        "load": {"type": "alternator", "emf_constant": k_emf, "coil_resistance": r_coil,
                 "coil_inductance": l_coil, "resistance": LOAD_RESISTANCE},
    }


def tube_diameter_for_ntu(volume: float, length: float, temperature: float, piston_area: float,
                          ntu: float = TARGET_NTU) -> float:
    """Tube diameter giving the gas-side ``NTU = h A_w / (m' c_p)`` at the design flow.

    Volume and length fixed (so the free-flow area is too); ``A_w = 4 V / d``.
    NTU falls monotonically with ``d``; solved by bisection on ``log d``.
    """
    gas = gas_properties("helium")
    rho = float(gas.density(MEAN_PRESSURE, temperature))
    mu, k = float(gas.viscosity(temperature)), float(gas.conductivity(temperature, MEAN_PRESSURE))
    mdot = 2 / math.pi * rho * piston_area * PISTON_AMPLITUDE * 2 * math.pi * FREQUENCY
    area = volume / length

    def ntu_of(d: float) -> float:
        reynolds = mdot * d / (area * mu)
        h = tube_nusselt(reynolds, gas.prandtl) * k / d
        return h * 4 * volume / d / (mdot * gas.cp)

    lo, hi = 1e-5, 0.05
    for _ in range(80):
        mid = math.sqrt(lo * hi)
        lo, hi = (mid, hi) if ntu_of(mid) > ntu else (lo, mid)
    return math.sqrt(lo * hi)


def report() -> str:
    """The sizing steps and the resulting tables, as printed into ``docs/spre-sizing.md``."""
    from ..units import format_quantity

    raw, steps = size_spre()
    lines = []
    for s in steps:
        plain = s.unit in ("", "ohm", "A", "Hz")
        shown = f"{s.value:.4g}" if plain else format_quantity(s.value, s.unit)
        lines.append(f"{s.label:<52} {shown}{' ' + s.unit if plain and s.unit else ''}")
    for section, table in raw.items():
        if isinstance(table, dict):
            lines.append(f"[{section}] " + ", ".join(
                f"{k} = {v:.6g}" if isinstance(v, float) else f"{k} = {v}"
                for k, v in table.items()))
    return "\n".join(lines)


TARGET_GRID = ((1.0, 60.0), (1.0, 45.0), (1.2, 60.0), (1.2, 45.0), (1.2, 35.0), (1.4, 45.0))


def target_table() -> str:
    """The design mode of step 8 for other stroke-ratio and phase targets: what each
    leaves for the gas spring, and the efficiency (why 1.2 and 45 deg were chosen). Each
    design starts from the sized engine."""
    from ..errors import FreepistonError
    from ..linearized import design

    raw, _ = size_spre()
    start = load_engine(raw)
    lines = ["| stroke ratio | phase (deg) | V_gs / (A_r X_d,lim) | X_p (mm) "
             "| efficiency W_u/Q_h |", "|---|---|---|---|---|"]
    for ratio, phase in TARGET_GRID:
        try:
            d = design(start, POWER_ELECTRIC, FREQUENCY, DESIGN_UNKNOWNS, DESIGN_ELEMENTS,
                       "electric", stroke_ratio=ratio, phase_deg=phase)
        except FreepistonError as exc:
            lines.append(f"| {ratio:g} | {phase:g} | no solution ({exc}) | - | - |")
            continue
        spring = d.values["gas_spring.mean_volume"] / (
            d.values["displacer.rod_area"] * start.displacer.stroke_limit)
        run = d.result.to_dict()
        lines.append(f"| {ratio:g} | {phase:g} | {spring:.3g} | "
                     f"{1e3 * run['piston_amplitude_m']:.3g} | {run['efficiency']:.3g} |")
    return "\n".join(lines)


if __name__ == "__main__":  # pragma: no cover
    import sys

    print(target_table() if "--targets" in sys.argv[1:] else report())

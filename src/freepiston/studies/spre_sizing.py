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
6. Stroke limits at 90 % of the clearance lengths (as for the bundled RE-1000).
7. Design mode (seed 000, "Neglected Nonlinearities"): in the linear machine the
   design load is the critical one, so the linearized design mode, with all
   stabilizing elements off, solves Eqs. (28)-(31) and (41) for 12.5 kWe into
   1.66 ohm at 105 Hz, with the stroke ratio 1 and the phase 60 deg as design
   targets, for the four least-known estimates: the EMF constant, the piston mass,
   the gas-spring volume and the rod area. The steps above give its starting point.

These are engineering estimates, not the SPRE's drawings.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..engine import load_engine
from ..engine.model import circle_area
from ..physics.gas import gas_properties
from ..physics.laws import tube_nusselt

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
DESIGN_STROKE_RATIO = 1.0
DESIGN_PHASE_DEG = 60.0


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

    ref = load_engine("re1000")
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
    return _design_refinement(raw, note), steps


def _design_refinement(raw: dict, note) -> dict:
    """Step 7: the linear design mode settles the four least-known estimates."""
    from ..linearized import critical, design

    result = design(load_engine(raw), POWER_ELECTRIC, FREQUENCY, DESIGN_UNKNOWNS,
                    elements="none", power_basis="electric", stroke_ratio=DESIGN_STROKE_RATIO,
                    phase_deg=DESIGN_PHASE_DEG)
    for path, unit in zip(DESIGN_UNKNOWNS, ("V*s/m", "kg", "m^3", "m^2"), strict=True):
        section, name = path.split(".")
        raw[section][name] = note(f"7. design mode: {path}", float(result.values[path]), unit)
    amplitude = result.result.to_dict()["piston_amplitude_m"]
    note("7. design piston amplitude", amplitude, "m")
    check = critical(load_engine(raw), "load.resistance").to_dict()
    note("7. check: critical load of the linear machine", check["critical_value"], "ohm")
    note("7. check: its frequency", check["frequency_hz"], "Hz")
    return raw


def _similar_engine(ref, scale, a_p, d_p, r_coil, l_coil, k_emf) -> dict:
    """RE-1000 volumes scaled by ``scale``, SPRE bore, temperatures, pressure and load."""
    a_r = circle_area(ROD_RATIO * d_p)
    v_e = scale * ref.expansion_space.clearance_volume
    v_c = scale * ref.compression_space.clearance_volume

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
        "expansion_space": {"clearance_volume": v_e},
        "compression_space": {"clearance_volume": v_c},
        "heater": exchanger(ref.heater, HOT),
        "regenerator": {"housing_area": scale * regen.housing_area, "length": regen.length,
                        "matrix": regen.matrix, "wire_diameter": regen.wire_diameter,
                        "porosity": regen.porosity, "material": regen.material.name},
        "cooler": exchanger(ref.cooler, COLD),
        "gas_spring": {"mean_volume": 1.0, "model": "adiabatic"},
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


if __name__ == "__main__":  # pragma: no cover
    print(report())

"""Run #1011's measured motion imposed on the model: which body's balance fails, and by how much.

The free predictions of section 4.1 mix two questions: does the model's gas circuit
produce the test's forces at the test's motion, and do the bodies then settle at that
motion? Imposing the measured motion (the nodal ``kinematic`` mode, its periodic
state by harmonic balance) removes the second: the bodies' balance
(:func:`freepiston.harmonic.balance.body_balance`) gives the mass each body would need
to resonate at the measured frequency and the damping that would absorb the power the
gas gives it, to set against the engine's masses (docs/nodal.md, "The force balance at
an imposed motion"). The Schmidt analysis at the same motion, at
the test's own gas temperatures, is the closed-form reference of the gas circuit.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence

from ..engine.fields import with_field
from ..harmonic import HarmonicOptions, find_periodic_state
from ..harmonic.balance import body_balance
from ..physics.schmidt import schmidt_cycle
from ..results import PERIODIC
from .re1000_test import MEASURED, STROKE

PHASE = math.radians(MEASURED["phase_deg"])
# more unswept volume on the cold side: compression-space lengths at mid-stroke, m (file: 18.30 mm)
LENGTHS = (0.0283, 0.040, 0.055, 0.070, 0.085, 0.100)
FIELD = "compression_space.mid_stroke_length"


def imposed(engine, thermal: str = "normal") -> dict:
    """The nodal model at the measured motion, its periodic state by harmonic balance (on
    the engine's grid, at the solver's default N): its cycle and the bodies' balance."""
    options = HarmonicOptions(mode="kinematic", frequency=MEASURED["frequency_hz"],
                              piston_amplitude=STROKE, thermal=thermal,
                              displacer_amplitude=MEASURED["displacer_amplitude_m"],
                              phase=PHASE, stability=False)
    state = find_periodic_state(engine, options)
    if state.status != PERIODIC:
        return {"status": state.status, "message": state.message}
    return {"status": PERIODIC, "cycle": state.summary, "balance": body_balance(engine, state)}


def _schmidt_at_test_temperatures(engine):
    """Schmidt cycle at the measured motion, between the measured gas temperatures."""
    gas = with_field(with_field(engine, "heater.wall_temperature", MEASURED["T_e_k"]),
                     "cooler.wall_temperature", MEASURED["T_c_k"])
    return schmidt_cycle(gas, STROKE, MEASURED["displacer_amplitude_m"], PHASE,
                         MEASURED["frequency_hz"])


def balance_table(run: dict, schmidt, engine, isothermal: dict) -> list[str]:
    """The imposed motion's figures beside the engine's and the test's."""
    if run["status"] != PERIODIC:
        return [f"The kinematic run gives no steady state: {run['message']}"]
    p, d, c = run["balance"]["piston"], run["balance"]["displacer"], run["cycle"]
    iso = (f"{isothermal['balance']['piston'].required_mass_kg:.3g}"
           if isothermal["status"] == PERIODIC else isothermal["status"])
    w = 2.0 * math.pi * MEASURED["frequency_hz"]
    rows = [
        ("piston: gas stiffness (N/m)", f"{p.gas_stiffness_n_per_m:.0f}",
         f"{engine.piston.mass * w**2:.0f} (m w^2 with the file's {engine.piston.mass:g} kg)"),
        ("piston: mass that resonates at 30.1 Hz (kg)", f"{p.required_mass_kg:.3g}",
         f"{engine.piston.mass:g} (the file)"),
        ("piston: the same with every cell isothermal at its wall (kg)", iso,
         f"{engine.piston.mass:g} (the limit of perfect wall heat transfer)"),
        ("piston: frequency of the file's piston on this gas (Hz)",
         f"{p.free_frequency_hz:.1f}", f"{MEASURED['frequency_hz']:g} (test)"),
        ("piston: power from the gas (W)", f"{p.gas_power_w:.0f}",
         f"{MEASURED['power_useful_w']:.0f} to the dashpot (test), plus friction"),
        ("displacer: mass that resonates at 30.1 Hz (kg)", f"{d.required_mass_kg:.3g}",
         f"{engine.displacer.mass:g} (the file, test)"),
        ("displacer: power from the gas (W)", f"{d.gas_power_w:.0f}", "- (not measured)"),
        ("displacer: damping that absorbs it (N s/m)", f"{d.required_damping_n_s_per_m:.1f}",
         f"{d.damping_n_s_per_m:.4g} (the file's calibrated value)"),
        ("working-space pressure amplitude (MPa)", f"{1e-6 * c.pressure_amplitude_pa:.3g}",
         f"{1e-6 * schmidt.pressure_amplitude:.3g} (Schmidt, test's gas temperatures)"),
        ("indicated power (W)", f"{c.power_indicated_w:.0f}",
         f"{schmidt.indicated_power:.0f} (Schmidt, test's gas temperatures)"),
        ("heat input (W)", f"{c.heat_in_w:.0f}", f"{MEASURED['heat_in_w']:.0f} (test)"),
    ]
    return ["| at the test's motion | nodal model | reference |", "|---|---|---|",
            *[f"| {a} | {b} | {r} |" for a, b, r in rows]]


def dead_volume_runs(engine, lengths: Sequence[float] = LENGTHS) -> list[tuple]:
    """``(mid-stroke length, imposed run)``: the file's, then more unswept volume cold side."""
    base = engine.compression_space.mid_stroke_volume / engine.piston.area
    return [(base, imposed(engine))] + [(length, imposed(with_field(engine, FIELD, length)))
                                        for length in lengths]


def dead_volume_rows(engine, runs: Sequence[tuple]) -> list[str]:
    """The imposed motion's figures against the compression space's mid-stroke length."""
    area, base = engine.piston.area, runs[0][0]
    lines = ["| compression space at mid-stroke (mm) | unswept volume added (cm^3) | piston mass "
             "needed (kg) | displacer damping needed (N s/m) | pressure amplitude (MPa) | "
             "indicated power (W) | heat input (W) | heat rejected (W) |",
             "|---|---|---|---|---|---|---|---|"]
    for length, run in runs:
        if run["status"] != PERIODIC:
            lines.append(f"| {1e3 * length:.1f} | - | {run['status']} | | | | | |")
            continue
        p, d, c = run["balance"]["piston"], run["balance"]["displacer"], run["cycle"]
        lines.append(f"| {1e3 * length:.1f} | {1e6 * area * (length - base):.1f} | "
                     f"{p.required_mass_kg:.3g} | {d.required_damping_n_s_per_m:.1f} | "
                     f"{1e-6 * c.pressure_amplitude_pa:.3g} | {c.power_indicated_w:.0f} | "
                     f"{c.heat_in_w:.0f} | {c.heat_out_w:.0f} |")
    return lines


def section_lines(engine) -> list[str]:
    """Markdown of section 4.5 for the test engine (the section's, with its overrides)."""
    runs = dead_volume_runs(engine)
    run = runs[0][1]
    isothermal = imposed(engine, "isothermal")
    schmidt = _schmidt_at_test_temperatures(engine)
    xd = f"{1e3 * MEASURED['displacer_amplitude_m']:.5g} mm"
    lines = [f"The measured motion (30.1 Hz, piston 14.0 mm, displacer {xd} leading by "
             "57.5 deg) imposed on the nodal model, its periodic state by harmonic balance on "
             "the file's grid (`freepiston periodic re1000 --mode kinematic --frequency "
             f"\"30.1 Hz\" --piston-amplitude \"14 mm\" --displacer-amplitude \"{xd}\" "
             "--phase 57.5 --no-stability`): the gas forces are then "
             "outputs, and the balance of each body says what a free engine would need to "
             "run this motion (docs/nodal.md, \"The force balance at an imposed motion\").", "",
             *balance_table(run, schmidt, engine, isothermal), ""]
    lines += _reading(runs, engine, isothermal)
    lines += ["", "The same motion with more unswept volume on the cold side (the compression "
              "space lengthened at mid-stroke; a diagnosis, not an input of the file):", "",
              *dead_volume_rows(engine, runs)]
    return lines


def balance_closes(runs: Sequence[tuple], engine) -> dict[str, float] | None:
    """Where the piston's balance closes (its mass needed equals the file's), interpolated
    linearly between the two runs that bracket it: the mid-stroke length (m), the unswept
    volume added (m^3) and the heat in and rejected there (W); None if no pair brackets."""
    rows = [(length, run["balance"]["piston"].required_mass_kg / engine.piston.mass,
             run["cycle"]) for length, run in runs if run["status"] == PERIODIC]
    for (la, ma, ca), (lb, mb, cb) in itertools.pairwise(rows):
        if (ma - 1.0) * (mb - 1.0) <= 0.0 and ma != mb:
            f = (ma - 1.0) / (ma - mb)
            length = la + f * (lb - la)
            return {"length_m": length,
                    "added_m3": engine.piston.area * (length - runs[0][0]),
                    "heat_in_w": ca.heat_in_w + f * (cb.heat_in_w - ca.heat_in_w),
                    "heat_out_w": ca.heat_out_w + f * (cb.heat_out_w - ca.heat_out_w)}
    return None


def _reading(runs: Sequence[tuple], engine, isothermal: dict) -> list[str]:
    run = runs[0][1]
    if any(r["status"] != PERIODIC for r in (run, isothermal)):
        return []
    iso = isothermal["balance"]["piston"].required_mass_kg / engine.piston.mass
    p, d = run["balance"]["piston"], run["balance"]["displacer"]
    unswept = 1e6 * engine.working_gas_volume
    stiffer = p.gas_stiffness_n_per_m / (engine.piston.mass * (2 * math.pi * p.frequency_hz) ** 2)
    text = (f"The displacer's balance closes: at the test's motion it needs "
            f"{d.required_mass_kg:.3g} kg to resonate, against its {engine.displacer.mass:g} "
            "kg: with the test's motion, the gas spring, the rod and the working-gas forces on "
            "it give the test's frequency. The piston's does not: it would need "
            f"{p.required_mass_kg:.3g} kg "
            f"({p.required_mass_kg / engine.piston.mass:.2f} times its mass), or, the other "
            f"way round, the file's piston on this gas runs at {p.free_frequency_hz:.1f} Hz. "
            f"The working gas is a spring on the piston {stiffer:.2f} times as stiff as the "
            "test's, "
            "and the same pressure swing drives the displacer and gives the power and heat "
            "above the test's. A pressure swing that is too large at the test's own "
            "motion and gas temperatures points at the gas circuit's inputs (the unswept "
            "volume), not at the solvers (the Schmidt column is the closed form at the same "
            "motion; the model's spaces are closer to adiabatic than Schmidt's, hence its "
            "larger swing). Perfect heat transfer to the walls (every cell isothermal, the "
            "limit of the working spaces' wall heat transfer, whose correlation the model "
            f"has) leaves the piston needing {iso:.2f} times its mass.")
    closes = balance_closes(runs, engine)
    if closes is None:
        return [text]
    heat_in, heat_out = closes["heat_in_w"], closes["heat_out_w"]
    return [text, "", "More unswept volume lowers the swing (table below). The piston's "
            f"balance closes with the compression space {1e3 * closes['length_m']:.0f} mm "
            f"long at mid-stroke, {1e6 * closes['added_m3']:.0f} cm^3 added (interpolated "
            f"between the rows), against the {unswept:.0f} cm^3 of unswept volume the file's "
            "working gas has. There, at the test's motion, the model takes "
            f"{heat_in:.0f} W of heat ({heat_in / MEASURED['heat_in_w'] - 1:+.0%} from the "
            f"test's {MEASURED['heat_in_w']:.0f} W) and rejects {heat_out:.0f} W "
            f"({heat_out / MEASURED['heat_out_w'] - 1:+.0%} from "
            f"{MEASURED['heat_out_w']:.0f} W): one missing volume of the size of all the "
            "unswept volume the tabulated geometry lists accounts for the frequency and the "
            "heat flows together. It is a diagnosis, not an input: no source gives such a "
            "volume (headers, manifolds, ducts, where it sits changes the figures), and the "
            "test engine's one calibrated input is the displacer damping."]

"""Where the two solvers part: onset at rest and the energy balance at one motion.

Two diagnostics of the cross-validation report (docs/validation.md), each cheap and
each aimed at one question:

* **at rest** (:func:`onset_table`): at vanishing stroke the equivalent linearization
  is exact, so the onset eigenvalues of the two solvers (:mod:`.onset`) differ only by
  their linear physics; a ladder of settings shows which physics makes a gap;
* **at the linearized motion** (:func:`energy_check`): the nodal model driven
  kinematically through the motion the linearized model predicts for its steady state
  (its periodic state by harmonic balance).
  There the load takes the same power from both; the nodal model's gas power minus its
  losses says whether that motion would grow or decay in it, and which term differs
  (the indicated power of the working gas, or the flow friction, whose lumped law acts
  on one circuit flow where the nodal flows differ along the circuit).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..engine import load_engine
from ..errors import SolverError
from .onset import compare_onset

# label, linearized elements, nodal options (as NodalOptions keywords; none: the file's grid)
ONSET_LADDER: tuple[tuple[str, str, dict], ...] = (
    ("matched", "matched", {"physics": "matched"}),
    ("full", "all", {}),
    ("full, nodal on a coarse 1/4/1 grid", "all",
     {"heater_cells": 1, "regenerator_cells": 4, "cooler_cells": 1}),
    ("full; linearized: seed 000's elements", "seed", {}),
)


def onset_rows(engine: str, matched_elements: str, overrides: tuple = ()) -> list[list[str]]:
    """One row per rung of :data:`ONSET_LADDER` for ``engine`` (with the fields
    ``overrides`` set; formatted cells)."""
    from ..nodal import NodalOptions

    eng = load_engine(engine, overrides=dict(overrides))
    rows = []
    for label, elements, opts in ONSET_LADDER:
        elements = matched_elements if elements == "matched" else elements
        c = compare_onset(eng, elements, NodalOptions(**opts))
        lin, nl = c.linearized, c.nodal
        rows.append([label, f"`{elements}`", f"{lin.frequency_hz:.4g}", f"{nl.frequency_hz:.4g}",
                     f"{100 * c.frequency_difference:+.2f}", f"{lin.growth_rate:.3g}",
                     f"{nl.growth_rate:.3g}", f"{lin.stroke_ratio:.3g}", f"{nl.stroke_ratio:.3g}",
                     f"{lin.phase_deg:.1f}", f"{nl.phase_deg:.1f}",
                     f"{lin.phase_deg - nl.phase_deg:+.2f}"])
    return rows


ONSET_HEAD = ("setting", "linearized elements", "f lin (Hz)", "f nl (Hz)", "diff (%)",
              "growth lin (1/s)", "growth nl (1/s)", "X_d/X_p lin", "X_d/X_p nl",
              "phase lin (deg)", "phase nl (deg)", "diff (deg)")


def onset_table(engine: str, matched_elements: str, overrides: tuple = ()) -> list[str]:
    """Markdown table of the onset ladder of ``engine``."""
    lines = [f"### {engine}, at rest", "", "| " + " | ".join(ONSET_HEAD) + " |",
             "|" + "---|" * len(ONSET_HEAD)]
    lines += ["| " + " | ".join(row) + " |"
              for row in onset_rows(engine, matched_elements, overrides)]
    return [*lines, ""]


@dataclass(frozen=True)
class EnergyCheck:
    """Cycle powers (W) of both solvers at the linearized steady motion of one load."""

    value: float
    load_w: float
    gas_lin_w: float  # W_t: the working gas' indicated power, flow friction included
    gas_nl_w: float  # nodal P_ind + its flow dissipation: the same quantity
    flow_lin_w: float  # the friction's mean power on the bodies (Psi_wl V_max^2 / 2, one flow)
    flow_nl_w: float
    other_lin_w: float  # hysteresis (dampers or wall heat transfer) and mechanical dampers
    other_nl_w: float

    @property
    def surplus_nl_w(self) -> float:
        """What the nodal gas delivers beyond load and losses at this motion (the
        linearized model's surplus is zero: it is its steady state)."""
        return self.gas_nl_w - self.flow_nl_w - self.load_w - self.other_nl_w

    def cells(self) -> list[str]:
        return [f"{self.value:.4g}", f"{self.load_w:.4g}", f"{self.gas_lin_w:.4g}",
                f"{self.gas_nl_w:.4g}", f"{self.flow_lin_w:.4g}", f"{self.flow_nl_w:.4g}",
                f"{self.other_lin_w:.3g}", f"{self.other_nl_w:.3g}",
                f"{self.surplus_nl_w:+.4g}",
                f"{100 * self.surplus_nl_w / self.load_w:+.2f}"]


ENERGY_HEAD = ("load", "load power (W)", "gas lin (W)", "gas nl (W)", "flow lin (W)",
               "flow nl (W)", "other lin (W)", "other nl (W)", "nl surplus (W)",
               "surplus / load (%)")


def energy_check(engine: str, param: str, value: float, elements: str, physics: str,
                 overrides: tuple[tuple[str, object], ...] = ()) -> EnergyCheck | None:
    """Drive the nodal model (``physics``, the engine's grid) through the linearized steady
    motion at ``param = value`` (with the fixed ``overrides``), its periodic state by
    harmonic balance in the kinematic mode; None if the linearized model has no steady
    state there, :class:`~freepiston.errors.SolverError` if the harmonic balance fails."""
    from ..harmonic import HarmonicOptions, find_periodic_state
    from ..linearized.solver import steady

    eng = load_engine(engine, overrides={**dict(overrides), param: value})
    lin = steady(eng, elements)
    if lin.status != "ok":
        return None
    d = lin.to_dict()
    state = find_periodic_state(eng, HarmonicOptions(
        mode="kinematic", physics=physics, frequency=d["frequency_hz"],
        piston_amplitude=d["piston_amplitude_m"], displacer_amplitude=d["displacer_amplitude_m"],
        phase=math.radians(d["phase_deg"]), stability=False))
    if state.summary is None:
        raise SolverError(state.status, f"the nodal model driven through the linearized "
                          f"motion at {param} = {value:.6g} has no periodic state by harmonic "
                          f"balance ({state.message}; tried: " + "; ".join(state.tried) + ")")
    nodal = state.summary
    coef = d["coefficients"]
    flow_lin = coef["W_flow"]
    return EnergyCheck(value, d["power_useful_w"], d["power_indicated_w"],
                       nodal.power_indicated_w + nodal.power_dissipated_w, flow_lin,
                       nodal.power_dissipated_w, d["power_dissipated_w"] - flow_lin,
                       nodal.power_mechanical_loss_w + nodal.power_hysteresis_gas_spring_w
                       + nodal.power_hysteresis_bounce_w)


def energy_table(checks: list[EnergyCheck]) -> list[str]:
    lines = ["| " + " | ".join(ENERGY_HEAD) + " |", "|" + "---|" * len(ENERGY_HEAD)]
    return [*lines, *("| " + " | ".join(c.cells()) + " |" for c in checks), ""]

"""What lumping costs and what linearization costs: ``freepiston validate --section harmonic``.

Five solutions of each bundled engine at its own operating point, side by side:

* the seed's **lumped** model, linearized (``freepiston steady``, elements ``all``);
* **N = 1**: harmonic balance of the full nodal model with one harmonic, the equivalent
  linearization of every cell's friction and heat transfer (docs/harmonic.md, section 1),
  on the engine's default (converged) grid;
* **converged N**: the same at :data:`CONVERGED_HARMONICS`;
* the converged N and **shooting** (``freepiston limit-cycle``) on the coarse
  :data:`COARSE` grid: shooting takes minutes on the converged grid, seconds there.

Lumped against N = 1 share the linearization and differ in the lumping; N = 1 against
the converged N share the nodal model and differ in the linearization; the converged N
on the coarse grid against it on the default grid is what the grid costs; the converged
N against shooting on the coarse grid is the check of the method (the two solve the
same model).
"""

from __future__ import annotations

import datetime as _dt
import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from ..engine import load_engine
from ..engine.loading import cell_overrides
from .validation import Quantity, difference

CONVERGED_HARMONICS = 16
COARSE = "1/4/1"  # heater/regenerator/cooler cells of the method's cross-check
COLUMNS = ("lumped", "N = 1", f"N = {CONVERGED_HARMONICS}",
           f"N = {CONVERGED_HARMONICS}, {COARSE}", f"shooting, {COARSE}")
QUANTITIES = (
    Quantity("frequency_hz", "frequency (Hz)", 1.0, "pct"),
    Quantity("piston_amplitude_m", "piston amplitude (mm)", 1e3, "pct"),
    Quantity("displacer_amplitude_m", "displacer amplitude (mm)", 1e3, "pct"),
    Quantity("phase_deg", "phase, displacer leading (deg)", 1.0, "abs"),
    Quantity("power_indicated_w", "indicated power (W)", 1.0, "pct"),
    Quantity("power_useful_w", "useful power (W)", 1.0, "pct"),
    Quantity("heat_in_w", "heat in (W)", 1.0, "pct"),
    Quantity("efficiency", "efficiency", 1.0, "pct"),
)
# (label, the column compared, the column it is compared against)
STEPS = (("lumping", "lumped", "N = 1"),
         ("linearization", "N = 1", COLUMNS[2]),
         ("grid", COLUMNS[3], COLUMNS[2]),
         ("method", COLUMNS[3], COLUMNS[4]))


@dataclass
class Solution:
    """One solver's figures (the JSON keys of its result) and its status and message."""

    name: str
    data: Mapping[str, object]

    @property
    def status(self) -> str:
        return str(self.data.get("status"))

    def value(self, key: str) -> float | None:
        v = self.data.get(key)
        return float(v) if isinstance(v, int | float) and math.isfinite(v) else None


def solutions(engine_name: str) -> dict[str, Solution]:
    """The solutions of :data:`COLUMNS` of the bundled engine ``engine_name``."""
    from ..harmonic import HarmonicOptions, find_periodic_state
    from ..limit_cycle import find_limit_cycle
    from .targets import linearized_run

    engine = load_engine(engine_name)
    coarse = load_engine(engine_name, overrides=cell_overrides(COARSE))
    lumped, _ = linearized_run()(engine, None)
    runs = {"lumped": in_the_load(lumped)}
    for name, n, eng in zip(COLUMNS[1:4], (1, CONVERGED_HARMONICS, CONVERGED_HARMONICS),
                            (engine, engine, coarse), strict=True):
        runs[name] = find_periodic_state(eng, HarmonicOptions(harmonics=n,
                                                              stability=False)).to_dict()
    runs[COLUMNS[4]] = find_limit_cycle(coarse).to_dict()
    return {name: Solution(name, data) for name, data in runs.items()}


def in_the_load(lumped: Mapping[str, object]) -> dict[str, object]:
    """The lumped result with the nodal model's meaning of ``power_useful_w`` and
    ``efficiency``: the power into the load and that over the heat in (the lumped model's
    own are at the piston, an alternator's coil loss included)."""
    data = dict(lumped)
    electric, heat = data.get("power_electric_w"), data.get("heat_in_w")
    if isinstance(electric, int | float) and isinstance(heat, int | float) and heat > 0:
        data["power_useful_w"], data["efficiency"] = electric, electric / heat
    return data


def _cell(value: float | None, scale: float) -> str:
    return "-" if value is None else f"{value * scale:.5g}"


def _step(sols: Mapping[str, Solution], q: Quantity, a: str, b: str) -> float | None:
    return difference(sols[a].value(q.key), sols[b].value(q.key), q.difference)


def _format(diff: float | None, q: Quantity) -> str:
    if diff is None:
        return "-"
    return f"{diff:+.2f} %" if q.difference == "pct" else f"{diff:+.2f} deg"


def table(sols: Mapping[str, Solution]) -> list[str]:
    """Markdown: one row a quantity, one column a solver, then the three differences."""
    head = ["", *COLUMNS, *(f"{label}: {a} - {b}" for label, a, b in STEPS)]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head),
             "| status | " + " | ".join(sols[c].status for c in COLUMNS) + " |"
             + " |" * len(STEPS)]
    for q in QUANTITIES:
        cells = [q.label, *(_cell(sols[c].value(q.key), q.scale) for c in COLUMNS)]
        cells += [_format(_step(sols, q, a, b), q) for _, a, b in STEPS]
        lines.append("| " + " | ".join(cells) + " |")
    return lines


def status_notes(sols: Mapping[str, Solution]) -> list[str]:
    """A line for each solution that is not ``ok``: its status and message (its figures
    are those of the orbit it found, e.g. one beyond a stroke limit)."""
    return [f"- {s.name}: **{s.status}**: {s.data.get('message', '')}"
            for s in sols.values() if s.status != "ok"]


def verdict(engine: str, sols: Mapping[str, Solution]) -> str:
    """What lumping and linearization cost on ``engine``, from the largest relative
    differences of the powers and heat in, and of frequency and amplitudes."""
    keys = {"power and heat": ("power_indicated_w", "power_useful_w", "heat_in_w"),
            "frequency and amplitudes": ("frequency_hz", "piston_amplitude_m",
                                         "displacer_amplitude_m")}
    parts, worst = [], {}
    for label, a, b in STEPS:
        costs = []
        for group, names in keys.items():
            diffs = [abs(d) for q in QUANTITIES if q.key in names
                     if (d := _step(sols, q, a, b)) is not None]
            if diffs:
                costs.append(f"{max(diffs):.2g} % in {group}")
                worst[(label, group)] = max(diffs)
        parts.append(f"{label} ({a} against {b}) up to " + (", ".join(costs) or "-"))
    line = f"- **{engine}**: " + "; ".join(parts) + "."
    lump, lin = worst.get(("lumping", "power and heat")), worst.get(("linearization",
                                                                     "power and heat"))
    if lump is not None and lin:
        line += (f" In power and heat, lumping costs {lump / lin:.2g} times what "
                 "linearization costs.")
    return line


INTRO = """## 5. What lumping costs, what linearization costs

Generated by `freepiston validate --section harmonic` ({date}, {minutes:.1f} min). Each
bundled engine at its own operating point (the file as it is): the seed's **lumped**
model linearized (`freepiston steady`, elements `all`); harmonic balance of the full
nodal model with **N = 1**, the equivalent linearization of every cell's friction, heat
transfer and enthalpy flux (`freepiston periodic --harmonics 1`, docs/harmonic.md); the
same at **N = {n}**, converged in N (docs/harmonic.md, section 4). These three on the
default grid of each engine's `[solver]` table, converged to 1 % in power and heat in
(`freepiston convergence`). The two nonlinear solvers of the same nodal model are
cross-checked on the coarse {coarse} grid (`--cells {coarse}`), where the nodal limit
cycle by **shooting** (`freepiston limit-cycle`) takes seconds instead of minutes: the
same N = {n} there, and shooting.

*lumped - N = 1* shares the linearization and differs in the lumping (one gas
temperature per exchanger, lumped heat transfer and friction laws, Eqs. 9 and 43-44 of
seed 000); *N = 1 - N = {n}*
shares the nodal model and differs in the linearization (the harmonics of motion,
pressure and flow); *grid* is what the coarse grid costs at N = {n}; *method* solves
the same model on the same grid two ways, the check of the method. *Useful power* is the
power into the load, for an alternator the load resistance's `R i^2` in every column
(the lumped model's `power_electric_w`), and *efficiency* that over the heat in.
Differences relative to the second column named (%), absolute for the phase. A solver
whose status is not
`ok` is listed below its table with its message; its figures are those of the orbit it
found.
"""


def section(engines: Sequence[str]) -> list[str]:
    """The Markdown lines of the section (runs every solve)."""
    clock = time.perf_counter()
    body, verdicts = [], []
    for engine in engines:
        sols = solutions(engine)
        notes = status_notes(sols)
        body += [f"### 5.{len(verdicts) + 1} {engine}", "", *table(sols), ""]
        body += [*notes, ""] if notes else []
        verdicts.append(verdict(engine, sols))
    date = _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%d %H:%M UTC")
    intro = INTRO.format(date=date, minutes=(time.perf_counter() - clock) / 60.0,
                         n=CONVERGED_HARMONICS, coarse=COARSE)
    return [intro, *body, f"### 5.{len(verdicts) + 1} Reading the differences", "",
            *verdicts]

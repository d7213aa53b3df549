"""Cross-validation of the two solvers on load sweeps: ``freepiston validate``.

For each engine the load is swept with the linearized and the nonlinear solver
under two comparisons:

* **matched physics**: the nodal model run under the linearized model's
  assumptions (``--physics matched``), against the linearized model with the
  elements that describe the same physics (:data:`MATCHED_ELEMENTS`), so that the
  difference measures the equivalent linearization alone;
* **full physics**: each solver at its best (nodal ``full``, linearized ``all``).

The report (Markdown) puts both results side by side with their differences and
checks the goals of the matched comparison over the points where both solvers
find a steady state.
"""

from __future__ import annotations

import datetime as _dt
import math
import shutil
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

from .methods import MethodUnavailableError, make_method
from .sweep import SweepSpec, linear_values, run_sweep

# the engine, the swept load field, the range (SI) scanned for its stable part, the unit label
CASES: dict[str, tuple[str, float, float, str]] = {
    "re1000": ("load.damping", 100.0, 5000.0, "N s/m"),
    "spre": ("load.resistance", 0.5, 10.0, "ohm"),
}
SCAN_POINTS = 41
MATCHED_ELEMENTS = "gas,gas_spring,bounce,pressure_drop,load,adiabatic"  # ideal exchangers
GOALS = {"frequency_pct": 1.0, "piston_pct": 5.0, "phase_deg": 3.0}


@dataclass(frozen=True)
class Quantity:
    key: str
    label: str
    scale: float
    difference: str  # "pct" (relative, %) or "abs"


QUANTITIES = (
    Quantity("frequency_hz", "f (Hz)", 1.0, "pct"),
    Quantity("piston_amplitude_m", "X_p (mm)", 1e3, "pct"),
    Quantity("displacer_amplitude_m", "X_d (mm)", 1e3, "pct"),
    Quantity("stroke_ratio", "X_d/X_p", 1.0, "pct"),
    Quantity("phase_deg", "phase (deg)", 1.0, "abs"),
    Quantity("power_useful_w", "W_u (W)", 1.0, "pct"),
)


def difference(lin: object, nl: object, kind: str) -> float | None:
    """Linearized minus nonlinear: relative (% of the nonlinear value) or absolute."""
    if not isinstance(lin, int | float) or not isinstance(nl, int | float):
        return None
    if not (math.isfinite(lin) and math.isfinite(nl)):
        return None
    if kind == "abs":
        return lin - nl
    return 100.0 * (lin - nl) / nl if nl else None


@dataclass
class Comparison:
    """One engine, one physics setting: the paired rows and the largest differences."""

    engine: str
    physics: str
    param: str
    unit: str
    pairs: list[tuple[Mapping[str, object], Mapping[str, object]]]
    skipped: str = ""
    note: str = ""

    def both_ok(self) -> list[tuple[Mapping[str, object], Mapping[str, object]]]:
        return [(a, b) for a, b in self.pairs if a["status"] == "ok" and b["status"] == "ok"]

    def worst(self) -> dict[str, float | None]:
        """Largest |difference| of each quantity over the points where both are ok."""
        out: dict[str, float | None] = {}
        for q in QUANTITIES:
            values = [difference(a[q.key], b[q.key], q.difference) for a, b in self.both_ok()]
            values = [abs(v) for v in values if v is not None]
            out[q.key] = max(values) if values else None
        return out

    def goals(self) -> list[str]:
        worst = self.worst()
        checks = (("frequency", worst["frequency_hz"], GOALS["frequency_pct"], "%"),
                  ("piston amplitude", worst["piston_amplitude_m"], GOALS["piston_pct"], "%"),
                  ("phase", worst["phase_deg"], GOALS["phase_deg"], " deg"))
        lines = []
        for name, value, goal, unit in checks:
            if value is None:
                lines.append(f"- {name}: no point where both solvers are steady")
            else:
                verdict = "met" if value <= goal else "NOT met"
                lines.append(f"- {name}: largest difference {value:.3g}{unit} "
                             f"(goal {goal:g}{unit}): {verdict}")
        return lines

    def markdown(self) -> list[str]:
        title = f"### {self.engine}, {self.physics} physics"
        if self.skipped:
            return [title, "", f"Not run: {self.skipped}", ""]
        head = [f"{self.param} ({self.unit})", "status lin / nl"]
        for q in QUANTITIES:
            d = "diff (%)" if q.difference == "pct" else "diff"
            head += [f"{q.label} lin", f"{q.label} nl", d]
        lines = [title, ""] + ([self.note, ""] if self.note else [])
        lines += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
        for a, b in self.pairs:
            cells = [f"{float(a['value']):.4g}", f"{a['status']} / {b['status']}"]
            both = a["status"] == b["status"] == "ok"  # differences only between steady states
            for q in QUANTITIES:
                diff = difference(a[q.key], b[q.key], q.difference) if both else None
                cells += [_num(a[q.key], q.scale), _num(b[q.key], q.scale),
                          "-" if diff is None else f"{diff:+.2f}"]
            lines.append("| " + " | ".join(cells) + " |")
        lines += ["", f"Status pairs (lin / nl): {self.status_pairs()}. Frequency gap at every "
                  f"point, whatever the status: {self.frequency_gap()}.", "",
                  f"Over the {len(self.both_ok())} points where both solvers reach a "
                  "steady state:", "", *self.goals(), ""]
        return lines

    def status_pairs(self) -> str:
        counts: dict[str, int] = {}
        for a, b in self.pairs:
            key = f"{a['status']} / {b['status']}"
            counts[key] = counts.get(key, 0) + 1
        return ", ".join(f"{k} x{v}" for k, v in counts.items()) or "none"

    def frequency_gap(self) -> str:
        gaps = [difference(a["frequency_hz"], b["frequency_hz"], "pct") for a, b in self.pairs]
        gaps = [g for g in gaps if g is not None]
        return f"{min(gaps):+.3g}% to {max(gaps):+.3g}%" if gaps else "none"


def _num(value: object, scale: float) -> str:
    if not isinstance(value, int | float) or not math.isfinite(value):
        return "-"
    return f"{value * scale:.4g}"


def stable_range(engine: str, elements: str, workers: int | None = None
                 ) -> tuple[float, float] | None:
    """The span of loads where the linearized model finds a steady state, scanned over
    the case's range (log-spaced); None if there is none."""
    param, lo, hi, _ = CASES[engine]
    spec = SweepSpec(engine, param, linear_values(lo, hi, SCAN_POINTS, "log"),
                     ("linearized",), elements)
    ok = [float(r["value"]) for r in run_sweep(spec, None, workers=workers, progress=False).rows
          if r["status"] == "ok"]
    return (min(ok), max(ok)) if ok else None


def compare(engine: str, physics: str, points: int, out: Path, workers: int | None,
            resume: bool = False) -> Comparison:
    """Sweep the load of ``engine`` with both solvers under ``physics``, over the
    linearized model's stable range (the whole scanned range if it has none)."""
    param, lo, hi, unit = CASES[engine]
    elements = MATCHED_ELEMENTS if physics == "matched" else "all"
    method = nonlinear_method(physics)
    try:
        make_method(method, elements, physics).check()
    except MethodUnavailableError as exc:
        return Comparison(engine, physics, param, unit, [], skipped=str(exc))
    span = stable_range(engine, elements, workers)
    note = "" if span else (f"The linearized model (elements `{elements}`) finds no steady "
                            f"state for {param} from {lo:g} to {hi:g} {unit}; the sweep "
                            "covers that whole range.")
    a, b = span if span else (lo, hi)
    spacing = "linear" if span else "log"
    spec = SweepSpec(engine, param, linear_values(a, b, points, spacing),
                     ("linearized", method), elements, physics, batch_size=points)
    folder = out / f"{engine}-{physics}"
    if not resume:  # the report is of the solvers as they are now
        shutil.rmtree(folder, ignore_errors=True)
    result = run_sweep(spec, folder, workers=workers, overwrite=True)
    lin, nl = result.by_method("linearized"), result.by_method(method)
    note = f"Nonlinear method: `{method}`. " + note
    return Comparison(engine, physics, param, unit, list(zip(lin, nl, strict=True)),
                      note=note.strip())


def nonlinear_method(physics: str) -> str:
    """The nonlinear solver at its best: the limit cycle by shooting with continuation
    (full physics, when available), else the nodal solver run to steady state."""
    if physics == "full":
        try:
            make_method("shooting").check()
        except MethodUnavailableError:
            return "nonlinear"
        return "shooting"
    return "nonlinear"


INTRO = """# Cross-validation: linearized against nonlinear

Generated by `freepiston validate` ({date}); do not edit by hand. The sweep files
are in `{out}` (one CSV per engine and physics, resumable).

Each table sweeps the load with the equivalent linearization (*lin*) and the
nodal model (*nl*): under matched physics integrated to its periodic steady
state (`nonlinear`), under full physics its limit cycle found by shooting with
continuation along the sweep (`shooting`, when available), over
the range where the linearized model finds a steady state (found by a scan of
the range in `freepiston.studies.validation.CASES`). Differences are *lin - nl*,
relative to the nodal value for frequency, amplitudes, stroke ratio and power,
and in degrees for the phase (displacer leading the piston), shown only where
both solvers reach a steady state (`ok`); elsewhere each solver's last values are
listed with its status. Amplitudes are half strokes relative to the casing.

* **Matched physics** runs the nodal model under the linearized model's
  assumptions (`freepiston simulate --physics matched`: same working-gas
  pressure model, lumped laminar + turbulent pressure-drop law, same gas-spring
  and load laws, exchangers as effective as the linearized ones), against the
  linearized model with elements `{matched}`; the difference then measures the
  equivalent linearization alone. Goals: frequency within {f:g}%, piston
  amplitude within {x:g}%, phase within {p:g} deg over the stable range.
* **Full physics** runs each solver at its best: nodal `full`, linearized `all`.

## Reading the differences

The linearization keeps only the fundamental of each motion and replaces every
nonlinear term by its describing-function coefficient; the nodal model carries
the harmonics, the gas inertia of each passage and the regenerator's thermal lag.
Near the critical load the amplitude is small and the two should agree closely;
near a collision the strokes are large, the harmonics grow and so does the gap.
At vanishing stroke the equivalent linearization is exact, so a frequency gap
that persists at small amplitude (or where the nodal model stalls) is not the
method's: it is a difference in the two models' *linear* physics (working-gas,
gas-spring or bounce-space stiffness, the load law, or leakage through the
centering ports), to be found by comparing the two at prescribed small motion.
Under full physics the nodal model also resolves the heat transfer and pressure
drop of each cell, which the linearized model lumps (seed 000 Eqs. 9, 43-44), so
larger differences there measure modelling, not the method.
"""


def run_validation(engines: Sequence[str], points: int, report: Path, out: Path,
                   workers: int | None = None, resume: bool = False) -> Path:
    """Run every comparison and write the Markdown report; return its path."""
    from ..errors import EngineInputError

    for name in engines:
        if name not in CASES:
            raise EngineInputError("--engines", name, "allowed: " + ", ".join(CASES))
    date = _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%d %H:%M UTC")
    lines = [INTRO.format(date=date, out=out, matched=MATCHED_ELEMENTS,
                          f=GOALS["frequency_pct"], x=GOALS["piston_pct"],
                          p=GOALS["phase_deg"])]
    for physics, title in (("matched", "## (a) Matched physics"),
                           ("full", "## (b) Full physics")):
        lines += [title, ""]
        for engine in engines:
            lines += compare(engine, physics, points, out, workers, resume).markdown()
    report.parent.mkdir(parents=True, exist_ok=True)
    report.write_text("\n".join(lines).rstrip() + "\n", encoding="utf-8")
    return report

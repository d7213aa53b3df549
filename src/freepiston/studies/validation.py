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
from itertools import groupby
from pathlib import Path

from ..engine import load_engine
from .methods import MethodUnavailableError, make_method
from .sweep import SweepSpec, linear_values, run_sweep

# the engine, the swept load field, the range (SI) scanned for its stable part, the unit label
CASES: dict[str, tuple[str, float, float, str]] = {
    "re1000": ("load.damping", 100.0, 5000.0, "N s/m"),
    "spre": ("load.resistance", 0.5, 10.0, "ohm"),
}
SCAN_POINTS = 41
Overrides = tuple[tuple[str, object], ...]  # (dotted field, value) pairs set on an engine
# the linearized elements of matched physics: all but heat_transfer and thermal_lag
MATCHED_ELEMENTS = "gas,gas_spring,bounce,pressure_drop,load,adiabatic,gas_inertia"
NONLINEAR_METHOD = "harmonic"
"""The sweep method the report names, under either physics: the nodal model's periodic
state by harmonic balance, continued along the load, on the engine's own (converged) grid,
where the time-domain solvers take minutes a point."""
GOALS = {"frequency_pct": 1.0, "piston_pct": 5.0, "phase_deg": 3.0}
# matched physics, a variant at smaller strokes: the RE-1000 with its pressure drop doubled
MATCHED_FRICTION_VARIANTS: dict[str, float] = {"re1000": 2.0}


def friction_variant(engine: str, factor: float, given: Overrides = ()
                     ) -> tuple[str, Overrides]:
    """``(label, overrides)``: the engine's lumped ``Psi_lm``, ``Psi_tr`` times ``factor``."""
    from ..physics.correlations import pressure_drop_coefficients

    lam, tur = pressure_drop_coefficients(load_engine(engine, overrides=dict(given)))
    return (f"pressure drop x{factor:g}", (("pressure_drop.laminar", factor * lam),
                                          ("pressure_drop.turbulent", factor * tur)))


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
    variant: str = ""
    overrides: tuple[tuple[str, object], ...] = ()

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
        title = f"### {self.engine}, {self.physics} physics" + (
            f", {self.variant}" if self.variant else "")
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


def stable_range(engine: str, elements: str, workers: int | None = None,
                 overrides: tuple[tuple[str, object], ...] = ()) -> tuple[float, float] | None:
    """The span of loads where the linearized model finds a steady state, scanned over
    the case's range (log-spaced): the run of steady points nearest to the file's load
    (a second branch elsewhere in the range is left out); None if there is none."""
    from ..engine.fields import field_value

    param, lo, hi, _ = CASES[engine]
    spec = SweepSpec(engine, param, linear_values(lo, hi, SCAN_POINTS, "log"),
                     ("linearized",), elements, overrides=overrides)
    rows = sorted(run_sweep(spec, None, workers=workers, progress=False).rows,
                  key=lambda r: float(r["value"]))
    runs = [[float(r["value"]) for r in run]
            for ok, run in groupby(rows, key=lambda r: r["status"] == "ok") if ok]
    if not runs:
        return None
    file_value = field_value(load_engine(engine, overrides=dict(overrides)), param)
    nearest = min(runs, key=lambda r: min(abs(math.log(v / file_value)) for v in r))
    return nearest[0], nearest[-1]


def compare(engine: str, physics: str, points: int, out: Path, workers: int | None,
            resume: bool = False, variant: str = "",
            overrides: Overrides = (), given: Overrides = ()) -> Comparison:
    """Sweep the load of ``engine`` (with the fields ``given`` on the command line and the
    fixed ``overrides`` of a ``variant``) with both solvers under ``physics``, over the
    linearized model's stable range (the whole scanned range if it has none)."""
    fixed, overrides = overrides, (*given, *overrides)
    param, lo, hi, unit = CASES[engine]
    elements = MATCHED_ELEMENTS if physics == "matched" else "all"
    method = NONLINEAR_METHOD
    try:
        make_method(method, elements, physics).check()
    except MethodUnavailableError as exc:
        return Comparison(engine, physics, param, unit, [], skipped=str(exc))
    span = stable_range(engine, elements, workers, overrides)
    note = "" if span else (f"The linearized model (elements `{elements}`) finds no steady "
                            f"state for {param} from {lo:g} to {hi:g} {unit}; the sweep "
                            "covers that whole range.")
    a, b = span if span else (lo, hi)
    spacing = "linear" if span else "log"
    spec = SweepSpec(engine, param, linear_values(a, b, points, spacing),
                     ("linearized", method), elements, physics, overrides, batch_size=points)
    suffix = f"-{variant.replace(' ', '-')}" if variant else ""
    folder = out / f"{Path(engine).stem}-{physics}{suffix}"  # a path as engine: its stem
    if not resume:  # the report is of the solvers as they are now
        shutil.rmtree(folder, ignore_errors=True)
    result = run_sweep(spec, folder, workers=workers, overwrite=True)
    lin, nl = result.by_method("linearized"), result.by_method(method)
    what = method_text(method, engine, overrides)
    note = f"Nonlinear method: `{method}`" + (f" ({what}). " if what else ". ") + note
    if variant:
        note = note.strip() + " Fixed: " + ", ".join(f"`{k} = {v:.4g}`" for k, v in fixed) + "."
    return Comparison(engine, physics, param, unit, list(zip(lin, nl, strict=True)),
                      note=note.strip(), variant=variant, overrides=overrides)


ONSET_INTRO = """## 1. At rest: onset eigenvalues

The dominant oscillatory eigenvalue `sigma + i w` of each solver at vanishing stroke
(`freepiston.studies.onset`): frequency, growth rate (> 0: the engine starts by
itself) and the displacer/piston ratio and phase of the mode, at the file's load.
The nodal value is that of the model linearized about its equilibrium (gas at rest,
bodies centred), by central differences."""


def onset_section(engines: Sequence[str], given: Overrides = ()) -> list[str]:
    """Section 1: the onset ladder of each engine and the matched critical loads."""
    from .agreement import onset_table

    lines = [ONSET_INTRO, ""]
    for engine in engines:
        lines += onset_table(engine, MATCHED_ELEMENTS, given)
        lines += critical_lines(engine, given)
    return lines


def critical_lines(engine: str, given: Overrides = ()) -> list[str]:
    """Critical loads (growth rate at rest zero) of both solvers under matched physics."""
    from ..errors import FreepistonError
    from ..linearized.solver import critical
    from ..nodal import NodalOptions
    from .onset import nodal_critical

    param, lo, hi, unit = CASES[engine]
    eng = load_engine(engine, overrides=dict(given))
    try:
        lin = critical(eng, param, MATCHED_ELEMENTS).value
        nl, _ = nodal_critical(eng, param, (lo, hi), NodalOptions(physics="matched"))
    except FreepistonError as exc:
        return [f"Critical {param} under matched physics: none found ({exc}).", ""]
    return [f"Critical {param} under matched physics (the load at which the engine at rest "
            f"starts by itself): linearized {lin:.5g} {unit}, nodal {nl:.5g} {unit} "
            f"({100 * (lin / nl - 1):+.2f} %).", ""]


def energy_section(comparison: Comparison, count: int = 3) -> list[str]:
    """The energy check at up to ``count`` loads where the linearized model is steady."""
    from ..errors import SolverError
    from .agreement import energy_check, energy_table

    values = [float(a["value"]) for a, _ in comparison.pairs if a["status"] == "ok"]
    if not values:
        return []
    picks = sorted({values[round(k * (len(values) - 1) / max(count - 1, 1))]
                    for k in range(count)})
    checks, failed = [], []
    for v in picks:
        try:
            checks.append(energy_check(comparison.engine, comparison.param, v,
                                       MATCHED_ELEMENTS, "matched",
                                       overrides=comparison.overrides))
        except SolverError as exc:
            failed.append(f"At {comparison.param} = {v:.4g} {comparison.unit}: {exc}.")
    name = comparison.engine + (f" ({comparison.variant})" if comparison.variant else "")
    return [f"Energy balance of {name} at the linearized steady motion (nodal "
            "model driven kinematically, its periodic state by harmonic balance; gas = "
            "indicated power with flow friction, other = hysteresis and mechanical dampers; "
            "the linearized surplus is zero):", "",
            *energy_table([c for c in checks if c is not None]), *failed,
            *([""] if failed else [])]


def method_text(method: str, engine: str, overrides: Overrides = ()) -> str:
    """What the sweep's nonlinear method runs, in words (its N and grid: harmonic balance;
    empty for another method)."""
    if method != "harmonic":
        return ""
    grid = load_engine(engine, overrides=dict(overrides)).solver.grid
    return (f"harmonic balance at N = {make_method(method).options.harmonics}, {grid} "
            "heater/regenerator/cooler cells, continued along the load")


INTRO = """# Cross-validation: linearized against nonlinear

Generated by `freepiston validate --out docs --sweeps {out}` ({date}); do not edit by
hand. The sweep files are in `{out}` (one CSV per engine and physics, resumable).

The nonlinear solver is the nodal model on each engine's default grid (its `[solver]`
table, converged to 1 % in power and heat in: `freepiston convergence`), its periodic
state found by harmonic balance at N = {n} (`freepiston sweep --method harmonic`:
each point continued from the previous one along the load, through folds; the sweep
rows carry no Floquet multipliers, so none are computed). Section 5 puts shooting
beside it.

Three checks, from the sharpest to the broadest:

1. **At rest** (section 1): the onset eigenvalue of each solver (`freepiston onset`).
   At vanishing stroke the equivalent linearization is exact, so under the same
   physics the two must agree; a ladder of settings shows which physics makes a gap.
2. **Matched physics** (section 2): load sweeps with the nodal model run under the
   linearized model's assumptions (`freepiston periodic --physics matched`: the same
   working-gas pressure model with ideal exchangers and adiabatic spaces, the lumped
   laminar + turbulent pressure-drop law, gas inertia, the same gas-spring and load
   laws, bodies centred with equal mean pressures), against the linearized model with
   elements `{matched}`; the difference then measures the equivalent linearization
   (and the lumping of the flow into one circuit flow). Goals: frequency within
   {f:g}%, piston amplitude within {x:g}%, phase within {p:g} deg over the stable range.
   Below each table, the nodal model driven through the linearized steady motion at
   a few loads (`periodic --mode kinematic`, by harmonic balance) splits the energy
   balance into its terms.
3. **Full physics** (section 3): each solver at its best, nodal `full` against
   linearized `all`.

Sweep tables: the load is swept over the range where the linearized model finds a
steady state (a scan of the range in `freepiston.studies.validation.CASES`).
Differences are *lin - nl*, relative to the nodal value for frequency, amplitudes,
stroke ratio and power, in degrees for the phase (displacer leading the piston),
shown only where both solvers reach a steady state (`ok`); elsewhere each solver's
last values are listed with its status. Amplitudes are half strokes relative to the
casing.

## Reading the differences

* **At rest** under matched physics the two solvers agree to a fraction of a percent:
  the linear physics is the same. Under full physics the nodal model's finite
  gas-to-matrix heat transfer at the frequency of the motion (the regenerator's
  thermal lag) moves frequency, phase and growth rate far from the seed's model
  (last row of each table); the linearized `thermal_lag` element (docs/linearized.md,
  Section 4b: the regenerator's gas integrated along its profile) recovers it: the
  gas's pressure response to each body agrees within 2 %, the frequency within 1 %
  and the phase within 1 deg; with each passage's friction at its own flow
  (`passage_flows`, docs/linearized.md, Section 4) the exchangers' pressure drop agrees
  within 1.5 % as well. What remains in the growth rate (0.2 to 1.4 1/s on the
  bundled engines) is the lumping of the exchangers into one gas each.
* **Critical loads** compare growth rates where they cross zero. Where the growth rate
  at rest depends little on the load (the SPRE under full physics: about 30 1/s per
  ohm near its onset), a growth-rate difference of a few 1/s moves the critical load
  by several percent (1.214 against 1.279 ohm, `freepiston onset spre --critical
  load.resistance --from "0.8 ohm" --to "2 ohm"`) although the frequencies agree to
  0.3 %.
* **At finite stroke** the equivalent linearization keeps the fundamental of each
  motion and the describing function of each nonlinear force. The energy check shows
  where it parts from the nodal model: at small stroke the terms agree closely; as the
  stroke grows the nodal working gas delivers less than the linearized indicated power
  (the harmonics of pressure and motion, and the non-sinusoidal flows), and the nodal
  flow friction exceeds the lumped law's (the lumped passages carry the fundamental of
  their first-order flows, the nodal cells their own, whose turbulent loss grows with
  the cube of the local flow). Where the engine's
  net gain is small, near the critical load, a small deficit at the linearized motion
  becomes a large amplitude difference: the steady stroke is where a small surplus
  changes sign. Frequency and phase are not sensitive in this way and agree closely.
* **Status differences** near a collision or a critical load follow from the same
  sensitivity: a few percent in the energy balance moves the load at which a stroke
  limit is reached or the engine stops. The table "pressure drop x2" repeats the
  RE-1000's matched comparison with its friction doubled, at smaller strokes (the
  engine's earlier input set collided at every load with ideal exchangers, and
  needed it for a stable range).
* **Full physics** adds, beyond the thermal lag at rest, the finite-stroke heat
  transfer and flow losses each model resolves its own way (per cell in the nodal
  model; lumped, Eqs. 9 and 43-44, in the linearized one): those gaps measure
  modelling, not the method. It also moves the nodal bodies off their centres: with
  the files' sealed springs the mean pressures equalize through the bodies' mean
  positions (the RE-1000's piston 2.75 mm out at its operating point, which softens the
  working gas on it by 7.5 % against the same motion centred), while the linearized
  model's bodies are centred (Eqs. 23-24) and its springs share the working gas's
  charge; at the nodal operating point's motion the two agree on the heat in within 6 %
  (docs/linearized.md, section 13).
"""


# the cross-validation (1-3), the test (4), lumping against linearization (5)
SECTIONS = ("solvers", "re1000-test", "harmonic")


def run_validation(engines: Sequence[str], points: int, report: Path, out: Path,
                   workers: int | None = None, resume: bool = False,
                   sections: Sequence[str] = SECTIONS,
                   overrides: Mapping[str, object] | None = None) -> Path:
    """Run every comparison and write the Markdown report; return its path.

    ``overrides``: engine fields (``--set``) set on every engine of the report, the
    test section's included.

    ``sections``: ``solvers`` (sections 1-3), ``re1000-test`` (section 4,
    :mod:`freepiston.studies.re1000_test`), ``harmonic`` (section 5,
    :mod:`freepiston.studies.lumping`). A report with only some sections keeps the
    others from the file already there.
    """
    from ..errors import EngineInputError

    for name in sections:
        if name not in SECTIONS:
            raise EngineInputError("--section", name, "allowed: " + ", ".join(SECTIONS))
    given = tuple((overrides or {}).items())
    solvers = solver_lines(engines, points, out, workers, resume, given) \
        if "solvers" in sections else None
    test = None
    if "re1000-test" in sections:
        from .re1000_test import section

        test = [TEST_MARK, *section(out, report.parent / "figures", workers, dict(given))]
    harmonic = None
    if "harmonic" in sections:
        from .lumping import section as lumping_section

        harmonic = [HARMONIC_MARK, *lumping_section(engines)]
    # the parts not regenerated are read now, after the long runs, as the file is now
    solvers = kept_part(report, None) if solvers is None else solvers
    test = kept_part(report, TEST_MARK) if test is None else test
    harmonic = kept_part(report, HARMONIC_MARK) if harmonic is None else harmonic
    report.parent.mkdir(parents=True, exist_ok=True)
    report.write_text("\n".join([*solvers, "", *test, "", *harmonic]).strip() + "\n",
                      encoding="utf-8")
    return report


TEST_MARK = "<!-- section: re1000-test -->"
HARMONIC_MARK = "<!-- section: harmonic -->"
MARKS = (TEST_MARK, HARMONIC_MARK)  # in the order of the report


def kept_part(report: Path, mark: str | None) -> list[str]:
    """The part of an existing report before the first marked section (``mark`` None), or
    the section from ``mark`` to the next mark."""
    import re

    text = report.read_text(encoding="utf-8") if report.exists() else ""
    chunks = re.split("(" + "|".join(map(re.escape, MARKS)) + ")", text)
    if mark is None:
        return chunks[0].rstrip().split("\n") if chunks[0].strip() else []
    parts = dict(zip(chunks[1::2], chunks[2::2], strict=True))
    return [mark, *parts[mark].strip().split("\n")] if mark in parts else []


def solver_lines(engines: Sequence[str], points: int, out: Path, workers: int | None,
                 resume: bool, given: Overrides = ()) -> list[str]:
    """Sections 1-3: the two solvers against each other (``given``: the fields set on the
    command line, on every engine)."""
    from ..errors import EngineInputError

    for name in engines:
        if name not in CASES:
            raise EngineInputError("ENGINE", name, "allowed: " + ", ".join(CASES))
    date = _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%d %H:%M UTC")
    lines = [INTRO.format(date=date, out=out, matched=MATCHED_ELEMENTS,
                          f=GOALS["frequency_pct"], x=GOALS["piston_pct"],
                          p=GOALS["phase_deg"], n=make_method("harmonic").options.harmonics)]
    if given:
        lines += ["Engine fields set on every engine (`--set`): "
                  + ", ".join(f"`{k} = {v}`" for k, v in given) + ".", ""]
    lines += onset_section(engines, given)
    for physics, title in (("matched", "## 2. Matched physics"),
                           ("full", "## 3. Full physics")):
        lines += [title, ""]
        for engine in engines:
            runs = [("", ())]
            if physics == "matched" and engine in MATCHED_FRICTION_VARIANTS:
                runs.append(friction_variant(engine, MATCHED_FRICTION_VARIANTS[engine],
                                             given))
            for variant, overrides in runs:
                comparison = compare(engine, physics, points, out, workers, resume, variant,
                                     overrides, given)
                lines += comparison.markdown()
                if physics == "matched":
                    lines += energy_section(comparison)
    return lines

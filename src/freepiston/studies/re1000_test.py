"""Validation against NASA RE-1000 test run #1011: ``freepiston validate --section re1000-test``.

The test set the piston stroke with its dashpot, so each solver is run at the
run's piston amplitude (14.0 mm) with ``load.damping`` solved by an operating
target (:mod:`freepiston.studies.targets`): the nodal model's periodic state by
harmonic balance on the file's (converged) grid, as ``freepiston periodic --target``
finds it, and the linearized model with the elements ``seed`` and ``all``. The report compares
the outputs with the measurement (``shared`` data of the test, transcribed in
:data:`MEASURED`) and with the published errors of other models, gives the stroke
series, the heat balance and the sensitivity to the inputs without a primary value.

The bundled file carries one calibrated input, :data:`CALIBRATED`; every result is
also given without it (its value set to zero).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from ..engine.fields import field_value
from ..engine.loading import apply_overrides, load_engine, read_engine_file
from ..harmonic import HarmonicOptions
from .targets import (
    Target,
    TargetError,
    engine_evaluator,
    harmonic_run,
    linearized_run,
    parse_unknown,
    solve_targets,
)
from .validation import Quantity

ENGINE = "re1000"
STROKE = 0.0140          # run #1011 piston amplitude (half stroke), m
LOAD = "load.damping"    # the field the stroke target solves (the dashpot setting)
CALIBRATED = "displacer.damping"
SERIES = (0.010, 0.011, 0.012, 0.013, 0.014, 0.015)  # runs #1006-#1012: strokes 2.0-3.0 cm

# run #1011, measured (re1000-tests.md); temperatures in K, powers in W
MEASURED: dict[str, float] = {
    "frequency_hz": 30.1, "displacer_amplitude_m": 0.012275, "stroke_ratio": 0.012275 / 0.014,
    "phase_deg": 57.5, "volume_ratio": 1.022, "volume_phase_deg": 106.44,
    "swept_volume_m3": 74.90e-6, "T_e_k": 554.7 + 273.15, "T_c_k": 64.3 + 273.15,
    "power_useful_w": 955.0, "heat_in_w": 4040.0, "heat_out_w": 3030.0, "efficiency": 0.237,
}


QUANTITIES = (
    Quantity("frequency_hz", "frequency (Hz)", 1.0, "pct"),
    Quantity("displacer_amplitude_m", "displacer amplitude (mm)", 1e3, "pct"),
    Quantity("stroke_ratio", "amplitude ratio X_d/X_p", 1.0, "pct"),
    Quantity("phase_deg", "phase, displacer leading (deg)", 1.0, "abs"),
    Quantity("volume_ratio", "V_c/V_e (amplitudes)", 1.0, "pct"),
    Quantity("volume_phase_deg", "phase of V_e ahead of V_c (deg)", 1.0, "abs"),
    Quantity("swept_volume_m3", "total swept volume (cm^3)", 1e6, "pct"),
    Quantity("T_e_k", "expansion gas temperature (C)", 1.0, "abs"),
    Quantity("T_c_k", "compression gas temperature (C)", 1.0, "abs"),
    Quantity("power_useful_w", "power to the dashpot (W)", 1.0, "pct"),
    Quantity("heat_in_w", "heat input (W)", 1.0, "pct"),
    Quantity("heat_out_w", "heat rejected (W)", 1.0, "pct"),
    Quantity("efficiency", "efficiency (%)", 100.0, "pct"),
)
CELSIUS = {"T_e_k", "T_c_k"}

# errors of other models on run #1011 (Formosa 2013, Tables 6-7), in % (phase: % of 57.5 deg)
OTHER_MODELS: tuple[tuple[str, dict[str, float]], ...] = (
    ("Urieli and Berchowitz", {"frequency_hz": 10.7, "phase_deg": 36.2, "stroke_ratio": -41.5}),
    ("Walker and Senft", {"frequency_hz": 9.7, "phase_deg": 29.6, "stroke_ratio": -40.6}),
    ("Rogdakis 1", {"frequency_hz": 0.0, "phase_deg": 28.9, "stroke_ratio": -17.9}),
    ("Rogdakis 2", {"frequency_hz": 0.3, "phase_deg": 29.4, "stroke_ratio": -31.1}),
    ("Formosa (load calibrated)", {"frequency_hz": -7.5, "phase_deg": 8.2, "stroke_ratio": -0.9,
                                   "power_useful_w": 15.6, "efficiency": 23.3}),
)
# the goal of the nodal solver (and, reported, of the linearized one with `all`)
GOALS: dict[str, tuple[str, float]] = {
    "frequency_hz": ("pct", 3.0), "phase_deg": ("abs", 5.0),
    "displacer_amplitude_m": ("pct", 10.0), "power_useful_w": ("pct", 15.0),
    "heat_in_w": ("pct", 15.0), "efficiency": ("pct", 15.0),
}
SOLVERS = ("nodal", "linearized all", "linearized seed")
# the nodal solver: harmonic balance on the file's grid, without Hill's stability (none is
# reported; its matrix exponential costs several times the solve on the converged grid),
# the free run from rest (the last start, after the coarser grid's state and the onset
# mode) cut at 46 cycles (6 and two retries of 20): where no start reaches a cycle by then
# (a collision the run approaches slowly) the point is `not_converged`, not sought for
# minutes
NODAL = HarmonicOptions(stability=False, max_warmup_cycles=46)


# --- one prediction -----------------------------------------------------------------
@dataclass
class Prediction:
    """One solver at the test's stroke: the outputs (SI, with the derived volumes)."""

    solver: str
    status: str
    message: str = ""
    values: dict[str, float | None] = field(default_factory=dict)
    load_damping: float | None = None
    seconds: float = 0.0
    data: dict = field(default_factory=dict, repr=False)
    state: object = field(default=None, repr=False)  # the solver's, a warm start of another

    def error(self, q: Quantity) -> float | None:
        return error(self.values.get(q.key), MEASURED.get(q.key), q.difference)


def error(value: object, measured: object, kind: str) -> float | None:
    """Model minus measurement: relative (%) or absolute."""
    if not isinstance(value, int | float) or not isinstance(measured, int | float):
        return None
    if not math.isfinite(value):
        return None
    return value - measured if kind == "abs" else 100.0 * (value / measured - 1.0)


def volumes(engine, xp: float, xd: float, phase_deg: float) -> dict[str, float]:
    """``V_c/V_e``, the phase of V_e ahead of V_c and the total swept volume (peak to peak
    of ``V_e + V_c``) of the fundamental motions (docs/conventions.md: ``V_e = V_e0 +
    A_d y_d``, ``V_c = V_c0 + A_p y_p - (A_d - A_r) y_d``, ``y_d = X_d sin wt``,
    ``y_p = X_p sin(wt - phi)``)."""
    ap, ad, ar = engine.piston.area, engine.displacer.area, engine.displacer.rod_area
    yd, yp = complex(xd, 0.0), xp * complex(math.cos(math.radians(phase_deg)),
                                            -math.sin(math.radians(phase_deg)))
    ve, vc = ad * yd, ap * yp - (ad - ar) * yd
    return {"volume_ratio": abs(vc) / abs(ve),
            "volume_phase_deg": math.degrees(math.atan2((ve / vc).imag, (ve / vc).real)),
            "swept_volume_m3": 2.0 * abs(ve + vc)}


def outputs(engine, data: Mapping[str, object]) -> dict[str, float | None]:
    """The compared quantities from a solver's result dict (the keys of every solver,
    :data:`freepiston.results.RESULT_KEYS`)."""
    def get(key: str) -> float | None:
        v = data.get(key)
        if isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v):
            return float(v)
        return None

    out = {q.key: get(q.key) for q in QUANTITIES}
    out["T_e_k"] = get("temperature_expansion_k")
    out["T_c_k"] = get("temperature_compression_k")
    xp, xd, phase = get("piston_amplitude_m"), get("displacer_amplitude_m"), get("phase_deg")
    if None not in (xp, xd, phase) and xd and xp:
        out.update(volumes(engine, xp, xd, phase))  # type: ignore[arg-type]
    return out


def runner(solver: str) -> Callable:
    """The target evaluation of a solver name of :data:`SOLVERS`: ``nodal`` is the
    periodic state by harmonic balance (:data:`NODAL`) on the file's grid."""
    if solver == "nodal":
        return harmonic_run(NODAL)
    return linearized_run(solver.split()[-1])


def predict(solver: str, overrides: Mapping[str, object] | None = None,
            stroke: float = STROKE, warm: object = None) -> Prediction:
    """``solver`` at piston amplitude ``stroke``, the load damping solved for it, its first
    solve started from ``warm`` (another prediction's ``state``: a neighbouring engine's)."""
    clock = time.perf_counter()
    raw = apply_overrides(read_engine_file(ENGINE)[0], dict(overrides or {}))
    for path, value in (overrides or {}).items():  # None: the field removed from the file
        if value is None:
            section, _, name = path.partition(".")
            raw[section].pop(name, None)
    start = {LOAD: field_value(load_engine(raw), LOAD)}
    try:
        sol = solve_targets(engine_evaluator(raw, {}, runner(solver)),
                            [parse_unknown(LOAD, start[LOAD])],
                            [Target("piston_amplitude_m", repr(stroke))], start, warm=warm)
    except TargetError as exc:
        status = str(exc).split(" ", 1)[0] if str(exc).startswith(("collision", "stall")) \
            else "not met"
        return Prediction(solver, status, str(exc), seconds=time.perf_counter() - clock)
    engine = load_engine(raw, overrides=sol.fields)
    data = sol.result if isinstance(sol.result, dict) else {}
    return Prediction(solver, str(data.get("status")), str(data.get("message", "")),
                      outputs(engine, data), sol.fields[LOAD], time.perf_counter() - clock,
                      data, sol.state)


# --- the tables ---------------------------------------------------------------------
def _cell(value: float | None, key: str, scale: float) -> str:
    if value is None:
        return "-"
    if key in CELSIUS:
        return f"{value - 273.15:.1f}"
    return f"{value * scale:.4g}"


def _err(value: float | None, kind: str) -> str:
    if value is None:
        return "-"
    return f"{value:+.1f}" + (" %" if kind == "pct" else "")


def comparison_table(predictions: Sequence[Prediction]) -> list[str]:
    """Measured against each solver, with the other models' errors in the same table."""
    head = ["quantity", "measured"]
    for p in predictions:
        head += [p.solver, "error"]
    head += [name for name, _ in OTHER_MODELS]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for q in QUANTITIES:
        cells = [q.label, _cell(MEASURED.get(q.key), q.key, q.scale)]
        for p in predictions:
            cells += [_cell(p.values.get(q.key), q.key, q.scale), _err(p.error(q), q.difference)]
        for _, errors in OTHER_MODELS:
            e = errors.get(q.key)
            cells.append("-" if e is None else f"{e:+.1f} %")
        lines.append("| " + " | ".join(cells) + " |")
    loads = ", ".join(f"{p.solver} {p.load_damping:.5g} N s/m" for p in predictions
                      if p.load_damping is not None)
    lines += ["", f"Load damping solved for the 14.0 mm stroke: {loads or 'none'}. Statuses: "
              + "; ".join(f"{p.solver} `{p.status}`" for p in predictions) + ". Errors of "
              "temperatures and phases in K and deg; other models' phase errors are in % of "
              "57.5 deg, as published."]
    failed = [p for p in predictions if p.status != "ok"]
    for p in failed:
        lines += ["", f"{p.solver}: {p.message}"]
    return lines


def goal_lines(predictions: Sequence[Prediction]) -> list[str]:
    """Each goal of the issue: met, or missed by how much."""
    lines = []
    for p in predictions:
        if p.solver == "linearized seed":
            continue
        parts = []
        for key, (kind, goal) in GOALS.items():
            q = next(q for q in QUANTITIES if q.key == key)
            e = p.error(q)
            if e is None:
                parts.append(f"{q.label.split(' (')[0]}: no result")
                continue
            unit = " %" if kind == "pct" else " deg"
            verdict = "met" if abs(e) <= goal else f"missed by {abs(e) - goal:.1f}{unit}"
            parts.append(f"{q.label.split(' (')[0]} {e:+.1f}{unit} (goal {goal:g}{unit}): "
                         f"{verdict}")
        lines.append(f"- **{p.solver}**: " + "; ".join(parts) + ".")
    return lines


# --- the stroke series ----------------------------------------------------------------
def stroke_series(overrides: Mapping[str, object], out: Path, workers: int | None = None
                  ) -> dict[str, list[dict]]:
    """Both solvers at the strokes of runs #1006-#1012 (a sweep of the stroke target):
    rows with the total swept volume added, by solver."""
    from .sweep import SweepSpec, run_sweep

    spec = SweepSpec(ENGINE, "piston_amplitude", SERIES, ("linearized", "harmonic"), "all",
                     overrides=tuple(overrides.items()), batch_size=len(SERIES),
                     targets=(("piston_amplitude", None),), vary=(LOAD,))
    result = run_sweep(spec, out, workers=workers, progress=False, overwrite=True)
    series: dict[str, list[dict]] = {}
    for method, label in (("harmonic", "nodal"), ("linearized", "linearized all")):
        rows = []
        for row in result.by_method(method):
            engine = load_engine(ENGINE, overrides=dict(overrides))
            rows.append({**row, **outputs(engine, row)})
        series[label] = rows
    return series


def plot_series(series: Mapping[str, Sequence[Mapping]], path: Path) -> Path:
    """Power and efficiency against the total swept volume, both solvers, the test marked."""
    from .plots import pyplot

    plt = pyplot()
    fig, (ax_p, ax_e) = plt.subplots(1, 2, figsize=(10, 4))
    for (label, rows), style in zip(series.items(), ("o-", "s--"), strict=False):
        ok = [r for r in rows if r["status"] == "ok" and r.get("swept_volume_m3")]
        vs = [1e6 * float(r["swept_volume_m3"]) for r in ok]
        ax_p.plot(vs, [float(r["power_useful_w"]) for r in ok], style, label=label)
        ax_e.plot(vs, [100 * float(r["efficiency"]) for r in ok], style, label=label)
    v = 1e6 * MEASURED["swept_volume_m3"]
    ax_p.plot([v], [MEASURED["power_useful_w"]], "k*", ms=14, label="test run #1011")
    ax_e.plot([v], [100 * MEASURED["efficiency"]], "k*", ms=14, label="test run #1011")
    ax_p.set_ylabel("power to the dashpot (W)")
    ax_e.set_ylabel("efficiency (%)")
    for ax in (ax_p, ax_e):
        ax.set_xlabel("total swept volume (cm$^3$)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle("RE-1000, piston amplitude 10-15 mm (load solved for each stroke)")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def series_table(series: Mapping[str, Sequence[Mapping]]) -> list[str]:
    head = ["X_p (mm)"] + [f"{s} {q}" for s in series for q in
                           ("status", "load (N s/m)", "V_sw (cm^3)", "f (Hz)", "W (W)", "eta (%)")]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for i, x in enumerate(SERIES):
        cells = [f"{1e3 * x:.0f}"]
        for rows in series.values():
            r = rows[i] if i < len(rows) else {}
            ok = r.get("status") == "ok"
            solved = _solved_load(r)
            cells += [str(r.get("status", "-")),
                      f"{solved:.5g}" if solved is not None else "-",
                      _fmt(r.get("swept_volume_m3"), 1e6, ok), _fmt(r.get("frequency_hz"), 1, ok),
                      _fmt(r.get("power_useful_w"), 1, ok), _fmt(r.get("efficiency"), 100, ok)]
        lines.append("| " + " | ".join(cells) + " |")
    return lines


def _solved_load(row: Mapping) -> float | None:
    import json

    text = row.get("solved")
    if not text:
        return None
    return float(json.loads(str(text)).get(LOAD))


def _fmt(value: object, scale: float, ok: bool = True) -> str:
    if not ok or not isinstance(value, int | float) or not math.isfinite(value):
        return "-"
    return f"{value * scale:.4g}"


# --- the heat balance -------------------------------------------------------------------
def heat_balance(p: Prediction, engine) -> list[tuple[str, float | None, str]]:
    """Where the heat input goes, in the nodal model at the test's stroke (W); ``engine``
    is the test engine the prediction ran (its wall temperatures set the Carnot row)."""
    d = p.data

    def get(k):
        return float(d[k]) if isinstance(d.get(k), int | float) else None
    return [*_flow_rows(get), *_loss_rows(get, engine)]


def _flow_rows(get) -> list[tuple]:
    indicated, useful = get("power_indicated_w"), get("power_useful_w")
    return [
        ("heat input (measured, electric)", MEASURED["heat_in_w"], "test"),
        ("heat input (model: heater + expansion space)", get("heat_in_w"), "model"),
        ("  indicated power (p dV of the working gas)", indicated, "model"),
        ("    to the load (dashpot)", useful, "model"),
        ("    dissipated in the bodies' dampers (incl. the calibrated displacer damping)",
         None if None in (indicated, useful) else indicated - useful, "model"),
        ("  heat rejected (cooler + compression space)", get("heat_out_w"), "model"),
        ("flow friction (work dissipated in the flow, returned to the gas as heat)",
         get("power_dissipated_w"), "model"),
        ("conduction hot to cold end (matrix, housing, walls; within the heat input)",
         get("heat_conduction_w"), "model"),
        ("leak past the displacer body (enthalpy carried past the regenerator; within the "
         "heat input)", get("heat_body_seal_w"), "model"),
    ]


def _loss_rows(get, engine) -> list[tuple]:
    """The regenerator's imperfection and the exchangers' temperature drops."""
    te, tc = get("temperature_expansion_k"), get("temperature_compression_k")
    heat, solid = get("heat_in_w"), get("heat_conduction_w")
    drops = None if None in (te, tc, heat, solid) else (heat - solid) * (
        tc / te - engine.cold_temperature / engine.hot_temperature)
    return [
        ("regenerator imperfection (net enthalpy the gas carries through the regenerator, "
         "hot to cold; within the heat input, rejected at the cooler)",
         get("enthalpy_regenerator_hot_w"), "model"),
        ("exchanger temperature drops (power lost against a Carnot cycle between the walls: "
         "heat into the gas x (T_c/T_e - T_k/T_h), gas against wall temperatures)", drops,
         "model"),
    ]


def balance_table(rows: Sequence[tuple[str, float | None, str]]) -> list[str]:
    lines = ["| term | W | source |", "|---|---|---|"]
    lines += [f"| {name} | {'-' if w is None else f'{w:.0f}'} | {src} |" for name, w, src in rows]
    return lines


def plot_balance(rows: Sequence[tuple[str, float | None, str]], path: Path) -> Path:
    from .plots import pyplot

    plt = pyplot()
    shown = [(n.strip().split(" (")[0], w, s) for n, w, s in rows if w is not None]
    fig, ax = plt.subplots(figsize=(9, 4))
    colors = {"test": "black", "model": "tab:blue", "estimate": "tab:orange"}  # as the table
    ax.barh(range(len(shown)), [w for _, w, _ in shown],
            color=[colors[s] for _, _, s in shown])
    ax.set_yticks(range(len(shown)), [n for n, _, _ in shown], fontsize=7)
    for source, color in colors.items():
        if source not in {s for _, _, s in shown}:
            continue
        ax.barh([0], [0], color=color, label={"test": "measured", "model": "nodal model",
                                              "estimate": "estimate, not modelled"}[source])
    ax.legend(fontsize=8, loc="lower right")
    ax.invert_yaxis()
    ax.set_xlabel("W")
    ax.set_title("RE-1000 run #1011: heat input and where it goes (nodal model)")
    ax.grid(axis="x", alpha=0.3)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


# --- sensitivity ------------------------------------------------------------------------
SENSITIVITY: tuple[tuple[str, dict[str, object]], ...] = (
    ("cooler: the tabulated row (2.6163 cm^2, 115.2 cm^2 wetted)",
     {"cooler.tube_count": None, "cooler.inner_diameter": None,
      "cooler.free_flow_area": "2.6163 cm^2", "cooler.wetted_area": "115.2 cm^2"}),
    ("cooler: 135 tubes of 1.08 mm", {"cooler.tube_count": 135,
                                      "cooler.inner_diameter": "1.08 mm"}),
    ("cooler: 157 tubes of 1.457 mm (equal conductance)",
     {"cooler.tube_count": 157, "cooler.inner_diameter": "1.457 mm"}),
    ("heater wall 20 K below the source", {"heater.wall_temperature": "853.15 K"}),
    ("cooler wall 10 K above the sink", {"cooler.wall_temperature": "308.15 K"}),
    ("25.7 cm^3 more dead volume on the cold side (compression space 28.3 mm at mid-stroke)",
     {"compression_space.mid_stroke_length": "28.3 mm"}),
    ("displacer gap 0.24 mm wide over 64.46 mm (shuttle and appendix gap)",
     {"displacer_gap.width": "0.24 mm", "displacer_gap.length": "64.46 mm"}),
    ("clearance seals: piston 15 um x 50 mm, rod 10 um x 30 mm (leakage and drag)",
     {"seals.piston_gap": "15 um", "seals.piston_length": "50 mm",
      "seals.rod_gap": "10 um", "seals.rod_length": "30 mm"}),
    ("displacer body seal 30 um x 20 mm (leak past the regenerator)",
     {"seals.body_gap": "30 um", "seals.body_length": "20 mm"}),
    ("heater tubes: 0.5 mm stainless wall, source at its outer surface",
     {"heater.wall_thickness": "0.5 mm"}),
    ("cooler tubes: 0.5 mm stainless wall, water film 5000 W/(m^2 K)",
     {"cooler.wall_thickness": "0.5 mm", "cooler.external_film_coefficient": "5000 W/(m^2*K)"}),
)


def sensitivity(base: Mapping[str, Prediction], solvers: Sequence[str]) -> list[str]:
    """How each uncertain input moves power and efficiency (at the test's stroke)."""
    head = ["input changed"]
    for s in solvers:
        head += [f"{s} W (W)", "dW", "eta (%)", "d eta"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    rows = [("the file (reference)", {}), *list(SENSITIVITY)]
    for label, overrides in rows:
        cells = [label]
        for s in solvers:
            p = base[s] if not overrides else predict(s, overrides, warm=base[s].state)
            w, eta = p.values.get("power_useful_w"), p.values.get("efficiency")
            w0, eta0 = base[s].values.get("power_useful_w"), base[s].values.get("efficiency")
            ok = p.status == "ok" and w is not None
            cells += [_fmt(w, 1, ok), _delta(w, w0, ok), _fmt(eta, 100, ok),
                      _delta(eta, eta0, ok)]
            if not ok:
                cells[-4] = p.status
        lines.append("| " + " | ".join(cells) + " |")
    return lines


def _delta(value: object, ref: object, ok: bool) -> str:
    if not ok or not isinstance(value, int | float) or not isinstance(ref, int | float) \
            or not ref:
        return "-"
    return f"{100 * (value / ref - 1):+.1f} %"


# --- the section ------------------------------------------------------------------------
SECTION = "re1000-test"
INTRO = """## 4. Against the test: RE-1000 run #1011

Generated by `freepiston validate --section re1000-test --out docs` ({date}, {minutes:.1f} min).
The engine is the bundled `re1000`, rebuilt as NASA test run #1011
(docs/re1000-test-engine.md: every input, its source, and the reasoning for the inputs
without one). The test set the piston stroke with the dashpot: each solver runs at the
run's 14.0 mm piston amplitude with `load.damping` solved by an operating target
(`--target piston_amplitude="14 mm" --vary load.damping`), and everything else is its
prediction. Measured values and other models' errors: `shared` test data of run #1011
(Formosa 2013, from NASA TM-88846).

**Goal** (no fitted input): the nodal solver within frequency 3 %, phase 5 deg,
displacer amplitude 10 %, power, heat input and efficiency 15 %; the linearized
solver with `all` against the same goal, reported.

**One calibrated input: `{calibrated}`.** Without a damping on the displacer (its
clearance-seal drag, leakage past the rod into the gas spring, the appendix gap and
shuttle losses: in the models now, but the file has no source for their geometry;
section 4.4 adds them) the displacer of run
#1011's engine is unstable on its own in both solvers: it grows to its stroke limit at
every load tried, from a tenth to fifty times the file's (table 4.1b), so no prediction
exists. `{calibrated}` is the stand-in for
those missing losses, calibrated once, by the nodal periodic state on the file's grid,
to the measured displacer amplitude at the test's stroke (two targets, two unknowns;
docs/re1000-test-engine.md); it is {value:.4g} N s/m in the file, and this section
uses the file's value, fitting nothing. The displacer amplitude is therefore not a
prediction of the nodal solver; every other output is.

**The nodal solver** is the nodal model on the file's grid ({grid} heater/regenerator/
cooler cells, converged to 1 % in power and heat in: `freepiston convergence re1000`),
its periodic state by harmonic balance at N = {n} (`freepiston periodic`), the load
solved for the stroke as `freepiston periodic re1000 --target piston_amplitude="14 mm"
--vary load.damping` solves it; a solve that no start reaches within {warmup} cycles of
the free run from rest is reported `not_converged`."""


def section(out: Path, figures: Path, workers: int | None = None,
            overrides: Mapping[str, object] | None = None) -> list[str]:
    """The Markdown lines of the section (runs every solve; writes the two figures);
    ``overrides``: fields set on the test engine before everything (``--set``)."""
    import datetime as _dt

    clock = time.perf_counter()
    given = dict(overrides or {})
    engine = load_engine(ENGINE, overrides=given)
    calibrated = field_value(engine, CALIBRATED)
    base = {s: predict(s, given) for s in SOLVERS}
    bare = [predict(s, {**given, CALIBRATED: 0.0}) for s in SOLVERS]
    lines = ["### 4.1 Run #1011 at its stroke, with the calibrated displacer damping", "",
             *comparison_table(list(base.values())), "", "Goals:", "",
             *goal_lines(list(base.values())), "",
             "### 4.1b The same without the calibration (`displacer.damping = 0`)", "",
             *comparison_table(bare), "",
             "Without the calibration, at loads from a tenth to fifty times the file's:", "",
             *bare_scan(given), ""]
    series = stroke_series(given, out / "re1000-test-series", workers)
    png = plot_series(series, figures / "re1000-test-series.png")
    lines += ["### 4.2 The stroke series", "",
              "Runs #1006-#1012 set the piston amplitude from 10 to 15 mm; the source gives "
              "their power and efficiency only as plots (power about 0.6 to 1.1 kW), so "
              "the measured point shown is run #1011. Each point solves the load for its "
              "stroke (`freepiston sweep re1000 --target piston_amplitude --vary "
              "load.damping --from \"10 mm\" --to \"15 mm\" --points 6 --method "
              "linearized,harmonic`).", "",
              f"![stroke series]({_relative(png, figures)})", "", *series_table(series), ""]
    balance = heat_balance(base["nodal"], engine)
    bar = plot_balance(balance, figures / "re1000-test-heat.png")
    lines += ["### 4.3 Where the heat goes (nodal model at run #1011)", "",
              *balance_table(balance), "", f"![heat balance]({_relative(bar, figures)})", "",
              *balance_notes(base["nodal"], engine), ""]
    lines += ["### 4.4 Sensitivity to the inputs without a primary value", "",
              "Each row changes one input of the file (the load again solved for the "
              "14.0 mm stroke); differences against the first row. The file gives no "
              "displacer gap and no clearance seals (no source gives their sizes): the last "
              "two rows add them with sizes of the engine's class (the gap is half the "
              "difference of the piston's and the displacer's diameters, over the "
              "regenerator's length; seals of 10-15 um), so that their losses "
              "(docs/physics.md) show their weight.", "",
              *sensitivity(base, ("nodal", "linearized all")), ""]
    from .re1000_balance import section_lines as imposed_motion

    lines += ["### 4.5 The test's motion imposed: which body's balance fails", "",
              *imposed_motion(engine), ""]
    lines += ["### 4.6 Reading the errors", "", *reading(base, engine), ""]
    minutes = (time.perf_counter() - clock) / 60.0
    date = _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%d %H:%M UTC")
    head = INTRO.format(date=date, minutes=minutes, calibrated=CALIBRATED, value=calibrated,
                        grid=engine.solver.grid, n=NODAL.harmonics, warmup=NODAL.max_warmup_cycles)
    return [head, "", *lines]


BARE_LOADS = (0.1, 1.0, 10.0, 50.0)  # times the file's load


def bare_scan(overrides: Mapping[str, object] | None = None) -> list[str]:
    """Each solver's status without the calibrated input at a few loads (the file's times
    :data:`BARE_LOADS`)."""
    lines = ["| load.damping (N s/m) | " + " | ".join(SOLVERS) + " |",
             "|" + "---|" * (len(SOLVERS) + 1)]
    file_load = field_value(load_engine(ENGINE, overrides=dict(overrides or {})), LOAD)
    for load in (factor * file_load for factor in BARE_LOADS):
        engine = load_engine(ENGINE, overrides={**(overrides or {}), CALIBRATED: 0.0,
                                                LOAD: load})
        cells = []
        for s in SOLVERS:
            data, _ = runner(s)(engine, None)
            amp = data.get("displacer_amplitude_m")
            cells.append(f"{data.get('status')}" + (f", X_d {1e3 * amp:.1f} mm"
                                                    if isinstance(amp, float) else ""))
        lines.append(f"| {load:.5g} | " + " | ".join(cells) + " |")
    return lines


def _relative(path: Path, figures: Path) -> str:
    return f"figures/{path.name}" if figures.name == "figures" else str(path)


def balance_notes(p: Prediction, engine) -> list[str]:
    """The exchanger temperature drops and what they cost, from the same run."""
    te, tc = p.values.get("T_e_k"), p.values.get("T_c_k")
    th, tk = engine.heater.wall_temperature, engine.cooler.wall_temperature
    if te is None or tc is None:
        return ["The nodal model gives no steady state at the test's stroke."]
    return [f"Exchanger temperature drops: expansion gas {th - te:.0f} K below the heater "
            f"wall ({th - 273.15:.0f} C), compression gas {tc - tk:.0f} K above the cooler "
            f"wall ({tk - 273.15:.0f} C); measured: {th - MEASURED['T_e_k']:.0f} K and "
            f"{MEASURED['T_c_k'] - tk:.0f} K. Carnot efficiency between the walls "
            f"{100 * (1 - tk / th):.1f} %, between the model's gas temperatures "
            f"{100 * (1 - tc / te):.1f} %. The regenerator's imperfection (the net enthalpy "
            "through it) and the conduction are heat flows within the heat input that the "
            "cooler rejects; the temperature drops are a loss of power, not a heat flow, "
            "given above against a Carnot cycle between the walls. Conduction through the "
            "matrix, the regenerator housing and the cylinder and displacer walls is in the "
            "file (`[conduction]`), and so is the working spaces' wall heat transfer (from "
            "their geometry); the shuttle and appendix-gap losses, the seals, the leak past "
            "the displacer body and the heater's and cooler's tube walls are in the models "
            "but not in the file (section 4.4 adds them); the heater's losses to its "
            "surroundings are not modelled."]


def reading(base: Mapping[str, Prediction], engine) -> list[str]:
    """What the errors say about the missing physics (from the numbers of this run)."""
    n = base["nodal"]
    errors = {q.key: n.error(q) for q in QUANTITIES}
    if any(errors[k] is None for k in ("frequency_hz", "power_useful_w", "heat_in_w")):
        return ["- The nodal model gives no steady state at the test's stroke."]
    more = "more" if errors["heat_in_w"] > 0 else "less"
    from .onset import nodal_onset

    rest = nodal_onset(engine).frequency_hz
    lines = [
        f"- Frequency: at rest (vanishing stroke) the nodal model's mode is at {rest:.1f} Hz, "
        f"{100 * (rest / MEASURED['frequency_hz'] - 1):+.1f} % from the test's 30.1 Hz; at "
        f"the test's stroke it runs at {n.values['frequency_hz']:.1f} Hz: part of the "
        "frequency error is in the small-motion dynamics (the gas springs on the bodies), "
        "the rest is the model's stiffening with stroke.",
        f"- Heat input {errors['heat_in_w']:+.0f} %, power {errors['power_useful_w']:+.0f} %, "
        f"efficiency {errors['efficiency']:+.0f} %: the model's engine takes {more} heat than "
        "the test's. The losses the file lacks (shuttle and appendix-gap losses, seal "
        "leakage, the body leak, the tube walls: section 4.4; the heater's losses to its "
        "surroundings) all add to the heat "
        "input and lower the efficiency; they account for the efficiency error only in part "
        "and cannot account for a heat input or a power above the test's.",
        f"- Frequency {errors['frequency_hz']:+.0f} % and phase "
        f"{errors['phase_deg']:+.0f} deg with the swept volume within "
        f"{abs(errors['swept_volume_m3']):.0f} %: in the model the working gas is a stiffer "
        "spring on the piston and a stronger engine than in the test, as it would be with "
        "too little dead volume (headers, manifolds and ducts that the tabulated geometry "
        "does not list); the blow-by of clearance seals lowers the pressure swing too, but "
        "seals of the engine's class move the power by less than a tenth (section 4.4). "
        "Section 4.5 separates "
        "the two questions: at the test's own motion the displacer's balance closes and the "
        "piston's does not (it would need about twice its mass); about as much unswept "
        "volume again as the file's closes the piston's balance and brings the heat in and "
        "rejected near the test's (a diagnosis: no source gives that volume).",
        "- The calibrated displacer damping stands in for losses of another form: a leak "
        "past the rod into the gas spring also changes the spring's stiffness and mean "
        "pressure, and so the displacer's phase.",
        "- The file's uncertain inputs (cooler geometry, wall temperatures, gaps and seals) "
        "move power and "
        "efficiency by a few percent to about 15 % (section 4.4), far less than the errors: "
        "no choice among them meets the goal, and none is tuned to.",
        "- The linearized model has neither the finite-stroke harmonics nor the per-cell "
        "flow and heat transfer of the nodal one; its disagreement with the nodal solver is "
        "the subject of sections 2 and 3.",
    ]
    return lines

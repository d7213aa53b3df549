"""The stability studies of seed 000 on the SPRE: Figs. 1 and 2 and the collision loads.

Fig. 1: piston and displacer strokes against the load resistance with each
stabilizing element alone, with the seed's seven together (``seed``), with every
element including the two linear extensions (``all``), and with none (the linear case).
Fig. 2: ``seed`` and ``all`` for three turbulent coefficients ``Psi_tr``, and the power
dissipated by the turbulent flow in heater and cooler.

At vanishing stroke every a, b tends to 1, so each curve starts at zero stroke at
the linear critical load (a Hopf bifurcation) and grows with the load until a body
reaches its stroke limit: the curve's end is its *collision load*. Below the
critical load the machine stalls. Each transition found on the sweep grid is
refined by bisection on the solver's status.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from ..engine.fields import numeric_field
from ..engine.loading import load_engine
from ..units import parse_quantity
from .methods import PointInput, make_method
from .plots import draw_limits, plot_curve, pyplot
from .sweep import (
    SweepSpec,
    classify,
    engine_at,
    linear_values,
    run_sweep,
)

PARAM = "load.resistance"
FIG1_CURVES = (
    ("none", "none (linear)"),
    ("gas", "p_w nonlinearity"),
    ("gas_spring", "p_gs nonlinearity"),
    ("pressure_drop", "turbulent pressure drop"),
    ("adiabatic", "adiabatic spaces"),
    ("heat_transfer", "heat transfer"),
    ("seed", "seed's seven elements"),
    ("all", "every element"),
)
FIG2_ELEMENTS = ("seed", "all")
PSI_TR = (3.6e7, 4.6e7, 5.6e7)


@dataclass
class Curve:
    """One sweep of the study with its refined onset and collision loads (ohm)."""

    key: str
    label: str
    elements: str
    overrides: tuple[tuple[str, object], ...]
    rows: list[dict[str, object]] = field(default_factory=list)
    onset: float | None = None  # stall -> ok: the Hopf (critical) load of this curve
    collision: float | None = None  # ok -> collision: the end of the curve
    collision_body: str | None = None
    note: str = ""
    refined: list[dict[str, object]] = field(default_factory=list)

    def at_collision(self) -> dict[str, object] | None:
        """The refined result at the collision load, if one was found."""
        return next((r for r in self.refined if r["status"] == "collision"
                     and r["value"] == self.collision), None)

    def plot_rows(self) -> list[dict[str, object]]:
        """The sweep rows and the bisection's results, by value."""
        return sorted([*self.rows, *self.refined], key=lambda r: float(r["value"]))


def status_at(spec: SweepSpec, value: float) -> dict[str, object]:
    """The linearized result (as a plot row) at one value of the swept field."""
    engine = engine_at(spec, value)
    point = PointInput(engine, spec.engine, spec.point_overrides(value), spec.elements)
    result = classify(engine, make_method("linearized", spec.elements).evaluate(point, None))
    return {**result, "value": value, "status": str(result["status"]),
            "message": str(result.get("message") or "")}


def refine(spec: SweepSpec, lo: float, hi: float, status_lo: str, rtol: float = 1e-4
           ) -> list[dict[str, object]]:
    """Bisect the value where the status leaves ``status_lo`` between ``lo`` and ``hi``.

    Returns the results on both sides of the transition (within ``rtol``): the
    first past it, then the last before it when the bisection moved ``lo``.
    """
    past, before = status_at(spec, hi), None
    while abs(hi - lo) > rtol * max(abs(lo), abs(hi)):
        mid = 0.5 * (lo + hi)
        result = status_at(spec, mid)
        if result["status"] == status_lo:
            lo, before = mid, result
        else:
            hi, past = mid, result
    return [past] if before is None else [past, before]


def transitions(rows: Sequence[dict[str, object]]) -> list[tuple[int, str, str]]:
    """``(i, status_i, status_i+1)`` for each change of status along a sweep."""
    return [(i, str(a["status"]), str(b["status"])) for i, (a, b) in
            enumerate(itertools.pairwise(rows)) if a["status"] != b["status"]]


def analyse(curve: Curve, spec: SweepSpec) -> None:
    """Fill the onset and collision loads of a curve from its rows (refined); the
    results found by the bisection join the curve's ``refined`` rows."""
    rows = curve.rows
    for i, a, b in transitions(rows):
        lo, hi = float(rows[i]["value"]), float(rows[i + 1]["value"])  # type: ignore[arg-type]
        if a == "stall" and b in ("ok", "collision") and curve.onset is None:
            found = refine(spec, lo, hi, "stall")
            curve.onset = float(found[0]["value"])  # type: ignore[arg-type]
            if b == "collision" and found[0]["status"] == "ok":  # a band inside the grid
                found += refine(spec, curve.onset, hi, "ok")
            _add(curve, found)
        elif a == "ok" and b == "collision" and curve.collision is None:
            found = refine(spec, lo, hi, "ok")
            if all(r["status"] != "collision" for r in found):
                # the point solved from scratch at the sweep's first collision came out
                # on the other side of a stroke limit it only just reaches: the sweep's
                # own row, warm-started along the branch, places the collision
                found.append(rows[i + 1])
            _add(curve, found)
    statuses = {str(r["status"]) for r in rows}
    if "ok" not in statuses:
        band = curve.onset is not None and curve.collision is not None and \
            curve.collision - curve.onset > 1e-3
        curve.note = "stable band narrower than the grid" if band else \
            "no stable stroke (" + ", ".join(sorted(statuses)) + ")"


def _add(curve: Curve, found: list[dict[str, object]]) -> None:
    curve.refined += found
    hit = next((r for r in found if r["status"] == "collision"), None)
    if hit is not None and curve.collision is None:
        curve.collision = float(hit["value"])  # type: ignore[arg-type]
        curve.collision_body = next((w for w in ("displacer", "piston")
                                     if w in str(hit["message"])), None)


def run_curve(curve: Curve, engine: str, values: Sequence[float], out: Path,
              workers: int | None) -> Curve:
    spec = SweepSpec(engine, PARAM, tuple(values), ("linearized",), curve.elements,
                     overrides=curve.overrides)
    result = run_sweep(spec, out / curve.key, workers=workers, progress=False, overwrite=True)
    curve.rows = result.rows
    analyse(curve, spec)
    return curve


@dataclass
class StudyTable:
    """The collision-load table of the study and the figures written."""

    engine: str
    range_ohm: tuple[float, float]
    critical: float | None
    fig1: list[Curve] = field(default_factory=list)
    fig2: list[Curve] = field(default_factory=list)
    figures: list[Path] = field(default_factory=list)
    calibration: tuple[tuple[str, float], ...] = ()
    overrides: tuple[tuple[str, object], ...] = ()  # --set on every curve
    design_load: float | None = None
    log: bool = False  # log-spaced loads: log axes in the figures

    def margin(self, c: Curve) -> float | None:
        """How far beyond the linear critical load the curve stays stable (ohm)."""
        if c.collision is None or self.critical is None:
            return None
        return c.collision - self.critical

    def span(self, c: Curve) -> float | None:
        """Loads over which the curve itself is stable: collision minus its own onset."""
        if c.collision is None or c.onset is None:
            return None
        return c.collision - c.onset

    def ranked(self) -> list[Curve]:
        """Fig. 1 curves, most stabilizing first (no collision in range: first)."""
        def key(c: Curve) -> float:
            if c.collision is None:  # stable to the end of the range, or never
                return -math.inf if any(r["status"] == "ok" for r in c.rows) else math.inf
            return -c.collision
        return sorted(self.fig1, key=key)

    def _fmt(self, x: float | None, below: bool = False) -> str:
        if x is not None:
            return f"{x:.4g}"
        lo, hi = self.range_ohm
        return f"< {lo:g}" if below else f"> {hi:g}"

    def _row(self, rank: str, c: Curve) -> str:
        seen = {r["status"] for r in c.rows}
        known = "ok" in seen or c.collision is not None
        onset = self._fmt(c.onset, below=True) if known else "-"
        end = self._fmt(c.collision) if known else (
            f"< {self.range_ohm[0]:g}" if seen == {"collision"} else "-")
        return (f"| {rank} | {c.label} | `{c.elements}` | {onset} | {end} | "
                f"{c.collision_body or '-'} | {_ohm(self.margin(c))} | "
                f"{_ohm(self.span(c))} | {c.note or ''} |")

    def markdown(self) -> str:
        crit = "not found in range" if self.critical is None else f"{self.critical:.4g} ohm"
        lines = [f"Engine `{self.engine}`, load resistance {self.range_ohm[0]:g} to "
                 f"{self.range_ohm[1]:g} ohm; linear critical load: {crit}."]
        for path, value in self.overrides:
            lines.append(f"Set on every curve: `{path} = {value}`.")
        for path, value in self.calibration:
            lines.append(f"Calibrated: `{path} = {value:.6g}` (SI) makes the linear machine "
                         f"critical at the design load {self.design_load:g} ohm.")
        lines.append("")
        head = ("| rank | curve | elements | onset (ohm) | collision load (ohm) | colliding body |"
                " beyond critical (ohm) | stable span (ohm) | note |")
        sep = "|---|---|---|---|---|---|---|---|---|"
        if self.fig1:
            lines += ["Fig. 1 (each element alone, all, none):", "", head, sep]
            lines += [self._row(str(k), c) for k, c in enumerate(self.ranked(), 1)]
        if self.fig2:
            lines += ["", "Fig. 2 (seed's seven and every element):", "",
                      head.replace(" note |", "") + " W_dis,tr at collision (W) |", sep]
            lines += [self._row("-", c).rsplit("|", 2)[0] + f"| {_watts(c.at_collision())} |"
                      for c in self.fig2]
        return "\n".join(lines)

    def to_json(self) -> dict:
        def one(c: Curve) -> dict:
            return {"key": c.key, "label": c.label, "elements": c.elements,
                    "overrides": dict(c.overrides), "onset_ohm": c.onset,
                    "collision_ohm": c.collision, "collision_body": c.collision_body,
                    "beyond_critical_ohm": self.margin(c), "stable_span_ohm": self.span(c),
                    "turbulent_power_at_collision_w": (c.at_collision() or {}).get(
                        "power_turbulent_w"), "note": c.note}

        return {"engine": self.engine, "range_ohm": list(self.range_ohm),
                "calibration": dict(self.calibration), "overrides": dict(self.overrides),
                "design_load_ohm": self.design_load,
                "critical_ohm": self.critical, "fig1": [one(c) for c in self.ranked()],
                "fig2": [one(c) for c in self.fig2], "figures": [str(p) for p in self.figures]}


def _ohm(value: float | None) -> str:
    """A load difference; zero within the bisection resolution (1e-4 relative)."""
    if value is None:
        return "-"
    return "0" if abs(value) < 1e-3 else f"{value:.4g}"


def _watts(row: dict[str, object] | None) -> str:
    value = None if row is None else row.get("power_turbulent_w")
    return "-" if not isinstance(value, int | float) else f"{value:.4g}"


def linear_critical(engine: str, overrides: tuple, curves: Sequence[Curve]) -> float | None:
    """The linear critical load: from the linearized solver, else the linear curve's onset."""
    from ..errors import FreepistonError
    from ..linearized.solver import critical

    try:
        return float(critical(load_engine(engine, overrides=dict(overrides)), PARAM).value)
    except (FreepistonError, ValueError):
        linear = next((c for c in curves if c.elements == "none"), None)
        return linear.onset if linear is not None else None


def _stroke_panels(curves: Sequence[Curve], title: str, limits: tuple[float, float],
                   path: Path, log: bool) -> Path:
    plt = pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5), sharex=True)
    for ax, key, limit, name in ((axes[0], "piston_amplitude_m", limits[0], "piston"),
                                 (axes[1], "displacer_amplitude_m", limits[1], "displacer")):
        labelled: set[str] = set()
        for k, c in enumerate(curves):
            plot_curve(ax, c.plot_rows(), key, 2e3, c.label, limit, labelled,
                       color=f"C{k}", end_only=True)
        ax.axhline(2e3 * limit, color="grey", linewidth=0.8, linestyle=":",
                   label="stroke limit")
        ax.set(xlabel="load resistance R_l (ohm)", ylabel=f"{name} stroke (mm)",
               title=f"{title}: {name} stroke")
        ax.grid(alpha=0.3)
        ax.set_xscale("log" if log else "linear")
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _fig2(curves: Sequence[Curve], limits: tuple[float, float], path: Path, log: bool) -> Path:
    plt = pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5), sharex=True)
    labelled: set[str] = set()
    labelled_b: set[str] = set()
    for k, c in enumerate(curves):
        rows = c.plot_rows()
        plot_curve(axes[0], rows, "piston_amplitude_m", 2e3, f"piston, {c.label}",
                   limits[0], labelled, color=f"C{k}", end_only=True)
        plot_curve(axes[0], rows, "displacer_amplitude_m", 2e3, f"displacer, {c.label}",
                   limits[1], labelled, color=f"C{k}", linestyle="--", end_only=True)
        plot_curve(axes[1], rows, "power_turbulent_w", 1.0, c.label, None, labelled_b,
                   color=f"C{k}", end_only=True)
    draw_limits(axes[0], limits)
    axes[0].set(xlabel="load resistance R_l (ohm)", ylabel="stroke (mm)",
                title="a) strokes, seed and all")
    axes[1].set(xlabel="load resistance R_l (ohm)", ylabel="W_dis,tr (W)",
                title="b) turbulent dissipation in heater and cooler")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
        ax.set_xscale("log" if log else "linear")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def calibration(engine: str, path: str | None, overrides: tuple = ()
                ) -> tuple[tuple[str, float], ...]:
    """The override making the linear machine critical at the engine's design load.

    Seed 000 reads the design load as the linear critical load (a Hopf point). When
    an engine file does not satisfy this, solving one field ``path`` (e.g.
    ``load.emf_constant``) for it restores the premise of Figs. 1 and 2.
    """
    if not path or path == "none":
        return ()
    from ..linearized.solver import critical

    numeric_field(path, None)
    return ((path, float(critical(load_engine(engine, overrides=dict(overrides)),
                                  path).value)),)


def run_spre_study(engine: str = "spre", start: str | float = 0.5, stop: str | float = 4.0,
                   points: int = 61, out: Path = Path("out/spre-study"), figures: str = "both",
                   workers: int | None = None, figure_dir: Path | None = None,
                   calibrate: str | None = None, spacing: str = "linear",
                   overrides: Mapping[str, object] | None = None) -> StudyTable:
    """Run the Fig. 1 and/or Fig. 2 sweeps, refine the loads, draw the figures.

    ``overrides``: engine fields set on every curve (``--set``), before the calibration.
    """
    lo, hi = parse_quantity(start, "ohm", "--from"), parse_quantity(stop, "ohm", "--to")
    values = linear_values(lo, hi, points, spacing)
    figure_dir = Path(figure_dir or out)
    figure_dir.mkdir(parents=True, exist_ok=True)
    given = tuple((overrides or {}).items())
    calibrated = calibration(engine, calibrate, given)
    fixed = (*given, *calibrated)
    base = engine_at(SweepSpec(engine, PARAM, values, overrides=fixed), values[0])
    limits = (base.piston.stroke_limit, base.displacer.stroke_limit)
    table = StudyTable(engine, (lo, hi), None, calibration=calibrated, overrides=given,
                       design_load=load_engine(engine, overrides=dict(given)).load.resistance,
                       log=spacing == "log")
    if figures in ("1", "both"):
        table.fig1 = [run_curve(Curve(key, label, key, fixed), engine, values, out / "fig1",
                                workers) for key, label in FIG1_CURVES]
        table.figures.append(_stroke_panels(table.fig1, "Fig. 1", limits,
                                            figure_dir / "spre_fig1_strokes.png", table.log))
    if figures in ("2", "both"):
        table.fig2 = [run_curve(Curve(f"psi_tr_{psi:.1e}_{elements}",
                                      f"Psi_tr = {psi:.1e} Pa s^2/m^6, {elements}", elements,
                                      (*fixed, ("pressure_drop.turbulent", psi))),
                                engine, values, out / "fig2", workers)
                      for elements in FIG2_ELEMENTS for psi in PSI_TR]
        table.figures.append(_fig2(table.fig2, limits, figure_dir / "spre_fig2.png", table.log))
    table.critical = linear_critical(engine, fixed, table.fig1)
    (out / "table.md").write_text(table.markdown() + "\n", encoding="utf-8")
    return table

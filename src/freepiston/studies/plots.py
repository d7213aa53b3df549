"""Plots of sweeps: strokes and powers against the swept parameter (PNG, Agg).

Every curve shows its converged points; collision points are marked with a cross
at the stroke the solver reports (on the stroke-limit line if it reports none),
stall points with a triangle on the zero line, and any other failure with a
square, in the curve's color, so no point is hidden.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path

from .sweep import fold_values

STATUS_MARKERS = {"collision": ("X", 60), "stall": ("v", 40), "other": ("s", 30)}
METHOD_STYLE = {"linearized": "-", "nonlinear": "--", "shooting": ":"}


def pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _num(row: Mapping[str, object], key: str) -> float:
    value = row.get(key)
    return float(value) if isinstance(value, int | float) and math.isfinite(value) else math.nan


def mark_statuses(ax, rows: Sequence[Mapping[str, object]], key: str, scale: float,
                  limit: float | None, color: str, labelled: set[str]) -> None:
    """Mark the non-ok points of ``rows`` in the curve's color; one black legend entry
    per kind of failure and axis (``labelled`` holds the kinds already in the legend)."""
    for row in rows:
        status = str(row["status"])
        if status == "ok":
            continue
        kind = status if status in STATUS_MARKERS else "other"
        y = _num(row, key) * scale
        if kind == "stall" or not math.isfinite(y):
            y = 0.0 if kind != "collision" or limit is None else limit * scale
        marker, size = STATUS_MARKERS[kind]
        ax.scatter([row["value"]], [y], marker=marker, s=size, color=color, zorder=5)
        if kind not in labelled:
            labelled.add(kind)
            ax.scatter([], [], marker=marker, s=size, color="black",
                       label=kind if kind != "other" else "not converged / error")


def curve_end(rows: Sequence[Mapping[str, object]]) -> list[Mapping[str, object]]:
    """The rows with only the first collision past the stable points (the curve's end)."""
    ok = [float(r["value"]) for r in rows if r["status"] == "ok"]  # type: ignore[arg-type]
    last = max(ok) if ok else -math.inf
    ends = [r for r in rows if r["status"] == "collision" and float(r["value"]) > last]
    end = min(ends, key=lambda r: float(r["value"]), default=None)  # type: ignore[arg-type]
    return [r for r in rows if r["status"] != "collision" or r is end]


def plot_curve(ax, rows: Sequence[Mapping[str, object]], key: str, scale: float = 1.0,
               label: str | None = None, limit: float | None = None,
               labelled: set[str] | None = None, color: str = "C0",
               end_only: bool = False, **style) -> None:
    """One curve through the ok points, with every other point marked by its status
    (``end_only``: of the collisions, only the curve's end)."""
    labelled = set() if labelled is None else labelled
    rows = curve_end(rows) if end_only else rows
    ok = [r for r in rows if r["status"] == "ok" and math.isfinite(_num(r, key))]
    # one line per branch (a sweep that passes a fold leaves its branch); drawn even when
    # empty, so that the label stays in the legend
    for k, part in enumerate(branch_parts(ok)):
        ax.plot([r["value"] for r in part], [_num(r, key) * scale for r in part], marker=".",
                markersize=3, label=label if k == 0 else None, color=color, **style)
    mark_statuses(ax, rows, key, scale, limit, color, labelled)


def branch_parts(rows: Sequence[Mapping[str, object]]) -> list[list[Mapping[str, object]]]:
    """``rows`` cut where their ``branch`` number changes (one part if they have none)."""
    parts: list[list[Mapping[str, object]]] = [[]]
    for row in rows:
        if parts[-1] and row.get("branch") != parts[-1][-1].get("branch"):
            parts.append([])
        parts[-1].append(row)
    return parts


def draw_folds(ax, rows: Sequence[Mapping[str, object]], labelled: set[str]) -> None:
    """A dashed vertical line at every fold the rows report (one legend entry)."""
    for value in (v for r in rows for v in fold_values(r)):
        ax.axvline(value, color="grey", linewidth=0.8, linestyle="--",
                   label=None if "fold" in labelled else "fold")
        labelled.add("fold")


def draw_limits(ax, limits: tuple[float, float], scale: float = 2e3) -> None:
    """Dotted stroke-limit lines (one if piston and displacer share the limit)."""
    if math.isclose(limits[0], limits[1]):
        ax.axhline(scale * limits[0], color="grey", linewidth=0.8, linestyle=":",
                   label="stroke limit")
        return
    for limit, color, name in ((limits[0], "C0", "piston"), (limits[1], "C1", "displacer")):
        ax.axhline(scale * limit, color=color, linewidth=0.8, linestyle=":",
                   label=f"{name} stroke limit")


def plot_sweep(rows: Sequence[Mapping[str, object]], out_dir: str | Path, *, param: str,
               unit: str, stroke_limits: tuple[float, float], methods: Sequence[str]
               ) -> list[Path]:
    """``stroke.png`` and ``power.png`` of a sweep; returns the paths written."""
    plt = pyplot()
    out = Path(out_dir)
    xlabel = f"{param} ({unit})"
    paths = []
    fig, ax = plt.subplots(figsize=(7, 4.5))
    labelled: set[str] = set()
    for method in methods:
        sub = [r for r in rows if r["method"] == method]
        ls = METHOD_STYLE.get(method, "-.")
        plot_curve(ax, sub, "piston_amplitude_m", 2e3, f"piston, {method}", stroke_limits[0],
                   labelled, color="C0", linestyle=ls)
        plot_curve(ax, sub, "displacer_amplitude_m", 2e3, f"displacer, {method}",
                   stroke_limits[1], labelled, color="C1", linestyle=ls)
        draw_folds(ax, sub, labelled)
    draw_limits(ax, stroke_limits)
    ax.set(xlabel=xlabel, ylabel="stroke = 2 x amplitude (mm)", title="Strokes")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    paths.append(_save(fig, out / "stroke.png"))
    fig, ax = plt.subplots(figsize=(7, 4.5))
    labelled = set()
    for method in methods:
        sub = [r for r in rows if r["method"] == method]
        ls = METHOD_STYLE.get(method, "-.")
        for key, color, name in (("power_indicated_w", "C2", "indicated"),
                                 ("power_useful_w", "C3", "useful"),
                                 ("power_dissipated_w", "C4", "dissipated")):
            plot_curve(ax, sub, key, 1e-3, f"{name}, {method}", None, labelled, color=color,
                       linestyle=ls)
        draw_folds(ax, sub, labelled)
    ax.set(xlabel=xlabel, ylabel="power (kW)", title="Powers")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    paths.append(_save(fig, out / "power.png"))
    return paths


def _save(fig, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    pyplot().close(fig)
    return path

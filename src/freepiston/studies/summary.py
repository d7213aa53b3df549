"""What a sweep found, per method: where it runs, where it collides, where it stalls."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from itertools import pairwise

from ..results import FAILED_STATUSES
from .sweep import SweepResult, fold_values


def ranges(rows: Sequence[Mapping[str, object]]) -> dict[str, object]:
    """Status counts, the span of ok points, and the extreme collision / stall values."""
    by: dict[str, list[float]] = {}
    for r in rows:
        by.setdefault(str(r["status"]), []).append(float(r["value"]))  # type: ignore[arg-type]
    ok = by.get("ok", [])
    return {
        "counts": {k: len(v) for k, v in sorted(by.items())},
        "ok_from": min(ok) if ok else None, "ok_to": max(ok) if ok else None,
        "collision_values": sorted(by.get("collision", [])),
        "stall_values": sorted(by.get("stall", [])),
    }


def branches(rows: Sequence[Mapping[str, object]]) -> dict[int, list[int]]:
    """The point indices on each branch (the rows' ``branch`` numbers; none: no branches)."""
    out: dict[int, list[int]] = {}
    for r in rows:
        if r.get("branch") is not None and r["status"] in ("ok", "collision"):
            out.setdefault(int(r["branch"]), []).append(int(r["index"]))  # type: ignore[arg-type]
    return out


def fold_lines(rows: Sequence[Mapping[str, object]], unit: str = "") -> list[str]:
    """One line per fold (where, between which points) and one per branch (its points),
    for a method that reports them (``harmonic``); none otherwise."""
    lines = []
    for before, row in pairwise(rows):
        passed = row["status"] in ("ok", "collision") and row.get("branch") == before.get(
            "branch")  # the branch came back to the next point (two folds)
        lines += [f"  fold at {v:.8g} {unit} (between points {before['index']} and "
                  f"{row['index']}: {float(before['value']):.6g} and {float(row['value']):.6g} "
                  f"{unit}){', passed' if passed else ''}" for v in fold_values(row)]
    found = branches(rows)
    if len(found) > 1 or lines:
        lines += [f"  branch {n}: points {', '.join(map(str, idx))}"
                  for n, idx in sorted(found.items())]
    return lines


def _span(values: list[float], unit: str) -> str:
    if not values:
        return "none"
    return f"{values[0]:.6g} {unit}" if len(values) == 1 else \
        f"{len(values)} points, {values[0]:.6g} to {values[-1]:.6g} {unit}"


def summarize(result: SweepResult) -> dict[str, object]:
    """A JSON-ready summary with human lines; ``failed`` counts the points whose solve
    failed, by status (:data:`freepiston.results.FAILED_STATUSES`: ``error``,
    ``not_converged``)."""
    unit = result.rows[0]["unit"] if result.rows else ""
    out: dict[str, object] = {"csv": str(result.csv_path), "param": result.spec.param,
                              "methods": {}, "lines": []}
    failed: dict[str, int] = {}
    for method in result.spec.methods:
        info = ranges(result.by_method(method))
        out["methods"][method] = info  # type: ignore[index]
        by_status: dict[str, int] = info["counts"]  # type: ignore[assignment]
        for status in FAILED_STATUSES & by_status.keys():
            failed[status] = failed.get(status, 0) + by_status[status]
        counts = ", ".join(f"{k} {v}" for k, v in by_status.items())
        ok = "none" if info["ok_from"] is None else \
            f"{info['ok_from']:.6g} to {info['ok_to']:.6g} {unit}"
        out["lines"].append(  # type: ignore[union-attr]
            f"{method}: {counts}; ok {ok}; collision {_span(info['collision_values'], unit)}; "
            f"stall {_span(info['stall_values'], unit)}")
        rows = result.by_method(method)
        info.update(folds=[v for r in rows for v in fold_values(r)], branches=branches(rows))
        out["lines"] += fold_lines(rows, str(unit))  # type: ignore[operator]
    out["failed"] = failed
    return out

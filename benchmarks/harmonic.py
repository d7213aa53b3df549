"""Harmonic balance against shooting and brute-force stepping on re1000.

    python benchmarks/harmonic.py [--harmonics 10 --table 1,2,4,8,10,16] [--cells 1/4/1]
                                  [--converged-grid 4/32/4 | none] [--only-grid]
                                  [--points 50] [--sample 5] [--no-sweep] [--json]

In one process, after a warm-up of both solvers (Numba caches loaded):

1. the periodic state from a cold start (the engine at rest) by shooting
   (``find_limit_cycle``, with its Floquet multipliers) and by harmonic balance
   (``find_periodic_state``) at each N of ``--table`` (M = 4N), without and, at
   ``--harmonics``, with the Floquet multipliers from Hill's matrix; the relative
   differences in frequency, amplitudes, indicated power and heat in;
2. a ``--points`` load sweep (``load.damping`` 450..750 N s/m) by harmonic balance with
   continuation (each point from the previous one's coefficients), without and with
   the multipliers, against brute-force stepping (the nodal model run to its periodic
   steady state, extrapolated; sweep method ``nodal``, which gives no multipliers) at
   ``--sample`` evenly spaced points, its time scaled to all points
   (``brute_force_extrapolated``).

3. on a converged grid (``--converged-grid``), the cold solve against the solver's former
   start and ordering in the same process (``converged_grid_speedup``), and a warm start.

``speedup_vs_shooting`` compares the periodic state at ``--harmonics`` without the
multipliers (``speedup_with_stability``: with them); ``max_relative_difference`` is the
largest of the differences at ``--harmonics``.
"""

from __future__ import annotations

import argparse
import json
import shutil
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

PARAM, LOW, HIGH = "load.damping", 450.0, 750.0
COMPARED = ("frequency_hz", "piston_amplitude_m", "displacer_amplitude_m", "power_indicated_w",
            "heat_in_w")


def warm_up() -> None:
    """Load every compiled kernel once (small model), so that no timing includes it."""
    from freepiston import load_engine
    from freepiston.harmonic import HarmonicOptions, find_periodic_state
    from freepiston.limit_cycle import LimitCycleOptions, find_limit_cycle

    engine = load_engine("re1000")
    cells = dict(heater_cells=1, regenerator_cells=1, cooler_cells=1)
    find_periodic_state(engine, HarmonicOptions(harmonics=2, **cells))
    find_limit_cycle(engine, options=LimitCycleOptions(**cells))


def differences(a: dict, b: dict) -> dict[str, float]:
    """``a / b - 1`` for the compared keys."""
    return {k: a[k] / b[k] - 1.0 for k in COMPARED}


def periodic_table(harmonics: int, table: list[int], cells: dict[str, int]
                   ) -> dict[str, object]:
    """Shooting and harmonic balance from cold starts; the table against N."""
    from freepiston import load_engine
    from freepiston.harmonic import HarmonicOptions, find_periodic_state
    from freepiston.limit_cycle import LimitCycleOptions, find_limit_cycle

    engine = load_engine("re1000")
    clock = time.perf_counter()
    shot = find_limit_cycle(engine, options=LimitCycleOptions(**cells))
    shooting_s = time.perf_counter() - clock
    ref = shot.to_dict()
    rows = []
    for n in sorted(set(table) | {harmonics}):
        clock = time.perf_counter()
        state = find_periodic_state(engine, HarmonicOptions(harmonics=n, stability=False,
                                                            **cells))
        seconds = time.perf_counter() - clock
        row = {"harmonics": n, "samples": state.options.sample_count, "status": state.status,
               "seconds": seconds}
        if state.ok:
            row.update(differences(state.to_dict(), ref))
        rows.append(row)
    clock = time.perf_counter()
    full = find_periodic_state(engine, HarmonicOptions(harmonics=harmonics, **cells))
    with_stability_s = time.perf_counter() - clock
    at_n = next(r for r in rows if r["harmonics"] == harmonics)
    return {
        "shooting_s": shooting_s, "shooting_status": shot.status,
        "harmonic_s": at_n["seconds"], "harmonic_with_stability_s": with_stability_s,
        "speedup_vs_shooting": shooting_s / at_n["seconds"],
        "speedup_with_stability": shooting_s / with_stability_s,
        "max_relative_difference": max(abs(at_n[k]) for k in COMPARED) if full.ok else None,
        "floquet_max_abs_shooting": shot.floquet_max_abs if shot.floquet else None,
        "floquet_max_abs_hill": full.floquet_max_abs if full.floquet else None,
        "multipliers_shooting": [float(abs(m)) for m in shot.floquet.nontrivial[:5]],
        "multipliers_hill": [float(abs(m)) for m in full.floquet.nontrivial[:5]] if full.floquet
        else [],
        "table": rows,
    }


def converged_grid(cells: str, harmonics: int) -> dict[str, object]:
    """The periodic state on a converged grid (``cells``, docs/harmonic.md section 5) from a
    cold start: the solver as it is (a coarser grid's state as the start, forward
    differences, COLAMD ordering) against its former path in the same process (the onset
    mode as the start, central differences, the minimum-degree ordering of ``A^T + A``);
    then a warm start from it at a load 2 % higher (a sweep's next point)."""
    from freepiston import load_engine
    from freepiston.harmonic import HarmonicOptions, core, find_periodic_state

    engine = load_engine("re1000")
    grid = dict(zip(("heater_cells", "regenerator_cells", "cooler_cells"),
                    map(int, cells.split("/")), strict=True))
    opt = HarmonicOptions(harmonics=harmonics, stability=False, **grid)

    def timed(options, engine=engine, guess=None):
        clock = time.perf_counter()
        state = find_periodic_state(engine, options, guess=guess)
        return time.perf_counter() - clock, state

    ordering = core.ORDERING
    core.ORDERING = "MMD_AT_PLUS_A"
    try:  # without the coarse start, every Jacobian is by central differences
        base_s, base = timed(replace(opt, coarse_start=False))
    finally:
        core.ORDERING = ordering
    new_s, new = timed(opt)
    moved = load_engine("re1000", overrides={PARAM: 1.02 * engine.load.damping})
    warm_s, warm = timed(opt, moved, new)
    return {
        "converged_grid": cells, "converged_grid_status": new.status,
        "converged_grid_s": new_s, "converged_grid_baseline_s": base_s,
        "converged_grid_baseline_status": base.status,
        "converged_grid_speedup": base_s / new_s,
        "converged_grid_power_difference": new.summary.power_indicated_w
        / base.summary.power_indicated_w - 1.0 if new.summary and base.summary else None,
        "converged_grid_tried": new.tried,
        "converged_grid_warm_start_s": warm_s, "converged_grid_warm_start_status": warm.status,
    }


def chain(values: tuple[float, ...], stability: bool, cells: dict[str, int]
          ) -> tuple[float, list[str]]:
    """Wall time and statuses of the sweep by harmonic balance, each point warm-started
    from the previous one's coefficients (the ``harmonic`` sweep method's chain)."""
    from freepiston import load_engine
    from freepiston.harmonic import HarmonicOptions, find_periodic_state

    opt = HarmonicOptions(stability=stability, **cells)
    clock, previous, statuses = time.perf_counter(), None, []
    for value in values:
        state = find_periodic_state(load_engine("re1000", overrides={PARAM: value}), opt,
                                    guess=previous)
        statuses.append(state.status)
        previous = state if state.coefficients is not None else None
    return time.perf_counter() - clock, statuses


def brute_force(values: tuple[float, ...], cells: dict[str, int]) -> tuple[float, list]:
    """Wall time and rows of the serial sweep by the nodal model run to its periodic steady
    state (method ``nodal``: extrapolated stepping)."""
    from freepiston.studies.sweep import SweepSpec, run_sweep

    out = Path(tempfile.mkdtemp(prefix="harmonic-bench-"))
    grid = tuple((f"solver.{name}", count) for name, count in cells.items())
    spec = SweepSpec("re1000", PARAM, values, ("nodal",), overrides=grid,
                     batch_size=len(values))
    clock = time.perf_counter()
    result = run_sweep(spec, out / "nodal", workers=1)
    seconds = time.perf_counter() - clock
    shutil.rmtree(out, ignore_errors=True)
    return seconds, result.rows


def sweep(points: int, sample: int, cells: dict[str, int]) -> dict[str, object]:
    from freepiston.studies.sweep import linear_values

    values = linear_values(LOW, HIGH, points)
    hb_s, statuses = chain(values, False, cells)
    hb_stab_s, statuses_stab = chain(values, True, cells)
    step = max(1, round(points / sample)) if sample else 1
    brute_s, brute = brute_force(values[::step], cells)
    brute_total = brute_s * len(values) / len(values[::step])
    return {
        "sweep_param": PARAM, "sweep_range": [LOW, HIGH], "sweep_points": len(statuses),
        "sweep_points_converged": sum(s in ("ok", "collision") for s in statuses),
        "sweep_statuses": {s: statuses.count(s) for s in sorted(set(statuses))},
        "sweep_statuses_with_stability": {s: statuses_stab.count(s)
                                          for s in sorted(set(statuses_stab))},
        "sweep_harmonic_s": hb_s, "sweep_harmonic_with_stability_s": hb_stab_s,
        "brute_force_points": len(brute), "brute_force_statuses": {
            s: sum(r["status"] == s for r in brute) for s in sorted({r["status"] for r in brute})},
        "brute_force_measured_s": brute_s, "brute_force_s": brute_total,
        "brute_force_extrapolated": len(brute) < len(values),
        "sweep_speedup_vs_brute_force": brute_total / hb_s,
        "sweep_speedup_with_stability": brute_total / hb_stab_s,
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--harmonics", type=int, default=10)
    parser.add_argument("--table", default="1,2,4,8,10,16",
                        help="comma list of harmonic counts for the table")
    parser.add_argument("--points", type=int, default=50)
    parser.add_argument("--sample", type=int, default=5,
                        help="brute-force points (evenly spaced; 0: all)")
    parser.add_argument("--cells", metavar="H/R/K", default="1/4/1",
                        help="heater/regenerator/cooler cells of the periodic-state table "
                        "and the sweep (default %(default)s, where shooting and stepping "
                        "take seconds a point)")
    parser.add_argument("--converged-grid", metavar="H/R/K", default="4/32/4",
                        help="grid of the converged-grid timing (default %(default)s: the "
                        "bundled engines' grid, converged to 1 %% in docs/harmonic.md, "
                        "section 5; 'none' to skip)")
    parser.add_argument("--only-grid", action="store_true",
                        help="only the converged-grid timing (no shooting, no sweep)")
    parser.add_argument("--no-sweep", action="store_true")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)
    warm_up()
    names = ("heater_cells", "regenerator_cells", "cooler_cells")
    cells = dict(zip(names, map(int, args.cells.split("/")), strict=True))
    report: dict[str, object] = {"engine": "re1000", "harmonics": args.harmonics,
                                 "cells": args.cells}
    if args.converged_grid != "none":
        report.update(converged_grid(args.converged_grid, args.harmonics))
    if args.only_grid:
        print(json.dumps(report, indent=2) if args.json else
              "\n".join(f"{k}: {v}" for k, v in report.items()))
        return 0
    report.update(periodic_table(args.harmonics, [int(n) for n in args.table.split(",")],
                                 cells))
    if not args.no_sweep:
        report.update(sweep(args.points, args.sample, cells))
    if args.json:
        print(json.dumps(report, indent=2))
        return 0
    for key, value in report.items():
        if key != "table":
            print(f"{key}: {value}")
    print("  N    M  status      s     " + "  ".join(f"{k[:14]:>14s}" for k in COMPARED))
    for row in report["table"]:
        cells = "  ".join(f"{row[k]:14.2e}" if k in row else f"{'':14s}" for k in COMPARED)
        print(f"{row['harmonics']:3d} {row['samples']:4d}  {row['status']:8s} "
              f"{row['seconds']:6.2f}  {cells}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

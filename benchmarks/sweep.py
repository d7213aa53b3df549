"""Nonlinear load sweep of re1000 (its 2019 input set): shooting with continuation against
brute force.

    python benchmarks/sweep.py [--points 50] [--sample K] [--shooting-only] [--json]

Shooting (method ``shooting``: ``freepiston.limit_cycle.find_limit_cycle``) runs
the sweep as one continuation chain, each point starting Newton from the previous
point's limit cycle. Brute force (method ``integration``:
``steady_by_integration``, the same model and summary) integrates to the periodic
steady state at each point. Reported: both wall times, the speedup (target >= 10)
and the largest difference in piston and displacer amplitude over points where
both are steady. ``--sample K`` integrates only K evenly spaced points of the grid
(brute force costs about 80 s a point on re1000) and scales its time by N/K; the
report says so (``brute_force_extrapolated``). ``--shooting-only`` skips brute force
(no speedup then): for a quick look at the shooting side.
"""

from __future__ import annotations

import argparse
import json
import shutil
import sys
import tempfile
import time
from pathlib import Path

from freepiston.engine.loading import reference_engine_file
from freepiston.studies.methods import MethodUnavailableError, make_method
from freepiston.studies.sweep import SweepSpec, linear_values, run_sweep

PARAM, LOW, HIGH = "load.damping", 450.0, 750.0


def timed_sweep(method: str, values: tuple[float, ...], workers: int, out: Path
                ) -> tuple[float, list]:
    """Wall time and rows of one sweep (both sides run serially: ``workers=1``)."""
    spec = SweepSpec(str(reference_engine_file("re1000_2019")), PARAM, values, (method,),
                     batch_size=len(values))  # one chain: continuation along the whole sweep
    shutil.rmtree(out / method, ignore_errors=True)  # time a full run, not a resume
    start = time.perf_counter()
    result = run_sweep(spec, out / method, workers=workers)
    return time.perf_counter() - start, result.rows


def max_stroke_difference(a: list, b: list) -> float | None:
    """Largest |amplitude difference| (m) at the values of ``b`` where both are steady."""
    by_value = {row["value"]: row for row in a}
    diffs = [abs(float(x[k]) - float(y[k])) for y in b if (x := by_value.get(y["value"]))
             and x["status"] == y["status"] == "ok"
             for k in ("piston_amplitude_m", "displacer_amplitude_m")]
    return max(diffs) if diffs else None


def _counts(rows: list) -> dict[str, int]:
    counts: dict[str, int] = {}
    for r in rows:
        counts[str(r["status"])] = counts.get(str(r["status"]), 0) + 1
    return counts


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=50)
    parser.add_argument("--sample", type=int, default=0,
                        help="brute force at this many grid points only (0: all)")
    parser.add_argument("--shooting-only", action="store_true", help="skip brute force")
    parser.add_argument("--out", help="directory for the sweep files (default: temporary)")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)
    out = Path(args.out or tempfile.mkdtemp(prefix="sweep-bench-"))
    values = linear_values(LOW, HIGH, args.points)
    step = max(1, round(args.points / args.sample)) if args.sample else 1
    sample = values[::step]
    report: dict[str, object] = {"engine": "re1000", "param": PARAM, "range": [LOW, HIGH],
                                 "points": args.points,
                                 "brute_force_points": 0 if args.shooting_only else len(sample),
                                 "brute_force_extrapolated": len(sample) < len(values)}
    try:
        make_method("shooting").check()
    except MethodUnavailableError as exc:
        report["note"] = str(exc)
        shot, shoot_time = [], None
    else:
        shoot_time, shot = timed_sweep("shooting", values, 1, out)
        report.update(shooting_s=shoot_time, shooting_statuses=_counts(shot))
    if not args.shooting_only:
        brute_time, brute = timed_sweep("integration", sample, 1, out)
        brute_total = brute_time * len(values) / len(sample)
        report.update(brute_force_measured_s=brute_time, brute_force_s=brute_total,
                      brute_force_statuses=_counts(brute),
                      speedup=brute_total / shoot_time if shoot_time else None,
                      max_stroke_difference=max_stroke_difference(shot, brute) if shot else None)
    if args.json:
        print(json.dumps(report, indent=2))
    else:
        for key, value in report.items():
            print(f"{key}: {value}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

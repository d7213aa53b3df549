"""Nonlinear load sweep of re1000: shooting with continuation against brute force.

    python benchmarks/sweep.py [--points 50] [--workers 1] [--json]

Brute force integrates the nodal model to its periodic steady state at every
point (method ``nonlinear``, each run started at the previous point's amplitude);
shooting solves the limit cycle directly, continued from the previous point
(method ``shooting``). Both run the same sweep, on the same continuation chains.
Reported: both wall times, the speedup (target >= 10) and the largest difference
in piston and displacer amplitude over points where both are steady.
Without a shooting solver in the tree the brute-force side runs alone and the
speedup is ``null``.
"""

from __future__ import annotations

import argparse
import json
import math
import shutil
import sys
import tempfile
import time
from pathlib import Path

from freepiston.studies.methods import MethodUnavailableError, make_method
from freepiston.studies.sweep import SweepSpec, linear_values, run_sweep

PARAM, LOW, HIGH = "load.damping", 450.0, 750.0


def timed_sweep(method: str, points: int, workers: int, out: Path) -> tuple[float, list]:
    spec = SweepSpec("re1000", PARAM, linear_values(LOW, HIGH, points), (method,),
                     batch_size=points)  # one chain: continuation along the whole sweep
    shutil.rmtree(out / method, ignore_errors=True)  # time a full run, not a resume
    start = time.perf_counter()
    result = run_sweep(spec, out / method, workers=workers)
    return time.perf_counter() - start, result.rows


def max_stroke_difference(a: list, b: list) -> float | None:
    """Largest |amplitude difference| (m) over points where both runs are steady."""
    diffs = [abs(float(x[k]) - float(y[k])) for x, y in zip(a, b, strict=True)
             if x["status"] == y["status"] == "ok"
             for k in ("piston_amplitude_m", "displacer_amplitude_m")]
    return max(diffs) if diffs else None


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=50)
    parser.add_argument("--workers", type=int, default=1,
                        help="processes per sweep (1: serial, the fair comparison)")
    parser.add_argument("--out", help="directory for the sweep files (default: temporary)")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)
    out = Path(args.out or tempfile.mkdtemp(prefix="sweep-bench-"))
    report: dict[str, object] = {"engine": "re1000", "param": PARAM, "range": [LOW, HIGH],
                                 "points": args.points, "workers": args.workers}
    brute_time, brute = timed_sweep("nonlinear", args.points, args.workers, out)
    report["brute_force_s"] = brute_time
    report["brute_force_statuses"] = _counts(brute)
    try:
        make_method("shooting").check()
    except MethodUnavailableError as exc:
        report.update(shooting_s=None, speedup=None, max_stroke_difference=None,
                      note=str(exc))
    else:
        shoot_time, shot = timed_sweep("shooting", args.points, args.workers, out)
        report.update(shooting_s=shoot_time, speedup=brute_time / shoot_time,
                      shooting_statuses=_counts(shot),
                      max_stroke_difference=max_stroke_difference(brute, shot))
    if args.json:
        print(json.dumps(report, indent=2, default=_nan_none))
    else:
        for key, value in report.items():
            print(f"{key}: {value}")
    return 0


def _counts(rows: list) -> dict[str, int]:
    counts: dict[str, int] = {}
    for r in rows:
        counts[str(r["status"])] = counts.get(str(r["status"]), 0) + 1
    return counts


def _nan_none(value: object) -> object:
    return None if isinstance(value, float) and not math.isfinite(value) else str(value)


if __name__ == "__main__":
    sys.exit(main())

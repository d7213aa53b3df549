"""Speed of the linearized solver: one operating point, and a 1000-point load sweep.

    python benchmarks/linearized.py [--engine re1000] [--elements all] [--json]

``point_ms``: one steady state from scratch (linear mode, amplitude bracketing, solve),
best of several repeats; ``kernel_us``: one kernel call at a finite stroke, and
``kernel_ratio_vs_no_thermal_lag`` and ``kernel_ratio_vs_no_passage_flows``: over the
same call without that element, in the same process (the machine-independent cost of
the regenerator's profile and of the passages' own flows, docs/linearized.md, Section
11); ``sweep_1000_s``: 1000 load values,
warm-started along the branch. Compilation happens once beforehand and is not
counted. Times are CPU time of this (single-threaded) process, so that other jobs on
the machine do not count; the wall-clock figures are printed alongside.
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from freepiston import load_engine
from freepiston.linearized.elements import parse_elements
from freepiston.linearized.solver import machine, solve_machine, sweep


def load_path(engine) -> str:
    return "load.resistance" if engine.load.kind == "alternator" else "load.damping"


def _clock() -> tuple[float, float]:
    return time.process_time(), time.perf_counter()


def _since(start: tuple[float, float]) -> tuple[float, float]:
    now = _clock()
    return now[0] - start[0], now[1] - start[1]


def bench_point(engine, elements: str, repeats: int = 50) -> tuple[float, float]:
    m = machine(engine, elements)
    solve_machine(m)  # compile
    best = (float("inf"), float("inf"))
    for _ in range(5):
        start = _clock()
        for _ in range(repeats):
            result = solve_machine(m)
        cpu, wall = _since(start)
        best = (min(best[0], cpu / repeats), min(best[1], wall / repeats))
    assert result.status in ("ok", "collision", "stall"), result.message
    return best[0] * 1e3, best[1] * 1e3


def bench_kernel(engine, elements: str, calls: int = 20000) -> float:
    """Best of 5 over ``calls`` kernel evaluations at the RE-1000's order of stroke (us)."""
    m = machine(engine, elements)
    m.evaluate(0.014, 0.9, 0.7, 250.0)  # compile
    best = float("inf")
    for _ in range(5):
        start = time.process_time()
        for _ in range(calls):
            m.evaluate(0.014, 0.9, 0.7, 250.0)
        best = min(best, (time.process_time() - start) / calls)
    return best * 1e6


def bench_sweep(engine, elements: str, n: int = 1000) -> tuple[float, float, dict]:
    path = load_path(engine)
    base = getattr(engine.load, path.split(".")[1])
    values = base * np.linspace(0.8, 1.6, n)
    sweep(engine, path, values[:5], elements)  # compile
    start = _clock()
    s = sweep(engine, path, values, elements)
    cpu, wall = _since(start)
    counts = {status: s.status.count(status) for status in set(s.status)}
    return cpu, wall, counts


def without(elements: str, name: str) -> str:
    """``elements`` as a comma list without ``name``."""
    return ",".join(e for e in parse_elements(elements).names if e != name)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--engine", default="re1000")
    parser.add_argument("--elements", default="all")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    engine = load_engine(args.engine)
    point_ms, point_wall_ms = bench_point(engine, args.elements)
    kernel_us = bench_kernel(engine, args.elements)
    ratios = {f"kernel_ratio_vs_no_{name}": kernel_us / bench_kernel(engine, without(
        args.elements, name)) for name in ("thermal_lag", "passage_flows")}
    sweep_s, sweep_wall_s, counts = bench_sweep(engine, args.elements)
    data = {"engine": args.engine, "elements": args.elements, "point_ms": point_ms,
            "kernel_us": kernel_us, **ratios, "sweep_1000_s": sweep_s,
            "point_wall_ms": point_wall_ms,
            "sweep_1000_wall_s": sweep_wall_s, "sweep_statuses": counts}
    if args.json:
        print(json.dumps(data, indent=2))
    else:
        print(f"{args.engine} ({args.elements}): one point {point_ms:.3f} ms CPU "
              f"({point_wall_ms:.3f} ms wall), one kernel call {kernel_us:.2f} us ("
              + ", ".join(f"{v:.3f} x {k.removeprefix('kernel_ratio_vs_')}"
                          for k, v in ratios.items())
              + f"), 1000-point sweep of "
              f"{load_path(engine)} {sweep_s:.3f} s CPU ({sweep_wall_s:.3f} s wall)  {counts}")


if __name__ == "__main__":
    main()

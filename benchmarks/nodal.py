"""Benchmark of the nodal solver: compiled integrator loop against solve_ivp on a NumPy RHS.

Runs the RE-1000 nodal model (free mode, self-starting) for N cycles two ways in one
process, with the same equations, tolerances and initial state:

1. this solver: the Numba-compiled right-hand side inside the Numba-compiled stepping loop
   (``--method``: the solver's default DOPRI5, or the ROS34PW2 Rosenbrock W-method);
2. the NumPy transcription of the same equations (``freepiston.nodal.reference``) driven by
   ``scipy.integrate.solve_ivp(method="RK45")``.

Prints both wall times, their ratio, simulated cycles per wall second, and the largest
difference between the two final states (each state relative to its nominal size). The
one-time compilation cost is measured separately, in a subprocess with an empty cache.

    python benchmarks/nodal.py [--cycles 100] [--baseline-cycles N] [--physics full|matched]
                               [--method dopri5|rosenbrock] [--json]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from dataclasses import replace

import numpy as np

COMPILE_SNIPPET = """
import time
t0 = time.perf_counter()
from freepiston import load_engine
from freepiston.engine.loading import reference_engine_file
from freepiston.nodal import NodalOptions, simulate
simulate(load_engine(reference_engine_file("re1000_2019")),
         NodalOptions(max_cycles=1, regenerator_cells=1))
print(time.perf_counter() - t0)
"""


def compile_seconds() -> float:
    """Cold start (import + Numba compilation of every kernel) with an empty cache."""
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        out = subprocess.run([sys.executable, "-c", COMPILE_SNIPPET], env=env, check=True,
                             capture_output=True, text=True)
    return float(out.stdout.strip().splitlines()[-1])


def build(cells: tuple[int, int, int], rtol: float, atol: float, physics: str = "full",
          method: str | None = None):
    from freepiston import load_engine
    from freepiston.engine.loading import reference_engine_file
    from freepiston.nodal import NodalOptions, build_model

    engine = load_engine(reference_engine_file("re1000_2019"))
    opts = NodalOptions(heater_cells=cells[0], regenerator_cells=cells[1],
                        cooler_cells=cells[2], rtol=rtol, atol=atol, physics=physics)
    if method is not None:
        opts = replace(opts, method=method)
    return engine, opts, build_model(engine, opts)


def run_compiled(model, cycles: int) -> tuple[float, float, np.ndarray, int]:
    """``(wall seconds, end time, final state, steps)``: N cycles by the solver's cycle loop,
    then the same span again as one call (the timed run) for the state comparison."""
    from freepiston.nodal import simulate
    from freepiston.nodal.solver import integrate

    result = simulate(model.engine, model.options.__class__(
        **{**model.options.to_dict(), "max_cycles": cycles, "stop_at_steady": False}))
    if len(result.cycles) < cycles:
        raise RuntimeError(f"the run ended after {len(result.cycles)} cycles ({result.status})")
    t_end = result.final.time_s
    start = time.perf_counter()
    y_end, _, _ = integrate(model, model.y0, 0.0, t_end)
    wall = time.perf_counter() - start
    return wall, t_end, y_end, result.steps


def run_baseline(model, t_end: float) -> tuple[float, np.ndarray, int]:
    from scipy.integrate import solve_ivp

    from freepiston.nodal.reference import make_rhs

    rtol, atol = model.tolerances()
    atol = atol.copy()
    atol[model.n_physical:] = 1e30  # cycle integrals: outside the error norm, as in the kernel
    f = make_rhs(model.scal, model.cell, model.ip)
    start = time.perf_counter()
    sol = solve_ivp(f, (0.0, t_end), model.y0, method="RK45", rtol=rtol, atol=atol)
    wall = time.perf_counter() - start
    if not sol.success:
        raise RuntimeError(sol.message)
    return wall, sol.y[:, -1], int(sol.t.size - 1)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cycles", type=int, default=100)
    ap.add_argument("--baseline-cycles", type=int, default=None,
                    help="run the NumPy baseline on fewer cycles and scale its time linearly")
    ap.add_argument("--cells", default="2,2,2", help="heater,regenerator,cooler cells")
    ap.add_argument("--rtol", type=float, default=1e-6)
    ap.add_argument("--atol", type=float, default=1e-9, help="relative to each state's size")
    ap.add_argument("--physics", default="full", choices=("full", "matched"))
    ap.add_argument("--method", default=None, choices=("dopri5", "rosenbrock"),
                    help="integrator of the compiled loop (default: the solver's default)")
    ap.add_argument("--no-compile", action="store_true", help="skip the cold-compile run")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    cells = tuple(int(c) for c in args.cells.split(","))
    cold = None if args.no_compile else compile_seconds()
    _, _, model = build(cells, args.rtol, args.atol, args.physics, args.method)
    method = model.options.method
    wall, t_end, y_fast, steps = run_compiled(model, args.cycles)
    base_cycles = args.baseline_cycles or args.cycles
    if base_cycles == args.cycles:
        base_end, y_ref = t_end, y_fast
    else:  # the compiled run over the same shorter span, for the comparison
        from freepiston.nodal.solver import integrate

        base_end = t_end * base_cycles / args.cycles
        y_ref = integrate(model, model.y0, 0.0, base_end)[0]
    base_wall, y_base, base_steps = run_baseline(model, base_end)
    base_scaled = base_wall * args.cycles / base_cycles
    n = model.n_physical
    size = np.maximum(np.abs(y_base[:n]), model.scale[:n])
    diff = float(np.max(np.abs(y_ref[:n] - y_base[:n]) / size))
    out = {
        "engine": "re1000", "physics": args.physics, "method": method, "states": n,
        "cycles": args.cycles,
        "simulated_time_s": t_end,
        "rtol": args.rtol, "atol_relative": args.atol, "cells": list(cells),
        "compiled_wall_s": wall, "compiled_steps": steps,
        "baseline_wall_s": base_scaled, "baseline_measured_wall_s": base_wall,
        "baseline_cycles_run": base_cycles, "baseline_steps": base_steps,
        "baseline_scaled": base_cycles != args.cycles,
        "speedup": base_scaled / wall, "cycles_per_second": args.cycles / wall,
        "max_relative_difference": diff, "compile_seconds_cold": cold,
    }
    if args.json:
        print(json.dumps(out, indent=2))
        return 0
    print(f"RE-1000 nodal model ({args.physics} physics), {n} states, {args.cycles} cycles "
          f"({t_end:.3f} s simulated), rtol {args.rtol:g}")
    if cold is not None:
        print(f"  one-time cost (import + compile, empty cache): {cold:8.2f} s")
    label = f"compiled {method} loop (Numba):"
    print(f"  {label:35s}{wall:8.3f} s  ({steps} steps)")
    note = f" (measured on {base_cycles} cycles, scaled)" if base_cycles != args.cycles else ""
    print(f"  solve_ivp RK45 + NumPy RHS:        {base_scaled:8.3f} s{note}  ({base_steps} steps)")
    print(f"  speedup:                           {base_scaled / wall:8.1f} x")
    print(f"  simulated cycles per wall second:  {args.cycles / wall:8.1f}")
    print(f"  max relative difference of final states: {diff:.2e}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

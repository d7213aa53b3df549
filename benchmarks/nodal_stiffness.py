"""Why the nodal benchmark runs at a few hundred cycles per second: stiffness and cost.

On the benchmark's model (RE-1000, full physics, 2/2/2 cells, 33 states, rtol 1e-6) this
measures, on a developed cycle:

1. the spectrum of the Jacobian (``nodal.state_jacobian``: central differences) at
   16 phases of the cycle: the fastest modes, their kind (the largest components of the
   eigenvector), and the real eigenvalue each lightly damped pair would become if its flow
   were quasi-steady (no inertance: ``|lambda|^2 / (2 |Re lambda|)``, i.e. ``1/(R C)``);
2. the cost of one right-hand side (compiled loop, best of 3);
3. the bound it implies for any explicit Runge-Kutta method: an ``s``-stage explicit
   method is stable on the imaginary axis only up to ``|h omega| <= s - 1`` (Kinnmark &
   Gray 1984), so it needs at least ``omega_max T s/(s - 1) > omega_max T`` evaluations
   per cycle of period ``T``, whatever its order or tolerance;
4. steps per cycle and wall time of DOPRI5 and ROS34PW2 against the tolerance, and of
   DOPRI5 on the model with every inertance times 10 (flow modes 3.2 times slower: what
   is left when stability no longer binds, the steps accuracy asks for; a different
   engine, so only its step counts mean anything).

    python benchmarks/nodal_stiffness.py [--json]
"""

from __future__ import annotations

import argparse
import json
import sys
import time

import numpy as np
from numba import njit

from freepiston import load_engine
from freepiston.engine.loading import reference_engine_file
from freepiston.nodal import NodalOptions, build_model, simulate, state_jacobian
from freepiston.nodal import rhs as kern
from freepiston.nodal.solver import integrate

CELLS = {"heater_cells": 2, "regenerator_cells": 2, "cooler_cells": 2}
TOLERANCES = (1e-6, 1e-5, 1e-4, 1e-3)


@njit(cache=True)
def _rhs_loop(n, y, scal, cell, ip):
    dy = np.empty(y.shape[0])
    wk = np.empty((kern.NWORK, ip[kern.I_N]))
    s = 0.0
    for _ in range(n):
        kern.rhs(0.0, y, scal, cell, ip, dy, wk)
        s += dy[0]
    return s


def rhs_seconds(model, y: np.ndarray, calls: int = 300_000) -> float:
    _rhs_loop(10, y, model.scal, model.cell, model.ip)
    best = np.inf
    for _ in range(3):
        start = time.perf_counter()
        _rhs_loop(calls, y, model.scal, model.cell, model.ip)
        best = min(best, (time.perf_counter() - start) / calls)
    return best


def spectrum(model, states: np.ndarray) -> dict:
    """Fastest modes over the cycle: the largest |lambda| and its kind at each phase."""
    n = model.n_physical
    fastest, kinds = [], []
    for y in states:
        lam, vec = np.linalg.eig(state_jacobian(model, y))
        k = int(np.argmax(np.abs(lam)))
        fastest.append(lam[k])
        weights = np.abs(vec[:, k]) / model.scale[:n]
        kinds.append([model.state_names[i] for i in np.argsort(-weights)[:2]])
    big = int(np.argmax(np.abs(fastest)))
    return {"fastest_eigenvalue_1_per_s": [float(fastest[big].real), float(fastest[big].imag)],
            "fastest_abs_range_1_per_s": [float(np.min(np.abs(fastest))),
                                          float(np.max(np.abs(fastest)))],
            "fastest_mode_states": kinds[big]}


def fastest_abs(model, states: np.ndarray) -> float:
    return max(float(np.max(np.abs(np.linalg.eigvals(state_jacobian(model, y))))) for y in states)


def step_counts(engine, cycles: int = 10) -> list[dict]:
    runs = [(m, rtol, 1.0) for m in ("dopri5", "rosenbrock") for rtol in TOLERANCES]
    rows = []
    for method, rtol, inertance in [*runs, ("dopri5", 1e-6, 10.0), ("dopri5", 1e-5, 10.0)]:
        opt = NodalOptions(**CELLS, rtol=rtol, atol=rtol * 1e-3, method=method,
                           max_cycles=cycles, stop_at_steady=False, extrapolate=False,
                           inertance_scale=inertance)
        simulate(engine, NodalOptions(**{**opt.to_dict(), "max_cycles": 1}))  # compile
        run = min((simulate(engine, opt) for _ in range(2)), key=lambda r: r.wall_time_s)
        rows.append({"method": method, "rtol": rtol, "inertance_scale": inertance,
                     "steps_per_cycle": run.steps / cycles,
                     "rejected_per_cycle": run.rejected_steps / cycles,
                     "period_s": run.final.period_s,
                     "ms_per_cycle": 1e3 * run.wall_time_s / cycles,
                     "piston_amplitude_m": run.final.piston_amplitude_m})
    return rows


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    engine = load_engine(reference_engine_file("re1000_2019"))
    opt = NodalOptions(**CELLS, rtol=1e-6, atol=1e-9)
    model = build_model(engine, opt)
    developed = simulate(engine, NodalOptions(**{**opt.to_dict(), "max_cycles": 30,
                                                 "stop_at_steady": False}))
    period = developed.final.period_s
    _, _, states = integrate(model, developed.final_state, 0.0, period, samples=16)
    spec = spectrum(model, states)
    light = build_model(engine, NodalOptions(**{**opt.to_dict(), "inertance_scale": 0.01}))
    spec["fastest_abs_inertance_0.01_1_per_s"] = fastest_abs(light, states)
    t_rhs = rhs_seconds(model, developed.final_state)
    omega = abs(spec["fastest_eigenvalue_1_per_s"][1])
    evals = omega * period
    out = {"states": model.n_physical, "period_s": period, **spec,
           "rhs_seconds": t_rhs,
           "explicit_min_evaluations_per_cycle": evals,
           "explicit_max_cycles_per_second": 1.0 / (evals * t_rhs),
           "dopri5_evaluations_per_cycle_at_stability_limit": 6.0 * evals / 3.3,
           "steps": step_counts(engine)}
    if args.json:
        print(json.dumps(out, indent=2))
        return 0
    lam = spec["fastest_eigenvalue_1_per_s"]
    print(f"RE-1000, 2/2/2 cells, {model.n_physical} states, period {1e3 * period:.2f} ms")
    kind = ", ".join(spec["fastest_mode_states"])
    print(f"  fastest mode: {lam[0]:.3g} {lam[1]:+.3g}i 1/s ({kind})")
    print(f"  with inertances / 100: |lambda| up to "
          f"{spec['fastest_abs_inertance_0.01_1_per_s']:.3g} 1/s")
    print(f"  right-hand side: {1e6 * t_rhs:.3f} us")
    print(f"  any explicit RK: >= {evals:.0f} evaluations per cycle, "
          f"<= {out['explicit_max_cycles_per_second']:.0f} cycles per second")
    print("  method    inertance  rtol  steps/cycle  rejected  ms/cycle  period  piston amplitude")
    for r in out["steps"]:
        print(f"  {r['method']:10s} x{r['inertance_scale']:<4g} {r['rtol']:6.0e} "
              f"{r['steps_per_cycle']:10.0f} "
              f"{r['rejected_per_cycle']:9.1f} {r['ms_per_cycle']:9.2f} "
              f"{1e3 * r['period_s']:6.1f} ms  "
              f"{1e3 * r['piston_amplitude_m']:.6f} mm")
    return 0


if __name__ == "__main__":
    sys.exit(main())

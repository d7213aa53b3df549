"""Reference solution: the periodic steady state by long adaptive integration.

The nodal model is integrated (the nodal package's compiled DOPRI5 loop) cycle by
cycle from its start state until the state at the section (displacer top position)
stops changing: the scaled change of the section state over each cycle goes to the
steady test of the nodal runs (:class:`freepiston.nodal.steady.SteadyTest`, the decay
ratio capped at 0.999, no stop on the noise floor: it is the reference), which estimates
the drift that remains. The slowest thermal mode of re1000 has a multiplier near 0.99,
so this takes of the order of a thousand cycles: that cost is what shooting avoids.
"""

from __future__ import annotations

import time

import numpy as np

from ..engine.model import Engine
from ..errors import EngineInputError, SolverError
from ..nodal.steady import SteadyTest
from ._nodal import ADV_COLLISION, ADV_CYCLE, ADV_TIMEOUT, FreeRun, build_system
from ._nodal import summarize_run_cycle as _summarize
from .shooting import LimitCycle, LimitCycleOptions

SAMPLES_PER_CYCLE = 720


def steady_by_integration(engine: Engine, options: LimitCycleOptions | None = None,
                          tolerance: float = 1e-7, max_cycles: int = 5000) -> LimitCycle:
    """Periodic steady state by brute-force integration, as a :class:`LimitCycle`.

    Same model (cell counts of ``options``) and same summary as
    :func:`~freepiston.limit_cycle.find_limit_cycle`; ``iterations`` counts the
    integrated cycles; no Floquet multipliers. Status ``ok`` (steady),
    ``not_converged`` (``max_cycles`` spent), ``collision`` or ``stall``.
    """
    if not (tolerance > 0.0 and int(max_cycles) >= 3):
        raise EngineInputError("tolerance/max_cycles", (tolerance, max_cycles),
                               "tolerance > 0 and at least 3 cycles")
    opt = options or LimitCycleOptions()
    clock = time.perf_counter()
    system = build_system(engine, opt.cells, opt.thermal, face_temperature=opt.face_temperature,
                          wall_heat_transfer=opt.wall_heat_transfer)
    run = FreeRun(system, samples=SAMPLES_PER_CYCLE)
    act, scale = system.active, system.scale[system.active]
    previous = run.cycle()
    steady = SteadyTest(tolerance, max_ratio=0.999, noise=False)  # a reference: no noise stop
    status, message = "not_converged", f"no steady state within {max_cycles} cycles"
    if previous.status == ADV_TIMEOUT:
        status, message = "stall", "no oscillation: the displacer came to rest"
    for k in range(1, max_cycles + 1 if previous.status == ADV_CYCLE else 0):
        cycle = run.cycle()
        if cycle.status == ADV_COLLISION:
            status, message = "collision", f"stroke limit reached in cycle {k}"
            break
        if cycle.status == ADV_TIMEOUT:
            status, message = "stall", f"the displacer came to rest in cycle {k}"
            break
        if cycle.status != ADV_CYCLE:
            raise SolverError("nonfinite", f"the integration failed in cycle {k}")
        converged = steady.add((cycle.state[act] - previous.state[act]) / scale)
        if abs(cycle.state[system.i_yd]) < opt.stall_fraction * system.displacer_limit:
            status, message = "stall", f"the oscillation decayed to rest (cycle {k})"
            break
        if converged:
            status, message = "ok", f"periodic steady state after {k} cycles"
            break
        if k < max_cycles:
            previous = cycle
    changes = [float(np.max(np.abs(c))) for c in steady.changes]
    result = LimitCycle(status, message, iterations=len(changes),
                        residual=changes[-1] if changes else float("nan"), engine=engine.name,
                        options=opt)
    if status in ("ok", "not_converged") and changes:
        ts, ys = run.samples()
        result.summary = _summarize(system, previous, cycle, ts, ys)
        result.period = cycle.t - previous.t
        result.state = cycle.state[: system.n_physical].copy()
        result.max_abs_displacement = (float(np.max(np.abs(ys[:, system.i_yp]))),
                                       float(np.max(np.abs(ys[:, system.i_yd]))))
    result.wall_time_s = time.perf_counter() - clock
    return result

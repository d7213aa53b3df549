"""Limit cycles of the nonlinear (nodal) model: shooting, Floquet stability, continuation.

``find_limit_cycle(engine)`` solves for the periodic steady state directly (Newton
on the one-period map with the period unknown, slow thermal states included);
``continue_limit_cycles(engine, "load.damping", values)`` follows it along a
parameter and reports folds and changes of stability. Method: docs/limit-cycles.md.
"""

from ._nodal import build_system
from .brute_force import steady_by_integration
from .continuation import continue_from, continue_limit_cycles
from .floquet import FloquetResult, floquet_multipliers
from .shooting import LimitCycle, LimitCycleOptions, find_limit_cycle

__all__ = [
    "FloquetResult",
    "LimitCycle",
    "LimitCycleOptions",
    "build_system",
    "continue_from",
    "continue_limit_cycles",
    "find_limit_cycle",
    "floquet_multipliers",
    "steady_by_integration",
]

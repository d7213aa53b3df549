"""Equivalent-linearization solver (seed 000): steady state, powers, design, stability.

``steady(engine)`` gives the periodic steady state (or ``stall``/``collision`` with the
growth rate), ``critical(engine, "load.resistance")`` the critical value of the linear
machine, ``design(engine, power, frequency, unknowns)`` the load for a useful power,
``sweep(engine, param, values)`` arrays along a parameter. See ``docs/linearized.md``.
"""

from .elements import ELEMENT_NAMES, Elements, parse_elements
from .results import CriticalResult, DesignResult, LinearizedResult, SweepResult
from .solver import critical, design, machine, seed_equations, steady, sweep

__all__ = [
    "ELEMENT_NAMES",
    "CriticalResult",
    "DesignResult",
    "Elements",
    "LinearizedResult",
    "SweepResult",
    "critical",
    "design",
    "machine",
    "parse_elements",
    "seed_equations",
    "steady",
    "sweep",
]

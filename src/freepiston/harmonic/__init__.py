"""The periodic state of the nodal model in the frequency domain: harmonic balance.

``find_periodic_state(engine, HarmonicOptions(harmonics=N))`` solves for the Fourier
coefficients of every state of the nodal model up to harmonic ``N`` (and the frequency
in the free mode), with the nodal solver's own compiled right-hand side sampled in the
time domain (alternating frequency-time), and its Floquet multipliers from Hill's
matrix; ``continue_periodic_states(engine, "load.damping", values)`` follows it along
an engine field through folds (pseudo-arclength). ``N = 1`` is the equivalent
linearization of the full nodal model. The generic core
(:mod:`freepiston.harmonic.core`) solves any ODE given as batched functions.
Method: docs/harmonic.md.
"""

from .continuation import continue_periodic_states
from .core import Constraint, FourierBasis, HarmonicBalance, Solution, solve, solve_in_steps
from .hill import hill_monodromy
from .solver import HarmonicOptions, PeriodicState, find_periodic_state

__all__ = [
    "Constraint",
    "FourierBasis",
    "HarmonicBalance",
    "HarmonicOptions",
    "PeriodicState",
    "Solution",
    "continue_periodic_states",
    "find_periodic_state",
    "hill_monodromy",
    "solve",
    "solve_in_steps",
]

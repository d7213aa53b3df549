"""Nonlinear time-domain solver: the energy-state lumped-volume (nodal) model, seed 001.

``simulate(engine, NodalOptions(...))`` integrates the nodal model (compiled DOPRI5, or
the ROS34PW2 Rosenbrock method with ``method="rosenbrock"``)
cycle by cycle until periodic steady state, a collision or a stall, and returns a
:class:`NodalResult`. The equations are listed in ``docs/nodal.md``.
"""

from .cycles import CycleSummary
from .model import NodalModel, NodalOptions, build_model
from .results import NodalResult
from .solver import simulate

__all__ = ["CycleSummary", "NodalModel", "NodalOptions", "NodalResult", "build_model", "simulate"]

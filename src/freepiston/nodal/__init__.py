"""Nonlinear time-domain solver: the energy-state lumped-volume (nodal) model, seed 001.

``simulate(engine, NodalOptions(...))`` integrates the nodal model (compiled DOPRI5, or
the ROS34PW2 Rosenbrock method with ``method="rosenbrock"``)
cycle by cycle until periodic steady state, a collision or a stall, and returns a
:class:`NodalResult`. The equations are listed in ``docs/nodal.md``.

Code above this package runs a built model (:func:`build_model`) through the public
driver (:mod:`freepiston.nodal.driver`: :class:`Stepper`, :class:`PeriodMap`,
:func:`derivative`, :func:`derivatives`, :func:`jacobians`, :func:`signals`) and
addresses its states by the model's named accessors, never by the layout of the
compiled arrays (docs/nodal.md, section 5). :func:`state_jacobian` and
:func:`mode_at_rest` linearize the model about its equilibrium (the onset), and
:func:`pressure_response` gives there the gas circuit's response to each body's motion.
"""

from .cycles import CycleSummary
from .driver import PeriodMap, Segment, Stepper, derivative, derivatives, jacobians, signals
from .model import NodalModel, NodalOptions, build_model
from .onset import PressureResponse, RestMode, mode_at_rest, pressure_response, state_jacobian
from .results import NodalResult
from .solver import simulate

__all__ = ["CycleSummary", "NodalModel", "NodalOptions", "NodalResult", "PeriodMap",
           "PressureResponse", "RestMode", "Segment", "Stepper", "build_model", "derivative",
           "derivatives", "jacobians", "mode_at_rest", "pressure_response", "signals",
           "simulate", "state_jacobian"]

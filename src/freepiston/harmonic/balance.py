"""The bodies' force balance at a prescribed motion, from a harmonic-balance state.

:func:`freepiston.nodal.balance.body_balance` reads one period of a stepped run; here the
same period comes from the Fourier series of a :class:`~freepiston.harmonic.PeriodicState`
in a prescribed mode (``kinematic``, ``driven``), sampled at equal phases, and the
balance itself is the nodal package's (:func:`~freepiston.nodal.balance.period_balance`).
"""

from __future__ import annotations

import math

import numpy as np

from ..engine.model import Engine
from ..errors import EngineInputError
from ..nodal.balance import BodyBalance, period_balance, prescribed_bodies
from . import _nodal
from .solver import PeriodicState, equations, trajectory

REFINE = 8  # the period sampled at REFINE * M equal phases (M: the solve's samples)


def period_columns(engine: Engine, state: PeriodicState, refine: int = REFINE
                   ) -> dict[str, np.ndarray]:
    """The balance's columns (:data:`freepiston.nodal.balance.COLUMNS`: the motions and
    the pressures on the bodies) of ``state``'s period at ``refine * M`` equal phases, the
    end point excluded; ``engine`` is the engine the state was solved for."""
    if state.coefficients is None or not math.isfinite(state.period):
        raise EngineInputError("state", state.status, "a harmonic-balance state with a cycle")
    system = _nodal.build(engine, state.options.nodal_options())
    hb = equations(system, state.options)
    times, ys = trajectory(hb, state.coefficients, 2.0 * math.pi / state.period, refine)
    at = hb.system.system_at(hb.e @ state.coefficients)  # the solved spring charges, if any
    values = _nodal.signals(at, times[:-1], ys[:-1])
    return {"y_p_m": values["piston_m"], "y_d_m": values["displacer_m"],
            **{k: values[k] for k in ("pressure_expansion_pa", "pressure_compression_pa",
                                      "pressure_bounce_pa", "pressure_gas_spring_pa")}}


def body_balance(engine: Engine, state: PeriodicState) -> dict[str, BodyBalance]:
    """Balance of each prescribed body over the period of ``state`` (a ``kinematic`` or
    ``driven`` solve of ``engine``), as :func:`freepiston.nodal.balance.body_balance` gives
    it for a stepped run."""
    bodies = prescribed_bodies(engine, state.options.mode)
    if not bodies:
        return {}
    return period_balance(engine, bodies, 1.0 / state.period, period_columns(engine, state))

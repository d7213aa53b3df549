"""The one adapter between the harmonic-balance solver and the nodal model.

Everything :mod:`freepiston.harmonic` needs from the nodal package (the model and its
active states, the compiled right-hand side, the adaptive free run of a start-up, the
cycle summary) is reached through this module, so that a change of the nodal API is
absorbed here. The right-hand side is the nodal solver's own compiled one, evaluated over a batch of
samples by the nodal driver (:func:`freepiston.nodal.driver.derivatives`).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..engine.model import Engine
from ..limit_cycle._nodal import (
    ADV_COLLISION,
    ADV_CYCLE,
    CycleSummary,
    FreeRun,
    NodalSystem,
    build_system,
    summarize_cycle,
)
from ..nodal import driver
from ..nodal.model import NodalOptions, build_model
from ..values import json_safe

__all__ = ["ADV_COLLISION", "ADV_CYCLE", "CycleSummary", "FreeRun", "NodalOptions",
           "NodalProblem", "NodalSystem", "accumulators", "build", "json_safe",
           "prescribed_omega", "signals", "summarize"]


class NodalProblem:
    """The nodal model as a :class:`~freepiston.harmonic.core.PeriodicSystem` in its
    active states divided by their nominal sizes (``z = y[active] / s``); the other
    states are held at their initial values (zero for a fixed casing...)."""

    def __init__(self, system: NodalSystem, fd_step: float = 1e-6):
        self.system = system
        act = system.active
        self.size = int(act.size)
        self.s = system.scale[act]
        self.base = system.y_initial
        self.base[system.i_acc:] = 0.0
        self.steps = fd_step * self.s
        self.prescribed = system.model.mode_is_prescribed
        self.central = True

    def full(self, z: np.ndarray) -> np.ndarray:
        """Full nodal states (``M x ny``) of scaled active states (``M x n``)."""
        y = np.repeat(self.base[None, :], z.shape[0], axis=0)
        y[:, self.system.active] = z * self.s
        return y

    def derivatives(self, t: np.ndarray, z: np.ndarray) -> np.ndarray:
        """Full ``dy/dt`` at every sample (cycle integrals included)."""
        return driver.derivatives(self.system.model, t, self.full(z))

    def rhs(self, t: np.ndarray, z: np.ndarray) -> np.ndarray:
        return self.derivatives(t, z)[:, self.system.active] / self.s

    def jacobian(self, t: np.ndarray, z: np.ndarray) -> np.ndarray:
        """``df/dz`` at every sample: central differences, or forward ones (half the
        right-hand sides) with ``central`` False (docs/harmonic.md, section 1)."""
        jac = driver.jacobians(self.system.model, t, self.full(z), self.system.active,
                               self.steps, central=self.central)
        return jac * self.s[None, None, :] / self.s[None, :, None]


def build(engine: Engine, options: NodalOptions) -> NodalSystem:
    """The nodal system of ``engine`` with ``options``: the limit-cycle package's free-mode
    system with the model of ``options``; in a prescribed mode (``driven``, ``kinematic``)
    its states less the bodies, which follow their sinusoids (their position states would
    only integrate the given velocities)."""
    cells = (options.heater_cells, options.regenerator_cells, options.cooler_cells)
    system = build_system(engine, cells, options.thermal,
                          face_temperature=options.face_temperature)
    model = build_model(engine, options)
    system = replace(system, model=model, scale=np.asarray(model.scale, dtype=float))
    if options.mode == "free":
        return system
    bodies = [model.body_index(k) for k in ("y_p", "v_p", "y_d", "v_d")]
    active = system.active[~np.isin(system.active, bodies)]
    mass = np.flatnonzero(np.isin(active, system.active[system.mass]))
    return replace(system, active=active, mass=mass,
                   charge_mass=float(np.sum(model.y0[active[mass]])))


def signals(system: NodalSystem, ts: np.ndarray, ys: np.ndarray) -> dict[str, np.ndarray]:
    """Body positions (m, relative to the casing's frame) and the expansion, compression,
    gas-spring and bounce pressures (Pa) at the samples (prescribed motions included)."""
    return driver.signals(system.model, ts, ys)


def summarize(system: NodalSystem, times: np.ndarray, traj: np.ndarray) -> CycleSummary:
    """The nodal package's summary of one period sampled at ``times`` (0 to the period); a
    prescribed motion's bodies (not states here) at their sinusoids."""
    return summarize_cycle(system, times, driver.with_prescribed_bodies(system.model, times,
                                                                        traj))


def prescribed_omega(system: NodalSystem) -> float:
    """Angular frequency (rad/s) of the prescribed motions."""
    return system.model.prescribed_omega


def accumulators(system: NodalSystem) -> slice:
    """The cycle integrals within the full state."""
    return system.model.accumulators

"""The one adapter between the harmonic-balance solver and the nodal model.

Everything :mod:`freepiston.harmonic` needs from the nodal package (the model and its
active states, the compiled right-hand side, the adaptive free run of a start-up, the
cycle summary) is reached through this module, so that a change of the nodal API is
absorbed here. The right-hand side is the nodal solver's own compiled one, evaluated over a batch of
samples by the nodal driver (:func:`freepiston.nodal.driver.derivatives`).
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from ..engine.model import Engine
from ..limit_cycle._nodal import (
    ADV_COLLISION,
    ADV_CYCLE,
    CycleSummary,
    FreeRun,
    NodalSystem,
    summarize_cycle,
    system_of,
)
from ..nodal import driver
from ..nodal import layout as lay
from ..nodal.cycles import positions, velocities
from ..nodal.model import NodalOptions, build_model
from ..values import json_safe

__all__ = ["ADV_COLLISION", "ADV_CYCLE", "CycleSummary", "FreeRun", "NodalOptions",
           "NodalProblem", "NodalSystem", "accumulators", "build", "fill_prescribed_bodies",
           "json_safe",
           "prescribed_omega", "signals", "summarize"]


class NodalProblem:
    """The nodal model as a :class:`~freepiston.harmonic.core.PeriodicSystem` in its
    active states divided by their nominal sizes (``z = y[active] / s``); the other
    states are held at their initial values (zero for a fixed casing...).

    Under ideal centering (``centred``: the springs of :func:`centred_springs`) the
    charge pressure of each centred spring, divided by the engine file's, follows the
    active states as a state of zero derivative: a constant of the orbit that the
    centering condition (the body's mean position zero) determines
    (``docs/harmonic.md``, section 1b)."""

    def __init__(self, system: NodalSystem, fd_step: float = 1e-6):
        self.system = system
        act = system.active
        self.n_active = int(act.size)
        self.centred = centred_springs(system)
        self.size = self.n_active + len(self.centred)
        self.s = system.scale[act]
        self.base = system.y_initial
        self.base[system.i_acc:] = 0.0
        self.fd_step = fd_step
        self.steps = fd_step * self.s
        self.prescribed = system.model.mode_is_prescribed
        self.central = True

    def full(self, z: np.ndarray) -> np.ndarray:
        """Full nodal states (``M x ny``) of scaled states (``M x n``)."""
        y = np.repeat(self.base[None, :], z.shape[0], axis=0)
        y[:, self.system.active] = z[:, : self.n_active] * self.s
        return y

    def charges(self, z: np.ndarray) -> np.ndarray:
        """Charge pressures (Pa) of the centred springs at the states ``z`` (their mean)."""
        scal = self.system.model.scal
        return np.array([scal[k] * float(np.mean(z[:, self.n_active + j]))
                         for j, (k, _) in enumerate(self.centred)])

    def padded(self, c: np.ndarray) -> np.ndarray:
        """Coefficients of the active states (rows ``c_0, a_1, ...``) with the centred
        springs' charges appended at the engine file's (1), if they are not there yet."""
        if c.shape[1] == self.size:
            return c
        extra = np.zeros((c.shape[0], self.size - c.shape[1]))
        extra[0] = 1.0
        return np.hstack((c, extra))

    def at_rest(self) -> np.ndarray:
        """Scaled states (one row) of the system at rest, the charges at the file's."""
        system = self.system
        return self.padded((system.y_initial[system.active] / self.s)[None, :])

    def system_at(self, z: np.ndarray) -> NodalSystem:
        """The nodal system with the spring charges of ``z`` (itself without centering)."""
        if not self.centred:
            return self.system
        scal = self.system.model.scal.copy()
        scal[[k for k, _ in self.centred]] = self.charges(z)
        return replace(self.system, model=replace(self.system.model, scal=scal))

    def derivatives(self, t: np.ndarray, z: np.ndarray) -> np.ndarray:
        """Full ``dy/dt`` at every sample (cycle integrals included)."""
        return driver.derivatives(self.system_at(z).model, t, self.full(z))

    def rhs(self, t: np.ndarray, z: np.ndarray) -> np.ndarray:
        f = self.derivatives(t, z)[:, self.system.active] / self.s
        if not self.centred:
            return f
        return np.hstack((f, np.zeros((z.shape[0], len(self.centred)))))

    def jacobian(self, t: np.ndarray, z: np.ndarray) -> np.ndarray:
        """``df/dz`` at every sample: central differences, or forward ones (half the
        right-hand sides) with ``central`` False (docs/harmonic.md, section 1)."""
        na = self.n_active
        jac = driver.jacobians(self.system_at(z).model, t, self.full(z), self.system.active,
                               self.steps, central=self.central)
        jac = jac * self.s[None, None, :] / self.s[None, :, None]
        if not self.centred:
            return jac
        out = np.zeros((z.shape[0], self.size, self.size))
        out[:, :na, :na] = jac
        for j in range(len(self.centred)):  # d f / d charge: central differences
            up, down = z.copy(), z.copy()
            up[:, na + j] += self.fd_step
            down[:, na + j] -= self.fd_step
            out[:, :na, na + j] = (self.rhs(t, up) - self.rhs(t, down))[:, :na] / \
                (2.0 * self.fd_step)
        return out


# the bodies that a prescribed motion moves (their states only integrate given velocities)
PRESCRIBED_BODIES = {"free": (), "driven_pressure": ("y_p", "v_p"),
                     "driven": ("y_p", "v_p", "y_d", "v_d"),
                     "kinematic": ("y_p", "v_p", "y_d", "v_d")}


def build(engine: Engine, options: NodalOptions) -> NodalSystem:
    """The nodal system of ``engine`` with ``options``: the limit-cycle package's system of
    the model of ``options`` (its own layout), its active states those of that model less the
    bodies a prescribed motion moves (``driven_pressure``: the locked piston; ``driven``,
    ``kinematic``: both bodies) and less the energy and matrix states of the cells held at
    their nominal temperature (``thermal = ideal``, ``isothermal``: the cell's temperature
    is not read from them, so they would only integrate the mass flow)."""
    model = build_model(engine, options)
    fixed = [model.body_index(k) for k in PRESCRIBED_BODIES[options.mode]] + \
        held_states(model)
    active = model.active_states()
    active = active[~np.isin(active, fixed)]
    mass = np.flatnonzero(np.isin(active, model.gas_mass_states()))
    return replace(system_of(model), active=active, mass=mass,
                   charge_mass=float(np.sum(model.y0[active[mass]])))


def held_states(model) -> list[int]:
    """Energy and matrix states of the cells held at their nominal temperature."""
    ou, ot = model.offset("energy"), model.offset("matrix")
    out = []
    for i in np.flatnonzero(model.cell[lay.C_ISO] != 0.0):
        out.append(ou + int(i))
        if model.cell[lay.C_WALL, i] == lay.WALL_MATRIX:
            out.append(ot + int(model.cell[lay.C_MATIDX, i]))
    return out


def centred_springs(system: NodalSystem) -> list[tuple[int, int]]:
    """Under ideal centering, ``(charge pressure's index in the model's scalars, position of
    the body's position within the active states)`` of each spring that centres a free
    body: the gas spring the displacer, the bounce space the piston (none otherwise)."""
    model = system.model
    if not model.recentres:
        return []
    springs = ((lay.S_PGS0, lay.S_VGS0, system.i_yd), (lay.S_PB0, lay.S_VB0, system.i_yp))
    return [(k, int(np.flatnonzero(system.active == body)[0]))
            for k, volume, body in springs
            if model.scal[volume] > 0.0 and body in system.active]


def fill_prescribed_bodies(system: NodalSystem, ts: np.ndarray, ys: np.ndarray) -> None:
    """Set the states of the bodies a prescribed motion moves (not unknowns: held at their
    initial values) to that motion at the times ``ts``, as stepping integrates them, so
    that the cycle summary reads the motion's amplitudes and phase."""
    model = system.model
    for (y_p, y_d), (i_p, i_d) in ((positions(model, ys, ts), (system.i_yp, system.i_yd)),
                                   (velocities(model, ys, ts), (system.i_vp, system.i_vd))):
        for index, value in ((i_p, y_p), (i_d, y_d)):
            if index not in system.active:
                ys[:, index] = value


def signals(system: NodalSystem, ts: np.ndarray, ys: np.ndarray) -> dict[str, np.ndarray]:
    """Body positions (m, relative to the casing's frame) and the expansion, compression,
    gas-spring and bounce pressures (Pa) at the samples (prescribed motions included)."""
    return driver.signals(system.model, ts, ys)


def summarize(system: NodalSystem, times: np.ndarray, traj: np.ndarray) -> CycleSummary:
    """The nodal package's summary of one period sampled at ``times`` (0 to the period)."""
    return summarize_cycle(system, times, traj)


def prescribed_run(system: NodalSystem, cycles: int, samples: int
                   ) -> tuple[np.ndarray, np.ndarray] | None:
    """``(theta, states)``: the last of ``cycles`` periods of the prescribed motion stepped
    from rest (adaptive DOPRI5), sampled at ``samples + 1`` phases from 0 to ``2 pi`` (the
    last one may fall beyond the run's end by round-off: then ``samples``, which serve a
    fit as well); None if the run fails (a collision, an unphysical state)."""
    period = 2.0 * math.pi / prescribed_omega(system)
    y = system.y_initial
    y[system.i_acc:] = 0.0
    seg = driver.Stepper(system.model, samples + 8, 10**8).advance(
        y, 0.0, 1e-3 * period, cycles * period, 0.05 * period,
        sample_start=(cycles - 1) * period, sample_step=period / samples)
    if seg.status != "cycle" or seg.times.size < samples:
        return None
    ts, ys = seg.times[: samples + 1], seg.states[: samples + 1]
    return 2.0 * math.pi * (ts / period - (cycles - 1)), ys


def prescribed_omega(system: NodalSystem) -> float:
    """Angular frequency (rad/s) of the prescribed motions."""
    return system.model.prescribed_omega


def accumulators(system: NodalSystem) -> slice:
    """The cycle integrals within the full state."""
    return system.model.accumulators

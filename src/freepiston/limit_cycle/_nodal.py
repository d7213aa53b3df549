"""The one adapter between the limit-cycle code and the nodal package.

Everything the shooting, Floquet and continuation modules need from
:mod:`freepiston.nodal` (the model, its active states, the adaptive free run, the
one-period map) is reached through this module, and this module reaches it through
the nodal package's public driver (:mod:`freepiston.nodal.driver`) and the model's
named accessors, so that a change of the nodal API is absorbed here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..engine.model import Engine
from ..nodal.cycles import CycleSummary, summarize
from ..nodal.driver import PeriodMap, Stepper, derivative, jacobians
from ..nodal.model import NodalModel, NodalOptions, build_model
from ..values import json_safe

__all__ = ["ADV_COLLISION", "ADV_CYCLE", "ADV_TIMEOUT", "CycleSummary", "FreeRun",
           "NodalSystem", "build_system", "json_safe", "summarize_cycle", "summarize_run_cycle"]

# statuses of a cycle of the adaptive free run (nodal.driver.Segment)
ADV_CYCLE, ADV_COLLISION, ADV_TIMEOUT = "cycle", "collision", "timeout"


@dataclass
class NodalSystem:
    """A free-mode nodal model with the index sets the limit-cycle solver uses.

    ``active``: indices of the physical states that evolve (states with an
    identically zero derivative, such as the casing of a fixed engine or the
    circuit of a dashpot load, are left out of the map). ``scale``: nominal size
    of every state. ``mass``: positions, within ``active``, of the gas masses whose
    sum is conserved (cells, and gas spring and bounce space when leaks make them
    states); ``charge_mass``: that sum.
    """

    model: NodalModel
    active: np.ndarray
    scale: np.ndarray
    mass: np.ndarray
    i_yp: int
    i_vp: int
    i_yd: int
    i_vd: int
    i_acc: int
    n_physical: int
    charge_mass: float
    piston_limit: float
    displacer_limit: float

    @property
    def period_map(self) -> PeriodMap:
        """The model's one-period map on a fixed grid, and its derivatives."""
        return PeriodMap(self.model)

    @property
    def y_initial(self) -> np.ndarray:
        return self.model.y0.copy()

    @property
    def frequency_estimate(self) -> float:
        return float(self.model.frequency_estimate)

    def position(self, full_index: int) -> int:
        """Position of a full-state index within ``active``."""
        return int(np.flatnonzero(self.active == full_index)[0])

    def names(self) -> list[str]:
        return [self.model.state_names[i] for i in self.active]

    def derivative(self, y: np.ndarray) -> np.ndarray:
        """``dy/dt`` of the full state (free mode is autonomous: t = 0)."""
        return derivative(self.model, 0.0, y)

    def jacobian(self, y: np.ndarray, rel: float) -> np.ndarray:
        """``d(dy/dt)/dy`` over the active states at the full state ``y`` (t = 0), by central
        differences of ``rel`` times each state's nominal size."""
        act = self.active
        return jacobians(self.model, np.zeros(1), y[None, :], act, rel * self.scale[act])[0]

    def tolerances(self) -> tuple[float, np.ndarray]:
        return self.model.tolerances()

    def accumulator(self, y_end: np.ndarray, name: str) -> float:
        return float(y_end[self.model.accumulator_index(name)])


def build_system(engine: Engine, cells: tuple[int | None, int | None, int | None] = (None,) * 3,
                 thermal: str = "normal", rtol: float | None = None,
                 face_temperature: str = "limited",
                 wall_heat_transfer: bool | None = None) -> NodalSystem:
    """Free-mode nodal model of ``engine`` with ``(heater, regenerator, cooler)`` cells, the
    nodal thermal model ``thermal`` (``normal``, ``isothermal``, ``adiabatic``), the
    face-temperature scheme of the flows (``limited`` or the smooth ``upwind``) and the gas
    spaces' wall heat transfer (``None``: on in full physics, ``NodalOptions``)."""
    nh, nr, nk = cells
    return system_of(build_model(engine, NodalOptions(
        mode="free", heater_cells=nh, regenerator_cells=nr, cooler_cells=nk, thermal=thermal,
        rtol=rtol, face_temperature=face_temperature, wall_heat_transfer=wall_heat_transfer)))


def system_of(model: NodalModel) -> NodalSystem:
    """The :class:`NodalSystem` of a built model: its active states, conserved gas masses,
    body and accumulator indices (all from this model's own layout)."""
    active = model.active_states()
    gas = model.gas_mass_states()  # all conserved gas mass
    mass = np.array([int(np.flatnonzero(active == k)[0]) for k in gas], dtype=np.int64)
    i_yp, i_vp, i_yd, i_vd = (model.body_index(k) for k in ("y_p", "v_p", "y_d", "v_d"))
    engine = model.engine
    return NodalSystem(
        model=model, active=active, scale=np.asarray(model.scale, dtype=float), mass=mass,
        i_yp=i_yp, i_vp=i_vp, i_yd=i_yd, i_vd=i_vd, i_acc=model.accumulators.start,
        n_physical=model.n_physical, charge_mass=float(np.sum(model.y0[gas])),
        piston_limit=float(engine.piston.stroke_limit),
        displacer_limit=float(engine.displacer.stroke_limit),
    )


@dataclass
class Cycle:
    """One cycle of the adaptive free run, section at top dead centre of the displacer."""

    status: str  # a nodal.driver.Segment status
    period: float
    state: np.ndarray  # full state at the section (accumulators: integrals of the cycle)
    t: float


class FreeRun:
    """Adaptive (DOPRI5) free run of the nodal model, cycle by cycle.

    Each call of :meth:`cycle` integrates to the next downward zero crossing of the
    displacer velocity (``v_d`` from + to -: the displacer at its top position). The
    cycle integrals are never reset, so differences between crossings are exact.
    With ``samples > 0`` the cycle is also sampled (dense output) at ``samples``
    uniform times per previous period, for :func:`summarize_run_cycle`.
    """

    def __init__(self, system: NodalSystem, y_start: np.ndarray | None = None,
                 samples: int = 0):
        self.system = system
        self.y = system.y_initial if y_start is None else np.array(y_start, dtype=float)
        self.y[system.i_acc:] = 0.0
        self.t = 0.0
        self.h = 1e-3 / (2.0 * math.pi * system.frequency_estimate)
        self.period = 1.0 / system.frequency_estimate
        self.last: Cycle | None = None
        self.n_samples = samples
        self.stepper = Stepper(system.model, 3 * samples + 8 if samples else 0, 10**8)
        self._sampled = (np.empty(0), np.empty((0, self.y.shape[0])))

    def cycle(self, timeout_periods: float = 20.0) -> Cycle:
        s = self.system
        t0 = self.t
        dt = self.period / max(self.n_samples, 1)
        # a crossing counts once v_d fell below 5 % of its amplitude (omega |y_d| at the
        # top position): start-up ringing of the flows must not end a cycle
        y_top = abs(self.last.state[s.i_yd]) if self.last is not None else abs(self.y[s.i_yd])
        arm = 0.05 * 2.0 * math.pi / self.period * y_top
        seg = self.stepper.advance(self.y, self.t, self.h, self.t + timeout_periods * self.period,
                                   0.05 * self.period, to_crossing=True, arm_level=arm,
                                   sample_start=t0, sample_step=dt)
        self.t, self.h, t_cross = seg.t, seg.h, seg.t_event
        self._sampled = (seg.times, seg.states)
        period = t_cross - self.last.t if self.last is not None else math.nan
        if math.isfinite(period) and seg.status == ADV_CYCLE:
            self.period = period
        self.last = Cycle(seg.status, period, seg.y_event, t_cross)
        return self.last

    def samples(self) -> tuple[np.ndarray, np.ndarray]:
        """Times and states sampled during the last cycle (inside it)."""
        return self._sampled[0].copy(), self._sampled[1].copy()


def summarize_run_cycle(system: NodalSystem, start: Cycle, end: Cycle, ts: np.ndarray,
                        ys: np.ndarray) -> CycleSummary:
    """The nodal package's summary of a free-run cycle between two section crossings."""
    inside = (ts > start.t) & (ts < end.t)
    return summarize(system.model, 1, start.t, end.t, start.state, end.state, ts[inside],
                     ys[inside])


def summarize_cycle(system: NodalSystem, times: np.ndarray, traj: np.ndarray) -> CycleSummary:
    """The nodal package's cycle summary of one period sampled at ``times`` (from 0 to the
    period; ``traj``: the states there, row 0 with the accumulators zero)."""
    return summarize(system.model, 1, 0.0, float(times[-1]), traj[0], traj[-1], times[1:-1],
                     traj[1:-1])

"""The nodal package's public driver: how code above it runs and evaluates a nodal model.

A :class:`~freepiston.nodal.NodalModel` (from :func:`~freepiston.nodal.build_model`)
holds the flat parameter arrays of the compiled code; nothing above this package
reads them. It offers:

* :class:`Stepper`: the compiled adaptive loop (DOPRI5 or ROS34PW2,
  :mod:`freepiston.nodal.integrators`) run segment by segment, to a cycle end, a
  given time or an event, returning a :class:`Segment`;
* :func:`derivative`, :func:`derivatives`, :func:`jacobians`: the compiled
  right-hand side (:mod:`freepiston.nodal.rhs`) at one state or a batch of samples;
* :func:`signals`: body positions and the working-space, gas-spring and bounce
  pressures of samples, computed by the right-hand side's own functions;
* :class:`PeriodMap`: the one-period map on a fixed grid and its derivatives
  (:mod:`freepiston.nodal.period_map`), for shooting.

The states are addressed through the model's named accessors
(:meth:`~freepiston.nodal.NodalModel.body_index`, ``active_states``,
``gas_mass_states``, ``accumulators``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import integrators, period_map
from . import rhs as compiled
from .model import NodalModel

MAX_STEPS = 5_000_000  # default step budget of one segment
STATUSES = {integrators.ST_CYCLE: "cycle", integrators.ST_COLLISION: "collision",
            integrators.ST_TIMEOUT: "timeout", integrators.ST_FAIL: "failed",
            integrators.ST_MAXSTEPS: "max_steps"}


@dataclass
class Segment:
    """What one call of :meth:`Stepper.advance` did.

    ``status``: ``cycle`` (the cycle end or the end time reached), ``collision`` (a body
    at its stroke limit), ``timeout`` (no top dead centre before the end time),
    ``failed`` (the step size underflowed: a non-finite or unphysical state) or
    ``max_steps``. ``t``, ``h``: time and next step of the last step end (where the
    state passed in now is); ``t_event``, ``y_event``: time and state at the cycle end or
    the event; ``times``, ``states``: the samples taken; ``body``, ``position``: the
    colliding body (``piston`` or ``displacer``) and the stroke limit it reached.
    """

    status: str
    t: float
    h: float
    t_event: float
    y_event: np.ndarray
    times: np.ndarray
    states: np.ndarray
    steps: int
    rejected: int
    body: str = ""
    position: float = 0.0


class Stepper:
    """The compiled adaptive integrator bound to one model: its method (``options.method``),
    tolerances and sample buffer (room for ``capacity`` samples per segment), built once."""

    def __init__(self, model: NodalModel, capacity: int = 0, max_steps: int = MAX_STEPS):
        self.model = model
        self.rtol, self.atol = model.tolerances()
        self.max_steps = max_steps
        self.out = integrators.outputs(capacity, model.y0.shape[0])

    def advance(self, y: np.ndarray, t: float, h: float, t_end: float, hmax: float, *,
                to_crossing: bool = False, arm_level: float = 0.0, sample_start: float = 0.0,
                sample_step: float = 1.0) -> Segment:
        """Integrate ``y`` (in place) from ``t`` with first step ``h`` to ``t_end``, or with
        ``to_crossing`` to the first top dead centre of the displacer (its velocity crossing
        zero downwards after it fell below ``-arm_level``; ``t_end`` is then a timeout),
        whichever event comes first; samples at ``sample_start + k sample_step``."""
        ctl = integrators.controls(self.model.method_code, self.rtol, self.atol, hmax,
                                   self.max_steps, t_end, to_crossing, arm_level, sample_start,
                                   sample_step)
        out = self.out
        status, t, h, t_event, ns = integrators.advance(y, float(t), float(h), self.model.scal,
                                                        self.model.cell, self.model.ip, ctl,
                                                        out)
        info = out.info
        segment = Segment(STATUSES[status], float(t), float(h), float(t_event),
                          out.y_event.copy(), out.sample_times[:ns].copy(),
                          out.samples[:ns].copy(), int(info[3]), int(info[4]))
        if segment.status == "collision":
            segment.body = "piston" if info[0] == 0.0 else "displacer"
            segment.position = float(info[1])
        if segment.status in ("collision", "failed"):
            segment.t_event = float(info[2])
        return segment


def derivative(model: NodalModel, t: float, y: np.ndarray) -> np.ndarray:
    """``dy/dt`` of the full state ``y`` at time ``t`` (NaN at an unphysical state)."""
    return compiled.rhs_into(float(t), np.ascontiguousarray(y, dtype=float), model.scal,
                             model.cell, model.ip)


def derivatives(model: NodalModel, ts: np.ndarray, ys: np.ndarray) -> np.ndarray:
    """``dy/dt`` at every sample ``(ts[j], ys[j])`` of full states (rows)."""
    ys = np.ascontiguousarray(ys, dtype=float)
    out = np.empty_like(ys)
    compiled.rhs_batch(np.ascontiguousarray(ts, dtype=float), ys, model.scal, model.cell,
                       model.ip, out)
    return out


def jacobians(model: NodalModel, ts: np.ndarray, ys: np.ndarray, states: np.ndarray,
              steps: np.ndarray, central: bool = True) -> np.ndarray:
    """``out[j, r, c] = d(dy/dt)[states[r]] / dy[states[c]]`` at every sample, by central
    differences of step ``steps[c]`` (at a kink of the right-hand side: the mean of the
    two one-sided slopes, the describing-function linearization of the switch), or by
    forward differences (``central`` False: half the right-hand sides, an error of the
    order of the step)."""
    ts = np.ascontiguousarray(ts, dtype=float)
    out = np.empty((ts.size, len(states), len(states)))
    compiled.jacobian_batch(ts, np.ascontiguousarray(ys, dtype=float),
                            np.ascontiguousarray(states, dtype=np.int64),
                            np.ascontiguousarray(steps, dtype=float), model.scal, model.cell,
                            model.ip, out, central)
    return out


def signals(model: NodalModel, ts: np.ndarray, ys: np.ndarray) -> dict[str, np.ndarray]:
    """Body positions (m, relative to the casing; the prescribed motions included) and the
    expansion, compression, gas-spring and bounce pressures (Pa) at the samples."""
    p, _, _, spr, pos = compiled.diagnostics(np.ascontiguousarray(ts, dtype=float),
                                             np.ascontiguousarray(ys, dtype=float),
                                             model.scal, model.cell, model.ip)
    return {"piston_m": pos[:, 0], "displacer_m": pos[:, 1], "pressure_expansion_pa": p[:, 0],
            "pressure_compression_pa": p[:, -1], "pressure_gas_spring_pa": spr[:, 0],
            "pressure_bounce_pa": spr[:, 1]}


class PeriodMap:
    """The one-period map ``P(y, T)`` of the free-mode model on a fixed grid of fractions of
    the period (RK4 split at the right-hand side's kinks) and its derivatives
    (:mod:`freepiston.nodal.period_map`; docs/limit-cycles.md)."""

    def __init__(self, model: NodalModel):
        self.model = model

    def _arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return self.model.scal, self.model.cell, self.model.ip

    def end(self, y_start: np.ndarray, period: float, grid: np.ndarray, y_end: np.ndarray,
            traj: np.ndarray) -> bool:
        """One period from ``y_start`` into ``y_end`` (cycle integrals from zero); the state
        after every step into ``traj`` if it has a row per grid point. False if the state
        became non-finite."""
        return bool(period_map.rk4_period(y_start, period, grid, *self._arrays(), y_end, traj))

    def tangent(self, y_base: np.ndarray, states: np.ndarray, x: np.ndarray, period: float,
                grid: np.ndarray, scale: np.ndarray, rel: float, chunks: int
                ) -> tuple[np.ndarray, np.ndarray, bool]:
        """Exact derivatives of the discrete map in the ``states`` (set to ``x`` in
        ``y_base``) and the period: ``(jacobian, end state, ok)``
        (:func:`~freepiston.nodal.period_map.map_tangent`)."""
        jac, y_end, ok = period_map.map_tangent(y_base, states, x, period, grid, scale, rel,
                                                chunks, *self._arrays())
        return jac, y_end, bool(ok)

    def differences(self, y_base: np.ndarray, states: np.ndarray, x: np.ndarray,
                    period: float, grid: np.ndarray, steps: np.ndarray
                    ) -> tuple[np.ndarray, bool]:
        """Central-difference derivatives of the map: ``(jacobian, ok)``
        (:func:`~freepiston.nodal.period_map.map_jacobian`)."""
        jac, ok = period_map.map_jacobian(y_base, states, x, period, grid, steps,
                                          *self._arrays())
        return jac, bool(ok)

    def switches(self, traj: np.ndarray) -> np.ndarray:
        """The switching functions of the right-hand side's kinks at every row of ``traj``
        (columns: the flows, then the tube laws of the cells, ...;
        :func:`~freepiston.nodal.period_map.kink_values`)."""
        return period_map.kink_track(traj, *self._arrays())

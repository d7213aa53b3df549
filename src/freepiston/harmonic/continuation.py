"""Continuation of the nodal periodic state along an engine field, through folds.

``continue_periodic_states(engine, "load.damping", values)`` follows the harmonic-balance
solution from the first value to the last by pseudo-arclength continuation
(:mod:`freepiston.harmonic.arclength`): each step is predicted along the branch's
tangent and corrected with the field as an unknown, so the branch passes a turning
point of the field (a fold: saddle-node of cycles), which is located and reported. The
result lists, in arc order, the periodic state at every passage of the branch through
one of ``values`` (a value passed on both sides of a fold appears once per passage) and
at every fold, with their multipliers from Hill's matrix; events as in
:func:`freepiston.limit_cycle.continue_limit_cycles`: ``fold``, ``stability_lost`` /
``stability_gained``, ``collision``, ``stall`` (the cycle shrinks to the rest state:
the continuation stops there) and ``branch_lost`` (the step control gives up; the
values not reached are started cold). Method: docs/harmonic.md, section 7.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace

import numpy as np

from ..engine import engine_to_raw, load_engine
from ..engine.model import Engine
from ..errors import EngineInputError
from ..limit_cycle.orbit import note_changes
from ..values import finite_float
from . import _nodal
from .arclength import Arc, ArcOptions, ArcPoint, Branch, crossings, interpolate, trace
from .core import HarmonicBalance, Solution, factor, solve
from .solver import (
    HarmonicOptions,
    PeriodicState,
    equations,
    find_periodic_state,
    state_from_solution,
)

Progress = Callable[[int, float, PeriodicState], None]
HOPF_FRACTION = 1e-6  # a branch's cycle below this share of the stroke limit is at rest


class FieldProblem:
    """The harmonic-balance equations of ``engine`` with ``path`` set to a value, with the
    states' nominal sizes of the first value (so the unknowns mean the same all along)."""

    def __init__(self, engine: Engine, path: str, value: float, opt: HarmonicOptions):
        self.raw, self.path, self.opt = engine_to_raw(engine), path, opt
        self.name = engine.name
        self.cache: dict[float, tuple[_nodal.NodalSystem, HarmonicBalance]] = {}
        self.first = self.system(value)

    def system(self, value: float) -> _nodal.NodalSystem:
        return self.at(value)[0]

    def __call__(self, value: float) -> HarmonicBalance:
        return self.at(value)[1]

    def at(self, value: float) -> tuple[_nodal.NodalSystem, HarmonicBalance]:
        if value not in self.cache:
            engine = load_engine(self.raw, overrides={self.path: value})
            system = _nodal.build(engine, self.opt.nodal_options())
            if self.cache:
                system = self._like_first(system, value)
            if len(self.cache) > 16:
                self.cache.pop(next(iter(self.cache)))
            self.cache[value] = system, equations(system, self.opt)
        return self.cache[value]

    def _like_first(self, system: _nodal.NodalSystem, value: float) -> _nodal.NodalSystem:
        if not np.array_equal(system.active, self.first.active):
            raise EngineInputError(self.path, value, "a value that keeps the model's states "
                                   "(this one adds or removes states: continue in two parts)")
        return replace(system, scale=self.first.scale)

    def state(self, value: float, sol: Solution) -> PeriodicState:
        """The state of a solution on the branch: a cycle down to ``HOPF_FRACTION`` of the
        stroke limit (a point of the branch is no rest state found by a solve)."""
        system, hb = self.at(value)
        state = state_from_solution(system, hb, sol,
                                    replace(self.opt, stall_fraction=HOPF_FRACTION))
        state.parameter, state.engine, state.options = value, self.name, self.opt
        return state

    def amplitude(self, u: np.ndarray, value: float) -> float:
        """Displacer amplitude (m) of the fundamental of unknowns ``u``."""
        return float(np.hypot(*self._displacer(u, value)))

    def fundamental(self, u: np.ndarray, value: float) -> float:
        """The displacer fundamental's cosine coefficient (m), signed (its sine coefficient
        is held at zero in the free mode)."""
        return float(self._displacer(u, value)[0])

    def _displacer(self, u: np.ndarray, value: float) -> np.ndarray:
        system, hb = self.at(value)
        c, _ = hb.unpack(u)
        k = system.position(system.i_yd)
        return c[1:3, k] * system.scale[system.active][k]


def _numeric(path: str, values: Sequence[object]) -> np.ndarray:
    if len(values) == 0:
        raise EngineInputError(path, values, "at least one value to continue over")
    out = [finite_float(v) for v in values]
    if any(v is None for v in out):
        raise EngineInputError(path, values, "finite numbers (SI units)")
    return np.asarray(out, dtype=float)


def continue_periodic_states(engine: Engine, path: str, values: Sequence[object],
                             options: HarmonicOptions | None = None,
                             progress: Progress | None = None,
                             arc: ArcOptions | None = None) -> list[PeriodicState]:
    """Periodic states of ``engine`` along the dotted field ``path`` from ``values[0]`` to
    ``values[-1]`` (SI numbers), through folds: the states at every passage through one
    of ``values`` and at every fold, in arc order, with ``parameter`` and ``events``.
    ``progress(index, value, state)`` is called after every state."""
    grid = _numeric(path, values)
    opt = options or HarmonicOptions()
    results: list[PeriodicState] = []
    regular: PeriodicState | None = None  # the last state that is no fold or Hopf point
    pending, event = list(grid), None
    while pending:
        states, kinds, reached, lost = _continue(engine, path, np.asarray(pending), opt, arc)
        if event:
            states[0].events.insert(0, event)
        for state, kind in zip(states, kinds, strict=True):
            if not kind:  # a fold or Hopf point has a multiplier at +1: compared across it
                note_changes(regular, state)
                regular = state
            results.append(state)
            if progress is not None:
                progress(len(results) - 1, state.parameter, state)
        pending, event = _remaining(pending, reached, path, states, lost)
    return results


def _remaining(pending: list[float], reached: set[float], path: str,
               states: list[PeriodicState], lost: bool) -> tuple[list[float], str | None]:
    """The values after the last one reached, and the event of their cold restart if the
    branch was lost on the way (after a stall or a failed start the status tells)."""
    hit = [i for i, v in enumerate(pending) if v in reached]
    rest = pending[hit[-1] + 1:] if hit else pending[1:]
    if not rest or not lost:
        return rest, None
    return rest, (f"branch_lost: restarted cold (the branch from {path} = {pending[0]:.6g} "
                  f"ended near {states[-1].parameter:.6g})")


def _continue(engine: Engine, path: str, values: np.ndarray, opt: HarmonicOptions,
              arc_options: ArcOptions | None
              ) -> tuple[list[PeriodicState], list[str], set[float], bool]:
    """The states of one branch from a cold start at ``values[0]``, their kinds (``fold``,
    ``event`` or empty), the values hit, and whether the branch was lost (the step
    control gave up) before the last value."""
    start = find_periodic_state(load_engine(engine_to_raw(engine),
                                            overrides={path: float(values[0])}), opt)
    start.parameter = float(values[0])
    if start.status not in ("ok", "collision") or start.coefficients is None \
            or values.size == 1:
        return [start], [""], {float(values[0])}, False
    problem = FieldProblem(engine, path, float(values[0]), opt)
    hb = problem(float(values[0]))
    u0 = hb.pack(start.coefficients, 2.0 * math.pi / start.period)
    branch = _trace(problem, u0, values, arc_options)
    return (*_states_on(problem, branch, values, start), branch.status == "step_too_small")


def _trace(problem: FieldProblem, u0: np.ndarray, values: np.ndarray,
           arc_options: ArcOptions | None) -> Arc:
    """The branch from ``u0`` at ``values[0]`` towards ``values[-1]`` over their range, ended
    where the cycle shrinks into the rest state (free mode): where the displacer's
    fundamental changes sign (the event), or its amplitude falls below ``HOPF_FRACTION``
    of the stroke limit. Not at ``stall_fraction`` (1e-3), which tells a solve that
    converged to the rest state: a branch approaches its Hopf point so flatly that it
    still runs on for a tenth of an ohm on spre below that amplitude (docs/harmonic.md,
    section 7)."""
    opt, path = problem.opt, problem.path
    floor = HOPF_FRACTION * problem.first.displacer_limit
    free = opt.mode == "free"

    def stop(u: np.ndarray, value: float) -> str | None:
        if free and problem.amplitude(u, value) < floor:
            return (f"stall_onset: the cycle shrinks to the rest state near {path} = "
                    f"{value:.6g} (a Hopf point; the continuation stops)")
        return None

    return trace(problem, u0, float(values[0]), (float(values.min()), float(values.max())),
                 float(values[-1] - values[0]),
                 arc_options or ArcOptions(tolerance=opt.tolerance), stop,
                 problem.fundamental if free else None)


@dataclass
class SweepStep:
    """The periodic state at the next value of a sweep, whether it lies on the branch of the
    previous one (``same_branch``), the ``events`` between the two (folds passed, the
    branch turning back, a Hopf point) and the ``folds`` (the states at the turning
    points, with their ``parameter``)."""

    state: PeriodicState
    same_branch: bool
    events: list[str]
    folds: list[PeriodicState]


def next_on_branch(engine: Engine, path: str, previous: PeriodicState, previous_value: float,
                   value: float, options: HarmonicOptions | None = None,
                   jump: float = 0.5) -> SweepStep:
    """The state at ``value`` from ``previous`` (a cycle at ``previous_value``), with the
    folds between them found and reported.

    Newton from the branch's tangent predictor (``u + du/dp dp``, ``du/dp`` from the
    Jacobian at ``previous``); accepted if it converges near the prediction (its distance
    to it below ``jump`` times the step from ``previous``, in the scaled unknowns of the
    continuation: on a smooth branch the predictor's error is of second order in the
    step). Otherwise (no convergence: a fold between the values; a solution far from
    the prediction: another sheet; or the rest state), the branch is traced by pseudo-arclength from
    ``previous`` over ``[previous_value, value]``: its folds become events, and if it
    reaches ``value`` (after an even number of folds) the state there is on it; if it
    turns back (an odd number) or ends at a Hopf point, ``value`` is on another branch
    and is solved from a cold start (``same_branch`` False)."""
    opt = options or HarmonicOptions()
    problem = FieldProblem(engine, path, previous_value, opt)
    u0 = problem(previous_value).pack(previous.coefficients, 2.0 * math.pi / previous.period)
    state = _predicted(problem, u0, previous_value, value, jump)
    if state is not None:
        return SweepStep(state, True, [], [])
    return _traced(problem, u0, previous_value, value)


def _predicted(problem: FieldProblem, u0: np.ndarray, previous_value: float, value: float,
               jump: float) -> PeriodicState | None:
    """The state at ``value`` by Newton from the tangent predictor, if it converges within
    ``jump`` times the step of the prediction; else None."""
    hb = problem(value)
    predicted = u0 + _rate(problem, u0, previous_value) * (value - previous_value)
    sol = solve(hb, *hb.unpack(predicted), problem.opt.tolerance, problem.opt.max_iterations)
    if not sol.ok:
        return None
    unit = Branch(problem, u0, previous_value, 1.0, ArcOptions()).unit
    u = hb.pack(sol.coefficients, sol.omega)
    if np.linalg.norm((u - predicted) / unit) > jump * np.linalg.norm((u - u0) / unit):
        return None  # another sheet
    state = problem.state(value, sol)
    if state.status == "stall":
        return None  # the rest state: a branch of cycles reaches it only at a Hopf point
    state.tried = ["Newton from the branch's tangent at the previous point: converged"]
    return state


def _traced(problem: FieldProblem, u0: np.ndarray, previous_value: float, value: float
            ) -> SweepStep:
    """The branch traced from ``u0`` over ``[previous_value, value]``: the state at
    ``value`` on it if it gets there, else from a cold start; its folds and events."""
    opt, path, hb = problem.opt, problem.path, problem(value)
    values = np.array([previous_value, value])
    arc = _trace(problem, u0, values, None)
    events = [_point_event(problem, p) for p in arc.points if p.kind]
    folds = [problem.state(p.parameter, _solution(problem, p.u, p.parameter))
             for p in arc.points if p.fold]
    passes = [i for i, v in crossings(arc.points, values) if v == value]
    if passes:
        c, omega = hb.unpack(interpolate(arc.points, passes[0], value))
        sol = solve(hb, c, omega, opt.tolerance, opt.max_iterations)
        if sol.ok:
            state = problem.state(value, sol)
            state.tried = ["pseudo-arclength continuation from the previous point: converged"]
            return SweepStep(state, True, events, folds)
    if arc.status in ("stopped", "step_too_small"):
        events.append(arc.message)
    events.append(f"the branch of {path} = {previous_value:.6g} does not reach "
                  f"{value:.6g}: this point from a cold start, on another branch")
    engine = load_engine(problem.raw, overrides={path: value})
    return SweepStep(find_periodic_state(engine, opt), False, events, folds)


def _rate(problem: FieldProblem, u: np.ndarray, value: float) -> np.ndarray:
    """``du/dp = -(dR/du)^-1 dR/dp`` at a solution (zero if the Jacobian is singular)."""
    hb = problem(value)
    h = 1e-6 * max(abs(value), 1e-12)
    rate = (problem(value + h).residual(u) - problem(value - h).residual(u)) / (2.0 * h)
    try:
        return -factor(hb.jacobian(u))(rate)
    except (np.linalg.LinAlgError, ValueError):
        return np.zeros_like(u)


def _states_on(problem: FieldProblem, branch: Arc, values: np.ndarray,
               start: PeriodicState) -> tuple[list[PeriodicState], list[str], set[float]]:
    """The states at the passages of ``branch`` through ``values``, at its folds and at its
    end in the rest state (the event: the displacer's fundamental, held at phase 0,
    changes sign where the cycle shrinks to nothing, a Hopf point)."""
    states, kinds, reached = [start], [""], {float(values[0])}
    points = branch.points
    passes = {i: [] for i in range(len(points))}
    for index, value in crossings(points, values):
        if not (index == 0 and value == values[0]):
            passes[index].append(value)
    for i, point in enumerate(points):
        if point.kind:
            state = problem.state(point.parameter, _solution(problem, point.u, point.parameter))
            state.events.append(_point_event(problem, point))
            states.append(state)
            kinds.append(point.kind)
        for value in passes[i]:
            hb = problem(value)
            c, omega = hb.unpack(interpolate(points, i, value))
            sol = solve(hb, c, omega, problem.opt.tolerance, problem.opt.max_iterations)
            state = problem.state(value, sol) if sol.ok else PeriodicState(
                "not_converged", f"Newton from the branch: {sol.message}", parameter=value)
            states.append(state)
            kinds.append("")
            reached.add(value)
    if branch.status in ("stopped", "step_too_small"):
        states[-1].events.append(f"{'branch_lost: ' if branch.status != 'stopped' else ''}"
                                 f"{branch.message}")
    return states, kinds, reached


def _point_event(problem: FieldProblem, point: ArcPoint) -> str:
    if point.kind == "event":
        return (f"stall_onset: the cycle shrinks into the rest state (a Hopf point) past "
                f"{problem.path} = {point.parameter:.8g}, the last cycle found (displacer "
                f"fundamental {problem.amplitude(point.u, point.parameter) * 1e3:.3g} mm); "
                "the continuation stops")
    return (f"fold: turning point of the branch at {problem.path} = {point.parameter:.8g} "
            "(the branch turns back)")


def _solution(problem: FieldProblem, u: np.ndarray, value: float) -> Solution:
    hb = problem(value)
    c, omega = hb.unpack(u)
    r = hb.residual(u)
    return Solution("ok", "on the branch", c, omega, 0, float(np.max(np.abs(r))))

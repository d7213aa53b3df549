"""Continuation of limit cycles along an engine parameter, with fold and stability reports.

Natural-parameter continuation: the cycle at ``p_k`` starts Newton from the secant
predictor through the two previous cycles of the branch,
``z_pred = z_k-1 + (z_k-1 - z_k-2) (p_k - p_k-1) / (p_k-1 - p_k-2)`` for
``z = (state, period)``, with the previous monodromy as the first Jacobian. When
Newton fails the interval is halved (up to ``MAX_HALVINGS`` times). Reports, in
``LimitCycle.events`` of the point where they are seen:

* ``stability_lost`` / ``stability_gained`` with the kind of crossing (``fold``: a
  real multiplier through +1, ``period_doubling``: through -1, ``torus``: a complex
  pair), from the count of non-trivial multipliers outside the unit circle;
* ``fold``: the branch cannot be continued to this value (no cycle near the
  prediction, or only the equilibrium, even with halved steps) and the real
  multiplier nearest +1, linearly extrapolated from the last two cycles, reaches 1
  before it: a turning point (saddle-node of cycles) near the estimate;
  ``stall_onset`` when instead the squared displacer amplitude extrapolates to zero
  there (the cycle shrinks to the equilibrium: a Hopf point); ``branch_lost`` when
  the branch ends without either sign. The point is then started cold (free run),
  which finds whatever attractor exists there;
* ``collision`` / ``stall``: the cycle reaches a stroke limit / shrinks to the
  equilibrium (statuses), ``branch_resumed`` when a regular cycle follows them.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from ..engine import engine_to_raw, load_engine
from ..engine.model import Engine
from ..errors import EngineInputError
from ..values import finite_float
from .orbit import note_changes
from .shooting import LimitCycle, LimitCycleOptions, find_limit_cycle

MAX_HALVINGS = 3
Progress = Callable[[int, object, LimitCycle], None]


def _predict(branch: list[tuple[float | None, LimitCycle]], value: float | None
             ) -> LimitCycle | None:
    """Secant predictor through the last two cycles of the branch (or the last one)."""
    if not branch:
        return None
    p1, c1 = branch[-1]
    if len(branch) < 2 or value is None or p1 is None:
        return c1
    p0, c0 = branch[-2]
    if p0 is None or p0 == p1 or c0.state.shape != c1.state.shape:
        return c1
    a = (value - p1) / (p1 - p0)
    guess = LimitCycle("ok", "prediction", period=c1.period + a * (c1.period - c0.period),
                       state=c1.state + a * (c1.state - c0.state), options=c1.options)
    guess.derivatives = c1.derivatives
    return guess


def _solve(raw: dict, path: str, value: object, branch: list, options: LimitCycleOptions
           ) -> tuple[LimitCycle, bool, list]:
    """Cycle at ``value`` continued from ``branch``: ``(cycle, continued, local branch)``,
    the local branch including the intermediate cycles of halved steps."""
    engine = load_engine(raw, overrides={path: value})
    target = finite_float(value)
    guess = _predict(branch, target)
    if guess is None:
        return find_limit_cycle(engine, None, options), False, branch
    cycle = find_limit_cycle(engine, guess, options)
    p_last = branch[-1][0]
    if on_branch(cycle) or target is None or p_last is None:
        return cycle, on_branch(cycle), branch
    # halve the step: intermediate cycles extend the branch towards the target
    local, upper = list(branch), target
    for _ in range(MAX_HALVINGS):
        mid = 0.5 * (local[-1][0] + upper)
        mid_cycle = find_limit_cycle(load_engine(raw, overrides={path: mid}),
                                     _predict(local, mid), options)
        if not on_branch(mid_cycle):
            upper = mid
            continue
        local.append((mid, mid_cycle))
        cycle = find_limit_cycle(engine, _predict(local, target), options)
        if on_branch(cycle):
            return cycle, True, local
    return cycle, False, local


def _nearest_to_one(cycle: LimitCycle) -> float | None:
    """The real non-trivial multiplier nearest +1 (the one that reaches 1 at a fold)."""
    if cycle.floquet is None:
        return None
    mu = cycle.floquet.nontrivial
    real = mu.real[np.abs(mu.imag) <= 1e-9 * np.maximum(1.0, np.abs(mu))]
    return float(real[np.argmin(np.abs(real - 1.0))]) if real.size else None


def fold_estimate(branch: list[tuple[float | None, LimitCycle]]) -> float | None:
    """Parameter where the real multiplier nearest +1 reaches 1, extrapolated linearly from
    the last two cycles of the branch (None without a trend towards 1)."""
    if len(branch) < 2:
        return None
    (p0, c0), (p1, c1) = branch[-2], branch[-1]
    m0, m1 = _nearest_to_one(c0), _nearest_to_one(c1)
    if None in (p0, p1, m0, m1) or p0 == p1 or abs(1.0 - m1) >= abs(1.0 - m0):
        return None
    return p1 + (1.0 - m1) * (p1 - p0) / (m1 - m0)


def hopf_estimate(branch: list[tuple[float | None, LimitCycle]]) -> float | None:
    """Parameter where the cycle shrinks to the equilibrium, from the last two cycles: the
    squared displacer amplitude extrapolated linearly to zero (a supercritical Hopf point,
    where ``X^2`` is proportional to the parameter distance). None if it is not shrinking."""
    if len(branch) < 2:
        return None
    (p0, c0), (p1, c1) = branch[-2], branch[-1]
    if None in (p0, p1) or p0 == p1 or c0.summary is None or c1.summary is None:
        return None
    a0, a1 = c0.summary.displacer_amplitude_m ** 2, c1.summary.displacer_amplitude_m ** 2
    if not a1 < a0:
        return None
    return p1 - a1 * (p1 - p0) / (a1 - a0)


def _within_reach(estimate: float | None, p_last: float | None,
                  target: float | None) -> bool:
    """True if ``estimate`` lies between the last point and 1.5 steps towards ``target``."""
    if estimate is None or target is None or p_last is None:
        return False
    reach = p_last + 1.5 * (target - p_last)
    return min(p_last, reach) <= estimate <= max(p_last, reach)


def lost_branch(branch: list, local: list, path: str, value: object) -> str:
    """Event text when the branch cannot reach ``value``: a fold if the multiplier nearest
    +1 extrapolates to 1 before (or near) ``value``, the onset of a stall if the amplitude
    extrapolates to zero there, else a plain loss of the branch."""
    p_last = local[-1][0]
    target = finite_float(value)
    estimate = fold_estimate(local)
    if _within_reach(estimate, p_last, target):
        return (f"fold: turning point of the branch near {path} = {estimate:.6g} (between "
                f"{p_last:.6g} and {value}; a multiplier approaches +1); restarted from a "
                f"free run")
    estimate = hopf_estimate(local)
    if _within_reach(estimate, p_last, target):
        return (f"stall_onset: the cycle shrinks to the equilibrium near {path} = "
                f"{estimate:.6g} (Hopf point, between {p_last:.6g} and {value}); "
                f"restarted from a free run")
    return (f"branch_lost: no cycle near the prediction from {path} = {p_last} at {value}; "
            f"restarted from a free run")


def on_branch(cycle: object) -> bool:
    """A converged cycle that can seed the next point (regular or beyond a stroke limit)."""
    return (isinstance(cycle, LimitCycle) and cycle.status in ("ok", "collision")
            and cycle.state is not None)



def continue_from(engine: Engine, previous: object,
                  options: LimitCycleOptions | None = None) -> LimitCycle:
    """The cycle of ``engine`` warm-started from ``previous`` (a neighbouring cycle on the
    branch; cold if it is not one), restarted cold (free run) if the warm start fails,
    as :func:`continue_limit_cycles` does (event ``branch_lost``): one step of a chain
    that keeps only the previous cycle, such as a sweep."""
    if not on_branch(previous):
        return find_limit_cycle(engine, None, options)
    cycle = find_limit_cycle(engine, previous, options)
    if cycle.status == "not_converged":
        event = (f"branch_lost: no cycle near the previous one ({cycle.message}); restarted "
                 f"from a free run")
        cycle = find_limit_cycle(engine, None, options)
        cycle.events.append(event)
    return cycle


def continue_limit_cycles(engine: Engine, path: str, values: Sequence[object],
                          progress: Progress | None = None,
                          options: LimitCycleOptions | None = None) -> list[LimitCycle]:
    """Limit cycles of ``engine`` with the dotted field ``path`` set to each of ``values``.

    Each point is warm-started from the branch so far (secant predictor), so the
    slow thermal transient is never integrated. ``progress(index, value, cycle)`` is
    called after every point. Folds, stability changes, collisions and stalls are
    noted in the cycles' ``events``; ``cycle.parameter`` holds the (numeric) value.
    """
    if not values:
        raise EngineInputError(path, values, "at least one value to continue over")
    opt = options or LimitCycleOptions()
    raw = engine_to_raw(engine)
    results: list[LimitCycle] = []
    branch: list[tuple[float | None, LimitCycle]] = []
    previous: LimitCycle | None = None
    for index, value in enumerate(values):
        cycle, continued, local = _solve(raw, path, value, branch, opt)
        if branch and not continued and cycle.status in ("not_converged", "stall"):
            event = lost_branch(branch, local, path, value)
            cycle = find_limit_cycle(load_engine(raw, overrides={path: value}), None, opt)
            cycle.events.append(event)
            branch = []
        cycle.parameter = finite_float(value)
        note_changes(previous, cycle)
        if on_branch(cycle):
            branch.append((cycle.parameter, cycle))
            del branch[:-2]
        else:
            branch = []
        results.append(cycle)
        previous = cycle
        if progress is not None:
            progress(index, value, cycle)
    return results


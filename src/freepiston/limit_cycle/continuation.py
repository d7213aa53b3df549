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
  prediction, even with a halved step) although the previous cycle was regular:
  a turning point between the two values; the point is then started cold (free
  run), which finds whatever attractor exists there;
* ``collision`` / ``stall``: the cycle reaches a stroke limit / shrinks to the
  equilibrium (statuses), ``branch_resumed`` when a regular cycle follows them.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

from ..engine import engine_to_raw, load_engine
from ..engine.model import Engine
from ..errors import EngineInputError
from .floquet import crossing_kind
from .shooting import LimitCycle, LimitCycleOptions, find_limit_cycle

MAX_HALVINGS = 3
Progress = Callable[[int, object, LimitCycle], None]


def _number(value: object) -> float | None:
    try:
        number = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        return None
    return number if math.isfinite(number) else None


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
           ) -> tuple[LimitCycle, bool]:
    """Cycle at ``value`` continued from ``branch``; ``(cycle, continued)``."""
    engine = load_engine(raw, overrides={path: value})
    target = _number(value)
    guess = _predict(branch, target)
    if guess is None:
        return find_limit_cycle(engine, None, options), False
    cycle = find_limit_cycle(engine, guess, options)
    p_last = branch[-1][0]
    if _on_branch(cycle) or target is None or p_last is None:
        return cycle, _on_branch(cycle)
    # halve the step: intermediate cycles extend the branch towards the target
    local, upper = list(branch), target
    for _ in range(MAX_HALVINGS):
        mid = 0.5 * (local[-1][0] + upper)
        mid_cycle = find_limit_cycle(load_engine(raw, overrides={path: mid}),
                                     _predict(local, mid), options)
        if not mid_cycle.ok:
            upper = mid
            continue
        local.append((mid, mid_cycle))
        cycle = find_limit_cycle(engine, _predict(local, target), options)
        if _on_branch(cycle):
            return cycle, True
    return cycle, False


def _on_branch(cycle: LimitCycle) -> bool:
    """A converged cycle that can seed the next point (regular or beyond a stroke limit)."""
    return cycle.status in ("ok", "collision") and cycle.state is not None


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
        cycle, continued = _solve(raw, path, value, branch, opt)
        if branch and not continued and cycle.status == "not_converged":
            last = branch[-1][1]
            cycle = find_limit_cycle(load_engine(raw, overrides={path: value}), None, opt)
            cycle.events.append(f"fold: the branch from {path} = {branch[-1][0]} ends before "
                                f"{value} (largest multiplier there "
                                f"{last.floquet_max_abs:.4f}); restarted from a free run")
            branch = []
        cycle.parameter = _number(value)
        _note_changes(previous, cycle)
        if _on_branch(cycle):
            branch.append((cycle.parameter, cycle))
            del branch[:-2]
        else:
            branch = []
        results.append(cycle)
        previous = cycle
        if progress is not None:
            progress(index, value, cycle)
    return results


def _note_changes(previous: LimitCycle | None, cycle: LimitCycle) -> None:
    if previous is None:
        return
    if previous.status != cycle.status:
        if cycle.status in ("collision", "stall"):
            cycle.events.append(f"{cycle.status}: {cycle.message}")
        elif cycle.ok:
            cycle.events.append(f"branch_resumed: after {previous.status}")
    if previous.floquet is not None and cycle.floquet is not None:
        kind = crossing_kind(previous.floquet, cycle.floquet)
        if kind is not None:
            lost = cycle.floquet.unstable_count > previous.floquet.unstable_count
            word = "stability_lost" if lost else "stability_gained"
            cycle.events.append(f"{word}: {kind} (largest multiplier "
                                f"{previous.floquet_max_abs:.4f} -> {cycle.floquet_max_abs:.4f})")

"""Operating targets: solve engine fields so that named outputs reach given values.

A target names an output key of a command's result (``piston_amplitude_m``, or
``piston_amplitude`` without its unit suffix) and a value; an unknown names a
numeric engine field (``load.damping``) and the range it may take. As many
targets as unknowns. :func:`solve_targets` solves ``output(fields) = value`` with
any solver wrapped as an :data:`Evaluate` (``limit-cycle``, ``steady`` and the
sweep methods all use it), each evaluation warm-started from the previous one:

* one unknown: a secant search in the field (in its logarithm for a positive
  field), each step at most a factor :data:`MAX_FACTOR`, until the target is
  bracketed, then the Illinois variant of regula falsi inside the bracket;
* several unknowns: Newton's method with a forward-difference Jacobian, then
  Broyden updates, steps limited in the same way.

Converged when every output is within ``tolerance`` (relative) of its value with
the solver's status ``ok``. A target that cannot be met is a
:class:`TargetError` (exit status 2) saying what was searched and what the
outputs did there: not reachable over the range, a collision or stall before the
target, no convergence.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from ..errors import EngineInputError, FreepistonError
from ..units import parse_quantity
from ..values import finite_float

# unit of an output key, from its suffix (the result JSON's naming convention)
SUFFIX_UNITS = (("_per_s", "1/s"), ("_hz", "Hz"), ("_m", "m"), ("_w", "W"), ("_deg", "deg"),
                ("_k", "K"), ("_pa", "Pa"), ("_s", "s"), ("_kg", "kg"))
DEFAULT_TOLERANCE = 1e-4
SPAN = 30.0          # default search range: the file's value divided and multiplied by this
MAX_FACTOR = 1.6     # largest change of a positive field in one step
MAX_EVALUATIONS = 40
MAX_HALVINGS = 4     # of a step of several unknowns that ends in a collision or stall

Result = dict[str, object]
Evaluate = Callable[[Mapping[str, float], object], tuple[Result, object]]
"""``evaluate(fields, warm) -> (result, state)``: the command's result (with its
``status``) with the engine fields set to ``fields`` (SI), started from ``warm``
(the ``state`` of an earlier evaluation, or None)."""


class TargetError(FreepistonError):
    """A target could not be met: unreachable, collision or stall, no convergence."""


# --- the problem ----------------------------------------------------------------------
@dataclass(frozen=True)
class Target:
    """``output = value``: ``output`` as given, ``text`` the value as given (None when the
    value is set later, e.g. the swept quantity of a sweep)."""

    output: str
    text: str | None = None

    def key(self, known: Sequence[str]) -> str:
        """The result key this target names (exact, or the key with a unit suffix)."""
        if self.output in known:
            return self.output
        suffixes = {suffix for suffix, _ in SUFFIX_UNITS}
        matches = [k for k in known
                   if k.startswith(self.output) and k[len(self.output):] in suffixes]
        if len(matches) == 1:
            return matches[0]
        raise EngineInputError("--target", self.output,
                               "unknown output; known numeric outputs: " + ", ".join(known))

    def value(self, key: str) -> float:
        """The target value in SI (text with units, or a plain SI number)."""
        if self.text is None:
            raise EngineInputError("--target", self.output, "give a value, e.g. "
                                   f'{self.output}="14 mm"')
        return parse_quantity(self.text, output_unit(key), f"--target {key}")


@dataclass(frozen=True)
class Unknown:
    """An engine field to solve for, and the range it may take (SI)."""

    path: str
    unit: str
    low: float
    high: float

    @property
    def logarithmic(self) -> bool:
        return self.low > 0.0

    def to_u(self, x: float) -> float:
        return math.log(x) if self.logarithmic else x

    def from_u(self, u: float) -> float:
        return min(self.high, max(self.low, math.exp(u) if self.logarithmic else u))

    def max_step(self) -> float:
        return math.log(MAX_FACTOR) if self.logarithmic else 0.25 * (self.high - self.low)

    def describe(self) -> str:
        return f"{self.path} from {self.low:.5g} to {self.high:.5g} {self.unit}"


def output_unit(key: str) -> str:
    """SI unit of a result key, from its suffix (``dimensionless`` without one)."""
    return next((unit for suffix, unit in SUFFIX_UNITS if key.endswith(suffix)), "dimensionless")


def parse_target(text: str) -> Target:
    """``"piston_amplitude=14 mm"`` -> Target; ``"piston_amplitude"`` -> no value."""
    name, sep, value = text.partition("=")
    name = name.strip()
    if not name:
        raise EngineInputError("--target", text, 'expected OUTPUT=VALUE, e.g. '
                               'piston_amplitude="14 mm"')
    return Target(name, value.strip() if sep else None)


def parse_unknown(text: str, current: float) -> Unknown:
    """``"load.damping"`` or ``"load.damping=LOW..HIGH"`` (values with units) -> Unknown.

    The default range is the file's value ``current`` divided and multiplied by
    :data:`SPAN`, within the field's bounds.
    """
    from ..engine.fields import numeric_field

    path, sep, span = text.partition("=")
    path = path.strip()
    f = numeric_field(path, current)
    unit = f.unit or "dimensionless"
    if sep:
        low_text, dots, high_text = span.partition("..")
        if not dots:
            raise EngineInputError("--vary", text, 'expected PATH or PATH=LOW..HIGH, e.g. '
                                   '"load.damping=200 N*s/m..5000 N*s/m"')
        low = parse_quantity(low_text.strip(), unit, f"--vary {path} (low)")
        high = parse_quantity(high_text.strip(), unit, f"--vary {path} (high)")
    elif current > 0.0:
        low, high = current / SPAN, current * SPAN
    else:
        raise EngineInputError("--vary", text, f"{path} is {current:g} in the file: give the "
                               f"range to search, e.g. {path}=LOW..HIGH")
    if f.low is not None:
        low = max(low, f.low * (1 + 1e-12) if f.low_open and f.low > 0 else f.low)
    if f.high is not None:
        high = min(high, f.high)
    if not low < high:
        raise EngineInputError("--vary", text, f"an empty range for {path}; "
                               f"{f.allowed()}")
    if f.low_open and low <= (f.low or 0.0):
        low = (f.low or 0.0) + 1e-9 * (high - low)
    return Unknown(path, unit, low, high)


def pair(targets: Sequence[Target], unknowns: Sequence[str]) -> None:
    """As many targets as unknowns, at least one of each."""
    if len(targets) != len(unknowns) or not targets:
        raise EngineInputError("--target/--vary", f"{len(targets)} target(s), "
                               f"{len(unknowns)} varied field(s)",
                               "give one --vary FIELD for each --target OUTPUT=VALUE")


# --- the solution ---------------------------------------------------------------------
@dataclass
class TargetSolution:
    """The solved fields, the outputs achieved, and the final result and solver state."""

    unknowns: tuple[Unknown, ...]
    fields: dict[str, float]
    keys: tuple[str, ...]
    values: tuple[float, ...]
    result: Result
    state: object = None
    evaluations: int = 0
    tolerance: float = DEFAULT_TOLERANCE
    history: list[tuple[dict[str, float], dict[str, object]]] = field(default_factory=list)

    def achieved(self) -> dict[str, float]:
        return {k: float(self.result[k]) for k in self.keys}  # type: ignore[arg-type]

    def to_dict(self) -> dict:
        """JSON: solved fields and achieved outputs, with their units."""
        return {
            "solved": {u.path: {"value": self.fields[u.path], "unit": u.unit,
                                "searched": [u.low, u.high]} for u in self.unknowns},
            "achieved": {k: {"target": v, "value": self.achieved()[k], "unit": output_unit(k)}
                         for k, v in zip(self.keys, self.values, strict=True)},
            "tolerance": self.tolerance,
            "evaluations": self.evaluations,
        }

    def lines(self) -> list[str]:
        """Human-readable summary."""
        out = [f"  {u.path:24s} {self.fields[u.path]:.7g} {u.unit}  (solved)"
               for u in self.unknowns]
        out += [f"  {k:24s} {self.achieved()[k]:.7g} {output_unit(k)}  (target {v:.7g}, "
                f"{self.evaluations} evaluations)" for k, v in zip(self.keys, self.values,
                                                                   strict=True)]
        return out


class _Search:
    """Evaluations of the problem, each warm-started from the last usable one."""

    def __init__(self, evaluate: Evaluate, unknowns: Sequence[Unknown], targets: Sequence[Target],
                 tolerance: float, warm: object = None, values: Sequence[float] | None = None):
        self.evaluate, self.unknowns, self.targets = evaluate, tuple(unknowns), tuple(targets)
        self.tolerance, self.warm = tolerance, warm
        self.preset = None if values is None else tuple(values)
        self.keys: tuple[str, ...] = ()
        self.values: tuple[float, ...] = ()
        self.history: list[tuple[dict[str, float], Result]] = []
        self.states: list[object] = []

    def __call__(self, u: Sequence[float]) -> np.ndarray | None:
        """Residuals (:func:`_residual`) at the point ``u`` (None: no usable output)."""
        if len(self.history) >= MAX_EVALUATIONS:
            raise TargetError(f"no convergence after {MAX_EVALUATIONS} evaluations; "
                              + self.seen())
        fields = {k.path: k.from_u(float(x)) for k, x in zip(self.unknowns, u, strict=True)}
        result, state = self.evaluate(fields, self.warm)
        if not self.keys:
            self._resolve(result)
        self.history.append((fields, result))
        self.states.append(state)
        if state is not None and result.get("status") == "ok":
            self.warm = state
        outputs = [finite_float(result.get(k)) for k in self.keys]
        if any(o is None for o in outputs):
            return None
        return np.array([_residual(o, v) for o, v in zip(outputs, self.values, strict=True)])

    def _resolve(self, result: Result) -> None:
        known = [k for k, v in result.items() if _numeric(k, v)]
        self.keys = tuple(t.key(known) for t in self.targets)
        self.values = self.preset if self.preset is not None else tuple(
            t.value(k) for t, k in zip(self.targets, self.keys, strict=True))

    def status_at(self, u: float) -> str:
        """The solver's status at an evaluated point ``u`` of a single unknown."""
        x = self.unknowns[0].from_u(u)
        return next(str(r.get("status")) for f, r in reversed(self.history)
                    if f[self.unknowns[0].path] == x)

    def met(self, r: np.ndarray | None) -> bool:
        return (r is not None and self.history[-1][1].get("status") == "ok"
                and bool(np.all(np.abs(r) <= self.tolerance)))

    def seen(self) -> str:
        """What the outputs did at the points evaluated, for an error message."""
        parts = []
        for fields, result in self.history[-8:]:
            where = ", ".join(f"{p}={v:.5g}" for p, v in fields.items())
            what = ", ".join(f"{k}={_show(result.get(k))}" for k in self.keys)
            parts.append(f"{where}: {what} ({result.get('status')})")
        wanted = ", ".join(f"{k}={v:.5g} {output_unit(k)}"
                           for k, v in zip(self.keys, self.values, strict=True))
        return f"wanted {wanted}; evaluated " + "; ".join(parts)

    def solution(self) -> TargetSolution:
        fields, result = self.history[-1]
        return TargetSolution(self.unknowns, fields, self.keys, self.values, result,
                              self.states[-1], len(self.history), self.tolerance,
                              list(self.history))

    def fail_status(self) -> TargetError:
        """The error for a root at a point whose status is not ok (collision, stall)."""
        fields, result = next(((f, r) for f, r in reversed(self.history)
                               if r.get("status") != "ok"), self.history[-1])
        status = result.get("status")
        where = ", ".join(f"{p}={v:.5g}" for p, v in fields.items())
        return TargetError(f"{status} before the target: at {where} the solver reports "
                           f"{status} ({result.get('message', '')}); " + self.seen())


DIMENSIONLESS_OUTPUTS = ("stroke_ratio", "efficiency", "floquet_max_abs", "energy_closure")


def _numeric(key: str, value: object) -> bool:
    """A numeric output of a result: a number, or undefined (None) with a numeric name."""
    if value is None:
        return output_unit(key) != "dimensionless" or key in DIMENSIONLESS_OUTPUTS
    return isinstance(value, int | float) and not isinstance(value, bool)


def _residual(output: float, value: float) -> float:
    """``ln(output / value)`` where both have one sign (amplitudes grow like the square
    root of the distance to an onset: the logarithm is nearer linear), else the relative
    difference; either is the relative error to first order."""
    if value == 0.0:
        return output
    ratio = output / value
    return math.log(ratio) if ratio > 1e-300 else ratio - 1.0


def _show(value: object) -> str:
    x = finite_float(value)
    return "-" if x is None else f"{x:.5g}"


def solve_targets(evaluate: Evaluate, unknowns: Sequence[Unknown], targets: Sequence[Target],
                  start: Mapping[str, float], *, tolerance: float = DEFAULT_TOLERANCE,
                  warm: object = None, values: Sequence[float] | None = None
                  ) -> TargetSolution:
    """Solve the fields of ``unknowns`` (from ``start``, SI) so that every target is met.

    ``values`` overrides the targets' own values (SI; a sweep of a target). Raises
    :class:`TargetError` when the targets cannot be met.
    """
    pair(targets, [u.path for u in unknowns])
    if not 0.0 < tolerance < 0.1:
        raise EngineInputError("--target-tolerance", tolerance, "expected a number in (0, 0.1)")
    search = _Search(evaluate, unknowns, targets, tolerance, warm, values)
    u0 = np.array([u.to_u(min(u.high, max(u.low, float(start[u.path])))) for u in unknowns])
    if len(unknowns) == 1:
        _secant(search, u0[0])
    else:
        _broyden(search, u0)
    return search.solution()


def _secant(search: _Search, u0: float) -> None:
    """One unknown: secant steps until bracketed, then Illinois regula falsi."""
    unknown = search.unknowns[0]
    lo, hi = unknown.to_u(unknown.low), unknown.to_u(unknown.high)
    step = unknown.max_step()
    good: list[tuple[float, float]] = []  # (u, residual) with a usable output

    def at(u: float) -> float | None:
        r = search([u])
        if search.met(r):
            raise _TargetMet
        if r is not None and abs(r[0]) <= search.tolerance:  # met, but not a steady state
            raise search.fail_status()
        return None if r is None else float(r[0])

    try:
        u0, r0 = _usable_start(search, at, u0, lo, hi, step)
        good.append((u0, r0))
        u1 = u0 + (0.1 * step if u0 + 0.1 * step <= hi else -0.1 * step)
        while True:
            r1 = at(u1)
            if r1 is None:  # no output there: back towards the last good point
                u1 = 0.5 * (u1 + good[-1][0])
                continue
            good.append((u1, r1))
            bracket = _bracket(good)
            if bracket is not None:
                _illinois(search, at, *bracket)
                return
            (ua, ra), (ub, rb) = good[-2], good[-1]
            slope = (rb - ra) / (ub - ua) if ub != ua else 0.0
            move = -rb / slope if slope else step
            if not math.isfinite(move) or move * slope * rb > 0:
                move = math.copysign(step, -rb * (slope or 1.0))
            nxt = min(hi, max(lo, ub + max(-step, min(step, move))))
            if nxt == ub or any(abs(nxt - u) < 1e-12 for u, _ in good):
                nearest = min(range(len(good)), key=lambda i: abs(good[i][1]))
                if search.status_at(good[nearest][0]) in ("collision", "stall"):
                    raise search.fail_status()  # the nearest approach is past a limit
                raise TargetError(_unreachable(search, unknown))
            u1 = nxt
    except _TargetMet:
        return


def _usable_start(search: _Search, at: Callable[[float], float | None], u0: float, lo: float,
                  hi: float, step: float) -> tuple[float, float]:
    """The starting value and its residual, or, if the solver gives no output there (a
    collision or stall without a cycle), the nearest of up to six probes on either side
    (half a step, one step, one and a half) that gives one."""
    r0 = at(u0)
    if r0 is not None:
        return u0, r0
    for k in (0.5, 1.0, 1.5):
        for sign in (1.0, -1.0):
            u = u0 + sign * k * step
            if lo <= u <= hi and (r := at(u)) is not None:
                return u, r
    if any(r.get("status") in ("collision", "stall") for _, r in search.history):
        raise search.fail_status()
    raise TargetError("no usable output at the starting value or next to it; " + search.seen())


def _bracket(good: list[tuple[float, float]]) -> tuple[float, float, float, float] | None:
    """The closest pair of evaluated points whose residuals change sign, or None."""
    pts = sorted(good)
    for (ua, ra), (ub, rb) in itertools.pairwise(pts):
        if ra * rb < 0:
            return ua, ra, ub, rb
    return None


def _illinois(search: _Search, at: Callable[[float], float | None], ua: float, ra: float,
              ub: float, rb: float) -> None:
    """Regula falsi with the Illinois modification inside a sign change (raises _TargetMet)."""
    status = {u: search.status_at(u) for u in (ua, ub)}
    while abs(ub - ua) > 1e-9 * max(1.0, abs(ua)):
        if status[ua] != "ok" and status[ub] != "ok":  # the target lies past a collision
            raise search.fail_status()
        u = (ua * rb - ub * ra) / (rb - ra)
        r = at(u)
        if r is None:
            raise TargetError("no usable output inside the bracket; " + search.seen())
        status[u] = str(search.history[-1][1].get("status"))
        if r * rb < 0:
            ua, ra = ub, rb
        else:
            ra *= 0.5
        ub, rb = u, r
    if search.history[-1][1].get("status") != "ok":
        raise search.fail_status()
    raise TargetError("the output jumps across the target (no continuous solution): "
                      + search.seen())


def _unreachable(search: _Search, unknown: Unknown) -> str:
    outputs = [(f[unknown.path], finite_float(r.get(search.keys[0]))) for f, r in search.history]
    outputs = [(x, y) for x, y in outputs if y is not None]
    lo = min(outputs, key=lambda p: p[1])
    hi = max(outputs, key=lambda p: p[1])
    key = search.keys[0]
    xs = [f[unknown.path] for f, _ in search.history]
    return (f"target {key}={search.values[0]:.5g} {output_unit(key)} not reachable: searched "
            f"{unknown.path} from {min(xs):.5g} to {max(xs):.5g} {unknown.unit} (allowed "
            f"range {unknown.low:.5g} to {unknown.high:.5g}); {key} ranged from {lo[1]:.5g} "
            f"(at {lo[0]:.5g}) to {hi[1]:.5g} (at {hi[0]:.5g}) and the trend points away from "
            "the target or out of the range; " + search.seen())


def _broyden(search: _Search, u: np.ndarray) -> None:
    """Several unknowns: Newton with a difference Jacobian, then Broyden updates."""
    r = search(u)
    if search.met(r):
        return
    if r is None:
        raise TargetError("no usable output at the starting values; " + search.seen())
    steps = np.array([k.max_step() for k in search.unknowns])
    lows = np.array([k.to_u(k.low) for k in search.unknowns])
    highs = np.array([k.to_u(k.high) for k in search.unknowns])
    jac = np.empty((len(u), len(u)))
    for j in range(len(u)):
        h = 0.02 * steps[j]
        du = u.copy()
        du[j] += h if du[j] + h <= highs[j] else -h
        rj = search(du)
        if rj is None:
            raise TargetError("no usable output near the starting values; " + search.seen())
        jac[:, j] = (rj - r) / (du[j] - u[j])
    while True:
        try:
            move = -np.linalg.solve(jac, r)
        except np.linalg.LinAlgError:
            raise TargetError("the outputs do not depend independently on the varied fields; "
                              + search.seen()) from None
        scale = min(1.0, float(np.min(steps / np.maximum(np.abs(move), 1e-300))))
        for _ in range(MAX_HALVINGS + 1):  # a step into a collision or stall is halved
            nxt = np.clip(u + scale * move, lows, highs)
            if np.allclose(nxt, u, rtol=0, atol=1e-12):
                raise TargetError("the search reached the edge of the range: searched "
                                  + "; ".join(k.describe() for k in search.unknowns) + "; "
                                  + search.seen())
            rn = search(nxt)
            if search.met(rn):
                return
            if rn is not None and search.history[-1][1].get("status") == "ok":
                break
            scale *= 0.5
        else:
            raise search.fail_status() if rn is not None else TargetError(
                "no usable output on the way; " + search.seen())
        s, y = nxt - u, rn - r
        jac += np.outer(y - jac @ s, s) / float(s @ s)
        u, r = nxt, rn


class _TargetMet(Exception):  # noqa: N818 (a signal, not an error)
    """The target is met (ends the search)."""


# --- the command line -----------------------------------------------------------------
def add_target_arguments(parser, swept: bool = False) -> None:
    """``--target``, ``--vary`` and ``--target-tolerance`` (shared by every command)."""
    what = ("OUTPUT=VALUE, or in a sweep OUTPUT alone: the swept quantity" if swept
            else "OUTPUT=VALUE")
    parser.add_argument("--target", dest="targets", action="append", default=[],
                        metavar="OUTPUT=VALUE",
                        help=f"operating target {what}, e.g. piston_amplitude=\"14 mm\" "
                        "(any numeric output key of the result; repeatable, one --vary each)")
    parser.add_argument("--vary", dest="vary", action="append", default=[],
                        metavar="FIELD[=LOW..HIGH]",
                        help="engine field solved for the targets, e.g. load.damping; the "
                        f"range searched defaults to the file's value /{SPAN:g} to x{SPAN:g}")
    parser.add_argument("--target-tolerance", type=float, default=DEFAULT_TOLERANCE,
                        metavar="REL", help="relative tolerance of the targets "
                        f"(default {DEFAULT_TOLERANCE:g})")


def problem(target_args: Sequence[str], vary_args: Sequence[str], raw: Mapping
            ) -> tuple[list[Target], list[Unknown], dict[str, float]]:
    """Targets, unknowns and the starting field values from the command line."""
    from ..engine.fields import field_value
    from ..engine.loading import load_engine

    targets = [parse_target(t) for t in target_args]
    pair(targets, list(vary_args))
    engine = load_engine(raw)
    start, unknowns = {}, []
    for text in vary_args:
        path = text.partition("=")[0].strip()
        start[path] = field_value(engine, path)
        unknowns.append(parse_unknown(text, start[path]))
    return targets, unknowns, start


def engine_evaluator(raw: Mapping, overrides: Mapping[str, object],
                     run: Callable[[object, object], tuple[Result, object]]) -> Evaluate:
    """An :data:`Evaluate` from ``run(engine, warm) -> (result, state)`` on the engine
    ``raw`` with ``overrides`` and the solved fields."""
    from ..engine.loading import load_engine

    def evaluate(fields: Mapping[str, float], warm: object) -> tuple[Result, object]:
        return run(load_engine(raw, overrides={**overrides, **fields}), warm)

    return evaluate


def shooting_run(engine, warm) -> tuple[Result, object]:
    """The limit cycle by shooting, warm-started from the last cycle (``limit-cycle``)."""
    from ..limit_cycle.shooting import LimitCycle, find_limit_cycle

    cycle = find_limit_cycle(engine, warm if isinstance(warm, LimitCycle) else None)
    return cycle.to_dict(), cycle


def harmonic_run(options=None) -> Callable[[object, object], tuple[Result, object]]:
    """The periodic state by harmonic balance with ``options`` (a ``HarmonicOptions``),
    warm-started from the last state (``periodic``)."""
    from ..harmonic import PeriodicState, find_periodic_state

    def run(engine, warm) -> tuple[Result, object]:
        state = find_periodic_state(engine, options,
                                    warm if isinstance(warm, PeriodicState) else None)
        return state.to_dict(), state

    return run


def linearized_run(elements: str = "all", coefficients: str = "quadrature", order: int = 7
                   ) -> Callable[[object, object], tuple[Result, object]]:
    """The linearized steady state, warm-started from the last result (``steady``)."""
    from ..linearized.elements import parse_elements
    from ..linearized.solver import machine, solve_machine
    from .methods import LinearizedMethod

    chosen = parse_elements(elements)

    def run(engine, warm) -> tuple[Result, object]:
        m = machine(engine, chosen, coefficients, order)
        data = solve_machine(m, LinearizedMethod.guess(m, warm)).to_dict()
        return data, data

    return run


def solve_from_args(args, run: Callable[[object, object], tuple[Result, object]]
                    ) -> TargetSolution:
    """Solve the command line's targets with ``run(engine, warm)`` (limit-cycle, steady)."""
    from ..engine.loading import apply_overrides, command_overrides, read_engine_file

    overrides = command_overrides(args.overrides, getattr(args, "cells", None))
    raw = apply_overrides(read_engine_file(args.engine)[0], overrides)
    targets, unknowns, start = problem(args.targets, args.vary, raw)
    return solve_targets(engine_evaluator(raw, {}, run), unknowns, targets, start,
                         tolerance=args.target_tolerance)


# --- sweeps -----------------------------------------------------------------------------
def sweep_targets(spec) -> list[Target]:
    """The targets of a sweep spec, the swept one (no value) named by ``spec.param``."""
    return [Target(name, text) for name, text in spec.targets]


def swept_output(targets: Sequence[tuple[str, str | None]], param: str | None
                 ) -> tuple[str, str | None]:
    """``(param, unit)`` of a sweep: the field given, or the output of the target without a
    value (its unit; None for a field, whose unit the schema gives)."""
    from .methods import RESULT_KEYS

    swept = [name for name, text in targets if text is None]
    if not swept:
        if not param:
            raise EngineInputError("--param", None, "name the swept field, or give a "
                                   "--target without a value to sweep that target")
        return param, None
    if param and param != swept[0]:
        raise EngineInputError("--param", param, f"the swept quantity is the target "
                               f"{swept[0]}: omit --param")
    known = [k for k in RESULT_KEYS if k not in ("status", "message")]
    return swept[0], output_unit(Target(swept[0]).key(known))


def check_sweep(spec) -> str:
    """Check the targets of a sweep (clear input errors); the SI unit of the swept values."""
    from ..engine.fields import numeric_field
    from .methods import RESULT_KEYS

    targets = sweep_targets(spec)
    pair(targets, list(spec.vary))
    known = [k for k in RESULT_KEYS if k not in ("status", "message")]
    swept = [t for t in targets if t.text is None]
    if len(swept) > 1:
        raise EngineInputError("--target", [t.output for t in swept],
                               "at most one target without a value (the swept quantity)")
    for t in targets:
        key = t.key(known)
        if t.text is not None:
            t.value(key)
    for text in spec.vary:
        path = text.partition("=")[0].strip()
        if path == spec.param:
            raise EngineInputError("--vary", text, "the swept field cannot also be solved for")
        numeric_field(path, None)
    if swept:
        if spec.param not in (swept[0].output, swept[0].key(known)):
            raise EngineInputError("--param", spec.param, f"a sweep of the target "
                                   f"{swept[0].output} sweeps its value: omit --param")
        return output_unit(swept[0].key(known))
    return numeric_field(spec.param, spec.values[0]).unit or "dimensionless"


def solve_point(spec, index: int, point, evaluator, warm: Mapping | None
                ) -> tuple[Result, object]:
    """One sweep point with targets: the method's result with the fields solved, the
    solved fields (JSON text) under ``solved``, and the warm start of the next point."""
    import json

    from ..engine.loading import apply_overrides
    from .methods import PointInput
    from .sweep import _raw

    raw = apply_overrides(_raw(spec.engine), point.overrides)
    targets, unknowns, start = problem([_arg(t) for t in sweep_targets(spec)], spec.vary, raw)
    if warm and warm.get("solved"):
        start.update(json.loads(str(warm["solved"])))  # the previous point's solution
    values = None
    if spec.swept_target:
        from .methods import RESULT_KEYS

        keys = [k for k in RESULT_KEYS if k not in ("status", "message")]
        values = [spec.values[index] if t.text is None else t.value(t.key(keys))
                  for t in targets]

    def run(engine, previous) -> tuple[Result, object]:
        p = PointInput(engine, point.source, point.overrides, point.elements, point.physics)
        data = dict(evaluator.evaluate(p, previous))
        return data, {**data, "state": data.pop("state", None)}

    try:
        solution = solve_targets(engine_evaluator(raw, {}, run), unknowns, targets, start,
                                 tolerance=DEFAULT_TOLERANCE, warm=warm, values=values)
    except TargetError as exc:
        status = next((s for s in ("collision", "stall") if str(exc).startswith(s)),
                      "unreachable" if "not reachable" in str(exc) else "not_converged")
        return {"status": status, "message": str(exc)}, None
    result = dict(solution.result)
    result["solved"] = json.dumps(solution.fields)
    state = solution.state.get("state") if isinstance(solution.state, Mapping) else None
    return result, state


def _arg(t: Target) -> str:
    return t.output if t.text is None else f"{t.output}={t.text}"

"""Pseudo-arclength continuation of harmonic-balance solutions in a parameter ``p``.

The branch ``R(u, p) = 0`` of the equations ``problem(p)`` is followed as a curve
``y(s) = (u, p)`` in arclength ``s``, in the scaled coordinates
``y = (u / (unit sqrt(n)), p / p_scale)`` (so that the ``n`` unknowns together and the
parameter weigh alike). From a point ``y_k`` with unit tangent ``t_k``::

    predictor:  y = y_k + h t_k
    corrector:  R(y) = 0,  t_k . (y - y_k) = h          (Newton on the bordered system)
    tangent:    [dR/dy; t_k^T] t_k+1 = [0; 1],  normalised

``dR/dp`` by central differences of ``problem(p)``. The bordered Jacobian stays regular
at a turning point of ``p`` (a fold), where ``dR/du`` alone is singular, so the branch
passes it. The orientation ``t_k . t_k+1 > 0`` makes the tangent's parameter component
``t_p`` change sign exactly where ``det dR/du`` does (the determinant of the bordered
matrix keeps its sign): a fold lies between two points with opposite ``t_p``, and is
located as the root of ``t_p(s)`` by the secant method (regula falsi) along the arc. A
terminal event (a scalar function of the solution changing sign, or vanishing from
then on) ends the branch at the edge of the side it started on, by bisection.
Step control: the step grows by 1.5 after a corrector of at most three iterations and
is halved after a failed one, down to ``min_step``. Method: docs/harmonic.md.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np
import scipy.sparse

from ..errors import EngineInputError
from .core import HarmonicBalance, factor

Problem = Callable[[float], HarmonicBalance]


@dataclass(frozen=True)
class ArcOptions:
    """Step control of the continuation (steps in the scaled arclength)."""

    step: float = 0.05
    min_step: float = 1e-5
    max_step: float = 0.5
    max_points: int = 400
    tolerance: float = 1e-9
    max_iterations: int = 8
    fd_step: float = 1e-6

    def __post_init__(self) -> None:
        for name in ("step", "min_step", "max_step", "tolerance", "fd_step"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and math.isfinite(value) and value > 0.0):
                raise EngineInputError(f"arc.{name}", value, "a finite number > 0")
        if not self.min_step <= self.step <= self.max_step:
            raise EngineInputError("arc.step", self.step, f"between min_step "
                                   f"{self.min_step:g} and max_step {self.max_step:g}")
        for name in ("max_points", "max_iterations"):
            value = getattr(self, name)
            if not (isinstance(value, int) and not isinstance(value, bool) and value >= 1):
                raise EngineInputError(f"arc.{name}", value, "an integer >= 1")


@dataclass
class ArcPoint:
    """A point of the branch: unknowns ``u`` of ``problem(parameter)``, the arclength ``s``
    and the scaled tangent; ``kind``: ``fold`` (a turning point of the parameter),
    ``event`` (the root of the terminal event function) or empty."""

    parameter: float
    u: np.ndarray
    s: float
    tangent: np.ndarray
    kind: str = ""

    @property
    def fold(self) -> bool:
        return self.kind == "fold"


@dataclass
class Arc:
    """The branch traced: its points in arc order, the folds among them, and why it ended
    (``status``: ``left_range``, ``event``, ``stopped``, ``step_too_small``,
    ``max_points``)."""

    points: list[ArcPoint]
    status: str
    message: str

    @property
    def folds(self) -> list[ArcPoint]:
        return [p for p in self.points if p.fold]


class Branch:
    """The scaled augmented equations ``R(y) = 0`` of ``problem`` around a start."""

    def __init__(self, problem: Problem, u0: np.ndarray, p0: float, p_scale: float,
                 opt: ArcOptions):
        self.problem, self.opt = problem, opt
        hb = problem(p0)
        self.unit = np.ones(hb.unknowns)
        if hb.autonomous:
            self.unit[-1] = max(abs(float(u0[-1])), 1e-3)
        self.unit *= math.sqrt(hb.unknowns)
        self.p_scale = p_scale

    def y(self, u: np.ndarray, p: float) -> np.ndarray:
        return np.append(u / self.unit, p / self.p_scale)

    def split(self, y: np.ndarray) -> tuple[np.ndarray, float]:
        return y[:-1] * self.unit, float(y[-1] * self.p_scale)

    def residual(self, y: np.ndarray) -> np.ndarray:
        u, p = self.split(y)
        return self.problem(p).residual(u)

    def jacobian(self, y: np.ndarray) -> scipy.sparse.csc_matrix:
        """``dR/dy`` (``n x (n + 1)``): the problem's sparse Jacobian and the parameter
        column by central differences."""
        u, p = self.split(y)
        h = self.opt.fd_step * max(abs(p), self.p_scale)
        column = (self.problem(p + h).residual(u) - self.problem(p - h).residual(u)) / (2 * h)
        ju = self.problem(p).jacobian(u) @ scipy.sparse.diags(self.unit)
        return scipy.sparse.hstack((ju, scipy.sparse.csc_matrix(column[:, None]
                                                                * self.p_scale))).tocsc()

    def tangent(self, y: np.ndarray, previous: np.ndarray) -> np.ndarray:
        """Unit tangent at ``y`` oriented along ``previous``."""
        rhs = np.zeros(y.size)
        rhs[-1] = 1.0
        t = factor(_bordered(self.jacobian(y), previous))(rhs)
        return t / np.linalg.norm(t)

    def correct(self, y0: np.ndarray, t0: np.ndarray, h: float) -> tuple[np.ndarray, int] | None:
        """Newton on ``R(y) = 0, t0 . (y - y0) = h`` from ``y0 + h t0``: ``(y, iterations)``
        or None if it fails to converge."""
        y = y0 + h * t0
        for it in range(self.opt.max_iterations + 1):
            r = self.residual(y)
            if not np.all(np.isfinite(r)):
                return None
            if np.max(np.abs(r)) < self.opt.tolerance:
                return y, it
            if it == self.opt.max_iterations:
                return None
            try:
                solve = factor(_bordered(self.jacobian(y), t0))
            except (np.linalg.LinAlgError, ValueError):
                return None
            y = y + solve(-np.append(r, t0 @ (y - y0) - h))
        return None


def _bordered(jac: scipy.sparse.spmatrix, row: np.ndarray) -> scipy.sparse.csc_matrix:
    return scipy.sparse.vstack((jac, scipy.sparse.csr_matrix(row[None, :]))).tocsc()


def trace(problem: Problem, u0: np.ndarray, p0: float, p_range: tuple[float, float],
          direction: float, options: ArcOptions | None = None,
          stop: Callable[[np.ndarray, float], str | None] | None = None,
          event: Callable[[np.ndarray, float], float] | None = None) -> Arc:
    """The branch through the solution ``u0`` of ``problem(p0)``, followed with ``p``
    first moving in the sign of ``direction`` until ``p`` leaves ``p_range`` (its first
    point outside is kept), ``stop(u, p)`` returns a reason, the terminal ``event(u, p)``
    changes sign (the branch then ends at its root, status ``event``), or the step control
    gives up. Folds are located on the way (:func:`locate`) and inserted as points."""
    opt = options or ArcOptions()
    lo, hi = min(p_range), max(p_range)
    p_scale = max(abs(hi - lo), 1e-300)
    br = Branch(problem, np.asarray(u0, dtype=float), p0, p_scale, opt)
    y = br.y(np.asarray(u0, dtype=float), p0)
    seed = np.zeros(y.size)
    seed[-1] = math.copysign(1.0, direction)
    t = br.tangent(y, seed)
    if t[-1] * direction < 0.0:
        t = -t
    points = [ArcPoint(p0, np.asarray(u0, dtype=float), 0.0, t)]
    h = opt.step

    while len(points) < opt.max_points:
        last = points[-1]
        y_last = br.y(last.u, last.parameter)
        found = br.correct(y_last, last.tangent, h)
        if found is None:
            h *= 0.5
            if h < opt.min_step:
                return Arc(points, "step_too_small", f"the corrector fails with steps below "
                           f"{opt.min_step:g} after {br.split(y_last)[1]:.6g}")
            continue
        y_new, iterations = found
        t_new = br.tangent(y_new, last.tangent)
        u, p = br.split(y_new)
        special, ended = _special_points(br, last, h, t_new, (u, p), event)
        points += special
        if ended:
            return Arc(points, "event", "the event function changes sign")
        points.append(ArcPoint(p, u, last.s + h, t_new))
        if not lo <= p <= hi:
            return Arc(points, "left_range", f"the parameter left [{lo:.6g}, {hi:.6g}]")
        reason = stop(u, p) if stop is not None else None
        if reason:
            return Arc(points, "stopped", reason)
        h = min(opt.max_step, 1.5 * h) if iterations <= 3 else h
    return Arc(points, "max_points", f"{opt.max_points} points on the branch")


def _special_points(br: Branch, last: ArcPoint, h: float, t_new: np.ndarray,
                    new: tuple[np.ndarray, float],
                    event: Callable[[np.ndarray, float], float] | None
                    ) -> tuple[list[ArcPoint], bool]:
    """The fold and the event point within the step of arclength ``h`` from ``last`` to
    ``new`` (unknowns, parameter; tangent ``t_new``), in arc order, and whether the event
    ends the branch there."""
    fold = None
    if t_new[-1] * last.tangent[-1] < 0.0:
        fold = replace(locate(br, last, h, _parameter_rate, last.tangent[-1], t_new[-1]),
                       kind="fold")
    g0 = event(last.u, last.parameter) if event is not None else 0.0
    if event is None or event(*new) * g0 >= 0.0:
        return ([fold] if fold is not None else []), False

    def before_event(y: np.ndarray) -> bool:
        return event(*br.split(y)) * g0 > 1e-9 * g0 * g0

    edge = replace(locate_edge(br, last, h, before_event), kind="event")
    return ([fold, edge] if fold is not None and fold.s < edge.s else [edge]), True


def _parameter_rate(_y: np.ndarray, t: np.ndarray) -> float:
    """``t_p``: zero at a turning point of the parameter (a fold)."""
    return float(t[-1])


def locate(br: Branch, before: ArcPoint, h: float,
           g: Callable[[np.ndarray, np.ndarray], float], g_before: float, g_after: float,
           iterations: int = 30) -> ArcPoint:
    """The root of ``g(y, tangent)`` between ``before`` (where it is ``g_before``) and the
    point at arclength ``h`` from it (``g_after``): regula falsi (Illinois) on the
    corrector from ``before``, to ``|g| < 1e-10`` (or the midpoint if no corrector inside
    converges)."""
    y0 = br.y(before.u, before.parameter)
    a, fa, b, fb = 0.0, g_before, h, g_after
    best = None
    side = 0
    for _ in range(iterations):
        s = b - fb * (b - a) / (fb - fa)
        found = br.correct(y0, before.tangent, s)
        if found is None:
            s = 0.5 * (a + b)
            found = br.correct(y0, before.tangent, s)
            if found is None:
                break
        y = found[0]
        t = br.tangent(y, before.tangent)
        value = g(y, t)
        best = (y, t, s)
        if abs(value) < 1e-10 or abs(b - a) < 1e-14:
            break
        if value * fa > 0.0:
            a, fa = s, value
            if side == 1:
                fb *= 0.5
            side = 1
        else:
            b, fb = s, value
            if side == -1:
                fa *= 0.5
            side = -1
    if best is None:
        u, p = br.split(y0 + 0.5 * h * before.tangent)
        return ArcPoint(p, u, before.s + 0.5 * h, before.tangent)
    y, t, s = best
    u, p = br.split(y)
    return ArcPoint(p, u, before.s + s, t)


def locate_edge(br: Branch, before: ArcPoint, h: float, inside: Callable[[np.ndarray], bool],
                iterations: int = 48) -> ArcPoint:
    """The last point of the arc from ``before`` (where ``inside`` holds) before arclength
    ``h`` (where it does not), by bisection in arclength to ``h / 2^iterations`` (``before``
    if none is found). Used for an event that ends a branch: where the event function
    changes sign, or vanishes from then on (a branch point with another branch, e.g. the
    cycle meeting the rest state at a Hopf point, where the corrector's matrix is
    singular), the root is no isolated point, so it is not sought."""
    y0 = br.y(before.u, before.parameter)
    a, b, best = 0.0, h, None
    for _ in range(iterations):
        s = 0.5 * (a + b)
        found = br.correct(y0, before.tangent, s)
        if found is not None and inside(found[0]):
            a, best = s, found[0]
        else:
            b = s
    if best is None:
        return before
    u, p = br.split(best)
    return ArcPoint(p, u, before.s + a, br.tangent(best, before.tangent))


def crossings(points: list[ArcPoint], values: np.ndarray) -> list[tuple[int, float]]:
    """``(index, value)`` for every value of ``values`` that the parameter passes between
    points ``index`` and ``index + 1`` of the arc (the start's own value at index 0), in
    arc order."""
    out = []
    for i in range(len(points) - 1):
        a, b = points[i].parameter, points[i + 1].parameter
        lo, hi = min(a, b), max(a, b)
        inside = values[(values >= lo) & (values <= hi)]
        if i > 0:
            inside = inside[inside != a]  # counted with the pair before
        out += [(i, float(v)) for v in sorted(inside, key=lambda v: abs(v - a))]
    return out


def interpolate(points: list[ArcPoint], index: int, value: float) -> np.ndarray:
    """The unknowns linearly interpolated in the parameter between two arc points."""
    a, b = points[index], points[index + 1]
    w = 0.0 if b.parameter == a.parameter else (value - a.parameter) / (b.parameter
                                                                       - a.parameter)
    return a.u + w * (b.u - a.u)

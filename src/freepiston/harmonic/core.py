"""Alternating frequency-time (AFT) harmonic balance for ``dz/dt = f(t, z)``.

A periodic solution of angular frequency ``w`` is sought as a truncated Fourier series
in the phase ``theta = w t``::

    z(theta) = c_0 + sum_{k=1..N} (a_k cos k theta + b_k sin k theta).

The coefficients of every state form the ``(2N + 1, n)`` matrix ``C`` (rows ``c_0,
a_1, b_1, a_2, b_2, ...``). The residual is the Galerkin projection of the ODE's defect
onto the retained harmonics, with the right-hand side evaluated in the time domain::

    R(C, w) = D C - P f(theta_j / w, E C) / w,

``E`` (``M x (2N + 1)``) the synthesis at ``M`` equally spaced phases ``theta_j``, ``P``
its exact inverse on the retained harmonics (the truncated discrete Fourier transform),
``D`` the derivative ``d/dtheta`` on the coefficients. With ``M >= 2N + 1`` samples the
projection is exact for a right-hand side whose content stops at harmonic ``M - N - 1``;
sampling more (``M = 4N`` by default) keeps what the kinks of a non-smooth right-hand
side put into the high harmonics from aliasing onto the retained ones.

The Jacobian is exact in the time-domain Jacobians ``G_j = df/dz(theta_j)``: the block
of states ``(i, l)`` is ``delta_il D - P diag(G_j[i, l]) E / w``, assembled only for
the pairs ``(i, l)`` that couple. An autonomous system has ``w`` as an unknown and one
phase condition (a chosen sine coefficient held at zero); linear constraints (e.g. a
conserved total) replace the rows they make redundant. Newton with backtracking solves
the square system. Method and choices: ``docs/harmonic.md``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np
import scipy.sparse
import scipy.sparse.linalg


class PeriodicSystem(Protocol):
    """An ODE ``dz/dt = f(t, z)`` of ``size`` states, evaluated at many samples at once."""

    size: int

    def rhs(self, t: np.ndarray, z: np.ndarray) -> np.ndarray:
        """``f`` at times ``t`` (``M``) and states ``z`` (``M x n``): ``M x n``."""

    def jacobian(self, t: np.ndarray, z: np.ndarray) -> np.ndarray:
        """``df/dz`` at each sample: ``M x n x n``."""


@dataclass(frozen=True)
class FourierBasis:
    """Synthesis, analysis and derivative matrices of ``N`` harmonics at ``M`` phases."""

    harmonics: int
    samples: int

    def __post_init__(self) -> None:
        if self.harmonics < 1 or self.samples < 2 * self.harmonics + 1:
            raise ValueError(f"need N >= 1 harmonics and M >= 2N + 1 samples, got "
                             f"N = {self.harmonics}, M = {self.samples}")

    @property
    def size(self) -> int:
        """``2N + 1`` coefficients per state."""
        return 2 * self.harmonics + 1

    @property
    def theta(self) -> np.ndarray:
        return 2.0 * math.pi * np.arange(self.samples) / self.samples

    def synthesis(self, theta: np.ndarray | None = None) -> np.ndarray:
        """``E``: the values at phases ``theta`` (default: the ``M`` samples) of each basis
        function ``1, cos theta, sin theta, cos 2 theta, ...``."""
        th = self.theta if theta is None else np.asarray(theta, dtype=float)
        k = np.arange(1, self.harmonics + 1)
        e = np.empty((th.size, self.size))
        e[:, 0] = 1.0
        e[:, 1::2] = np.cos(np.outer(th, k))
        e[:, 2::2] = np.sin(np.outer(th, k))
        return e

    def analysis(self) -> np.ndarray:
        """``P`` with ``P E = I``: the coefficients of the samples' retained harmonics."""
        weights = np.full(self.size, 2.0 / self.samples)
        weights[0] = 1.0 / self.samples
        return self.synthesis().T * weights[:, None]

    def derivative(self) -> np.ndarray:
        """``D``: coefficients of ``dz/dtheta`` from those of ``z``."""
        d = np.zeros((self.size, self.size))
        for k in range(1, self.harmonics + 1):
            a, b = 2 * k - 1, 2 * k
            d[a, b] = k  # d/dtheta (b sin k theta) = k b cos k theta
            d[b, a] = -k
        return d

    def fit(self, theta: np.ndarray, values: np.ndarray) -> np.ndarray:
        """Least-squares coefficients (``2N + 1 x n``) of ``values`` sampled at any phases."""
        return np.linalg.lstsq(self.synthesis(theta), values, rcond=None)[0]

    def amplitudes(self, coefficients: np.ndarray) -> np.ndarray:
        """``|c_k|`` of harmonics ``0..N`` (``N + 1`` rows; row 0: the mean, signed)."""
        c = np.asarray(coefficients)
        return np.vstack((c[:1], np.hypot(c[1::2], c[2::2])))

    def phases(self, coefficients: np.ndarray) -> np.ndarray:
        """Phase ``phi_k`` (rad) of each harmonic as ``|c_k| cos(k theta - phi_k)``."""
        c = np.asarray(coefficients)
        return np.arctan2(c[2::2], c[1::2])


@dataclass(frozen=True)
class Constraint:
    """``sum_l weights[l] * c_0[l] = value`` on the mean coefficients; it replaces the
    mean row of state ``replaces`` (a row that the constraint makes redundant, such as
    one of the mass balances whose sum is identically zero, or the mean row of a state of
    zero derivative that the constraint determines). The row is divided by ``scale``
    (None: ``|value|``, a relative residual)."""

    weights: np.ndarray
    value: float
    replaces: int
    scale: float | None = None

    @property
    def norm(self) -> float:
        return self.scale if self.scale is not None else max(abs(self.value), 1e-300)


@dataclass
class Solution:
    """The outcome of :func:`solve`: coefficients ``C`` (``2N + 1 x n``), the angular
    frequency ``omega`` (rad/s), Newton's ``iterations`` and the final ``residual``
    (largest coefficient of the defect). ``status``: ``ok`` or ``not_converged``."""

    status: str
    message: str
    coefficients: np.ndarray
    omega: float
    iterations: int = 0
    residual: float = math.nan
    history: list[float] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return self.status == "ok"


class HarmonicBalance:
    """The harmonic-balance equations of ``system`` on ``basis``.

    ``omega``: the given angular frequency of a forced system, or None for an
    autonomous one (then ``phase`` names the state whose first sine coefficient is held
    at zero, and ``omega`` is an unknown). ``constraints``: see :class:`Constraint`.
    """

    def __init__(self, system: PeriodicSystem, basis: FourierBasis, omega: float | None = None,
                 phase: int | None = None, constraints: Sequence[Constraint] = ()):
        if (omega is None) == (phase is None):
            raise ValueError("give either the frequency (forced) or the phase state "
                             "(autonomous)")
        self.system, self.basis = system, basis
        self.omega_fixed, self.phase = omega, phase
        self.constraints = tuple(constraints)
        self.n, self.k = system.size, basis.size
        self.e, self.p, self.d = basis.synthesis(), basis.analysis(), basis.derivative()
        self.evaluations = 0

    @property
    def autonomous(self) -> bool:
        return self.omega_fixed is None

    @property
    def unknowns(self) -> int:
        return self.n * self.k + (1 if self.autonomous else 0)

    # unknown vector <-> (C, omega): state-major, the 2N + 1 coefficients of a state together
    def pack(self, c: np.ndarray, omega: float) -> np.ndarray:
        u = c.T.ravel()
        return np.append(u, omega) if self.autonomous else u

    def unpack(self, u: np.ndarray) -> tuple[np.ndarray, float]:
        c = u[: self.n * self.k].reshape(self.n, self.k).T
        return c, (float(u[-1]) if self.autonomous else float(self.omega_fixed))

    def times(self, omega: float) -> np.ndarray:
        return self.basis.theta / omega

    def samples(self, c: np.ndarray, omega: float) -> tuple[np.ndarray, np.ndarray]:
        """``(z, f)`` at the ``M`` sample phases."""
        z = self.e @ c
        self.evaluations += self.basis.samples
        return z, self.system.rhs(self.times(omega), z)

    def defect(self, c: np.ndarray, omega: float) -> tuple[np.ndarray, np.ndarray]:
        """``(D C - P f / omega, P f)``: the residual of the ODE in every harmonic."""
        _, f = self.samples(c, omega)
        pf = self.p @ f
        return self.d @ c - pf / omega, pf

    def residual(self, u: np.ndarray) -> np.ndarray:
        c, omega = self.unpack(u)
        if not (omega > 0.0):
            return np.full(self.unknowns, np.inf)
        r, _ = self.defect(c, omega)
        out = r.T.copy()  # state-major rows, like the unknowns
        for con in self.constraints:
            out[con.replaces, 0] = (con.weights @ c[0] - con.value) / con.norm
        out = out.ravel()
        if self.autonomous:
            out = np.append(out, c[2, self.phase])
        return out if np.all(np.isfinite(out)) else np.full(self.unknowns, np.inf)

    def coupling(self, c: np.ndarray, omega: float
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(i, l, blocks)``: the state pairs that couple anywhere on the orbit and their
        ``K x K`` blocks ``-P diag(G[:, i, l]) E / omega`` of the harmonic Jacobian."""
        g = self.system.jacobian(self.times(omega), self.e @ c)
        self.evaluations += self.basis.samples * (2 * self.n + 1)
        rows, cols = np.nonzero(np.any(g != 0.0, axis=0))
        blocks = (self.p[None, :, :] * g[:, rows, cols].T[:, None, :]) @ self.e
        return rows, cols, -blocks / omega

    def harmonic_jacobian(self, c: np.ndarray, omega: float) -> np.ndarray:
        """``dR/dC`` (``nK x nK``, state-major, dense) of the defect, before any row is
        replaced: ``delta_il D - P diag(G[:, i, l]) E / omega``. Its negative is Hill's
        matrix."""
        rows, cols, blocks = self.coupling(c, omega)
        a = np.zeros((self.n, self.k, self.n, self.k))
        a[rows, :, cols, :] = blocks
        idx = np.arange(self.n)
        a[idx, :, idx, :] += self.d
        return a.reshape(self.n * self.k, self.n * self.k)

    def jacobian(self, u: np.ndarray) -> scipy.sparse.csc_matrix:
        """``dR/du`` of :meth:`residual` (constraint and phase rows, frequency column), sparse:
        only the coupled blocks and the derivative's diagonal blocks are stored."""
        c, omega = self.unpack(u)
        k, size = self.k, self.unknowns
        rows, cols, blocks = self.coupling(c, omega)
        kk = np.arange(k)
        r = [np.broadcast_to(rows[:, None, None] * k + kk[None, :, None], blocks.shape).ravel()]
        q = [np.broadcast_to(cols[:, None, None] * k + kk[None, None, :], blocks.shape).ravel()]
        v = [blocks.ravel()]
        dr, dc = np.nonzero(self.d)
        states = np.arange(self.n)[:, None] * k
        r.append((states + dr).ravel())
        q.append((states + dc).ravel())
        v.append(np.tile(self.d[dr, dc], self.n))
        if self.autonomous:
            _, pf = self.defect(c, omega)
            r += [np.arange(self.n * k), np.array([size - 1])]
            q += [np.full(self.n * k, size - 1), np.array([self.phase * k + 2])]
            v += [(pf / omega**2).T.ravel(), np.array([1.0])]
        r, q, v = np.concatenate(r), np.concatenate(q), np.concatenate(v)
        replaced = np.array([con.replaces * k for con in self.constraints], dtype=np.int64)
        keep = ~np.isin(r, replaced)
        r, q, v = [r[keep]], [q[keep]], [v[keep]]
        for con, row in zip(self.constraints, replaced, strict=True):
            nz = np.flatnonzero(con.weights)
            r.append(np.full(nz.size, row))
            q.append(nz * k)
            v.append(con.weights[nz] / con.norm)
        return scipy.sparse.csc_matrix((np.concatenate(v), (np.concatenate(r),
                                        np.concatenate(q))), shape=(size, size))


ORDERING = "COLAMD"  # SuperLU's column ordering of the Newton matrix (see factor)


def factor(a: scipy.sparse.spmatrix):
    """LU factors (SuperLU, COLAMD column ordering) of the sparse ``a`` as a ``solve(b)``
    function. Raises ``LinAlgError`` if ``a`` is singular. (COLAMD leaves 0.6 times the
    fill of the minimum-degree ordering of ``A^T + A`` on re1000's 8/32/8 grid and factors
    twice as fast, 1.1 times on 1/4/1: ``docs/harmonic.md``, section 6.)"""
    try:
        return scipy.sparse.linalg.splu(scipy.sparse.csc_matrix(a), permc_spec=ORDERING).solve
    except RuntimeError as exc:  # SuperLU: "Factor is exactly singular"
        raise np.linalg.LinAlgError(str(exc)) from exc


def _line_search(problem: HarmonicBalance, u: np.ndarray, step: np.ndarray, merit: float,
                 halvings: int) -> tuple[float, np.ndarray] | None:
    """``(lambda, residual)`` of the first ``u + lambda step`` (``lambda = 1, 1/2, ...``)
    that lowers the Euclidean norm of the residual (Armijo), or None. (The Newton step is
    a descent direction of that norm; the largest residual, which decides convergence,
    may rise for a step or two on the way in.)"""
    lam = 1.0
    for _ in range(halvings + 1):
        r = problem.residual(u + lam * step)
        if np.linalg.norm(r) < (1.0 - 1e-4 * lam) * merit:
            return lam, r
        lam *= 0.5
    return None


def solve(problem: HarmonicBalance, c0: np.ndarray, omega0: float, tolerance: float = 1e-9,
          max_iterations: int = 30, stagnation: int = 10, scale_floor: float = 1e-3) -> Solution:
    """Damped Newton on the harmonic-balance equations from ``(c0, omega0)``.

    The Jacobian's sparse LU factors are kept (chord steps) while each step halves the
    largest residual, and refreshed otherwise. A step is halved until the Euclidean norm
    of the residual falls (Armijo, at most 10 halvings; none on stale factors, which
    are refreshed instead); convergence is decided on the largest residual. A fresh step
    that cannot be reduced (converged if the step itself is below ``tolerance``: the
    residual is then at its round-off floor), or ``stagnation`` steps that together cut the largest
    residual by less than half (a start outside Newton's basin), end the iteration as
    ``not_converged``. The frequency unknown is scaled by its start value.
    """
    u = problem.pack(np.asarray(c0, dtype=float), float(omega0))
    unit = np.ones_like(u)
    if problem.autonomous:
        unit[-1] = max(abs(omega0), scale_floor)
    r = problem.residual(u)
    norm = float(np.max(np.abs(r)))
    history, lu, fresh = [norm], None, False

    def stop(status: str, message: str, it: int) -> Solution:
        c, omega = problem.unpack(u)
        return Solution(status, message, c, omega, it, norm, history)

    for it in range(max_iterations + 1):
        if norm < tolerance:
            return stop("ok", "converged", it)
        if it == max_iterations or not math.isfinite(norm):
            break
        if lu is None:
            try:
                lu, fresh = factor(problem.jacobian(u) @ scipy.sparse.diags(unit)), True
            except (np.linalg.LinAlgError, ValueError):
                return stop("not_converged", f"singular Jacobian at iteration {it}", it)
        step = -lu(r) * unit
        found = _line_search(problem, u, step, float(np.linalg.norm(r)), 10 if fresh else 0)
        if found is None:
            if fresh and float(np.max(np.abs(step / unit))) < tolerance:
                # the residual is at its round-off floor (a pressure difference over a
                # small inertance) and the solution moves by less than the tolerance
                return stop("ok", f"converged (Newton step below {tolerance:.0e}; residual "
                            f"{norm:.3g} at its round-off floor)", it)
            if fresh:
                return stop("not_converged", f"no descent step at iteration {it} (residual "
                            f"{norm:.3g})", it)
            lu = None
            continue
        lam, r_new = found
        norm_new = float(np.max(np.abs(r_new)))
        if norm_new > 0.5 * norm:
            lu = None
        u, r, norm, fresh = u + lam * step, r_new, norm_new, False
        history.append(norm)
        if len(history) > stagnation and norm > 0.5 * history[-1 - stagnation]:
            return stop("not_converged", f"Newton stagnates at residual {norm:.3g} "
                        f"(iteration {it + 1})", it + 1)
    return stop("not_converged", f"residual {norm:.3g} after {max_iterations} Newton "
                "iterations", max_iterations)


def ladder(harmonics: int, first: int = 3) -> list[int]:
    """Harmonic counts of the continuation in ``N``: ``first`` (or ``harmonics`` if fewer),
    then doubling up to ``harmonics`` (3, 6, 10 for N = 10)."""
    counts = [min(first, harmonics)]
    while counts[-1] < harmonics:
        counts.append(min(harmonics, 2 * counts[-1]))
    return counts


def solve_in_steps(problems: Callable[[int], HarmonicBalance], harmonics: int,
                   c0: np.ndarray, omega0: float, tolerance: float = 1e-9,
                   max_iterations: int = 30, first: int = 3) -> tuple[Solution, int]:
    """Newton at ``first`` harmonics (:func:`ladder`) from ``(c0, omega0)`` (any number of rows:
    truncated or padded with zeros), then at twice as many from each solution up to
    ``harmonics``;
    ``problems(n)`` gives the equations at ``n`` harmonics. The higher harmonics of a
    rough start are its least accurate part: each step adds harmonics to a solution
    that balances the lower ones already, and takes a few iterations. Returns the last
    solution (its ``iterations``: all steps') and the right-hand-side samples taken."""
    c, omega, iterations, evaluations = np.asarray(c0, dtype=float), float(omega0), 0, 0
    for n in ladder(harmonics, first):
        problem = problems(n)
        start = np.zeros((problem.k, problem.n))
        rows = min(c.shape[0], problem.k)
        start[:rows] = c[:rows]
        sol = solve(problem, start, omega, tolerance, max_iterations)
        iterations += sol.iterations
        evaluations += problem.evaluations
        if not sol.ok:
            sol.message += f" (at N = {n})"
            break
        c, omega = sol.coefficients, sol.omega
    sol.iterations = iterations
    return sol, evaluations

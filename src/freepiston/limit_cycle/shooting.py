"""Limit cycles of the free-mode nodal model by shooting on the one-period map.

Unknowns: the active physical states ``x`` at the Poincare section and the period
``T``. Equations (``docs/limit-cycles.md``), in states scaled by their nominal
sizes ``s``:

* periodicity ``(P(x, T) - x) / s = 0``           (m equations),
* phase condition ``v_d / s_vd = 0``              (the section: displacer at rest),
* charge ``(sum_i m_i - M) / M = 0``              (conserved total gas mass).

That is ``m + 2`` equations in ``m + 1`` unknowns, consistent at the solution (the
mass row of the periodicity block is identically zero), solved by damped
Gauss-Newton with a least-squares step. The Jacobian is the exact derivative of the
discrete map (tangent-linear RK4, :mod:`freepiston.nodal.period_map`); at the
converged cycle it is the monodromy matrix used for the Floquet multipliers. The map's
grid has ``N`` equal steps, those at the cycle's switches (flow reversals, tube law)
divided further (:func:`switch_grid`).
"""

from __future__ import annotations

import itertools
import math
import time
from collections.abc import Mapping
from dataclasses import dataclass, field, fields

import numba
import numpy as np

from ..engine.model import Engine
from ..errors import EngineInputError, SolverError
from ._nodal import (
    ADV_COLLISION,
    ADV_CYCLE,
    ADV_TIMEOUT,
    CycleSummary,
    FreeRun,
    NodalSystem,
    build_system,
    json_safe,
)
from ._nodal import summarize_cycle as _summarize
from .floquet import FloquetResult, floquet_multipliers
from .orbit import SUMMARY_KEYS, PeriodicOrbit, collision_message

STATUSES = ("ok", "not_converged", "collision", "stall")
DERIVATIVES = ("tangent", "differences")


def uniform_grid(n_steps: int) -> np.ndarray:
    """``n_steps`` equal RK4 steps: the grid of the map as fractions of the period."""
    return np.linspace(0.0, 1.0, n_steps + 1)


def switch_steps(n_steps: int, switches: np.ndarray, window: float, core: float = 1.0
                 ) -> np.ndarray:
    """Which of ``n_steps`` equal steps overlap a window centred on a switch (at phase
    ``switches[k]``), ``core * window`` long (a fraction of the period)."""
    lo = np.arange(n_steps) / n_steps
    near = np.zeros(n_steps, dtype=bool)
    for p in switches:
        start = (lo - (p - 0.5 * core * window)) % 1.0  # step starts, from the window's
        near |= (start < core * window) | (start > 1.0 - 1.0 / n_steps)
    return near


def switch_grid(n_steps: int, switches: np.ndarray, factor: int, window: float
                ) -> np.ndarray:
    """``n_steps`` equal steps, those near a switch (:func:`switch_steps`) divided into
    ``factor`` equal steps. A split step's local error depends on where the kink falls in
    it, so with equal steps the map is not quite invariant under a shift along the orbit
    (its phase multiplier is 1 only to about 2e-5 on re1000); the divided steps make that
    error small."""
    counts = np.where(switch_steps(n_steps, switches, window), factor, 1)
    first = np.repeat(np.arange(n_steps), counts)
    sub = np.arange(first.size) - np.repeat(np.cumsum(counts) - counts, counts)
    return np.append((first + sub / np.repeat(counts, counts)) / n_steps, 1.0)


def covers(grid: np.ndarray, switches: np.ndarray, window: float) -> bool:
    """True if ``grid`` is divided around each of the ``switches`` (over the middle half
    of its windows, so that switches that moved a little are still covered)."""
    n = base_steps(grid)
    divided = np.histogram(grid[:-1], bins=n, range=(0.0, 1.0))[0] > 1
    return bool(np.all(divided[switch_steps(n, switches, window, core=0.5)]))


def base_steps(grid: np.ndarray) -> int:
    """``N`` of a grid from :func:`switch_grid` (its longest step is ``1/N``)."""
    return round(1.0 / float(np.max(np.diff(grid))))


def switch_phases(system: NodalSystem, grid: np.ndarray, traj: np.ndarray) -> np.ndarray:
    """Phases (fractions of the period) of the flow reversals and of the changes of the tube
    heat-transfer law (Re through Re*) along a recorded map."""
    n = system.model.n_cells
    g = system.period_map.switches(traj)[:, : 2 * n - 1]
    k, j = np.nonzero(np.sign(g[:-1]) != np.sign(g[1:]))
    a, b = g[k, j], g[k + 1, j]
    frac = np.divide(a, a - b, out=np.zeros_like(a), where=a != b)
    return grid[k] + frac * (grid[k + 1] - grid[k])


@dataclass(frozen=True)
class LimitCycleOptions:
    """Settings of the shooting solver (``None``: from the engine file or automatic).

    ``steps_per_period``: equal RK4 steps ``N`` of the map's grid; automatic:
    ``h rho <= step_stability`` with ``rho`` the largest eigenvalue modulus of the
    right-hand-side Jacobian along the cycle (RK4 is stable to ``h rho ~ 2.8`` on the
    imaginary axis). The steps that overlap a window ``switch_window`` long (a fraction
    of the period) centred on a flow reversal or a change of the tube heat-transfer law
    are divided so that ``h rho <= switch_stability`` there (:func:`switch_grid`).
    ``tolerance``: largest scaled residual accepted. ``derivatives``: ``tangent`` (exact
    derivatives of the map, tangent-linear RK4) or ``differences`` (central differences
    of the map); ``fd_step``: the relative step of the directional differences of the
    right-hand side (tangent) or of the map's. ``warmup_cycles``: adaptive free run before the first
    Newton attempt of a cold start (longer until the amplitude changes by less than
    ``warmup_settled`` per cycle). If Newton stagnates (``stagnation_steps`` damped
    steps in a row that cut the residual by less than 20 %: the start is outside
    its basin), the free run goes on for ``retry_cycles`` more cycles and Newton
    starts again, up to ``max_warmup_cycles`` in all.
    ``stall_fraction``: a cycle whose displacer amplitude is below this fraction
    of its stroke limit is reported as a stall (the equilibrium). ``thermal``: the
    nodal thermal model (``normal``; ``isothermal``: the Schmidt limit, no thermal
    states). ``face_temperature``: the nodal face scheme (``limited``, or ``upwind``).
    ``wall_heat_transfer``: the gas spaces' walls (``None``: on, as in the nodal model's
    full physics; docs/physics.md, "Wall heat transfer in the gas spaces").
    """

    heater_cells: int | None = None
    regenerator_cells: int | None = None
    cooler_cells: int | None = None
    steps_per_period: int | None = None
    step_stability: float = 2.0
    switch_stability: float = 0.125
    switch_window: float = 0.001
    tolerance: float = 1e-9
    max_iterations: int = 20
    fd_step: float = 1e-5
    warmup_cycles: int = 20
    max_warmup_cycles: int = 1000
    warmup_settled: float = 2e-3
    retry_cycles: int = 200
    stagnation_steps: int = 3
    stall_fraction: float = 1e-3
    floquet: bool = True
    derivatives: str = "tangent"
    thermal: str = "normal"
    face_temperature: str = "limited"
    wall_heat_transfer: bool | None = None

    def __post_init__(self) -> None:
        for name in ("tolerance", "fd_step", "step_stability", "switch_stability",
                     "switch_window", "stall_fraction"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and math.isfinite(value) and value > 0.0):
                raise EngineInputError(f"limit_cycle.{name}", value, "a finite number > 0")
        for name in ("max_iterations", "warmup_cycles", "max_warmup_cycles", "retry_cycles",
                     "stagnation_steps"):
            value = getattr(self, name)
            if not (isinstance(value, int) and value >= 1):
                raise EngineInputError(f"limit_cycle.{name}", value, "an integer >= 1")
        n = self.steps_per_period
        if n is not None and not (isinstance(n, int) and n >= 16):
            raise EngineInputError("limit_cycle.steps_per_period", n, "an integer >= 16 or None")
        if not self.switch_stability <= self.step_stability or self.switch_window >= 1.0:
            raise EngineInputError("limit_cycle.switch_stability/switch_window",
                                   (self.switch_stability, self.switch_window),
                                   "switch_stability <= step_stability, switch_window < 1")
        if self.derivatives not in DERIVATIVES:
            raise EngineInputError("limit_cycle.derivatives", self.derivatives,
                                   "allowed: " + ", ".join(DERIVATIVES))

    @property
    def cells(self) -> tuple[int | None, int | None, int | None]:
        return self.heater_cells, self.regenerator_cells, self.cooler_cells

    def to_dict(self) -> dict:
        return {f.name: getattr(self, f.name) for f in fields(self)}


@dataclass
class LimitCycle(PeriodicOrbit):
    """A periodic solution of the free-mode nodal model (or why none was found).

    ``state``: full physical state at the section (displacer at rest, top position);
    ``period`` in s. ``multipliers``: every Floquet multiplier, the phase mode and
    the conserved-mass mode first (both 1 in exact arithmetic), then the others by
    decreasing modulus. ``stable``: all non-trivial multipliers inside the unit
    circle. ``summary``: the nodal package's cycle summary (powers, heats, amplitudes)
    of the converged cycle. ``events``: notes added by continuation (``fold``,
    ``stability_lost`` ...). ``derivatives``: scaled ``(dP/dx, T dP/dT)`` of the
    map at the cycle (``dP/dx`` is the monodromy matrix) and ``grid`` (the map's RK4
    grid, fractions of the period), reused by a warm start.
    """

    status: str
    message: str
    period: float = math.nan
    state: np.ndarray | None = None
    multipliers: np.ndarray = field(default_factory=lambda: np.empty(0, complex))
    stable: bool | None = None
    iterations: int = 0
    residual: float = math.nan
    summary: CycleSummary | None = None
    floquet: FloquetResult | None = field(default=None, repr=False)
    steps_per_period: int = 0
    wall_time_s: float = 0.0
    engine: str = ""
    max_abs_displacement: tuple[float, float] = (math.nan, math.nan)
    parameter: float | None = None
    events: list[str] = field(default_factory=list)
    derivatives: tuple[np.ndarray, np.ndarray] | None = field(default=None, repr=False)
    grid: np.ndarray | None = field(default=None, repr=False)
    options: LimitCycleOptions = field(default_factory=LimitCycleOptions, repr=False)

    def to_dict(self) -> dict:
        """JSON-ready figures under the sweep keys (None where undefined)."""
        s = self.summary
        get = (lambda k: getattr(s, k)) if s is not None else (lambda k: None)
        data = {
            "status": self.status,
            "method": "nonlinear_shooting",
            "message": self.message,
            "frequency_hz": self.frequency if s is not None else None,
            **{k: get(k) for k in SUMMARY_KEYS},
            "floquet_max_abs": self.floquet_max_abs,
            "stable": self.stable,
            "multipliers": [[float(m.real), float(m.imag)] for m in self.multipliers],
            "iterations": self.iterations,
            "residual": self.residual,
            "period_s": self.period,
            "steps_per_period": self.steps_per_period,
            "max_abs_piston_m": self.max_abs_displacement[0],
            "max_abs_displacer_m": self.max_abs_displacement[1],
            "events": list(self.events),
            "wall_time_s": self.wall_time_s,
            "settings": self.options.to_dict(),
        }
        if self.parameter is not None:
            data["parameter"] = self.parameter
        return json_safe(data)


# --- the shooting problem --------------------------------------------------------------


class Shooting:
    """Residual, Jacobian and Newton iteration of the shooting equations for one engine."""

    def __init__(self, system: NodalSystem, options: LimitCycleOptions):
        self.sys = system
        self.opt = options
        act = system.active
        self.s = system.scale[act]
        self.m = act.size
        self.k_vd = system.position(system.i_vd)
        self.y_base = np.zeros(system.y_initial.shape[0])
        self.y_base[: system.n_physical] = system.y_initial[: system.n_physical]
        self.y_base[act] = 0.0
        self.grid = uniform_grid(options.steps_per_period or 1)
        self.map = system.period_map
        self._empty = np.empty((0, self.y_base.shape[0]))
        self.map_calls = 0
        self.jacobians = 0

    @property
    def n_steps(self) -> int:
        return self.grid.size - 1

    # full state <-> active states
    def full(self, x: np.ndarray) -> np.ndarray:
        y = self.y_base.copy()
        y[self.sys.active] = x
        return y

    def run(self, x: np.ndarray, period: float, record: bool = False):
        """``(ok, end state, trajectory or None)`` of one period."""
        y_end = np.empty_like(self.y_base)
        traj = np.empty((self.grid.size, self.y_base.shape[0])) if record else self._empty
        ok = self.map.end(self.full(x), period, self.grid, y_end, traj)
        self.map_calls += 1
        return bool(ok), y_end, (traj if record else None)

    def residual(self, x: np.ndarray, period: float) -> np.ndarray:
        ok, y_end, _ = self.run(x, period)
        if not ok or not np.all(np.isfinite(y_end)):
            return np.full(self.m + 2, np.inf)
        mass = self.sys.charge_mass
        r = np.empty(self.m + 2)
        r[: self.m] = (y_end[self.sys.active] - x) / self.s
        r[self.m] = x[self.k_vd] / self.s[self.k_vd]
        r[self.m + 1] = (np.sum(x[self.sys.mass]) - mass) / mass
        return r

    def map_derivatives(self, x: np.ndarray, period: float) -> tuple[np.ndarray, np.ndarray]:
        """Scaled ``dP/dx`` (m x m) and ``T dP/dT`` (m) of the active states."""
        self.jacobians += 1
        if self.opt.derivatives == "tangent":
            jac, _, ok = self.map.tangent(self.y_base, self.sys.active, x, period, self.grid,
                                          self.sys.scale, self.opt.fd_step,
                                          numba.get_num_threads())
        else:
            steps = np.append(self.opt.fd_step * self.s, self.opt.fd_step * period)
            jac, ok = self.map.differences(self.y_base, self.sys.active, x, period, self.grid,
                                           steps)
            self.map_calls += 2 * (self.m + 1)
        if not ok or not np.all(np.isfinite(jac)):
            raise SolverError("nonfinite", "a perturbed period integration failed")
        rows = jac[self.sys.active]
        dx = rows[:, : self.m] * self.s[None, :] / self.s[:, None]
        dt = rows[:, self.m] * period / self.s
        return dx, dt

    def jacobian(self, dx: np.ndarray, dt: np.ndarray) -> np.ndarray:
        a = np.zeros((self.m + 2, self.m + 1))
        a[: self.m, : self.m] = dx - np.eye(self.m)
        a[: self.m, self.m] = dt
        a[self.m, self.k_vd] = 1.0
        a[self.m + 1, self.sys.mass] = self.s[self.sys.mass] / self.sys.charge_mass
        return a

    def spectral_radius(self, y: np.ndarray) -> float:
        """Largest |eigenvalue| of the right-hand-side Jacobian at a full state (central FD)."""
        values = np.linalg.eigvals(self.sys.jacobian(y, 1e-7))
        return float(np.max(np.abs(values))) if np.all(np.isfinite(values)) else math.inf

    def stiffness_steps(self, period: float, states: list[np.ndarray]) -> int:
        """Equal RK4 steps for ``h rho <= step_stability`` at the given full states."""
        rho = max(self.spectral_radius(y) for y in states)
        return max(400, 50 * math.ceil(period * rho / self.opt.step_stability / 50))

    def choose_grid(self, x: np.ndarray, period: float, previous: np.ndarray | None = None
                    ) -> np.ndarray:
        """The map's grid: ``N`` equal steps from the stiffness along a pass over the cycle
        (or ``steps_per_period``), those near its switches divided
        (:func:`switch_grid`). A neighbour's grid (``previous``) is kept if it covers
        the switches and its ``N`` is within 25 %: the branch then has one map."""
        n = self.opt.steps_per_period
        self.grid = uniform_grid(n or self.stiffness_steps(period, [self.full(x)]))
        ok, _, traj = self.run(x, period, record=True)
        if not ok:
            return self.grid
        if not n:
            picks = np.linspace(0, self.n_steps, 13).astype(int)
            n = self.stiffness_steps(period, [traj[i] for i in picks[:-1]])
        switches = switch_phases(self.sys, self.grid, traj)
        if previous is not None and 0.8 <= base_steps(previous) / n <= 1.25 and \
                self.covers(previous, switches):
            return previous
        return switch_grid(n, switches, self.switch_factor, self.opt.switch_window)

    @property
    def switch_factor(self) -> int:
        """Steps into which an equal step at a switch is divided."""
        return math.ceil(self.opt.step_stability / self.opt.switch_stability - 1e-9)

    def covers(self, grid: np.ndarray, switches: np.ndarray) -> bool:
        """True if ``grid`` is divided at the ``switches`` (:func:`covers`), or need not be."""
        return self.switch_factor == 1 or covers(grid, switches, self.opt.switch_window)

    def newton(self, x: np.ndarray, period: float, derivatives: tuple | None = None
               ) -> tuple[str, np.ndarray, float, int, float, tuple | None]:
        """Damped Gauss-Newton from ``(x, T)``, returning ``(status, x, T, iterations,
        residual, derivatives)``.

        A Jacobian is reused (chord step) while each step cuts the residual by 5x, and
        recomputed otherwise; ``derivatives`` (e.g. a neighbouring cycle's) seed the
        first step. The returned derivatives are the last ones used (stale when a chord
        step converged); :func:`_newton_on_grid` takes fresh ones at the cycle.
        """
        r = self.residual(x, period)
        norm = float(np.max(np.abs(r)))
        if not math.isfinite(norm):
            return "not_converged", x, period, 0, norm, None
        fresh, slow = False, 0
        for it in range(self.opt.max_iterations + 1):
            if norm < self.opt.tolerance:
                return "ok", x, period, it, norm, derivatives
            if it == self.opt.max_iterations:
                break
            if derivatives is None:
                derivatives, fresh = self.map_derivatives(x, period), True
            step = np.linalg.lstsq(self.jacobian(*derivatives), -r, rcond=None)[0]
            lam, accepted = 1.0, False
            while lam > 1e-3 and not accepted:
                x_new = x + lam * step[: self.m] * self.s
                t_new = period * (1.0 + lam * step[self.m])
                r_new = self.residual(x_new, t_new) if t_new > 0.0 else np.full_like(r, np.inf)
                norm_new = float(np.max(np.abs(r_new)))
                accepted = math.isfinite(norm_new) and norm_new < (1.0 - 1e-4 * lam) * norm
                lam = lam * 0.5 if fresh else 0.0  # no line search on a stale Jacobian
            if not accepted:
                if fresh:
                    return "not_converged", x, period, it + 1, norm, None
                derivatives = None
                continue
            if norm_new > 0.2 * norm:
                derivatives = None
            slow = slow + 1 if norm_new > 0.8 * norm else 0
            x, period, r, norm, fresh = x_new, t_new, r_new, norm_new, False
            if slow >= self.opt.stagnation_steps:  # far from the cycle: let the caller decide
                return "not_converged", x, period, it + 1, norm, None
        return "not_converged", x, period, self.opt.max_iterations, norm, None


# --- starting points ---------------------------------------------------------------------


def _warmup(system: NodalSystem, opt: LimitCycleOptions, run: FreeRun, cycles: int,
            amps: list[float]) -> tuple[str, str, np.ndarray, float]:
    """Go on with the adaptive free run for at least ``cycles`` cycles (more while the
    amplitude is still settling, at most up to ``max_warmup_cycles`` in all):
    ``(status, message, y, T)``."""
    if run.last is None and run.cycle().status == ADV_TIMEOUT:
        return "stall", "no oscillation: the displacer came to rest in the free run", run.y, \
            math.nan
    target = len(amps) + cycles
    while len(amps) < opt.max_warmup_cycles:
        last = run.last if amps else None  # the last full cycle, if any
        c = run.cycle()
        k = len(amps) + 1
        if c.status == ADV_COLLISION:  # with the last full cycle: a start for Newton
            return "collision", f"stroke limit reached in the free run (cycle {k})", \
                c.state if last is None else last.state, math.nan if last is None else \
                last.period
        if c.status == ADV_TIMEOUT:
            return "stall", f"the displacer came to rest in the free run (cycle {k})", c.state, \
                math.nan
        if c.status != ADV_CYCLE:
            raise SolverError("nonfinite", f"the free run failed in cycle {k}")
        amps.append(abs(c.state[system.i_yd]))
        if amps[-1] < opt.stall_fraction * system.displacer_limit or _decaying(amps):
            return "stall", f"the oscillation decays to rest (cycle {k})", c.state, c.period
        settled = abs(amps[-1] - amps[-2]) < opt.warmup_settled * amps[-1] if k > 1 else False
        if k >= target and settled:
            break
    return "ok", "", run.last.state, run.last.period


def _decaying(amps: list[float], window: int = 8) -> bool:
    """Amplitudes falling steadily and geometrically towards zero (a start-up that fails):
    below a tenth of the largest so far, so that a transient overshoot does not count."""
    if len(amps) < window + 2 or amps[-1] > 0.1 * max(amps):
        return False
    tail = amps[-window:]
    if not all(b < a for a, b in itertools.pairwise(tail)):
        return False
    d1, d2 = tail[-3] - tail[-2], tail[-2] - tail[-1]
    r = d2 / d1
    return r < 0.98 and tail[-1] - d2 * r / (1.0 - r) < 0.1 * tail[-1]


def _extremes(system: NodalSystem, traj: np.ndarray) -> tuple[float, float]:
    return (float(np.max(np.abs(traj[:, system.i_yp]))),
            float(np.max(np.abs(traj[:, system.i_yd]))))


def _classify(system: NodalSystem, summary: CycleSummary, extremes: tuple[float, float],
              opt: LimitCycleOptions) -> tuple[str, str]:
    if summary.displacer_amplitude_m < opt.stall_fraction * system.displacer_limit:
        return "stall", "the shooting converged to the equilibrium (no oscillation)"
    collided = collision_message(extremes, (system.piston_limit, system.displacer_limit))
    return ("collision", collided) if collided else ("ok", "converged")


def _newton_on_grid(shooting: Shooting, x: np.ndarray, period: float, seed: tuple | None,
                    previous: np.ndarray | None) -> tuple:
    """Newton on a grid divided around the switches of the converged cycle: ``(status, x,
    T, iterations, residual, derivatives, trajectory)``. The grid is chosen at the start
    (``previous``: a neighbour's) and, if the switches of the converged cycle moved out
    of its divided windows, chosen again there and Newton goes on (twice at most). The
    derivatives are then taken fresh at the cycle (the monodromy matrix) if Floquet
    multipliers are wanted or none were computed.
    """
    shooting.grid = shooting.choose_grid(x, period, previous)
    total, traj = 0, None
    for _ in range(3):
        status, x, period, its, res, seed = shooting.newton(x, period, seed)
        total += its
        ok, _, traj = shooting.run(x, period, record=True) if status == "ok" else (0, 0, None)
        if not ok:
            return status, x, period, total, res, seed, None
        if shooting.covers(shooting.grid, switch_phases(shooting.sys, shooting.grid, traj)):
            break
        shooting.grid = shooting.choose_grid(x, period)
    if shooting.opt.floquet or seed is None:
        seed = shooting.map_derivatives(x, period)
    return status, x, period, total, res, seed, traj


def find_limit_cycle(engine: Engine, guess: LimitCycle | Mapping | None = None,
                     options: LimitCycleOptions | None = None) -> LimitCycle:
    """Limit cycle of the free-mode nodal model of ``engine`` by shooting.

    ``guess``: a previous :class:`LimitCycle` (warm start, e.g. the neighbouring
    sweep point; its section state and period are the first iterate) or None (cold
    start from an adaptive free run of a few tens of cycles). A guess without a
    state, of a model with other cell counts, or a mapping (a sweep row) gives a
    cold start. Never raises for a failed iteration: the status tells (``ok``,
    ``not_converged``, ``collision``, ``stall``). Bad input raises
    :class:`~freepiston.errors.EngineInputError`.
    """
    if not isinstance(guess, LimitCycle):
        guess = None
    opt = options or (guess.options if guess is not None else LimitCycleOptions())
    if not isinstance(opt, LimitCycleOptions):
        raise EngineInputError("options", type(opt).__name__, "a LimitCycleOptions or None")
    clock = time.perf_counter()
    system = build_system(engine, opt.cells, opt.thermal, face_temperature=opt.face_temperature,
                          wall_heat_transfer=opt.wall_heat_transfer)
    shooting = Shooting(system, opt)
    name = engine.name

    def done(cycle: LimitCycle) -> LimitCycle:
        cycle.wall_time_s = time.perf_counter() - clock
        cycle.engine, cycle.options = name, opt
        return cycle

    usable = (guess is not None and guess.state is not None and math.isfinite(guess.period)
              and guess.state.shape[0] == system.n_physical)
    if not usable:
        guess = None  # no state, or a model with other cell counts: cold start
    if guess is not None:
        x0, period = guess.state[system.active].copy(), float(guess.period)
        x0[system.mass] *= system.charge_mass / np.sum(x0[system.mass])
    run, amps, attempts = (None, [], 0) if guess is not None else (FreeRun(system), [], 0)
    collided = ""
    while True:
        if run is not None:
            try:
                status, message, y, period = _warmup(
                    system, opt, run, opt.warmup_cycles if not amps else opt.retry_cycles, amps)
            except SolverError as exc:
                return done(LimitCycle("not_converged", f"free run failed: {exc}"))
            if status == "collision" and math.isfinite(period):
                # a start-up transient can overshoot a cycle that lies inside the limits:
                # one Newton attempt from the last full cycle before the collision
                collided, run = message, None
            elif status != "ok":
                return done(LimitCycle(status, message))
            x0 = y[system.active]
        attempts += 1
        seed = guess.derivatives if guess is not None else None
        if seed is not None and seed[0].shape[0] != shooting.m:
            seed = None
        try:
            status, x, period, its, res, deriv, traj = _newton_on_grid(
                shooting, x0, period, seed, guess.grid if guess is not None else None)
        except SolverError as exc:  # a perturbed map failed: report, do not abort a sweep
            return done(LimitCycle("not_converged", f"Newton iteration failed: {exc}"))
        if status == "ok" or run is None or len(amps) >= opt.max_warmup_cycles:
            break
    cycle = LimitCycle("not_converged", f"Newton iteration stopped at residual {res:.3g}",
                       iterations=its, residual=res, steps_per_period=shooting.n_steps,
                       grid=shooting.grid)
    if collided and (status != "ok" or traj is None):
        return done(LimitCycle("collision", f"{collided}; Newton from the last full cycle "
                               f"did not converge (residual {res:.3g})"))
    if status != "ok" or traj is None:
        return done(cycle)
    cycle.summary = _summarize(system, period * shooting.grid, traj)
    cycle.period, cycle.state = period, traj[0, : system.n_physical].copy()
    cycle.max_abs_displacement = _extremes(system, traj)
    cycle.status, cycle.message = _classify(system, cycle.summary, cycle.max_abs_displacement, opt)
    dx, _ = deriv
    cycle.derivatives = deriv
    if opt.floquet and cycle.status != "stall":  # the equilibrium has no orbital multipliers
        f = system.derivative(shooting.full(x))[system.active] / shooting.s
        w = np.zeros(shooting.m)
        w[system.mass] = shooting.s[system.mass]
        fl = floquet_multipliers(dx, f, w)
        cycle.floquet, cycle.multipliers, cycle.stable = fl, fl.all, fl.stable
    cycle.message += (f" ({its} iterations, {shooting.map_calls} period maps, "
                      f"{shooting.jacobians} Jacobians")
    if run is not None or collided:
        cycle.message += f", {len(amps)} free-run cycles, {attempts} Newton start(s)"
    if collided:
        cycle.message += f"; the start-up transient overshot: {collided}"
    cycle.message += ")"
    return done(cycle)

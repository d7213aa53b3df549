"""Limit cycles of the free-mode nodal model by shooting on the one-period map.

Unknowns: the active physical states ``x`` at the Poincare section and the period
``T``. Equations (``docs/limit-cycles.md``), in states scaled by their nominal
sizes ``s``:

* periodicity ``(P(x, T) - x) / s = 0``           (m equations),
* phase condition ``v_d / s_vd = 0``              (the section: displacer at rest),
* charge ``(sum_i m_i - M) / M = 0``              (conserved total gas mass).

That is ``m + 2`` equations in ``m + 1`` unknowns, consistent at the solution (the
mass row of the periodicity block is identically zero), solved by damped
Gauss-Newton with a least-squares step. The Jacobian comes from central finite
differences of the fixed-step map (:mod:`freepiston.limit_cycle.period_map`); at
the converged cycle it is the monodromy matrix used for the Floquet multipliers.
"""

from __future__ import annotations

import itertools
import math
import time
from collections.abc import Mapping
from dataclasses import dataclass, field, fields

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
    finite_or_none,
)
from ._nodal import summarize_cycle as _summarize
from .floquet import FloquetResult, floquet_multipliers
from .period_map import map_jacobian, rk4_period

STATUSES = ("ok", "not_converged", "collision", "stall")


@dataclass(frozen=True)
class LimitCycleOptions:
    """Settings of the shooting solver (``None``: from the engine file or automatic).

    ``steps_per_period``: RK4 steps of the map; automatic: ``h rho <= step_stability``
    with ``rho`` the largest eigenvalue modulus of the right-hand-side Jacobian along
    the cycle (RK4 is stable to ``h rho ~ 2.8`` on the imaginary axis).
    ``tolerance``: largest scaled residual accepted. ``fd_step``: relative
    finite-difference step. ``warmup_cycles``: adaptive free run before the first
    Newton attempt of a cold start (longer until the amplitude changes by less than
    ``warmup_settled`` per cycle). If Newton stagnates (``stagnation_steps`` damped
    steps in a row that cut the residual by less than 20 %: the start is outside
    its basin), the free run goes on for ``retry_cycles`` more cycles and Newton
    starts again, up to ``max_warmup_cycles`` in all.
    ``stall_fraction``: a cycle whose displacer amplitude is below this fraction
    of its stroke limit is reported as a stall (the equilibrium). ``thermal``: the
    nodal thermal model (``normal``; ``isothermal``: the Schmidt limit, no thermal
    states). ``face_temperature``: the nodal face scheme (``limited``, or ``upwind``,
    whose right-hand side is smooth between flow reversals, so the map is too).
    """

    heater_cells: int | None = None
    regenerator_cells: int | None = None
    cooler_cells: int | None = None
    steps_per_period: int | None = None
    step_stability: float = 2.0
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
    thermal: str = "normal"
    face_temperature: str = "limited"

    def __post_init__(self) -> None:
        for name in ("tolerance", "fd_step", "step_stability", "stall_fraction"):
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

    @property
    def cells(self) -> tuple[int | None, int | None, int | None]:
        return self.heater_cells, self.regenerator_cells, self.cooler_cells

    def to_dict(self) -> dict:
        return {f.name: getattr(self, f.name) for f in fields(self)}


@dataclass
class LimitCycle:
    """A periodic solution of the free-mode nodal model (or why none was found).

    ``state``: full physical state at the section (displacer at rest, top position);
    ``period`` in s. ``multipliers``: every Floquet multiplier, the phase mode and
    the conserved-mass mode first (both 1 in exact arithmetic), then the others by
    decreasing modulus. ``stable``: all non-trivial multipliers inside the unit
    circle. ``summary``: the nodal package's cycle summary (powers, heats, amplitudes)
    of the converged cycle. ``events``: notes added by continuation (``fold``,
    ``stability_lost`` ...). ``derivatives``: scaled ``(dP/dx, T dP/dT)`` of the
    map at the cycle (``dP/dx`` is the monodromy matrix), reused by a warm start.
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
    options: LimitCycleOptions = field(default_factory=LimitCycleOptions, repr=False)

    @property
    def frequency(self) -> float:
        return 1.0 / self.period if self.period > 0.0 else math.nan

    @property
    def floquet_max_abs(self) -> float:
        return self.floquet.max_abs if self.floquet is not None else math.nan

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    def to_dict(self) -> dict:
        """JSON-ready figures under the sweep keys (None where undefined)."""
        s = self.summary
        get = (lambda k: getattr(s, k)) if s is not None else (lambda k: None)
        data = {
            "status": self.status,
            "method": "nonlinear_shooting",
            "message": self.message,
            "frequency_hz": self.frequency if s is not None else None,
            **{k: get(k) for k in ("piston_amplitude_m", "displacer_amplitude_m",
                                   "stroke_ratio", "phase_deg", "power_indicated_w",
                                   "power_useful_w", "power_dissipated_w", "heat_in_w",
                                   "efficiency")},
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
        return finite_or_none(data)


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
        self.n_steps = options.steps_per_period or 0
        self._empty = np.empty((0, self.y_base.shape[0]))
        self.map_calls = 0

    # full state <-> active states
    def full(self, x: np.ndarray) -> np.ndarray:
        y = self.y_base.copy()
        y[self.sys.active] = x
        return y

    def run(self, x: np.ndarray, period: float, record: bool = False):
        """``(ok, end state, trajectory or None)`` of one period."""
        y_end = np.empty_like(self.y_base)
        traj = np.empty((self.n_steps + 1, self.y_base.shape[0])) if record else self._empty
        ok = rk4_period(self.full(x), period, self.n_steps, self.sys.scal, self.sys.cell,
                        self.sys.ip, y_end, traj)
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
        steps = np.append(self.opt.fd_step * self.s, self.opt.fd_step * period)
        jac, ok = map_jacobian(self.y_base, self.sys.active, x, period, self.n_steps, steps,
                               self.sys.scal, self.sys.cell, self.sys.ip)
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
        act = self.sys.active
        jac = np.empty((self.m, self.m))
        for j, k in enumerate(act):
            d = 1e-7 * self.sys.scale[k]
            yp, ym = y.copy(), y.copy()
            yp[k] += d
            ym[k] -= d
            jac[:, j] = (self.sys.derivative(yp)[act] - self.sys.derivative(ym)[act]) / (2 * d)
        values = np.linalg.eigvals(jac)
        return float(np.max(np.abs(values))) if np.all(np.isfinite(values)) else math.inf

    def choose_steps(self, x: np.ndarray, period: float) -> int:
        """RK4 steps per period from the stiffness along a coarse pass over the cycle."""
        if self.opt.steps_per_period:
            return self.opt.steps_per_period
        rho = self.spectral_radius(self.full(x))
        self.n_steps = max(400, math.ceil(period * rho / self.opt.step_stability))
        ok, _, traj = self.run(x, period, record=True)
        if ok:
            picks = np.linspace(0, self.n_steps, 13).astype(int)[1:-1]
            rho = max([rho] + [self.spectral_radius(traj[i]) for i in picks])
        n = math.ceil(period * rho / self.opt.step_stability)
        return max(400, 50 * math.ceil(n / 50))

    def newton(self, x: np.ndarray, period: float, derivatives: tuple | None = None
               ) -> tuple[str, np.ndarray, float, int, float, tuple | None]:
        """Damped Gauss-Newton from ``(x, T)``, returning ``(status, x, T, iterations,
        residual, derivatives)``.

        A Jacobian is reused (chord step) while each step cuts the residual by 5x, and
        recomputed otherwise; ``derivatives`` (e.g. a neighbouring cycle's) seed the
        first step. The returned derivatives are fresh at the converged point (the
        monodromy matrix) when Floquet multipliers are wanted.
        """
        r = self.residual(x, period)
        norm = float(np.max(np.abs(r)))
        if not math.isfinite(norm):
            return "not_converged", x, period, 0, norm, None
        fresh, slow = False, 0
        for it in range(self.opt.max_iterations + 1):
            if norm < self.opt.tolerance:
                if self.opt.floquet or derivatives is None:
                    derivatives = self.map_derivatives(x, period)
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
        c = run.cycle()
        k = len(amps) + 1
        if c.status == ADV_COLLISION:
            return "collision", f"stroke limit reached in the free run (cycle {k})", c.state, \
                math.nan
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
    for body, reach, limit in (("piston", extremes[0], system.piston_limit),
                               ("displacer", extremes[1], system.displacer_limit)):
        if limit > 0.0 and reach >= limit:
            return "collision", (f"the {body} would travel {reach * 1e3:.3f} mm from mid-stroke, "
                                 f"beyond its stroke limit {limit * 1e3:.3f} mm")
    return "ok", "converged"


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
    system = build_system(engine, opt.cells, opt.thermal, face_temperature=opt.face_temperature)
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
    while True:
        if run is not None:
            try:
                status, message, y, period = _warmup(
                    system, opt, run, opt.warmup_cycles if not amps else opt.retry_cycles, amps)
            except SolverError as exc:
                return done(LimitCycle("not_converged", f"free run failed: {exc}"))
            if status != "ok":
                return done(LimitCycle(status, message))
            x0 = y[system.active]
        attempts += 1
        shooting.n_steps = shooting.choose_steps(x0, period)
        if guess is not None and 0.8 <= guess.steps_per_period / shooting.n_steps <= 1.25:
            shooting.n_steps = guess.steps_per_period  # the neighbour's map: smooth branch
        seed = guess.derivatives if guess is not None else None
        if seed is not None and seed[0].shape[0] != shooting.m:
            seed = None
        try:
            status, x, period, its, res, deriv = shooting.newton(x0, period, seed)
        except SolverError as exc:  # a perturbed map failed: report, do not abort a sweep
            return done(LimitCycle("not_converged", f"Newton iteration failed: {exc}"))
        if status == "ok" or run is None or len(amps) >= opt.max_warmup_cycles:
            break
    cycle = LimitCycle("not_converged", f"Newton iteration stopped at residual {res:.3g}",
                       iterations=its, residual=res, steps_per_period=shooting.n_steps)
    if status != "ok":
        return done(cycle)
    ok, _, traj = shooting.run(x, period, record=True)
    if not ok:
        return done(cycle)
    cycle.summary = _summarize(system, period, traj)
    cycle.period, cycle.state = period, traj[0, : system.n_physical].copy()
    cycle.max_abs_displacement = _extremes(system, traj)
    cycle.status, cycle.message = _classify(system, cycle.summary, cycle.max_abs_displacement, opt)
    dx, _ = deriv
    cycle.derivatives = deriv
    if opt.floquet:
        f = system.derivative(shooting.full(x))[system.active] / shooting.s
        w = np.zeros(shooting.m)
        w[system.mass] = shooting.s[system.mass]
        fl = floquet_multipliers(dx, f, w)
        cycle.floquet, cycle.multipliers, cycle.stable = fl, fl.all, fl.stable
    cycle.message += f" ({its} iterations, {shooting.map_calls} period maps"
    if run is not None:
        cycle.message += f", {len(amps)} free-run cycles, {attempts} Newton start(s)"
    cycle.message += ")"
    return done(cycle)

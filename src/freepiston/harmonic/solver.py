"""The periodic state of the nodal model by harmonic balance (``docs/harmonic.md``).

Unknowns: the Fourier coefficients up to harmonic ``N`` of every active state of the
nodal model (divided by its nominal size) and, in the free mode, the angular frequency.
Equations (:mod:`freepiston.harmonic.core`): the defect of the nodal right-hand side in
every retained harmonic, sampled at ``M`` phases; the mean mass balance of the first
cell replaced by the charge (the sum of all mass balances is identically zero: the gas
mass is conserved); in the free mode the phase condition ``b_1(y_d) = 0`` (the
displacer's fundamental at its top position at ``theta = 0``, the section of shooting).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, fields, replace

import numpy as np
from scipy.linalg import null_space

from ..engine.model import Engine
from ..errors import EngineInputError
from ..limit_cycle import FloquetResult, floquet_multipliers
from ..limit_cycle.orbit import SUMMARY_KEYS, PeriodicOrbit, collision_message
from ..nodal import layout as lay
from ..nodal.onset import dominant_mode
from . import _nodal, regrid
from ._nodal import CycleSummary, NodalOptions, NodalProblem, NodalSystem
from .core import Constraint, FourierBasis, HarmonicBalance, Solution, solve_in_steps
from .hill import hill_monodromy

STATUSES = ("ok", "not_converged", "collision", "stall")
MODES = ("free", "driven", "driven_pressure", "kinematic")
PHYSICS = ("full", "matched")
SPRINGS = {lay.S_PGS0: "gas_spring", lay.S_PB0: "bounce_space"}  # names of the charges
WARM_START = "Newton from the given solution"  # how ``tried`` names a warm start
SIGNALS = ("piston_m", "displacer_m", "pressure_expansion_pa", "pressure_compression_pa")


@dataclass(frozen=True)
class HarmonicOptions:
    """Settings of the harmonic-balance solver (``None``: from the engine file or automatic).

    ``harmonics``: ``N`` (1: the equivalent linearization of the nodal model);
    ``samples``: ``M`` phases per period at which the right-hand side is evaluated
    (default ``max(4N, 16)``, at least ``2N + 1``). ``tolerance``: largest residual
    accepted (coefficients of the defect, relative to each state's nominal size, per
    radian of phase). A free-mode cold start begins at the onset mode; if that fails, it
    runs the engine from rest for ``warmup_cycles`` cycles of the adaptive free run and
    fits its last cycle; if Newton fails from there, the free run goes on
    ``retry_cycles`` more and Newton starts again, up to ``max_warmup_cycles``.
    ``stall_fraction``: a displacer amplitude below this fraction of its stroke limit is
    the rest state. ``stability``: Floquet
    multipliers by Hill's method. ``mode``: ``free``, a prescribed motion (``driven``,
    ``kinematic``) with ``frequency`` (Hz), ``piston_amplitude``, ``displacer_amplitude``
    (m) and ``phase`` (rad), or ``driven_pressure`` (piston locked, the gas-spring
    pressure driven by ``drive_pressure`` (Pa) at ``frequency``) as in
    :class:`~freepiston.nodal.NodalOptions`, like ``thermal``, ``face_temperature``,
    ``friction_scale``, ``inertance_scale``, ``conduction`` and ``physics`` (``matched``:
    ideal centering as the constraint that the free bodies' mean positions are zero).
    ``coarse_start``: a cold solve on a grid finer than 1/4/1 starts from the periodic state
    of a coarser grid, interpolated (:mod:`freepiston.harmonic.regrid`); False: from the
    onset mode (free) or the gas at rest (prescribed motion) directly.
    """

    harmonics: int = 10
    samples: int | None = None
    heater_cells: int | None = None
    regenerator_cells: int | None = None
    cooler_cells: int | None = None
    tolerance: float = 1e-9
    max_iterations: int = 30
    fd_step: float = 1e-6
    warmup_cycles: int = 6
    retry_cycles: int = 20
    max_warmup_cycles: int = 400
    stall_fraction: float = 1e-3
    stability: bool = True
    thermal: str = "normal"
    face_temperature: str = "limited"
    friction_scale: float = 1.0
    inertance_scale: float = 1.0
    mode: str = "free"
    frequency: float | None = None
    piston_amplitude: float | None = None
    displacer_amplitude: float | None = None
    phase: float | None = None
    conduction: bool | None = None
    drive_pressure: float = 0.0
    physics: str = "full"
    coarse_start: bool = True

    def __post_init__(self) -> None:
        n = self.harmonics
        if not (isinstance(n, int) and not isinstance(n, bool) and 1 <= n <= 200):
            raise EngineInputError("harmonic.harmonics", n, "an integer from 1 to 200")
        m = self.samples
        if m is not None and not (isinstance(m, int) and 2 * n + 1 <= m <= 20000):
            raise EngineInputError("harmonic.samples", m,
                                   f"an integer >= 2N + 1 = {2 * n + 1} (N = {n}) or None")
        for name in ("tolerance", "fd_step", "stall_fraction"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and math.isfinite(value) and value > 0.0):
                raise EngineInputError(f"harmonic.{name}", value, "a finite number > 0")
        for name in ("max_iterations", "warmup_cycles", "retry_cycles", "max_warmup_cycles"):
            value = getattr(self, name)
            if not (isinstance(value, int) and value >= 1):
                raise EngineInputError(f"harmonic.{name}", value, "an integer >= 1")
        if self.mode not in MODES:
            raise EngineInputError("harmonic.mode", self.mode, "allowed: " + ", ".join(MODES))
        if self.physics not in PHYSICS:
            raise EngineInputError("harmonic.physics", self.physics,
                                   "allowed: " + ", ".join(PHYSICS))
        if not (isinstance(self.drive_pressure, int | float)
                and math.isfinite(self.drive_pressure)) or \
                (self.mode == "driven_pressure" and self.drive_pressure == 0.0):
            raise EngineInputError("harmonic.drive_pressure", self.drive_pressure,
                                   "a finite number (Pa), not zero in the driven_pressure "
                                   "mode (no drive: the rest state)")

    @property
    def sample_count(self) -> int:
        return self.samples if self.samples is not None else max(4 * self.harmonics, 16)

    def nodal_options(self) -> NodalOptions:
        return NodalOptions(mode=self.mode, heater_cells=self.heater_cells,
                            regenerator_cells=self.regenerator_cells,
                            cooler_cells=self.cooler_cells, thermal=self.thermal,
                            face_temperature=self.face_temperature,
                            friction_scale=self.friction_scale,
                            inertance_scale=self.inertance_scale, frequency=self.frequency,
                            piston_amplitude=self.piston_amplitude,
                            displacer_amplitude=self.displacer_amplitude, phase=self.phase,
                            conduction=self.conduction, drive_pressure=self.drive_pressure,
                            physics=self.physics)

    def to_dict(self) -> dict:
        return {f.name: getattr(self, f.name) for f in fields(self)}


@dataclass
class PeriodicState(PeriodicOrbit):
    """A periodic solution of the nodal model by harmonic balance (or why none was found).

    ``coefficients``: ``2N + 1`` Fourier coefficients (rows ``c_0, a_1, b_1, ...``) of
    every active state, scaled by its nominal size; ``period`` in s. ``summary``: the
    nodal package's cycle summary (powers, heats, amplitudes) of the solution sampled at
    its ``M`` phases; ``content``: mean, amplitude and phase of each harmonic of the body
    motions and the working-space pressures. ``floquet``: multipliers by Hill's method.
    """

    status: str
    message: str
    period: float = math.nan
    coefficients: np.ndarray | None = field(default=None, repr=False)
    iterations: int = 0
    residual: float = math.nan
    summary: CycleSummary | None = None
    content: dict = field(default_factory=dict)
    floquet: FloquetResult | None = field(default=None, repr=False)
    stable: bool | None = None
    wall_time_s: float = 0.0
    engine: str = ""
    max_abs_displacement: tuple[float, float] = (math.nan, math.nan)
    tried: list[str] = field(default_factory=list)
    parameter: float | None = None
    events: list[str] = field(default_factory=list)
    spring_charges: dict[str, float] = field(default_factory=dict)
    options: HarmonicOptions = field(default_factory=HarmonicOptions, repr=False)

    @property
    def multipliers(self) -> np.ndarray:
        return self.floquet.all if self.floquet is not None else np.empty(0, complex)

    def to_dict(self) -> dict:
        """JSON-ready figures under the keys of the limit-cycle command (the cycle's from
        its summary), plus ``harmonics``, ``samples``, ``harmonic_content`` and ``tried``."""
        cycle = self.summary.to_dict() if self.summary is not None else {}
        data = {"status": self.status, "method": "harmonic_balance", "message": self.message}
        data.update((k, cycle.get(k)) for k in ("frequency_hz", *SUMMARY_KEYS))
        data.update(floquet_max_abs=self.floquet_max_abs, stable=self.stable,
                    multipliers=[[float(m.real), float(m.imag)] for m in self.multipliers],
                    iterations=self.iterations, residual=self.residual, period_s=self.period,
                    harmonics=self.options.harmonics, samples=self.options.sample_count,
                    max_abs_piston_m=self.max_abs_displacement[0],
                    max_abs_displacer_m=self.max_abs_displacement[1],
                    harmonic_content=self.content, tried=list(self.tried),
                    spring_charge_pressures_pa=self.spring_charges or None,
                    wall_time_s=self.wall_time_s, settings=self.options.to_dict())
        return _nodal.json_safe(data)


# --- the harmonic-balance problem of a nodal system ------------------------------------------


def equations(system: NodalSystem, opt: HarmonicOptions) -> HarmonicBalance:
    """The harmonic-balance equations of ``system``: charge constraint, and the phase
    condition (free mode) or the prescribed frequency."""
    problem = NodalProblem(system, opt.fd_step)
    basis = FourierBasis(opt.harmonics, opt.sample_count)
    weights = np.zeros(problem.size)
    weights[system.mass] = problem.s[system.mass]
    constraints = [Constraint(weights=weights, value=system.charge_mass,
                              replaces=int(system.mass[0]))]
    for j, (_, body) in enumerate(problem.centred):  # ideal centering: mean position zero
        constraints.append(Constraint(weights=np.eye(problem.size)[body], value=0.0,
                                      replaces=problem.n_active + j, scale=1.0))
    if opt.mode == "free":
        return HarmonicBalance(problem, basis, phase=system.position(system.i_yd),
                               constraints=constraints)
    return HarmonicBalance(problem, basis, omega=_nodal.prescribed_omega(system),
                           constraints=constraints)


def trajectory(hb: HarmonicBalance, c: np.ndarray, omega: float, refine: int = 1
               ) -> tuple[np.ndarray, np.ndarray]:
    """``(times, full states)`` of the series at ``refine * M`` equal phases and the end of
    the period. The cycle integrals grow at their mean rate over the ``M`` samples (what the
    equations balance), so that their change over the period is exact for the series."""
    problem: NodalProblem = hb.system
    period = 2.0 * math.pi / omega
    theta = np.linspace(0.0, 2.0 * math.pi, refine * hb.basis.samples + 1)
    ys = problem.full(hb.basis.synthesis(theta) @ c)
    acc = _nodal.accumulators(problem.system)
    rates = problem.derivatives(hb.times(omega), hb.e @ c)[:, acc].mean(axis=0)
    times = theta / omega
    ys[:, acc] = times[:, None] * rates[None, :]
    ys[-1, : problem.system.n_physical] = ys[0, : problem.system.n_physical]
    times[-1] = period
    if problem.prescribed:
        _nodal.fill_prescribed_bodies(problem.system, times, ys)
    return times, ys


def harmonic_content(system: NodalSystem, basis: FourierBasis, times: np.ndarray,
                     ys: np.ndarray) -> dict[str, dict[str, object]]:
    """Mean, amplitudes and phases (deg, of ``|c_k| cos(k theta - phi_k)``, ``theta = 0`` at
    the section) of harmonics ``1..N`` of the body motions and working-space pressures."""
    values = _nodal.signals(system, times[:-1], ys[:-1])
    out = {}
    for name in SIGNALS:
        c = basis.analysis() @ values[name]
        amps = basis.amplitudes(c[:, None])[:, 0]
        out[name] = {"mean": float(amps[0]), "amplitude": [float(a) for a in amps[1:]],
                     "phase_deg": [float(math.degrees(p)) for p in basis.phases(c[:, None])[:, 0]]}
    return out


def _reach(system: NodalSystem, basis: FourierBasis, times: np.ndarray, ys: np.ndarray
           ) -> tuple[float, float]:
    """Largest excursions of piston and displacer from mid-stroke over the period (the
    series evaluated at 8 times the sample count, so that a peak between samples counts)."""
    values = _nodal.signals(system, times[:-1], ys[:-1])
    fine = basis.synthesis(np.linspace(0.0, 2.0 * math.pi, 8 * basis.samples, endpoint=False))
    return tuple(float(np.max(np.abs(fine @ (basis.analysis() @ values[k]))))
                 for k in ("piston_m", "displacer_m"))


def _classify(system: NodalSystem, summary: CycleSummary, reach: tuple[float, float],
              opt: HarmonicOptions) -> tuple[str, str]:
    if opt.mode == "free" and \
            summary.displacer_amplitude_m < opt.stall_fraction * system.displacer_limit:
        return "stall", "the harmonic balance converged to the rest state (no oscillation)"
    # a prescribed motion was checked against the stroke limits when the model was built
    # (a crank's throw is its limit: its series reaches it to round-off); the free bodies
    # can pass theirs
    prescribed = _nodal.PRESCRIBED_BODIES[opt.mode]
    limits = tuple(0.0 if f"y_{body}" in prescribed else limit  # 0: no stop
                   for body, limit in (("p", system.piston_limit), ("d", system.displacer_limit)))
    collided = collision_message(reach, limits)
    return ("collision", collided) if collided else ("ok", "converged")


# --- starting points ---------------------------------------------------------------------------


def _free_run_start(system: NodalSystem, basis: FourierBasis, run: _nodal.FreeRun,
                    cycles: int, done: int = 0) -> tuple[str, str, np.ndarray | None, float]:
    """``cycles`` more cycles of the adaptive free run (``done`` run before); ``(status,
    message, coefficients of the last cycle, omega)``; ``stall`` or ``collision`` if the
    run ends so."""
    start = run.last
    for k in range(done + 1, done + cycles + 1):
        start, c = run.last, run.cycle()
        if c.status == _nodal.ADV_COLLISION:
            return "collision", f"stroke limit reached in the free run (cycle {k})", None, \
                math.nan
        if c.status != _nodal.ADV_CYCLE:
            return "stall", f"the displacer came to rest in the free run (cycle {k})", \
                None, math.nan
    if start is None:
        return "not_converged", "the free run needs two cycles", None, math.nan
    ts, ys = run.samples()
    inside = (ts > start.t) & (ts < run.last.t)
    period = run.last.t - start.t
    theta = 2.0 * math.pi * np.concatenate(([0.0], ts[inside] - start.t, [period])) / period
    states = np.vstack((start.state, ys[inside], run.last.state))[:, system.active]
    return "ok", "", basis.fit(theta, states / system.scale[system.active]), \
        2.0 * math.pi / period  # the caller pads the spring charges (NodalProblem.padded)


def _guess_start(engine: Engine, system: NodalSystem, hb: HarmonicBalance,
                 guess: PeriodicState | None) -> tuple[np.ndarray, float] | None:
    """A previous solution's coefficients (any ``N``: the steps in ``N`` truncate or pad
    them), interpolated onto this grid if it was solved on another
    (:func:`~freepiston.harmonic.regrid.regrid`; the centred springs' charges of matched
    physics carried over)."""
    if not (isinstance(guess, PeriodicState) and guess.coefficients is not None
            and math.isfinite(guess.period)):
        return None
    omega, nodal = 2.0 * math.pi / guess.period, guess.options.nodal_options()
    if replace(nodal, heater_cells=None, regenerator_cells=None, cooler_cells=None) != \
            replace(system.model.options, heater_cells=None, regenerator_cells=None,
                    cooler_cells=None):
        return None  # another mode or physics: not a start for this model
    other = _nodal.build(engine, nodal)
    states = other.active.size
    if guess.coefficients.shape[1] != states + hb.n - system.active.size:
        return None
    if regrid.cells_of(other) == regrid.cells_of(system):
        return guess.coefficients.copy(), omega
    moved = regrid.regrid(other, system, guess.coefficients[:, :states])
    return np.hstack((moved, guess.coefficients[:, states:])), omega


def _coarse_start(engine: Engine, system: NodalSystem, hb: HarmonicBalance,
                  opt: HarmonicOptions, tried: list[str]) -> tuple[np.ndarray, float] | None:
    """On a fine grid, the periodic state on a coarser one (:func:`regrid.coarser`, itself
    solved the same way) interpolated onto this grid; None on a coarse grid or if the
    coarser solve fails."""
    cells = regrid.coarser(regrid.cells_of(system))
    if cells is None or not opt.coarse_start:
        return None
    coarse = find_periodic_state(engine, replace(opt, heater_cells=cells[0],
                                                 regenerator_cells=cells[1],
                                                 cooler_cells=cells[2], stability=False))
    grid = "/".join(map(str, cells))
    if coarse.coefficients is None:
        tried.append(f"the {grid} grid as a start: {coarse.status} ({coarse.message})")
        return None
    tried.append(f"the {grid} grid's periodic state ({coarse.status}) as a start")
    return _guess_start(engine, system, hb, coarse)


def solve_from(system: NodalSystem, opt: HarmonicOptions, hb: HarmonicBalance,
               c0: np.ndarray, omega0: float, first: int = 3) -> Solution:
    """Newton by steps in ``N`` from ``first`` harmonics
    (:func:`~freepiston.harmonic.core.solve_in_steps`) up to ``hb``, the equations at
    ``opt.harmonics``, from ``(c0, omega0)``."""

    def problems(n: int) -> HarmonicBalance:
        return hb if n == opt.harmonics else equations(system, replace(opt, harmonics=n,
                                                                       samples=None))

    sol, evaluations = solve_in_steps(problems, opt.harmonics, c0, omega0, opt.tolerance,
                                      opt.max_iterations, first)
    hb.evaluations = evaluations
    return sol


def onset_start(system: NodalSystem, hb: HarmonicBalance, amplitude: float
                ) -> tuple[np.ndarray, float] | None:
    """One harmonic from the onset mode: the equilibrium (gas at rest, bodies centred) as the
    mean, the dominant oscillatory eigenvector of the right-hand side's Jacobian there (the
    mode :func:`freepiston.nodal.onset.dominant_mode` picks) as the
    fundamental, scaled to a displacer amplitude ``amplitude`` (m) at the section phase;
    ``(coefficients, omega)``, or None if there is no such mode."""
    problem: NodalProblem = hb.system
    rest = problem.at_rest()[0]
    rest[system.position(system.i_yd)] = 0.0
    jac = problem.jacobian(np.zeros(1), rest[None, :])[0]
    if not np.all(np.isfinite(jac)):
        return None
    values, vectors = np.linalg.eig(jac)
    i = dominant_mode(values, system.frequency_estimate)
    if i is None:
        return None
    k = system.position(system.i_yd)
    mode = vectors[:, i] / vectors[k, i] * amplitude / problem.s[k]  # y_d = A cos(theta)
    c = np.zeros((3, hb.n))
    c[0], c[1], c[2] = rest, mode.real, -mode.imag
    return c, float(values[i].imag)


def linear_response_start(system: NodalSystem, hb: HarmonicBalance) -> np.ndarray:
    """One harmonic: the rest state as the mean and, as the fundamental, the response of the
    right-hand side linearized at rest to the drive (``driven_pressure``: the gas-spring
    pressure's sinusoid on the displacer, the only term left at rest),
    ``w dz/dtheta = J z + g(theta)``. At exact rest no gas moves, so the film coefficients
    of the working spaces vanish and their mean temperatures are undetermined (a singular
    Jacobian); the response's flows make them regular."""
    problem: NodalProblem = hb.system
    omega = _nodal.prescribed_omega(system)
    rest = problem.at_rest()[0]
    samples = np.repeat(rest[None, :], hb.basis.samples, axis=0)
    jac = problem.jacobian(np.zeros(1), rest[None, :])[0]
    g = hb.p[1:3] @ problem.rhs(hb.times(omega), samples)  # the drive's a_1, b_1
    n, eye = hb.n, np.eye(hb.n)
    # omega b = J a + g_a,  -omega a = J b + g_b
    a_b = np.linalg.solve(np.block([[jac, -omega * eye], [omega * eye, jac]]),
                          -np.concatenate(g))
    return np.vstack((rest, a_b[:n], a_b[n:]))


def _newton_from_onset(system: NodalSystem, hb: HarmonicBalance, opt: HarmonicOptions,
                       tried: list[str]) -> Solution | None:
    """Newton by steps in N from the onset mode at half the displacer's stroke limit: from
    three harmonics, and if that fails from one (slower, but it reaches some cycles the
    first does not)."""
    start = onset_start(system, hb, 0.5 * system.displacer_limit)
    if start is None:
        tried.append("onset mode: none in the frequency window")
        return None
    for first in (3, 1):
        sol = solve_from(system, opt, hb, *start, first=first)
        tried.append(f"Newton from the onset mode from N = {min(first, opt.harmonics)}: "
                     f"{sol.message}")
        if sol.ok and _amplitude(hb, sol) >= opt.stall_fraction * system.displacer_limit:
            break
    return sol


def _newton_from_free_run(system: NodalSystem, hb: HarmonicBalance, opt: HarmonicOptions,
                          tried: list[str]) -> tuple[str, str, Solution | None]:
    """Newton from the last cycle of a free run from rest, the run lengthened after each
    failure: ``(status, message, solution)``."""
    run = _nodal.FreeRun(system, samples=4 * hb.basis.samples)
    cycles, total = opt.warmup_cycles, 0
    while True:
        status, message, c0, omega0 = _free_run_start(system, hb.basis, run, cycles, total)
        total += cycles
        if status != "ok":
            tried.append(f"free run from rest: {message}")
            return status, message, None
        sol = solve_from(system, opt, hb, hb.system.padded(c0), omega0)
        tried.append(f"Newton from the free run's cycle {total}: {sol.message}")
        if sol.ok or total + opt.retry_cycles > opt.max_warmup_cycles:
            return sol.status, sol.message, sol
        cycles = opt.retry_cycles


def _solve(engine: Engine, system: NodalSystem, hb: HarmonicBalance, opt: HarmonicOptions,
           guess: PeriodicState | None, tried: list[str]) -> tuple[str, str, Solution | None]:
    warm = _guess_start(engine, system, hb, guess)
    if warm is not None:
        sol = _newton_near(hb, lambda: solve_from(system, opt, hb, *warm))
        tried.append(f"{WARM_START}: {sol.message}")
        if sol.ok or opt.mode != "free":
            return sol.status, sol.message, sol
    coarse = _coarse_start(engine, system, hb, opt, tried) if warm is None else None
    if coarse is not None:
        sol = _newton_from_coarse(system, hb, opt, coarse)
        tried.append(f"Newton from it: {sol.message}")
        if sol.ok and (opt.mode != "free" or _amplitude(hb, sol) >= opt.stall_fraction
                       * system.displacer_limit):
            return sol.status, sol.message, sol
    if opt.mode == "driven_pressure":
        sol = solve_from(system, opt, hb, linear_response_start(system, hb),
                         _nodal.prescribed_omega(system))
        tried.append(f"Newton from the linear response at rest: {sol.message}")
        return sol.status, sol.message, sol
    if opt.mode != "free":
        return _newton_from_rest(system, hb, opt, tried)
    sol = _newton_from_onset(system, hb, opt, tried)
    if sol is not None and sol.ok and _amplitude(hb, sol) >= opt.stall_fraction * \
            system.displacer_limit:
        return sol.status, sol.message, sol
    return _newton_from_free_run(system, hb, opt, tried)


def _newton_from_rest(system: NodalSystem, hb: HarmonicBalance, opt: HarmonicOptions,
                      tried: list[str]) -> tuple[str, str, Solution]:
    """A prescribed motion from the gas at rest: Newton by steps in N from three harmonics,
    and if that fails from one (the one-harmonic balance is the easier problem from rest,
    and its solution starts the higher ones close to theirs)."""
    c0 = hb.system.at_rest()
    omega = _nodal.prescribed_omega(system)
    for first in (3, 1):
        sol = solve_from(system, opt, hb, c0, omega, first=first)
        tried.append(f"Newton from the gas at rest from N = {min(first, opt.harmonics)}: "
                     f"{sol.message}")
        if sol.ok:
            return sol.status, sol.message, sol
    return _newton_from_prescribed_run(system, hb, opt, tried) or (sol.status, sol.message, sol)


def _newton_from_prescribed_run(system: NodalSystem, hb: HarmonicBalance,
                                opt: HarmonicOptions, tried: list[str]
                                ) -> tuple[str, str, Solution] | None:
    """Newton from the last period of the prescribed motion stepped from rest
    (``warmup_cycles`` periods; if that fails, a run of ``warmup_cycles + retry_cycles``
    periods): from rest Newton can reach a spurious state of the adiabatic spaces (their
    gas emptied or cooled to nothing), from a stepped period it starts next to the
    physical one. None if no run succeeds."""
    sol = None
    for cycles in (opt.warmup_cycles, opt.warmup_cycles + opt.retry_cycles):
        run = _nodal.prescribed_run(system, cycles, 4 * hb.basis.samples)
        if run is None:
            tried.append(f"stepping the prescribed motion for {cycles} periods: failed")
            return None
        theta, ys = run
        c0 = hb.basis.fit(theta, ys[:, system.active] / system.scale[system.active])
        sol = solve_from(system, opt, hb, hb.system.padded(c0),
                         _nodal.prescribed_omega(system))
        tried.append(f"Newton from period {cycles} of the prescribed motion stepped from "
                     f"rest: {sol.message}")
        if sol.ok:
            break
    return sol.status, sol.message, sol


def _newton_near(hb: HarmonicBalance, newton: Callable[[], Solution]) -> Solution:
    """``newton()`` with the samples' Jacobians by forward differences: from a close start
    (a neighbouring solution, a coarser grid's) they serve Newton as well as central ones
    at half the right-hand sides; from a far one (the onset mode, the gas at rest) they do
    not, and Hill's matrix takes central ones."""
    problem: NodalProblem = hb.system
    problem.central = False
    try:
        return newton()
    finally:
        problem.central = True


def _newton_from_coarse(system: NodalSystem, hb: HarmonicBalance, opt: HarmonicOptions,
                        start: tuple[np.ndarray, float]) -> Solution:
    """Newton at ``N`` directly: every harmonic of the start is the coarse grid's."""
    return _newton_near(hb, lambda: solve_from(system, opt, hb, *start, first=opt.harmonics))


def _amplitude(hb: HarmonicBalance, sol: Solution) -> float:
    """Displacer amplitude (m) of the fundamental of a solution."""
    problem: NodalProblem = hb.system
    k = problem.system.position(problem.system.i_yd)
    return float(np.hypot(sol.coefficients[1, k], sol.coefficients[2, k]) * problem.s[k])


def find_periodic_state(engine: Engine, options: HarmonicOptions | None = None,
                        guess: PeriodicState | Mapping | None = None) -> PeriodicState:
    """Periodic state of the nodal model of ``engine`` by harmonic balance.

    ``guess``: a previous :class:`PeriodicState` of the same model, at any ``N`` (a warm
    start, e.g. the neighbouring sweep point), or None: a cold start from a short free
    run from rest (free mode) or from the gas at rest (prescribed motion). Never raises
    for a failed solve: the status tells (``ok``, ``not_converged``, ``collision``,
    ``stall``) and ``tried`` lists the starts. Bad input raises
    :class:`~freepiston.errors.EngineInputError`.
    """
    opt = options or HarmonicOptions()
    if not isinstance(opt, HarmonicOptions):
        raise EngineInputError("options", type(opt).__name__, "a HarmonicOptions or None")
    clock = time.perf_counter()
    system = _nodal.build(engine, opt.nodal_options())
    hb = equations(system, opt)
    tried: list[str] = []

    def done(state: PeriodicState) -> PeriodicState:
        state.wall_time_s = time.perf_counter() - clock
        state.engine, state.options, state.tried = engine.name, opt, tried
        return state

    status, message, sol = _solve(engine, system, hb, opt,
                                  guess if isinstance(guess, PeriodicState) else None, tried)
    if sol is None or not sol.ok:
        out = PeriodicState(status, message)
        if sol is not None:
            out.iterations, out.residual = sol.iterations, sol.residual
        return done(out)
    return done(state_from_solution(system, hb, sol, opt))


def state_from_solution(system: NodalSystem, hb: HarmonicBalance, sol: Solution,
                        opt: HarmonicOptions) -> PeriodicState:
    """The :class:`PeriodicState` of a converged solution of ``hb``: its cycle summary,
    harmonic content, reach, status and (``opt.stability``) multipliers."""
    times, ys = trajectory(hb, sol.coefficients, sol.omega)
    state = PeriodicState("ok", "converged", period=float(times[-1]),
                          coefficients=sol.coefficients, iterations=sol.iterations,
                          residual=sol.residual)
    problem: NodalProblem = hb.system
    z = hb.e @ sol.coefficients
    system = problem.system_at(z)  # with the solved spring charges (ideal centering)
    state.spring_charges = {SPRINGS[k]: float(p)
                            for (k, _), p in zip(problem.centred, problem.charges(z), strict=True)}
    # the summary from the series at 8M phases: its extremes (pressure swing, masses) are
    # the series', not only those of the M samples
    state.summary = _nodal.summarize(system, *trajectory(hb, sol.coefficients, sol.omega, 8))
    state.content = harmonic_content(system, hb.basis, times, ys)
    state.max_abs_displacement = _reach(system, hb.basis, times, ys)
    state.status, state.message = _classify(system, state.summary, state.max_abs_displacement,
                                            opt)
    if opt.stability and state.status != "stall":
        state.floquet = stability(hb, sol.coefficients, sol.omega, system)
        state.stable = state.floquet.stable
    state.message += f" ({sol.iterations} Newton iterations, {hb.evaluations} right-hand sides)"
    return state


def stability(hb: HarmonicBalance, c: np.ndarray, omega: float,
              system: NodalSystem) -> FloquetResult:
    """Floquet multipliers of the solution: the monodromy matrix from Hill's matrix
    (:func:`~freepiston.harmonic.hill.hill_monodromy`), its phase and mass modes told
    apart as for shooting (:func:`~freepiston.limit_cycle.floquet_multipliers`); a
    prescribed motion has no phase mode (``phase`` NaN)."""
    n = hb.system.n_active  # the spring charges of ideal centering held at their values
    monodromy = hill_monodromy(hb.harmonic_jacobian(c, omega)[: n * hb.k, : n * hb.k], n,
                               hb.basis.harmonics)
    weights = np.zeros(n)
    weights[system.mass] = hb.system.s[system.mass]
    if hb.autonomous:
        field = hb.system.rhs(hb.times(omega)[:1], (hb.e @ c)[:1])[0][:n]
        return floquet_multipliers(monodromy, field, weights)
    w = weights / np.linalg.norm(weights)
    q = null_space(w[None, :])
    values = np.linalg.eigvals(q.T @ monodromy @ q)
    return FloquetResult(values[np.argsort(-np.abs(values), kind="stable")], complex(math.nan),
                         float(w @ monodromy @ w), 0.0)

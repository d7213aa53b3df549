"""Cycle-by-cycle driver of the compiled integrator: events, stall and periodic steady state.

The compiled loop (:func:`freepiston.nodal.integrators.advance`, run through
:class:`freepiston.nodal.driver.Stepper`) integrates one cycle per call, without
Python per step. This module decides, once per cycle, whether
the run has reached its periodic steady state, stalled, collided or failed.

The periodic steady state is decided by :class:`freepiston.nodal.steady.SteadyTest`
on the change of the steady metrics over each cycle
(:func:`freepiston.nodal.cycles.steady_metrics`: frequency, amplitudes, phase,
expansion/compression powers, heater/cooler heats, matrix temperatures).
"""

from __future__ import annotations

import math
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np

from ..engine.model import Engine
from ..errors import SolverError
from ..results import PERIODIC
from . import layout as lay
from .cycles import CycleSummary, positions, scaled_change, summarize
from .driver import Segment, Stepper
from .model import NodalModel, NodalOptions, build_model
from .results import NodalResult, build_series
from .steady import SteadyTest

Progress = Callable[[CycleSummary, float], None]
STEADY_MAX_RATIO = 0.99  # largest cycle-to-cycle ratio the steady test extrapolates with
STALL_FRACTION = 1e-3  # amplitude below this fraction of the initial one: at rest
STALL_MIN_DECAY = 1e-3  # least relative decay over 6 cycles for the extrapolated stall test
STALL_COLLAPSE_CYCLES = 20  # a decline not slowing down, to rest within this many cycles
TIMEOUT_PERIODS = 20.0  # no top dead centre within this many estimated periods: at rest
MAX_STEPS_PER_CYCLE = 5_000_000
# slow-mode extrapolation of the regenerator matrix temperatures (see SlowModeExtrapolation)
EXTRAPOLATE_RATIOS = (0.95, 0.999)  # per-cycle decay ratios it acts on
EXTRAPOLATE_RATIO_SPREAD = 0.05  # largest change of that ratio over the last cycles, times 1 - r
EXTRAPOLATE_ALIGNMENT = 0.99  # least cosine between successive cycle-to-cycle changes


@dataclass
class RunState:
    """Integrator state carried from one cycle call to the next."""

    model: NodalModel
    y: np.ndarray
    t: float = 0.0
    h: float = 0.0
    period: float = 0.0
    steps: int = 0
    rejected: int = 0
    y_start: np.ndarray | None = None
    t_start: float = 0.0
    arm: float = 0.0
    kept: deque = field(default_factory=deque)
    jumped: list = field(default_factory=list)  # cycles after which the matrix was extrapolated
    stepper: Stepper | None = None


def _advance(run: RunState, by_crossing: bool, t_end: float) -> Segment:
    n_samp = run.model.options.samples_per_cycle
    seg = run.stepper.advance(run.y, run.t, run.h, t_end, run.period / 20.0,
                              to_crossing=by_crossing, arm_level=run.arm, sample_start=run.t,
                              sample_step=run.period / n_samp)
    run.t, run.h = seg.t, seg.h
    run.steps += seg.steps
    run.rejected += seg.rejected
    return seg


def _fail(run: RunState, seg: Segment) -> None:
    if seg.status == "failed":
        reason = _prescribed_volume_limit(run.model) or (
            "step size underflow; check the engine data or reduce rtol")
        raise SolverError("nonfinite", f"the state became non-finite or unphysical near t = "
                          f"{seg.t_event:.6g} s ({reason})")
    raise SolverError("max_steps", f"more than {MAX_STEPS_PER_CYCLE} steps in one cycle near "
                      f"t = {run.t:.6g} s")


def _prescribed_volume_limit(model: NodalModel) -> str:
    """Why a prescribed motion cannot be integrated, if it takes a working space through
    zero volume before a body reaches its stop ("" if it does not)."""
    if model.scal[lay.S_MODE] not in (lay.MODE_KINEMATIC, lay.MODE_DRIVEN):
        return ""  # free bodies, or the displacer free under a driven pressure
    period = 2.0 * math.pi / model.scal[lay.S_OMEGA]
    ts = np.linspace(0.0, period, 721)
    yp, yd = positions(model, np.zeros((ts.size, model.offset("mech") + lay.NMECH)), ts)
    e = model.engine
    inside = (np.abs(yp) < e.piston.stroke_limit) & (np.abs(yd) < e.displacer.stroke_limit)
    for k, space in ((0, "expansion"), (model.n_cells - 1, "compression")):
        c = model.cell[:, k]
        vol = c[lay.C_V0] + c[lay.C_DVP] * yp + c[lay.C_DVD] * yd
        if np.any((vol <= 0.0) & inside):
            return (f"the prescribed motion takes the {space} space through zero volume "
                    f"before a body reaches its stop: smaller amplitudes or another phase")
    return ""


class SlowModeExtrapolation:
    """Jump the regenerator matrix temperatures to the end of their slow geometric approach.

    The matrix heat capacity makes the cycle-start matrix temperatures ``T_k`` relax
    towards the periodic state as ``T_k = T* + q r^k``, with a decay ratio ``r`` close to
    one (0.990 per cycle on the RE-1000: hundreds of cycles). Once the last five changes
    ``d_k = T_k - T_{k-1}`` point the same way and give the same ratio
    ``r = d_k.d_{k-1} / |d_{k-1}|^2`` (to ``EXTRAPOLATE_RATIO_SPREAD`` times ``1 - r``, so
    that ``1/(1 - r)`` is known to that fraction), the rest of the approach,
    ``d_k r / (1 - r)``, is added at once. The periodic state is a fixed point of the
    cycle, so the jump cannot move it: the run continues, and the steady test of the
    following cycles decides (docs/nodal.md, section 5)."""

    def __init__(self, model: NodalModel):
        ot, nr = model.offset("matrix"), int(model.ip[lay.I_NR])
        self.span = slice(ot, ot + nr)
        self.starts: deque = deque(maxlen=6)  # refilled after a jump: the settling cycles
        self.ratio = 0.0  # the decay ratio of the last jump

    def __call__(self, run: RunState) -> bool:
        """After a cycle (``run.y_start``: the next cycle's start): jump if the slow
        approach is established; True if it jumped."""
        self.starts.append(run.y_start[self.span].copy())
        if len(self.starts) < self.starts.maxlen:
            return False
        d = np.diff(np.array(self.starts), axis=0)
        norms = np.linalg.norm(d, axis=1)
        if not np.all(norms > 0.0):
            return False
        ratios = np.einsum("ij,ij->i", d[1:], d[:-1]) / norms[:-1] ** 2
        cosines = ratios * norms[:-1] / norms[1:]
        low, high = EXTRAPOLATE_RATIOS
        r = float(ratios[-1])
        if not (np.all(cosines > EXTRAPOLATE_ALIGNMENT) and np.all((ratios > low) & (ratios < high))
                and np.ptp(ratios) < EXTRAPOLATE_RATIO_SPREAD * (1.0 - r)):
            return False
        target = run.y_start[self.span] + d[-1] * r / (1.0 - r)
        if not np.all(np.isfinite(target) & (target > 0.0)):
            return False
        jump = target - run.y_start[self.span]
        run.y[self.span] += jump
        run.y_start[self.span] += jump
        self.starts.clear()
        self.ratio = r
        return True


def has_stalled(history: list[CycleSummary], x0: float) -> bool:
    """Amplitude below STALL_FRACTION of the start, or decaying geometrically towards zero
    (the decrement ratio: the smaller of the last two, so that one ripple, as after an
    extrapolation, is not taken for a collapse)."""
    amp = [max(c.displacer_amplitude_m, c.piston_amplitude_m) for c in history]
    if not amp:
        return False
    if amp[-1] < STALL_FRACTION * x0:
        return True
    if len(amp) < 8 or not all(b < a for a, b in zip(amp[-7:-1], amp[-6:], strict=True)):
        return False
    if amp[-7] - amp[-1] < STALL_MIN_DECAY * amp[-1]:
        return False  # creeping, not decaying: the extrapolation below would be noise
    d1, d2, d3 = amp[-4] - amp[-3], amp[-3] - amp[-2], amp[-2] - amp[-1]
    r = min(d2 / d1, d3 / d2)  # the slower of the last two ratios: a ripple is no collapse
    if r >= 1.0:  # not slowing down: a collapse if at this pace it reaches zero soon
        return amp[-1] < STALL_COLLAPSE_CYCLES * d3
    return amp[-1] - d3 * r / (1.0 - r) < 0.1 * amp[-1]


def _steady(model: NodalModel, history: list[CycleSummary], test: SteadyTest) -> bool:
    """Feed the last cycle's change to the steady test (none before the second cycle)."""
    if len(history) < 2:
        return False
    return test.add(scaled_change(model, history[-2], history[-1]))


def _start(model: NodalModel) -> RunState:
    run = RunState(model, model.y0.copy(), stepper=Stepper(
        model, 3 * model.options.samples_per_cycle + 8, MAX_STEPS_PER_CYCLE))
    run.period = 1.0 / model.frequency_estimate
    run.h = run.period * 1e-4
    mech = model.offset("mech")
    run.arm = 0.0
    if model.options.mode == "free":
        run.arm = 0.05 * abs(model.y0[mech + lay.M_YD]) * 2.0 * math.pi / run.period
    return run


def _end_of_cycle(run: RunState, by_crossing: bool, history: list, index: int, t_cross: float,
                  ycross: np.ndarray, ts: np.ndarray, ys: np.ndarray) -> CycleSummary | None:
    """Close the cycle ending at ``t_cross``; the first crossing only starts cycle 1."""
    summary = None
    if run.y_start is not None:
        summary = summarize(run.model, index, run.t_start, t_cross, run.y_start, ycross, ts, ys)
        history.append(summary)
        run.kept.append((np.concatenate(([run.t_start], ts)), np.vstack((run.y_start, ys))))
        while len(run.kept) > run.model.options.record_cycles:
            run.kept.popleft()
        if by_crossing:
            run.period = summary.period_s
            ivd = run.model.offset("mech") + lay.M_VD
            run.arm = 0.05 * float(np.max(np.abs(ys[:, ivd]))) if len(ys) else 0.0
    run.y_start, run.t_start = ycross.copy(), t_cross
    return summary


def recentre(model: NodalModel, summary: CycleSummary) -> None:
    """Ideal centering: re-charge each sealed spring, after a cycle with the body's mean
    position ``y``, to the charge that balances the body at its centre.

    The spring (``V_x = V_x0 - A_x y``: gas spring on the displacer, ``A_r``; bounce space
    on the piston, ``A_p``) would have its mean pressure at the centre times
    ``((V_x0 - A_x y)/V_x0)^n``, and the working gas, whose volume changes by ``A_x y``
    with either body, its mean times ``1 + A_x y/V_w`` (isothermal, ``V_w`` its volume at
    mid-stroke). Equal means at the centre then need
    ``p_x0 <- p_x0 (V_x0/(V_x0 - A_x y))^n (1 + A_x y/V_w)``. Iterated cycle by cycle the
    mean positions go to zero, as the linearized model assumes; nothing leaks in a cycle."""
    s = model.scal
    v_w = float(np.sum(model.cell[lay.C_V0]))
    for i_p, i_v, i_a, i_n, mean in (
            (lay.S_PGS0, lay.S_VGS0, lay.S_AR, lay.S_NGS, summary.displacer_mean_position_m),
            (lay.S_PB0, lay.S_VB0, lay.S_AP, lay.S_NB, summary.piston_mean_position_m)):
        if s[i_v] > 0.0 and math.isfinite(mean):
            shift = s[i_a] * mean
            s[i_p] *= (s[i_v] / (s[i_v] - shift)) ** s[i_n] * (1.0 + shift / v_w)


def simulate(engine: Engine, options: NodalOptions | None = None,
             progress: Progress | None = None, physics: str | None = None) -> NodalResult:
    """Run the nodal model until periodic steady state, an event or the cycle budget.

    Returns a :class:`NodalResult` (``collision`` and ``stall`` are results, not
    errors); raises :class:`~freepiston.errors.SolverError` if the state becomes
    non-finite. ``progress(summary, wall_seconds)`` is called after every cycle.
    ``physics`` (``full``, ``matched``) overrides ``options.physics``.
    """
    if physics is not None:
        options = replace(options or NodalOptions(), physics=physics)
    model = build_model(engine, options)
    opt = model.options
    max_cycles = opt.max_cycles or engine.solver.max_cycles
    tol = engine.solver.steady_tolerance if opt.steady_tolerance is None else opt.steady_tolerance
    by_crossing = opt.mode in ("free", "driven_pressure")
    run = _start(model)
    if not by_crossing:
        run.y_start, run.t_start = run.y.copy(), 0.0
    history: list[CycleSummary] = []
    steady = SteadyTest(tol, STEADY_MAX_RATIO, model.options.min_cycles)
    clock = time.perf_counter()
    status, message, event = "not_converged", (
        f"no steady state within {max_cycles} cycles (slow thermal states still drifting: "
        "more --cycles, or `freepiston limit-cycle` finds the steady state by shooting)"), {}
    x0 = max(abs(run.y[model.offset("mech") + lay.M_YD]), 1e-12)
    extrapolate = (SlowModeExtrapolation(model) if opt.extrapolate and opt.stop_at_steady
                   else None)
    since = 0
    while len(history) < max_cycles:
        t_end = run.t + TIMEOUT_PERIODS * run.period if by_crossing else run.t_start + run.period
        seg = _advance(run, by_crossing, t_end)
        if seg.status in ("failed", "max_steps"):
            _fail(run, seg)
        if seg.status == "collision":
            event = {"type": "collision", "body": seg.body, "position_m": seg.position,
                     "time_s": seg.t_event}
            status = "collision"
            message = (f"{seg.body} reached its stroke limit {seg.position:+.4g} m at "
                       f"t = {seg.t_event:.4g} s")
            run.kept.append((seg.times, seg.states))
            break
        if seg.status == "timeout":
            status = "stall"
            message = f"no oscillation: the displacer came to rest by t = {run.t:.4g} s"
            event = {"type": "stall", "time_s": run.t}
            break
        summary = _end_of_cycle(run, by_crossing, history, len(history) + 1, seg.t_event,
                                seg.y_event, seg.times, seg.states)
        if summary is None:
            continue
        if progress is not None:
            progress(summary, time.perf_counter() - clock)
        if model.recentres:
            recentre(model, summary)
        if extrapolate is not None and extrapolate(run):
            steady.reset(min_ratio=extrapolate.ratio)
            run.jumped.append(summary.index)
            since = len(history)  # the jump is no free decay: stall tests restart after it
        if opt.mode == "free" and has_stalled(history[since:], x0):
            status, message = "stall", f"the oscillation decayed to rest (cycle {summary.index})"
            event = {"type": "stall", "time_s": summary.time_s}
            break
        if opt.stop_at_steady and _steady(model, history, steady):
            status, message = PERIODIC, f"periodic steady state after {summary.index} cycles"
            break
    else:
        if not opt.stop_at_steady:
            status, message = "completed", f"ran {max_cycles} cycles"
    if run.jumped:
        message += f" (matrix temperatures extrapolated {len(run.jumped)} times)"
    return _result(model, run, history, status, message, event, time.perf_counter() - clock)


def _result(model: NodalModel, run: RunState, history: list, status: str, message: str, event: dict,
            wall: float) -> NodalResult:
    series = None
    if run.kept:
        ts = np.concatenate([k[0] for k in run.kept])
        ys = np.vstack([k[1] for k in run.kept])
        series = build_series(model, ts, ys) if len(ts) else None
    settings = {"options": model.options.to_dict(), **model.settings,
                "rtol": model.tolerances()[0],
                "atol": model.options.atol if model.options.atol is not None
                else model.engine.solver.atol,
                "states": model.n_physical, "engine_solver": vars(model.engine.solver)}
    if model.recentres:
        settings["spring_charge_pressures_pa"] = {"gas_spring": float(model.scal[lay.S_PGS0]),
                                                  "bounce_space": float(model.scal[lay.S_PB0])}
    return NodalResult(status, model.engine.name, model.options.mode, settings, history, message,
                       event, series, run.steps, run.rejected, wall, run.y.copy(),
                       list(run.jumped))


def integrate(model: NodalModel, y0: np.ndarray, t0: float, t1: float,
              samples: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Integrate the model from ``(t0, y0)`` to ``t1`` (no events but collisions).

    Returns ``(y(t1), sample times, sample states)`` with ``samples`` equally spaced
    samples. With ``t1 - t0`` one period this is the one-period (Poincare) map of
    the physical states ``y[:model.n_physical]`` for shooting methods.
    """
    n = max(samples, 1)
    run = RunState(model, np.array(y0, dtype=float), t=t0, h=(t1 - t0) * 1e-4, period=t1 - t0,
               stepper=Stepper(model, n + 2, MAX_STEPS_PER_CYCLE))
    seg = run.stepper.advance(run.y, t0, run.h, t1, (t1 - t0) / 20.0, sample_start=t0,
                              sample_step=(t1 - t0) / n)
    if seg.status == "collision":
        raise SolverError("collision", f"stroke limit reached at t = {seg.t_event:.6g} s")
    if seg.status != "cycle":
        _fail(run, seg)
    ns = len(seg.times) if samples else 0
    return seg.y_event, seg.times[:ns], seg.states[:ns]

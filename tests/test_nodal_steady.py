"""Periodic steady state of the nodal run: the slow-mode extrapolation of the regenerator
matrix temperatures, exact on a geometric approach and checked against shooting."""

from __future__ import annotations

import json

import numpy as np
import pytest

from engine_files import RE1000_2019, SMALL_CELLS
from freepiston import load_engine
from freepiston.cli import main
from freepiston.limit_cycle import LimitCycleOptions, find_limit_cycle
from freepiston.nodal import NodalOptions, build_model, simulate
from freepiston.nodal.solver import RunState, SlowModeExtrapolation


@pytest.fixture(scope="module")
def re1000():
    return load_engine(RE1000_2019)


@pytest.fixture(scope="module")
def model(re1000):
    return build_model(re1000, NodalOptions(**SMALL_CELLS))


def feed(model, starts: np.ndarray) -> tuple[RunState, list[bool]]:
    """Hand the extrapolation one cycle-start matrix state after another."""
    extrapolate = SlowModeExtrapolation(model)
    run = RunState(model, model.y0.copy())
    jumped = []
    for t_m in starts:
        run.y_start = model.y0.copy()
        run.y_start[extrapolate.span] = t_m
        run.y[extrapolate.span] = t_m
        jumped.append(extrapolate(run))
        if jumped[-1]:
            break
    return run, jumped


def test_geometric_approach_is_jumped_to_its_limit(model):
    limit, q, r = np.array([700.0, 450.0]), np.array([-30.0, 20.0]), 0.99
    starts = limit + np.outer(r ** np.arange(10), q)
    run, jumped = feed(model, starts)
    assert jumped == [False] * 5 + [True]  # six cycle starts: five changes, four ratios
    span = SlowModeExtrapolation(model).span
    np.testing.assert_allclose(run.y_start[span], limit, rtol=1e-12)
    np.testing.assert_allclose(run.y[span], limit, rtol=1e-12)


@pytest.mark.parametrize("ratios", [(0.99, 0.9), (0.9, 0.9), (0.99, -0.99)])
def test_no_jump_off_a_single_slow_mode(model, ratios):
    """Two modes of different ratios (the ratio drifts), a fast mode only, or changes that
    alternate in direction: the approach is not a single slow geometric one."""
    k = np.arange(12)[:, None]
    starts = (600.0 + np.array([10.0, 5.0]) * ratios[0] ** k
              + np.array([-8.0, 12.0]) * ratios[1] ** k)
    _, jumped = feed(model, starts)
    assert not any(jumped)


def test_extrapolated_run_reaches_the_shooting_limit_cycle(re1000):
    """The fixed point is not moved: the run ends on the orbit that shooting finds, in far
    fewer cycles than the plain transient (slow multiplier ~0.99). At the default steady
    tolerance 1e-4: after a jump the steady test takes no faster decay than the jump's
    ratio, so the stop no longer depends on where the last jump falls (before, a round-off
    change moved one by a cycle and the stop from 195 to 179 cycles, 1.9e-4 off in
    amplitude; measured now: 224 cycles, 5.6e-6)."""
    run = simulate(re1000, NodalOptions(**SMALL_CELLS, max_cycles=400))
    plain = simulate(re1000, NodalOptions(**SMALL_CELLS, max_cycles=run.final.index,
                                          extrapolate=False))
    shot = find_limit_cycle(re1000, options=LimitCycleOptions(**SMALL_CELLS))
    assert run.status == "ok" and run.extrapolations >= 1
    jumps = run.to_dict()["extrapolated_after_cycles"]
    assert jumps == sorted(jumps) and len(jumps) == run.extrapolations
    assert jumps[-1] <= run.final.index - 4  # the steady test decided on cycles after it
    assert f"extrapolated {run.extrapolations} times" in run.message
    assert plain.status == "not_converged" and plain.extrapolations == 0
    assert shot.status == "ok" and 0.98 < shot.floquet.max_abs < 1.0
    a, b = run.final, shot.summary
    for key in ("piston_amplitude_m", "displacer_amplitude_m", "power_expansion_w",
                "heat_in_w"):
        assert getattr(a, key) == pytest.approx(getattr(b, key), rel=1e-4)
    # indicated power: a difference of expansion and compression powers, 2.4 times smaller
    assert a.power_indicated_w == pytest.approx(b.power_indicated_w, rel=1e-3)
    assert a.frequency_hz == pytest.approx(b.frequency_hz, rel=1e-5)
    assert a.phase_deg == pytest.approx(b.phase_deg, abs=0.01)
    np.testing.assert_allclose(a.matrix_temperatures_k, b.matrix_temperatures_k, rtol=1e-5)
    # the plain transient is still away from the orbit by more than the extrapolated run
    assert (abs(plain.final.piston_amplitude_m - b.piston_amplitude_m)
            > 10 * abs(a.piston_amplitude_m - b.piston_amplitude_m))


def test_cli_no_extrapolate(capsys):
    """60 cycles of the 1/2/1-cell model: the default run jumps (first after cycle 46),
    ``--no-extrapolate`` does not. Neither is steady in 60 cycles: exit status 2, the
    output printed all the same."""
    args = ["simulate", RE1000_2019, "--cycles", "60", "--quiet", "--json",
            "--set", "solver.regenerator_cells=2"]
    counts = []
    for extra in ([], ["--no-extrapolate"]):
        assert main(args + extra) == 2
        data = json.loads(capsys.readouterr().out)
        assert data["status"] == "not_converged"
        counts.append(data["extrapolations"])
    assert counts[0] >= 1 and counts[1] == 0


def amplitudes(values):
    from types import SimpleNamespace

    return [SimpleNamespace(displacer_amplitude_m=v, piston_amplitude_m=0.5 * v) for v in values]


@pytest.mark.parametrize(("values", "stalled"), [
    (5e-3 * 0.8 ** np.arange(10), True),  # geometric decay to rest
    (5e-3 * (1.0 - 0.01 * np.arange(10) ** 2), True),  # accelerating collapse
    (5.27e-3 + 1e-3 * 0.99 ** np.arange(10), False),  # slow approach to a finite stroke
    # after an extrapolation (measured, mm): a ripple in the decrements, no collapse
    (1e-3 * np.array([3.31, 3.284, 3.232, 3.207, 3.196, 3.19, 3.186, 3.183, 3.179, 3.175]),
     False),
])
def test_stall_test_separates_decay_from_slow_decline(values, stalled):
    from freepiston.nodal.solver import has_stalled

    assert has_stalled(amplitudes(values), x0=1e-4) == stalled


def test_heavy_load_settles_on_the_small_limit_cycle_shooting_finds(re1000):
    """At 6000 N s/m (one regenerator cell) the strokes fall from 7.5 mm for hundreds of
    cycles; the plain run's stall test once read that as a decay to rest. Shooting finds a
    stable small limit cycle there, and the extrapolated run settles on it. Without the
    working spaces' wall heat transfer: with it the run from rest comes to rest at this
    load (by 1.1 s) while shooting still finds a stable small cycle, so the slow decay this
    test is about is not there."""
    from dataclasses import replace

    heavy = re1000.with_changes(load=replace(re1000.load, damping=6000.0))
    shot = find_limit_cycle(heavy, options=LimitCycleOptions(regenerator_cells=1,
                                                             wall_heat_transfer=False))
    assert shot.status == "ok" and shot.stable
    run = simulate(heavy, NodalOptions(regenerator_cells=1, max_cycles=1500,
                                       wall_heat_transfer=False))
    assert run.status == "ok", run.message
    assert run.final.displacer_amplitude_m == pytest.approx(
        shot.summary.displacer_amplitude_m, rel=1e-3)
    assert run.final.displacer_amplitude_m < 0.15 * max(
        c.displacer_amplitude_m for c in run.cycles)  # small against the start-up peak


def test_fixed_cycle_runs_keep_the_plain_transient(re1000):
    """``stop_at_steady=False`` (``--no-steady``): the asked-for cycles of the transient
    itself, without jumps, even past the point where the steady run would jump."""
    run = simulate(re1000, NodalOptions(**SMALL_CELLS, max_cycles=80, stop_at_steady=False))
    assert run.status == "completed" and run.extrapolations == 0
    steady = simulate(re1000, NodalOptions(**SMALL_CELLS, max_cycles=80))
    assert steady.extrapolations >= 1

"""Limit cycles by shooting: agreement with long integration, Floquet multipliers,
warm starts, continuation and error handling (small models: 1 + 2 + 1 cells)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import freepiston as fp
from engine_files import RE1000_2019, SMALL_CELLS
from freepiston.engine import engine_to_raw
from freepiston.errors import EngineInputError
from freepiston.limit_cycle import (
    LimitCycle,
    LimitCycleOptions,
    continue_limit_cycles,
    find_limit_cycle,
    floquet_multipliers,
    steady_by_integration,
)
from freepiston.limit_cycle.floquet import crossing_kind, fold_test

SMALL = LimitCycleOptions(**SMALL_CELLS)
KEYS = ("status", "frequency_hz", "piston_amplitude_m", "displacer_amplitude_m", "stroke_ratio",
        "phase_deg", "power_indicated_w", "power_useful_w", "power_dissipated_w", "heat_in_w",
        "efficiency", "floquet_max_abs", "stable")


@pytest.fixture(scope="module")
def re1000() -> fp.Engine:
    """re1000 with sealed gas springs: without the centering ports, whose slow mode
    (multiplier ~0.9994) would take the brute-force reference ~10^4 cycles."""
    raw = engine_to_raw(fp.load_engine(RE1000_2019))
    for volume in ("gas_spring", "bounce_space"):
        raw[volume].pop("leak_time_constant", None)
    return fp.load_engine(raw)


@pytest.fixture(scope="module")
def cycle(re1000) -> LimitCycle:
    result = find_limit_cycle(re1000, options=SMALL)
    assert result.status == "ok", result.message
    return result


def test_shooting_matches_long_integration(re1000, cycle):
    reference = steady_by_integration(re1000, SMALL, tolerance=1e-5, max_cycles=3000)
    assert reference.status == "ok", reference.message
    assert reference.iterations > 300  # the slow thermal transient shooting does not integrate
    a, b = cycle.summary, reference.summary
    for key in ("piston_amplitude_m", "displacer_amplitude_m"):
        assert getattr(a, key) == pytest.approx(getattr(b, key), rel=1e-4)
    assert a.frequency_hz == pytest.approx(b.frequency_hz, rel=1e-5)
    assert a.phase_deg == pytest.approx(b.phase_deg, abs=1e-2)
    assert a.power_indicated_w == pytest.approx(b.power_indicated_w, rel=1e-3)


def test_converged_cycle_is_periodic_and_conserves_charge(cycle):
    assert cycle.residual < cycle.options.tolerance
    n_cells = 6  # 1 + 2 + 1 exchanger cells and the two working spaces
    assert cycle.summary.mass_total_kg == pytest.approx(cycle.state[:n_cells].sum(), rel=1e-12)
    assert 0.0 < cycle.summary.piston_amplitude_m < 0.0165
    assert cycle.period == pytest.approx(1.0 / cycle.summary.frequency_hz, rel=1e-12)


def test_floquet_trivial_multipliers(cycle):
    fl = cycle.floquet
    assert fl.mass == pytest.approx(1.0, abs=1e-12)  # RK4 and its tangent conserve mass
    # phase mode: eigenvector along the orbit; 1 to the accuracy of the discrete map, whose
    # steps at flow reversals are divided (docs/limit-cycles.md, "Accuracy")
    assert abs(fl.phase - 1.0) < 1e-6
    assert fl.phase_alignment > 0.99
    assert np.all(np.abs(fl.nontrivial - 1.0) > abs(fl.phase - 1.0))
    assert cycle.stable == (fl.max_abs < 1.0)
    assert cycle.stable and 0.9 < fl.max_abs < 1.0  # slow regenerator mode close to 1


def test_monodromy_is_the_derivative_of_the_map(re1000, cycle):
    # the tangent-linear RK4 against central differences of the map itself (step 1e-6 of the
    # nominal sizes), along a random direction and in the period
    from freepiston.limit_cycle import build_system
    from freepiston.limit_cycle.shooting import Shooting

    system = build_system(re1000, SMALL.cells)
    shooting = Shooting(system, SMALL)
    shooting.grid = cycle.grid
    x, s, act = cycle.state[system.active], shooting.s, system.active
    dx, dt = cycle.derivatives
    v = np.random.default_rng(3).normal(size=shooting.m)
    v /= np.linalg.norm(v)
    d = 1e-6
    plus, minus = (shooting.run(x + e * v * s, cycle.period)[1][act] for e in (d, -d))
    assert np.linalg.norm(dx @ v - (plus - minus) / (2 * d) / s) < 1e-6
    plus, minus = (shooting.run(x, cycle.period * (1 + e))[1][act] for e in (d, -d))
    assert np.linalg.norm(dt - (plus - minus) / (2 * d) / s) < 1e-6 * np.linalg.norm(dt)


def test_switch_grid_divides_the_steps_at_switches():
    from freepiston.limit_cycle.shooting import base_steps, covers, switch_grid

    grid = switch_grid(100, np.array([0.255, 0.999]), 8, 0.02)
    steps = np.diff(grid)
    assert grid[0] == 0.0 and grid[-1] == 1.0 and np.all(steps > 0.0)
    assert base_steps(grid) == 100
    assert steps[np.searchsorted(grid, 0.255) - 1] == pytest.approx(1e-2 / 8)
    assert steps[0] == pytest.approx(1e-2 / 8)  # the window of 0.999 wraps around
    assert steps[np.searchsorted(grid, 0.5) - 1] == pytest.approx(1e-2)
    assert covers(grid, np.array([0.257]), 0.02) and not covers(grid, np.array([0.5]), 0.02)


def test_centering_leaks_conserve_the_total_gas_mass():
    # with leaks the gas spring and bounce space exchange gas with the working space:
    # the conserved mass (the left eigenvector with multiplier 1) includes them
    engine = fp.load_engine(RE1000_2019, overrides={"bounce_space.leak_time_constant": 0.5,
                                                 "gas_spring.leak_time_constant": 0.5})
    result = find_limit_cycle(engine, options=SMALL)
    assert result.status == "ok", result.message
    assert result.floquet.mass == pytest.approx(1.0, abs=1e-12)
    assert abs(result.floquet.phase - 1.0) < 1e-6
    # centred: the piston swings about mid-stroke
    assert result.max_abs_displacement[0] < 1.2 * result.summary.piston_amplitude_m


def test_warm_start_reuses_the_cycle(re1000, cycle):
    again = find_limit_cycle(re1000, guess=cycle)
    assert again.status == "ok" and again.iterations == 0
    assert again.summary.piston_amplitude_m == pytest.approx(cycle.summary.piston_amplitude_m,
                                                             rel=1e-9)


def test_to_dict_has_sweep_keys_and_is_json(cycle):
    data = cycle.to_dict()
    assert set(KEYS) <= set(data)
    json.dumps(data, allow_nan=False)
    assert data["stable"] is True and data["floquet_max_abs"] < 1.0


def test_continuation_follows_the_load(re1000, cycle):
    seen = []
    values = [560.0, 580.0, 600.0]
    results = continue_limit_cycles(re1000, "load.damping", values,
                                    progress=lambda i, v, c: seen.append(v), options=SMALL)
    assert seen == values
    assert [c.status for c in results] == ["ok"] * 3
    assert [c.parameter for c in results] == values
    amps = [c.summary.piston_amplitude_m for c in results]
    assert amps[0] > amps[1] > amps[2]  # more damping, smaller stroke
    assert amps[1] == pytest.approx(cycle.summary.piston_amplitude_m, rel=1e-6)
    assert all(c.iterations <= 8 for c in results[1:])


def test_failed_newton_is_a_status_not_nan(re1000, cycle):
    opt = LimitCycleOptions(**SMALL_CELLS, tolerance=1e-300, max_iterations=1)
    result = find_limit_cycle(re1000, guess=cycle, options=opt)
    assert result.status == "not_converged"
    assert result.iterations == 1 and math.isfinite(result.residual)
    data = result.to_dict()
    json.dumps(data, allow_nan=False)
    assert data["piston_amplitude_m"] is None


def test_a_failed_warm_start_restarts_cold(re1000, cycle):
    from freepiston.limit_cycle.continuation import continue_from
    from freepiston.studies.methods import limit_cycle_data

    opt = LimitCycleOptions(**SMALL_CELLS, tolerance=1e-300, max_iterations=1,
                            max_warmup_cycles=25)
    result = continue_from(re1000, cycle, opt)
    assert result.status == "not_converged"
    assert result.events and result.events[0].startswith("branch_lost: ")
    # a cycle beyond a stroke limit is still on the branch: the next sweep point starts there
    beyond = LimitCycle("collision", "", period=cycle.period, state=cycle.state)
    assert limit_cycle_data(beyond, state=True)["state"] is beyond
    assert "state" not in limit_cycle_data(result, state=True)


def test_stall_with_a_cool_heater():
    with pytest.warns(fp.errors.EngineWarning, match="heater.wall_temperature"):  # unusual
        engine = fp.load_engine(RE1000_2019, overrides={"heater.wall_temperature": 330.0})
    result = find_limit_cycle(engine, options=SMALL)
    assert result.status == "stall", result.message


@pytest.mark.parametrize("bad", [{"tolerance": -1.0}, {"max_iterations": 0},
                                 {"steps_per_period": 3}, {"fd_step": math.nan},
                                 {"switch_stability": 3.0}, {"derivatives": "complex"}])
def test_bad_options(bad):
    with pytest.raises(EngineInputError):
        LimitCycleOptions(**bad)


def test_bad_input(re1000):
    with pytest.raises(EngineInputError):
        find_limit_cycle(RE1000_2019)  # type: ignore[arg-type]
    with pytest.raises(EngineInputError):
        find_limit_cycle(re1000, options={"tolerance": 1e-9})  # type: ignore[arg-type]
    with pytest.raises(EngineInputError):
        continue_limit_cycles(re1000, "load.damping", [])
    with pytest.raises(EngineInputError):
        continue_limit_cycles(re1000, "load.no_such_field", [1.0], options=SMALL)
    with pytest.raises(EngineInputError, match="face_temperature"):
        find_limit_cycle(re1000, options=LimitCycleOptions(face_temperature="central"))


def _conserving_map(values: list[complex]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A 5x5 map with a conserved sum (left eigenvector w), a unit phase mode f and the
    given other eigenvalues, in a non-orthogonal basis."""
    rng = np.random.default_rng(1)
    w = np.array([1.0, 1.0, 1.0, 0.0, 0.0])
    basis = rng.normal(size=(5, 5))
    basis[:, 0] = [0.2, 0.3, 0.5, 0.1, -0.4]  # the mass direction: w^T b0 = 1
    for k in range(1, 5):
        basis[:, k] -= (w @ basis[:, k]) * basis[:, 0] / (w @ basis[:, 0])  # w^T bk = 0
    diag = np.diag([1.0, 1.0, *values])
    diag[1, 0] = 0.3  # Jordan coupling: a mass change also shifts the phase
    m = basis @ diag @ np.linalg.inv(basis)
    return m, basis[:, 1], w


def test_floquet_synthetic():
    m, f, w = _conserving_map([0.5, -0.2, 0.9])
    fl = floquet_multipliers(m, f, w)
    assert fl.phase == pytest.approx(1.0, abs=1e-12)
    assert fl.mass == pytest.approx(1.0, abs=1e-12)
    assert sorted(fl.nontrivial.real) == pytest.approx([-0.2, 0.5, 0.9])
    assert fl.stable and fl.max_abs == pytest.approx(0.9)
    unstable = floquet_multipliers(*_conserving_map([0.5, -0.2, 1.1]))
    assert not unstable.stable
    assert crossing_kind(fl, unstable) == "fold"
    assert fold_test(fl) * fold_test(unstable) < 0.0
    doubling = floquet_multipliers(*_conserving_map([0.5, -1.2, 0.9]))
    assert crossing_kind(fl, doubling) == "period_doubling"
    assert crossing_kind(fl, fl) is None


def test_continuation_reports_a_stability_change():
    from freepiston.limit_cycle.continuation import note_changes

    stable = LimitCycle("ok", "", floquet=floquet_multipliers(*_conserving_map([0.5, 0.2, 0.9])))
    unstable = LimitCycle("ok", "", floquet=floquet_multipliers(*_conserving_map([0.5, 0.2, 1.1])))
    note_changes(stable, unstable)
    assert unstable.events and unstable.events[0].startswith("stability_lost: fold")
    collided = LimitCycle("collision", "piston beyond its stroke limit")
    note_changes(unstable, collided)
    assert collided.events == ["collision: piston beyond its stroke limit"]


def test_fold_and_hopf_estimates():
    from freepiston.limit_cycle.continuation import fold_estimate, hopf_estimate, lost_branch
    from freepiston.limit_cycle.floquet import FloquetResult

    def at(mu: float) -> LimitCycle:
        fl = FloquetResult(np.array([mu + 0j, 0.5 + 0.1j, 0.5 - 0.1j]), 1.0 + 0j, 1.0, 1.0)
        return LimitCycle("ok", "", floquet=fl)

    branch = [(1.0, at(0.90)), (2.0, at(0.95))]
    assert fold_estimate(branch) == pytest.approx(3.0)
    assert fold_estimate(branch[::-1]) is None  # moving away from +1: no fold ahead
    assert lost_branch(branch, branch, "load.damping", 2.8).startswith("fold: ")
    assert lost_branch(branch, branch, "load.damping", 2.2).startswith("branch_lost: ")

    shrinking = [(445.0, cycle_with_amplitude(2.5e-4)), (440.0, cycle_with_amplitude(1.5e-4))]
    assert hopf_estimate(shrinking) == pytest.approx(440.0 - 5.0 * 2.25 / 4.0)
    assert hopf_estimate(shrinking[::-1]) is None
    assert lost_branch(shrinking, shrinking, "heater.wall_temperature", 430.0).startswith(
        "stall_onset: ")


def cycle_with_amplitude(amplitude: float) -> LimitCycle:
    from types import SimpleNamespace

    return LimitCycle("ok", "", summary=SimpleNamespace(displacer_amplitude_m=amplitude))


def test_cli_limit_cycle_json(capsys):
    import json

    from freepiston.cli import main

    code = main(["limit-cycle", RE1000_2019, "--json", "--set", "solver.regenerator_cells=2"])
    assert code == 0
    data = json.loads(capsys.readouterr().out)["shooting"]
    assert data["status"] == "ok" and data["stable"] is True
    assert 25.0 < data["frequency_hz"] < 40.0
    assert 0.0 < data["piston_amplitude_m"] < 0.0165
    assert main(["limit-cycle", RE1000_2019, "--set", "solver.regenerator_cells=0"]) == 2

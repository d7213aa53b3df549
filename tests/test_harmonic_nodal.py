"""Harmonic balance on the nodal model: against shooting on the same model (whatever the
engine file holds: the comparison is made in the test), Hill's multipliers against
shooting's Floquet multipliers, the balances of the converged cycle, convergence in N
and M, the kinematic Schmidt limit, and the ``periodic`` command (small models: 1 + 2 +
1 cells)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import freepiston as fp
from engine_files import SMALL_CELLS, SMALL_CELLS_ARGS
from freepiston.cli import main
from freepiston.cli.limit_cycle import KEYS
from freepiston.errors import EngineInputError
from freepiston.harmonic import HarmonicOptions, PeriodicState, find_periodic_state
from freepiston.harmonic.convergence import ConvergenceRow, coarsest_within, grid_convergence
from freepiston.limit_cycle import LimitCycleOptions, find_limit_cycle
from freepiston.physics.schmidt import schmidt_cycle
from freepiston.studies.methods import PointInput, make_method

SMALL = HarmonicOptions(harmonics=8, **SMALL_CELLS)


@pytest.fixture(scope="module")
def re1000() -> fp.Engine:
    return fp.load_engine("re1000")


@pytest.fixture(scope="module")
def shooting(re1000):
    cycle = find_limit_cycle(re1000, options=LimitCycleOptions(**SMALL_CELLS))
    assert cycle.status == "ok", cycle.message
    return cycle


@pytest.fixture(scope="module")
def balance(re1000) -> PeriodicState:
    state = find_periodic_state(re1000, SMALL)
    assert state.status == "ok", state.message
    return state


@pytest.fixture(scope="module")
def by_harmonics(re1000, balance) -> dict[int, PeriodicState]:
    out = {8: balance}
    for n in (2, 4, 16):
        out[n] = find_periodic_state(re1000, HarmonicOptions(harmonics=n, stability=False,
                                                             **SMALL_CELLS))
        assert out[n].status == "ok", out[n].message
    return out


def test_agrees_with_shooting(balance, shooting):
    """The same right-hand side, the same periodic orbit: to the truncation of N = 8."""
    a, b = balance.summary, shooting.summary
    assert balance.frequency == pytest.approx(shooting.frequency, rel=1e-4)
    for key in ("piston_amplitude_m", "displacer_amplitude_m"):
        assert getattr(a, key) == pytest.approx(getattr(b, key), rel=1e-3)
    assert a.phase_deg == pytest.approx(b.phase_deg, abs=0.05)
    for key in ("power_indicated_w", "heat_in_w", "power_dissipated_w"):
        assert getattr(a, key) == pytest.approx(getattr(b, key), rel=3e-3)
    for key in ("piston_mean_position_m", "displacer_mean_position_m"):
        assert getattr(a, key) == pytest.approx(getattr(b, key), rel=2e-3,
                                                abs=1e-3 * b.piston_amplitude_m)


def test_hill_multipliers_match_shooting_floquet(balance, shooting):
    hill, floquet = balance.floquet, shooting.floquet
    assert balance.stable == shooting.stable
    assert hill.mass == pytest.approx(1.0, abs=1e-9)  # the conserved charge
    assert hill.phase_alignment > 0.99
    assert abs(hill.phase - 1.0) < 0.02  # truncation of N = 8 (1e-8 on van der Pol at N = 32)
    # the moduli (what stability depends on); the argument of a complex pair near the
    # real axis is the sensitive part of a multiplier
    assert np.abs(hill.nontrivial[:4]) == pytest.approx(np.abs(floquet.nontrivial[:4]),
                                                        abs=5e-3)
    assert balance.floquet_max_abs == pytest.approx(shooting.floquet_max_abs, abs=2e-3)


def test_converged_cycle_balances_mass_and_energy(balance):
    s = balance.summary
    charge = sum(s.mass_mean.values())
    assert s.mass_total_kg == pytest.approx(charge, rel=1e-9)
    # heat in - heat out + regenerator + leaks = indicated power: closes on the periodic orbit
    assert abs(s.energy_closure) < 1e-3
    assert balance.residual < SMALL.tolerance
    assert balance.period == pytest.approx(1.0 / s.frequency_hz, rel=1e-12)


def test_converges_in_harmonics(by_harmonics):
    ref = by_harmonics[16].summary
    errors = {n: max(abs(getattr(by_harmonics[n].summary, k) / getattr(ref, k) - 1.0)
                     for k in ("power_indicated_w", "heat_in_w", "piston_amplitude_m",
                               "displacer_amplitude_m", "frequency_hz"))
              for n in (2, 4, 8)}
    assert errors[2] > errors[4] > errors[8]
    assert errors[8] < 2e-3


def test_one_harmonic_is_the_equivalent_linearization(re1000, by_harmonics):
    """N = 1: one harmonic in every state (the describing function of each cell's laws);
    a few percent from the converged cycle, the power first (its harmonics carry work)."""
    one = find_periodic_state(re1000, HarmonicOptions(harmonics=1, stability=False, **SMALL_CELLS))
    assert one.status == "ok", one.message
    assert all(len(c["amplitude"]) == 1 for c in one.content.values())
    ref = by_harmonics[16].summary
    assert one.summary.piston_amplitude_m == pytest.approx(ref.piston_amplitude_m, rel=0.05)
    assert one.frequency == pytest.approx(by_harmonics[16].frequency, rel=0.01)


def test_approaches_shooting_as_harmonics_and_samples_grow(re1000, balance, shooting):
    """The kinks of the right-hand side (flow reversals, the tube law) make the convergence
    algebraic and not monotone, a few 1e-4 at N = 8; at N = 24, M = 8N the two solvers'
    cycles agree to the accuracy of shooting's map."""
    fine = find_periodic_state(re1000, HarmonicOptions(harmonics=24, samples=192,
                                                       stability=False, **SMALL_CELLS))
    assert fine.status == "ok", fine.message
    keys = ("power_indicated_w", "heat_in_w", "piston_amplitude_m", "displacer_amplitude_m")

    def error(state):
        return max(abs(getattr(state.summary, k) / getattr(shooting.summary, k) - 1.0)
                   for k in keys)

    assert error(fine) < 2e-4
    assert error(fine) < error(balance)
    assert fine.frequency == pytest.approx(shooting.frequency, rel=1e-5)


def test_harmonic_content_of_motions_and_pressures(balance):
    content = balance.content
    assert set(content) == {"piston_m", "displacer_m", "pressure_expansion_pa",
                            "pressure_compression_pa"}
    s = balance.summary
    assert content["piston_m"]["amplitude"][0] == pytest.approx(s.piston_amplitude_m, rel=1e-9)
    assert content["displacer_m"]["phase_deg"][0] == pytest.approx(0.0, abs=1e-6)  # section
    for c in content.values():
        assert len(c["amplitude"]) == 8
        assert max(c["amplitude"][1:]) < 0.1 * c["amplitude"][0]
    assert content["pressure_compression_pa"]["mean"] == pytest.approx(s.pressure_mean_pa,
                                                                       rel=1e-9)


def test_kinematic_isothermal_limit_is_schmidt(re1000):
    """Prescribed sinusoids, isothermal cells, no friction, inertance / 100: Schmidt's work
    and pressure swing (as the nodal time-domain test of the same limit)."""
    xp, xd, phi, freq = 0.008, 0.008, math.radians(60.0), 30.0
    opt = HarmonicOptions(harmonics=8, mode="kinematic", thermal="isothermal",
                          friction_scale=0.0, inertance_scale=1e-2, frequency=freq,
                          piston_amplitude=xp, displacer_amplitude=xd, phase=phi,
                          stability=False, **SMALL_CELLS)
    state = find_periodic_state(re1000, opt)
    assert state.status == "ok", state.message
    ref = schmidt_cycle(re1000, xp, xd, phi, freq)
    s = state.summary
    assert state.frequency == pytest.approx(freq, rel=1e-12)
    assert s.power_expansion_w / freq == pytest.approx(ref.expansion_work, rel=1e-4)
    assert s.power_compression_w / freq == pytest.approx(ref.compression_work, rel=1e-4)
    assert s.pressure_amplitude_pa == pytest.approx(ref.pressure_amplitude, rel=1e-4)
    assert s.heat_expansion_w == pytest.approx(s.power_expansion_w, rel=1e-9)


def test_warm_start_from_a_solution(re1000, balance):
    again = find_periodic_state(re1000, SMALL, guess=balance)
    assert again.status == "ok"
    assert again.tried == ["Newton from the given solution: converged"]
    assert again.summary.power_indicated_w == pytest.approx(balance.summary.power_indicated_w,
                                                            rel=1e-8)


def test_bad_options_name_the_field():
    with pytest.raises(EngineInputError, match=r"harmonic\.harmonics"):
        HarmonicOptions(harmonics=0)
    with pytest.raises(EngineInputError, match=r"harmonic\.samples.*2N \+ 1 = 9"):
        HarmonicOptions(harmonics=4, samples=8)
    with pytest.raises(EngineInputError, match=r"harmonic\.mode"):
        HarmonicOptions(mode="pressure")
    with pytest.raises(EngineInputError, match=r"harmonic\.physics"):
        HarmonicOptions(physics="ideal")
    with pytest.raises(EngineInputError, match=r"harmonic\.drive_pressure.*not zero"):
        HarmonicOptions(mode="driven_pressure")


def test_periodic_command_json(capsys):
    argv = ["periodic", "re1000", "--harmonics", "4", "--no-stability", "--json",
            *SMALL_CELLS_ARGS]
    assert main(argv) == 0
    out = json.loads(capsys.readouterr().out)
    data = out["harmonic_balance"]
    assert set(KEYS) <= set(data)
    assert data["status"] == "ok" and data["harmonics"] == 4 and data["samples"] == 16
    assert data["method"] == "harmonic_balance"
    assert len(data["harmonic_content"]["pressure_compression_pa"]["amplitude"]) == 4
    assert data["floquet_max_abs"] is None and out["harmonic_balance_s"] > 0.0


def test_periodic_command_rejects_bad_input(capsys):
    assert main(["periodic", "re1000", "--harmonics", "3", "--samples", "6"]) == 2
    err = capsys.readouterr().err
    assert "harmonic.samples" in err and "Traceback" not in err


def test_multiplier_list_is_consistent(balance):
    fl = balance.floquet
    assert np.all(np.diff(np.abs(fl.nontrivial)) <= 0.0)
    assert balance.multipliers.size == fl.nontrivial.size + 2


def test_convergence_study_tabulates_grids_and_harmonics(re1000, balance):
    study = grid_convergence(re1000, grids=((1, 1, 1), (1, 2, 1)), harmonics=(4, 8))
    assert [(r.cells, r.harmonics) for r in study.rows] == [((1, 1, 1), 4), ((1, 2, 1), 4),
                                                            ((1, 2, 1), 8)]
    assert (study.reference.cells, study.reference.harmonics) == ((1, 2, 1), 8)
    # the reference row is the solve of the other tests (same model, N and M)
    assert study.reference.figures["power_indicated_w"] == pytest.approx(
        balance.summary.power_indicated_w, rel=1e-9)
    assert all(v == 0.0 for v in study.reference.differences.values())
    coarse = study.rows[0].differences["power_indicated_w"]
    assert abs(coarse) > study.tolerance  # one regenerator cell is far from two
    assert study.converged is None  # the reference is not named; the coarser grid is off


def test_converged_grid_is_the_coarsest_with_every_finer_one_within():
    def row(cells, power, heat):
        return ConvergenceRow(cells, 10, "ok", 0.0, differences={"power_indicated_w": power,
                                                                 "heat_in_w": heat})

    rows = [row((1, 2, 1), 0.001, 0.0), row((1, 4, 1), 0.05, 0.0), row((2, 8, 2), 0.004, 0.009),
            row((3, 16, 3), 0.0, 0.0)]
    assert coarsest_within(rows, 0.01) == (2, 8, 2)  # the first grid is close by chance
    assert coarsest_within(rows, 0.001) == (3, 16, 3)
    rows[-1].differences["heat_in_w"] = None  # the finest grid failed: nothing is converged
    assert coarsest_within(rows, 0.01) is None


def test_convergence_command_rejects_bad_grids(capsys):
    assert main(["convergence", "re1000", "--grids", "1/2,1/4/1"]) == 2
    err = capsys.readouterr().err
    assert "--grids" in err and "3 positive integers" in err and "Traceback" not in err


def test_sweep_method_continues_from_the_previous_point():
    method = make_method("harmonic")
    method.check()
    small = {f"solver.{k}": v for k, v in SMALL_CELLS.items()}
    rows, base = [], fp.load_engine("re1000").load.damping
    for damping in (base, 1.02 * base):
        overrides = {**small, "load.damping": damping}
        engine = fp.load_engine("re1000", overrides=overrides)
        warm = {**rows[-1], "parameter": "load.damping", "value": base} if rows else None
        rows.append(method.evaluate(PointInput(engine, "re1000", overrides), warm))
    assert [r["status"] for r in rows] == ["ok", "ok"]
    assert rows[1]["state"].tried == [
        "Newton from the branch's tangent at the previous point: converged"]
    assert [r["branch"] for r in rows] == [1, 1] and rows[1]["events"] == ""
    # more load damping, less stroke
    assert rows[1]["piston_amplitude_m"] < rows[0]["piston_amplitude_m"]
    assert make_method("harmonic", physics="matched").options.physics == "matched"


def test_engine_that_cannot_run_is_a_stall():
    """A heater at 450 K: the oscillation dies away. Every start is tried and listed, and
    the free run ends at rest."""
    cold = fp.load_engine("re1000", overrides={"heater.wall_temperature": "450 K"})
    state = find_periodic_state(cold, HarmonicOptions(harmonics=4, **SMALL_CELLS))
    assert state.status == "stall" and state.summary is None
    assert state.tried[0].startswith("Newton from the onset mode from N = 3")
    assert state.tried[-1].startswith("free run from rest: the displacer came to rest")
    assert state.to_dict()["power_indicated_w"] is None


def test_warm_start_from_fewer_harmonics(re1000, by_harmonics, balance):
    again = find_periodic_state(re1000, SMALL, guess=by_harmonics[4])
    assert again.tried == ["Newton from the given solution: converged"]
    assert again.summary.heat_in_w == pytest.approx(balance.summary.heat_in_w, rel=1e-8)


def test_the_four_solvers_share_one_result_contract(re1000, shooting, balance):
    """Linearized, nodal, shooting and harmonic balance: one protocol, every key of
    ``RESULT_KEYS`` in each JSON, one status word for a periodic state, and the sweep row
    read from any of them the same way (no asking which solver made it)."""
    from freepiston.linearized.solver import steady
    from freepiston.nodal import NodalOptions, simulate
    from freepiston.results import PERIODIC, RESULT_KEYS, SolverResult
    from freepiston.studies.methods import row_of

    nodal = simulate(re1000, NodalOptions(max_cycles=2, stop_at_steady=False, **SMALL_CELLS))
    results = {"linearized": steady(re1000), "nodal": nodal, "nonlinear_shooting": shooting,
               "harmonic_balance": balance}
    for method, result in results.items():
        assert isinstance(result, SolverResult)
        data = result.to_dict()
        assert set(RESULT_KEYS) <= set(data), (method, set(RESULT_KEYS) - set(data))
        assert data["method"] == method
        assert row_of(result)["status"] == result.status
    assert {results[m].status for m in ("linearized", "nonlinear_shooting",
                                        "harmonic_balance")} == {PERIODIC}
    assert nodal.status == "completed" and nodal.to_dict()["periodic"] is False
    # the same periodic state by two methods: the shared figures agree
    a, b = shooting.to_dict(), balance.to_dict()
    for key in ("frequency_hz", "temperature_expansion_k", "temperature_compression_k"):
        assert a[key] == pytest.approx(b[key], rel=1e-3), key

"""Grid convergence of the nodal model (docs/nodal.md, section 10; docs/harmonic.md, section 5).

At a prescribed motion (thermodynamics without the dynamics' feedback) the periodic state
must converge as the regenerator is refined: the heat that static conduction brings to the
gas is the closed form of the solids bonded to the hot and cold ends whatever the cells,
and the power's changes shrink at least as fast as first order. A start interpolated from
another grid (``harmonic/regrid.py``) changes how Newton gets there, not where. The bundled
engines' own grids (their ``[solver]`` tables) keep their promises for the free engine: within
1 % of a finer grid in power and heat in, and the RE-1000's calibration made on that grid.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import freepiston as fp
from engine_files import coarse_engine
from freepiston import load_engine
from freepiston.cli import harmonic as cli_harmonic
from freepiston.cli import main
from freepiston.harmonic import HarmonicOptions, find_periodic_state, regrid
from freepiston.harmonic.convergence import ConvergenceRow, ConvergenceStudy
from freepiston.physics.conduction import conduction_paths
from freepiston.studies.targets import DEFAULT_TOLERANCE

KINEMATIC = dict(harmonics=3, stability=False, mode="kinematic", frequency=38.84,
                 piston_amplitude=0.014, displacer_amplitude=0.0123, phase=math.radians(40.0))
REGENERATOR = (2, 4, 8, 16, 32)


@pytest.fixture(scope="module")
def re1000() -> fp.Engine:
    return fp.load_engine("re1000")


@pytest.fixture(scope="module")
def ladder(re1000):
    """Kinematic periodic states on 1/n/1 cells, n = 2 to 32."""
    states = [find_periodic_state(re1000, HarmonicOptions(
        **KINEMATIC, heater_cells=1, regenerator_cells=n, cooler_cells=1)) for n in REGENERATOR]
    assert [s.status for s in states] == ["ok"] * len(states), [s.tried for s in states]
    return states


def test_static_conduction_to_the_gas_does_not_grow_with_the_cells(re1000, ladder):
    """The gas holds the matrix near its own temperature, which at the hot end is below the
    heater wall's; a link from the wall to the first node over half a cell carried that
    difference over a length shrinking with the cell count (172 W on 4 cells, 688 W on 32
    before). The heat conducted from the source is the bypass's closed form on every grid."""
    bypass = conduction_paths(re1000).bypass * (re1000.hot_temperature
                                                 - re1000.cold_temperature)
    for state in ladder:
        assert state.summary.heat_conduction_w == pytest.approx(bypass, rel=1e-12)


def test_power_and_heat_converge_in_the_regenerator_cells(ladder):
    """Each doubling changes the indicated power and heat in by at most half the previous
    change (first order or better), and the last change is below 1 %."""
    for key in ("power_indicated_w", "heat_in_w"):
        values = np.array([getattr(s.summary, key) for s in ladder])
        steps = np.abs(np.diff(values))
        assert np.all(steps[1:] <= 0.5 * steps[:-1]), (key, values)
        assert steps[-1] < 0.01 * abs(values[-1]), (key, values)


def test_a_start_from_another_grid_reaches_the_same_state(re1000, ladder):
    """The 1/4/1 solution interpolated onto 1/8/1 (and the 1/16/1 one onto 1/8/1, coarsening)
    as the guess: Newton converges from it to the cold solve's state."""
    cold = ladder[2]
    opt = cold.options
    for guess in (ladder[1], ladder[3]):
        warm = find_periodic_state(re1000, opt, guess=guess)
        assert warm.tried == ["Newton from the given solution: converged"]
        assert warm.summary.power_indicated_w == pytest.approx(
            cold.summary.power_indicated_w, rel=1e-7)
        assert warm.summary.heat_in_w == pytest.approx(cold.summary.heat_in_w, rel=1e-7)


def test_coarser_grids_of_a_cold_start():
    assert regrid.coarser((1, 4, 1)) is None
    assert regrid.coarser((3, 32, 3)) == (1, 16, 1)
    assert regrid.coarser((8, 4, 8)) == (4, 4, 4)
    assert regrid.coarser((1, 5, 1)) == (1, 4, 1)


def test_a_grid_without_a_cycle_says_why_and_fails(monkeypatch, capsys):
    """A row with no periodic state (here: the start's free run hit a stop) prints what was
    tried instead of blank figures, and the command exits 2."""
    figures = {"power_indicated_w": 2500.0, "heat_in_w": 7000.0, "piston_amplitude_m": 0.014,
               "displacer_amplitude_m": 0.012, "frequency_hz": 38.8}
    ok = ConvergenceRow((1, 4, 1), 8, "ok", 0.1, figures,
                        {k: 0.0 for k in figures})
    failed = ConvergenceRow((1, 64, 1), 8, "collision", 31.6, message=(
        "stroke limit reached in the free run (cycle 3); Newton from the onset mode from "
        "N = 3: residual 0.2 after 30 Newton iterations (at N = 3)"))
    study = ConvergenceStudy([ok, failed], ok, 0.01, None)
    monkeypatch.setattr(cli_harmonic, "grid_convergence", lambda *a, **k: study)
    assert main(["convergence", "re1000", "--grids", "1/4/1,1/64/1"]) == 2
    out, err = capsys.readouterr()
    row = next(line for line in out.splitlines() if line.startswith("1/64/1"))
    assert "no periodic state: stroke limit reached in the free run" in row
    assert "1/64/1 cells at N = 8 (collision: stroke limit" in err and "Traceback" not in err


def test_motion_options_need_the_kinematic_mode(capsys):
    assert main(["convergence", "re1000", "--frequency", "30 Hz"]) == 2
    err = capsys.readouterr().err
    assert "--frequency" in err and "--mode kinematic" in err and "Traceback" not in err


# --- the bundled engines' own grid (their [solver] tables), free engine at the file's load ---
# N = 8 (the RE-1000's calibration's), the cells of the engine file
ON_FILE_GRID = HarmonicOptions(harmonics=8, stability=False)
FINER = dict(heater_cells=8, regenerator_cells=64, cooler_cells=8)
# the targets of the RE-1000's calibration (docs/re1000-test-engine.md), and half a unit of
# the last digit of the file's load and displacer damping (418.7 and 66.35 N s/m)
TEST_STROKES = np.array([0.0140, 0.01227])
ROUNDING = {"load.damping": 0.05, "displacer.damping": 0.005}


def amplitudes(state) -> np.ndarray:
    return np.array([state.summary.piston_amplitude_m, state.summary.displacer_amplitude_m])


@pytest.fixture(scope="module")
def on_file_grid(re1000):
    state = find_periodic_state(re1000, ON_FILE_GRID)
    assert state.status == "ok", state.tried
    return state


@pytest.fixture(scope="module")
def on_coarse_grid():
    state = find_periodic_state(coarse_engine("re1000"), ON_FILE_GRID)
    assert state.status == "ok", state.tried
    return state


def test_re1000_calibration_gives_the_test_strokes_on_the_file_grid(re1000, on_file_grid,
                                                                    on_coarse_grid):
    """The file's load and displacer damping are the calibration solved on its own grid:
    each amplitude misses the test's by no more than the targets' tolerance and what the
    file's rounding of the two dampings moves it (their sensitivities by a step of 1 N s/m
    each). On the coarse grid the same file misses the piston's stroke by more than 1 %:
    the calibration belongs to the grid."""
    base, sensitivity = amplitudes(on_file_grid), []
    for field, half_digit in ROUNDING.items():
        value = re1000.load.damping if field == "load.damping" else re1000.displacer.damping
        moved = find_periodic_state(load_engine("re1000", overrides={field: value + 1.0}),
                                    ON_FILE_GRID, guess=on_file_grid)
        assert moved.status == "ok", moved.tried
        sensitivity.append(half_digit * np.abs(amplitudes(moved) - base))
    miss = np.abs(base - TEST_STROKES)
    allowed = DEFAULT_TOLERANCE * TEST_STROKES + np.sum(sensitivity, axis=0)
    assert np.all(miss <= allowed), (base, allowed)
    assert abs(amplitudes(on_coarse_grid)[0] / TEST_STROKES[0] - 1.0) > 0.01


def finer_state(engine, on_file_grid):
    """The periodic state on 8/64/8 cells, from the file grid's (interpolated)."""
    fine = find_periodic_state(engine, HarmonicOptions(stability=False, **FINER),
                               guess=on_file_grid)
    assert fine.status == "ok", fine.tried
    return fine


def assert_within_1_percent(on_file_grid, fine) -> None:
    for key in ("power_indicated_w", "heat_in_w"):
        reference = getattr(fine.summary, key)
        assert getattr(on_file_grid.summary, key) == pytest.approx(reference, rel=0.01), key


def test_re1000_file_grid_is_within_1_percent_of_a_finer_one(re1000, on_file_grid,
                                                              on_coarse_grid):
    """At the file's load, 4/32/4 against 8/64/8 cells: indicated power and heat in within
    1 % (the promise of the file's [solver] table; measured 0.1 % and 0.3 %); the schema's
    1/4/1 is not (its power 26 % low)."""
    fine = finer_state(re1000, on_file_grid)
    assert_within_1_percent(on_file_grid, fine)
    assert on_coarse_grid.summary.power_indicated_w < 0.95 * fine.summary.power_indicated_w


def test_spre_file_grid_is_within_1_percent_of_a_finer_one():
    """The same promise for spre at its design load (measured 0.3 % and 0.1 %)."""
    spre = load_engine("spre")
    on_file_grid = find_periodic_state(spre, ON_FILE_GRID)
    assert on_file_grid.status == "ok", on_file_grid.tried
    assert_within_1_percent(on_file_grid, finer_state(spre, on_file_grid))

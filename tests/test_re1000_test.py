"""The bundled re1000 as NASA test run #1011, and the validation section against it."""

from __future__ import annotations

import math

import pytest

from engine_files import COARSE, RE1000_COARSE_CALIBRATION, coarse_engine
from freepiston import load_engine
from freepiston.studies import re1000_test, validation
from freepiston.studies.re1000_test import MEASURED, Prediction, volumes


@pytest.fixture(scope="module")
def engine():
    return load_engine("re1000")


def test_the_matrix_has_the_hydraulic_radius_of_the_test_record(engine):
    """The record gives the matrix twice: wire 88.9 um at porosity 0.759, and a hydraulic
    radius of 0.07 mm; the file's wire and porosity give that radius, d_w e / (4 (1 - e))."""
    reg = engine.regenerator
    radius = reg.wire_diameter * reg.porosity / (4.0 * (1.0 - reg.porosity))
    assert radius == pytest.approx(0.07e-3, abs=0.005e-3)
    assert reg.hydraulic_diameter == pytest.approx(4.0 * radius, rel=1e-12)


def test_the_chosen_cooler_keeps_the_tabulated_volume_and_the_heater_ntu(engine):
    """79 tubes of 2.053 mm: the tabulated free-flow area, and N L equal to the heater's
    (34 tubes of 183.4 mm), the laminar equal-NTU rule of docs/re1000-test-engine.md."""
    assert engine.cooler.free_flow_area == pytest.approx(2.6163e-4, rel=2e-3)
    def tubes(exchanger):
        return exchanger.free_flow_area / (math.pi / 4 * exchanger.hydraulic_diameter**2)

    heater_tubes, cooler_tubes = tubes(engine.heater), tubes(engine.cooler)
    assert cooler_tubes * engine.cooler.length == pytest.approx(
        heater_tubes * engine.heater.length, abs=engine.cooler.length)


def test_measured_volumes_follow_from_the_measured_motions(engine):
    """The test's V_c/V_e, volume phase and swept volume, from its strokes and phase by the
    volume laws of docs/conventions.md: the data and the conventions agree."""
    v = volumes(engine, 0.0140, MEASURED["displacer_amplitude_m"], MEASURED["phase_deg"])
    assert v["volume_ratio"] == pytest.approx(MEASURED["volume_ratio"], abs=0.003)
    assert v["volume_phase_deg"] == pytest.approx(MEASURED["volume_phase_deg"], abs=0.2)
    assert v["swept_volume_m3"] == pytest.approx(MEASURED["swept_volume_m3"], rel=2e-3)


def test_shooting_converges_at_the_test_stroke_on_the_coarse_grid():
    """Shooting on 1/4/1 cells with the calibration solved on that grid (384 and 63.97 N s/m,
    the documented targets): a stable cycle at the test's 14 mm, its first law closed (the
    file's own grid and calibration: tests/test_grid_convergence.py)."""
    from freepiston.limit_cycle import find_limit_cycle

    engine = coarse_engine("re1000", RE1000_COARSE_CALIBRATION)
    cycle = find_limit_cycle(engine)
    assert cycle.status == "ok" and cycle.stable
    assert cycle.summary.piston_amplitude_m == pytest.approx(0.0140, rel=2e-3)
    assert abs(cycle.summary.energy_closure) < 1e-3
    te, tc = cycle.summary.temperature_expansion_k, cycle.summary.temperature_compression_k
    assert engine.cooler.wall_temperature < tc < te < engine.heater.wall_temperature


def test_tables_report_errors_and_goals():
    values = dict(MEASURED, frequency_hz=1.1 * MEASURED["frequency_hz"], phase_deg=50.0)
    p = Prediction("nodal", "ok", values=values, load_damping=400.0)
    table = "\n".join(re1000_test.comparison_table([p]))
    assert "| frequency (Hz) | 30.1 | 33.11 | +10.0 % |" in table
    assert "| phase, displacer leading (deg) | 57.5 | 50 | -7.5 |" in table
    assert "+15.6 %" in table  # the other models' errors in the same table
    goals = "\n".join(re1000_test.goal_lines([p]))
    assert "frequency +10.0 % (goal 3 %): missed by 7.0 %" in goals
    assert "phase, displacer leading -7.5 deg (goal 5 deg): missed by 2.5 deg" in goals
    assert "power to the dashpot +0.0 % (goal 15 %): met" in goals


def test_one_section_keeps_the_others(tmp_path, monkeypatch):
    report = tmp_path / "validation.md"
    report.write_text("# report\n\nsolver part\n\n" + validation.TEST_MARK + "\nold test\n")
    monkeypatch.setattr(re1000_test, "section",
                        lambda out, figures, workers, overrides=None: ["new test"])
    validation.run_validation(["re1000"], 3, report, tmp_path, sections=("re1000-test",))
    text = report.read_text()
    assert "solver part" in text and "new test" in text and "old test" not in text
    with pytest.raises(Exception, match="allowed: solvers, re1000-test"):
        validation.run_validation(["re1000"], 3, report, tmp_path, sections=("bogus",))


def test_where_the_pistons_balance_closes_is_interpolated_between_the_runs(engine):
    """Section 4.5's diagnosis: the mid-stroke length at which the piston's mass needed
    equals the file's, by linear interpolation between the two runs that bracket it, with
    the heat flows interpolated there (runs of a made-up piston: 2x, 1.5x, 0.5x its mass)."""
    from types import SimpleNamespace

    from freepiston.results import PERIODIC
    from freepiston.studies.re1000_balance import balance_closes

    def run(factor, heat_in, heat_out):
        piston = SimpleNamespace(required_mass_kg=factor * engine.piston.mass)
        return {"status": PERIODIC, "balance": {"piston": piston},
                "cycle": SimpleNamespace(heat_in_w=heat_in, heat_out_w=heat_out)}

    runs = [(0.02, run(2.0, 8000.0, 5000.0)), (0.04, run(1.5, 6000.0, 4000.0)),
            (0.06, run(0.5, 4000.0, 3000.0))]
    closes = balance_closes(runs, engine)
    assert closes["length_m"] == pytest.approx(0.05, rel=1e-12)
    assert closes["added_m3"] == pytest.approx(engine.piston.area * 0.03, rel=1e-12)
    assert (closes["heat_in_w"], closes["heat_out_w"]) == pytest.approx((5000.0, 3500.0))
    assert balance_closes(runs[:2], engine) is None  # not bracketed: no closure claimed



def test_the_nodal_prediction_is_the_periodic_state_by_harmonic_balance_at_the_stroke():
    """Section 4's nodal solver (a coarse grid here): the periodic state by harmonic balance,
    the load solved for the test's 14.0 mm with the file's displacer damping; the solved
    dashpot takes the useful power, c (w X_p)^2 / 2 for the nearly sinusoidal piston."""
    p = re1000_test.predict("nodal", COARSE)
    assert p.status == "ok", p.message
    assert p.data["method"] == "harmonic_balance" and p.data["stable"] is None
    assert p.data["settings"]["regenerator_cells"] is None  # the engine's grid, set above
    assert p.data["piston_amplitude_m"] == pytest.approx(re1000_test.STROKE, rel=1e-3)
    w = 2 * math.pi * p.values["frequency_hz"]
    assert p.values["power_useful_w"] == pytest.approx(
        0.5 * p.load_damping * (w * p.data["piston_amplitude_m"]) ** 2, rel=1e-2)

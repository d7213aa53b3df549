"""The bundled SPRE-class engine is the output of its documented sizing procedure."""

from __future__ import annotations

import math

import pytest

from engine_files import coarse_engine
from freepiston import load_engine
from freepiston.engine import engine_to_raw
from freepiston.engine.model import circle_area
from freepiston.physics.correlations import lumped_inertance
from freepiston.studies.spre_sizing import (
    DESIGN_ELEMENTS,
    RE1000_TABLE,
    ROD_RATIO,
    displacer_inertia,
    linear_frequency,
    regenerator_lag_number,
    size_spre,
)


def _numbers(raw):
    for section, table in raw.items():
        if isinstance(table, dict):
            for key, value in table.items():
                if isinstance(value, float):
                    yield f"{section}.{key}", value


def test_bundled_spre_matches_the_sizing_procedure_to_its_rounding():
    sized = dict(_numbers(engine_to_raw(load_engine(size_spre()[0]))))
    bundled = dict(_numbers(engine_to_raw(load_engine("spre"))))
    for path, value in sized.items():
        assert bundled[path] == pytest.approx(value, rel=6e-4, abs=1e-12), path


def test_spre_meets_its_published_rows():
    e = load_engine("spre")
    assert e.gas.species == "helium" and e.gas.mean_pressure == 15e6
    assert e.temperature_ratio == pytest.approx(2.0) and e.hot_temperature == 650.0
    assert e.load.resistance == 1.66 and e.pressure_drop.turbulent == 3.6e7
    assert e.bounce_space.model == "isothermal"


@pytest.fixture(scope="module")
def design_run():
    from freepiston.linearized import steady

    return steady(load_engine("spre"), DESIGN_ELEMENTS).to_dict()


def test_with_the_sizing_elements_the_design_load_gives_the_rated_output_at_105_hz(
        design_run):
    """Solved from scratch on the bundled (rounded) file, not taken from the design mode,
    with the elements the file was sized with (every one but the working spaces' walls and the
    pressure drop at the gas state)."""
    assert design_run["status"] == "ok"
    assert design_run["frequency_hz"] == pytest.approx(105.0, rel=2e-3)
    assert design_run["power_electric_w"] == pytest.approx(12.5e3, rel=5e-3)
    assert design_run["stroke_ratio"] == pytest.approx(1.2, rel=5e-3)
    assert design_run["phase_deg"] == pytest.approx(45.0, abs=0.3)
    # the electric power is the alternator's share of the useful power, R_L/(R_L + R_c)
    e = load_engine("spre")
    share = e.load.resistance / (e.load.resistance + e.load.coil_resistance)
    assert design_run["power_electric_w"] == pytest.approx(design_run["power_useful_w"] * share,
                                                           rel=1e-9)


def test_the_design_load_lies_above_the_onset_so_the_engine_starts():
    from freepiston.linearized import critical
    from freepiston.linearized.solver import machine

    e = load_engine("spre")
    onset = critical(e, "load.resistance", "all").value
    assert 0.5 * e.load.resistance < onset < e.load.resistance
    assert machine(e, "all").linear_mode()[0].real > 0.0  # grows from rest at 1.66 ohm


def test_regenerator_lag_scales_with_the_wire_diameter_squared():
    """At rest ``tau_r = m c_p/UA`` with a constant matrix Nusselt number, ``UA ~ V/d^2``."""
    e = load_engine("spre")
    half = load_engine("spre", overrides={"regenerator.wire_diameter": "14.36 um"})
    ratio = regenerator_lag_number(half, 105.0) / regenerator_lag_number(e, 105.0)
    assert ratio == pytest.approx((14.36 / 28.72) ** 2, rel=1e-9)
    assert regenerator_lag_number(e, 210.0) == pytest.approx(
        2 * regenerator_lag_number(e, 105.0), rel=1e-12)


def test_exchangers_keep_the_re1000_lag_and_inertia_at_105_hz():
    ref = load_engine(RE1000_TABLE)
    e = load_engine("spre")
    assert regenerator_lag_number(e, 105.0) == pytest.approx(
        regenerator_lag_number(ref, linear_frequency(ref)), rel=2e-3)
    # step 6 sets the passages with the rod of step 2 (the design mode moves the rod later)
    rod = circle_area(ROD_RATIO * math.sqrt(4 * e.displacer.area / math.pi))
    at_step_6 = lumped_inertance(e) * (2 * e.displacer.area - rod) ** 2 / 4
    assert at_step_6 / e.displacer.mass == pytest.approx(
        displacer_inertia(ref) / ref.displacer.mass, rel=2e-3)


def test_gas_spring_keeps_gas_at_the_displacer_stroke_limit():
    e = load_engine("spre")
    assert e.gas_spring.mean_volume > 1.5 * e.displacer.rod_area * e.displacer.stroke_limit


def test_docs_show_the_procedure_output():
    from pathlib import Path

    from freepiston.studies.spre_sizing import report

    docs = Path(__file__).resolve().parents[1] / "docs" / "spre-sizing.md"
    assert report() in docs.read_text(), "regenerate with python -m freepiston.studies.spre_sizing"


def test_the_nodal_limit_cycle_exists_at_the_design_load(design_run):
    """Full physics on the coarse grid (1/4/1 cells: shooting on the file's converged grid
    takes minutes): shooting converges to a stable cycle inside the stroke limits, near the
    linearized `all` result in frequency and phase."""
    from freepiston.limit_cycle import find_limit_cycle

    e = coarse_engine("spre")
    cycle = find_limit_cycle(e)
    assert cycle.status == "ok", cycle.message
    d = cycle.to_dict()
    assert d["stable"] and d["floquet_max_abs"] < 1.0  # measured 0.970
    assert d["max_abs_piston_m"] < e.piston.stroke_limit
    assert d["max_abs_displacer_m"] < e.displacer.stroke_limit
    assert d["frequency_hz"] == pytest.approx(design_run["frequency_hz"], rel=0.01)  # +0.4 %
    assert abs(d["phase_deg"] - design_run["phase_deg"]) < 3.0  # measured 1.5 deg
    # the power in the load resistance: measured 9.83 kW, 21 % below the linearized 12.52 kW
    assert 0.7 * design_run["power_electric_w"] < d["power_useful_w"] < design_run[
        "power_electric_w"]

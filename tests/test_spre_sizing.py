"""The bundled SPRE-class engine is the output of its documented sizing procedure."""

from __future__ import annotations

import math

import pytest

from freepiston import load_engine
from freepiston.engine import engine_to_raw
from freepiston.physics.loads import alternator_power
from freepiston.studies.spre_sizing import size_spre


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


def test_design_load_is_the_critical_load_of_the_linear_machine_at_rated_output():
    from freepiston.linearized import critical

    e = load_engine("spre")
    check = critical(e, "load.resistance").to_dict()
    assert check["critical_value"] == pytest.approx(1.66, rel=2e-3)
    assert check["frequency_hz"] == pytest.approx(105.0, rel=2e-3)
    # at the design amplitude the alternator delivers the rated 12.5 kWe into 1.66 ohm
    amplitude = next(s.value for s in size_spre()[1] if s.label == "7. design piston amplitude")
    _, useful = alternator_power(e.load, 2 * math.pi * check["frequency_hz"], amplitude)
    assert useful == pytest.approx(12.5e3, rel=3e-3)


def test_docs_show_the_procedure_output():
    from pathlib import Path

    from freepiston.studies.spre_sizing import report

    docs = Path(__file__).resolve().parents[1] / "docs" / "spre-sizing.md"
    assert report() in docs.read_text(), "regenerate with python -m freepiston.studies.spre_sizing"

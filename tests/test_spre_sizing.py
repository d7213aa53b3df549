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
    # the alternator delivers the rated 12.5 kWe at the design amplitude and frequency
    _, useful = alternator_power(e.load, 2 * math.pi * 105.0, 0.010)
    assert useful == pytest.approx(12.5e3, rel=2e-3)

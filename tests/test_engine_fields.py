"""Changing one field of an engine by its dotted path (``engine.fields``)."""

from __future__ import annotations

import math

import pytest

from engine_files import RE1000_2019
from freepiston import load_engine
from freepiston.engine.fields import field_value, model_paths, numeric_field, with_field
from freepiston.errors import EngineInputError


@pytest.fixture(scope="module")
def re1000():
    """The 2019 input set: a 60 mm piston still leaves its compression space a volume at the
    file's stroke limit (the test engine's limit is at the head)."""
    return load_engine(RE1000_2019)


def test_model_field_round_trip(re1000):
    changed = with_field(re1000, "load.damping", 812.5)
    assert field_value(changed, "load.damping") == 812.5
    assert field_value(re1000, "load.damping") != 812.5  # a copy, the original untouched
    assert "load.damping" in model_paths(re1000)


def test_file_field_goes_through_the_loader(re1000):
    """``piston.diameter`` is a file field: the model's area is derived from it again."""
    changed = with_field(re1000, "piston.diameter", 0.06)
    assert changed.piston.area == pytest.approx(math.pi * 0.06**2 / 4, rel=1e-12)


def test_unknown_and_non_numeric_paths_are_refused(re1000):
    with pytest.raises(EngineInputError, match="did you mean"):
        numeric_field("load.dampin", 1.0)
    with pytest.raises(EngineInputError, match="not a numeric field"):
        numeric_field("gas.species", "helium")
    with pytest.raises(EngineInputError, match="a numeric engine field"):
        field_value(re1000, "gas.species")

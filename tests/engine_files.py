"""Engine files the tests use: the bundled ones on a coarse grid, and reference input sets."""

from freepiston.engine.loading import reference_engine_file

# The bundled re1000 before it became test run #1011 (a modelling paper's input set): the
# premise of the tests written on it (its collision loads, its reference numbers).
RE1000_2019 = str(reference_engine_file("re1000_2019"))

# The schema's default nodal grid, 1/4/1 heater/regenerator/cooler cells. The bundled engines
# carry their 1 %-converged grid (4/32/4) in their [solver] tables, on which every nodal run
# takes minutes: a test that is not about that grid runs on this one, and says so.
COARSE = {"solver.heater_cells": 1, "solver.regenerator_cells": 4, "solver.cooler_cells": 1}
COARSE_CELLS = ("--cells", "1/4/1")  # the same grid on the command line

# The small grid of the tests that compare solvers or switches cell by cell, 1/2/1 cells, as
# the solvers' options (which win over the engine file's [solver] table) and on the command line
SMALL_CELLS = {"heater_cells": 1, "regenerator_cells": 2, "cooler_cells": 1}
SMALL_CELLS_ARGS = ("--cells", "1/2/1")

# The RE-1000's calibrated load and displacer damping on the coarse grid (the documented
# targets of docs/re1000-test-engine.md solved there: the test's 14.0 mm piston and 12.27 mm
# displacer amplitudes), the file's values before its grid became the converged one.
RE1000_COARSE_CALIBRATION = {"load.damping": "384 N*s/m", "displacer.damping": "63.97 N*s/m"}


def coarse_engine(name: str, overrides: dict | None = None):
    """The bundled engine ``name`` on the coarse grid, with further ``overrides``."""
    from freepiston import load_engine

    return load_engine(name, overrides={**COARSE, **(overrides or {})})


def load_refused(source: str, overrides: dict, match: str) -> None:
    """Assert that loading ``source`` with ``overrides`` is refused with an error matching
    ``match`` (the warnings an out-of-range value draws before its refusal ignored)."""
    import warnings

    import pytest

    from freepiston import load_engine
    from freepiston.errors import EngineInputError, EngineWarning

    with pytest.raises(EngineInputError, match=match), warnings.catch_warnings():
        warnings.simplefilter("ignore", EngineWarning)
        load_engine(source, overrides=overrides)

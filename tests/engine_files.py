"""Engine files the tests use besides the bundled ones."""

from freepiston.engine.loading import reference_engine_file

# The bundled re1000 before it became test run #1011 (a modelling paper's input set): the
# premise of the tests written on it (its collision loads, its reference numbers).
RE1000_2019 = str(reference_engine_file("re1000_2019"))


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

"""Engine files the tests use besides the bundled ones."""

from freepiston.engine.loading import reference_engine_file

# The bundled re1000 before it became test run #1011 (a modelling paper's input set): the
# premise of the tests written on it (its collision loads, its reference numbers).
RE1000_2019 = str(reference_engine_file("re1000_2019"))

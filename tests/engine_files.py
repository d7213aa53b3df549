"""Engine files the tests use besides the bundled ones."""

from pathlib import Path

# The bundled re1000 before it became test run #1011 (a modelling paper's input set): the
# premise of the tests written on it (its collision loads, its reference numbers).
RE1000_2019 = str(Path(__file__).parent / "data" / "re1000_2019.toml")

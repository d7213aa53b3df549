"""The engine file: units, round trip of every field, and clear errors for bad input."""

from __future__ import annotations

import math
import tomllib

import pytest

from engine_files import RE1000_2019
from freepiston import EngineInputError, load_engine
from freepiston.engine import bundled_engines, engine_to_raw, engine_to_toml, read_engine_file
from freepiston.engine.schema import SECTIONS, markdown_reference
from freepiston.units import parse_quantity

FULL = """
name = "full"
description = "every field set"
[gas]
species = "hydrogen"
mean_pressure = "50 bar"
real_gas = false
[piston]
mass = "5 kg"
area = "30 cm^2"
spring_stiffness = "1 kN/m"
damping = "3 N*s/m"
stroke_limit = "12 mm"
[displacer]
mass = "400 g"
diameter = "60 mm"
rod_diameter = "15 mm"
spring_stiffness = "2 kN/m"
damping = "1 N*s/m"
stroke_limit = "11 mm"
[casing]
fixed = false
mass = "40 kg"
mount_stiffness = "1e5 N/m"
mount_damping = "50 N*s/m"
[expansion_space]
mid_stroke_volume = "40 cm^3"
[compression_space]
mid_stroke_length = "20 mm"
[heater]
tube_count = 40
inner_diameter = "2 mm"
length = "150 mm"
wall_temperature = "800 K"
turbulent_friction_factor = 0.04
wall_thickness = "0.6 mm"
wall_material = "nickel"
external_film_coefficient = "2 kW/(m^2*K)"
[regenerator]
housing_diameter = "40 mm"
length = "50 mm"
matrix = "random_fiber"
wire_diameter = "30 um"
porosity = 0.8
material = "nickel"
[cooler]
free_flow_area = "2 cm^2"
hydraulic_diameter = "1.5 mm"
length = "80 mm"
wall_temperature = "310 K"
fluid_inlet_temperature = "300 K"
fluid_heat_capacity_rate = "400 W/K"
turbulent_friction_factor = 0.02
[conduction]
matrix_factor = 0.2
housing_wall_thickness = "1.5 mm"
housing_material = "stainless_steel"
cylinder_wall_thickness = "4 mm"
displacer_wall_thickness = "0.5 mm"
wall_length = "70 mm"
wall_material = "nickel"
[seals]
piston_gap = "20 um"
piston_length = "40 mm"
rod_gap = "12 um"
rod_length = "25 mm"
body_gap = "30 um"
body_length = "20 mm"
eccentricity = 0.2
[displacer_gap]
width = "0.4 mm"
length = "60 mm"
sealed = false
[gas_spring]
mean_volume = "30 cm^3"
model = "polytropic"
polytropic_index = 1.3
hysteresis_damping = "2 N*s/m"
temperature = "330 K"
leak_time_constant = "0.5 s"
[bounce_space]
mean_volume = "2 L"
model = "isothermal"
hysteresis_damping = "0.5 N*s/m"
[pressure_drop]
laminar = "2e6 Pa*s/m^3"
turbulent = "3e9 Pa*s^2/m^6"
[load]
type = "alternator"
emf_constant = "40 V*s/m"
coil_resistance = "0.1 ohm"
coil_inductance = "2 mH"
tuning_capacitance = "500 uF"
resistance = "2 ohm"
[solver]
heater_cells = 2
cooler_cells = 3
regenerator_cells = 6
rtol = 1e-6
atol = 1e-9
max_cycles = 100
steady_tolerance = 1e-5
initial_displacement = "0.2 mm"
"""


def full_raw() -> dict:
    return tomllib.loads(FULL)


def test_every_field_of_the_schema_is_set_in_the_full_example_or_an_alternative():
    raw = full_raw()
    alternatives = {"piston": {"diameter"}, "displacer": {"area", "rod_area"},
                    "expansion_space": {"mid_stroke_length"},
                    "compression_space": {"mid_stroke_volume"},
                    "heater": {"free_flow_area", "hydraulic_diameter", "wetted_area",
                               "fluid_inlet_temperature", "fluid_heat_capacity_rate",
                               "external_conductance"},
                    "cooler": {"tube_count", "inner_diameter", "wetted_area", "wall_thickness",
                               "wall_material", "external_film_coefficient",
                               "external_conductance"},
                    "regenerator": {"housing_area"},
                    "gas": {"charge_mass", "cycle_mean_pressure"},  # the crank engines' own
                    "gas_spring": set(),
                    "bounce_space": {"polytropic_index", "temperature", "leak_time_constant"},
                    "load": {"damping", "damping_exponent", "stiffness", "stiffness_exponent"}}
    for section, fields in SECTIONS.items():
        if section == "kinematic":  # a crank-driven engine: tests/test_kinematic_engine.py
            continue
        missing = {f.name for f in fields} - set(raw[section]) - alternatives.get(section, set())
        assert not missing, (section, missing)


def test_full_example_converts_every_field_to_si():
    e = load_engine(full_raw())
    assert e.gas.mean_pressure == pytest.approx(5e6)
    assert e.piston.area == pytest.approx(30e-4)
    assert e.piston.spring_stiffness == pytest.approx(1000.0)
    assert e.displacer.mass == pytest.approx(0.4)
    assert e.displacer.area == pytest.approx(math.pi * 0.06**2 / 4)
    assert e.displacer.rod_area == pytest.approx(math.pi * 0.015**2 / 4)
    assert not e.casing.fixed and e.casing.mass == 40.0
    assert e.mu_pc == pytest.approx(5 / 40) and e.mu_dc == pytest.approx(0.4 / 40)
    assert e.expansion_space.mid_stroke_volume == pytest.approx(40e-6)
    assert e.compression_space.mid_stroke_volume == pytest.approx(30e-4 * 0.02)
    assert e.heater.free_flow_area == pytest.approx(40 * math.pi * 0.002**2 / 4)
    assert e.heater.wall.thickness == pytest.approx(6e-4)
    assert e.heater.wall.material.name == "nickel"
    assert e.heater.wall.film_coefficient == pytest.approx(2000.0)
    assert e.cooler.fluid_heat_capacity_rate == 400.0 and e.cooler.wall is None
    assert e.seals.body_gap == pytest.approx(30e-6) and not e.displacer_gap.sealed
    assert e.cooler.tube_count == pytest.approx(2e-4 / (math.pi * 0.0015**2 / 4))
    assert e.regenerator.housing_area == pytest.approx(math.pi * 0.04**2 / 4)
    assert e.regenerator.hydraulic_diameter == pytest.approx(30e-6 * 0.8 / 0.2)
    assert e.regenerator.material.name == "nickel"
    assert e.gas_spring.polytropic_index == 1.3
    assert e.bounce_space.mean_volume == pytest.approx(2e-3)
    assert e.bounce_space.temperature == 310.0  # defaults to the cooler wall
    assert e.pressure_drop.turbulent == pytest.approx(3e9)
    assert e.load.kind == "alternator"
    assert e.load.coil_inductance == pytest.approx(2e-3)
    assert e.load.tuning_capacitance == pytest.approx(5e-4)
    assert e.solver.regenerator_cells == 6
    assert e.solver.initial_displacement == pytest.approx(2e-4)


@pytest.mark.parametrize("source", ["full", *sorted(bundled_engines())])
def test_round_trip_reproduces_the_engine(source, tmp_path):
    engine = load_engine(full_raw()) if source == "full" else load_engine(source)
    path = tmp_path / "engine.toml"
    path.write_text(engine_to_toml(engine))
    assert load_engine(path) == engine
    assert load_engine(engine_to_raw(engine)) == engine


def test_nonlinear_dashpot_fields_round_trip():
    loads = {"load.damping": 400, "load.damping_exponent": 2.0, "load.stiffness": "5 kN/m",
             "load.stiffness_exponent": 1.5}
    engine = load_engine(RE1000_2019, overrides=loads)
    assert (engine.load.damping, engine.load.damping_exponent) == (400.0, 2.0)
    assert (engine.load.stiffness, engine.load.stiffness_exponent) == (5000.0, 1.5)
    assert load_engine(tomllib.loads(engine_to_toml(engine))) == engine


def test_charge_mass_gives_the_same_engine_as_its_mean_pressure():
    from freepiston.physics.schmidt import charge_mass

    engine = load_engine(RE1000_2019)
    raw, _ = read_engine_file(RE1000_2019)
    raw["gas"] = {"species": "helium", "charge_mass": charge_mass(engine)}
    assert load_engine(raw).gas.mean_pressure == pytest.approx(engine.gas.mean_pressure, rel=1e-12)


@pytest.mark.parametrize(
    ("text", "unit", "si"),
    [("57.18 mm", "m", 0.05718), ("7.1 MPa", "Pa", 7.1e6), ("71 bar", "Pa", 7.1e6),
     ("580 N*s/m", "N*s/m", 580.0), ("1.4898 cm^2", "m^2", 1.4898e-4),
     ("88.9 um", "m", 88.9e-6), ("37.97 cm^3", "m^3", 37.97e-6), ("541.15 degC", "K", 814.3),
     ("3.6e7 Pa*s^2/m^6", "Pa*s^2/m^6", 3.6e7), ("2 mH", "H", 2e-3), ("12.5 kW", "W", 12500),
     ("40 V*s/m", "V*s/m", 40.0), ("40 N/A", "V*s/m", 40.0), (0.759, "dimensionless", 0.759),
     (7100000, "Pa", 7.1e6), ("105 Hz", "Hz", 105.0), ("0.5", "m", 0.5), (" 2e3 ", "Pa", 2e3)],
)
def test_units_convert_to_si(text, unit, si):
    assert parse_quantity(text, unit) == pytest.approx(si, rel=1e-12)


def _set(section, field, value):
    def mutate(raw):
        raw.setdefault(section, {})[field] = value
    return mutate


def _drop(section, field=None):
    def mutate(raw):
        if field is None:
            del raw[section]
        else:
            del raw[section][field]
    return mutate


BAD = [
    ("unit of wrong dimension", _set("piston", "mass", "6.2 m"), "piston.mass"),
    ("not a quantity", _set("piston", "diameter", "wide"), "piston.diameter"),
    ("negative mass", _set("displacer", "mass", "-1 kg"), "displacer.mass"),
    ("zero mass", _set("piston", "mass", 0), "piston.mass"),
    ("misspelt field", _set("regenerator", "porosityy", 0.7), "regenerator.porosityy"),
    ("misspelt table", _set("heatr", "length", 0.1), "heatr"),
    ("porosity of one", _set("regenerator", "porosity", 1.0), "regenerator.porosity"),
    ("porosity of zero", _set("regenerator", "porosity", 0), "regenerator.porosity"),
    ("rod as wide as displacer", _set("displacer", "rod_diameter", "56.70 mm"),
     "displacer.rod_diameter"),
    ("heater colder than cooler", _set("heater", "wall_temperature", "300 K"),
     "heater.wall_temperature"),
    ("stroke limit zero", _set("piston", "stroke_limit", 0), "piston.stroke_limit"),
    ("stroke limit beyond expansion clearance", _set("displacer", "stroke_limit", "19 mm"),
     "displacer.stroke_limit"),
    ("unknown gas", _set("gas", "species", "argon"), "gas.species"),
    ("missing gas charge", _drop("gas", "mean_pressure"), "gas.mean_pressure"),
    ("both pressure and charge", _set("gas", "charge_mass", "1 g"), "gas.mean_pressure"),
    ("missing table", _drop("regenerator"), "regenerator"),
    ("missing required field", _drop("regenerator", "wire_diameter"),
     "regenerator.wire_diameter"),
    ("unknown matrix", _set("regenerator", "matrix", "foam"), "regenerator.matrix"),
    ("unknown load type", _set("load", "type", "pump"), "load.type"),
    ("alternator field on a dashpot", _set("load", "resistance", "2 ohm"), "load.resistance"),
    ("negative damping", _set("load", "damping", "-5 N*s/m"), "load.damping"),
    ("exponent below one", _set("load", "damping_exponent", 0.5), "load.damping_exponent"),
    ("non-integer cell count", _set("solver", "regenerator_cells", 2.5),
     "solver.regenerator_cells"),
    ("boolean as number", _set("piston", "mass", True), "piston.mass"),
    ("fixed flag as text", _set("casing", "fixed", "yes"), "casing.fixed"),
    ("free casing without mass", _set("casing", "fixed", False), "casing.mass"),
    ("polytropic without index", _set("gas_spring", "model", "polytropic"),
     "gas_spring.polytropic_index"),
    ("unknown volume model", _set("bounce_space", "model", "isentropic"), "bounce_space.model"),
    ("fluid temperature without rate", _set("heater", "fluid_inlet_temperature", "900 K"),
     "heater.fluid_heat_capacity_rate"),
    ("infinite value", _set("piston", "mass", "inf kg"), "piston.mass"),
    ("table given as a value", lambda raw: raw.__setitem__("piston", 3.0), "piston"),
    ("two geometries for one exchanger", _set("heater", "tube_count", 34), "heater.free_flow_area"),
]


@pytest.mark.parametrize(("case", "mutate", "field"), BAD, ids=[b[0] for b in BAD])
def test_bad_input_names_the_field(case, mutate, field):
    raw, _ = read_engine_file(RE1000_2019)
    mutate(raw)
    with pytest.raises(EngineInputError) as err:
        load_engine(raw)
    assert err.value.field == field, str(err.value)
    assert str(err.value).startswith(field + ":")


def test_misspelt_key_suggests_the_right_one():
    raw, _ = read_engine_file(RE1000_2019)
    raw["regenerator"]["porosty"] = 0.7
    with pytest.raises(EngineInputError, match="did you mean 'porosity'"):
        load_engine(raw)


def test_override_sets_a_field_and_refuses_unknown_paths():
    engine = load_engine(RE1000_2019, overrides={"load.damping": "600 N*s/m"})
    assert engine.load.damping == 600.0
    with pytest.raises(EngineInputError, match=r"did you mean 'load\.damping'") as err:
        load_engine(RE1000_2019, overrides={"load.dampin": 600})
    assert err.value.field == "load.dampin"


def test_unknown_engine_name_lists_the_bundled_ones():
    with pytest.raises(EngineInputError, match="re1000") as err:
        load_engine("re100")
    assert err.value.field == "ENGINE"


def test_reference_documents_every_field():
    text = markdown_reference()
    for section, fields in SECTIONS.items():
        assert f"[{section}]" in text
        for f in fields:
            assert f"`{f.name}`" in text


def test_docs_reference_is_up_to_date():
    from pathlib import Path

    docs = Path(__file__).resolve().parents[1] / "docs" / "engine-file.md"
    message = "regenerate: python -m freepiston.engine.schema > docs/engine-file.md"
    assert docs.read_text() == markdown_reference(), message

"""Critical value of the linear machine, design mode and the CLI commands."""

from __future__ import annotations

import json
import math
from dataclasses import replace

import numpy as np
import pytest

from engine_files import RE1000_2019
from freepiston import load_engine
from freepiston.cli import main
from freepiston.engine.model import AlternatorLoad
from freepiston.errors import EngineInputError
from freepiston.linearized.solver import critical, design, machine, steady


@pytest.fixture(scope="module")
def stiff():
    e = load_engine(RE1000_2019)
    return replace(e, gas_spring=replace(e.gas_spring, mean_volume=20e-6),
                   load=replace(e.load, damping=6000.0))


@pytest.fixture(scope="module")
def alternator_engine(stiff):
    alt = AlternatorLoad(emf_constant=110.0, coil_resistance=0.3, coil_inductance=2e-3,
                         resistance=2.0)
    return replace(stiff, load=alt)


def _growth(engine, param, values):
    m = machine(engine, "none")
    out = []
    for v in values:
        m.set_param(param, float(v))
        out.append(m.linear_mode()[0].real)
    return np.array(out)


@pytest.mark.parametrize("param", ["load.damping", "load.resistance"])
def test_linear_critical_value_is_unique_and_the_growth_rate_changes_sign(
        stiff, alternator_engine, param):
    engine = stiff if param == "load.damping" else alternator_engine
    c = critical(engine, param)
    values = c.value * np.geomspace(1e-3, 1e3, 241)
    growth = _growth(engine, param, values)
    assert np.count_nonzero(np.diff(np.sign(growth))) == 1
    below, above = (max(z.real for z in side[1]) for side in (c.below, c.above))
    assert below * above < 0
    assert abs(_growth(engine, param, [c.value])[0]) < 1e-8 * c.omega
    assert c.omega > 0 and c.amplitude_ratio > 0


def test_linear_design_load_is_the_critical_load(stiff):
    """Seed: with everything linear the designed load is critical."""
    d = design(stiff, 500.0, 26.0, ("load.damping", "piston.mass"), elements="none")
    r = d.result
    assert r.frequency == pytest.approx(26.0, rel=1e-10)
    assert r.power_useful == pytest.approx(500.0, rel=1e-8)
    assert d.engine.load.damping == pytest.approx(d.values["load.damping"], rel=1e-14)
    c = critical(d.engine, "load.damping")
    assert c.value == pytest.approx(d.values["load.damping"], rel=1e-7)
    assert r.hurwitz_ok


def test_nonlinear_design_round_trip(stiff):
    target = steady(stiff, "seed")
    assert target.status == "ok"
    shifted = replace(stiff, load=replace(stiff.load, damping=5000.0),
                      piston=replace(stiff.piston, mass=6.0))
    d = design(shifted, target.power_useful, target.frequency, ("load.damping", "piston.mass"),
               elements="seed")
    assert d.values["load.damping"] == pytest.approx(6000.0, rel=1e-6)
    assert d.values["piston.mass"] == pytest.approx(stiff.piston.mass, rel=1e-6)
    check = steady(d.engine, "seed")
    assert check.power_useful == pytest.approx(target.power_useful, rel=1e-6)


def test_design_rejects_bad_input(stiff):
    with pytest.raises(EngineInputError, match="power"):
        design(stiff, -1.0, 30.0)
    with pytest.raises(EngineInputError, match=r"load\.resistance"):
        design(stiff, 100.0, 30.0, ("load.resistance", "piston.mass"))  # dashpot has no R


def _run(capsys, *argv):
    status = main(list(argv))
    out = capsys.readouterr()
    return status, out.out, out.err


def test_cli_steady_json_has_the_shared_keys(capsys):
    status, out, _ = _run(capsys, "steady", RE1000_2019, "--json")
    data = json.loads(out)
    assert status == 0 and data["status"] == "ok"
    for key in ("frequency_hz", "piston_amplitude_m", "displacer_amplitude_m", "stroke_ratio",
                "phase_deg", "power_indicated_w", "power_useful_w", "power_dissipated_w",
                "heat_in_w", "efficiency", "T_wh_k", "T_wk_k"):
        assert isinstance(data[key], float), key
    assert data["power_indicated_w"] == pytest.approx(
        data["power_useful_w"] + data["power_dissipated_w"], rel=1e-8)


def test_cli_critical_design_and_errors(capsys):
    status, out, _ = _run(capsys, "critical", RE1000_2019, "--param", "load.damping",
                          "--set", "gas_spring.mean_volume=20 cm^3", "--json")
    assert status == 0 and json.loads(out)["critical_value"] == pytest.approx(11134.12, rel=1e-5)
    status, out, _ = _run(capsys, "design", RE1000_2019, "--power", "0.5 kW", "--frequency",
                          "26 Hz", "--elements", "none", "--set",
                          "gas_spring.mean_volume=20 cm^3", "--json")
    data = json.loads(out)
    assert status == 0 and data["steady"]["power_useful_w"] == pytest.approx(500.0, rel=1e-8)
    status, _, err = _run(capsys, "steady", RE1000_2019, "--elements", "gas,warp")
    assert status == 2 and "elements" in err and "warp" in err
    status, _, err = _run(capsys, "critical", RE1000_2019, "--param", "load.bogus")
    assert status == 2 and "load.bogus" in err
    status, _, err = _run(capsys, "design", RE1000_2019, "--power", "-3 W", "--frequency", "30 Hz")
    assert status == 2 and "power" in err


def test_spre_design_mode_from_python():
    """The design API the SPRE sizing uses: a load and one more field for 12.5 kWe, 105 Hz."""
    spre = load_engine("spre")
    d = design(spre, 12.5e3, 105.0, ("load.resistance", "piston.mass"), elements="none",
               power_basis="electric")
    assert d.result.power_electric == pytest.approx(12.5e3, rel=1e-8)
    assert d.result.frequency == pytest.approx(105.0, rel=1e-10)
    assert d.values["load.resistance"] > 0 and math.isfinite(d.values["piston.mass"])

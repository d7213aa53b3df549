"""Assembly, compiled kernel against the NumPy transcription, options, errors and the CLI."""

from __future__ import annotations

import json
import math
from dataclasses import replace

import numpy as np
import pytest

from engine_files import RE1000_2019
from freepiston import load_engine
from freepiston.cli import main
from freepiston.engine.model import AlternatorLoad, Casing, Gas
from freepiston.errors import EngineInputError, FreepistonError, SolverError
from freepiston.nodal import NodalOptions, build_model, simulate
from freepiston.nodal import layout as lay
from freepiston.nodal import rhs as kern
from freepiston.nodal.reference import evaluate
from freepiston.physics.schmidt import charge_mass


@pytest.fixture(scope="module")
def re1000():
    return load_engine(RE1000_2019)


def every_branch(engine, leak: bool = False):
    """An engine that exercises alternator, free casing, external fluids and the virial gas
    (and, with ``leak``, leaking gas spring and bounce space)."""
    heater = replace(engine.heater, fluid_inlet_temperature=900.0, fluid_heat_capacity_rate=40.0)
    cooler = replace(engine.cooler, fluid_inlet_temperature=300.0, fluid_heat_capacity_rate=80.0)
    tau = 0.05 if leak else None
    return engine.with_changes(
        load=AlternatorLoad(40.0, 0.3, 0.02, 3.0, 5e-4), casing=Casing(False, 30.0, 1e5, 20.0),
        heater=heater, cooler=cooler, gas=Gas("helium", engine.gas.mean_pressure, True),
        gas_spring=replace(engine.gas_spring, leak_time_constant=tau),
        bounce_space=replace(engine.bounce_space, leak_time_constant=tau),
    )


@pytest.mark.parametrize("mode", ["free", "driven", "driven_pressure", "kinematic"])
@pytest.mark.parametrize(("thermal", "physics", "leak"), [
    ("normal", "full", False), ("isothermal", "full", True), ("ideal", "matched", True),
    ("isothermal", "matched", False),
])
def test_kernel_matches_numpy_transcription(re1000, mode, thermal, physics, leak):
    """The compiled right-hand side and the NumPy one agree to round-off at random states."""
    engine = every_branch(re1000, leak)
    model = build_model(engine, NodalOptions(mode=mode, thermal=thermal, drive_pressure=1e5,
                                             virial_coefficient=2.9e-3, heater_cells=2,
                                             physics=physics,
                                             port_width=None if leak else 0.0))
    assert model.leaks == leak
    assert model.recentres == (not leak and physics == "matched"
                               and mode in ("free", "driven_pressure"))
    rng = np.random.default_rng(7)
    for _ in range(3):
        y = model.y0 * (1.0 + 0.05 * rng.standard_normal(model.y0.size))
        of, nf = model.offset("flow"), model.n_cells - 1
        y[of:of + nf] = 0.05 * rng.standard_normal(nf)
        mech = model.offset("mech")
        y[mech:mech + 8] = rng.standard_normal(8) * [1e-3, 1, 1e-3, 1, 1e-4, 0.1, 5.0, 1e-3]
        fast = kern.rhs_into(0.013, y, model.scal, model.cell, model.ip)
        slow, diag = evaluate(0.013, y, model.scal, model.cell, model.ip)
        np.testing.assert_allclose(fast, slow, rtol=1e-12, atol=1e-12 * np.abs(slow).max())
        # the compiled diagnostics of the time series: the same pressures, volumes, ...
        p, vol, temp, springs, pos = kern.diagnostics(np.array([0.013]), y[None, :],
                                                      model.scal, model.cell, model.ip)
        for got, key in ((p, "pressure"), (vol, "volume"), (temp, "temperature")):
            np.testing.assert_allclose(got[0], diag[key], rtol=1e-12)
        np.testing.assert_allclose(springs[0], [diag["gas_spring_pressure"],
                                                diag["bounce_pressure"]], rtol=1e-12)
        np.testing.assert_allclose(pos[0], [diag["y_p"], diag["y_d"]], rtol=1e-12, atol=1e-18)


def test_initial_state_is_the_schmidt_charge_at_mean_pressure(re1000):
    model = build_model(re1000, NodalOptions(mode="kinematic", regenerator_cells=3))
    assert model.charge_mass == pytest.approx(charge_mass(re1000), rel=1e-14)
    assert model.y0[: model.n_cells].sum() == pytest.approx(charge_mass(re1000), rel=1e-14)
    _, diag = evaluate(0.0, model.y0, model.scal, model.cell, model.ip)
    # kinematic start: y_d = 0 but y_p = -X_p sin(phi); the pressure is uniform
    assert np.ptp(diag["pressure"]) < 1e-9 * diag["pressure"].mean()
    assert model.n_physical == 3 * model.n_cells - 1 + 3 + lay.NMECH + lay.NALT


def test_virial_gas_charges_to_mean_pressure(re1000):
    engine = re1000.with_changes(gas=Gas("helium", re1000.gas.mean_pressure, True))
    model = build_model(engine, NodalOptions(virial_coefficient=2.9e-3, initial_displacement=0.0))
    _, diag = evaluate(0.0, model.y0, model.scal, model.cell, model.ip)
    assert diag["pressure"] == pytest.approx(engine.gas.mean_pressure, rel=1e-9)
    assert model.charge_mass < charge_mass(re1000)  # Z > 1: less gas for the same pressure


def test_real_gas_from_coolprop_or_a_clear_error(re1000):
    """With CoolProp: B from its compressibility (helium: Z > 1). Without: a clear message."""
    engine = re1000.with_changes(gas=Gas("helium", re1000.gas.mean_pressure, True))
    try:
        from freepiston.physics.gas import compressibility
    except ImportError:  # pragma: no cover
        pytest.skip("gas module without compressibility")
    try:
        import CoolProp  # noqa: F401
    except ImportError:
        with pytest.raises(FreepistonError, match="CoolProp"):
            build_model(engine)
        return
    model = build_model(engine)
    b = model.settings["virial_coefficient_m3_per_kg"]
    p = engine.gas.mean_pressure
    for t in (engine.cold_temperature, engine.hot_temperature):  # constant B: Z within 0.5 %
        z = compressibility("helium", p, t)
        rho = p / (z * model.gas.gas_constant * t)
        assert 1.0 + b * rho == pytest.approx(z, rel=5e-3)
    assert b > 0.0


@pytest.mark.parametrize(("options", "field"), [
    (dict(mode="wobble"), "mode"), (dict(max_cycles=0), "cycles"),
    (dict(thermal="warm"), "thermal"), (dict(frequency=-3.0), "frequency"),
    (dict(regenerator_cells=0), "solver.regenerator_cells"),
    (dict(inertance_scale=0.0), "inertance_scale"), (dict(physics="exact"), "physics"),
    (dict(physics="matched", thermal="adiabatic"), "thermal"),
    (dict(leak_time_constant=-1.0), "leak_time_constant"), (dict(port_width=-1e-3), "port_width"),
    (dict(method="rk4"), "method"),
])
def test_bad_options_name_field_value_and_allowed(re1000, options, field):
    with pytest.raises(EngineInputError) as info:
        build_model(re1000, NodalOptions(**options))
    assert info.value.field == field
    assert "allowed" in str(info.value)


def test_volume_through_zero_is_a_solver_error_not_nan(re1000):
    """Stops removed and a displacer stroke larger than the clearance: the expansion volume
    would go negative; the run ends with SolverError('nonfinite'), never NaN output."""
    engine = re1000.with_changes(displacer=replace(re1000.displacer, stroke_limit=0.0))
    opts = NodalOptions(mode="driven", displacer_amplitude=0.03, frequency=30.0, max_cycles=2)
    with pytest.raises(SolverError) as info:
        simulate(engine, opts)
    assert info.value.status == "nonfinite"
    assert "t =" in str(info.value)


@pytest.mark.parametrize("method", ["dopri5", "rosenbrock"])
def test_prescribed_stroke_beyond_stop_is_a_collision(re1000, method):
    opts = NodalOptions(mode="kinematic", displacer_amplitude=0.02, piston_amplitude=0.005,
                        frequency=30.0, max_cycles=2, method=method)
    result = simulate(re1000, opts)
    assert result.status == "collision"
    assert result.event["body"] == "displacer"
    t_hit = math.asin(re1000.displacer.stroke_limit / 0.02) / (2 * math.pi * 30.0)
    assert result.event["time_s"] == pytest.approx(t_hit, rel=1e-6)


def test_driven_displacer_with_locked_piston(re1000):
    """The seed's test: piston locked, displacer driven; the piston stays put and the gas mass
    stored in the expansion space swings with the displacer (the quantity seed 001 compares)."""
    opts = NodalOptions(mode="driven", displacer_amplitude=0.008, frequency=30.0, max_cycles=3,
                        stop_at_steady=False, regenerator_cells=2)
    result = simulate(re1000, opts)
    cyc = result.final
    assert cyc.piston_amplitude_m == 0.0 and cyc.stroke_ratio is None
    assert cyc.displacer_amplitude_m == pytest.approx(0.008, rel=1e-5)
    assert cyc.frequency_hz == pytest.approx(30.0, rel=1e-12)
    assert cyc.mass_max["expansion"] > 1.5 * cyc.mass_min["expansion"]
    data = result.to_dict()
    assert data["stroke_ratio"] is None and data["phase_deg"] is None


def test_cli_json_output(tmp_path, capsys):
    rc = main(["simulate", RE1000_2019, "--cycles", "2", "--json", "--quiet", "--mode", "kinematic",
               "--frequency", "30 Hz", "--piston-amplitude", "6 mm", "--displacer-amplitude",
               "7 mm", "--phase", "70", "--no-steady", "--out", str(tmp_path)])
    assert rc == 0
    data = json.loads(capsys.readouterr().out)
    for key in ("status", "frequency_hz", "piston_amplitude_m", "displacer_amplitude_m",
                "stroke_ratio", "phase_deg", "power_indicated_w", "power_useful_w",
                "power_dissipated_w", "heat_in_w", "efficiency", "energy_closure"):
        assert key in data
    assert data["status"] == "completed"
    assert data["piston_amplitude_m"] == pytest.approx(0.006, rel=1e-4)
    assert data["phase_deg"] == pytest.approx(70.0, abs=1e-3)
    for name in ("summary.json", "cycles.csv", "timeseries.csv", "pv.png", "displacements.png",
                 "cycles.png"):
        assert (tmp_path / name).exists()


def test_cli_physics_matched(capsys):
    rc = main(["simulate", RE1000_2019, "--physics", "matched", "--cycles", "2", "--json",
               "--quiet", "--no-steady", "--set", "solver.regenerator_cells=1"])
    assert rc == 0
    data = json.loads(capsys.readouterr().out)
    assert data["physics"] == "matched" and data["settings"]["thermal"] == "ideal"
    assert data["settings"]["centering"] == "ideal"  # sealed springs, re-charged per cycle
    assert set(data["settings"]["spring_charge_pressures_pa"]) == {"gas_spring", "bounce_space"}
    assert main(["simulate", RE1000_2019, "--physics", "wobble", "--quiet"]) == 2  # no choice


def test_cli_bad_input_exit_status_2(capsys):
    assert main(["simulate", RE1000_2019, "--cycles", "-1", "--quiet"]) == 2
    assert "cycles" in capsys.readouterr().err


def test_alternator_circuit_absorbs_its_impedance_power(re1000):
    """Prescribed piston motion into the alternator circuit (states i, q): after the electrical
    transient, the absorbed and useful powers are those of the mechanical impedance
    (physics/loads.py: D w^2 X^2/2 and its R/(R + R_c) share)."""
    from freepiston.physics.loads import alternator_power

    load = AlternatorLoad(40.0, 0.3, 0.02, 3.0, 5e-4)
    engine = re1000.with_changes(load=load)
    xp, freq = 0.006, 30.0
    opts = NodalOptions(mode="kinematic", piston_amplitude=xp, displacer_amplitude=0.006,
                        frequency=freq, max_cycles=12, stop_at_steady=False,
                        regenerator_cells=1, rtol=1e-9)
    cyc = simulate(engine, opts).final
    absorbed, useful = alternator_power(load, 2 * math.pi * freq, xp)
    assert cyc.power_load_w == pytest.approx(absorbed, rel=1e-4)
    assert cyc.power_useful_w == pytest.approx(useful, rel=1e-4)


def test_external_fluid_wall_follows_the_stream(re1000):
    """One heater cell heated by a stream of capacity rate C entering at T_in: the heat into
    the gas is hA (T_in - T)/(1 + hA/2C), i.e. the wall sits at the stream's mean
    temperature, T_in - Q/(2C)."""
    from freepiston.nodal.reference import _film, _transport

    c_rate, t_in = 15.0, 950.0
    heater = replace(re1000.heater, fluid_inlet_temperature=t_in, fluid_heat_capacity_rate=c_rate)
    model = build_model(re1000.with_changes(heater=heater), NodalOptions(mode="kinematic"))
    y = model.y0.copy()
    _, diag = evaluate(0.0, y, model.scal, model.cell, model.ip)
    temp, p = diag["temperature"], diag["pressure"]
    mu, k = _transport(temp, p, model.scal)
    of = model.offset("flow")
    ha = _film(model.cell, model.scal, y[of:of + model.n_cells - 1], mu, k)[1]
    q = diag["heat"][1]
    assert q == pytest.approx(ha * (t_in - temp[1]) / (1.0 + ha / (2.0 * c_rate)), rel=1e-12)
    assert q == pytest.approx(ha * ((t_in - q / (2.0 * c_rate)) - temp[1]), rel=1e-12)
    dy = kern.rhs_into(0.0, y, model.scal, model.cell, model.ip)
    acc = model.offset("acc") + lay.A_QH
    assert dy[acc] == pytest.approx(q, rel=1e-12)

"""Crank-driven engines entered by their volumes ([kinematic]): the volumes a classical
analysis states, the cycle-mean pressure, the refusals, and the nodal model against the
Schmidt and ideal adiabatic cycles at the crank's motion."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from engine_files import coarse_engine
from freepiston import EngineInputError, load_engine
from freepiston.cli import main
from freepiston.engine import engine_to_raw, read_engine_file
from freepiston.engine.kinematic import check_motion, crank_motion
from freepiston.harmonic import HarmonicOptions, find_periodic_state
from freepiston.linearized.adiabatic import ideal_adiabatic_cycle
from freepiston.nodal import NodalOptions, build_model, simulate
from freepiston.nodal import layout as lay
from freepiston.physics.gas import gas_properties
from freepiston.physics.schmidt import schmidt_cycle

SWEPT = {"alpha": {"expansion_swept_volume": "120 cm^3", "compression_swept_volume": "110 cm^3"},
         "beta": {"displacer_swept_volume": "120 cm^3", "piston_swept_volume": "110 cm^3"},
         "gamma": {"displacer_swept_volume": "120 cm^3", "piston_swept_volume": "110 cm^3"}}
VSW_D, VSW_P, VCL_E, VCL_C, PHASE = 120e-6, 110e-6, 30e-6, 25e-6, math.radians(75.0)


def crank_raw(kind: str, **gas) -> dict:
    """A crank-driven engine with the heat exchangers of the bundled GPU-3."""
    raw, _ = read_engine_file("gpu3")
    raw["kinematic"] = {"type": kind, "frequency": "40 Hz", "phase": "75 deg",
                        "expansion_clearance_volume": "30 cm^3",
                        "compression_clearance_volume": "25 cm^3", **SWEPT[kind]}
    raw["gas"] = {"species": "helium", **(gas or {"mean_pressure": "4 MPa"})}
    return raw


def volumes(engine, n: int = 3600) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Expansion and compression volumes of the model over the crank's motion, and ``wt``."""
    m = crank_motion(engine)
    wt = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
    yd, yp = m.displacer_amplitude * np.sin(wt), m.piston_amplitude * np.sin(wt - m.phase)
    ad, ar = engine.displacer.area, engine.displacer.rod_area
    ve = engine.expansion_space.mid_stroke_volume + ad * yd
    vc = engine.compression_space.mid_stroke_volume + engine.piston.area * yp - (ad - ar) * yd
    return ve, vc, wt


@pytest.mark.parametrize("kind", ["alpha", "beta", "gamma"])
def test_volumes_are_those_of_the_classical_engine(kind):
    """Expansion space: clearance + V_swd (1 - cos(wt - 90 deg))/2 for every type; the
    compression space as each type's geometry adds its sweeps (Urieli & Berchowitz's
    sinusoids for alpha; beta overlap from the textbook formula)."""
    ve, vc, wt = volumes(load_engine(crank_raw(kind)))
    theta = wt - PHASE - np.pi / 2  # the crank angle at which the piston is at its outer end
    np.testing.assert_allclose(ve, VCL_E + VSW_D / 2 * (1 + np.cos(theta + PHASE)), rtol=1e-12)
    piston = VSW_P / 2 * (1 + np.cos(theta))
    if kind == "alpha":
        expected = VCL_C + piston
    else:  # the displacer's cold side sweeps what its hot side gives up
        expected = VCL_C + VSW_D / 2 * (1 - np.cos(theta + PHASE)) + piston
        if kind == "beta":  # one cylinder: the overlap makes the least volume the clearance
            overlap = (VSW_D + VSW_P) / 2 - 0.5 * math.sqrt(
                VSW_D**2 + VSW_P**2 - 2 * VSW_D * VSW_P * math.cos(PHASE))
            expected = expected - overlap
    np.testing.assert_allclose(vc, expected, rtol=1e-12)
    assert ve.min() == pytest.approx(VCL_E, rel=1e-6)
    if kind == "gamma":  # the two cylinders do not reach their smallest volumes together
        assert vc.min() > 1.01 * VCL_C
    else:
        assert vc.min() == pytest.approx(VCL_C, rel=1e-6)


def test_cycle_mean_pressure_reproduces_the_engine_of_its_mid_stroke_pressure():
    """``cycle_mean_pressure`` is the time mean of the Schmidt cycle at the crank's motion:
    the engine it gives has that mean (closed form and brute force), and the file that gives
    the resulting ``mean_pressure`` instead is the same engine."""
    by_mean = load_engine(crank_raw("beta", cycle_mean_pressure="4.13 MPa"))
    m = crank_motion(by_mean)
    cycle = schmidt_cycle(by_mean, m.piston_amplitude, m.displacer_amplitude, m.phase,
                          m.frequency)
    assert cycle.pressure_mean == pytest.approx(4.13e6, rel=1e-12)
    ve, vc, _ = volumes(by_mean)
    e = by_mean
    dead = (e.heater.volume / e.hot_temperature + e.regenerator.volume
            / e.regenerator_temperature + e.cooler.volume / e.cold_temperature)
    r = gas_properties("helium").gas_constant
    p = (e.gas.mean_pressure * e.reduced_volume()) / (ve / e.hot_temperature
                                                       + vc / e.cold_temperature + dead)
    assert np.mean(p) == pytest.approx(4.13e6, rel=1e-9)  # the same charge M R = p0 S0
    assert e.gas.mean_pressure < 4.13e6  # the mid-stroke pressure is below the cycle mean
    by_mid = load_engine(crank_raw("beta", mean_pressure=e.gas.mean_pressure))
    assert by_mid == by_mean
    charge = e.gas.mean_pressure * e.reduced_volume() / r
    assert load_engine(crank_raw("beta", charge_mass=charge)).gas.mean_pressure == (
        pytest.approx(e.gas.mean_pressure, rel=1e-12))


@pytest.mark.parametrize("kind", ["alpha", "beta", "gamma"])
def test_round_trip_of_a_crank_driven_engine(kind):
    engine = load_engine(crank_raw(kind))
    assert engine.drive.kind == kind
    assert load_engine(engine_to_raw(engine)) == engine


@pytest.mark.parametrize(("change", "field", "words"), [
    ({"piston": {"mass": 1.0}}, "piston", "not allowed with [kinematic]"),
    ({"gas": {"species": "helium", "mean_pressure": 4e6, "cycle_mean_pressure": 4e6}},
     "gas.mean_pressure", "exactly one of"),
    ({"kinematic": {"type": "alpha", "frequency": 40, "phase": 90,
                    "displacer_swept_volume": 1e-4, "compression_swept_volume": 1e-4,
                    "expansion_clearance_volume": 3e-5, "compression_clearance_volume": 3e-5}},
     "kinematic.displacer_swept_volume", "not allowed for type = 'alpha'"),
    ({"kinematic": {"type": "gamma", "frequency": 40, "phase": 90,
                    "displacer_swept_volume": 1e-4, "expansion_clearance_volume": 3e-5,
                    "compression_clearance_volume": 3e-5}},
     "kinematic.piston_swept_volume", "required for type = 'gamma'"),
])
def test_a_wrong_crank_table_is_refused_by_name(change, field, words):
    raw = {**crank_raw("beta"), **change}
    with pytest.raises(EngineInputError, match=field.replace(".", r"\.")) as err:
        load_engine(raw)
    assert words in str(err.value)


def test_cycle_mean_pressure_needs_a_prescribed_motion():
    raw, _ = read_engine_file("re1000")
    raw["gas"] = {"species": "helium", "cycle_mean_pressure": "7 MPa"}
    with pytest.raises(EngineInputError, match="without \\[kinematic\\]"):
        load_engine(raw)


@pytest.mark.parametrize("old", ["clearance_volume", "clearance_length"])
def test_the_old_clearance_names_are_refused_with_what_to_write(old):
    raw, _ = read_engine_file("re1000")
    raw["compression_space"] = {old: "18.3 mm" if old.endswith("length") else "47 cm^3"}
    with pytest.raises(EngineInputError, match="mid_stroke_") as err:
        load_engine(raw)
    assert "not the clearance" in str(err.value)
    with pytest.raises(EngineInputError, match="renamed"):
        load_engine("re1000", overrides={f"expansion_space.{old}": 1e-5})


def test_free_motion_solvers_refuse_a_crank_driven_engine():
    engine = load_engine("gpu3")
    with pytest.raises(EngineInputError, match="no free motion"):
        build_model(engine, NodalOptions(mode="free"))
    from freepiston.linearized.elements import Elements
    from freepiston.linearized.parameters import engine_parameters

    with pytest.raises(EngineInputError, match="linearized"):
        engine_parameters(engine, Elements())


def test_the_motion_check_counts_the_displacers_share_of_the_compression_space():
    """RE-1000, X_p = 10 mm and X_d = 15 mm (each inside its stroke limit): in phase the
    sweeps cancel in the compression space, in antiphase they add to more than it holds."""
    e = load_engine("re1000")
    xp, xd = 0.010, 0.015
    assert xp < e.piston.stroke_limit and xd < e.displacer.stroke_limit
    assert e.piston.area * xp < e.compression_space.mid_stroke_volume  # the piston alone fits
    check_motion(e, xp, xd, 0.0)
    with pytest.raises(EngineInputError, match="compression space no volume"):
        check_motion(e, xp, xd, math.pi)
    with pytest.raises(EngineInputError, match="compression space"):
        build_model(e, NodalOptions(mode="kinematic", piston_amplitude=xp,
                                    displacer_amplitude=xd, phase=math.pi))
    assert main(["show", "re1000", "--piston-amplitude", "10 mm", "--displacer-amplitude",
                 "15 mm", "--phase", "180"]) == 2


def test_show_states_the_motion_volumes_work_and_both_ideal_cycles(capsys):
    """``show gpu3``: the swept and smallest volumes of the crank's motion are the table's;
    the Schmidt efficiency is Carnot's, the ideal adiabatic one below it; the cycle-mean
    pressure is the file's."""
    assert main(["show", "gpu3", "--json"]) == 0
    derived = {k: v["value"] for k, v in json.loads(capsys.readouterr().out)["derived"].items()}
    raw, _ = read_engine_file("gpu3")
    e = load_engine("gpu3")
    assert derived["piston_swept_volume"] == pytest.approx(114.13e-6, rel=1e-12)
    assert derived["displacer_swept_volume"] == pytest.approx(120.82e-6, rel=1e-12)
    assert derived["expansion_smallest_volume"] == pytest.approx(30.52e-6, rel=1e-9)
    assert derived["compression_smallest_volume"] == pytest.approx(28.68e-6, rel=1e-9)
    assert derived["schmidt_cycle_mean_pressure"] == pytest.approx(4.13e6, rel=1e-12)
    carnot = 1.0 - e.cold_temperature / e.hot_temperature
    assert derived["schmidt_efficiency"] == pytest.approx(carnot, rel=1e-12)
    assert 0.5 * carnot < derived["adiabatic_efficiency"] < carnot
    assert derived["schmidt_net_work"] * 41.7 == pytest.approx(
        derived["schmidt_indicated_power"], rel=1e-12)
    assert "cycle_mean_pressure" in raw["gas"]
    assert main(["show", "gpu3"]) == 0
    text = capsys.readouterr().out
    assert "at mid-stroke, nominal temperatures" in text
    assert "net work per cycle" in text and "2 x stroke limit" not in text


@pytest.fixture(scope="module")
def gpu3():
    """The bundled gpu3 on the coarse grid (the runs below set their regenerator cells)."""
    return coarse_engine("gpu3")


def test_kinematic_run_defaults_to_the_crank_motion(gpu3):
    model = build_model(gpu3, NodalOptions(mode="kinematic"))
    m = crank_motion(gpu3)
    got = [model.scal[k] for k in (lay.S_OMEGA, lay.S_XP, lay.S_XD, lay.S_PHI)]
    assert got == pytest.approx([2 * math.pi * 41.7, m.piston_amplitude, m.displacer_amplitude,
                                 math.radians(90.0)], rel=1e-12)
    assert 2 * gpu3.piston.area * m.piston_amplitude == pytest.approx(114.13e-6, rel=1e-12)
    assert model.settings["motion"]["phase_deg"] == pytest.approx(90.0, rel=1e-12)


def ideal_run(engine, thermal: str, cycles: int):
    """No flow friction, inertance / 100: the reference analyses' assumptions (isothermal:
    Schmidt; ideal: Urieli & Berchowitz's adiabatic spaces and ideal exchangers)."""
    opts = NodalOptions(mode="kinematic", thermal=thermal, friction_scale=0.0,
                        inertance_scale=1e-2, max_cycles=cycles, regenerator_cells=2,
                        stop_at_steady=False)
    return simulate(engine, opts)


def test_nodal_isothermal_run_of_the_gpu3_is_the_schmidt_cycle(gpu3):
    m = crank_motion(gpu3)
    ref = schmidt_cycle(gpu3, m.piston_amplitude, m.displacer_amplitude, m.phase, m.frequency)
    result = ideal_run(gpu3, "isothermal", 6)  # measured: 3.1e-5 from Schmidt's work
    cyc = result.final
    assert cyc.frequency_hz == pytest.approx(41.7, rel=1e-9)
    assert cyc.phase_deg == pytest.approx(90.0, abs=1e-3)
    assert cyc.power_indicated_w / 41.7 == pytest.approx(ref.net_work, rel=1e-3)
    assert cyc.pressure_mean_pa == pytest.approx(4.13e6, rel=1e-3)
    assert cyc.efficiency == pytest.approx(cyc.power_indicated_w / cyc.heat_in_w, rel=1e-12)


def test_nodal_ideal_run_of_the_gpu3_is_the_ideal_adiabatic_cycle(gpu3):
    m = crank_motion(gpu3)
    ref = ideal_adiabatic_cycle(gpu3, m.piston_amplitude, m.displacer_amplitude, m.phase)
    cyc = ideal_run(gpu3, "ideal", 12).final  # measured: all within 3e-5
    assert cyc.power_indicated_w / 41.7 == pytest.approx(ref["work"], rel=1e-3)
    assert cyc.heat_in_w / 41.7 == pytest.approx(ref["work_expansion"], rel=1e-3)
    assert cyc.efficiency == pytest.approx(ref["work"] / ref["work_expansion"], rel=1e-3)
    assert cyc.temperature_expansion_k == pytest.approx(ref["T_e"], rel=1e-3)
    assert cyc.temperature_compression_k == pytest.approx(ref["T_c"], rel=1e-3)


@pytest.mark.parametrize("thermal", ["isothermal", "ideal"])
def test_harmonic_balance_of_the_crank_driven_gpu3_is_the_ideal_cycle(gpu3, thermal):
    """Harmonic balance at the crank's own motion (no free-mode model is built first; the
    crank's throw is the stroke limit, which its series reaches to round-off: no collision): the
    Schmidt cycle for isothermal cells, the ideal adiabatic cycle for ideal exchangers."""
    m = crank_motion(gpu3)
    state = find_periodic_state(gpu3, HarmonicOptions(
        harmonics=16, mode="kinematic", thermal=thermal, friction_scale=0.0,
        inertance_scale=1e-2, regenerator_cells=2, stability=False))
    assert state.status == "ok", state.message
    s = state.summary
    assert state.frequency == pytest.approx(41.7, rel=1e-12)
    if thermal == "isothermal":
        ref = schmidt_cycle(gpu3, m.piston_amplitude, m.displacer_amplitude, m.phase, 41.7)
        assert s.power_indicated_w / 41.7 == pytest.approx(ref.net_work, rel=1e-3)
    else:
        ref = ideal_adiabatic_cycle(gpu3, m.piston_amplitude, m.displacer_amplitude, m.phase)
        assert s.power_indicated_w / 41.7 == pytest.approx(ref["work"], rel=1e-3)
        assert s.heat_in_w / 41.7 == pytest.approx(ref["work_expansion"], rel=1e-3)


def test_editing_a_crank_field_derives_the_geometry_again():
    """A sweep edits ``kinematic.*`` through the file: areas and volumes follow."""
    from freepiston.engine.fields import field_value, model_paths, with_field

    e = load_engine("gpu3")
    assert not any(p.startswith("drive.") for p in model_paths(e))
    changed = with_field(e, "kinematic.compression_swept_volume", 2e-4)
    assert 2 * changed.piston.area * changed.piston.stroke_limit == pytest.approx(2e-4)
    assert changed.compression_space.mid_stroke_volume == pytest.approx(28.68e-6 + 1e-4)
    assert field_value(changed, "kinematic.phase") == 90.0

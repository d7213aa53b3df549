"""Heater and cooler walls: the conductance from the source (sink) to the gas-side wall
(docs/physics.md, "Heater and cooler walls").

Closed forms: the series conductance ``1/G = 1/(h_ext A_o) + ln(r_o/r_i)/(2 pi k L n)``; on
a motionless engine the flux into the heater's gas is ``(T_s - T_g)/(1/hA + 1/G)`` with the
laminar tube film. Limits: the walls switched off reproduce the engine with a held wall to
the bit in both solvers, a near-infinite conductance reproduces it to the conductance
ratio. The limit cycle with the walls (and the leak past the displacer body) closes its
energy balance; the two solvers' wall temperatures follow from the same conductance and
agree at small stroke on a refined grid (slow).
"""

from __future__ import annotations

import math

import pytest
from scipy.optimize import fsolve

from engine_files import SMALL_CELLS, load_refused
from freepiston import load_engine
from freepiston.engine.loading import build_engine
from freepiston.engine.writing import engine_to_raw
from freepiston.limit_cycle.shooting import LimitCycleOptions, find_limit_cycle
from freepiston.linearized.elements import ELEMENT_NAMES
from freepiston.linearized.kernel import O, heat_balance
from freepiston.linearized.solver import machine, steady
from freepiston.nodal import NodalOptions, simulate
from freepiston.nodal import layout as lay
from freepiston.nodal.model import build_model
from freepiston.nodal.reference import evaluate as reference_rhs
from freepiston.nodal.rhs import rhs_into
from freepiston.physics.exchanger_walls import wall_conductance
from freepiston.physics.gas import gas_properties
from freepiston.physics.laws import TUBE_LAMINAR_NUSSELT

WALLS = {"heater.wall_thickness": "0.5 mm", "heater.external_film_coefficient": "300 W/(m^2*K)",
         "cooler.wall_thickness": "0.5 mm", "cooler.external_film_coefficient": "300 W/(m^2*K)"}
NO_WALLS = ",".join(n for n in ELEMENT_NAMES if n != "exchanger_walls")  # every other one


@pytest.fixture(scope="module")
def walled():
    return load_engine("re1000", overrides=WALLS)


def test_series_conductance_is_the_closed_form(walled):
    """Outside film on ``2 pi r_o L n`` and radial conduction at the stainless steel's
    conductivity at the source temperature, in series; a given outside conductance instead
    of the film; and the round trip through the engine file."""
    for hx in (walled.heater, walled.cooler):
        n, length, r_i = hx.tube_count, hx.length, 0.5 * hx.inner_diameter
        r_o = r_i + 0.5e-3
        k = 14.9 + 0.0150 * (hx.wall_temperature - 300.0)
        resistance = (1 / (300.0 * 2 * math.pi * r_o * length * n)
                      + math.log(r_o / r_i) / (2 * math.pi * k * length * n))
        assert wall_conductance(hx) == pytest.approx(1 / resistance, rel=1e-12)
    given = load_engine("re1000", overrides={"cooler.external_conductance": "2 kW/K"})
    assert wall_conductance(given.cooler) == pytest.approx(2000.0, rel=1e-14)
    assert math.isinf(wall_conductance(given.heater))
    assert build_engine(engine_to_raw(walled)) == walled


def test_wall_fields_are_refused_where_they_mean_nothing():
    load_refused("re1000", {"heater.wall_material": "copper"}, r"heater\.wall_material")
    load_refused("re1000", {"cooler.external_film_coefficient": "1 kW/(m^2*K)",
                            "cooler.external_conductance": "1 kW/K"},
                 r"cooler\.external_conductance")
    load_refused("re1000", {"heater.wall_thickness": "0.5 mm",
                            "heater.fluid_inlet_temperature": "900 K",
                            "heater.fluid_heat_capacity_rate": "100 W/K"},
                 r"heater\.fluid_inlet_temperature")
    load_refused("re1000", {"heater.wall_thickness": "0.2 m"}, r"heater\.wall_thickness")


def test_motionless_heater_flux_is_the_series_closed_form(walled):
    """Bodies at rest, no flow, the heater's gas 40 K below the source: the heat into it is
    ``(T_s - T_g)/(1/hA + 1/G)`` with the laminar film ``Nu k A_w / d`` (Nu = 3.66 at rest);
    the NumPy transcription gives the same."""
    model = build_model(walled, NodalOptions(mode="kinematic", piston_amplitude=0.0,
                                             displacer_amplitude=0.0, frequency=30.0,
                                             **SMALL_CELLS))
    y = model.y0.copy()
    n, ts = model.n_cells, walled.hot_temperature
    t_gas = ts - 40.0
    y[n + 1] = y[1] * model.scal[lay.S_CV] * t_gas  # heater cell's internal energy
    f = rhs_into(0.0, y, model.scal, model.cell, model.ip)
    ref, _ = reference_rhs(0.0, y, model.scal, model.cell, model.ip)
    hx, gas = walled.heater, gas_properties(walled.gas.species)
    rho = y[1] / model.cell[lay.C_V0, 1]
    p = rho * gas.gas_constant * t_gas
    k = float(gas.conductivity(t_gas, p))
    ha = TUBE_LAMINAR_NUSSELT * k / hx.inner_diameter * hx.wetted_area
    expected = (ts - t_gas) / (1 / ha + 1 / wall_conductance(hx))
    oc = model.offset("acc")
    assert f[oc + lay.A_QH] == pytest.approx(expected, rel=1e-9)
    assert ref[oc + lay.A_QH] == pytest.approx(f[oc + lay.A_QH], rel=1e-12)
    assert expected < 0.9 * ha * (ts - t_gas)  # the wall matters here


def test_walls_off_reproduce_the_held_wall(walled):
    """Nodal (``exchanger_walls=False``) and linearized (element off): the held-wall engine
    to the bit; a 1e9 W/K outside conductance: to the conductance ratio."""
    opt = {"max_cycles": 2, "stop_at_steady": False, **SMALL_CELLS}
    plain = simulate(load_engine("re1000"), NodalOptions(**opt)).final
    off = simulate(walled, NodalOptions(exchanger_walls=False, **opt)).final
    stiff = simulate(load_engine("re1000", overrides={"heater.external_conductance": "1e9 W/K",
                                                      "cooler.external_conductance": "1e9 W/K"}),
                     NodalOptions(**opt)).final
    for key in ("piston_amplitude_m", "power_indicated_w", "heat_in_w", "energy_closure"):
        assert getattr(off, key) == getattr(plain, key)
        assert getattr(stiff, key) == pytest.approx(getattr(plain, key), rel=1e-6)
    assert off.temperature_drop_heater_wall_k == 0.0
    assert off.temperature_heater_wall_k == walled.hot_temperature
    assert 0 < stiff.temperature_drop_heater_wall_k < 1e-5
    lin_plain, lin_off = steady(load_engine("re1000")), steady(walled, elements=NO_WALLS)
    assert lin_plain.piston_amplitude == lin_off.piston_amplitude
    assert lin_plain.heat_in == lin_off.heat_in
    lin_on = steady(walled)
    assert lin_on.to_dict()["temperature_drop_heater_wall_k"] > 0
    assert lin_on.power_useful < lin_plain.power_useful


@pytest.fixture(scope="module")
def walled_cycle():
    """Limit cycle of the RE-1000 with its walls and a leaking displacer body seal."""
    e = load_engine("re1000", overrides={**WALLS, "seals.body_gap": "30 um",
                                         "seals.body_length": "20 mm"})
    return find_limit_cycle(e, options=LimitCycleOptions(**SMALL_CELLS))


def test_limit_cycle_with_walls_closes_its_energy_balance(walled_cycle):
    """The periodic state's gas first law closes to 1e-4 of the heat input; the wall
    temperatures are the source's and sink's shifted by the exchangers' heat over G."""
    assert walled_cycle.status == "ok", walled_cycle.message
    s = walled_cycle.summary
    assert abs(s.energy_closure) < 1e-4
    assert s.heat_body_seal_w > 0
    e = load_engine("re1000", overrides=WALLS)
    for name, hx, heat in (("heater", e.heater, s.heat_heater_w),
                           ("cooler", e.cooler, -s.heat_cooler_w)):
        drop = getattr(s, f"temperature_drop_{name}_wall_k")
        assert drop == pytest.approx(heat / wall_conductance(hx), rel=1e-12) and drop > 0
    assert s.temperature_heater_wall_k == pytest.approx(
        e.hot_temperature - s.temperature_drop_heater_wall_k, rel=1e-14)
    assert s.temperature_cooler_wall_k == pytest.approx(
        e.cold_temperature + s.temperature_drop_cooler_wall_k, rel=1e-14)


def _linearized_at(engine, x, freq):
    """The linearized model at an imposed motion (``X_p = X_d = x``, 60 deg), its exchanger
    gas temperatures solved from Eqs. (43)-(44)."""
    m = machine(engine, "all", "quadrature", 7)
    th, tk = engine.hot_temperature, engine.cold_temperature

    def state(u):
        return m.evaluate(x, 1.0, math.radians(60.0), 2 * math.pi * freq, u[0] * th, u[1] * tk)

    u = fsolve(lambda u: heat_balance(m.par, state(u), u[0] * th, u[1] * tk), [0.99, 1.01])
    return state(u)


@pytest.mark.slow
def test_solvers_wall_temperatures_agree_at_small_stroke(walled):
    """1 mm strokes at 40 Hz, 2-16-2 cells, static conduction off (past the gas in both):
    the heater's mean wall drop within 20 % (measured 13 %); both solvers' drops are their
    exchanger heats over the same conductance, so the cooler's differ as its heats do
    (75 % at this grid: the nodal regenerator loss, which falls with the cell count, lands
    in the cooler; docs/nodal.md, section 10)."""
    x, freq = 1e-3, 40.0
    out = _linearized_at(walled, x, freq)
    run = simulate(walled, NodalOptions(
        mode="kinematic", piston_amplitude=x, displacer_amplitude=x, phase=math.radians(60.0),
        frequency=freq, max_cycles=400, heater_cells=2, cooler_cells=2, regenerator_cells=16,
        conduction=False)).final
    lin_drop = walled.hot_temperature - out[O.T_wall_h]
    assert run.temperature_drop_heater_wall_k == pytest.approx(lin_drop, rel=0.2)
    lin_cooler = out[O.T_wall_k] - walled.cold_temperature
    assert run.temperature_drop_cooler_wall_k / lin_cooler == pytest.approx(
        -run.heat_cooler_w / out[O.Q_k], rel=1e-9)

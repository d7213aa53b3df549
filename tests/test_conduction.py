"""Static conduction from the hot to the cold end (docs/physics.md, "Static conduction").

Closed forms: a rod of linear conductivity between fixed temperatures conducts
``k(T_mean) A dT / L`` (Kirchhoff's transform), whatever its cells; the paths add in
parallel. The nodal matrix conducts between its nodes (its end faces touch no wall), the
housing and walls past the gas; the linearized element splits them the same way: the
walls' leak past the gas, the matrix's between the exchangers' gas temperatures through
the exchangers.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from engine_files import RE1000_2019, SMALL_CELLS
from freepiston import load_engine
from freepiston.errors import EngineInputError
from freepiston.linearized.solver import steady
from freepiston.nodal import NodalOptions, simulate
from freepiston.nodal import layout as lay
from freepiston.nodal import rhs as kern
from freepiston.nodal.model import build_model
from freepiston.physics.conduction import conduction_paths, conductivity, kirchhoff_profile

WALLS = {"conduction.housing_wall_thickness": "2 mm", "conduction.cylinder_wall_thickness":
         "3 mm", "conduction.displacer_wall_thickness": "1 mm",
         "conduction.wall_length": "60 mm"}


@pytest.fixture(scope="module")
def engine():
    return load_engine(RE1000_2019, overrides=WALLS)


def rod(material, area, length, th, tk):
    """``(A/L) int k dT`` by quadrature of the material's conductivity."""
    t = np.linspace(tk, th, 2001)
    k = np.array([conductivity(material, x) for x in t])
    return area / length * float(np.sum(0.5 * (k[1:] + k[:-1]) * np.diff(t)))


def test_paths_are_k_a_dt_over_l(engine):
    """Each conductance times dT is the rod's ``(A/L) int k dT``; the walls' sections."""
    th, tk = engine.hot_temperature, engine.cold_temperature
    paths = conduction_paths(engine)
    c, regen = engine.conduction, engine.regenerator
    d = math.sqrt(4 * engine.displacer.area / math.pi)
    cases = ((paths.matrix, regen.material, paths.matrix_area, regen.length),
             (paths.housing, c.housing_material, paths.housing_area, regen.length),
             (paths.cylinder, c.wall_material, math.pi * (d + 3e-3) * 3e-3, 0.06),
             (paths.displacer, c.wall_material, math.pi * (d - 1e-3) * 1e-3, 0.06))
    for g, material, area, length in cases:
        assert g * (th - tk) == pytest.approx(rod(material, area, length, th, tk), rel=1e-9)
    assert paths.matrix_area == pytest.approx((1 - regen.porosity) * regen.housing_area)


def test_kirchhoff_profile_is_the_steady_rod():
    """The profile conducts the same heat through every slice (``k dT/dx`` constant)."""
    e = load_engine(RE1000_2019)
    x = np.linspace(0.0, 1.0, 4001)
    t = kirchhoff_profile(e.regenerator.material, 900.0, 300.0, x)
    k = np.array([conductivity(e.regenerator.material, v) for v in t])
    flux = -k[1:-1] * np.gradient(t, x)[1:-1]
    assert t[0] == pytest.approx(900.0) and t[-1] == pytest.approx(300.0)
    assert np.ptp(flux) < 1e-5 * flux.mean()


@pytest.mark.parametrize("cells", [1, 3, 8])
def test_nodal_matrix_on_the_steady_profile_conducts_the_closed_form(engine, cells):
    """Motionless, no gas-to-solid heat transfer, the matrix nodes on the Kirchhoff profile:
    every link between nodes carries ``G_matrix dT``, so the inner nodes hold and the end
    nodes lose and gain exactly that (the end faces touch no wall); the housing and walls
    conduct ``G_bypass dT`` past the gas, for any number of cells."""
    opt = NodalOptions(mode="kinematic", piston_amplitude=0.0, displacer_amplitude=0.0,
                       frequency=30.0, thermal="adiabatic", regenerator_cells=cells)
    model = build_model(engine, opt)
    ot, oc = model.offset("matrix"), model.offset("acc")
    th, tk = engine.hot_temperature, engine.cold_temperature
    y = model.y0.copy()
    y[ot:ot + cells] = kirchhoff_profile(engine.regenerator.material, th, tk,
                                         (np.arange(cells) + 0.5) / cells)
    f = kern.rhs_into(0.0, y, model.scal, model.cell, model.ip)
    paths = conduction_paths(engine)
    heat = f[ot:ot + cells] * model.cell[lay.C_CM, 1 + model.settings["cells"]["heater"]]
    expected = np.zeros(cells)
    if cells > 1:
        expected[[0, -1]] = [-paths.matrix * (th - tk), paths.matrix * (th - tk)]
    assert heat == pytest.approx(expected, rel=1e-10, abs=1e-12 * paths.matrix * (th - tk))
    assert f[oc + lay.A_QCOND_H] == f[oc + lay.A_QCOND_K] == 0.0
    summary = simulate(engine, NodalOptions(**{**opt.to_dict(), "max_cycles": 1,
                                               "stop_at_steady": False})).cycles[-1]
    assert summary.heat_conduction_w == pytest.approx(paths.bypass * (th - tk), rel=1e-12)


def test_linearized_conduction_is_the_nodal_models_split(engine):
    """The walls bypass the gas between the sources, ``G_b (T_h - T_k)`` (the nodal model's
    ``wall_leak``, reported as ``heat_conduction_w`` by both); the matrix conducts between its
    ends, held by the gas at ``T_wh``, ``T_wk``, so the exchangers carry its
    ``G_m (T_wh - T_wk)`` beside the expansion work and the regenerator loss (Eq. 43)."""
    from freepiston.nodal.cycles import wall_leak

    on = steady(engine, elements="all")
    paths = conduction_paths(engine)
    bypass = paths.bypass * (engine.hot_temperature - engine.cold_temperature)
    assert on.status == "ok"
    assert on.heat_conduction == pytest.approx(bypass, rel=1e-12)
    assert bypass == pytest.approx(wall_leak(build_model(engine, NodalOptions())), rel=1e-12)
    d = on.to_dict()
    c = d["coefficients"]
    matrix = d["heat_in_w"] - bypass - on.power_expansion - on.regenerator_heat * (1 - c["eps_rg"])
    assert matrix == pytest.approx(paths.matrix * (on.T_wh - on.T_wk), rel=1e-9)
    assert d["heat_out_w"] - bypass - on.power_compression - on.regenerator_heat * (
        1 - c["eps_rg"]) == pytest.approx(matrix, rel=1e-9)


def test_switched_off_reproduces_the_engine_without_paths():
    """No table, or the paths switched off in the nodal model: the same run to the bit."""
    short = NodalOptions(max_cycles=3, stop_at_steady=False, regenerator_cells=2)
    plain = simulate(load_engine(RE1000_2019), short).to_dict()
    off = simulate(load_engine(RE1000_2019, overrides=WALLS),
                   NodalOptions(max_cycles=3, stop_at_steady=False, regenerator_cells=2,
                                conduction=False)).to_dict()
    for key in ("piston_amplitude_m", "power_indicated_w", "heat_in_w", "energy_closure"):
        assert plain[key] == off[key]
    assert off["heat_conduction_w"] == 0.0


def test_steady_run_with_conduction_closes_its_balances(engine):
    """At the periodic state the gas's first law closes, and the matrix's own balance holds:
    its end faces touch no wall, so over the cycle it gives the gas as much heat as it takes
    (what it conducts from its hot to its cold end reaches it through the gas)."""
    opt = NodalOptions(**SMALL_CELLS, steady_tolerance=1e-5)
    result = simulate(engine, opt)
    s = result.cycles[-1]
    assert result.status == "ok"
    assert abs(s.energy_closure) < 1e-4
    walls = conduction_paths(engine).bypass * (engine.hot_temperature - engine.cold_temperature)
    assert s.heat_conduction_w == pytest.approx(walls, rel=1e-12)
    assert s.heat_in_w == pytest.approx(s.heat_expansion_w + s.heat_heater_w
                                        + s.heat_conduction_w, rel=1e-12)
    assert s.heat_out_w == pytest.approx(-(s.heat_cooler_w + s.heat_compression_w) + walls,
                                         rel=1e-12)
    assert abs(s.heat_regenerator_w) < 2e-3 * walls


def test_walls_need_a_length():
    with pytest.raises(EngineInputError, match=r"conduction\.wall_length"):
        load_engine(RE1000_2019, overrides={"conduction.cylinder_wall_thickness": "3 mm"})

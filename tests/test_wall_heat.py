"""Wall heat transfer in the gas spaces (docs/physics.md, "Wall heat transfer in the gas
spaces"): Kornhauser and Smith's complex Nusselt number in the nodal model and its
describing function in the linearized one.

Closed forms: a sinusoidally compressed closed space has the complex index
``n* = 1 + (gamma - 1)/(1 - i eps)``, whose imaginary part is the hysteresis loss
``w p |V_1|^2 Im(n*)/(2 V)``; the nodal gas spring and bounce space (time-resolved, their
entropy factors states) lose that at small amplitude, and so does the linearized element.
Limits: Nu -> 0 is today's adiabatic spring, Nu -> inf the isothermal one; the laminar
thin-layer Nusselt number ``(1 + i) sqrt(2 Pe)`` gives the boundary-layer estimate of
``linearized.losses`` at high Pe.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from engine_files import SMALL_CELLS, load_refused
from freepiston import load_engine
from freepiston.linearized import parameters as P  # noqa: N812
from freepiston.linearized.kernel import O
from freepiston.linearized.losses import hysteresis_damping
from freepiston.linearized.parameters import EB, EGS
from freepiston.linearized.solver import machine, steady
from freepiston.nodal import NodalOptions, build_model, simulate
from freepiston.nodal import layout as lay
from freepiston.nodal.reference import evaluate as reference_rhs
from freepiston.nodal.results import build_series
from freepiston.nodal.rhs import rhs_into
from freepiston.nodal.solver import integrate
from freepiston.physics.gas import gas_properties
from freepiston.physics.laws import complex_index
from freepiston.physics.walls import (
    film,
    hysteresis_power,
    peclet,
    space_epsilon,
    space_walls,
    spring_describing,
)

XP, XD, PHI, FREQ = 2e-3, 2e-3, math.radians(60.0), 30.1
SPRINGS = {"gas_spring": ("pressure_gas_spring_pa", XD), "bounce": ("pressure_bounce_pa", XP)}


@pytest.fixture(scope="module")
def engine():
    return load_engine("re1000")


def kinematic(**kw) -> NodalOptions:
    base = dict(mode="kinematic", piston_amplitude=XP, displacer_amplitude=XD, phase=PHI,
                frequency=FREQ, friction_scale=0.0, stop_at_steady=False, record_cycles=1,
                **SMALL_CELLS)
    base.update(kw)
    return NodalOptions(**base)


@pytest.fixture(scope="module")
def small_stroke(engine):
    """2 mm strokes at 30.1 Hz: 8 cycles (the springs' gas settles in ~5), then one more
    recorded, ``(model, state at its start, at its end, its series)``."""
    options = kinematic(max_cycles=8)
    run = simulate(engine, options)
    model = build_model(engine, options)
    t0 = run.final.time_s
    y1, ts, ys = integrate(model, run.final_state, t0, t0 + 1.0 / FREQ, samples=400)
    return model, run.final_state, y1, build_series(model, ts, ys)


def spring_geometry(engine, name: str) -> tuple[float, float]:
    """``(face area, mean volume)`` of a spring."""
    if name == "gas_spring":
        return engine.displacer.rod_area, engine.gas_spring.mean_volume
    return engine.piston.area, engine.bounce_space.mean_volume


def work_on_gas(series, name: str, engine) -> float:
    """Mean power the body does on the spring's gas over the recorded cycle, ``-oint p dV``
    (the hysteresis loss at the periodic state; its transient part is a slow drift's)."""
    t, p = series.time, series.columns[SPRINGS[name][0]]
    area = spring_geometry(engine, name)[0]
    y = series.columns["y_d_m" if name == "gas_spring" else "y_p_m"]
    return float(area * np.trapezoid(p, y) / (t[-1] - t[0]))


def test_complex_index_limits():
    gamma = 5.0 / 3.0
    assert complex_index(gamma, 0.0) == gamma  # Nu -> 0: adiabatic
    assert complex_index(gamma, 1e9 * (1 + 1j)) == pytest.approx(1.0, abs=1e-8)  # isothermal
    n = complex_index(gamma, 0.3 * (1 + 1j))
    assert 1.0 < n.real < gamma and n.imag > 0.0  # between the two, with a loss


@pytest.mark.parametrize("name", ["gas_spring", "bounce"])
def test_spring_hysteresis_is_the_closed_form_at_small_amplitude(engine, small_stroke, name):
    """The nodal cycle integral of the work on the spring's gas against
    ``w p |V_1|^2 Im(n*)/(2 V)``; over the cycle the work less the heat integrated to the
    wall is what the gas stores, ``m c_v T d(ln sigma)`` (its first law)."""
    model, y0, y1, series = small_stroke
    area, vol = spring_geometry(engine, name)
    omega = 2 * math.pi * FREQ
    wall = space_walls(engine)[name]
    closed = hysteresis_power(engine.gas.mean_pressure, vol,
                              spring_describing(engine, wall, omega), area * SPRINGS[name][1],
                              omega)
    work = work_on_gas(series, name, engine)
    assert work == pytest.approx(closed, rel=0.03)
    k = 0 if name == "gas_spring" else 1
    acc = model.offset("acc") + (lay.A_WALL_GS if k == 0 else lay.A_WALL_B)
    heat = (y1[acc] - y0[acc]) * FREQ
    i_sigma = int(model.ip[lay.I_OSPS]) + k
    gas = gas_properties(engine.gas.species)
    rho = model.scal[lay.S_RHO_GS0 if k == 0 else lay.S_RHO_B0]
    stored = rho * vol * gas.cv * wall.temperature * math.log(y1[i_sigma] / y0[i_sigma]) * FREQ
    assert work - heat == pytest.approx(stored, rel=0.02, abs=1e-3 * closed)


def test_linearized_element_agrees_with_the_nodal_springs_at_small_stroke(engine, small_stroke):
    series = small_stroke[3]
    m = machine(engine, "gas_spring,bounce,adiabatic,wall_heat_transfer", "quadrature", 7)
    out = m.evaluate(XP, XD / XP, PHI, 2 * math.pi * FREQ)
    for name, key in (("gas_spring", O.W_hgs), ("bounce", O.W_hb)):
        assert out[key] == pytest.approx(work_on_gas(series, name, engine), rel=0.03)
    off = machine(engine, "gas_spring,bounce,adiabatic", "quadrature", 7)
    out_off = off.evaluate(XP, XD / XP, PHI, 2 * math.pi * FREQ)
    assert out_off[O.W_hgs] == out_off[O.W_hb] == 0.0
    assert out[O.W_dis] - out_off[O.W_dis] == pytest.approx(out[O.W_hgs] + out[O.W_hb],
                                                           rel=1e-9)


def test_thin_layer_estimate_is_the_high_peclet_limit(engine):
    """The laminar thin-layer Nusselt number ``(1 + i) sqrt(2 Pe)`` in the describing function
    gives ``linearized.losses.hysteresis_damping`` as ``eps -> 0`` (high Pe, a space large
    against its layer); the Kornhauser-Smith correlation loses more (``0.56 Pe^0.69`` over
    ``sqrt(2 Pe)``)."""
    gas = gas_properties(engine.gas.species)
    wall = space_walls(engine)["bounce"]
    p, area = engine.gas.mean_pressure, engine.piston.area
    k = float(gas.conductivity(wall.temperature, p))
    ratios = []
    for omega in (2 * math.pi * 30.0, 2 * math.pi * 3000.0):
        pe = peclet(engine, wall, omega)
        film_laminar = k * wall.area * math.sqrt(2.0 * pe) / wall.hydraulic_diameter
        eps = space_epsilon(gas.gamma, p, wall, film_laminar, omega)
        n = complex_index(gas.gamma, eps)
        described = p * area**2 * n.imag / (wall.volume * omega)
        estimate = hysteresis_damping(engine.gas.species, p, wall.temperature, area,
                                      wall.volume, wall.area, omega)
        ratios.append(described / estimate)
        assert described < spring_describing(engine, wall, omega).imag * p * area**2 / (
            wall.volume * omega)
    assert ratios[0] == pytest.approx(1.0, rel=0.03)
    assert abs(ratios[1] - 1.0) < abs(ratios[0] - 1.0)  # closer as eps -> 0
    assert ratios[1] == pytest.approx(1.0, rel=3e-3)


def cycles(engine, scale: float | None, count: int = 1) -> tuple:
    """``(model, sample states, series)`` of ``count`` prescribed cycles (the last one's
    samples), the Nusselt coefficient times ``scale`` (None: the wall heat transfer off)."""
    model = build_model(engine, kinematic(wall_heat_transfer=scale is not None))
    if scale is not None:
        model.scal[lay.S_WALL_NU_C] *= scale
    y = model.y0.copy()
    for k in range(count):
        y, ts, ys = integrate(model, y, k / FREQ, (k + 1) / FREQ, samples=200)
    return model, ys, build_series(model, ts, ys)


def test_vanishing_nusselt_is_the_adiabatic_model(engine):
    """Nu -> 0: the right-hand side is that of the model without wall heat transfer to the
    bit (the springs' entropy factors stay at 1), and a cycle agrees to the integrator's
    tolerance (the two extra states are in its step control)."""
    off_model, off, _ = cycles(engine, None)
    on_model, on, _ = cycles(engine, 0.0)
    common = [on_model.state_names.index(name) for name in off_model.state_names]
    oss = int(on_model.ip[lay.I_OSPS])
    for k in (0, 50, 120):
        y = np.ones(on_model.y0.size)
        y[common] = off[k]
        f_on = rhs_into(k / (200 * FREQ), y, on_model.scal, on_model.cell, on_model.ip)
        f_off = rhs_into(k / (200 * FREQ), off[k], off_model.scal, off_model.cell, off_model.ip)
        assert np.array_equal(f_on[common], f_off)
        assert np.all(f_on[oss:oss + lay.NSPS] == 0.0)
    scale = np.abs(off).max(axis=0)
    assert np.all(np.abs(on[-1, common] - off[-1]) <= 1e-6 * scale)


def test_large_nusselt_is_the_isothermal_spring(engine):
    """Nu x 1e4: the springs' pressure swings are the isothermal ``p A Y / V`` (second cycle:
    the first starts the bounce space off its isotherm)."""
    series = cycles(engine, 1e4, count=2)[2]
    for name, (column, amplitude) in SPRINGS.items():
        area, vol = spring_geometry(engine, name)
        swing = 0.5 * np.ptp(series.columns[column])
        assert swing == pytest.approx(engine.gas.mean_pressure * area * amplitude / vol,
                                      rel=0.01)


def test_switch_off_and_the_override(engine):
    """Off: no wall in any space (no extra states); a given ``hysteresis_damping`` is the
    override of that volume alone, in both solvers."""
    off = build_model(engine, NodalOptions(wall_heat_transfer=False))
    assert off.ip[lay.I_NSPS] == 0 and not np.any(off.cell[lay.C_HT] == lay.HT_SPACE)
    assert build_model(engine, NodalOptions(physics="matched")).ip[lay.I_NSPS] == 0
    given = load_engine("re1000", overrides={"gas_spring.hysteresis_damping": "2 N*s/m"})
    walls = space_walls(given)
    assert walls["gas_spring"] is None and walls["bounce"] is not None
    model = build_model(given)
    assert model.scal[lay.S_WGS_A] == 0.0 and model.scal[lay.S_WB_A] > 0.0
    assert model.scal[lay.S_CDD] == pytest.approx(engine.displacer.damping + 2.0)
    par = machine(given).par
    assert par[EGS] == 0.0 and par[EB] > 0.0


def test_wall_fields_override_the_derived_geometry(engine):
    bounce = space_walls(engine)["bounce"]
    d = math.sqrt(4 * engine.piston.area / math.pi)
    length = engine.bounce_space.mean_volume / engine.piston.area
    assert bounce.area == pytest.approx(math.pi * d * length + 2 * engine.piston.area)
    assert bounce.hydraulic_diameter == pytest.approx(4 * bounce.volume / bounce.area)
    given = load_engine("re1000", overrides={"bounce_space.wall_area": "0.3 m^2",
                                             "expansion_space.hydraulic_diameter": "10 mm"})
    walls = space_walls(given)
    assert walls["bounce"].area == pytest.approx(0.3)
    assert walls["bounce"].hydraulic_diameter == pytest.approx(4 * bounce.volume / 0.3)
    assert walls["expansion"].hydraulic_diameter == pytest.approx(0.01)
    load_refused("re1000", {"compression_space.wall_area": "-1 cm^2"},
                 r"compression_space\.wall_area")
    load_refused("re1000", {"bounce_space.wall_area": "500 cm^2"},  # a 2.6 L sphere: 918 cm^2
                 r"bounce_space\.wall_area.*at least 0\.0917")
    load_refused("re1000", {"gas_spring.hydraulic_diameter": "5 cm"},
                 r"gas_spring\.hydraulic_diameter.*at most")


@pytest.mark.parametrize("tau", [None, 0.02])
def test_kernel_is_its_numpy_transcription_and_leaks_conserve_mass(engine, tau):
    """Sealed or leaking springs with walls: the compiled right-hand side equals
    ``nodal.reference`` at a state off the charge (entropy factors, temperatures, motion),
    and with leaks the gas mass of working gas and springs is conserved over two cycles."""
    e = engine.with_changes(
        gas_spring=replace(engine.gas_spring, leak_time_constant=tau),
        bounce_space=replace(engine.bounce_space, leak_time_constant=tau))
    model = build_model(e, NodalOptions(**SMALL_CELLS))
    assert model.leaks == (tau is not None) and model.ip[lay.I_NSPS] == lay.NSPS
    y = model.y0.copy()
    y[model.n_cells:2 * model.n_cells] *= 1.0 + 0.01 * np.linspace(-1.0, 1.0, model.n_cells)
    y[[model.body_index("y_p"), model.body_index("v_p")]] = 3e-3, -1.5
    y[[model.body_index("y_d"), model.body_index("v_d")]] = -2e-3, 2.0
    oss = int(model.ip[lay.I_OSPS])
    y[oss:oss + lay.NSPS] = 1.004, 0.997
    fast = rhs_into(0.0, y, model.scal, model.cell, model.ip)
    slow = reference_rhs(0.0, y, model.scal, model.cell, model.ip)[0]
    assert np.allclose(fast, slow, rtol=1e-11, atol=1e-13 * np.abs(fast).max())
    assert np.all(fast[oss:oss + lay.NSPS] != 0.0)
    if tau is not None:
        run = simulate(e, NodalOptions(max_cycles=2, stop_at_steady=False, **SMALL_CELLS))
        assert model.total_mass(run.final_state) == pytest.approx(model.total_mass(model.y0),
                                                                  rel=1e-13, abs=0)


# --- the working spaces' walls in the linearized model ---------------------------------
SPACE_XP, SPACE_FILMS = 4e-3, 100.0  # stroke of the comparison; exchangers' films x 100


def nodal_spaces(engine, stroke: float, on: bool) -> dict:
    """The nodal working spaces at a prescribed motion (``stroke`` both bodies, 60 deg,
    30.1 Hz), with or without their walls, other losses off, upwind faces (the linearized
    model's switching) and nearly isothermal exchangers (films x 100, the spaces' walls at
    the correlation's own): cycle means of the 20th cycle and the first harmonic of the
    compression space's pressure in the linearized phasor convention."""
    options = kinematic(piston_amplitude=stroke, displacer_amplitude=stroke,
                        heat_transfer_scale=SPACE_FILMS, face_temperature="upwind",
                        wall_heat_transfer=on, conduction=False, seals=False, seal_drag=False,
                        shuttle=False, appendix_gap=False, exchanger_walls=False,
                        body_seal=False)
    model = build_model(engine, options)
    model.cell[lay.C_HTMULT, [0, -1]] = 1.0
    y = model.y0.copy()
    for k in range(20):
        y0 = y
        y, ts, ys = integrate(model, y, k / FREQ, (k + 1) / FREQ, samples=200)
    series = build_series(model, ts[:-1], ys[:-1])
    names = model.cell_names

    def mean(i: int) -> float:
        return float(series.columns[f"temperature_{names[i]}_k"].mean())

    acc = model.offset("acc")
    p = series.columns["pressure_compression_pa"]
    return {"T_e": mean(0), "T_c": mean(-1), "T_wh": mean(1), "T_wk": mean(-2),
            "Q_we": (y[acc + lay.A_QE] - y0[acc + lay.A_QE]) * FREQ,
            "Q_wc": -(y[acc + lay.A_QC] - y0[acc + lay.A_QC]) * FREQ,
            "p1": 2j * np.mean(p * np.exp(-2j * math.pi * FREQ * series.time))}


def linearized_spaces(engine, stroke: float, on: bool, nodal: dict) -> dict:
    """The linearized working spaces at the same motion and the nodal exchangers' gas
    temperatures."""
    elements = "adiabatic,wall_heat_transfer" if on else "adiabatic"
    out = machine(engine, elements).evaluate(stroke, 1.0, PHI, 2 * math.pi * FREQ,
                                             nodal["T_wh"], nodal["T_wk"])
    p_p, p_d = complex(out[O.P_p], out[O.P_p_im]), complex(out[O.P_d], out[O.P_d_im])
    p1 = out[O.b_w] * (p_p * stroke * complex(math.cos(PHI), -math.sin(PHI)) + p_d * stroke)
    return {"T_e": out[O.T_e], "T_c": out[O.T_c], "Q_we": out[O.Q_we], "Q_wc": out[O.Q_wc],
            "p1": p1}


@pytest.fixture(scope="module")
def nodal_working_spaces(engine):
    return {on: nodal_spaces(engine, SPACE_XP, on) for on in (True, False)}


def test_working_space_walls_agree_with_the_nodal_model(engine, nodal_working_spaces):
    """The linearized mean heats through the expansion and compression spaces' walls and
    the shifts of the spaces' mean temperatures are the nodal ones (docs/linearized.md,
    "Wall heat transfer")."""
    nodal = nodal_working_spaces
    lin = {on: linearized_spaces(engine, SPACE_XP, on, nodal[on]) for on in (True, False)}
    assert lin[True]["Q_we"] == pytest.approx(nodal[True]["Q_we"], rel=0.02)  # 151 W in
    assert lin[True]["Q_wc"] == pytest.approx(nodal[True]["Q_wc"], rel=0.07)  # 57 W out
    assert lin[False]["Q_we"] == lin[False]["Q_wc"] == 0.0
    for key in ("T_e", "T_c"):  # the walls pull each space's mean temperature toward them
        assert lin[True][key] - lin[False][key] == pytest.approx(
            nodal[True][key] - nodal[False][key], rel=0.06)
        assert lin[True][key] == pytest.approx(nodal[True][key], abs=0.5)


def test_working_space_walls_move_the_pressure_as_in_the_nodal_model(engine):
    """At a 0.25 mm stroke, where the describing function is exact, the walls' change of
    the working gas's first harmonic (smaller, and leading: the hysteresis of the complex
    index) is the nodal one to 10 %; at 4 mm the nodal change is twice the linearized
    (the mixing of the entering gas, second order, shifts with the mean temperatures)."""
    stroke = 0.25e-3
    nodal = {on: nodal_spaces(engine, stroke, on) for on in (True, False)}
    lin = {on: linearized_spaces(engine, stroke, on, nodal[on]) for on in (True, False)}
    change = [run[True]["p1"] / run[False]["p1"] - 1.0 for run in (nodal, lin)]
    nodal, lin = change
    assert nodal.real < -0.005 and nodal.imag > 0.005  # 1 % smaller, 0.47 deg ahead
    assert abs(lin - nodal) < 0.1 * abs(nodal)


def test_closed_working_space_is_the_closed_form(engine):
    """An expansion space alone (no dead volume, the compression space's volume swing
    cancelled by the piston) is a closed space: the gas's work is the hysteresis loss
    ``w p |V_1|^2 Im(n*)/(2 V)`` of the complex index at its gas's mean state, and the
    heat it gives its wall over a cycle is that work (its first law; taken, as the mean
    temperatures are, on the pressure at the exchangers' temperatures)."""
    m = machine(engine, "adiabatic,wall_heat_transfer")
    m.par[[P.VH, P.VR, P.VK]] = 0.0
    m.par[P.VC0] *= 1e-9
    ratio = engine.piston.area / (engine.displacer.area - engine.displacer.rod_area)
    omega = 2 * math.pi * FREQ
    out = m.evaluate(SPACE_XP, ratio, 0.0, omega)
    gas = gas_properties(engine.gas.species)
    wall = space_walls(engine)["expansion"]
    h = film(engine, wall, omega)
    swing = engine.displacer.area * ratio * SPACE_XP

    def loss(pressure: float, temperature: float) -> float:
        at = replace(wall, temperature=temperature)
        index = complex_index(gas.gamma, space_epsilon(gas.gamma, pressure, at, h, omega))
        return hysteresis_power(pressure, wall.volume, index, swing, omega)

    th, tk = m.par[P.THS], m.par[P.TKS]
    p_exchangers = m.par[P.MR] / (m.par[P.VE0] / th + m.par[P.VC0] / tk)
    assert out[O.T_e] > th  # the loss heats the gas above its wall
    assert -out[O.W_e] == pytest.approx(loss(out[O.p_w0], out[O.T_e]), rel=1e-6)
    assert abs(out[O.W_c]) < 1e-6 * abs(out[O.W_e])
    assert -out[O.Q_we] == pytest.approx(loss(p_exchangers, th), rel=1e-6)
    assert out[O.T_e] - th == pytest.approx(-out[O.Q_we] / h, rel=1e-6)


def test_vanishing_working_space_nusselt_is_the_element_off(engine):
    """Nu -> 0 in the working spaces and the springs: every kernel output is that of the
    element off, to round-off; a small Nu moves them continuously."""
    omega = 2 * math.pi * FREQ
    off = machine(engine, "all").par.copy()
    off[P.F_WALL_HEAT_TRANSFER] = 0.0
    m = machine(engine, "all")
    reference = m.evaluate(14e-3, 0.9, math.radians(40), omega, 830.0, 340.0).copy()
    m.par[:] = off
    expected = m.evaluate(14e-3, 0.9, math.radians(40), omega, 830.0, 340.0).copy()
    for scale, tol in ((0.0, 1e-12), (1e-7, 1e-5)):
        m.par[:] = machine(engine, "all").par
        m.par[[P.HWE, P.HWC, P.EGS, P.EB]] *= scale
        got = m.evaluate(14e-3, 0.9, math.radians(40), omega, 830.0, 340.0)
        assert np.allclose(got, expected, rtol=tol, atol=tol * np.nanmax(np.abs(expected)),
                           equal_nan=True)
    assert abs(reference[O.Q_we]) > 100.0 and not np.allclose(reference, expected)


def test_steady_state_reports_where_the_heat_goes(engine):
    """The linearized steady state's heat in is the heater's, the expansion wall's and the
    leaks past the gas; the heater's alone closes Eq. (43), the cooler's Eq. (44)."""
    result = steady(engine)
    d = result.to_dict()
    assert d["heat_wall_expansion_w"] > 0.0 and d["heat_wall_compression_w"] > 0.0
    leaks = d["heat_conduction_w"] + d["heat_shuttle_w"] + d["heat_appendix_gap_w"]
    assert d["heat_heater_w"] + d["heat_wall_expansion_w"] + leaks == pytest.approx(
        d["heat_in_w"], rel=1e-12)
    assert d["heat_cooler_w"] + d["heat_wall_compression_w"] + leaks == pytest.approx(
        d["heat_out_w"], rel=1e-12)
    assert d["heat_in_w"] - d["heat_out_w"] == pytest.approx(d["power_indicated_w"], rel=1e-9)
    m = machine(engine)
    m.evaluate(result.piston_amplitude_abs, result.amplitude_ratio_abs, result.phase_abs,
               result.omega, result.T_wh, result.T_wk)
    assert m.out[O.G_h] * (m.par[P.THS] - result.T_wh) == pytest.approx(d["heat_heater_w"],
                                                                         rel=1e-6)
    assert m.out[O.G_k] * (result.T_wk - m.par[P.TKS]) == pytest.approx(d["heat_cooler_w"],
                                                                         rel=1e-6)

"""Equivalent-linearization coefficients (seed 000, Appendix A) against closed forms."""

from __future__ import annotations

import math
from dataclasses import replace
from itertools import pairwise

import numpy as np
import pytest
from scipy.integrate import quad

from engine_files import RE1000_2019
from freepiston import load_engine
from freepiston.engine.model import AlternatorLoad, Casing
from freepiston.linearized import kernel as k
from freepiston.linearized import parameters as P  # noqa: N812
from freepiston.linearized.adiabatic import ideal_adiabatic_cycle
from freepiston.linearized.elements import ELEMENT_NAMES, Elements
from freepiston.linearized.kernel import O
from freepiston.linearized.solver import machine
from freepiston.physics.correlations import pressure_drop_coefficients
from freepiston.physics.loads import equivalent_load
from freepiston.physics.schmidt import schmidt_cycle

T = np.linspace(0.0, 2 * math.pi, 4001)


@pytest.fixture(scope="module")
def re1000():
    return load_engine(RE1000_2019)


def test_b_wd_is_the_equivalent_damping_of_v_abs_v(re1000):
    m = machine(re1000, "pressure_drop")
    o = m.evaluate(0.008, 1.3, 0.7, 190.0)
    v = o[O.Vdot_max] * np.sin(T)
    b = np.trapezoid(v * np.abs(v) * v, T) / np.trapezoid(v * v, T)  # Eq. (11)
    assert o[O.b_wD] == pytest.approx(8 / (3 * math.pi) * o[O.Vdot_max], rel=1e-12)
    assert o[O.b_wD] == pytest.approx(b, rel=1e-6)
    # Appendix A: V_max from the relative stroke, ratio and phase
    ap, ad, ar = re1000.piston.area, re1000.displacer.area, re1000.displacer.rod_area
    yp, sg, th = 2 * o[O.Yp], o[O.Yd] / o[O.Yp], o[O.theta]
    vmax = yp * 190.0 / 4 * math.sqrt(ap**2 - 2 * ap * (2 * ad - ar) * sg * math.cos(th)
                                      + (2 * ad - ar) ** 2 * sg**2)
    assert o[O.Vdot_max] == pytest.approx(vmax, rel=1e-12)


@pytest.mark.parametrize("n_d", [1.0, 1.5, 2.0, 3.0])
def test_load_damping_coefficient_beta_function(n_d):
    speed = 0.7
    v = speed * np.cos(T)
    exact = np.trapezoid(v * np.abs(v) ** (n_d - 1) * v, T) / np.trapezoid(v * v, T)  # Eq. 21
    assert k.load_b_damping(speed, n_d) == pytest.approx(exact, rel=1e-6)
    if n_d == 1.0:
        assert k.load_b_damping(speed, n_d) == pytest.approx(1.0, abs=1e-14)
    if n_d == 2.0:
        assert k.load_b_damping(speed, n_d) == pytest.approx(8 / (3 * math.pi) * speed, rel=1e-13)


@pytest.mark.parametrize("n_s", [1.0, 2.0, 3.0])
def test_load_stiffness_coefficient_quarter_cycle(n_s):
    y = 0.012
    exact = quad(lambda s: s**n_s, 0, y)[0] / quad(lambda s: s, 0, y)[0]  # Eq. (22)
    assert k.load_b_stiffness(y, n_s) == pytest.approx(exact, rel=1e-12)


def _spring_b_by_quadrature(xi, n):
    odd = quad(lambda s: 0.5 * ((1 - s) ** -n - (1 + s) ** -n), 0, xi, epsabs=0, epsrel=1e-13)[0]
    return odd / (n * xi**2 / 2)  # Eq. (17) with the linear term n s


@pytest.mark.parametrize("n", [1.0, 1.4, 5.0 / 3.0])
def test_gas_spring_b_closed_form_and_series_convergence(n):
    xi = 0.3
    exact = k.spring_b(xi, n, False, 0)
    assert exact == pytest.approx(_spring_b_by_quadrature(xi, n), rel=1e-10)
    errors = [abs(k.spring_b(xi, n, True, order) - exact) for order in (3, 5, 7, 9, 11, 13)]
    assert all(b < a for a, b in pairwise(errors))
    assert errors[-1] < 1e-5 * exact
    a_exact = k.spring_a(xi, n, False, 0)
    assert a_exact == pytest.approx(quad(lambda t: (1 - xi * math.sin(t)) ** -n, 0, 2 * math.pi)[0]
                                    / (2 * math.pi), rel=1e-12)
    assert k.spring_a(xi, n, True, 24) == pytest.approx(a_exact, rel=1e-8)


def test_every_coefficient_is_one_at_vanishing_stroke(re1000):
    m = machine(re1000, "all")
    o = m.evaluate(1e-9, 1.3, 0.7, 190.0)
    for name in ("b_w", "a_w", "b_gs", "a_gs", "b_b", "a_b"):
        assert o[getattr(O, name)] == pytest.approx(1.0, abs=1e-9), name
    assert o[O.b_wD] == pytest.approx(0.0, abs=1e-9)
    assert o[O.T_e] == pytest.approx(re1000.hot_temperature, abs=1e-4)  # O(stroke)


@pytest.mark.parametrize("volume", ["gas_spring", "bounce"])
def test_springs_are_charged_to_the_working_gas_mean_pressure(re1000, volume):
    """Equal mean pressures (Eqs. 23-24): the spring's mid-stroke pressure is a_w p_w0/a_x,
    so that the cycle mean of p_x0 (V0/V)^n over the motion equals the working gas'."""
    m = machine(re1000, "all")
    xp, r, phi, omega = 0.012, 1.4, 0.6, 190.0
    o = m.evaluate(xp, r, phi, omega)
    par = m.par
    if volume == "gas_spring":
        p0, n, area, v0, amp = o[O.p_gs0], par[P.NGS], par[P.AR], par[P.VGS], o[O.Yd]
        stiffness = o[O.G_gs]
    else:
        p0, n, area, v0, amp = o[O.p_b0], par[P.NB], par[P.AP], par[P.VB], o[O.Yp]
        stiffness = o[O.B_b]
    mean = quad(lambda t: p0 * (1 - area * amp * math.sin(t) / v0) ** -n, 0, 2 * math.pi)[0]
    assert mean / (2 * math.pi) == pytest.approx(o[O.a_w] * o[O.p_w0], rel=1e-10)
    assert stiffness == pytest.approx(n * p0 * area / v0, rel=1e-12)
    assert p0 < o[O.a_w] * o[O.p_w0]  # a compressed polytrope's mean exceeds its mid value


def test_the_three_volumes_share_one_charge(re1000):
    """charge_exchange: at a finite stroke with the gas heated (exchanger temperatures off
    their nominal values) the working gas, gas spring and bounce space hold together the
    charge of the nominal state, at equal cycle means; without the element the working gas
    keeps its own charge and its mean rises above the file's; at vanishing stroke and
    nominal temperatures both give the file's mean pressure."""
    from freepiston.linearized.kernel import gas_state

    xp, r, phi, omega = 0.012, 1.1, 0.7, 240.0
    twh, twk = 0.95 * re1000.hot_temperature, 1.12 * re1000.cold_temperature
    shared = machine(re1000, "all")
    par = shared.par
    o = shared.evaluate(xp, r, phi, omega, twh, twk)
    s_w = par[P.MR] / gas_state(par, o[O.T_e], o[O.T_c], twh, twk, par[P.GAMMA])[0]
    held = o[O.p_w0] * s_w + o[O.p_gs0] * par[P.SGS] + o[O.p_b0] * par[P.SBS]
    nominal = par[P.MR] + par[P.PM] * (par[P.SGS] + par[P.SBS])
    assert held == pytest.approx(nominal, rel=1e-12)
    mean = o[O.a_w] * o[O.p_w0]
    assert o[O.a_gs] * o[O.p_gs0] == pytest.approx(mean, rel=1e-12)
    assert o[O.a_b] * o[O.p_b0] == pytest.approx(mean, rel=1e-12)
    own = machine(re1000, ",".join(n for n in ELEMENT_NAMES if n != "charge_exchange"))
    o_own = own.evaluate(xp, r, phi, omega, twh, twk)
    assert o_own[O.p_w0] * s_w == pytest.approx(par[P.MR], rel=1e-12)  # its own charge
    # the heated gas gives most of its excess to the springs (many times its reduced volume)
    assert par[P.PM] < mean < o_own[O.a_w] * o_own[O.p_w0]
    assert mean - par[P.PM] < 0.15 * (o_own[O.a_w] * o_own[O.p_w0] - par[P.PM])
    for m in (shared, own):
        rest = m.evaluate(1e-9, r, phi, omega)  # nominal temperatures, no stroke
        assert rest[O.a_w] * rest[O.p_w0] == pytest.approx(par[P.PM], rel=1e-9)


def test_isothermal_b_w_reproduces_the_schmidt_work(re1000):
    """b_w makes the linearized indicated work equal the exact Schmidt work (Eq. 7)."""
    m = machine(re1000, "gas")
    omega, xp, r, phi = 2 * math.pi * 30, 0.012, 1.2, math.radians(50)
    o = m.evaluate(xp, r, phi, omega)
    work_lin = (o[O.W_e] - o[O.W_c]) * 2 * math.pi / omega
    exact = schmidt_cycle(re1000, xp, r * xp, phi, omega / (2 * math.pi)).net_work
    assert work_lin == pytest.approx(exact, rel=1e-10)
    assert o[O.b_w] > 1.0


@pytest.mark.parametrize("model", ["isothermal", "adiabatic"])
def test_working_gas_series_converges_to_quadrature(re1000, model):
    elements = "gas" if model == "isothermal" else "gas,adiabatic"
    state = (0.014, 1.3, 0.8, 190.0)
    exact = machine(re1000, elements).evaluate(*state)
    b_exact, a_exact = exact[O.b_w], exact[O.a_w]
    errs_b, errs_a = [], []
    for order in (3, 5, 7, 9, 11):
        o = machine(re1000, elements, method="series", order=order).evaluate(*state)
        errs_b.append(abs(o[O.b_w] - b_exact))
        errs_a.append(abs(o[O.a_w] - a_exact))
    assert all(b < a for a, b in pairwise(errs_b))
    assert all(b < a for a, b in pairwise(errs_a[:-1]))
    assert errs_b[-1] < 1e-4 * (b_exact - 1.0)


def test_adiabatic_pressure_function_and_its_series():
    a, gam = 0.55, 5.0 / 3.0
    c = k.pressure_series(a, gam, 30)
    for w in (-0.3, 0.05, 0.35):
        x = k.pressure_exact(w, a, gam, c[:9])
        assert a * (1 + w) * x ** (1 / gam) + (1 - a) * x == pytest.approx(1.0, abs=1e-14)
        assert sum(cm * w**m for m, cm in enumerate(c)) == pytest.approx(x, rel=1e-10)
    assert c[1] == pytest.approx(-a / (a / gam + 1 - a), rel=1e-14)


@pytest.mark.parametrize("amplitude", [0.002, 0.008])
def test_adiabatic_mean_temperatures_match_the_ideal_adiabatic_cycle(re1000, amplitude):
    theta, ratio = math.radians(40), 1.2
    ref = ideal_adiabatic_cycle(re1000, amplitude, ratio * amplitude, theta, steps=360)
    o = machine(re1000, "adiabatic").evaluate(amplitude, ratio, theta, 200.0)
    th, tk = re1000.hot_temperature, re1000.cold_temperature
    assert th - o[O.T_e] == pytest.approx(th - ref["T_e"], rel=0.04)
    assert o[O.T_c] - tk == pytest.approx(ref["T_c"] - tk, rel=0.04)


def test_alternator_coefficients_follow_the_circuit(re1000):
    alt = AlternatorLoad(emf_constant=36.0, coil_resistance=0.18, coil_inductance=8e-4,
                         resistance=1.7, tuning_capacitance=2e-3)
    m = machine(replace(re1000, load=alt), "none")
    for omega in (300.0, 660.0):
        o = m.evaluate(0.005, 1.0, 0.5, omega)
        eq = equivalent_load(alt, omega)
        assert o[O.S_ld] == pytest.approx(eq.stiffness, rel=1e-12)
        assert o[O.D_ld] == pytest.approx(eq.damping, rel=1e-12)
        assert o[O.W_el] == pytest.approx(o[O.W_u] * 1.7 / 1.88, rel=1e-12)


def test_relative_motions_follow_appendix_c(re1000):
    casing = Casing(fixed=False, mass=40.0, mount_stiffness=0.0, mount_damping=0.0)
    e = replace(re1000, casing=casing)
    mup, mud = e.mu_pc, e.mu_dc
    xp, r, phi = 0.01, 1.3, math.radians(50)
    o = machine(e, "none").evaluate(xp, r, phi, 190.0)
    fp = math.sqrt((1 + mup) ** 2 + 2 * (1 + mup) * mud * r * math.cos(phi) + (mud * r) ** 2)
    fd = math.sqrt((1 + mud) ** 2 + 2 * (1 + mud) * mup * math.cos(phi) / r + (mup / r) ** 2)
    assert o[O.Yp] == pytest.approx(xp * fp, rel=1e-12)
    assert o[O.Yd] / o[O.Yp] == pytest.approx(r * fd / fp, rel=1e-12)
    f_phi_d = mup * math.cos(phi) / ((1 + mud) * r + mup * math.cos(phi))
    assert math.tan(o[O.phi_yd]) == pytest.approx(math.tan(phi) * f_phi_d, rel=1e-10)
    chi = (1 + mup) * mup + r**2 * (1 + mud) * mud
    c = r * math.cos(phi)
    f_pd = c * ((1 + mup) * (1 + mud) - mup * mud) / (c * ((1 + mup) * (1 + mud) + mup * mud)
                                                     + chi)
    assert math.tan(o[O.theta]) == pytest.approx(math.tan(phi) * f_pd, rel=1e-10)


def test_exchanger_conductance_with_and_without_an_external_fluid(re1000):
    state = (0.008, 1.3, 0.7, 200.0, 800.0, 330.0)
    wall = machine(re1000, "heat_transfer").evaluate(*state).copy()
    ua = wall[O.UA_h]
    assert wall[O.G_h] == pytest.approx(ua, rel=1e-14) and math.isnan(wall[O.eps_h])
    for capacity in (ua / 2, 1e6 * ua):
        heater = replace(re1000.heater, fluid_inlet_temperature=850.0,
                         fluid_heat_capacity_rate=capacity)
        m = machine(replace(re1000, heater=heater), "heat_transfer")
        o = m.evaluate(*state)
        assert m.t_hot == 850.0  # the source is the fluid inlet
        assert o[O.eps_h] == pytest.approx(1 - math.exp(-o[O.UA_h] / capacity), rel=1e-12)
        assert o[O.G_h] == pytest.approx(o[O.eps_h] * capacity, rel=1e-12)
    assert o[O.G_h] == pytest.approx(o[O.UA_h], rel=1e-5)  # C -> infinity: the held wall
    assert o[O.Q_h] == pytest.approx(o[O.W_e] + o[O.Q_rg] * (1 - o[O.eps_rg]), rel=1e-12)
    assert 0.9 < o[O.eps_rg] < 1.0


def test_hysteresis_damping_estimate_matches_the_boundary_layer_loss():
    from freepiston.linearized.losses import hysteresis_damping
    from freepiston.physics.gas import gas_properties

    args = ("helium", 7.1e6, 322.8, 2.17e-4, 38e-6, 60e-4)
    d1, d2 = hysteresis_damping(*args, 150.0), hysteresis_damping(*args, 600.0)
    assert d2 / d1 == pytest.approx(4.0**-1.5, rel=1e-12)
    # direct: layer loss k|T1|^2 A_w/(2 delta T0) equals D w^2 Y^2 / 2 at amplitude Y
    gas, y, w = gas_properties("helium"), 1e-3, 150.0
    k = float(gas.conductivity(322.8, 7.1e6))
    alpha = k / (float(gas.density(7.1e6, 322.8)) * gas.cp)
    t1 = 322.8 * (gas.gamma - 1) / gas.gamma * gas.gamma * 2.17e-4 * y / 38e-6
    loss = k * t1**2 * 60e-4 / (2 * math.sqrt(2 * alpha / w) * 322.8)
    assert 0.5 * d1 * w**2 * y**2 == pytest.approx(loss, rel=1e-12)


def test_stiffness_and_damping_per_unit_mass_follow_appendix_b(re1000):
    casing = Casing(fixed=False, mass=40.0, mount_stiffness=0.0, mount_damping=0.0)
    e = replace(re1000, casing=casing,
                gas_spring=replace(re1000.gas_spring, hysteresis_damping=3.0),
                bounce_space=replace(re1000.bounce_space, hysteresis_damping=2.0))
    mup, mud = e.mu_pc, e.mu_dc
    mp, md = e.piston.mass, e.displacer.mass
    ap, ar = e.piston.area, e.displacer.rod_area
    o = machine(e, "gas,gas_spring,bounce,pressure_drop,load,adiabatic").evaluate(
        0.01, 1.3, 0.8, 190.0)  # Appendix B: the seed's elements with ideal exchangers
    bw, pp, pd = o[O.b_w], o[O.P_p], o[O.P_d]
    gs, bb = o[O.b_gs] * o[O.G_gs], o[O.b_b] * o[O.B_b]
    s_ld, d_ld = o[O.b_ldS] * o[O.S_ld], o[O.b_ldD] * o[O.D_ld]
    s_ppw = -bw * ap / mp * (pp * (1 + mup) + pd * mup)
    s_pdw = -bw * ap / mp * (pp * mud + pd * (1 + mud))
    expected_s = {
        "Spp": s_ppw + bb * ap / mp * (1 + mup) + s_ld / mp * (1 + mup),
        "Spd": s_pdw + bb * ap / mp * mud + s_ld / mp * mud,
        "Sdp": s_ppw * ar / ap * mp / md + gs * ar / md * mup,
        "Sdd": s_pdw * ar / ap * mp / md + gs * ar / md * (1 + mud),
    }
    fldp, flp, fld = o[O.D_fldp], o[O.D_flp], o[O.D_fld]
    expected_d = {
        "Dpp": (fldp - flp * (1 + mup)) / mp + (2.0 + d_ld) / mp * (1 + mup),
        "Dpd": -(fldp + flp * mud) / mp + (2.0 + d_ld) / mp * mud,
        "Ddp": -(fldp - fld * mup) / md + 3.0 / md * mup,
        "Ddd": (fldp + fld * (1 + mud)) / md + 3.0 / md * (1 + mud),
    }
    for name, value in {**expected_s, **expected_d}.items():
        assert o[getattr(O, name)] == pytest.approx(value, rel=1e-12), name


@pytest.mark.parametrize("name", ["re1000", "spre"])
def test_friction_at_the_gas_state_is_the_nodal_cells_sum(name):
    """``friction_state``: the lumped ``Psi_lm``, ``Psi_tr`` at a gas state are what the nodal
    model's cells (full physics, their own viscosity and density) sum to for one mass flow
    along the circuit, referred to ``V = m'/rho(p, T_ref)``; at the nominal state they are
    the file's (or the geometry's) values, and off they stay those."""
    from freepiston.nodal import NodalOptions
    from freepiston.nodal import layout as lay
    from freepiston.nodal.model import build_cells
    from freepiston.physics.gas import gas_properties

    eng = load_engine(name)
    par = P.engine_parameters(eng, Elements.all())
    p, twh = 1.13 * eng.gas.mean_pressure, 0.94 * eng.hot_temperature
    twk = 1.2 * eng.cold_temperature
    tr = (twh - twk) / math.log(twh / twk)
    psi_lm, psi_tr = k.state_friction(par, p, twh, tr, twk)
    nh, nr, nk = 2, 5, 3
    cell = build_cells(eng, NodalOptions(), nh, nr, nk)
    temps = [twh] * nh + [tr] * nr + [twk] * nk
    gas = gas_properties(eng.gas.species)
    t_ref = 0.5 * (twh + twk)
    rho_ref = p / (gas.gas_constant * t_ref)
    lam = tur = 0.0
    for i, t in enumerate(temps, start=1):  # two half cells each: dp = (C_l mu m + C_t m^2)/rho
        rho = p / (gas.gas_constant * t)
        lam += 2 * cell[lay.C_FLAM, i] * float(gas.viscosity(t)) / rho * rho_ref
        tur += 2 * cell[lay.C_FTUR, i] / rho * rho_ref**2
    assert psi_lm == pytest.approx(lam, rel=1e-12)
    assert psi_tr == pytest.approx(tur, rel=1e-12)
    nominal = pressure_drop_coefficients(eng)
    t0r = eng.regenerator_temperature
    assert k.state_friction(par, eng.gas.mean_pressure, eng.hot_temperature, t0r,
                            eng.cold_temperature) == pytest.approx(nominal, rel=1e-12)
    off = P.engine_parameters(eng, Elements.seed())
    assert k.state_friction(off, p, twh, tr, twk) == pytest.approx(nominal, rel=0)


@pytest.mark.parametrize("name", ["re1000", "spre"])
def test_passages_with_one_flow_and_one_temperature_are_eq_9(name):
    """Each passage at its own flow (``kernel.passage_friction``) with the gas at one
    temperature and every face carrying the same flow, no gas stored in the regenerator:
    the one circuit flow of seed 000 (Eqs. 9-12), ``p_e - p_c = Psi_wl V_w``,
    ``Psi_wl = Psi_lm + 8/(3 pi) V_max Psi_tr`` at that state, to round-off."""
    eng = load_engine(name)
    par = P.engine_parameters(eng, Elements.all())
    t, p, w = 0.5 * (eng.hot_temperature + eng.cold_temperature), eng.gas.mean_pressure, 300.0
    ap, ad, ar = eng.piston.area, eng.displacer.area, eng.displacer.rod_area
    e = 2.0 * ad - ar
    y = np.array([0.011 * complex(math.cos(0.7), -math.sin(0.7)), 0.009 + 0j])
    flow = np.array([-ap / (2.0 * t), e / (2.0 * t)], dtype=complex)  # towards expansion
    flows = np.array([flow] * 4)
    n = k.REGENERATOR_SEGMENTS
    g, _ = k.passage_friction(par, w, y, np.zeros(2, complex), flows, np.ones(n, complex),
                              np.zeros(n, complex), p, t, t)
    psi_lm, psi_tr = k.state_friction(par, p, t, t, t)
    v_max = 0.5 * w * abs(ap * y[0] - e * y[1])
    psi = psi_lm + 8.0 / (3.0 * math.pi) * v_max * psi_tr
    assert g[0] == pytest.approx(-0.5 * psi * ap, rel=1e-12)
    assert g[1] == pytest.approx(0.5 * psi * e, rel=1e-12)

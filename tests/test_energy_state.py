"""Energy-state formulation (seed 001): Lagrange's equation reproduces the seed's equations,
and the nodal simulator integrates the equations derived here."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

from engine_files import RE1000_2019
from freepiston import load_engine
from freepiston.energy_state import (
    chain_equations,
    engine_mechanics,
    lagrange_equations,
    lump_pressures,
    mass_flow_equation,
    solve_accelerations,
)
from freepiston.energy_state.lagrange import t
from freepiston.engine.model import Casing
from freepiston.nodal import NodalOptions, build_model
from freepiston.nodal import layout as lay
from freepiston.nodal import rhs as kern
from freepiston.nodal.reference import evaluate


def zero(expr: sp.Expr) -> bool:
    return sp.simplify(sp.expand(expr)) == 0


@pytest.mark.parametrize("linear", [True, False])
def test_piston_equation_eq_28_32(linear):
    """M1 x1'' + D1 x1' = f - P1 A_p1 (Eq. 32; Eq. 28 with f = 0), and for the far piston
    M2 x2'' + D2 x2' = P_n A_p2 (Eq. 33)."""
    eqs, s = chain_equations(3, linear)
    p = lump_pressures(s, linear)
    x1, x2 = s["x1"], s["x2"]
    assert zero(eqs[0] - (s["M1"] * x1.diff(t, 2) + s["D1"] * x1.diff(t) - s["f"]
                          + p[0] * s["A1"]))
    assert zero(eqs[-1] - (s["M2"] * x2.diff(t, 2) + s["D2"] * x2.diff(t) - p[-1] * s["A2"]))


@pytest.mark.parametrize("linear", [True, False])
def test_flow_equation_of_a_lump_eq_34(linear):
    """I_i Q_i' + R_i Q_i (+ S_i Q_i|Q_i|) = P_upstream - P_downstream for every flow."""
    n = 3
    eqs, s = chain_equations(n, linear)
    p = lump_pressures(s, linear)
    for i in range(n):
        q = s["V"][i].diff(t)
        expected = (s["I"][i] * q.diff(t) + s["R"][i] * q + s["S"][i] * q * sp.Abs(q)
                    - (p[i] - p[i + 1]))
        assert zero(eqs[1 + i] - expected)


def test_mass_flow_form_eq_35():
    """With Q = w/rho and I = rho L/A: (L/A) w' + (R/rho) w + (S/rho^2) w|w| = p_up - p_down."""
    w_dot, s = mass_flow_equation()
    w, rho = s["w"], s["rho"]
    expected = (s["A"] / s["L"]) * (s["p_up"] - s["p_down"] - s["R"] / rho * w
                                    - s["S"] / rho**2 * w * sp.Abs(w))
    assert zero(w_dot - expected)


def test_figure_10_system_conserves_energy_up_to_dissipation():
    """Fig. 10 (two pistons, n lumps): d(T* + V)/dt = f x1' - (dissipated power)."""
    n = 2
    eqs, s = chain_equations(n, linear=True)
    from freepiston.energy_state import lumped_chain

    system, _ = lumped_chain(n, linear=True)
    velocities = [q.diff(t) for q in system.coordinates]
    power = sum(v * e for v, e in zip(velocities, eqs, strict=True))
    energy_rate = (system.coenergy + system.potential).diff(t)
    dissipated = sum(r * v**2 + sv * v**2 * sp.Abs(v) for r, sv, v in
                     zip(s["R"], s["S"], velocities[1:-1], strict=True))
    dissipated += s["D1"] * velocities[0] ** 2 + s["D2"] * velocities[-1] ** 2
    # sum_i q_i' (equation_i) = dE/dt + dissipation - f x1'
    assert zero(power - (energy_rate + dissipated - s["f"] * velocities[0]))
    # the stiffness of the lumped compliances is symmetric (a potential exists)
    coords = system.coordinates
    hess = sp.hessian(system.potential, coords)
    assert hess == hess.T


@pytest.fixture(scope="module")
def mechanics_free():
    system, s = engine_mechanics(fixed_casing=False)
    acc = solve_accelerations(lagrange_equations(system), system.coordinates)
    return system, s, acc


def test_casing_momentum_balance_gives_eq_4(mechanics_free):
    """Without a mount the total momentum is constant: M_c x_c = -M_p x_p - M_d x_d (Eq. 4)."""
    system, s, acc = mechanics_free
    yp, yd, xc = system.coordinates
    total = (s["M_p"] * (acc[yp.diff(t, 2)] + acc[xc.diff(t, 2)])
             + s["M_d"] * (acc[yd.diff(t, 2)] + acc[xc.diff(t, 2)])
             + s["M_c"] * acc[xc.diff(t, 2)])
    assert zero(total.subs({s["k_m"]: 0, s["c_m"]: 0}))


def _random_state(model, rng):
    y = model.y0 * (1.0 + 0.03 * rng.standard_normal(model.y0.size))
    of = model.offset("flow")
    y[of:of + model.n_cells - 1] = 0.04 * rng.standard_normal(model.n_cells - 1)
    mech = model.offset("mech")
    y[mech:mech + lay.NMECH] = rng.standard_normal(lay.NMECH) * [2e-3, 1, 2e-3, 1, 1e-4, 0.1]
    return y


def test_simulator_mechanics_are_the_derived_equations(mechanics_free):
    """The kernel's piston, displacer and casing accelerations equal Lagrange's, evaluated
    with the kernel's own face pressures and load force."""
    system, s, acc = mechanics_free
    engine = load_engine(RE1000_2019).with_changes(casing=Casing(False, 35.0, 1.5e5, 40.0))
    model = build_model(engine)
    yp, yd, xc = system.coordinates
    states = [yp, yd, xc, yp.diff(t), yd.diff(t), xc.diff(t)]
    plain = sp.symbols("q0:6", real=True)
    values = {s["M_p"]: engine.piston.mass, s["M_d"]: engine.displacer.mass,
              s["M_c"]: engine.casing.mass, s["A_p"]: engine.piston.area,
              s["A_d"]: engine.displacer.area, s["A_r"]: engine.displacer.rod_area,
              s["k_p"]: engine.piston.spring_stiffness, s["k_d"]: engine.displacer.spring_stiffness,
              s["k_m"]: engine.casing.mount_stiffness, s["c_p"]: model.scal[lay.S_CPD],
              s["c_d"]: model.scal[lay.S_CDD], s["c_m"]: engine.casing.mount_damping}
    pressures = [s["p"][k] for k in ("e", "c", "gs", "b")]
    exprs = []
    for q in (yp, yd, xc):
        e = acc[q.diff(t, 2)].subs(values)
        e = e.subs(dict(zip(states[3:], plain[3:], strict=True)))
        exprs.append(e.subs(dict(zip(states[:3], plain[:3], strict=True))))
    f = sp.lambdify([*plain, *pressures, s["F_L"]], exprs)
    rng = np.random.default_rng(3)
    mech = model.offset("mech")
    for _ in range(4):
        y = _random_state(model, rng)
        dy = kern.rhs_into(0.0, y, model.scal, model.cell, model.ip)
        _, diag = evaluate(0.0, y, model.scal, model.cell, model.ip)
        q = y[mech + np.array([lay.M_YP, lay.M_YD, lay.M_XC, lay.M_VP, lay.M_VD, lay.M_VC])]
        p = diag["pressure"]
        derived = f(*q, p[0], p[-1], diag["gas_spring_pressure"], diag["bounce_pressure"],
                    diag["load_force"])
        got = dy[mech + np.array([lay.M_VP, lay.M_VD, lay.M_VC])]
        np.testing.assert_allclose(got, derived, rtol=1e-9, atol=1e-9 * np.abs(got).max())


def test_simulator_flow_equations_are_the_derived_eq_35():
    """Each flow of the nodal model obeys (L/A) w' = p_up - p_down - R' w - S' w|w| with
    the inertance and the two-term friction of its two half-cells."""
    w_dot, s = mass_flow_equation()
    f = sp.lambdify([s["w"], s["rho"], s["L"], s["A"], s["p_up"], s["p_down"], s["R"], s["S"]],
                    w_dot)
    model = build_model(load_engine(RE1000_2019), NodalOptions(heater_cells=2, cooler_cells=2))
    rng = np.random.default_rng(5)
    of = model.offset("flow")
    cell = model.cell
    for _ in range(3):
        y = _random_state(model, rng)
        dy = kern.rhs_into(0.0, y, model.scal, model.cell, model.ip)
        _, diag = evaluate(0.0, y, model.scal, model.cell, model.ip)
        p, rho, temp = diag["pressure"], diag["density"], diag["temperature"]
        mu = np.where(cell[lay.C_HT] == lay.HT_NONE, 0.0, 3.674e-7 * temp**0.7)
        for j in range(model.n_cells - 1):
            a, b = j, j + 1
            inertance = cell[lay.C_HALF_I, a] + cell[lay.C_HALF_I, b]  # L/A
            lam = cell[lay.C_FLAM, a] * mu[a] / rho[a] + cell[lay.C_FLAM, b] * mu[b] / rho[b]
            tur = cell[lay.C_FTUR, a] / rho[a] + cell[lay.C_FTUR, b] / rho[b]
            # in Eq. 35 form with one density: R = lam rho, S = tur rho^2 (any rho: it cancels)
            r0 = 1.0
            derived = f(y[of + j], r0, inertance, 1.0, p[a], p[b], lam * r0, tur * r0**2)
            assert dy[of + j] == pytest.approx(derived, rel=1e-10)

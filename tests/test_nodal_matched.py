"""Matched physics (the linearized model's assumptions) and centering ports (docs/nodal.md, 3-4)."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from engine_files import RE1000_2019
from freepiston import load_engine
from freepiston.nodal import NodalOptions, build_model, simulate
from freepiston.nodal import layout as lay
from freepiston.nodal import rhs as kern
from freepiston.nodal.reference import evaluate
from freepiston.physics.correlations import pressure_drop_coefficients
from freepiston.physics.gas import gas_properties
from freepiston.physics.schmidt import schmidt_cycle

XP, XD, PHI, FREQ = 0.008, 0.008, math.radians(60.0), 30.0


@pytest.fixture(scope="module")
def re1000():
    return load_engine(RE1000_2019)


@pytest.fixture(scope="module")
def matched_steady(re1000):
    """Matched free run to its periodic steady state: friction doubled (the file's RE-1000 with
    ideal exchangers grows into its stops, as the linearized model says), 2 regenerator cells."""
    opts = NodalOptions(physics="matched", friction_scale=2.0, regenerator_cells=2,
                        max_cycles=200)
    return simulate(re1000, opts)


@pytest.mark.parametrize("given", [False, True])
def test_matched_friction_is_the_lumped_law(re1000, given):
    """A uniform mass flow m' through every passage meets the total pressure drop
    Psi_lm V + Psi_tr V|V| of seed 000 Eq. (9), V = m'/rho(p_m, (T_h + T_k)/2), whatever
    the cell temperatures (fixed coefficients); with file values of Psi as well."""
    engine = re1000
    if given:
        engine = re1000.with_changes(pressure_drop=replace(re1000.pressure_drop, laminar=4e6,
                                                           turbulent=3e9))
    model = build_model(engine, NodalOptions(physics="matched", regenerator_cells=3))
    psi_lm, psi_tr = pressure_drop_coefficients(engine)
    gas = gas_properties(engine.gas.species)
    rho_ref = float(gas.density(engine.gas.mean_pressure,
                                0.5 * (engine.hot_temperature + engine.cold_temperature)))
    of, n = model.offset("flow"), model.n_cells
    inertance = model.cell[lay.C_HALF_I, :-1] + model.cell[lay.C_HALF_I, 1:]
    for mdot in (0.002, -0.03, 0.08):
        y = model.y0.copy()
        y[model.offset("mech"):model.offset("mech") + lay.NMECH] = 0.0
        y[n:2 * n] *= 1.1  # the working spaces 10 % hotter: no effect on the coefficients
        y[of:of + n - 1] = mdot
        dy = kern.rhs_into(0.0, y, model.scal, model.cell, model.ip)
        p = evaluate(0.0, y, model.scal, model.cell, model.ip)[1]["pressure"]
        drop = np.sum(p[:-1] - p[1:] - inertance * dy[of:of + n - 1])
        vol = mdot / rho_ref
        assert drop == pytest.approx(psi_lm * vol + psi_tr * vol * abs(vol), rel=1e-10)


def test_matched_isothermal_reproduces_schmidt(re1000):
    """Matched physics, isothermal choice, no friction, inertance / 100: Schmidt's works and
    pressure swing (as the full model's isothermal limit, docs/nodal.md section 7)."""
    opts = NodalOptions(thermal="isothermal", mode="kinematic",
                        frequency=FREQ, piston_amplitude=XP, displacer_amplitude=XD, phase=PHI,
                        stop_at_steady=False, regenerator_cells=2, friction_scale=0.0,
                        inertance_scale=1e-2, max_cycles=2, samples_per_cycle=3600)
    result = simulate(re1000, opts, physics="matched")
    assert result.to_dict()["physics"] == "matched"
    cyc = result.final
    ref = schmidt_cycle(re1000, XP, XD, PHI, FREQ)
    assert cyc.power_expansion_w / FREQ == pytest.approx(ref.expansion_work, rel=1e-4)
    assert cyc.power_compression_w / FREQ == pytest.approx(ref.compression_work, rel=1e-4)
    assert cyc.pressure_amplitude_pa == pytest.approx(ref.pressure_amplitude, rel=1e-4)


def test_ideal_exchangers_hold_nominal_temperatures(re1000):
    """``thermal="ideal"``: exchanger gas at its nominal temperature, no matrix lag; the working
    spaces are adiabatic (their temperatures swing, their heat is zero)."""
    opts = NodalOptions(thermal="ideal", mode="kinematic", frequency=FREQ, piston_amplitude=XP,
                        displacer_amplitude=XD, phase=PHI, stop_at_steady=False, max_cycles=2,
                        regenerator_cells=2)
    result = simulate(re1000, opts)
    model = build_model(re1000, opts)
    cols = result.series.columns
    for i, name in enumerate(model.cell_names):
        temp = cols[f"temperature_{name}_k"]
        if name in ("expansion", "compression"):
            assert np.ptp(temp) > 20.0
        else:
            assert np.ptp(temp) == 0.0 and temp[0] == model.cell[lay.C_TNOM, i]
    ot = model.offset("matrix")
    assert np.array_equal(result.final_state[ot:ot + 2], model.y0[ot:ot + 2])
    assert result.final.heat_expansion_w == 0.0 and result.final.heat_compression_w == 0.0


def test_matched_powers_balance_and_centre(matched_steady):
    """At the periodic steady state: indicated + spring work = useful + mechanical loss (the
    bodies' energy balance; W_t = W_u + W_dis of seed 000 with the flow dissipation on both
    sides), first law closed; ideal centering: both bodies centred, the sealed springs doing
    no net work and the bounce mean pressure equal to the working gas' (Eqs. 23-24)."""
    result = matched_steady
    assert result.status == "ok"
    c = result.final
    balance = c.power_indicated_w + c.power_springs_w - c.power_useful_w - c.power_mechanical_loss_w
    assert abs(balance) < 1e-4 * c.power_indicated_w
    assert abs(c.power_springs_w) < 1e-5 * c.power_indicated_w  # sealed: no net work
    assert abs(c.energy_closure) < 1e-4
    assert c.power_dissipated_w > 0.05 * c.power_indicated_w
    assert c.bounce_pressure_mean_pa == pytest.approx(c.pressure_mean_pa, rel=1e-6)
    assert abs(c.piston_mean_position_m) < 1e-6 and abs(c.displacer_mean_position_m) < 1e-6
    charges = result.settings["spring_charge_pressures_pa"]
    assert charges["bounce_space"] > 1.005 * 7.1e6  # re-charged to the heated working gas


def test_centering_port_centres_the_piston(re1000):
    """Full physics, 45 cycles from rest: sealed, the heated working gas pushes the piston
    ~4 mm off-centre (~7 mm without the working spaces' wall heat transfer: its mean
    pressure rises above the bounce charge); with centering ports
    (tau = 0.1 s) the bodies stay centred, the bounce-space and working-gas mean pressures
    equalize, and the total gas mass is conserved."""
    runs = {}
    for tau in (None, 0.1):
        engine = re1000.with_changes(
            gas_spring=replace(re1000.gas_spring, leak_time_constant=tau),
            bounce_space=replace(re1000.bounce_space, leak_time_constant=tau))
        runs[tau] = (simulate(engine, NodalOptions(max_cycles=45, stop_at_steady=False)),
                     build_model(engine))
    sealed, (ported, model) = runs[None][0].final, runs[0.1]
    c = ported.final
    assert sealed.piston_mean_position_m > 3e-3
    assert abs(c.piston_mean_position_m) < 3e-4 and abs(c.displacer_mean_position_m) < 3e-4
    assert c.bounce_pressure_mean_pa == pytest.approx(c.pressure_mean_pa, rel=2e-4)
    assert c.gas_spring_pressure_mean_pa == pytest.approx(c.pressure_mean_pa, rel=2e-3)
    assert c.pressure_mean_pa > re1000.gas.mean_pressure * 1.002  # the heated working gas
    # (+0.36 %; +0.5 % and more without the working spaces' walls)
    assert model.total_mass(ported.final_state) == pytest.approx(model.total_mass(model.y0),
                                                                 rel=1e-13)


def test_plain_leak_equalizes_mean_pressures(re1000):
    """A plain leak (``port_width=0``), 3 periods: the gas-spring and bounce pressures relax to
    the working gas' (time constant tau/n for a polytrope, isothermal-start check below)."""
    model = build_model(re1000, NodalOptions(mode="driven", frequency=FREQ, displacer_amplitude=0.0,
                                             physics="matched", port_width=0.0,
                                             leak_time_constant=0.02))
    y = model.y0.copy()
    osp = model.offset("springs")
    y[osp:osp + 2] *= 0.99  # spring charges 1 % low (polytrope: p 1.66 % low)
    dy = kern.rhs_into(0.0, y, model.scal, model.cell, model.ip)
    p_m = re1000.gas.mean_pressure
    for k, vol in ((lay.SP_GS, re1000.gas_spring), (lay.SP_B, re1000.bounce_space)):
        p = p_m * 0.99 ** (5.0 / 3.0)
        m0 = model.y0[osp + k]
        # m' = G (p_c - p), G = m_0/(p_m tau)
        assert dy[osp + k] == pytest.approx(m0 / (p_m * 0.02) * (p_m - p), rel=1e-9)
        assert vol.leak_time_constant is None  # the option overrides the (sealed) file


def test_small_amplitude_matches_the_linearized_linear_mode(re1000):
    """Matched physics, isothermal, sealed, inertance / 10, starting from 10 nm: the growing
    free oscillation has the frequency (1 %) and growth rate (5 %) of the linearized model's
    linear case (``elements="none"``: isothermal, ideal exchangers, laminar Psi_lm). Measured
    from the period and the growth of the fundamental over one cycle (both exact for a
    single growing mode)."""
    from freepiston.linearized.solver import machine

    lam = machine(re1000, "none").linear_mode()[0]
    opts = NodalOptions(physics="matched", thermal="isothermal", leak_time_constant=math.inf,
                        initial_displacement=1e-8, max_cycles=4, stop_at_steady=False,
                        inertance_scale=0.1, regenerator_cells=2)
    a, b = simulate(re1000, opts).cycles[2:4]
    assert b.displacer_amplitude_m < 1e-3  # still linear
    assert 2.0 * math.pi * b.frequency_hz == pytest.approx(lam.imag, rel=1e-2)
    growth = math.log(b.displacer_amplitude_m / a.displacer_amplitude_m) / b.period_s
    assert growth == pytest.approx(lam.real, rel=5e-2)


def test_ideal_centering_needs_a_free_body_and_sealed_springs(re1000):
    from freepiston.errors import EngineInputError

    for opts in (NodalOptions(mode="kinematic", centering="ideal"),
                 NodalOptions(centering="ideal", leak_time_constant=0.1),
                 NodalOptions(centering="always")):
        with pytest.raises(EngineInputError, match="centering"):
            build_model(re1000, opts)
    assert build_model(re1000, NodalOptions(physics="matched")).recentres
    assert not build_model(re1000, NodalOptions()).recentres  # full physics: as the file says

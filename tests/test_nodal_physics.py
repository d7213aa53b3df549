"""Physics checks of the nodal model against closed-form limits (docs/nodal.md, section 7)."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from engine_files import RE1000_2019
from freepiston import load_engine
from freepiston.engine.model import Casing
from freepiston.nodal import NodalOptions, build_model, simulate
from freepiston.nodal import layout as lay
from freepiston.nodal import rhs as kern
from freepiston.nodal.results import build_series
from freepiston.nodal.solver import integrate
from freepiston.physics.schmidt import schmidt_cycle

XP, XD, PHI, FREQ = 0.008, 0.008, math.radians(60.0), 30.0
# the integrators: DOPRI5 at the engine file's tolerances, ROS34PW2 at the loose one it is for
METHODS = [("dopri5", None), ("rosenbrock", 1e-4)]


@pytest.fixture(scope="module")
def re1000():
    return load_engine(RE1000_2019)


def kinematic(**kw) -> NodalOptions:
    base = dict(mode="kinematic", frequency=FREQ, piston_amplitude=XP, displacer_amplitude=XD,
                phase=PHI, stop_at_steady=False, regenerator_cells=2)
    base.update(kw)
    return NodalOptions(**base)


@pytest.mark.parametrize(("method", "rtol"), METHODS)
def test_isothermal_limit_reproduces_schmidt(re1000, method, rtol):
    """Isothermal cells, no friction, inertance / 100: work and pressure swing of Schmidt."""
    opts = kinematic(thermal="isothermal", friction_scale=0.0, inertance_scale=1e-2,
                     max_cycles=2, samples_per_cycle=3600, method=method, rtol=rtol)
    result = simulate(re1000, opts)
    ref = schmidt_cycle(re1000, XP, XD, PHI, FREQ)
    cyc = result.final
    assert cyc.power_expansion_w / FREQ == pytest.approx(ref.expansion_work, rel=1e-4)
    assert cyc.power_compression_w / FREQ == pytest.approx(ref.compression_work, rel=1e-4)
    assert cyc.pressure_amplitude_pa == pytest.approx(ref.pressure_amplitude, rel=1e-4)
    # isothermal spaces: the heat of each space equals its work (first law at constant T)
    assert cyc.heat_expansion_w == pytest.approx(cyc.power_expansion_w, rel=1e-6)


def test_adiabatic_closed_volume_follows_pv_gamma(re1000):
    """Flows at rest and frozen by a huge inertance: each working space is closed and adiabatic."""
    model = build_model(re1000, kinematic(thermal="adiabatic", inertance_scale=1e16, rtol=1e-11,
                                        atol=1e-14))
    y0 = model.y0.copy()
    y0[model.offset("flow"):model.offset("matrix")] = 0.0
    _, ts, ys = integrate(model, y0, 0.0, 1.0 / FREQ, samples=200)
    cols = build_series(model, ts, ys).columns
    gamma = 5.0 / 3.0
    for space in ("expansion", "compression"):
        pv = cols[f"pressure_{space}_pa"] * cols[f"volume_{space}_m3"] ** gamma
        swing = np.ptp(cols[f"volume_{space}_m3"]) / np.mean(cols[f"volume_{space}_m3"])
        assert swing > 0.1
        assert np.ptp(pv) / np.mean(pv) < 1e-8


@pytest.mark.parametrize(("method", "rtol"), METHODS)
@pytest.mark.parametrize("tau", [None, 0.02])
def test_mass_conserved_to_round_off(re1000, tau, method, rtol):
    """Working gas (sealed), or working gas + gas spring + bounce space (leaking)."""
    engine = re1000.with_changes(
        gas_spring=replace(re1000.gas_spring, leak_time_constant=tau),
        bounce_space=replace(re1000.bounce_space, leak_time_constant=tau))
    result = simulate(engine, NodalOptions(max_cycles=3, stop_at_steady=False, method=method,
                                           rtol=rtol))
    model = build_model(engine)
    assert model.leaks == (tau is not None)
    total0 = model.total_mass(model.y0)
    assert model.total_mass(result.final_state) == pytest.approx(total0, rel=1e-13, abs=0)
    if tau is not None:  # gas did cross
        osp = model.offset("springs")
        assert abs(result.final_state[osp + 1] - model.y0[osp + 1]) > 1e-9 * total0


@pytest.mark.parametrize(("method", "rtol"), [("dopri5", None), ("rosenbrock", 1e-5)])
def test_first_law_closure_at_steady_state(re1000, method, rtol):
    """Kinematic run to periodic steady state: heat in - heat out - work below 1e-4 of heat in,
    with the working spaces' wall heat transfer (full physics) in it.

    The matrix heat capacity is cut 100 times so that its thermal lag settles in ~50 cycles."""
    reg = re1000.regenerator
    material = replace(reg.material, specific_heat=1e-2 * reg.material.specific_heat)
    engine = re1000.with_changes(regenerator=replace(reg, material=material))
    result = simulate(engine, kinematic(max_cycles=120, stop_at_steady=True,
                                        steady_tolerance=1e-5, method=method, rtol=rtol))
    assert result.status == "ok"
    assert abs(result.final.energy_closure) < 1e-4
    assert result.final.heat_wall_expansion_w > 0.01 * result.final.heat_in_w
    first = result.cycles[0]
    assert abs(first.energy_closure) > 1e-2  # the closure is not trivially zero


def test_rosenbrock_cycles_agree_with_dopri5(re1000):
    """Free RE-1000 from rest, 12 cycles: the L-stable W-method at rtol 1e-4 (stepping over the
    fast flow modes, 5x fewer steps) gives the cycle figures of DOPRI5 at the file's 1e-7
    (measured: within 6e-6; energy closure within 3e-6)."""
    runs = [simulate(re1000, NodalOptions(max_cycles=12, stop_at_steady=False, **kw))
            for kw in ({}, {"method": "rosenbrock", "rtol": 1e-4, "atol": 1e-7})]
    assert runs[1].steps < 0.5 * runs[0].steps
    ref, ros = (r.final for r in runs)
    for name in ("frequency_hz", "piston_amplitude_m", "displacer_amplitude_m", "phase_deg",
                 "power_expansion_w", "power_compression_w", "power_indicated_w",
                 "power_useful_w", "power_dissipated_w", "heat_heater_w", "heat_cooler_w"):
        assert getattr(ros, name) == pytest.approx(getattr(ref, name), rel=1e-4), name
    assert ros.energy_closure == pytest.approx(ref.energy_closure, abs=2e-5)


def linear_modes(engine, gamma: float) -> tuple[np.ndarray, np.ndarray]:
    """Eigenvalues and eigenvectors of the linearized mechanics (adiabatic working gas at uniform
    pressure, seed 000 Eqs. 1-4 with a casing mount), state ``[y_p, y_d, x_c, velocities]``."""
    p = engine.gas.mean_pressure
    ap, ar = engine.piston.area, engine.displacer.rod_area
    vw = engine.working_gas_volume
    kw = gamma * p / vw
    kpp = kw * ap**2 + gamma * p * ap**2 / engine.bounce_space.mean_volume
    kdd = kw * ar**2 + gamma * p * ar**2 / engine.gas_spring.mean_volume
    kpd = kw * ap * ar
    mp, md, mc = engine.piston.mass, engine.displacer.mass, engine.casing.mass
    cas = engine.casing
    # M q'' + C q' + K q = 0 with q = (y_p, y_d, x_c); casing row: total momentum balance
    mass = np.array([[mp, 0.0, mp], [0.0, md, md], [mp, md, mp + md + mc]])
    damp = np.diag([engine.load.damping, 0.0, cas.mount_damping])
    stiff = np.array([[kpp, kpd, 0.0], [kpd, kdd, 0.0], [0.0, 0.0, cas.mount_stiffness]])
    a = np.block([[np.zeros((3, 3)), np.eye(3)],
                  [-np.linalg.solve(mass, stiff), -np.linalg.solve(mass, damp)]])
    return np.linalg.eig(a)


def fit_modes(ts: np.ndarray, xs: np.ndarray, guess: np.ndarray) -> np.ndarray:
    """Eigenvalues of ``x_k(t) = sum_j Re(a_kj e^{lambda_j t}) + c_k`` fitted to all columns of
    ``xs`` (variable projection: amplitudes by linear least squares, eigenvalues free)."""
    from scipy.optimize import least_squares

    scale = np.max(np.abs(xs), axis=0)

    def residual(v):
        lam = v[0::2] + 1j * v[1::2]
        e = np.exp(np.outer(ts, lam))
        basis = np.column_stack((e.real, -e.imag, np.ones_like(ts)))
        coef = np.linalg.lstsq(basis, xs / scale, rcond=None)[0]
        return (basis @ coef - xs / scale).ravel()

    start = np.column_stack((guess.real, guess.imag)).ravel()
    sol = least_squares(residual, start, x_scale=np.abs(start) + 1.0, xtol=1e-14, ftol=1e-14)
    return sol.x[0::2] + 1j * sol.x[1::2]


def test_small_free_oscillation_matches_linear_eigenvalues(re1000):
    """Frozen thermal effects (adiabatic cells), no friction, 1 um amplitudes, free casing on
    its mount: the free oscillation (all three modes excited) rings and decays at the
    eigenvalues of the linearized mechanics."""
    engine = re1000.with_changes(casing=Casing(False, 40.0, 2.0e5, 30.0))
    opts = NodalOptions(thermal="adiabatic", friction_scale=0.0, inertance_scale=1e-2,
                        regenerator_cells=1, rtol=1e-9)
    model = build_model(engine, opts)
    lam, vec = linear_modes(engine, model.gas.gamma)
    modes = np.argsort(-lam.imag)[:3]  # one of each complex pair
    order = [lay.M_YP, lay.M_YD, lay.M_XC, lay.M_VP, lay.M_VD, lay.M_VC]
    mech = model.offset("mech") + np.array(order)
    shape = sum(vec[:, k] / np.max(np.abs(vec[:3, k])) for k in modes)
    y0 = model.y0.copy()
    y0[mech] = 1e-6 * shape.real
    y0[: model.offset("matrix")] = _gas_for(model, y0)
    _, ts, ys = integrate(model, y0, 0.0, 0.2, samples=2000)
    fitted = fit_modes(ts, ys[:, mech[:3]], lam[modes] * (1.0 + 0.02j))  # a perturbed guess
    for want, got in zip(lam[modes], fitted, strict=True):
        assert got.imag == pytest.approx(want.imag, rel=1e-3), (want, got)
        assert got.real == pytest.approx(want.real, abs=2e-3 * abs(want)), (want, got)


def _gas_for(model, y):
    """Gas state reached adiabatically from rest at mid-stroke: uniform pressure
    ``p0 (S0/S)^gamma`` (``S = sum V_i/T_i``), cell temperatures ``T_i (p/p0)^((gamma-1)/gamma)``,
    and the quasi-static flows of the motion."""
    from freepiston.nodal.model import initial_gas

    mech = y[model.offset("mech"):model.offset("mech") + lay.NMECH]
    r, cv, gamma = model.gas.gas_constant, model.gas.cv, model.gas.gamma
    _, _, mdot = initial_gas(model.cell, mech, model.charge_mass, r, 0.0, cv)
    cell = model.cell
    vol = cell[lay.C_V0] + cell[lay.C_DVP] * mech[lay.M_YP] + cell[lay.C_DVD] * mech[lay.M_YD]
    s0, s = np.sum(cell[lay.C_V0] / cell[lay.C_TNOM]), np.sum(vol / cell[lay.C_TNOM])
    ratio = (s0 / s) ** gamma
    temp = cell[lay.C_TNOM] * ratio ** ((gamma - 1.0) / gamma)
    p = model.engine.gas.mean_pressure * ratio
    m = p * vol / (r * temp)
    return np.concatenate((m, m * cv * temp, mdot))


def test_upwind_enthalpy_switches_with_flow_direction(re1000):
    """Flow j carries the temperature of the cell it leaves: the receiving cell's dU/dt is
    ``mdot c_p T_upstream`` in either direction; the gas left in the donor cell only expands."""
    model = build_model(re1000, NodalOptions(thermal="adiabatic", regenerator_cells=2,
                                             face_temperature="upwind"))
    of, ou, om = model.offset("flow"), model.offset("energy"), model.offset("mass")
    cp, cv = model.gas.cp, model.gas.cv
    j = 2  # regenerator_0 -> regenerator_1
    temps = model.cell[lay.C_TNOM]
    for mdot in (+0.03, -0.03):
        y = model.y0.copy()
        y[model.offset("mech"):model.offset("mech") + lay.NMECH] = 0.0
        y[of:of + model.n_cells - 1] = 0.0
        y[of + j] = mdot
        dy = kern.rhs_into(0.0, y, model.scal, model.cell, model.ip)
        upstream = j if mdot > 0 else j + 1
        receiver, donor = (j + 1, j) if mdot > 0 else (j, j + 1)
        assert dy[ou + receiver] == pytest.approx(abs(mdot) * cp * temps[upstream], rel=1e-12)
        assert dy[ou + donor] == pytest.approx(-abs(mdot) * cp * temps[upstream], rel=1e-12)
        m_d, u_d = y[om + donor], y[ou + donor]
        dtemp = (dy[ou + donor] - cv * (u_d / (m_d * cv)) * dy[om + donor]) / (m_d * cv)
        # the gas left behind expands isentropically: dT/dt = -(gamma - 1) T |mdot| / m
        expected = -(model.gas.gamma - 1.0) * temps[donor] * abs(mdot) / m_d
        assert dtemp == pytest.approx(expected, rel=1e-10)
    assert temps[j] > temps[j + 1] + 100.0  # the two directions carry different temperatures


@pytest.mark.parametrize("profile", ["linear", "peaked"])
def test_limited_face_temperature(re1000, profile):
    """Face temperature reconstructed in the upstream cell: on a linear profile the flow
    carries the mean of the two cells, in either direction; at a local extremum (minmod
    limiter) it falls back to the upstream cell's own temperature."""
    model = build_model(re1000, NodalOptions(thermal="adiabatic", regenerator_cells=4))
    of, ou = model.offset("flow"), model.offset("energy")
    cp, n = model.gas.cp, model.n_cells
    temps = np.linspace(800.0, 350.0, n)
    if profile == "peaked":
        temps[3] = 900.0  # regenerator_1 hotter than both neighbours
    j = 3  # flow from regenerator_1 (cell 3) to regenerator_2 (cell 4)
    for mdot in (+0.02, -0.02):
        y = model.y0.copy()
        y[model.offset("mech"):model.offset("mech") + lay.NMECH] = 0.0
        y[of:of + n - 1] = 0.0
        y[of + j] = mdot
        y[ou:ou + n] = y[:n] * model.gas.cv * temps
        dy = kern.rhs_into(0.0, y, model.scal, model.cell, model.ip)
        carried = dy[ou + j + 1] / (mdot * cp)
        if profile == "linear":
            assert carried == pytest.approx(0.5 * (temps[j] + temps[j + 1]), rel=1e-12)
        else:
            upstream = j if mdot > 0 else j + 1
            expected = temps[upstream] if mdot > 0 else temps[j + 1] + 0.5 * min(
                temps[j + 1] - temps[j + 2], temps[j] - temps[j + 1], key=abs)
            assert carried == pytest.approx(expected, rel=1e-12)


def test_collision_and_stall_are_results(re1000):
    """A light load lets the strokes grow into a stop; a one-cell regenerator with a heavy
    load cannot sustain the oscillation. Both are results with their status, not errors.
    The heavy case without the working spaces' wall heat transfer: with it the displacer
    keeps a 0.5 mm oscillation at this load (300 cycles, not converged) instead of coming to
    rest."""
    light = re1000.with_changes(load=replace(re1000.load, damping=150.0))
    result = simulate(light, NodalOptions(max_cycles=60))
    assert result.status == "collision"
    limit = {"piston": light.piston.stroke_limit, "displacer": light.displacer.stroke_limit}
    assert abs(result.event["position_m"]) == pytest.approx(limit[result.event["body"]])
    assert 0.0 < result.event["time_s"] < 60 / result.final.frequency_hz
    heavy = re1000.with_changes(load=replace(re1000.load, damping=20000.0))
    stalled = simulate(heavy, NodalOptions(max_cycles=300, regenerator_cells=1,
                                           wall_heat_transfer=False))
    assert stalled.status == "stall"
    amps = [c.displacer_amplitude_m for c in stalled.cycles]
    assert all(b < a for a, b in zip(amps[-6:-1], amps[-5:], strict=True))  # decaying
    for r in (result, stalled):
        data = r.to_dict()
        assert all(v is None or np.isfinite(v) for v in data.values() if isinstance(v, float))


@pytest.fixture(scope="module")
def steady_kinematic(re1000):
    return simulate(re1000, kinematic(regenerator_cells=4, stop_at_steady=True)).final


def test_regenerator_enthalpy_balances_its_heat_exchange(steady_kinematic):
    """Over a periodic cycle the regenerator's gas (fixed volume) passes on what it carries in:
    ``H_hot - H_cold = -Q_regenerator`` (the heat the gas gives the matrix)."""
    c = steady_kinematic
    imbalance = c.enthalpy_regenerator_hot_w - c.enthalpy_regenerator_cold_w + c.heat_regenerator_w
    assert c.enthalpy_regenerator_hot_w > 0.01 * c.heat_in_w  # a real, imperfect regenerator
    assert abs(imbalance) < 2e-4 * c.heat_in_w


def test_ideal_regenerator_carries_no_net_enthalpy(re1000):
    """Ideal exchangers: the faces carry the profile's fixed temperature, so the net enthalpy
    through the regenerator is c_p T_face times the (zero) net mass flow of a periodic cycle."""
    c = simulate(re1000, kinematic(thermal="ideal", max_cycles=40)).final
    assert abs(c.enthalpy_regenerator_hot_w) < 1e-3 * c.heat_in_w
    assert abs(c.enthalpy_regenerator_cold_w) < 1e-3 * c.heat_in_w

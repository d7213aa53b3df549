"""Steady state of the linearized machine: seed equations, eigenvector, powers, statuses."""

from __future__ import annotations

import json
import math
from dataclasses import replace

import numpy as np
import pytest

from engine_files import RE1000_2019
from freepiston import load_engine
from freepiston.engine.model import Casing
from freepiston.errors import EngineInputError
from freepiston.linearized.kernel import O
from freepiston.linearized.solver import (
    critical,
    machine,
    seed_equations,
    solve_machine,
    steady,
    sweep,
)

JSON_KEYS = ("status", "frequency_hz", "piston_amplitude_m", "displacer_amplitude_m",
             "stroke_ratio", "phase_deg", "power_indicated_w", "power_useful_w",
             "power_dissipated_w", "heat_in_w", "efficiency", "T_wh_k", "T_wk_k")


@pytest.fixture(scope="module")
def re1000():
    return load_engine(RE1000_2019)


def stiff(engine, damping=6000.0):
    """RE-1000 with a stiffer displacer gas spring: a linear critical load near 11 kN s/m."""
    return replace(engine, gas_spring=replace(engine.gas_spring, mean_volume=20e-6),
                   load=replace(engine.load, damping=damping))


def _moving_casing(engine):
    return replace(engine, casing=Casing(fixed=False, mass=60.0, mount_stiffness=0.0,
                                         mount_damping=0.0))


CASES = [("seed", "quadrature"), ("seed", "series"), ("gas,pressure_drop,adiabatic", "quadrature"),
         ("heat_transfer", "quadrature"), ("all", "quadrature")]


@pytest.fixture(scope="module", params=[*CASES, ("casing", "quadrature")],
                ids=lambda c: f"{c[0]}-{c[1]}")
def solved(request, re1000):
    elements, method = request.param
    engine = re1000 if elements in ("seed", "all") and method == "quadrature" else stiff(re1000)
    if elements == "casing":
        engine, elements = _moving_casing(stiff(re1000)), "seed"
    if elements == "heat_transfer":
        engine = stiff(re1000, 10500.0)
    m = machine(engine, elements, method)
    result = solve_machine(m)
    assert result.status == "ok", result.message
    return m, result


def test_steady_state_satisfies_every_seed_equation(solved):
    m, result = solved
    residuals = seed_equations(m, result)
    assert {"eq28", "eq29", "eq30", "eq31", "eq32"} <= set(residuals)
    for name, value in residuals.items():
        assert abs(value) < 1e-8, (name, value)
    assert result.hurwitz_ok  # restriction (27)


def test_r_and_phi_are_the_eigenvector_of_the_linearized_system(solved):
    m, result = solved
    m.evaluate(result.piston_amplitude_abs, result.amplitude_ratio_abs, result.phase_abs,
               result.omega, result.T_wh, result.T_wk)
    vals, vecs = m.eigen()
    i = int(np.argmin(np.abs(vals - 1j * result.omega)))
    assert abs(vals[i] - 1j * result.omega) < 1e-8 * result.omega
    ratio = vecs[1, i] / vecs[0, i]
    assert abs(ratio) == pytest.approx(result.amplitude_ratio_abs, rel=1e-8)
    assert math.remainder(np.angle(ratio) - result.phase_abs, 2 * math.pi) == pytest.approx(
        0.0, abs=1e-8)
    assert max(v.real for j, v in enumerate(vals) if abs(v - vals[i]) > 1e-6 * result.omega
               and abs(v + vals[i]) > 1e-6 * result.omega) < 0.0  # the other pair decays


def test_power_balance_and_closed_forms_against_cycle_integration(solved):
    m, res = solved
    o = m.evaluate(res.piston_amplitude_abs, res.amplitude_ratio_abs, res.phase_abs, res.omega,
                   res.T_wh, res.T_wk)
    assert res.power_indicated == pytest.approx(res.power_useful + res.power_dissipated, rel=1e-8)
    e, w = m.engine, res.omega
    ap, ad, ar = e.piston.area, e.displacer.area, e.displacer.rod_area
    t = np.linspace(0.0, 2 * math.pi, 2049)[:-1]
    yp, yd, th = o[O.Yp], o[O.Yd], o[O.theta]
    y_d, v_d = yd * np.sin(t), w * yd * np.cos(t)
    y_p, v_p = yp * np.sin(t - th), w * yp * np.cos(t - th)
    p = o[O.b_w] * (o[O.P_p] * y_p + o[O.P_d] * y_d  # Eq. (8), with the lag of finite
                    + (o[O.P_p_im] * v_p + o[O.P_d_im] * v_d) / w)  # exchanger heat transfer
    mean = lambda f: float(np.mean(f))  # noqa: E731  (f-weighted cycle integral = time mean)
    w_e = mean(p * ad * v_d)  # Eq. (36)
    w_c = -mean(p * (ap * v_p - (ad - ar) * v_d))
    assert o[O.W_e] == pytest.approx(w_e, rel=1e-10)  # Eq. (39)
    assert o[O.W_c] == pytest.approx(w_c, rel=1e-10)  # Eq. (40)
    passages = m.elements.passage_flows
    if passages:  # p_e - p_c of each passage's own flow (friction and inertia), as phasors
        yph = yp * complex(math.cos(th), -math.sin(th))
        dph = complex(o[O.DP_p], o[O.DP_p_im]) * yph + complex(o[O.DP_d], o[O.DP_d_im]) * yd
        dp = np.imag(dph * np.exp(1j * t))
        assert abs(dph) == pytest.approx(o[O.dp_w], rel=1e-12)
    else:
        dp = o[O.Psi_wl] * 0.5 * (ap * v_p - (2 * ad - ar) * v_d)  # Eqs. (10), (12)
    f_ld = -o[O.b_ldS] * o[O.S_ld] * y_p - o[O.b_ldD] * o[O.D_ld] * v_p  # Eq. (19)
    assert o[O.W_u] == pytest.approx(-mean(f_ld * v_p), rel=1e-10)  # Eqs. (37), (41)
    dbh, dgs = e.bounce_space.hysteresis_damping, e.gas_spring.hysteresis_damping
    w_dis = mean((dp * ap / 2 + dbh * v_p) * v_p + (dgs * v_d - dp * (ad - ar / 2)) * v_d)
    assert o[O.W_dis] == pytest.approx(w_dis, rel=1e-10)  # Eq. (38)
    if passages:  # Eq. (42) is the one circuit flow's closed form
        return
    sg = yd / yp
    eq42 = 0.5 * ((o[O.D_fldp] - o[O.D_flp] + dbh) - 2 * sg * math.cos(th) * o[O.D_fldp]
                  + sg**2 * (o[O.D_fldp] + o[O.D_fld] + dgs)) * (w * yp) ** 2
    assert o[O.W_dis] == pytest.approx(eq42, rel=1e-10)  # Eq. (42)
    assert res.power_indicated > 0 and res.heat_in > res.power_useful > 0


def test_json_keys_are_present_and_finite(solved):
    _, result = solved
    data = result.to_dict()
    assert set(JSON_KEYS) <= set(data)
    json.dumps(data, allow_nan=False)
    assert data["status"] == "ok" and data["frequency_hz"] > 0


def test_linear_case_collides_and_overloaded_engine_stalls(re1000):
    res = steady(re1000, "none")
    assert res.status == "collision" and res.growth_rate > 0
    assert res.collision_body in ("piston", "displacer")
    limit = getattr(re1000, res.collision_body).stroke_limit
    amplitude = res.piston_amplitude if res.collision_body == "piston" else res.displacer_amplitude
    assert amplitude == pytest.approx(limit, rel=1e-3)
    res = steady(stiff(re1000, 1e5), "all")  # above the critical damping
    assert res.status == "stall" and res.growth_rate < 0
    json.dumps(res.to_dict(), allow_nan=False)


def test_each_curve_starts_at_the_linear_critical_load_and_grows_with_load(re1000):
    """Fig. 1 reading: a, b -> 1 at vanishing stroke, so every Hopf point is the linear one."""
    engine = stiff(re1000)
    linear = critical(engine, "load.damping", "none").value
    for elements in ("gas", "gas_spring", "pressure_drop", "heat_transfer"):
        hopf = critical(engine, "load.damping", elements).value
        assert hopf == pytest.approx(linear, rel=1e-8), elements
    # above the critical damping the engine stalls; below it the stroke grows as D falls
    values = linear * np.array([1.05, 0.995, 0.98, 0.95, 0.9])
    s = sweep(engine, "load.damping", values, elements="pressure_drop")
    assert s.status[0] == "stall"
    amplitudes = s.piston_amplitude[1:]
    assert all(st in ("ok", "collision") for st in s.status[1:])
    assert np.all(np.diff(amplitudes) > 0) and amplitudes[0] < 0.2 * engine.piston.stroke_limit


def test_bad_inputs_name_the_field(re1000):
    with pytest.raises(EngineInputError, match="elements"):
        steady(re1000, "gas,magic")
    with pytest.raises(EngineInputError, match=r"load\.nothing"):
        critical(re1000, "load.nothing")
    with pytest.raises(EngineInputError, match="method"):
        steady(re1000, "all", method="guess")


def test_quadratic_dashpot_stabilizes_and_its_power_follows_b_ld_d(re1000):
    """n_D = 2: no load at vanishing stroke, W_u = (4/(3 pi)) D w^3 Y^3 (Eq. 41 with b_ld,D)."""
    base = stiff(re1000)
    loads = (1e5, 1e6)
    amplitudes = []
    for d in loads:
        engine = replace(base, load=replace(base.load, damping=d, damping_exponent=2.0))
        res = steady(engine, "load")
        assert res.status == "ok"
        y, w = res.piston_amplitude, res.omega
        assert res.power_useful == pytest.approx(4 / (3 * math.pi) * d * w**3 * y**3, rel=1e-10)
        amplitudes.append(y)
    # the frozen machine is the same at equal b_ld,D D, so Y scales as 1/D
    assert amplitudes[0] / amplitudes[1] == pytest.approx(loads[1] / loads[0], rel=1e-6)


def test_a_weak_cooler_beside_a_walled_compression_space_reaches_its_steady_state():
    """The RE-1000's tabulated cooler row (gas-side NTU near 0.2) with the working spaces'
    walls: the compression space's wall heat changes with the cooler gas temperature more
    than the weak cooler's does, so the quick pass's fixed point on that temperature
    diverged (below absolute zero, a NaN in the kernel); the solver now leaves it for the
    careful pass, which finds the steady state and closes the heat balances."""
    from freepiston.engine import read_engine_file
    raw = read_engine_file("re1000")[0]
    for key in ("tube_count", "inner_diameter"):
        raw["cooler"].pop(key)
    raw["cooler"].update(free_flow_area="2.6163 cm^2", wetted_area="115.2 cm^2")
    engine = load_engine(raw)
    result = steady(engine, "all")
    assert result.status == "ok", result.message
    d = result.to_dict()
    assert engine.cold_temperature < d["T_wk_k"] < d["T_wh_k"] < engine.hot_temperature
    assert d["heat_in_w"] - d["heat_out_w"] == pytest.approx(d["power_indicated_w"], rel=1e-6)

"""Losses of the displacer gap: shuttle heat transfer and appendix-gap enthalpy pumping
(docs/physics.md, "The displacer gap").

Closed forms in their limits: the shuttle's ``pi k D s^2 dT / (8 g L)`` (stroke ``s``) for a
sinusoidal displacer; the appendix gap's ``K w^2 p_a^2 / 2`` for a sinusoidal pressure, with
the two profile integrals of its derivation (1/10 and 17/140) checked against a numerical
solution of the gap's transverse conduction. Both solvers carry the same heats past the
gas, leave the motion and the gas alone, and reproduce the engine without a gap when off.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from engine_files import SMALL_CELLS, load_refused
from freepiston import load_engine
from freepiston.linearized.elements import ELEMENT_NAMES
from freepiston.linearized.kernel import O
from freepiston.linearized.solver import machine, steady
from freepiston.nodal import NodalOptions, simulate
from freepiston.physics.gaps import (
    APPENDIX_PRESSURE_WORK,
    APPENDIX_TRANSPORT,
    gap_coefficients,
)
from freepiston.physics.gas import gas_properties

GAP = {"displacer_gap.width": "0.3 mm", "displacer_gap.length": "64 mm"}
X, FREQ = 1e-3, 40.0


@pytest.fixture(scope="module")
def engine():
    return load_engine("re1000", overrides=GAP)


@pytest.fixture(scope="module")
def kinematic(engine):
    """1 mm strokes at 40 Hz without flow friction (a uniform, near-sinusoidal pressure),
    4 cycles, with and without the gap's losses (the leak through the gap off:
    tests/test_body_seal.py)."""
    runs = {}
    for on in (True, False):
        opt = NodalOptions(mode="kinematic", piston_amplitude=X, displacer_amplitude=X,
                           phase=math.radians(60.0), frequency=FREQ, friction_scale=0.0,
                           shuttle=on, appendix_gap=on, body_seal=False, max_cycles=4,
                           stop_at_steady=False,
                           record_cycles=1, **SMALL_CELLS)
        runs[on] = simulate(engine, opt)
    return runs


def fundamental_amplitude(series, column: str) -> float:
    """Amplitude of the fundamental of a recorded column over its (one) cycle."""
    t, x = series.time, series.columns[column]
    w = 2 * math.pi / (t[-1] - t[0])
    return abs(2 / (t[-1] - t[0]) * np.trapezoid(x * np.exp(-1j * w * t), t))


def test_shuttle_is_zimmerman_longsworth_for_a_sinusoidal_displacer(engine, kinematic):
    gas = gas_properties(engine.gas.species)
    th, tk = engine.hot_temperature, engine.cold_temperature
    k = float(gas.conductivity(0.5 * (th + tk), engine.gas.mean_pressure))
    d = math.sqrt(4 * engine.displacer.area / math.pi)
    stroke = 2 * X
    closed = math.pi * k * d * stroke**2 * (th - tk) / (8 * 0.3e-3 * 0.064)
    assert kinematic[True].final.heat_shuttle_w == pytest.approx(closed, rel=1e-6)
    assert gap_coefficients(engine).shuttle_heat(X) == pytest.approx(closed, rel=1e-12)


def test_appendix_gap_is_the_closed_form_for_a_sinusoidal_pressure(engine, kinematic):
    """With the fundamental of the expansion-space pressure (harmonics and the transient's
    drift are what is left: 0.3 %)."""
    run = kinematic[True]
    p_a = fundamental_amplitude(run.series, "pressure_expansion_pa")
    closed = gap_coefficients(engine).appendix_heat(p_a, 2 * math.pi * FREQ)
    assert run.final.heat_appendix_gap_w == pytest.approx(closed, rel=5e-3)


def test_appendix_profile_integrals_solve_the_transverse_conduction():
    """Between walls at the local wall temperature, ``k theta'' = S`` with the compression
    source ``-p'`` and the transport ``rho c_p G u(y)`` of the parabolic flow ``u = 6 U eta
    (1 - eta)``: the enthalpy flux ``int rho c_p u theta dy`` is ``rho c_p g^3/k`` times
    ``U p'/10 - (17/140) rho c_p G U^2``. Finite differences on 2000 intervals."""
    n = 2000
    eta = np.linspace(0.0, 1.0, n + 1)
    h = 1.0 / n
    lap = (np.diag(-2.0 * np.ones(n - 1)) + np.diag(np.ones(n - 2), 1)
           + np.diag(np.ones(n - 2), -1)) / h**2
    profile = 6.0 * eta * (1.0 - eta)  # u / U
    integrals = []
    for source in (-np.ones(n + 1), profile):  # -p' (unit), u/U (unit rho c_p G U)
        theta = np.zeros(n + 1)
        theta[1:-1] = np.linalg.solve(lap, source[1:-1])
        integrals.append(np.trapezoid(profile * theta, eta))
    assert integrals[0] == pytest.approx(APPENDIX_PRESSURE_WORK, rel=1e-5)
    assert -integrals[1] == pytest.approx(APPENDIX_TRANSPORT, rel=1e-5)


def test_linearized_gap_heats_are_leaks_past_the_gas(engine):
    on = steady(engine)
    off = steady(engine, elements=",".join(n for n in ELEMENT_NAMES
                                           if n not in ("shuttle", "appendix_gap")))
    gaps = gap_coefficients(engine)
    assert on.heat_shuttle == pytest.approx(gaps.shuttle_heat(on.displacer_amplitude), rel=1e-12)
    assert on.heat_appendix_gap > 0
    assert on.heat_in - off.heat_in == pytest.approx(on.heat_shuttle + on.heat_appendix_gap,
                                                     rel=1e-9)
    assert on.piston_amplitude == off.piston_amplitude  # the motion does not see them


def test_solvers_agree_at_small_stroke_and_off_is_the_engine_without_a_gap(engine, kinematic):
    m = machine(engine, "gas,gas_spring,bounce,adiabatic,shuttle,appendix_gap", "quadrature", 7)
    out = m.evaluate(X, 1.0, math.radians(60.0), 2 * math.pi * FREQ)
    on, off = kinematic[True].final, kinematic[False].final
    assert on.heat_shuttle_w == pytest.approx(out[O.Q_shu], rel=1e-6)
    assert on.heat_appendix_gap_w == pytest.approx(out[O.Q_app], rel=0.05)
    plain = simulate(load_engine("re1000"), NodalOptions(
        mode="kinematic", piston_amplitude=X, displacer_amplitude=X, phase=math.radians(60.0),
        frequency=FREQ, friction_scale=0.0, max_cycles=4, stop_at_steady=False,
        **SMALL_CELLS)).cycles[-1]
    for key in ("power_indicated_w", "heat_in_w", "energy_closure"):
        assert getattr(plain, key) == getattr(off, key)
    assert on.power_indicated_w == off.power_indicated_w  # the gas does not see them
    assert on.heat_in_w - off.heat_in_w == pytest.approx(on.heat_shuttle_w
                                                         + on.heat_appendix_gap_w, rel=1e-9)


def test_gap_needs_its_length_and_must_be_narrow():
    load_refused("re1000", {"displacer_gap.width": "0.3 mm"}, r"displacer_gap\.length")
    load_refused("re1000", {"displacer_gap.width": "8 mm", "displacer_gap.length": "64 mm"},
                 r"displacer_gap\.width.*needs a width below")

"""Closed-form Schmidt analysis against direct integration of the isothermal cycle."""

from __future__ import annotations

import math

import numpy as np
import pytest

from engine_files import RE1000_2019
from freepiston import load_engine
from freepiston.physics.gas import gas_properties
from freepiston.physics.schmidt import charge_mass, schmidt_cycle


def quadrature_cycle(engine, xp, xd, phase, n=4096):
    """Isothermal cycle by brute force: p = M R / sum(V_i/T_i), works by the trapezoid rule."""
    x = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
    yd, yp = xd * np.sin(x), xp * np.sin(x - phase)
    ve = engine.expansion_space.mid_stroke_volume + engine.displacer.area * yd
    vc = (engine.compression_space.mid_stroke_volume + engine.piston.area * yp
          - (engine.displacer.area - engine.displacer.rod_area) * yd)
    dead = (engine.heater.volume / engine.hot_temperature
            + engine.regenerator.volume / engine.regenerator_temperature
            + engine.cooler.volume / engine.cold_temperature)
    p = charge_mass(engine) * gas_properties("helium").gas_constant / (
        ve / engine.hot_temperature + vc / engine.cold_temperature + dead)
    dx = 2 * np.pi / n
    # exact derivatives of the sinusoids: the rectangle rule is spectrally accurate on a period
    dve = engine.displacer.area * xd * np.cos(x)
    dvc = (engine.piston.area * xp * np.cos(x - phase)
           - (engine.displacer.area - engine.displacer.rod_area) * xd * np.cos(x))
    return np.sum(p * dve) * dx, np.sum(p * dvc) * dx, p


@pytest.mark.parametrize(("xp", "xd", "phase_deg"), [(0.01, 0.01, 60), (0.005, 0.012, 95),
                                                      (0.015, 0.003, 30), (0.008, 0.008, -40)])
def test_closed_form_matches_quadrature(xp, xd, phase_deg):
    engine = load_engine(RE1000_2019)
    phase = math.radians(phase_deg)
    we, wc, p = quadrature_cycle(engine, xp, xd, phase)
    cycle = schmidt_cycle(engine, xp, xd, phase, 30.0)
    assert cycle.expansion_work == pytest.approx(we, rel=1e-9)
    assert cycle.compression_work == pytest.approx(wc, rel=1e-9)
    assert cycle.pressure_max == pytest.approx(p.max(), rel=1e-5)
    assert cycle.pressure_min == pytest.approx(p.min(), rel=1e-5)
    assert cycle.pressure_mean == pytest.approx(p.mean(), rel=1e-9)
    assert cycle.indicated_power == pytest.approx(30.0 * (we + wc), rel=1e-9)


def test_limits_of_the_schmidt_cycle():
    engine = load_engine(RE1000_2019)
    piston_only = schmidt_cycle(engine, 0.01, 0.0, 1.0, 30.0)
    work_scale = engine.gas.mean_pressure * engine.piston.area * 0.01  # ~ 180 J
    assert abs(piston_only.net_work) < 1e-12 * work_scale
    in_phase = schmidt_cycle(engine, 0.01, 0.01, 0.0, 30.0)
    leading = schmidt_cycle(engine, 0.01, 0.01, math.radians(90), 30.0)
    lagging = schmidt_cycle(engine, 0.01, 0.01, math.radians(-90), 30.0)
    assert leading.net_work > 0 > lagging.net_work
    assert abs(in_phase.net_work) < 0.01 * leading.net_work
    # heat engine: work in the hot space exceeds the net work by T_h/(T_h - T_k) (Carnot)
    carnot = 1 - engine.cold_temperature / engine.hot_temperature
    assert leading.net_work / leading.expansion_work == pytest.approx(carnot, rel=1e-12)

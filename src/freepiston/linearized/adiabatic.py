"""Reference ideal-adiabatic cycle (Urieli & Berchowitz) with sinusoidal motions.

Used to check the first-order mean temperatures of the kernel
(:func:`~freepiston.linearized.kernel.adiabatic_mean_temperatures`): adiabatic
expansion and compression spaces, isothermal heater, regenerator and cooler at
``T_h``, ``T_r`` (log mean), ``T_k``, uniform pressure, the gas crossing a space
boundary at the upstream temperature. States ``T_c``, ``T_e``; the pressure follows
from the charge, ``p = M R / sum V_i/T_i``. Plain NumPy: not on a hot path.
"""

from __future__ import annotations

import math

import numpy as np

from ..engine.model import Engine
from ..physics.gas import gas_properties
from ..physics.schmidt import charge_mass


def ideal_adiabatic_cycle(engine: Engine, piston_amplitude: float, displacer_amplitude: float,
                          phase: float, steps: int = 720, cycles: int = 60,
                          tol: float = 1e-10) -> dict[str, float]:
    """Periodic ideal-adiabatic cycle for ``y_d = Y_d sin t``, ``y_p = Y_p sin(t - phase)``.

    Returns the time-mean ``T_e``, ``T_c`` (K), the net work per cycle (J), the expansion
    work ``work_expansion`` (J; the heat taken in per cycle: the heater's gas crosses into
    the regenerator at ``T_h`` both ways, so ``Q_h = W_e``), and the number of cycles run.
    """
    gas = gas_properties(engine.gas.species)
    gam, mr = gas.gamma, charge_mass(engine) * gas.gas_constant
    th, tk = engine.hot_temperature, engine.cold_temperature
    tr = engine.regenerator_temperature
    ap, ad, ar = engine.piston.area, engine.displacer.area, engine.displacer.rod_area
    ve0, vc0 = engine.expansion_space.mid_stroke_volume, engine.compression_space.mid_stroke_volume
    s_dead = engine.heater.volume / th + engine.regenerator.volume / tr + engine.cooler.volume / tk

    def volumes(t):
        yd, yp = displacer_amplitude * math.sin(t), piston_amplitude * math.sin(t - phase)
        dyd, dyp = displacer_amplitude * math.cos(t), piston_amplitude * math.cos(t - phase)
        return (ve0 + ad * yd, vc0 + ap * yp - (ad - ar) * yd, ad * dyd, ap * dyp - (ad - ar) * dyd)

    def rhs(t, state):
        te, tc = state
        ve, vc, dve, dvc = volumes(t)
        p = mr / (ve / te + vc / tc + s_dead)
        # upstream temperatures from the sign of the flow out of each space (trial: own temp)
        tce, the = tc, te
        for _ in range(2):
            dp = -gam * p * (dvc / tce + dve / the) / (vc / tce + gam * s_dead + ve / the)
            dmc = (p * dvc + vc * dp / gam) / (gas.gas_constant * tce)
            dme = (p * dve + ve * dp / gam) / (gas.gas_constant * the)
            tce = tk if dmc > 0 else tc  # into c: gas from the cooler
            the = th if dme > 0 else te  # into e: gas from the heater
        mc, me = p * vc / (gas.gas_constant * tc), p * ve / (gas.gas_constant * te)
        dte = te * (dp / p + dve / ve - dme / me)
        return np.array([dte, tc * (dp / p + dvc / vc - dmc / mc)]), p

    h = 2 * math.pi / steps
    state = np.array([th, tk])
    n = 0
    for n in range(cycles):  # noqa: B007 (n is reported)
        start, t, sums, work, work_e = state.copy(), 0.0, np.zeros(2), 0.0, 0.0
        for _ in range(steps):
            k1, p = rhs(t, state)
            k2, _ = rhs(t + h / 2, state + h / 2 * k1)
            k3, _ = rhs(t + h / 2, state + h / 2 * k2)
            k4, _ = rhs(t + h, state + h * k3)
            sums += state
            _, _, dve, dvc = volumes(t)
            work += p * (dve + dvc) * h
            work_e += p * dve * h
            state = state + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
            t += h
        if np.max(np.abs(state - start)) < tol * th:
            break
    mean = sums / steps
    return {"T_e": float(mean[0]), "T_c": float(mean[1]), "work": float(work),
            "work_expansion": float(work_e), "cycles": n + 1}

"""Schmidt (ideal isothermal) analysis of the beta engine, in closed form.

Assumptions: expansion space and heater at ``T_h``, compression space and cooler
at ``T_k``, regenerator at the log-mean temperature, uniform pressure, ideal gas,
sinusoidal motions relative to the casing
``y_d = X_d sin(wt)``, ``y_p = X_p sin(wt - phi)`` (the displacer leads by ``phi``).

The reduced volume ``S = sum V_i/T_i`` is then ``S0 + c cos(wt - theta)`` and
``p = M R / S = (M R / S0) / (1 + delta cos(wt - theta))`` with ``delta = c/S0``.
For a space ``V = V0 + a sin x + b cos x``,

    W = oint p dV = (M R / S0) (a cos(theta) - b sin(theta)) K(delta),
    K(delta) = oint cos u / (1 + delta cos u) du = (2 pi/delta) (1 - 1/sqrt(1 - delta^2)).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..engine.model import Engine
from .gas import gas_properties


@dataclass(frozen=True)
class SchmidtResult:
    """Cycle of the Schmidt analysis (works in J per cycle, powers in W, pressures in Pa)."""

    expansion_work: float
    compression_work: float
    frequency: float
    pressure_min: float
    pressure_max: float
    pressure_mean: float

    @property
    def net_work(self) -> float:
        return self.expansion_work + self.compression_work

    @property
    def indicated_power(self) -> float:
        return self.net_work * self.frequency

    @property
    def pressure_amplitude(self) -> float:
        return 0.5 * (self.pressure_max - self.pressure_min)


def charge_mass(engine: Engine) -> float:
    """Working-gas mass that gives ``gas.mean_pressure`` at mid-stroke (ideal gas), kg."""
    r = gas_properties(engine.gas.species).gas_constant
    return engine.gas.mean_pressure * engine.reduced_volume() / r


def _k_integral(delta: float) -> float:
    if delta < 1e-6:  # series: -pi delta (1 + 3 delta^2 / 4)
        return -math.pi * delta * (1.0 + 0.75 * delta**2)
    return (2.0 * math.pi / delta) * (1.0 - 1.0 / math.sqrt(1.0 - delta**2))


def schmidt_cycle(engine: Engine, piston_amplitude: float, displacer_amplitude: float,
                  phase: float, frequency: float) -> SchmidtResult:
    """Closed-form Schmidt cycle at the given amplitudes (m), phase (rad) and frequency (Hz)."""
    ap, ad, ar = engine.piston.area, engine.displacer.area, engine.displacer.rod_area
    th, tk = engine.hot_temperature, engine.cold_temperature
    xp, xd = piston_amplitude, displacer_amplitude
    # expansion: V_e = V_e0 + ad xd sin x; compression: V_c = V_c0 + a_c sin x + b_c cos x
    a_e, b_e = ad * xd, 0.0
    a_c = ap * xp * math.cos(phase) - (ad - ar) * xd
    b_c = -ap * xp * math.sin(phase)
    s0 = engine.reduced_volume()
    s_sin = a_e / th + a_c / tk
    s_cos = b_e / th + b_c / tk
    c = math.hypot(s_sin, s_cos)
    theta = math.atan2(s_sin, s_cos)
    delta = c / s0
    if delta >= 1.0:
        raise ValueError(f"Schmidt analysis: volume swing too large (delta = {delta:.3f} >= 1)")
    mr = charge_mass(engine) * gas_properties(engine.gas.species).gas_constant
    scale = mr / s0 * _k_integral(delta)

    def work(a: float, b: float) -> float:
        return scale * (a * math.cos(theta) - b * math.sin(theta))

    return SchmidtResult(
        expansion_work=work(a_e, b_e),
        compression_work=work(a_c, b_c),
        frequency=frequency,
        pressure_min=mr / (s0 * (1.0 + delta)),
        pressure_max=mr / (s0 * (1.0 - delta)),
        pressure_mean=mr / (s0 * math.sqrt(1.0 - delta**2)),
    )

"""Losses of the annular gap around the displacer: shuttle heat transfer and appendix-gap
enthalpy pumping (docs/physics.md, "The displacer gap").

The gap of radial width ``g`` runs along the displacer's hot-to-cold length ``L``, whose
walls (displacer and cylinder) carry the same linear temperature profile from ``T_h`` to
``T_k``; ``D`` is the displacer diameter. Both losses carry heat from the hot end to the
cold end past the working gas, and both are written as an instantaneous rate whose cycle
mean is the closed form for sinusoidal motion:

* **shuttle** (Zimmerman and Longsworth's form): the displacer at ``x_d`` from mid-stroke
  faces cylinder wall that is ``(T_h - T_k) x_d / L`` warmer or cooler, conducts that
  across the gas film and carries it with itself:
  ``Q(t) = C x_d(t)^2``, ``C = pi k D (T_h - T_k) / (g L)``; for ``x_d = X sin wt`` the
  mean is ``pi k D s^2 (T_h - T_k) / (8 g L)`` with ``s = 2 X`` the stroke;
* **appendix gap**: the pressure swing pumps gas in and out of the gap, which exchanges
  heat with the walls on the way; in the narrow-gap limit (``g`` well below the thermal
  penetration depth) the enthalpy carried into the gap at its hot mouth is
  ``Q(t) = K p'(t)^2`` with
  ``K = pi D c_p g^3 L / (R T_lm k_h) [1/10 + (17/140)(c_p/R) ln(T_h/T_k)]``,
  ``T_lm`` the log-mean wall temperature and ``k_h`` the conductivity at ``T_h``
  (derived in docs/physics.md); for a sinusoidal pressure of amplitude ``p_a`` the mean
  is ``K w^2 p_a^2 / 2``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..engine.model import Engine
from .gas import gas_properties

APPENDIX_PRESSURE_WORK = 1.0 / 10.0  # profile integral of the compression-heat term
APPENDIX_TRANSPORT = 17.0 / 140.0  # profile integral of the transport along the gradient


@dataclass(frozen=True)
class GapCoefficients:
    """``shuttle`` C (W/m^2, ``Q = C x_d^2``) and ``appendix`` K (W s^2/Pa^2,
    ``Q = K p'^2``) of an engine's displacer gap; zero without one."""

    shuttle: float
    appendix: float

    def shuttle_heat(self, amplitude: float) -> float:
        """Mean shuttle heat (W) for a sinusoidal displacer motion of ``amplitude`` (m)."""
        return 0.5 * self.shuttle * amplitude**2

    def appendix_heat(self, pressure_amplitude: float, omega: float) -> float:
        """Mean appendix-gap heat (W) for a sinusoidal pressure of ``pressure_amplitude``."""
        return 0.5 * self.appendix * (omega * pressure_amplitude) ** 2


def gap_coefficients(engine: Engine) -> GapCoefficients:
    """Shuttle and appendix-gap coefficients of the engine (zero without ``[displacer_gap]``)."""
    gap = engine.displacer_gap
    if gap.width is None:
        return GapCoefficients(0.0, 0.0)
    gas = gas_properties(engine.gas.species)
    th, tk, p = engine.hot_temperature, engine.cold_temperature, engine.gas.mean_pressure
    d = math.sqrt(4.0 * engine.displacer.area / math.pi)
    g, length = gap.width, gap.length
    k_mean = float(gas.conductivity(0.5 * (th + tk), p))
    shuttle = math.pi * k_mean * d * (th - tk) / (g * length)
    r, cp = gas.gas_constant, gas.cp
    t_lm = (th - tk) / math.log(th / tk)
    k_hot = float(gas.conductivity(th, p))
    bracket = APPENDIX_PRESSURE_WORK + APPENDIX_TRANSPORT * cp / r * math.log(th / tk)
    appendix = math.pi * d * cp * g**3 * length / (r * t_lm * k_hot) * bracket
    return GapCoefficients(shuttle, appendix)

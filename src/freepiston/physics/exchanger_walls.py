"""The heater's and cooler's tube walls: the conductance from the source (sink) to the
gas-side wall (docs/physics.md, "Heater and cooler walls").

Heat reaches the gas of an exchanger of ``n`` tubes of inner radius ``r_i``, wall
thickness ``t`` (outer radius ``r_o = r_i + t``) and length ``L`` through, in series,

* an outside film ``h_ext`` on the tubes' outer surface ``A_o = 2 pi r_o L n`` (or a
  given outside conductance ``G_ext``), and
* radial conduction through the tube wall, ``ln(r_o/r_i) / (2 pi k L n)`` with the wall
  material's conductivity ``k`` at the source temperature,

so ``1/G = 1/(h_ext A_o) + ln(r_o/r_i)/(2 pi k L n)``. The gas-side film (the
correlations of the solvers) is in series with ``G``; the gas-side wall temperature is
``T_w = T_s - Q/G`` for the heat ``Q`` the exchanger passes to its gas (heater; the cooler
the other way, ``T_w = T_s + Q_out/G``).
"""

from __future__ import annotations

import math

from ..engine.model import ExchangerWall, HeatExchanger
from .laws import linear_conductivity


def wall_conductance(hx: HeatExchanger) -> float:
    """``G`` (W/K) from the source (sink) to the gas-side wall of ``hx``; ``inf`` where the
    file holds the gas-side wall at ``wall_temperature`` (no wall)."""
    wall = hx.wall
    if wall is None:
        return math.inf
    resistance = _outside_resistance(hx, wall) + _tube_wall_resistance(hx, wall)
    return math.inf if resistance == 0.0 else 1.0 / resistance


def _outer_radius(hx: HeatExchanger, wall: ExchangerWall) -> float:
    return 0.5 * hx.inner_diameter + (wall.thickness or 0.0)


def _outside_resistance(hx: HeatExchanger, wall: ExchangerWall) -> float:
    if wall.external_conductance is not None:
        return 1.0 / wall.external_conductance
    if wall.film_coefficient is None:
        return 0.0
    area = 2.0 * math.pi * _outer_radius(hx, wall) * hx.length * hx.tube_count
    return 1.0 / (wall.film_coefficient * area)


def _tube_wall_resistance(hx: HeatExchanger, wall: ExchangerWall) -> float:
    if wall.thickness is None:
        return 0.0
    mat = wall.material
    k = linear_conductivity(mat.conductivity, mat.conductivity_slope, hx.wall_temperature)
    ratio = _outer_radius(hx, wall) / (0.5 * hx.inner_diameter)
    return math.log(ratio) / (2.0 * math.pi * k * hx.length * hx.tube_count)

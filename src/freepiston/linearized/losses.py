"""Equivalent hysteresis damping of a gas spring or bounce space (``D_gs,H``, ``D_b,H``).

Seed 000 takes ``D_gs,H`` and ``D_b,H`` from a reference that is not available; the
engine file carries them (``hysteresis_damping``). This module gives the estimate used
to fill them: the thermal boundary-layer loss of a nearly adiabatic space with
isothermal walls (thin layer, ``delta = sqrt(2 alpha / w)`` small against the space).
The core temperature swings by ``T1 = T0 (gamma-1)/gamma p1/p0``; the layer at a wall
of area ``A_w`` dissipates ``k |T1|^2 A_w / (2 delta T0)`` on average, and a viscous
damper on the body does the same at

    D_H = k T0 (gamma-1)^2 (A/V0)^2 A_w / (delta w^2)      (p1/p0 = gamma A Y/V0).

It vanishes for an isothermal space (``gamma -> 1`` in the core swing) and falls as
``w^-3/2``.
"""

from __future__ import annotations

import math

from ..physics.gas import gas_properties


def hysteresis_damping(species: str, pressure: float, temperature: float, area: float,
                       mean_volume: float, wall_area: float, omega: float) -> float:
    """Equivalent viscous damping (N s/m) of the boundary-layer hysteresis loss.

    ``area``: face area working on the space (``A_r`` for the gas spring, ``A_p`` for
    the bounce space); ``wall_area``: wetted wall area of the space.
    """
    gas = gas_properties(species)
    k = float(gas.conductivity(temperature, pressure))
    rho = float(gas.density(pressure, temperature))
    alpha = k / (rho * gas.cp)
    delta = math.sqrt(2.0 * alpha / omega)
    return (k * temperature * (gas.gamma - 1.0) ** 2 * (area / mean_volume) ** 2 * wall_area
            / (delta * omega**2))

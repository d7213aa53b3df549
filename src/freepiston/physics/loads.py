"""Load laws on the power piston: dashpot/spring with exponents and the linear alternator.

Dashpot (seed 000 Eq. 18): ``F = -S y|y|^(nS-1) - D v|v|^(nD-1)``.

Linear alternator: a coil moving with the piston induces ``e = K v`` and carries
current ``i`` through its resistance ``R_c``, inductance ``L_c``, an optional series
tuning capacitor ``C`` (charge ``q``) and the load resistance ``R``:

    L_c di/dt + (R_c + R) i + q/C = K v,     dq/dt = i,     F = -K i.

At steady oscillation ``y = Y e^{i w t}`` the force is ``F = -Z_m(iw) y`` with the
mechanical impedance ``Z_m = K^2 iw / (R_c + R + iw L_c + 1/(iw C))``, so the
equivalent stiffness and damping are ``S = Re Z_m`` and ``D = Im Z_m / w``.
The power into the alternator is ``D w^2 Y^2/2``; of it the load resistance
receives the fraction ``R / (R_c + R)``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..engine.model import AlternatorLoad, DashpotLoad, Load
from .laws import alternator_impedance as alternator_law


def dashpot_force(load: DashpotLoad, y, v):
    """Force of a dashpot/spring load on the piston (N)."""
    y = np.asarray(y, dtype=float)
    v = np.asarray(v, dtype=float)
    spring = load.stiffness * y * np.abs(y) ** (load.stiffness_exponent - 1.0)
    damper = load.damping * v * np.abs(v) ** (load.damping_exponent - 1.0)
    return -spring - damper


def alternator_impedance(load: AlternatorLoad, omega):
    """Mechanical impedance ``Z_m(iw)`` of the alternator (N s/m, complex)."""
    inv_c = 0.0 if load.tuning_capacitance is None else 1.0 / load.tuning_capacitance
    return alternator_law(load.emf_constant, load.coil_resistance, load.resistance,
                          load.coil_inductance, inv_c, np.asarray(omega, dtype=float))


@dataclass(frozen=True)
class EquivalentLoad:
    """Linear stiffness (N/m) and damping (N s/m) a load presents at one frequency."""

    stiffness: float
    damping: float
    useful_fraction: float  # share of the absorbed power delivered to the load


def equivalent_load(load: Load, omega: float) -> EquivalentLoad:
    """Linear stiffness and damping coefficients ``S_ld``, ``D_ld`` at ``omega``.

    For a dashpot these are the coefficients of the file (the exponents are
    handled by the equivalent-linearization factors ``b_ld,S``, ``b_ld,D``).
    """
    if isinstance(load, DashpotLoad):
        return EquivalentLoad(load.stiffness, load.damping, 1.0)
    zm = complex(alternator_impedance(load, omega))
    fraction = load.resistance / (load.resistance + load.coil_resistance)
    return EquivalentLoad(zm.real, zm.imag / omega, fraction)


def alternator_power(load: AlternatorLoad, omega: float, amplitude: float) -> tuple[float, float]:
    """Mean power absorbed by the alternator and delivered to ``R`` at a piston amplitude."""
    eq = equivalent_load(load, omega)
    absorbed = 0.5 * eq.damping * (omega * amplitude) ** 2
    return absorbed, absorbed * eq.useful_fraction

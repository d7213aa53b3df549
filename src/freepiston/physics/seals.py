"""Clearance seals: laminar leakage (blow-by) and viscous drag of an annular gap.

A seal is an annulus of diameter ``D``, radial gap ``g << D`` and length ``L``
(``docs/physics.md``, "Clearance seals"). For the fully developed laminar flow between
the walls (plane Poiseuille flow, the annulus unrolled), the mass flow driven by a
pressure difference ``dp`` is

    m' = K rho dp / mu,    K = pi D g^3 (1 + 1.5 e^2) / (12 L)

(:func:`~freepiston.physics.laws.seal_mass_flow`, at the mean density of the two sides)
with ``e`` the eccentricity (the body's offset over the gap; 1.5 e^2 from integrating
``g(theta)^3`` around the eccentric annulus). ``K`` (m^3) is the seal's geometric
conductance. The wall sliding at speed ``v`` shears the gas (Couette flow): the drag
is ``-c v`` with

    c = mu pi D L / (g sqrt(1 - e^2)).

Both laws hold for ``Re = rho u g / mu`` well below the laminar limit of a gap (~1000)
and a seal long against its gap (entrance length ~ 0.01 Re g).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..engine.model import Engine
from .gas import gas_properties

ECCENTRIC_LEAKAGE = 1.5  # g^3 averaged around an eccentric annulus: 1 + 1.5 e^2


def annular_conductance(diameter: float, gap: float, length: float,
                        eccentricity: float = 0.0) -> float:
    """Geometric conductance ``K = pi D g^3 (1 + 1.5 e^2)/(12 L)`` (m^3) of a seal."""
    return (math.pi * diameter * gap**3 * (1.0 + ECCENTRIC_LEAKAGE * eccentricity**2)
            / (12.0 * length))


def couette_damping(viscosity: float, diameter: float, gap: float, length: float,
                    eccentricity: float = 0.0) -> float:
    """Viscous drag coefficient ``mu pi D L / (g sqrt(1 - e^2))`` (N s/m) of a seal."""
    return viscosity * math.pi * diameter * length / (gap * math.sqrt(1.0 - eccentricity**2))


@dataclass(frozen=True)
class SealPaths:
    """The seals of an engine: geometric conductances (m^3) and drags (N s/m).

    ``piston``: compression space - bounce space; ``rod``: compression space - gas spring
    (0 where the file gives no seal); ``body``: expansion space - compression space past
    the displacer body (:func:`body_seal_geometry`; its drag is not modelled). The drags
    are at the viscosity of the gas at the cold temperature (the seals sit at the cold end).
    """

    piston: float
    rod: float
    piston_drag: float
    rod_drag: float
    body: float = 0.0

    @property
    def present(self) -> bool:
        return self.piston > 0.0 or self.rod > 0.0


def _diameter(area: float) -> float:
    return math.sqrt(4.0 * area / math.pi)


def seal_paths(engine: Engine) -> SealPaths:
    """Conductances and drags of the engine's clearance seals (all zero without seals)."""
    s = engine.seals
    mu = float(gas_properties(engine.gas.species).viscosity(engine.cold_temperature))
    out = []
    for gap, length, area in ((s.piston_gap, s.piston_length, engine.piston.area),
                              (s.rod_gap, s.rod_length, engine.displacer.rod_area)):
        if gap is None:
            out.append((0.0, 0.0))
            continue
        d = _diameter(area)
        out.append((annular_conductance(d, gap, length, s.eccentricity),
                    couette_damping(mu, d, gap, length, s.eccentricity)))
    (kp, cp), (kr, cr) = out
    body = body_seal_geometry(engine)
    kb = 0.0 if body is None else annular_conductance(
        _diameter(engine.displacer.area), *body, s.eccentricity)
    return SealPaths(kp, kr, cp, cr, kb)


def body_seal_geometry(engine: Engine) -> tuple[float, float] | None:
    """``(gap, length)`` of the leak past the displacer body: the ``[seals]`` body seal, else
    the displacer gap's width over its length where no seal closes it (``sealed = false``),
    else None (sealed)."""
    s, g = engine.seals, engine.displacer_gap
    if s.body_gap is not None:
        return s.body_gap, s.body_length
    if g.width is not None and not g.sealed:
        return g.width, g.length
    return None

"""Static conduction from the hot end to the cold end: matrix, housing and walls.

The heat a solid of section ``A`` and length ``L`` conducts between ``T_h`` and ``T_k``
is ``Q = (A/L) int_{T_k}^{T_h} k dT``, which for the linear conductivity law of
:func:`~freepiston.physics.laws.linear_conductivity` is ``k(T_mean) A (T_h - T_k)/L``
(``docs/physics.md``, section 6). The paths, each a conductance ``G = k A / L``:

* **regenerator matrix**: ``A = F (1 - porosity) A_housing`` over the regenerator length:
  the solid fraction as parallel slabs (``F = 1``, an upper bound: contacts between
  screen layers or fibres lower it);
* **regenerator housing**: a tube of the housing diameter and the given wall thickness
  ``t``, ``A = pi (D + t) t``, bonded to the heater and cooler at its ends: a static leak
  past the gas, like the walls below (the screens touch it at points only);
* **cylinder and displacer walls**: tubes around and of the displacer, ``A = pi (D_d + t) t``
  and ``pi (D_d - t) t``, over ``conduction.wall_length``: a static leak past the gas.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..engine.model import Engine, MatrixMaterial
from .laws import linear_conductivity


def conductivity(material: MatrixMaterial, temperature: float) -> float:
    """Conductivity of a material at a temperature, W/(m K)."""
    return float(linear_conductivity(material.conductivity, material.conductivity_slope,
                                     temperature))


@dataclass(frozen=True)
class ConductionPaths:
    """Conductances ``k A / L`` (W/K) of the static paths at the engine's mean temperature.

    ``matrix_area`` and ``housing_area`` (m^2) conduct along the regenerator, ``walls`` is
    the cylinder and displacer walls together.
    """

    matrix: float
    housing: float
    cylinder: float
    displacer: float
    matrix_area: float
    housing_area: float

    @property
    def regenerator(self) -> float:
        """Matrix and housing, conducting along the regenerator."""
        return self.matrix + self.housing

    @property
    def walls(self) -> float:
        """Cylinder and displacer walls."""
        return self.cylinder + self.displacer

    @property
    def bypass(self) -> float:
        """Housing and walls: the solids bonded to the hot and cold ends, a leak past the gas
        (the matrix alone conducts along the matrix nodes of the nodal model)."""
        return self.housing + self.walls

    @property
    def total(self) -> float:
        return self.regenerator + self.walls


def housing_section(engine: Engine) -> float:
    """Conducting section of the regenerator housing wall, m^2 (0 without a thickness)."""
    t = engine.conduction.housing_wall_thickness
    if t is None:
        return 0.0
    diameter = math.sqrt(4.0 * engine.regenerator.housing_area / math.pi)
    return math.pi * (diameter + t) * t


def conduction_paths(engine: Engine) -> ConductionPaths:
    """The static conduction paths of an engine (all zero where the file gives none)."""
    c, regen = engine.conduction, engine.regenerator
    t_mean = 0.5 * (engine.hot_temperature + engine.cold_temperature)
    matrix_area = c.matrix_factor * (1.0 - regen.porosity) * regen.housing_area
    housing_area = housing_section(engine)
    matrix = conductivity(regen.material, t_mean) * matrix_area / regen.length
    housing = (conductivity(c.housing_material, t_mean) * housing_area / regen.length
               if housing_area > 0.0 else 0.0)
    d = math.sqrt(4.0 * engine.displacer.area / math.pi)
    walls = []
    for t, sign in ((c.cylinder_wall_thickness, 1.0), (c.displacer_wall_thickness, -1.0)):
        walls.append(0.0 if t is None else
                     conductivity(c.wall_material, t_mean) * math.pi * (d + sign * t) * t
                     / c.wall_length)
    return ConductionPaths(matrix, housing, walls[0], walls[1], matrix_area, housing_area)


def kirchhoff_profile(material: MatrixMaterial, t_hot: float, t_cold: float,
                      x: np.ndarray) -> np.ndarray:
    """Steady temperatures at positions ``x`` (0 hot, 1 cold) of a rod of ``material``.

    ``theta(T) = int_300^T k dT = k_300 (T - 300) + slope (T - 300)^2 / 2`` is linear in
    ``x``; inverted for ``T`` (the root that continues ``k_300 (T - 300)`` as slope -> 0).
    """
    k0, b = material.conductivity, material.conductivity_slope

    def theta(t):
        return k0 * (t - 300.0) + 0.5 * b * (t - 300.0) ** 2

    target = theta(t_hot) + (theta(t_cold) - theta(t_hot)) * np.asarray(x, dtype=float)
    if b == 0.0:
        return 300.0 + target / k0
    return 300.0 + 2.0 * target / (k0 + np.sqrt(k0 * k0 + 2.0 * b * target))

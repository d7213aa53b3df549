"""Ideal-gas properties of the working gases, with optional real-gas corrections.

Transport properties (SI):

* helium: Petersen (1970), *The properties of helium: density, specific heats,
  viscosity and thermal conductivity at pressures from 1 to 100 bar and from room
  temperature to about 1800 K*, Risoe report 224:
  ``mu = 3.674e-7 T^0.7`` Pa s and ``k = 2.682e-3 (1 + 1.123e-3 p_bar)
  T^(0.71 (1 - 2e-4 p_bar))`` W/(m K).
* hydrogen, nitrogen, air: Sutherland's law with the constants of White (2006),
  *Viscous Fluid Flow*, 3rd ed., Table 1-2, ``mu = mu0 (T/T0)^1.5 (T0+S)/(T+S)``;
  conductivity from a constant Prandtl number, ``k = mu c_p / Pr``.

Specific heats are constant (ideal gas, fixed ``gamma``). The real-gas option
uses CoolProp (imported lazily, optional) for the compressibility factor.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from ..errors import FreepistonError

UNIVERSAL_GAS_CONSTANT = 8.314462618  # J/(mol K)


@dataclass(frozen=True)
class GasProperties:
    """Constant thermodynamic data of one ideal gas and its transport laws."""

    name: str
    molar_mass: float  # kg/mol
    gamma: float
    prandtl: float
    sutherland_mu0: float | None = None
    sutherland_t0: float | None = None
    sutherland_s: float | None = None
    coolprop_name: str = ""

    @property
    def gas_constant(self) -> float:
        """Specific gas constant R, J/(kg K)."""
        return UNIVERSAL_GAS_CONSTANT / self.molar_mass

    @property
    def cp(self) -> float:
        return self.gamma * self.gas_constant / (self.gamma - 1.0)

    @property
    def cv(self) -> float:
        return self.gas_constant / (self.gamma - 1.0)

    def viscosity(self, temperature):
        """Dynamic viscosity, Pa s."""
        t = np.asarray(temperature, dtype=float)
        if self.name == "helium":
            return 3.674e-7 * t**0.7
        mu0, t0, s = self.sutherland_mu0, self.sutherland_t0, self.sutherland_s
        return mu0 * (t / t0) ** 1.5 * (t0 + s) / (t + s)

    def conductivity(self, temperature, pressure=0.0):
        """Thermal conductivity, W/(m K)."""
        t = np.asarray(temperature, dtype=float)
        if self.name == "helium":
            p_bar = np.asarray(pressure, dtype=float) / 1e5
            return 2.682e-3 * (1.0 + 1.123e-3 * p_bar) * t ** (0.71 * (1.0 - 2e-4 * p_bar))
        return self.viscosity(t) * self.cp / self.prandtl

    def density(self, pressure, temperature):
        """Ideal-gas density, kg/m^3."""
        return np.asarray(pressure, dtype=float) / (self.gas_constant * np.asarray(temperature))


GASES: dict[str, GasProperties] = {
    "helium": GasProperties("helium", 4.002602e-3, 5.0 / 3.0, 0.67, coolprop_name="Helium"),
    "hydrogen": GasProperties(
        "hydrogen", 2.01588e-3, 1.405, 0.69, 8.411e-6, 273.0, 97.0, coolprop_name="Hydrogen"
    ),
    "nitrogen": GasProperties(
        "nitrogen", 28.0134e-3, 1.400, 0.71, 1.663e-5, 273.0, 107.0, coolprop_name="Nitrogen"
    ),
    "air": GasProperties(
        "air", 28.9647e-3, 1.400, 0.71, 1.716e-5, 273.0, 111.0, coolprop_name="Air"
    ),
}


def gas_properties(species: str) -> GasProperties:
    """Properties of a working gas by name (``helium``, ``hydrogen``, ``nitrogen``, ``air``)."""
    try:
        return GASES[species]
    except KeyError:
        raise ValueError(f"unknown gas {species!r}; allowed: {', '.join(GASES)}") from None


class RealGasUnavailableError(FreepistonError):
    """Raised when the real-gas option is asked for and CoolProp is not installed."""


@lru_cache(maxsize=8)
def _coolprop_state(fluid: str):
    try:
        import CoolProp.CoolProp as cp  # noqa: N813  (lazy: 3 s import)
    except ImportError as exc:  # pragma: no cover - depends on the machine
        raise RealGasUnavailableError(
            "gas.real_gas = true needs CoolProp: pip install 'freepiston[realgas]'"
        ) from exc
    return cp.AbstractState("HEOS", fluid)


def _real_state(species: str, pressure: float, temperature: float):
    state = _coolprop_state(gas_properties(species).coolprop_name)
    import CoolProp.CoolProp as cp  # noqa: N813

    state.update(cp.PT_INPUTS, pressure, temperature)
    return state


def compressibility(species: str, pressure: float, temperature: float) -> float:
    """Real-gas compressibility factor ``Z = p / (rho R T)`` (CoolProp, HEOS)."""
    return float(_real_state(species, pressure, temperature).compressibility_factor())


def real_density(species: str, pressure: float, temperature: float) -> float:
    """Real-gas density, kg/m^3 (CoolProp, HEOS)."""
    return float(_real_state(species, pressure, temperature).rhomass())


def real_enthalpy_change(species: str, pressure: float, t_from: float, t_to: float) -> float:
    """Real-gas specific enthalpy rise at constant pressure from ``t_from`` to ``t_to``, J/kg."""
    return float(_real_state(species, pressure, t_to).hmass()
                 - _real_state(species, pressure, t_from).hmass())

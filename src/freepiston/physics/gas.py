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

The laws themselves are :mod:`freepiston.physics.laws` (compiled by the nodal kernels
from the same source); each gas carries its coefficients as data. Specific heats are
constant (ideal gas, fixed ``gamma``). The real-gas option
uses CoolProp (imported lazily, optional) for the compressibility factor.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from ..errors import FreepistonError
from . import laws

UNIVERSAL_GAS_CONSTANT = 8.314462618  # J/(mol K)


@dataclass(frozen=True)
class ViscosityLaw:
    """Coefficients of a viscosity law of :func:`freepiston.physics.laws.viscosity`."""

    kind: int  # laws.VISCOSITY_POWER or laws.VISCOSITY_SUTHERLAND
    a: float  # Pa s (power law: Pa s K^-b)
    b: float = 0.0  # power-law exponent
    t0: float = 0.0  # Sutherland reference temperature, K
    s: float = 0.0  # Sutherland constant, K

    @property
    def coefficients(self) -> tuple[int, float, float, float, float]:
        return self.kind, self.a, self.b, self.t0, self.s


@dataclass(frozen=True)
class ConductivityLaw:
    """Coefficients of a conductivity law of :func:`freepiston.physics.laws.conductivity`."""

    kind: int  # laws.CONDUCTIVITY_PETERSEN or laws.CONDUCTIVITY_PRANDTL
    k0: float = 0.0  # W/(m K^e)
    kp: float = 0.0  # 1/bar
    exponent: float = 0.0
    exponent_pressure: float = 0.0  # 1/bar

    @property
    def coefficients(self) -> tuple[int, float, float, float, float]:
        return self.kind, self.k0, self.kp, self.exponent, self.exponent_pressure


@dataclass(frozen=True)
class GasProperties:
    """Constant thermodynamic data of one ideal gas and its transport laws."""

    name: str
    molar_mass: float  # kg/mol
    gamma: float
    prandtl: float
    viscosity_law: ViscosityLaw
    conductivity_law: ConductivityLaw = ConductivityLaw(laws.CONDUCTIVITY_PRANDTL)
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
        return laws.viscosity(t, np.log(t), *self.viscosity_law.coefficients)

    def conductivity(self, temperature, pressure=0.0):
        """Thermal conductivity, W/(m K)."""
        t = np.asarray(temperature, dtype=float)
        log_t = np.log(t)
        mu = laws.viscosity(t, log_t, *self.viscosity_law.coefficients)
        return laws.conductivity(log_t, np.asarray(pressure, dtype=float), mu,
                                 *self.conductivity_law.coefficients, self.cp, self.prandtl)

    def density(self, pressure, temperature):
        """Ideal-gas density, kg/m^3."""
        return np.asarray(pressure, dtype=float) / (self.gas_constant * np.asarray(temperature))


def _sutherland(mu0: float, t0: float, s: float) -> ViscosityLaw:
    return ViscosityLaw(laws.VISCOSITY_SUTHERLAND, mu0, t0=t0, s=s)


GASES: dict[str, GasProperties] = {
    "helium": GasProperties(
        "helium", 4.002602e-3, 5.0 / 3.0, 0.67,
        ViscosityLaw(laws.VISCOSITY_POWER, 3.674e-7, 0.7),
        ConductivityLaw(laws.CONDUCTIVITY_PETERSEN, 2.682e-3, 1.123e-3, 0.71, 2e-4),
        coolprop_name="Helium",
    ),
    "hydrogen": GasProperties("hydrogen", 2.01588e-3, 1.405, 0.69,
                              _sutherland(8.411e-6, 273.0, 97.0), coolprop_name="Hydrogen"),
    "nitrogen": GasProperties("nitrogen", 28.0134e-3, 1.400, 0.71,
                              _sutherland(1.663e-5, 273.0, 107.0), coolprop_name="Nitrogen"),
    "air": GasProperties("air", 28.9647e-3, 1.400, 0.71,
                         _sutherland(1.716e-5, 273.0, 111.0), coolprop_name="Air"),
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

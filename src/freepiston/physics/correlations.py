"""Friction and heat-transfer correlations of heat-exchanger tubes and matrices.

One implementation serves both solvers: the nodal model evaluates them with the
local state of each cell, the linearized model lumps them into ``Psi_lm`` and
``Psi_tr`` (seed 000 Eq. 9).

Friction is a two-term Darcy law, ``f = C_lam/Re + C_tr``, with ``Re = rho |u| d_h/mu``
and ``u`` the mean velocity in the free-flow area, so that the pressure drop of a
passage of length ``L`` is

    dp = f (L/d_h) rho u|u| / 2 = psi_lm Q + psi_tr Q|Q|,
    psi_lm = C_lam mu L / (2 d_h^2 A),   psi_tr = C_tr rho L / (2 d_h A^2)

for the volume flow ``Q = u A``. Constants:

* tubes: ``C_lam = 64`` (Hagen-Poiseuille) and ``C_tr`` = the exchanger's
  ``turbulent_friction_factor`` (default 0.03, the Blasius factor of a smooth tube
  near Re = 1e4 to 3e4, where Stirling heaters and coolers run);
* woven screens: Tanaka, Yamashita & Chisaka (1990), JSME Int. J. II 33(2),
  oscillating flow in Stirling regenerators: ``f = 175/Re + 1.60``;
* random fibres: Gedeon & Wood (1996), NASA CR-198442,
  ``f = 192/Re + 4.53 Re^-0.067``, here with the second term frozen at Re = 100
  (``C_tr = 3.31``).

Heat transfer, ``h = Nu k / d_h``:

* tubes: ``Nu = max(3.66, 0.023 Re^0.8 Pr^0.4)`` (laminar fully developed,
  Dittus-Boelter turbulent);
* woven screens: Gedeon & Wood (1996), ``Nu = (1 + 0.99 (Re Pr)^0.66) phi^1.79``;
* random fibres: Gedeon & Wood (1996), ``Nu = (1 + 1.16 (Re Pr)^0.66) phi^2.61``.

The scalar laws themselves live in :mod:`freepiston.physics.laws`, where the nodal and
linearized kernels compile them from the same source.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..engine.model import Engine, HeatExchanger, Regenerator
from .gas import gas_properties
from .laws import matrix_nusselt, referred_pressure_drop, tube_nusselt

MATRIX_FRICTION = {"woven_screen": (175.0, 1.60), "random_fiber": (192.0, 3.31)}
MATRIX_NUSSELT = {"woven_screen": (0.99, 1.79), "random_fiber": (1.16, 2.61)}
TUBE = 0
WOVEN_SCREEN = 1
RANDOM_FIBER = 2
KIND_CODE = {"tubes": TUBE, "woven_screen": WOVEN_SCREEN, "random_fiber": RANDOM_FIBER}


@dataclass(frozen=True)
class Passage:
    """A flow passage (heater, regenerator or cooler) as the correlations see it."""

    name: str
    kind: str  # "tubes", "woven_screen" or "random_fiber"
    free_flow_area: float
    hydraulic_diameter: float
    length: float
    wetted_area: float
    porosity: float
    c_lam: float
    c_tr: float

    @property
    def volume(self) -> float:
        return self.free_flow_area * self.length

    def nusselt(self, reynolds: float, prandtl: float) -> float:
        if self.kind == "tubes":
            return tube_nusselt(reynolds, prandtl)
        a, b = MATRIX_NUSSELT[self.kind]
        return matrix_nusselt(reynolds, prandtl, self.porosity, a, b)

    @property
    def inertance(self) -> float:
        """``l/A`` (1/m): the pressure difference per unit rate of change of the mass flow
        that accelerates the gas through the passage (seed 001 Eq. 35)."""
        return self.length / self.free_flow_area

    def pressure_drop_coefficients(self, viscosity: float, density: float) -> tuple[float, float]:
        """``(psi_lm, psi_tr)`` of ``dp = psi_lm Q + psi_tr Q|Q|`` for this passage's flow Q."""
        a, d, length = self.free_flow_area, self.hydraulic_diameter, self.length
        psi_lm = self.c_lam * viscosity * length / (2.0 * d**2 * a)
        psi_tr = self.c_tr * density * length / (2.0 * d * a**2)
        return psi_lm, psi_tr


def exchanger_passage(name: str, hx: HeatExchanger) -> Passage:
    return Passage(
        name, "tubes", hx.free_flow_area, hx.hydraulic_diameter, hx.length,
        hx.wetted_area, 1.0, 64.0, hx.turbulent_friction_factor,
    )


def regenerator_passage(regen: Regenerator) -> Passage:
    c_lam, c_tr = MATRIX_FRICTION[regen.matrix]
    return Passage(
        "regenerator", regen.matrix, regen.free_flow_area, regen.hydraulic_diameter,
        regen.length, regen.wetted_area, regen.porosity, c_lam, c_tr,
    )


def engine_passages(engine: Engine) -> tuple[Passage, Passage, Passage]:
    """Heater, regenerator and cooler of an engine, in flow order hot to cold."""
    return (
        exchanger_passage("heater", engine.heater),
        regenerator_passage(engine.regenerator),
        exchanger_passage("cooler", engine.cooler),
    )


def passage_temperatures(engine: Engine) -> tuple[float, float, float]:
    """Nominal gas temperatures of heater, regenerator (log mean) and cooler."""
    return engine.hot_temperature, engine.regenerator_temperature, engine.cold_temperature


def lumped_pressure_drop(engine: Engine) -> dict[str, tuple[float, float]]:
    """Per-passage ``(psi_lm, psi_tr)`` referred to the working-gas flow ``V_w``.

    ``V_w`` (seed 000 Eq. 10) is the mean of the compression- and expansion-side
    volume flows, i.e. the volume flow at ``T_ref = (T_h + T_k)/2``. With the
    mass flow the same along the circuit, a passage at temperature ``T`` carries
    ``Q = V_w T / T_ref``, so its coefficients scale by ``T/T_ref`` and
    ``(T/T_ref)^2``. Properties at mean pressure and the passage temperature.
    """
    gas = gas_properties(engine.gas.species)
    t_ref = 0.5 * (engine.hot_temperature + engine.cold_temperature)
    out = {}
    for passage, t in zip(engine_passages(engine), passage_temperatures(engine), strict=True):
        mu = float(gas.viscosity(t))
        rho = float(gas.density(engine.gas.mean_pressure, t))
        out[passage.name] = referred_pressure_drop(*passage.pressure_drop_coefficients(mu, rho),
                                                   t, t_ref)
    return out


def lumped_inertance(engine: Engine) -> float:
    """Gas inertance of the heater-regenerator-cooler circuit referred to ``V_w``, Pa s^2/m^3.

    With one mass flow ``m'`` along the circuit, accelerating the gas of a passage takes
    ``dp = (l/A) dm'/dt``; with ``V_w = m'/rho_ref`` (the volume flow at ``T_ref``, as in
    :func:`lumped_pressure_drop`) the circuit needs ``dp = I_w dV_w/dt``,
    ``I_w = rho(p_m, T_ref) sum l/A``. The working spaces add none (their gas is not
    channelled), as in the nodal model's flows.
    """
    gas = gas_properties(engine.gas.species)
    t_ref = 0.5 * (engine.hot_temperature + engine.cold_temperature)
    rho_ref = float(gas.density(engine.gas.mean_pressure, t_ref))
    return rho_ref * sum(p.inertance for p in engine_passages(engine))


def pressure_drop_coefficients(engine: Engine) -> tuple[float, float]:
    """Total ``(Psi_lm, Psi_tr)`` of seed 000 Eq. (9), from the file or the geometry.

    A value given in ``[pressure_drop]`` takes precedence over the geometry.
    """
    per = lumped_pressure_drop(engine)
    psi_lm = sum(v[0] for v in per.values())
    psi_tr = sum(v[1] for v in per.values())
    given = engine.pressure_drop
    return (
        given.laminar if given.laminar is not None else psi_lm,
        given.turbulent if given.turbulent is not None else psi_tr,
    )


def reynolds(density: float, speed: float, hydraulic_diameter: float, viscosity: float) -> float:
    return density * abs(speed) * hydraulic_diameter / viscosity


def heat_transfer_coefficient(passage: Passage, reynolds_number: float, prandtl: float,
                              conductivity: float) -> float:
    """Film coefficient ``h = Nu k / d_h``, W/(m^2 K)."""
    return passage.nusselt(reynolds_number, prandtl) * conductivity / passage.hydraulic_diameter

"""The scalar laws both solvers share, each written once.

Every function here uses arithmetic, NumPy ufuncs and this module's constants only (no
call of another function: Numba compiles each one alone), so one definition serves
three callers unchanged: Python floats, NumPy arrays (the linearized model, reports,
the NumPy transcription of the nodal equations) and the Numba kernels, which compile
it (``njit(...)(laws.f)``). A law's data (the coefficients of a gas, a passage or a
load) are arguments; which gas has which coefficients is data on
:class:`~freepiston.physics.gas.GasProperties`.

Transport laws (``docs/physics.md``, section 1):

* viscosity, kind :data:`VISCOSITY_POWER`: ``mu = a T^b`` (Petersen's helium law),
  written ``a exp(b ln T)`` so that a caller holding ``ln T`` shares it with the
  conductivity; kind :data:`VISCOSITY_SUTHERLAND`:
  ``mu = mu0 (T/T0)^1.5 (T0 + S)/(T + S)``;
* conductivity, kind :data:`CONDUCTIVITY_PETERSEN`:
  ``k = k0 (1 + kp p_bar) T^(e (1 - eq p_bar))``; kind :data:`CONDUCTIVITY_PRANDTL`:
  ``k = mu c_p / Pr``.

Heat transfer and friction (``docs/physics.md``, section 2): the tube Nusselt number
``max(3.66, 0.023 Re^0.8 Pr^0.4)`` with its laminar kink, the Gedeon-Wood matrix
Nusselt number and the two-term Darcy friction factor. Gas laws: the cell pressure
``p = rho R T (1 + b rho)`` and the polytropic spring ``p = p0 (V0/V)^n``. Wall heat
transfer of a gas space (``docs/physics.md``, "Wall heat transfer in the gas spaces"):
Kornhauser and Smith's complex Nusselt number and the heat flow it gives, with its
``dT/dt`` term solved algebraically. Loads: the alternator's mechanical impedance and the
turbulent dissipation of seed 000.
"""

from __future__ import annotations

import math

import numpy as np

VISCOSITY_POWER = 0
VISCOSITY_SUTHERLAND = 1
CONDUCTIVITY_PETERSEN = 0
CONDUCTIVITY_PRANDTL = 1

TUBE_LAMINAR_NUSSELT = 3.66  # fully developed laminar flow, constant wall temperature
DITTUS_BOELTER = 0.023


# --- transport ----------------------------------------------------------------------
def viscosity(temperature, log_t, kind, a, b, t0, s):
    """Dynamic viscosity, Pa s, at ``temperature`` (K) with ``log_t = ln(temperature)``.

    ``kind`` :data:`VISCOSITY_POWER`: ``a T^b``; :data:`VISCOSITY_SUTHERLAND`:
    ``a (T/t0)^1.5 (t0 + s)/(T + s)`` (``b`` unused).
    """
    if kind == VISCOSITY_POWER:
        return a * np.exp(b * log_t)
    return a * (temperature / t0) ** 1.5 * (t0 + s) / (temperature + s)


def conductivity(log_t, pressure, mu, kind, k0, kp, exponent, exponent_pressure, cp, prandtl):
    """Thermal conductivity, W/(m K), at ``ln T``, pressure (Pa) and viscosity ``mu``.

    ``kind`` :data:`CONDUCTIVITY_PETERSEN`:
    ``k0 (1 + kp p_bar) T^(exponent (1 - exponent_pressure p_bar))``;
    :data:`CONDUCTIVITY_PRANDTL`: ``mu cp / prandtl``.
    """
    if kind == CONDUCTIVITY_PETERSEN:
        p_bar = pressure * 1e-5
        return (k0 * (1.0 + kp * p_bar)
                * np.exp(exponent * (1.0 - exponent_pressure * p_bar) * log_t))
    return mu * cp / prandtl


# --- heat transfer and friction ----------------------------------------------------
def dittus_boelter_prandtl_factor(prandtl):
    """``Pr^0.4``, the Prandtl factor of Dittus-Boelter (hoisted by callers per gas)."""
    return prandtl**0.4


def tube_nusselt_factored(reynolds, prandtl_factor):
    """Tube Nusselt number ``max(3.66, 0.023 Re^0.8 F)`` with ``F = Pr^0.4`` given."""
    return np.maximum(TUBE_LAMINAR_NUSSELT, DITTUS_BOELTER * reynolds**0.8 * prandtl_factor)


def tube_nusselt(reynolds, prandtl):
    """Nusselt number in a tube: laminar 3.66 or Dittus-Boelter, whichever is larger."""
    return np.maximum(TUBE_LAMINAR_NUSSELT, DITTUS_BOELTER * reynolds**0.8 * prandtl**0.4)


def tube_laminar_reynolds(prandtl):
    """The kink of :func:`tube_nusselt`: the Reynolds number where Dittus-Boelter meets 3.66."""
    return (TUBE_LAMINAR_NUSSELT / (DITTUS_BOELTER * prandtl**0.4)) ** 1.25


def matrix_nusselt(reynolds, prandtl, porosity, a, b):
    """Gedeon-Wood matrix Nusselt number ``(1 + a (Re Pr)^0.66) phi^b``."""
    return (1.0 + a * (reynolds * prandtl) ** 0.66) * porosity**b


def friction_factor(reynolds, c_lam, c_tr):
    """Darcy friction factor of the two-term law ``C_lam/Re + C_tr`` (``Re`` floored)."""
    return c_lam / np.maximum(reynolds, 1e-12) + c_tr


def referred_pressure_drop(psi_lm, psi_tr, temperature, reference_temperature):
    """``(psi_lm, psi_tr)`` of a passage at gas temperature ``T``, referred from its own volume
    flow ``Q`` to the circuit's ``V = Q T_ref/T`` (one mass flow along the circuit, seed 000
    Eq. 10): ``(psi_lm T/T_ref, psi_tr (T/T_ref)^2)``."""
    scale = temperature / reference_temperature
    return psi_lm * scale, psi_tr * scale * scale


# --- gas laws -------------------------------------------------------------------------
def cell_pressure(density, gas_constant, temperature, covolume):
    """Pressure of a gas cell, ``rho R T (1 + b rho)`` (``b`` = 0: ideal gas)."""
    return density * gas_constant * temperature * (1.0 + covolume * density)


def polytropic_pressure(p0, v0, volume, exponent):
    """Pressure of a sealed polytropic spring, ``p0 (V0/V)^n``."""
    return p0 * (v0 / volume) ** exponent


# --- wall heat transfer of a gas space ----------------------------------------------------
# Kornhauser and Smith (1994): Nu_r = Nu_i = 0.56 Pe_w^0.69, Pe_w = w D_h^2 / (4 alpha)
OSCILLATING_NUSSELT_COEFFICIENT = 0.56
OSCILLATING_NUSSELT_EXPONENT = 0.69


def oscillating_film(conductivity, density, cp, omega, wall_area, hydraulic_diameter,
                     coefficient, exponent):
    """``k A_w Nu_r / D_h`` (W/K) of a gas space's wall at angular frequency ``omega``:
    ``Nu_r = c Pe_w^e`` with ``Pe_w = omega D_h^2 rho c_p / (4 k)``. The lag term of the
    complex Nusselt number, ``k A_w Nu_i / (D_h omega)``, is this over ``omega``
    (``Nu_i = Nu_r``)."""
    pe = omega * hydraulic_diameter * hydraulic_diameter * density * cp / (4.0 * conductivity)
    return coefficient * pe**exponent * conductivity * wall_area / hydraulic_diameter


def lagged_wall_heat(film, lag, wall_temperature, temperature, heat_capacity, rate_adiabatic):
    """Heat flow (W) from the wall into the gas, ``Q = film (T_w - T) - lag dT/dt``, with the
    gas's own ``C dT/dt = rate_adiabatic + Q`` (``C`` its heat capacity ``m c_v``,
    ``rate_adiabatic`` the rest of its energy balance) solved for ``Q``:
    ``Q = (film (T_w - T) - lag rate_adiabatic / C) / (1 + lag / C)``."""
    return ((film * (wall_temperature - temperature) - lag * rate_adiabatic / heat_capacity)
            / (1.0 + lag / heat_capacity))


def complex_index(gamma, epsilon):
    """``n* = 1 + (gamma - 1)/(1 - i eps)``: the complex polytropic index of a closed gas
    space whose wall exchanges heat with it (``eps``: the wall's heat capacity rate against
    the gas's compression work, :mod:`freepiston.physics.walls`); ``gamma`` at ``eps = 0``,
    1 (isothermal) as ``eps`` grows."""
    return 1.0 + (gamma - 1.0) / (1.0 - 1j * epsilon)


def series_conductance(film, wall):
    """A film conductance ``film`` (W/K) in series with a wall's ``wall``:
    ``film wall / (film + wall)``; ``film`` itself where either is zero (no wall given, or
    no film to be in series with)."""
    if wall <= 0.0 or film <= 0.0:
        return film
    return film * wall / (film + wall)


def linear_conductivity(k_300, slope, temperature):
    """Conductivity of a solid, ``k(T) = k_300 + slope (T - 300 K)``, W/(m K).

    Over a segment from ``T1`` to ``T2`` the conducted heat is ``(A/L) int k dT``; for this
    linear law that is ``k`` at the mean temperature ``(T1 + T2)/2`` times ``T1 - T2``.
    """
    return k_300 + slope * (temperature - 300.0)


def seal_mass_flow(conductance, density_a, density_b, viscosity, pressure_difference):
    """Laminar mass flow (kg/s) through a clearance seal of geometric conductance ``K`` (m^3)
    from side ``a`` to side ``b``: ``K rho dp / mu`` at the mean density of the two sides,
    which for an ideal gas at one temperature is the isothermal compressible gap flow
    ``K (p_a^2 - p_b^2)/(2 R T mu)`` exactly (docs/physics.md, "Clearance seals")."""
    return conductance * 0.5 * (density_a + density_b) * pressure_difference / viscosity


def log_mean(a: float, b: float) -> float:
    """Logarithmic mean of two positive numbers (their value if equal)."""
    return a if abs(a - b) < 1e-12 * a else (a - b) / math.log(a / b)


# --- loads ----------------------------------------------------------------------------
def alternator_impedance(emf_constant, coil_resistance, load_resistance, coil_inductance,
                         inverse_capacitance, omega):
    """Mechanical impedance ``Z_m = K^2 iw / (R_c + R + iw L_c + 1/(iw C))``, N s/m (complex).

    ``inverse_capacitance`` = 0 means no tuning capacitor.
    """
    z = (coil_resistance + load_resistance) + 1j * (omega * coil_inductance
                                                    - inverse_capacitance / omega)
    return emf_constant**2 * 1j * omega / z


def turbulent_dissipation(psi_tr, volume_flow_amplitude):
    """Cycle-mean power of ``Psi_tr V|V|`` at ``V = V_max sin wt``: ``Psi_tr 4/(3 pi) V_max^3``.

    The same as ``b_wD Psi_tr V_max^2 / 2`` with seed 000's ``b_wD = 8/(3 pi) V_max``.
    """
    return psi_tr * 4.0 / (3.0 * math.pi) * volume_flow_amplitude**3

"""Result objects of the linearized solver; ``to_dict`` gives the CLI's JSON keys (those
of :data:`freepiston.results.RESULT_KEYS` shared by every solver, and more)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..values import json_safe


@dataclass
class LinearizedResult:
    """Periodic steady state (or why there is none) of the linearized machine.

    Absolute motions (seed Eqs. 25-26, amplitudes not strokes): ``x_p = X_p sin(wt - phi)``,
    ``x_d = r X_p sin(wt)``. Relative to the casing (Eqs. 33-34):
    ``y_d = Y_d sin(wt')``, ``y_p = Y_p sin(wt' - theta)``; the JSON amplitudes,
    stroke ratio and phase are the relative ones (equal to the absolute ones for a
    fixed casing). Powers in W (Eqs. 39-42), heats Eqs. (43)-(44).
    """

    status: str
    message: str
    elements: str
    method: str
    piston_amplitude_abs: float = 0.0  # X_p
    amplitude_ratio_abs: float = math.nan  # r
    phase_abs: float = math.nan  # phi, rad
    omega: float = math.nan
    piston_amplitude: float = 0.0  # Y_p
    displacer_amplitude: float = 0.0  # Y_d
    phase: float = math.nan  # theta, rad
    T_wh: float = math.nan
    T_wk: float = math.nan
    T_e: float = math.nan
    T_c: float = math.nan
    power_expansion: float = 0.0
    power_compression: float = 0.0
    power_useful: float = 0.0
    power_electric: float = 0.0
    power_dissipated: float = 0.0
    heat_in: float = 0.0
    heat_out: float = 0.0
    heat_conduction: float = 0.0  # static conduction, part of heat_in and heat_out
    power_seal_leakage: float = 0.0  # blow-by loss, part of power_dissipated
    power_seal_drag: float = 0.0  # Couette drag of the seals, part of power_dissipated
    heat_shuttle: float = 0.0  # displacer-gap shuttle heat, part of heat_in and heat_out
    heat_appendix_gap: float = 0.0  # appendix-gap enthalpy pumping, the same
    heat_body_seal: float = 0.0  # enthalpy past the displacer body, part of Q_h and Q_k
    T_wall_h: float = math.nan  # gas-side wall temperatures of heater and cooler
    T_wall_k: float = math.nan
    T_source_h: float = math.nan  # the source's and the sink's
    T_source_k: float = math.nan
    heat_wall_expansion: float = 0.0  # the expansion space's wall into its gas, in heat_in
    heat_wall_compression: float = 0.0  # the compression space's gas to its wall, in heat_out
    power_hysteresis_gas_spring: float = 0.0  # wall heat transfer, part of power_dissipated
    power_hysteresis_bounce: float = 0.0  # the same, bounce space
    regenerator_heat: float = 0.0
    growth_rate: float = 0.0
    collision_body: str | None = None
    hurwitz: tuple[float, float, float, float] = (math.nan,) * 4
    eigenvalues: list[complex] = field(default_factory=list)
    coefficients: dict[str, float] = field(default_factory=dict)
    residual: float = math.nan
    order: int | None = None  # series order when method == "series"
    warm_start: np.ndarray | None = field(default=None, repr=False)  # solver unknowns

    @property
    def frequency(self) -> float:
        return self.omega / (2.0 * math.pi)

    @property
    def stroke_ratio(self) -> float:
        p = self.piston_amplitude
        return self.displacer_amplitude / p if p > 0 else math.nan

    @property
    def power_indicated(self) -> float:
        """``W_t = W_e - W_c`` (Eq. 35)."""
        return self.power_expansion - self.power_compression

    @property
    def heat_heater(self) -> float:
        """Heat the heater gives the gas: the hot side's (Eq. 43) less the expansion wall's."""
        return self.heat_in - self.heat_leaks - self.heat_wall_expansion

    @property
    def heat_cooler(self) -> float:
        """Heat the cooler takes from the gas: the cold side's (Eq. 44) less the compression
        wall's."""
        return self.heat_out - self.heat_leaks - self.heat_wall_compression

    @property
    def heat_leaks(self) -> float:
        """Heat from source to sink past the gas: conduction, shuttle, appendix gap."""
        return self.heat_conduction + self.heat_shuttle + self.heat_appendix_gap

    @property
    def efficiency(self) -> float:
        return self.power_useful / self.heat_in if self.heat_in > 0 else math.nan

    @property
    def hurwitz_ok(self) -> bool:
        """Restriction (27): alpha, beta, gamma, delta > 0."""
        return all(v > 0 for v in self.hurwitz)

    def to_dict(self) -> dict:
        data = {
            "status": self.status,
            "method": "linearized",
            "elements": self.elements,
            "coefficient_method": self.method,
            "series_order": self.order,
            "message": self.message,
            "frequency_hz": self.frequency,
            "piston_amplitude_m": self.piston_amplitude,
            "displacer_amplitude_m": self.displacer_amplitude,
            "stroke_ratio": self.stroke_ratio,
            "phase_deg": math.degrees(self.phase),
            "power_indicated_w": self.power_indicated,
            "power_useful_w": self.power_useful,
            "power_dissipated_w": self.power_dissipated,
            "heat_in_w": self.heat_in,
            "efficiency": self.efficiency,
            "T_wh_k": self.T_wh,
            "T_wk_k": self.T_wk,
            "temperature_expansion_k": self.T_e,
            "temperature_compression_k": self.T_c,
            "power_electric_w": self.power_electric,
            "heat_out_w": self.heat_out,
            "heat_conduction_w": self.heat_conduction,
            "power_seal_leakage_w": self.power_seal_leakage,
            "power_seal_drag_w": self.power_seal_drag,
            "heat_shuttle_w": self.heat_shuttle,
            "heat_appendix_gap_w": self.heat_appendix_gap,
            "heat_body_seal_w": self.heat_body_seal,
            "temperature_heater_wall_k": self.T_wall_h,
            "temperature_cooler_wall_k": self.T_wall_k,
            "temperature_drop_heater_wall_k": self.T_source_h - self.T_wall_h,
            "temperature_drop_cooler_wall_k": self.T_wall_k - self.T_source_k,
            "heat_heater_w": self.heat_heater,
            "heat_cooler_w": self.heat_cooler,
            "heat_wall_expansion_w": self.heat_wall_expansion,
            "heat_wall_compression_w": self.heat_wall_compression,
            "power_hysteresis_gas_spring_w": self.power_hysteresis_gas_spring,
            "power_hysteresis_bounce_w": self.power_hysteresis_bounce,
            "growth_rate_per_s": self.growth_rate,
            "collision_body": self.collision_body,
            "hurwitz_ok": self.hurwitz_ok,
            "eigenvalues": [json_safe(complex(v)) for v in self.eigenvalues],
            "coefficients": self.coefficients,
        }
        return json_safe(data)


@dataclass
class CriticalResult:
    """Critical value of a parameter in a linear(ized) machine: Re of the dominant
    eigenvalue changes sign there (Hopf point)."""

    param: str
    value: float
    omega: float
    amplitude_ratio: float
    phase: float
    elements: str
    below: tuple[float, list[complex]]
    above: tuple[float, list[complex]]

    def to_dict(self) -> dict:
        return json_safe({
            "param": self.param,
            "critical_value": self.value,
            "elements": self.elements,
            "frequency_hz": self.omega / (2.0 * math.pi),
            "amplitude_ratio": self.amplitude_ratio,
            "phase_deg": math.degrees(self.phase),
            "below": {"value": self.below[0],
                      "eigenvalues": [complex(v) for v in self.below[1]]},
            "above": {"value": self.above[0],
                      "eigenvalues": [complex(v) for v in self.above[1]]},
        })


@dataclass
class DesignResult:
    """Design point: the solved parameter values, the engine carrying them, its state."""

    values: dict[str, float]
    engine: object
    result: LinearizedResult
    power: float
    frequency: float
    power_basis: str

    def to_dict(self) -> dict:
        return json_safe({
            "values": self.values,
            "power_w": self.power,
            "power_basis": self.power_basis,
            "frequency_hz": self.frequency,
            "hurwitz_ok": self.result.hurwitz_ok,
            "steady": self.result.to_dict(),
        })


@dataclass
class SweepResult:
    """Arrays along a parameter sweep (one entry per value)."""

    param: str
    values: np.ndarray
    status: list[str]
    piston_amplitude: np.ndarray
    displacer_amplitude: np.ndarray
    frequency: np.ndarray
    phase: np.ndarray
    power_indicated: np.ndarray
    power_useful: np.ndarray
    power_dissipated: np.ndarray
    heat_in: np.ndarray
    growth_rate: np.ndarray
    T_wh: np.ndarray
    T_wk: np.ndarray

    def to_dict(self) -> dict:
        return json_safe({name: (list(map(float, v)) if isinstance(v, np.ndarray) else v)
                       for name, v in self.__dict__.items()})

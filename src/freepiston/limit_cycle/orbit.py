"""What every periodic-orbit result shares, by shooting or by harmonic balance: its
cycle figures under one set of keys, its frequency, status and largest multiplier."""

from __future__ import annotations

import math

# the figures of the orbit's cycle summary that every periodic-state result reports
SUMMARY_KEYS = ("piston_amplitude_m", "displacer_amplitude_m", "stroke_ratio", "phase_deg",
                "power_indicated_w", "power_useful_w", "power_dissipated_w", "heat_in_w",
                "heat_out_w", "heat_conduction_w", "power_seal_leakage_w", "power_seal_drag_w",
                "heat_shuttle_w", "heat_appendix_gap_w", "efficiency", "temperature_expansion_k",
                "temperature_compression_k", "enthalpy_regenerator_hot_w",
                "piston_mean_position_m", "displacer_mean_position_m")


class PeriodicOrbit:
    """Properties of a result with ``status``, ``period`` (s) and ``floquet``."""

    status: str
    period: float
    floquet: object

    @property
    def frequency(self) -> float:
        return 1.0 / self.period if self.period > 0.0 else math.nan

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    @property
    def floquet_max_abs(self) -> float:
        return self.floquet.max_abs if self.floquet is not None else math.nan

"""What every periodic-orbit result shares, by shooting or by harmonic balance: its
cycle figures under one set of keys, its frequency, status and largest multiplier."""

from __future__ import annotations

import math

from ..results import CYCLE_KEYS, PERIODIC

# the figures of the orbit's cycle summary that every periodic-state result reports:
# the contract's cycle keys, and the enthalpy the gas carries through the regenerator's
# hot face (a figure of the nodal cycle the linearized model has not)
SUMMARY_KEYS = (*CYCLE_KEYS, "enthalpy_regenerator_hot_w")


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
        return self.status == PERIODIC

    @property
    def floquet_max_abs(self) -> float:
        return self.floquet.max_abs if self.floquet is not None else math.nan

"""What every periodic-orbit result shares, by shooting or by harmonic balance: its
cycle figures under one set of keys, its frequency, status and largest multiplier."""

from __future__ import annotations

import math

from ..results import CYCLE_KEYS, PERIODIC
from .floquet import crossing_kind

# the figures of the orbit's cycle summary that every periodic-state result reports:
# the contract's cycle keys, and figures of the nodal cycle the linearized model has not
# (the enthalpy the gas carries through the regenerator's hot face, the mean positions)
SUMMARY_KEYS = (*CYCLE_KEYS, "enthalpy_regenerator_hot_w", "piston_mean_position_m",
                "displacer_mean_position_m")


def collision_message(reach: tuple[float, float], limits: tuple[float, float]) -> str | None:
    """Why an orbit is a collision: the first body (piston, displacer) whose largest
    displacement from mid-stroke reaches its stroke limit (a limit of 0: no stop)."""
    for body, value, limit in zip(("piston", "displacer"), reach, limits, strict=True):
        if limit > 0.0 and value >= limit:
            return (f"the {body} would travel {value * 1e3:.3f} mm from mid-stroke, "
                    f"beyond its stroke limit {limit * 1e3:.3f} mm")
    return None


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


def note_changes(previous: PeriodicOrbit | None, cycle: PeriodicOrbit) -> None:
    """Note in ``cycle.events`` what changed from ``previous``, its neighbour on a branch:
    a collision or stall, a regular cycle after one (``branch_resumed``), and a change in
    the number of multipliers outside the unit circle (``stability_lost`` /
    ``stability_gained`` with the kind of crossing)."""
    if previous is None:
        return
    if previous.status != cycle.status:
        if cycle.status in ("collision", "stall"):
            cycle.events.append(f"{cycle.status}: {cycle.message}")
        elif cycle.ok:
            cycle.events.append(f"branch_resumed: after {previous.status}")
    if previous.floquet is not None and cycle.floquet is not None:
        kind = crossing_kind(previous.floquet, cycle.floquet)
        if kind is not None:
            lost = cycle.floquet.unstable_count > previous.floquet.unstable_count
            word = "stability_lost" if lost else "stability_gained"
            cycle.events.append(f"{word}: {kind} (largest multiplier "
                                f"{previous.floquet_max_abs:.4f} -> {cycle.floquet_max_abs:.4f})")

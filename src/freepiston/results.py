"""The one result contract of every solver of a periodic state.

The linearized steady state, the nodal simulation, the limit cycle by shooting and the
periodic state by harmonic balance each return a result object with ``status``,
``message`` and ``to_dict()``; the JSON of ``to_dict()`` carries at least the keys of
:data:`RESULT_KEYS` (SI values, the unit in the key's suffix; ``None`` where a figure
is not defined), under the same names and with the same meaning whatever the solver.
A periodic state has the status :data:`PERIODIC`; :data:`FAILED_STATUSES` are the
statuses of a solve that failed (every other status is what the physics did: a
collision with a stroke limit, a stall at rest, a run of the requested cycles).
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

PERIODIC = "ok"  # the status of a periodic state, for every solver
FAILED_STATUSES = frozenset({"not_converged", "error"})

# the figures of a periodic state's cycle that every solver reports
CYCLE_KEYS = ("piston_amplitude_m", "displacer_amplitude_m", "stroke_ratio", "phase_deg",
              "power_indicated_w", "power_useful_w", "power_dissipated_w", "heat_in_w",
              "heat_out_w", "heat_conduction_w", "heat_shuttle_w", "heat_appendix_gap_w",
              "heat_body_seal_w", "power_seal_leakage_w", "power_seal_drag_w", "efficiency",
              "temperature_expansion_k", "temperature_compression_k",
              "temperature_heater_wall_k", "temperature_drop_heater_wall_k",
              "temperature_cooler_wall_k", "temperature_drop_cooler_wall_k")
RESULT_KEYS = ("status", "message", "method", "frequency_hz", *CYCLE_KEYS)


@runtime_checkable
class SolverResult(Protocol):
    """What every solver's result offers: a status word, a message, its JSON."""

    status: str
    message: str

    def to_dict(self) -> dict:
        """JSON-ready figures, with every key of :data:`RESULT_KEYS`."""
        ...


def result_figures(result: SolverResult, keys: tuple[str, ...] = RESULT_KEYS
                   ) -> dict[str, object]:
    """The figures ``keys`` of a solver result (``None`` for a key it does not report)."""
    data = result.to_dict()
    return {k: data.get(k) for k in keys}

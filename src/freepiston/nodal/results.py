"""Result of a nodal simulation: status, settings, cycle summaries, time series; save and plot."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..results import CYCLE_KEYS, PERIODIC
from ..values import json_safe
from . import layout as lay
from .cycles import CycleSummary

STATUSES = (PERIODIC, "not_converged", "collision", "stall", "completed")

JSON_KEYS = (
    "frequency_hz", "piston_amplitude_m", "displacer_amplitude_m", "casing_amplitude_m",
    "piston_mean_position_m", "displacer_mean_position_m", "stroke_ratio", "phase_deg",
    "power_expansion_w", "power_compression_w", "power_indicated_w", "power_load_w",
    "power_useful_w", "power_dissipated_w", "power_mechanical_loss_w", "heat_heater_w",
    "heat_regenerator_w", "heat_cooler_w", "heat_in_w", "heat_out_w", "heat_conduction_w",
    "power_seal_leakage_w", "power_seal_drag_w", "heat_shuttle_w", "heat_appendix_gap_w",
    "heat_body_seal_w", "efficiency",
    "energy_closure", "pressure_mean_pa", "pressure_amplitude_pa", "power_springs_w",
    "heat_leak_w", "gas_spring_pressure_mean_pa", "bounce_pressure_mean_pa",
)


@dataclass
class TimeSeries:
    """Samples of the last recorded cycles: time, states and derived quantities (SI)."""

    time: np.ndarray
    columns: dict[str, np.ndarray]

    def to_csv(self, path: Path) -> None:
        names = ["time_s", *self.columns]
        data = np.column_stack([self.time, *self.columns.values()])
        np.savetxt(path, data, delimiter=",", header=",".join(names), comments="", fmt="%.10g")


@dataclass
class NodalResult:
    """Outcome of :func:`freepiston.nodal.simulate`.

    ``status``: ``ok`` (periodic steady state reached), ``not_converged`` (cycle
    budget spent), ``completed`` (ran the requested cycles without a steady-state
    test), ``collision`` (``event`` names the body, position and time) or ``stall``
    (the oscillation decayed to rest). ``final`` is the last complete cycle; only an
    ``ok`` run's is the periodic state (``periodic`` in :meth:`to_dict`), any other's
    is a cycle of a transient, whose efficiency and energy closure include the energy
    still being stored.
    """

    status: str
    engine: str
    mode: str
    settings: dict
    cycles: list[CycleSummary]
    message: str = ""
    event: dict = field(default_factory=dict)
    series: TimeSeries | None = None
    steps: int = 0
    rejected_steps: int = 0
    wall_time_s: float = 0.0
    final_state: np.ndarray | None = None
    extrapolated_cycles: list[int] = field(default_factory=list)  # jumps after these cycles

    @property
    def extrapolations(self) -> int:
        """Number of slow-mode jumps of the matrix temperatures (docs/nodal.md, section 5)."""
        return len(self.extrapolated_cycles)

    @property
    def final(self) -> CycleSummary | None:
        return self.cycles[-1] if self.cycles else None

    def to_dict(self) -> dict:
        """One JSON-ready object: status, the final cycle's key figures (the keys of
        :data:`freepiston.results.RESULT_KEYS` and more), event and settings."""
        final = self.final.to_dict() if self.final else {}
        out = {"status": self.status, "method": "nodal", "engine": self.engine,
               "mode": self.mode, "message": self.message, "cycles": len(self.cycles),
               "periodic": self.status == PERIODIC}
        out.update({k: final.get(k) for k in (*JSON_KEYS, *CYCLE_KEYS)})
        out["heat_expansion_w"] = final.get("heat_expansion_w")
        out["heat_compression_w"] = final.get("heat_compression_w")
        out["mass_stored_kg"] = {k: {"min": final["mass_min"][k], "mean": final["mass_mean"][k],
                                     "max": final["mass_max"][k]}
                                 for k in final.get("mass_mean", {})}
        out["mass_total_kg"] = final.get("mass_total_kg")
        out["mass_springs_kg"] = final.get("mass_springs_kg")
        out["physics"] = self.settings.get("physics", "full")
        out["event"] = self.event or None
        out["steps"], out["rejected_steps"] = self.steps, self.rejected_steps
        out["extrapolations"] = self.extrapolations
        out["extrapolated_after_cycles"] = list(self.extrapolated_cycles)
        out["wall_time_s"] = self.wall_time_s
        out["settings"] = self.settings
        return json_safe(out)

    def save(self, directory: str | Path, plots: bool = True) -> list[Path]:
        """Write ``summary.json``, ``cycles.csv``, ``timeseries.csv`` (and plots) to a directory."""
        out = Path(directory)
        out.mkdir(parents=True, exist_ok=True)
        written = [out / "summary.json", out / "cycles.csv"]
        written[0].write_text(json.dumps(self.to_dict(), indent=2, allow_nan=False) + "\n")
        self._cycles_csv(written[1])
        if self.series is not None:
            written.append(out / "timeseries.csv")
            self.series.to_csv(written[-1])
            if plots:
                from .plots import plot_result

                written += plot_result(self, out)
        return written

    def _cycles_csv(self, path: Path) -> None:
        keys = ("index", "time_s", *JSON_KEYS)
        rows = [[json_safe(c.to_dict()[k]) for k in keys] for c in self.cycles]
        lines = [",".join(keys)] + [",".join("" if v is None else f"{v:.10g}" for v in r)
                                    for r in rows]
        path.write_text("\n".join(lines) + "\n")


def build_series(model, ts: np.ndarray, ys: np.ndarray) -> TimeSeries:
    """Time series of states and derived pressures, volumes and temperatures of each cell."""
    from .rhs import diagnostics

    p, vol, temp, springs, pos = diagnostics(np.ascontiguousarray(ts, dtype=float),
                                             np.ascontiguousarray(ys, dtype=float),
                                             model.scal, model.cell, model.ip)
    cols: dict[str, np.ndarray] = {}
    ome = model.offset("mech")
    for k, name in enumerate(("y_p", "v_p", "y_d", "v_d", "x_c", "v_c")):
        cols[f"{name}_m" if name[0] in "yx" else f"{name}_m_per_s"] = ys[:, ome + k]
    if model.mode_is_prescribed:
        cols["y_p_m"], cols["y_d_m"] = pos[:, 0], pos[:, 1]
    for key, unit, arr in (("pressure", "pa", p), ("volume", "m3", vol),
                           ("temperature", "k", temp)):
        for i, cname in enumerate(model.cell_names):
            cols[f"{key}_{cname}_{unit}"] = arr[:, i]
    cols["pressure_gas_spring_pa"] = springs[:, 0]
    cols["pressure_bounce_pa"] = springs[:, 1]
    of = model.offset("flow")
    for j in range(model.n_cells - 1):
        cols[model.state_names[of + j] + "_kg_per_s"] = ys[:, of + j]
    ot = model.offset("matrix")
    for k in range(int(model.ip[lay.I_NR])):
        cols[f"matrix_temperature_{k}_k"] = ys[:, ot + k]
    return TimeSeries(ts, cols)

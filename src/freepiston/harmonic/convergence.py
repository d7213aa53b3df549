"""Grid convergence of the nodal model's periodic state, by harmonic balance.

Each grid (heater, regenerator, cooler cells) and each harmonic count is solved from a
cold start; the figures of every row are compared with the finest grid at the largest
``N`` (the reference). The converged grid is the coarsest whose indicated power and heat
in are within ``tolerance`` (1 %) of the reference, and those of every finer grid too
(the reference itself is not named: that it is converged takes a finer grid still).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field, replace

from ..engine.model import Engine
from .solver import HarmonicOptions, PeriodicState, find_periodic_state

FIGURES = ("power_indicated_w", "heat_in_w", "piston_amplitude_m", "displacer_amplitude_m",
           "frequency_hz")
DECIDING = ("power_indicated_w", "heat_in_w")
# default grids: the coarse 1/4/1, 2/16/2, the bundled engines' 4/32/4 and its refinement 8/64/8
GRIDS = ((1, 4, 1), (2, 16, 2), (4, 32, 4), (8, 64, 8))


@dataclass
class ConvergenceRow:
    """One solve: its grid, ``N``, status, figures and their relative differences to the
    reference; ``message``: how the solve ended (what was tried, for one without a cycle)."""

    cells: tuple[int, int, int]
    harmonics: int
    status: str
    seconds: float
    figures: dict[str, float | None] = field(default_factory=dict)
    differences: dict[str, float | None] = field(default_factory=dict)
    message: str = ""

    @property
    def solved(self) -> bool:
        """True if the row has a periodic state (``ok``, or ``collision`` with its cycle)."""
        return bool(self.figures) and all(v is not None for v in self.figures.values())

    def to_dict(self) -> dict:
        return {"cells": list(self.cells), "harmonics": self.harmonics, "status": self.status,
                "message": self.message, "seconds": self.seconds, **self.figures,
                **{f"{k}_difference": v for k, v in self.differences.items()}}


@dataclass
class ConvergenceStudy:
    """The rows, the reference row and the coarsest grid within ``tolerance``."""

    rows: list[ConvergenceRow]
    reference: ConvergenceRow
    tolerance: float
    converged: tuple[int, int, int] | None

    def to_dict(self) -> dict:
        return {"tolerance": self.tolerance, "reference": self.reference.to_dict(),
                "converged_grid": list(self.converged) if self.converged else None,
                "rows": [r.to_dict() for r in self.rows]}


def _row(engine: Engine, opt: HarmonicOptions, cells: tuple[int, int, int]) -> ConvergenceRow:
    state: PeriodicState = find_periodic_state(engine, replace(
        opt, heater_cells=cells[0], regenerator_cells=cells[1], cooler_cells=cells[2]))
    data = state.to_dict()
    # a cycle beyond a stroke limit is still the model's periodic state on that grid
    figures = {k: data.get(k) for k in FIGURES} if state.summary is not None and \
        state.status in ("ok", "collision") else {}
    message = state.message if figures else "; ".join([state.message, *state.tried])
    return ConvergenceRow(cells, opt.harmonics, state.status, state.wall_time_s, figures,
                          message=message)


def grid_convergence(engine: Engine, grids: Sequence[tuple[int, int, int]] = GRIDS,
                     harmonics: Sequence[int] = (10,), tolerance: float = 0.01,
                     options: HarmonicOptions | None = None) -> ConvergenceStudy:
    """Solve ``engine`` on every grid at the first of ``harmonics``, and on the finest grid
    at every one of them; compare with the finest grid at the largest ``N``."""
    base = replace(options or HarmonicOptions(), stability=False, samples=None)
    rows = [_row(engine, replace(base, harmonics=harmonics[0]), tuple(g)) for g in grids]
    rows += [_row(engine, replace(base, harmonics=n), tuple(grids[-1])) for n in harmonics[1:]]
    reference = max((r for r in rows if r.cells == tuple(grids[-1])),
                    key=lambda r: r.harmonics)
    for r in rows:
        r.differences = {k: _relative(r.figures.get(k), reference.figures.get(k))
                         for k in FIGURES}
    # the reference grid is within by definition: only a coarser one can be named
    return ConvergenceStudy(rows, reference, tolerance,
                            coarsest_within(rows[: len(grids) - 1], tolerance))


def _relative(value: float | None, reference: float | None) -> float | None:
    return value / reference - 1.0 if value is not None and reference else None


def coarsest_within(rows: Sequence[ConvergenceRow], tolerance: float
                     ) -> tuple[int, int, int] | None:
    """The coarsest grid from which on every finer grid is within ``tolerance`` in the
    deciding figures (a coarse grid that is close by a cancellation does not count)."""
    converged = None
    for r in reversed(rows):
        if not all(r.differences.get(k) is not None and abs(r.differences[k]) <= tolerance
                   for k in DECIDING):
            break
        converged = r.cells
    return converged

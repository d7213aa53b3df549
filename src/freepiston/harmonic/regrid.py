"""A periodic solution moved from one grid of cells to another (docs/harmonic.md, section 2).

The start of a solve on a fine grid: the solution on a coarser grid, its Fourier
coefficients interpolated along the gas circuit. The harmonic-balance unknowns are the
states divided by their nominal sizes, and the nominal masses and energies of the cells
are their values at rest, so that the scaled masses and energies are intensive (the
density and the energy density relative to rest) and interpolate between cells of
different sizes; flows are interpolated between faces, matrix temperatures between
regenerator nodes, and every other state (bodies, circuit, spring masses) is carried
over by name.
"""

from __future__ import annotations

import numpy as np

from ._nodal import NodalSystem

BLOCKS = ("mass", "energy", "flow", "matrix")  # the per-cell blocks of the state


COARSE_START = (1, 4, 1)  # finer grids start from the solution on a coarser one


def coarser(cells: tuple[int, int, int]) -> tuple[int, int, int] | None:
    """The grid a cold solve on ``cells`` starts from: every count above ``COARSE_START``
    halved (not below it), or None if no count is above it."""
    if all(c <= b for c, b in zip(cells, COARSE_START, strict=True)):
        return None
    return tuple(max(b, c // 2) if c > b else c
                 for c, b in zip(cells, COARSE_START, strict=True))


def cells_of(system: NodalSystem) -> tuple[int, int, int]:
    """``(heater, regenerator, cooler)`` cell counts of a system."""
    return tuple(int(c) for c in system.model.settings["cells"].values())


def _centres(nh: int, nr: int, nk: int) -> np.ndarray:
    """Positions of the cell centres along the circuit: the expansion space at 0.5, the
    heater, regenerator and cooler on [1, 2], [2, 3], [3, 4], the compression space at 4.5."""
    return np.concatenate(([0.5], *[s + (np.arange(c) + 0.5) / c for s, c in
                                    ((1, nh), (2, nr), (3, nk))], [4.5]))


def _faces(nh: int, nr: int, nk: int) -> np.ndarray:
    """Positions of the faces between consecutive cells (the flows)."""
    inner = [s + np.arange(c) / c for s, c in ((1, nh), (2, nr), (3, nk))]
    return np.concatenate((*inner, [4.0]))


def _positions(cells: tuple[int, int, int]) -> dict[str, np.ndarray]:
    """Per block: the circuit positions of the block's states, in state order."""
    centres = _centres(*cells)
    return {"mass": centres, "energy": centres, "flow": _faces(*cells),
            "matrix": centres[1 + cells[0]:1 + cells[0] + cells[1]]}


def _columns(system: NodalSystem) -> dict[str, np.ndarray]:
    """Per block: the positions within ``active`` of the block's states, in state order."""
    model, pos = system.model, _positions(cells_of(system))
    out = {}
    for block in BLOCKS:
        first = model.offset(block)
        out[block] = np.flatnonzero((system.active >= first)
                                    & (system.active < first + pos[block].size))
    return out


def regrid(coarse: NodalSystem, fine: NodalSystem, coefficients: np.ndarray) -> np.ndarray:
    """The scaled Fourier coefficients (rows ``c_0, a_1, b_1, ...``; a column per active
    state) of a solution of ``coarse`` as a start on ``fine``: interpolated linearly along
    the circuit per block, carried over by name otherwise; a state ``coarse`` lacks starts
    at rest (its value at t = 0, no oscillation)."""
    c_pos, f_pos = _positions(cells_of(coarse)), _positions(cells_of(fine))
    c_cols, f_cols = _columns(coarse), _columns(fine)
    out = np.zeros((coefficients.shape[0], fine.active.size))
    out[0] = fine.y_initial[fine.active] / fine.scale[fine.active]
    for block in BLOCKS:
        if c_cols[block].size != c_pos[block].size or f_cols[block].size != f_pos[block].size:
            continue  # a block not active on both grids (an isothermal model's energies)
        for row in range(coefficients.shape[0]):
            out[row, f_cols[block]] = np.interp(f_pos[block], c_pos[block],
                                                coefficients[row, c_cols[block]])
    in_blocks = np.concatenate(list(f_cols.values()))
    by_name = {n: j for j, n in enumerate(coarse.names())}
    for j, name in enumerate(fine.names()):
        if j not in in_blocks and name in by_name:
            out[:, j] = coefficients[:, by_name[name]]
    return out

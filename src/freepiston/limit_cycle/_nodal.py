"""The one adapter between the limit-cycle code and the nodal package.

Everything the shooting, Floquet and continuation modules need from
:mod:`freepiston.nodal` (model assembly, state layout, the adaptive free run) is
reached through this module, so that a change of the nodal API is absorbed here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..engine.model import Engine
from ..errors import EngineInputError
from ..nodal import integrators
from ..nodal import layout as L  # noqa: N812 (the nodal package's own alias)
from ..nodal import rhs as nodal_rhs
from ..nodal.cycles import CycleSummary, summarize
from ..nodal.layout import (
    C_AFLOW,
    C_DH,
    C_DVD,
    C_DVP,
    C_HT,
    C_ISO,
    C_TNOM,
    C_V0,
    HT_TUBE,
    I_N,
    I_NPHYS,
    I_NSPR,
    I_OF,
    I_OM,
    I_OMECH,
    I_OSPR,
    I_OU,
    M_YD,
    M_YP,
    S_AP,
    S_AR,
    S_B,
    S_CV,
    S_G_B,
    S_G_GS,
    S_NB,
    S_NGS,
    S_PB0,
    S_PGS0,
    S_PR,
    S_R,
    S_RHO_B0,
    S_RHO_GS0,
    S_SEAL_B,
    S_SEAL_GS,
    S_VB0,
    S_VGS0,
)
from ..nodal.model import NodalModel, NodalOptions, build_model
from ..nodal.rhs import NWORK, face_stencil, rhs, viscosity
from ..values import json_safe

# the compiled period map uses these (module-level names, so Numba's cache works)
__all__ = ["C_AFLOW", "C_DH", "C_DVD", "C_DVP", "C_HT", "C_ISO", "C_TNOM",
           "C_V0", "HT_TUBE", "I_N", "I_NPHYS",
           "I_NSPR", "I_OF", "I_OM", "I_OMECH", "I_OSPR", "I_OU", "M_YD", "M_YP", "NWORK",
           "S_AP", "S_AR", "S_B", "S_CV", "S_G_B", "S_G_GS", "S_NB", "S_NGS", "S_PB0", "S_PGS0",
           "S_PR", "S_R", "S_RHO_B0", "S_RHO_GS0", "S_SEAL_B",
           "S_SEAL_GS", "S_VB0", "S_VGS0", "CycleSummary", "FreeRun",
           "NodalSystem", "build_system", "face_stencil", "json_safe", "rhs",
           "summarize_cycle", "summarize_run_cycle", "viscosity"]

# status codes of the adaptive loop (integrators.advance)
ADV_CYCLE, ADV_COLLISION, ADV_TIMEOUT = (integrators.ST_CYCLE, integrators.ST_COLLISION,
                                         integrators.ST_TIMEOUT)
ACCUMULATORS = dict(zip(L.ACC_NAMES, range(L.NACC), strict=True))


@dataclass
class NodalSystem:
    """A free-mode nodal model with the index sets the limit-cycle solver uses.

    ``active``: indices of the physical states that evolve (states with an
    identically zero derivative, such as the casing of a fixed engine or the
    circuit of a dashpot load, are left out of the map). ``scale``: nominal size
    of every state. ``mass``: positions, within ``active``, of the gas masses whose
    sum is conserved (cells, and gas spring and bounce space when leaks make them
    states); ``charge_mass``: that sum.
    """

    model: NodalModel
    active: np.ndarray
    scale: np.ndarray
    mass: np.ndarray
    i_yp: int
    i_vp: int
    i_yd: int
    i_vd: int
    i_acc: int
    n_physical: int
    charge_mass: float
    piston_limit: float
    displacer_limit: float

    @property
    def scal(self) -> np.ndarray:
        return self.model.scal

    @property
    def cell(self) -> np.ndarray:
        return self.model.cell

    @property
    def ip(self) -> np.ndarray:
        return self.model.ip

    @property
    def y_initial(self) -> np.ndarray:
        return self.model.y0.copy()

    @property
    def frequency_estimate(self) -> float:
        return float(self.model.frequency_estimate)

    def position(self, full_index: int) -> int:
        """Position of a full-state index within ``active``."""
        return int(np.flatnonzero(self.active == full_index)[0])

    def names(self) -> list[str]:
        return [self.model.state_names[i] for i in self.active]

    def derivative(self, y: np.ndarray) -> np.ndarray:
        """``dy/dt`` of the full state (free mode is autonomous: t = 0)."""
        return nodal_rhs.rhs_into(0.0, np.ascontiguousarray(y, dtype=float), self.scal, self.cell,
                                self.ip)

    def tolerances(self) -> tuple[float, np.ndarray]:
        return self.model.tolerances()

    def accumulator(self, y_end: np.ndarray, name: str) -> float:
        return float(y_end[self.i_acc + ACCUMULATORS[name]])


def _active_states(model: NodalModel) -> np.ndarray:
    ip, scal = model.ip, model.scal
    n, nr = int(ip[L.I_N]), int(ip[L.I_NR])
    om, ou, of, ot = (int(ip[k]) for k in (L.I_OM, L.I_OU, L.I_OF, L.I_OT))
    ome, oa = int(ip[L.I_OMECH]), int(ip[L.I_OALT])
    isothermal = scal[L.S_THERMAL] == L.THERMAL_ISOTHERMAL
    idx = list(range(om, om + n)) + list(range(of, of + n - 1))
    if not isothermal:
        idx += list(range(ou, ou + n)) + list(range(ot, ot + nr))
    idx += [ome + L.M_YP, ome + L.M_VP, ome + L.M_YD, ome + L.M_VD]
    if scal[L.S_CASING_FREE] > 0.0:
        idx += [ome + L.M_XC, ome + L.M_VC]
    if scal[L.S_LOAD_KIND] == L.LOAD_ALTERNATOR:
        if scal[L.S_ALT_LC] > 0.0:
            idx.append(oa)
        if scal[L.S_ALT_INVC] > 0.0:
            idx.append(oa + 1)
    idx += _spring_masses(model)
    return np.array(sorted(idx), dtype=np.int64)


def _spring_masses(model: NodalModel) -> list[int]:
    """State indices of the gas-spring and bounce-space masses (states only with leaks)."""
    ip = model.ip
    if int(ip[L.I_NSPR]) == 0:
        return []
    return list(range(int(ip[L.I_OSPR]), int(ip[L.I_OSPR]) + int(ip[L.I_NSPR])))


def build_system(engine: Engine, cells: tuple[int | None, int | None, int | None] = (None,) * 3,
                 thermal: str = "normal", rtol: float | None = None,
                 face_temperature: str = "limited") -> NodalSystem:
    """Free-mode nodal model of ``engine`` with ``(heater, regenerator, cooler)`` cells, the
    nodal thermal model ``thermal`` (``normal``, ``isothermal``, ``adiabatic``) and the
    face-temperature scheme of the flows (``limited`` or the smooth ``upwind``)."""
    if not isinstance(engine, Engine):
        raise EngineInputError("engine", type(engine).__name__, "an Engine (load_engine(...))")
    nh, nr, nk = cells
    model = build_model(engine, NodalOptions(mode="free", heater_cells=nh, regenerator_cells=nr,
                                             cooler_cells=nk, thermal=thermal, rtol=rtol,
                                             face_temperature=face_temperature))
    ip = model.ip
    active = _active_states(model)
    om, n, ome = int(ip[L.I_OM]), int(ip[L.I_N]), int(ip[L.I_OMECH])
    gas = [om + i for i in range(n)] + _spring_masses(model)  # all conserved gas mass
    mass = np.array([int(np.flatnonzero(active == k)[0]) for k in gas], dtype=np.int64)
    return NodalSystem(
        model=model, active=active, scale=np.asarray(model.scale, dtype=float), mass=mass,
        i_yp=ome + L.M_YP, i_vp=ome + L.M_VP, i_yd=ome + L.M_YD, i_vd=ome + L.M_VD,
        i_acc=int(ip[L.I_OACC]), n_physical=int(ip[L.I_NPHYS]),
        charge_mass=float(np.sum(model.y0[gas])),
        piston_limit=float(engine.piston.stroke_limit),
        displacer_limit=float(engine.displacer.stroke_limit),
    )


@dataclass
class Cycle:
    """One cycle of the adaptive free run, section at top dead centre of the displacer."""

    status: int
    period: float
    state: np.ndarray  # full state at the section (accumulators: integrals of the cycle)
    t: float


class FreeRun:
    """Adaptive (DOPRI5) free run of the nodal model, cycle by cycle.

    Each call of :meth:`cycle` integrates to the next downward zero crossing of the
    displacer velocity (``v_d`` from + to -: the displacer at its top position). The
    cycle integrals are never reset, so differences between crossings are exact.
    With ``samples > 0`` the cycle is also sampled (dense output) at ``samples``
    uniform times per previous period, for :func:`summarize_run_cycle`.
    """

    def __init__(self, system: NodalSystem, y_start: np.ndarray | None = None,
                 samples: int = 0):
        self.system = system
        self.y = system.y_initial if y_start is None else np.array(y_start, dtype=float)
        self.y[system.i_acc:] = 0.0
        self.t = 0.0
        self.h = 1e-3 / (2.0 * math.pi * system.frequency_estimate)
        self.period = 1.0 / system.frequency_estimate
        self.last: Cycle | None = None
        self.rtol, self.atol = system.tolerances()
        ny = self.y.shape[0]
        self._samples = np.empty((3 * samples + 8 if samples else 0, ny))
        self._times = np.empty(self._samples.shape[0])
        self.n_samples = samples
        self.sampled = 0
        self._ycross = np.empty(ny)
        self._info = np.zeros(5)

    def cycle(self, timeout_periods: float = 20.0) -> Cycle:
        s = self.system
        t0 = self.t
        dt = self.period / max(self.n_samples, 1)
        # a crossing counts once v_d fell below 5 % of its amplitude (omega |y_d| at the
        # top position): start-up ringing of the flows must not end a cycle
        y_top = abs(self.last.state[s.i_yd]) if self.last is not None else abs(self.y[s.i_yd])
        arm = 0.05 * 2.0 * math.pi / self.period * y_top
        status, self.t, self.h, t_cross, self.sampled = integrators.advance(
            self.y, self.t, self.h, s.scal, s.cell, s.ip, self.rtol, self.atol,
            self.t + timeout_periods * self.period, 0.05 * self.period, True, arm, t0, dt,
            self._samples, self._times, 10**8, self._ycross, self._info)
        period = t_cross - self.last.t if self.last is not None else math.nan
        if math.isfinite(period) and status == ADV_CYCLE:
            self.period = period
        self.last = Cycle(int(status), period, self._ycross.copy(), t_cross)
        return self.last

    def samples(self) -> tuple[np.ndarray, np.ndarray]:
        """Times and states sampled during the last cycle (inside it)."""
        n = self.sampled
        return self._times[:n].copy(), self._samples[:n].copy()


def summarize_run_cycle(system: NodalSystem, start: Cycle, end: Cycle, ts: np.ndarray,
                        ys: np.ndarray) -> CycleSummary:
    """The nodal package's summary of a free-run cycle between two section crossings."""
    inside = (ts > start.t) & (ts < end.t)
    return summarize(system.model, 1, start.t, end.t, start.state, end.state, ts[inside],
                     ys[inside])


def summarize_cycle(system: NodalSystem, times: np.ndarray, traj: np.ndarray) -> CycleSummary:
    """The nodal package's cycle summary of one period sampled at ``times`` (from 0 to the
    period; ``traj``: the states there, row 0 with the accumulators zero)."""
    return summarize(system.model, 1, 0.0, float(times[-1]), traj[0], traj[-1], times[1:-1],
                     traj[1:-1])

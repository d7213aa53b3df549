"""Per-cycle quantities from the cycle integrals and the dense samples of one cycle."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from ..physics.conduction import conduction_paths
from ..physics.seals import seal_paths
from . import layout as lay
from .model import NodalModel, conduction_on, loss_on


@dataclass(frozen=True)
class CycleSummary:
    """One cycle of the simulation (SI units; amplitudes are half strokes of the fundamental,
    relative to the casing, about the mean positions; ``phase_deg`` > 0 when the displacer
    leads the piston).

    Heats are averaged over the cycle (W). ``heat_expansion_w`` ... ``heat_compression_w``
    are net heat flows into the gas; ``heat_conduction_w`` is the heat the solid paths
    conduct from the hot end (into the regenerator's solid there, plus the cylinder and
    displacer walls: docs/physics.md, "Static conduction"). ``efficiency`` is the useful power
    over ``heat_in_w`` (kinematic runs: the indicated power, :func:`output_power`).
    ``heat_in_w`` is the heat taken from the
    source: into the gas on the hot side (expansion space + heater) plus the conduction;
    ``heat_out_w`` the heat rejected on the cold side (cooler + compression space, plus
    the conduction that arrives there). ``energy_closure`` closes the gas's first law:
    ``(Q_gas,hot - Q_gas,cold + heat_regenerator + heat_leak - power_indicated) / heat_in``.
    ``mass_*`` hold the minimum, mean and maximum gas mass stored in each space (kg);
    ``mass_total_kg`` is the working gas, ``mass_springs_kg`` gas spring + bounce space.
    ``power_springs_w``: work done by the gas-spring and bounce gas on the bodies
    (``oint p_gs dV_gs + p_b dV_b / T``; 0 for sealed lossless springs), ``heat_leak_w``: the
    enthalpy the leaks carry into the working gas (both enter the balances of docs/nodal.md).
    ``temperature_expansion_k``, ``temperature_compression_k``: time means of the gas
    temperature in the expansion and compression spaces. ``enthalpy_regenerator_hot_w``,
    ``enthalpy_regenerator_cold_w``: net enthalpy the gas carries into the regenerator at
    its hot face and out of it at its cold face (the regenerator's imperfection: zero for
    an ideal regenerator; over a periodic cycle their difference is the heat the gas gives
    the matrix, ``-heat_regenerator_w``).
    ``power_seal_leakage_w``: the flow
    work ``m' dp / rho`` the clearance seals dissipate; ``power_seal_drag_w``: their Couette
    drag (part of ``power_mechanical_loss_w``); docs/physics.md, "Clearance seals".
    ``heat_shuttle_w``, ``heat_appendix_gap_w``: the heat the displacer gap carries from the
    hot to the cold end past the gas (in ``heat_in_w`` and ``heat_out_w``; docs/physics.md,
    "The displacer gap"). ``heat_body_seal_w``: the enthalpy the leak past the displacer
    body carries from the expansion to the compression space (inside the gas: the heater
    supplies it, the cooler rejects it). ``temperature_heater_wall_k``,
    ``temperature_cooler_wall_k``: cycle means of the gas-side wall temperatures, with
    ``temperature_drop_heater_wall_k`` (source minus wall) and
    ``temperature_drop_cooler_wall_k`` (wall minus sink), zero where the file holds the wall
    (None with an external fluid; docs/physics.md, "Heater and cooler walls").
    ``heat_wall_expansion_w``: the heat the expansion space's wall gives its gas (in
    ``heat_expansion_w``, so in ``heat_in_w``), ``heat_wall_compression_w`` the heat the
    compression space's gas gives its wall (in ``heat_out_w``), ``power_hysteresis_gas_spring_w``
    and ``power_hysteresis_bounce_w`` the heat the springs' gas gives its walls, the work the
    bodies lose to them (docs/physics.md, "Wall heat transfer in the gas spaces").
    """

    index: int
    time_s: float
    period_s: float
    frequency_hz: float
    piston_amplitude_m: float
    displacer_amplitude_m: float
    casing_amplitude_m: float
    piston_mean_position_m: float
    displacer_mean_position_m: float
    stroke_ratio: float | None
    phase_deg: float | None
    power_expansion_w: float
    power_compression_w: float
    power_indicated_w: float
    power_load_w: float
    power_useful_w: float
    power_dissipated_w: float
    power_mechanical_loss_w: float
    heat_expansion_w: float
    heat_heater_w: float
    heat_regenerator_w: float
    heat_cooler_w: float
    heat_compression_w: float
    heat_in_w: float
    heat_out_w: float
    heat_conduction_w: float
    efficiency: float | None
    energy_closure: float | None
    pressure_mean_pa: float
    pressure_amplitude_pa: float
    mass_total_kg: float
    mass_min: dict
    mass_mean: dict
    mass_max: dict
    matrix_temperatures_k: list
    power_springs_w: float = 0.0
    heat_leak_w: float = 0.0
    gas_spring_pressure_mean_pa: float | None = None
    bounce_pressure_mean_pa: float | None = None
    mass_springs_kg: float = 0.0
    temperature_expansion_k: float | None = None
    temperature_compression_k: float | None = None
    enthalpy_regenerator_hot_w: float = 0.0
    enthalpy_regenerator_cold_w: float = 0.0
    power_seal_leakage_w: float = 0.0
    power_seal_drag_w: float = 0.0
    heat_shuttle_w: float = 0.0
    heat_appendix_gap_w: float = 0.0
    heat_body_seal_w: float = 0.0
    temperature_heater_wall_k: float | None = None
    temperature_cooler_wall_k: float | None = None
    temperature_drop_heater_wall_k: float | None = None
    temperature_drop_cooler_wall_k: float | None = None
    heat_wall_expansion_w: float = 0.0
    heat_wall_compression_w: float = 0.0
    power_hysteresis_gas_spring_w: float = 0.0
    power_hysteresis_bounce_w: float = 0.0

    def to_dict(self) -> dict:
        return asdict(self)


def fundamental(t: np.ndarray, x: np.ndarray, period: float) -> complex:
    """Complex amplitude of the fundamental, ``(2/T) int x e^{-i w t} dt`` (trapezoid)."""
    w = 2.0 * math.pi / period
    return complex(2.0 / period * np.trapezoid(x * np.exp(-1j * w * (t - t[0])), t))


def _mean(t: np.ndarray, x: np.ndarray, period: float) -> float:
    return float(np.trapezoid(x, t) / period)


def _ratio(a: float, b: float) -> float | None:
    return a / b if b != 0.0 and math.isfinite(a / b) else None


def space_masses(model: NodalModel, ys: np.ndarray) -> dict[str, np.ndarray]:
    """Gas mass in each space (expansion, heater, regenerator, cooler, compression) per sample."""
    nh, nr, nk = (int(model.ip[k]) for k in (lay.I_NH, lay.I_NR, lay.I_NK))
    m = ys[:, : model.n_cells]
    bounds = np.cumsum([0, 1, nh, nr, nk, 1])
    spaces = ("expansion", "heater", "regenerator", "cooler", "compression")
    return {s: m[:, bounds[i]:bounds[i + 1]].sum(axis=1) for i, s in enumerate(spaces)}


def wall_leak(model: NodalModel) -> float:
    """Heat (W) the regenerator housing and the cylinder and displacer walls conduct past the
    gas, hot to cold."""
    if not conduction_on(model.options):
        return 0.0
    e = model.engine
    return conduction_paths(e).bypass * (e.hot_temperature - e.cold_temperature)


def output_power(model: NodalModel, acc: np.ndarray) -> float:
    """The power an efficiency divides by the heat in: the useful (load) power of a free or
    driven machine; the indicated power of a kinematic run, where no load is modelled and
    the prescribed motion delivers the gas's work."""
    if model.scal[lay.S_MODE] == lay.MODE_KINEMATIC:
        return acc[lay.A_WE] + acc[lay.A_WC]
    return acc[lay.A_USEFUL]


def summarize(model: NodalModel, index: int, t0: float, t1: float, y_start: np.ndarray,
              y_end: np.ndarray, ts: np.ndarray, ys: np.ndarray) -> CycleSummary:
    """Summary of the cycle from ``(t0, y_start)`` to ``(t1, y_end)`` with interior samples."""
    period = t1 - t0
    oc, ome, ot = model.offset("acc"), model.offset("mech"), model.offset("matrix")
    acc = (y_end[oc:oc + lay.NACC] - y_start[oc:oc + lay.NACC]) / period
    t_all = np.concatenate(([t0], ts, [t1]))
    y_all = np.vstack((y_start, ys, y_end))
    c_p, c_d, c_c = (fundamental(t_all, y_all[:, ome + k], period)
                     for k in (lay.M_YP, lay.M_YD, lay.M_XC))
    xp, xd = abs(c_p), abs(c_d)
    phase = math.degrees(np.angle(c_d / c_p)) if xp > 1e-12 * max(xd, 1e-30) else None
    gas_in = acc[lay.A_QE] + acc[lay.A_QH]
    gas_out = -(acc[lay.A_QK] + acc[lay.A_QC])
    walls = wall_leak(model) + acc[lay.A_SHUTTLE] + acc[lay.A_APPENDIX]  # past the gas
    heat_in = gas_in + acc[lay.A_QCOND_H] + walls
    heat_out = gas_out + acc[lay.A_QCOND_K] + walls
    indicated = acc[lay.A_WE] + acc[lay.A_WC]
    closure = _ratio(gas_in - gas_out + acc[lay.A_QR] + acc[lay.A_HLEAK] - indicated, heat_in)
    masses = space_masses(model, y_all)
    p_c = compression_pressure(model, y_all, t_all)
    p_gs, p_b = spring_pressures(model, y_all, t_all)
    nr = int(model.ip[lay.I_NR])
    osp, nsp = model.offset("springs"), int(model.ip[lay.I_NSPR])
    return CycleSummary(
        index=index, time_s=t1, period_s=period, frequency_hz=1.0 / period,
        piston_amplitude_m=xp, displacer_amplitude_m=xd, casing_amplitude_m=abs(c_c),
        piston_mean_position_m=_mean(t_all, y_all[:, ome + lay.M_YP], period),
        displacer_mean_position_m=_mean(t_all, y_all[:, ome + lay.M_YD], period),
        stroke_ratio=_ratio(xd, xp), phase_deg=phase,
        power_expansion_w=acc[lay.A_WE], power_compression_w=acc[lay.A_WC],
        power_indicated_w=indicated, power_load_w=acc[lay.A_LOAD], power_useful_w=acc[lay.A_USEFUL],
        power_dissipated_w=acc[lay.A_DISS], power_mechanical_loss_w=acc[lay.A_MECH],
        heat_expansion_w=acc[lay.A_QE], heat_heater_w=acc[lay.A_QH],
        heat_regenerator_w=acc[lay.A_QR], heat_cooler_w=acc[lay.A_QK],
        heat_compression_w=acc[lay.A_QC], heat_in_w=heat_in, heat_out_w=heat_out,
        heat_conduction_w=acc[lay.A_QCOND_H] + wall_leak(model),
        efficiency=_ratio(output_power(model, acc), heat_in), energy_closure=closure,
        pressure_mean_pa=float(np.trapezoid(p_c, t_all) / period),
        pressure_amplitude_pa=0.5 * float(p_c.max() - p_c.min()),
        mass_total_kg=float(y_end[: model.n_cells].sum()),
        mass_min={k: float(v.min()) for k, v in masses.items()},
        mass_mean={k: float(np.trapezoid(v, t_all) / period) for k, v in masses.items()},
        mass_max={k: float(v.max()) for k, v in masses.items()},
        matrix_temperatures_k=[float(v) for v in y_end[ot:ot + nr]],
        power_springs_w=acc[lay.A_SPRING], heat_leak_w=acc[lay.A_HLEAK],
        gas_spring_pressure_mean_pa=float(np.trapezoid(p_gs, t_all) / period),
        bounce_pressure_mean_pa=float(np.trapezoid(p_b, t_all) / period),
        mass_springs_kg=float(y_end[osp:osp + nsp].sum()),
        temperature_expansion_k=_mean(t_all, gas_temperature(model, y_all, 0), period),
        temperature_compression_k=_mean(t_all, gas_temperature(model, y_all, model.n_cells - 1),
                                        period),
        enthalpy_regenerator_hot_w=acc[lay.A_HREG_H],
        enthalpy_regenerator_cold_w=acc[lay.A_HREG_K],
        power_seal_leakage_w=acc[lay.A_SEAL], power_seal_drag_w=seal_drag(model, y_all, t_all),
        heat_shuttle_w=acc[lay.A_SHUTTLE], heat_appendix_gap_w=acc[lay.A_APPENDIX],
        heat_body_seal_w=acc[lay.A_BODY_SEAL], **wall_temperatures(model, acc),
        **wall_heats(model, acc),
    )


def wall_temperatures(model: NodalModel, acc: np.ndarray) -> dict[str, float | None]:
    """Cycle-mean gas-side wall temperatures of heater and cooler and their drops from the
    source (sink): ``T_s -/+ Q/G`` with ``Q`` the exchanger's mean heat to (from) its gas
    and ``G`` the cells' source-to-wall conductance (exact for the quasi-steady wall, whose
    heat flow is ``G (T_s - T_w)`` at every instant); None with an external fluid."""
    n, nh, nk = (int(model.ip[k]) for k in (lay.I_N, lay.I_NH, lay.I_NK))
    out = {}
    for name, cols, q, sign in (("heater", range(1, 1 + nh), acc[lay.A_QH], 1.0),
                                ("cooler", range(n - 1 - nk, n - 1), acc[lay.A_QK], -1.0)):
        c = model.cell
        if any(c[lay.C_WALL, i] != lay.WALL_FIXED for i in cols):
            out[f"temperature_{name}_wall_k"] = out[f"temperature_drop_{name}_wall_k"] = None
            continue
        g = sum(c[lay.C_GWALL, i] for i in cols)
        drop = sign * q / g if g > 0.0 else 0.0
        out[f"temperature_{name}_wall_k"] = float(c[lay.C_TWALL, cols[0]]) - sign * drop
        out[f"temperature_drop_{name}_wall_k"] = drop
    return out


def wall_heats(model: NodalModel, acc: np.ndarray) -> dict[str, float]:
    """The gas spaces' wall heats (W) of the cycle's integrals (:class:`CycleSummary`)."""
    n = model.n_cells
    spaces = [model.cell[lay.C_HT, i] == lay.HT_SPACE for i in (0, n - 1)]
    return {"heat_wall_expansion_w": acc[lay.A_QE] if spaces[0] else 0.0,
            "heat_wall_compression_w": -acc[lay.A_QC] if spaces[1] else 0.0,
            "power_hysteresis_gas_spring_w": acc[lay.A_WALL_GS],
            "power_hysteresis_bounce_w": acc[lay.A_WALL_B]}


def seal_drag(model: NodalModel, ys: np.ndarray, ts: np.ndarray) -> float:
    """Mean power (W) of the seals' Couette drag, ``c_p mean(v_p^2) + c_d mean(v_d^2)``."""
    if not loss_on(model.engine, model.options, "seal_drag"):
        return 0.0
    paths = seal_paths(model.engine)
    vp, vd = velocities(model, ys, ts)
    period = ts[-1] - ts[0]
    return (paths.piston_drag * _mean(ts, vp * vp, period)
            + paths.rod_drag * _mean(ts, vd * vd, period))


def gas_temperature(model: NodalModel, ys: np.ndarray, cell: int) -> np.ndarray:
    """Gas temperature of one cell per sample, ``T = U / (m c_v)`` (its nominal temperature
    in an isothermal cell)."""
    m = ys[:, cell]
    if model.cell[lay.C_ISO, cell] != 0.0:
        return np.full_like(m, model.cell[lay.C_TNOM, cell])
    return ys[:, model.n_cells + cell] / (m * model.scal[lay.S_CV])


def positions(model: NodalModel, ys: np.ndarray, ts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(y_p, y_d)`` of each sample (prescribed motions exact, from the time)."""
    return _bodies(model, ys, ts, 0)


def velocities(model: NodalModel, ys: np.ndarray, ts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(v_p, v_d)`` of each sample (prescribed motions exact, from the time)."""
    return _bodies(model, ys, ts, 1)


def _bodies(model: NodalModel, ys: np.ndarray, ts: np.ndarray,
            order: int) -> tuple[np.ndarray, np.ndarray]:
    """Piston and displacer positions (``order`` 0) or velocities (1) of each sample: the
    states in the free mode, the prescribed sinusoids ``X w^order sin(wt - phi + order
    pi/2)`` (piston locked when driven) otherwise."""
    scal = model.scal
    ome = model.offset("mech")
    rows = (lay.M_YP, lay.M_YD) if order == 0 else (lay.M_VP, lay.M_VD)
    yp, yd = ys[:, ome + rows[0]], ys[:, ome + rows[1]]
    if scal[lay.S_MODE] != lay.MODE_FREE:
        w = scal[lay.S_OMEGA]
        scale, shift = w**order, 0.5 * math.pi * order
        yd = scal[lay.S_XD] * scale * np.sin(w * ts + shift) if scal[lay.S_XD] else yd
        yp = (scal[lay.S_XP] * scale * np.sin(w * ts - scal[lay.S_PHI] + shift)
              if scal[lay.S_MODE] == lay.MODE_KINEMATIC else 0.0 * yp)
    return yp, yd


def spring_pressures(model: NodalModel, ys: np.ndarray,
                     ts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Gas-spring and bounce pressures of each sample (the laws of ``rhs.springs``)."""
    scal = model.scal
    yp, yd = positions(model, ys, ts)
    out = []
    for v0, area, y, p0, nx, rho0, k in (
            (scal[lay.S_VGS0], scal[lay.S_AR], yd, scal[lay.S_PGS0], scal[lay.S_NGS],
             scal[lay.S_RHO_GS0], lay.SP_GS),
            (scal[lay.S_VB0], scal[lay.S_AP], yp, scal[lay.S_PB0], scal[lay.S_NB],
             scal[lay.S_RHO_B0], lay.SP_B)):
        vol = v0 - area * y
        if model.leaks:
            p = p0 * (ys[:, model.offset("springs") + k] / (vol * rho0)) ** nx
        else:
            p = p0 * (v0 / vol) ** nx
        if int(model.ip[lay.I_NSPS]) > 0:  # the entropy factor of the wall heat transfer
            p = p * ys[:, int(model.ip[lay.I_OSPS]) + k]
        out.append(p)
    return out[0], out[1]


def compression_pressure(model: NodalModel, ys: np.ndarray, ts: np.ndarray) -> np.ndarray:
    """Compression-space pressure of each sample (ideal or virial gas law), vectorized."""
    n, cell, scal = model.n_cells, model.cell, model.scal
    yp, yd = positions(model, ys, ts)
    vol = cell[lay.C_V0, n - 1] + cell[lay.C_DVP, n - 1] * yp + cell[lay.C_DVD, n - 1] * yd
    m = ys[:, n - 1]
    temp = gas_temperature(model, ys, n - 1)
    rho = m / vol
    return rho * scal[lay.S_R] * temp * (1.0 + scal[lay.S_B] * rho)


def steady_metrics(model: NodalModel, s: CycleSummary) -> np.ndarray:
    """Quantities whose cycle-to-cycle change decides the periodic steady state, made
    dimensionless: frequency, amplitudes, phase (with centering ports: mean positions),
    expansion/compression/heater/cooler powers and regenerator matrix temperatures."""
    e = model.engine
    lim = max(e.piston.stroke_limit, e.displacer.stroke_limit)
    power = max(abs(s.power_expansion_w), abs(s.power_compression_w), 1e-12)
    values = [s.frequency_hz / model.frequency_estimate, s.piston_amplitude_m / lim,
              s.displacer_amplitude_m / lim, (s.phase_deg or 0.0) / 180.0]
    if model.centres:  # centering moves the mean positions slowly
        values += [s.piston_mean_position_m / lim, s.displacer_mean_position_m / lim]
    values += [v / power for v in (s.power_expansion_w, s.power_compression_w,
                                   s.heat_heater_w, s.heat_cooler_w)]
    dt = e.hot_temperature - e.cold_temperature
    values += [t / dt for t in s.matrix_temperatures_k]
    return np.array(values)


def scaled_change(model: NodalModel, prev: CycleSummary, cur: CycleSummary) -> np.ndarray:
    """Signed change of the steady metrics between two cycles, each relative to its size."""
    a, b = steady_metrics(model, prev), steady_metrics(model, cur)
    size = np.maximum(np.abs(b), 1e-3)
    size[3] = 1.0  # phase: relative to 180 degrees
    if model.centres:
        size[4:6] = 1.0  # mean positions: relative to the stroke limit
    return (b - a) / size


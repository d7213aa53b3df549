"""Where the lumped and the nodal model part, one law at a time, at one motion.

Both solvers are evaluated at the same prescribed motion, the lumped model's own steady
state (``freepiston steady ENGINE``, elements ``all``): the nodal model driven
kinematically through it (time domain, to its periodic state), the lumped model
evaluated there (its exchanger balance, Eqs. 43-44, solved for the gas temperatures at
that motion). From matched physics to full physics one law is switched on per rung, in
both solvers where both have it, so each row's change of the gap is that law's lumping.

Columns: heat in; the gas's indicated power at the working spaces (lumped: ``W_t`` less
its flow dissipation ``W_flow``, the friction's mean power on the bodies: the work the
space pressures ``p_w +- dp/2`` do; nodal: ``oint p_e dV_e + oint p_c dV_c``); the flow
dissipation; their ratio; the mean pressure and the pressure amplitude of the
fundamental (lumped: ``|p_hat|`` of the circuit-mean pressure; nodal: the mean of the
expansion and compression spaces' fundamentals); the mean gas temperatures of heater,
cooler and working spaces (nodal: time means of the cells, averaged over the exchanger's
cells; lumped: ``T_wh``, ``T_wk``, ``T_e``, ``T_c``).

    PYTHONPATH=src python benchmarks/lumping_ladder.py [ENGINE ...] [--fine]

``--fine`` adds full physics on the nodal grids 1/16/1, 3/32/3 and 8/64/8 (minutes).
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np
from scipy.optimize import root

from freepiston import load_engine
from freepiston.engine.loading import cell_overrides
from freepiston.linearized.elements import ELEMENT_NAMES
from freepiston.linearized.kernel import O
from freepiston.linearized.solver import machine, steady
from freepiston.nodal import NodalOptions, simulate

MATCHED = "gas,gas_spring,bounce,pressure_drop,load,adiabatic,gas_inertia"
HEAT = MATCHED + ",heat_transfer,thermal_lag"
FRICTION = ",friction_state,passage_flows"
# the driven nodal model keeps its charge (its springs sealed, its bodies centred): the
# lumped model's shared charge (charge_exchange) is compared at the operating point instead
ALL_BUT_SHARED_CHARGE = ",".join(n for n in ELEMENT_NAMES if n != "charge_exchange")
OFF = dict(conduction=False, seals=False, seal_drag=False, shuttle=False, appendix_gap=False,
           exchanger_walls=False, body_seal=False, wall_heat_transfer=False)
# label, lumped elements, nodal options
RUNGS = (
    ("matched (ideal exchangers, lumped dp law)", MATCHED, dict(physics="matched")),
    ("+ per-cell friction", MATCHED, dict(thermal="ideal", **OFF)),
    ("+ finite heat transfer", HEAT, dict(OFF)),
    ("+ lumped friction at the gas state", HEAT + ",friction_state", dict(OFF)),
    ("+ each passage at its own flow", HEAT + FRICTION, dict(OFF)),
    ("+ static conduction", HEAT + FRICTION + ",conduction", {**OFF, "conduction": None}),
    ("+ working-space walls", HEAT + FRICTION + ",conduction,wall_heat_transfer",
     {**OFF, "conduction": None, "wall_heat_transfer": None}),
    ("full (every element but the shared charge)", ALL_BUT_SHARED_CHARGE, {}),
)
FINE = tuple((f"full, nodal grid {h}/{r}/{k}", "all",
              dict(heater_cells=h, regenerator_cells=r, cooler_cells=k))
             for h, r, k in ((1, 16, 1), (3, 32, 3), (8, 64, 8)))


def lumped_at(engine, elements: str, state: tuple) -> dict:
    """The lumped model at the motion ``state = (X_p, r, phi, omega)``: its exchanger
    temperatures from Eqs. (43)-(44) at that motion."""
    m = machine(engine, elements)
    xp, r, phi, omega = state
    twh, twk = m.t_hot, m.t_cold
    if m.heat:
        def residual(u):
            m.evaluate(xp, r, phi, omega, u[0] * m.t_hot, u[1] * m.t_cold)
            return m.heat_balance(u[0] * m.t_hot, u[1] * m.t_cold)
        sol = root(residual, [0.95, 1.05], tol=1e-12)
        twh, twk = sol.x[0] * m.t_hot, sol.x[1] * m.t_cold
    o = m.evaluate(xp, r, phi, omega, twh, twk).copy()
    flow = o[O.W_flow]
    yph = o[O.Yp] * complex(math.cos(o[O.theta]), -math.sin(o[O.theta]))
    p_hat = o[O.b_w] * (complex(o[O.P_p], o[O.P_p_im]) * yph
                        + complex(o[O.P_d], o[O.P_d_im]) * o[O.Yd])
    return dict(heat_in=o[O.Q_h] + o[O.Q_cond] + o[O.Q_shu] + o[O.Q_app],
                expansion=o[O.W_e], regenerator=o[O.Q_rg] * (1.0 - o[O.eps_rg]),
                indicated=o[O.W_e] - o[O.W_c] - flow, flow=flow,
                p_mean=o[O.p_w0] * o[O.a_w], p_amp=abs(p_hat),
                t_h=twh, t_k=twk, t_e=o[O.T_e], t_c=o[O.T_c])


def nodal_at(engine, options: dict, motion: dict) -> dict:
    """The nodal model driven through ``motion`` to its periodic state."""
    res = simulate(engine, NodalOptions(mode="kinematic", max_cycles=400, **motion, **options))
    if res.status != "ok":
        raise RuntimeError(f"nodal run: {res.status}: {res.message}")
    f = res.final
    t, col = res.series.time, res.series.columns
    w = 2 * math.pi * motion["frequency"]
    last = t >= t[-1] - 1.0 / motion["frequency"]
    tt = t[last]

    def mean(name):
        return float(np.trapezoid(col[name][last], tt) / (tt[-1] - tt[0]))

    def fundamental(name):
        return 2 * np.trapezoid(col[name][last] * np.exp(-1j * w * tt), tt) / (tt[-1] - tt[0])

    p_amp = abs(fundamental("pressure_expansion_pa") + fundamental("pressure_compression_pa")) / 2

    def exchanger(kind):  # the mean over the exchanger's cells
        return float(np.mean([mean(k) for k in col if k.startswith(f"temperature_{kind}_")]))

    return dict(heat_in=f.heat_in_w, expansion=f.power_expansion_w,
                regenerator=f.enthalpy_regenerator_hot_w, indicated=f.power_indicated_w,
                flow=f.power_dissipated_w, p_mean=f.pressure_mean_pa, p_amp=float(p_amp),
                t_h=exchanger("heater"), t_k=exchanger("cooler"),
                t_e=f.temperature_expansion_k, t_c=f.temperature_compression_k)


CONVERGED = ((1, 4, 1), (4, 32, 4), (8, 64, 8))  # the full model by harmonic balance


def converged_rows(engine, lin: dict, motion: dict) -> list[str]:
    """The full nodal model at ``motion`` by harmonic balance (N = 8) on each grid of
    :data:`CONVERGED` against the lumped model's ``lin``: heat in, indicated power and
    their ratio (the rungs' stepping takes minutes on the fine grids)."""
    from freepiston.harmonic import HarmonicOptions, find_periodic_state

    head = ["| nodal grid (full, harmonic balance) | Q_in W | W_ind W | W_ind/Q_in |",
            "|---|---|---|---|"]
    rows = []
    for h, r, k in CONVERGED:
        state = find_periodic_state(engine, HarmonicOptions(
            harmonics=8, stability=False, mode="kinematic", heater_cells=h,
            regenerator_cells=r, cooler_cells=k, **motion))
        f = state.summary
        nl = dict(heat_in=f.heat_in_w, indicated=f.power_indicated_w)
        nl["eff"] = nl["indicated"] / nl["heat_in"]
        cells = [f"{lin[q]:.4g} / {nl[q]:.4g} ({100 * (lin[q] / nl[q] - 1):+.1f} %)"
                 for q in ("heat_in", "indicated", "eff")]
        rows.append(f"| {h}/{r}/{k} ({state.status}) | " + " | ".join(cells) + " |")
    return [*head, *rows, ""]


def lumped_forces(engine, elements: str, state: tuple) -> dict:
    """The lumped model's gas forces at the motion ``state = (X_p, r, phi, omega)`` (its
    exchanger temperatures solved at that motion): for each body the stiffness ``-Re(F/y)``
    (N/m) and the power ``w Im(F conj(y))/2`` (W) of the working gas, the springs and the
    circuit's friction and inertia on it (the mechanical parts and the load left out, as
    the nodal balance leaves them), and the heat in."""
    from freepiston.linearized import kernel as kn
    from freepiston.linearized import parameters as par_index

    lumped = lumped_at(engine, elements, state)
    m = machine(engine, elements)
    xp, r, phi, omega = state
    o = m.evaluate(xp, r, phi, omega, lumped["t_h"], lumped["t_k"])
    par = m.par
    k, c, _ = kn.relative_stiffness_damping(par, o)
    dk, dc = kn.spring_wall_terms(par, omega, o)
    k = k + dk
    c = c + dc + kn.gas_hysteresis_damping(par, omega, o) + kn.seal_leakage_damping(par, omega, o)
    k[0, 0] -= o[O.b_ldS] * o[O.S_ld] + par[par_index.KPM]
    k[1, 1] -= par[par_index.KDM]
    c[0, 0] -= par[par_index.CPM]
    c[1, 1] -= par[par_index.CDM]
    y = np.array([o[O.Yp] * complex(math.cos(o[O.theta]), -math.sin(o[O.theta])), o[O.Yd]])
    force = -(k + 1j * omega * c - omega**2 * kn.gas_inertia_matrix(par, o)) @ y
    out = {"heat_in": lumped["heat_in"]}
    for i, body in enumerate(("piston", "displacer")):
        out[f"k_{body}"] = -(force[i] / y[i]).real
        out[f"w_{body}"] = 0.5 * omega * (force[i] * np.conj(y[i])).imag
    return out


def _pct(a: float, b: float) -> str:
    return f"{100 * (a / b - 1):+.1f} %"


def operating_point_rows(name: str) -> list[str]:
    """At the nodal model's own operating point (the file's grid, harmonic balance): its
    bodies' mean positions, the gas forces on them with the motion imposed about the
    centres, and the lumped model's at the same motion (every element: centred, as Eqs.
    23-24 assume, its springs sharing the working gas's charge)."""
    from freepiston.harmonic import HarmonicOptions, find_periodic_state
    from freepiston.harmonic.balance import body_balance
    from freepiston.physics.loads import equivalent_load

    engine = load_engine(name)
    free = find_periodic_state(engine, HarmonicOptions(stability=False))
    s = free.summary
    f, phase = 1.0 / free.period, math.radians(s.phase_deg)
    w = 2 * math.pi * f
    motion = dict(frequency=f, piston_amplitude=s.piston_amplitude_m,
                  displacer_amplitude=s.displacer_amplitude_m, phase=phase)
    centred = find_periodic_state(engine, HarmonicOptions(stability=False, mode="kinematic",
                                                          **motion))
    bal = body_balance(engine, centred)
    lin = lumped_forces(engine, "all", (s.piston_amplitude_m,
                                        s.displacer_amplitude_m / s.piston_amplitude_m, phase,
                                        w))
    load = equivalent_load(engine.load, w)
    k_free = {"piston": engine.piston.mass * w**2 - engine.piston.spring_stiffness
              - load.stiffness,
              "displacer": engine.displacer.mass * w**2 - engine.displacer.spring_stiffness}
    mean = {b: free.content[f"{b}_m"]["mean"] for b in ("piston", "displacer")}
    lines = [f"**{name}**, the nodal operating point: {f:.4g} Hz, X_p "
             f"{1e3 * s.piston_amplitude_m:.4g} mm, X_d {1e3 * s.displacer_amplitude_m:.4g} mm, "
             f"{s.phase_deg:.4g} deg; mean positions: piston {1e3 * mean['piston']:+.3g} mm, "
             f"displacer {1e3 * mean['displacer']:+.3g} mm", "",
             "| at this motion | nodal, free (its mean positions) | nodal, centred | lumped "
             "(centred) | lumped - nodal free | lumped - nodal centred |",
             "|---|---|---|---|---|---|"]
    for body in ("piston", "displacer"):
        nl = bal[body]
        k_lin = lin[f"k_{body}"]
        lines.append(f"| {body}: gas stiffness (N/m) | {k_free[body]:.0f} | "
                     f"{nl.gas_stiffness_n_per_m:.0f} | {k_lin:.0f} | "
                     f"{_pct(k_lin, k_free[body])} | {_pct(k_lin, nl.gas_stiffness_n_per_m)} |")
        lines.append(f"| {body}: power from the gas (W) | - | {nl.gas_power_w:.0f} | "
                     f"{lin[f'w_{body}']:.0f} | - | {_pct(lin[f'w_{body}'], nl.gas_power_w)} |")
    q_c = centred.summary.heat_in_w
    lines.append(f"| heat in (W) | {s.heat_in_w:.0f} | {q_c:.0f} | {lin['heat_in']:.0f} | "
                 f"{_pct(lin['heat_in'], s.heat_in_w)} | {_pct(lin['heat_in'], q_c)} |")
    return [*lines, ""]


COLUMNS = (("heat_in", "Q_in W", 1.0, "pct"), ("expansion", "W_e W", 1.0, "pct"),
           ("regenerator", "H_reg W", 1.0, "pct"), ("indicated", "W_ind W", 1.0, "pct"),
           ("flow", "W_flow W", 1.0, "pct"), ("eff", "W_ind/Q_in", 1.0, "pct"),
           ("p_mean", "p_mean MPa", 1e-6, "pct"), ("p_amp", "p_amp MPa", 1e-6, "pct"),
           ("t_h", "T_heater K", 1.0, "abs"), ("t_k", "T_cooler K", 1.0, "abs"),
           ("t_e", "T_e K", 1.0, "abs"), ("t_c", "T_c K", 1.0, "abs"))


def _row(label: str, lin: dict, nl: dict) -> str:
    cells = [label]
    for key, _, scale, kind in COLUMNS:
        a, b = lin[key] * scale, nl[key] * scale
        diff = f"{100 * (a / b - 1):+.1f} %" if kind == "pct" else f"{a - b:+.0f}"
        cells.append(f"{a:.4g} / {b:.4g} ({diff})")
    return "| " + " | ".join(cells) + " |"


def ladder(name: str, fine: bool, cells: str = "1/4/1") -> list[str]:
    """The rungs on the nodal grid ``cells`` (heater/regenerator/cooler), the fine rungs
    on theirs."""
    engine = load_engine(name, overrides=cell_overrides(cells))
    s = steady(engine, "all")
    state = (s.piston_amplitude_abs, s.amplitude_ratio_abs, s.phase_abs, s.omega)
    motion = dict(frequency=s.omega / (2 * math.pi), piston_amplitude=s.piston_amplitude,
                  displacer_amplitude=s.displacer_amplitude, phase=s.phase)
    lines = [f"### {name} at {motion['frequency']:.4g} Hz, X_p {1e3 * s.piston_amplitude:.4g} "
             f"mm, X_d {1e3 * s.displacer_amplitude:.4g} mm, {math.degrees(s.phase):.4g} deg",
             "", "lumped / nodal (lumped - nodal)", "",
             "| rung | " + " | ".join(c[1] for c in COLUMNS) + " |",
             "|---|" + "---|" * len(COLUMNS)]
    for label, elements, options in (*RUNGS, *(FINE if fine else ())):
        clock = time.perf_counter()
        lin, nl = lumped_at(engine, elements, state), nodal_at(engine, options, motion)
        for d in (lin, nl):
            d["eff"] = d["indicated"] / d["heat_in"]
        lines.append(_row(label, lin, nl))
        print(f"  [{name}: {label}: {time.perf_counter() - clock:.0f} s]", flush=True)
    return [*lines, "", *converged_rows(engine, lin, motion)]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("engines", nargs="*", default=["re1000", "spre"])
    ap.add_argument("--fine", action="store_true",
                    help="add the nodal grids 1/16/1, 3/32/3, 8/64/8")
    ap.add_argument("--cells", default="1/4/1", metavar="H/R/K",
                    help="the nodal grid of the rungs (default %(default)s: seconds a rung; "
                    "the bundled engines' own 4/32/4 takes minutes a rung by stepping)")
    args = ap.parse_args()
    for name in args.engines:
        print("\n".join(ladder(name, args.fine, args.cells)), flush=True)
        print("\n".join(operating_point_rows(name)), flush=True)


if __name__ == "__main__":
    main()

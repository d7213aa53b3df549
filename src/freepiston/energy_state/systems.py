"""Energy-state descriptions of the seed's systems and of the engine the nodal model integrates.

* :func:`lumped_chain` - seed 001 Figs. 4 and 10: ``n`` flow coordinates (displacement
  volumes ``V_i``, flows ``Q_i = V_i'``) between ``n + 1`` compliant lumps, closed by two
  pistons. Lump pressures ``p_k = c_k / K_k`` for linear compliances (Eq. 8, with ``c_k``
  the volume pushed into lump ``k``) or ``p_k = dE_k/dc_k`` for any stored energy ``E_k``.
* :func:`engine_mechanics` - piston, displacer and casing of the beta engine with the
  volume conventions of :mod:`freepiston.engine.model` (seed 000 Eqs. 1-4 with a mount).
* :func:`mass_flow_equation` - the flow equation of a lump in mass-flow form (seed 001
  Eq. 35), as the nodal model integrates it.
"""

from __future__ import annotations

import sympy as sp

from .lagrange import EnergyState, lagrange_equations, rayleigh_two_term, stored_energy, t


def _fn(name: str) -> sp.Function:
    return sp.Function(name, real=True)(t)


def lumped_chain(n: int, linear: bool = True) -> tuple[EnergyState, dict]:
    """Seed 001 Fig. 10: piston 1 | lump 0 | flow 1 | lump 1 | ... | flow n | lump n | piston 2.

    Piston 1 (mass ``M1``, area ``A1``, damping ``D1``, force ``f``) pushes ``A1 x1`` into
    lump 0; flow ``i`` carries ``V_i`` from lump ``i-1`` to lump ``i``; piston 2 retreats
    by ``A2 x2`` from lump ``n``. Flow ``i`` has inertance ``I_i`` (Eq. 6: ``rho L/A``) and a
    two-term resistance ``R_i Q + S_i Q|Q|`` (Eq. 15 plus a turbulent term).
    Returns the system and its symbols.
    """
    if n < 1:
        raise ValueError("the chain needs at least one flow coordinate")
    x1, x2 = _fn("x1"), _fn("x2")
    vol = [_fn(f"V{i}") for i in range(1, n + 1)]
    m1, m2, a1, a2, d1, d2, f = sp.symbols("M1 M2 A1 A2 D1 D2 f", real=True)
    inert = sp.symbols(f"I1:{n + 1}", positive=True)
    res = sp.symbols(f"R1:{n + 1}", nonnegative=True)
    tur = sp.symbols(f"S1:{n + 1}", nonnegative=True)
    comp = sp.symbols(f"K0:{n + 1}", positive=True)
    pushed = [a1 * x1 - vol[0]] + [vol[i] - vol[i + 1] for i in range(n - 1)]
    pushed.append(vol[-1] - a2 * x2)
    pressures = sp.symbols(f"p0:{n + 1}", real=True)
    if linear:
        energies = [c**2 / (2 * k) for c, k in zip(pushed, comp, strict=True)]  # Eq. 14
    else:
        energies = [stored_energy(f"E{k}", pressures[k])(c) for k, c in enumerate(pushed)]
    qd = [sp.diff(v, t) for v in vol]
    coenergy = (m1 * sp.diff(x1, t) ** 2 / 2 + m2 * sp.diff(x2, t) ** 2 / 2
                + sum(i_ * q**2 / 2 for i_, q in zip(inert, qd, strict=True)))  # Eqs. 4, 7, 18
    dissipation = (d1 * sp.diff(x1, t) ** 2 / 2 + d2 * sp.diff(x2, t) ** 2 / 2
                   + sum(rayleigh_two_term(q, r, s) for q, r, s in zip(qd, res, tur,
                                                                     strict=True)))
    coords = (x1, *vol, x2)
    forces = (f,) + (0,) * n + (0,)  # Eqs. 29-31: the force acts on x1 only
    system = EnergyState(coords, coenergy, sum(energies), dissipation, forces)
    symbols = {"x1": x1, "x2": x2, "V": vol, "M1": m1, "M2": m2, "A1": a1, "A2": a2,
               "D1": d1, "D2": d2, "f": f, "I": inert, "R": res, "S": tur, "K": comp,
               "pushed": pushed, "p": pressures}
    return system, symbols


def lump_pressures(symbols: dict, linear: bool = True) -> list[sp.Expr]:
    """Pressure of each lump: ``c_k / K_k`` (Eq. 8) or the symbol ``p_k = dE_k/dc_k``."""
    if not linear:
        return list(symbols["p"])
    return [c / k for c, k in zip(symbols["pushed"], symbols["K"], strict=True)]


def chain_equations(n: int, linear: bool = True) -> tuple[list[sp.Expr], dict]:
    """Equations of motion of :func:`lumped_chain` (each ``= 0``) and its symbols."""
    system, symbols = lumped_chain(n, linear)
    return lagrange_equations(system), symbols


def engine_mechanics(fixed_casing: bool = False) -> tuple[EnergyState, dict]:
    """Piston, displacer and casing of the beta FPSE as an energy-state system.

    Coordinates ``y_p``, ``y_d`` (relative to the casing) and ``x_c``; kinetic energy
    ``M_p (y_p' + x_c')^2/2 + M_d (y_d' + x_c')^2/2 + M_c x_c'^2/2``; potential energy the
    gas energies ``E(V)`` of expansion space, compression space, gas spring and bounce
    space (``dE/dV = -p``) with the volumes of :mod:`freepiston.engine.model`, plus the
    springs; dissipation ``c_p y_p'^2/2 + c_d y_d'^2/2 + c_m x_c'^2/2``; the load force
    ``F_L`` acts between piston and casing (generalized force on ``y_p``).
    """
    yp, yd = _fn("y_p"), _fn("y_d")
    xc = sp.Integer(0) if fixed_casing else _fn("x_c")
    names = "M_p M_d M_c A_p A_d A_r k_p k_d k_m c_p c_d c_m F_L V_e0 V_c0 V_gs0 V_b0"
    s = dict(zip(names.split(), sp.symbols(names, real=True), strict=True))
    volumes = {
        "e": s["V_e0"] + s["A_d"] * yd,
        "c": s["V_c0"] + s["A_p"] * yp - (s["A_d"] - s["A_r"]) * yd,
        "gs": s["V_gs0"] - s["A_r"] * yd,
        "b": s["V_b0"] - s["A_p"] * yp,
    }
    pressures = {k: sp.Symbol(f"p_{k}", real=True) for k in volumes}
    # gas energy E_k(V) with dE/dV = -p_k: the face pressures appear directly
    energies = {k: stored_energy(f"E_{k}", -pressures[k]) for k in volumes}
    vc = sp.diff(xc, t)
    coenergy = (s["M_p"] * (sp.diff(yp, t) + vc) ** 2 / 2
                + s["M_d"] * (sp.diff(yd, t) + vc) ** 2 / 2 + s["M_c"] * vc**2 / 2)
    potential = (sum(energies[k](v) for k, v in volumes.items())
                 + s["k_p"] * yp**2 / 2 + s["k_d"] * yd**2 / 2 + s["k_m"] * xc**2 / 2)
    dissipation = (s["c_p"] * sp.diff(yp, t) ** 2 / 2 + s["c_d"] * sp.diff(yd, t) ** 2 / 2
                   + s["c_m"] * vc**2 / 2)
    coords = (yp, yd) if fixed_casing else (yp, yd, xc)
    forces = (s["F_L"], 0) if fixed_casing else (s["F_L"], 0, 0)
    system = EnergyState(coords, coenergy, potential, dissipation, forces)
    s.update({"y_p": yp, "y_d": yd, "x_c": xc, "volumes": volumes, "p": pressures})
    return system, s


def mass_flow_equation() -> tuple[sp.Expr, dict]:
    """Seed 001 Eq. (35) from Eq. (34): with ``Q = w / rho`` (average density) and
    ``I = rho L / A`` (Eq. 6), ``(L/A) w' + (R/rho) w + (S/rho^2) w|w| = p_up - p_down``.
    Returns ``w'`` and the symbols."""
    eqs, sym = chain_equations(1, linear=False)
    rho, length, area = sp.symbols("rho L A", positive=True)
    w = sp.Function("w", real=True)(t)
    vol = sym["V"][0]
    flow = eqs[1].subs(sym["I"][0], rho * length / area)
    flow = flow.subs(sp.diff(vol, t, 2), sp.diff(w, t) / rho).subs(sp.diff(vol, t), w / rho)
    w_dot = sp.solve(flow, sp.diff(w, t))[0]
    p_up, p_down = sym["p"]
    return sp.simplify(w_dot), {"w": w, "rho": rho, "L": length, "A": area, "p_up": p_up,
                                "p_down": p_down, "R": sym["R"][0], "S": sym["S"][0]}

"""Equations of motion by Lagrange's equation with a Rayleigh dissipation function (seed 001).

For generalized coordinates ``q_i`` with kinetic co-energy ``T*``, potential energy
``V``, Rayleigh dissipation function ``F`` and generalized forces ``Q_i``,

    d/dt (dL/dq_i') - dL/dq_i + dF/dq_i' = Q_i,      L = T* - V      (seed 001 Eq. 23).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import sympy as sp

t = sp.Symbol("t", real=True)


@dataclass(frozen=True)
class EnergyState:
    """Energy-state description of a system: ``T*``, ``V``, ``F`` and generalized forces."""

    coordinates: tuple[sp.Function, ...]
    coenergy: sp.Expr
    potential: sp.Expr
    dissipation: sp.Expr
    forces: tuple[sp.Expr, ...]

    @property
    def lagrangian(self) -> sp.Expr:
        return self.coenergy - self.potential


def lagrange_equations(system: EnergyState) -> list[sp.Expr]:
    """Left side minus right side of seed 001 Eq. (23) for every coordinate (``= 0``)."""
    lag = system.lagrangian
    velocities = [sp.diff(q, t) for q in system.coordinates]
    real = [sp.Symbol(f"_v{i}", real=True) for i in range(len(velocities))]
    # the dissipation may hold |q'|: differentiate it with respect to real velocity symbols
    diss = system.dissipation.subs(dict(zip(velocities, real, strict=True)))
    out = []
    for q, qd, v, force in zip(system.coordinates, velocities, real, system.forces, strict=True):
        d_diss = sp.diff(diss, v).subs(dict(zip(real, velocities, strict=True)))
        term = sp.diff(sp.diff(lag, qd), t) - sp.diff(lag, q) + d_diss
        out.append(sp.simplify(term - force))
    return out


def solve_accelerations(equations: Sequence[sp.Expr],
                        coordinates: Sequence[sp.Function]) -> dict[sp.Expr, sp.Expr]:
    """Solve the (linear in the accelerations) equations of motion for ``q''``."""
    acc = [sp.diff(q, t, 2) for q in coordinates]
    sol = sp.solve(list(equations), acc, dict=True)
    if len(sol) != 1:
        raise ValueError("equations of motion do not determine the accelerations uniquely")
    return {a: sp.simplify(sol[0][a]) for a in acc}


class CubeAbsThird(sp.Function):
    """``|v|^3 / 3``, whose derivative is ``v |v|`` (kept unevaluated for clean derivatives)."""

    def fdiff(self, argindex: int = 1) -> sp.Expr:
        v = self.args[0]
        return v * sp.Abs(v)


def rayleigh_two_term(q_dot: sp.Expr, laminar: sp.Expr, turbulent: sp.Expr) -> sp.Expr:
    """Rayleigh function of ``dp = a Q + b Q|Q|``: ``F = a Q^2/2 + b |Q|^3/3`` (seed 001
    Eqs. 16-17 extended to the turbulent term), so that ``dF/dQ = a Q + b Q|Q|``."""
    return laminar * q_dot**2 / 2 + turbulent * CubeAbsThird(q_dot)


def stored_energy(name: str, force: sp.Symbol) -> type:
    """A stored-energy function ``E(c)`` with ``dE/dc = force`` (a pressure symbol): the
    potential energy of a lump for any equation of state, seed 001 Eq. (14) generalized."""

    def fdiff(self, argindex: int = 1) -> sp.Expr:
        return force

    return type(name, (sp.Function,), {"fdiff": fdiff})

"""Energy-state formulation (seed 001): equations of motion from co-energy, potential energy,
a Rayleigh dissipation function and generalized forces, by Lagrange's equation (SymPy).

See ``docs/energy_state.md``. The nodal solver integrates the equations derived here.
"""

from .lagrange import (
    EnergyState,
    lagrange_equations,
    rayleigh_two_term,
    solve_accelerations,
    stored_energy,
)
from .systems import (
    chain_equations,
    engine_mechanics,
    lump_pressures,
    lumped_chain,
    mass_flow_equation,
)

__all__ = [
    "EnergyState",
    "chain_equations",
    "engine_mechanics",
    "lagrange_equations",
    "lump_pressures",
    "lumped_chain",
    "mass_flow_equation",
    "rayleigh_two_term",
    "solve_accelerations",
    "stored_energy",
]

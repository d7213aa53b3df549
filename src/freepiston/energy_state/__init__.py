"""Energy-state formulation (seed 001): equations of motion from co-energy, potential energy,
a Rayleigh dissipation function and generalized forces, by Lagrange's equation (SymPy).

See ``docs/energy_state.md``. The nodal solver integrates the equations derived here;
``freepiston equations`` prints them. SymPy is optional (``freepiston[symbolic]``) and
imported on first use of a name below, so the command line starts without it.
"""

from __future__ import annotations

import importlib

_NAMES = {
    "EnergyState": "lagrange",
    "lagrange_equations": "lagrange",
    "rayleigh_two_term": "lagrange",
    "solve_accelerations": "lagrange",
    "stored_energy": "lagrange",
    "chain_equations": "systems",
    "engine_mechanics": "systems",
    "lump_pressures": "systems",
    "lumped_chain": "systems",
    "mass_flow_equation": "systems",
}

__all__ = sorted(_NAMES)


def __getattr__(name: str):
    if name not in _NAMES:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    return getattr(importlib.import_module(f".{_NAMES[name]}", __name__), name)

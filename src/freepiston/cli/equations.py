"""CLI of the energy-state derivation: ``freepiston equations``.

Prints the equations of motion that Lagrange's equation with a Rayleigh dissipation
function gives (seed 001 Eq. 23) for the engine's bodies, for a flow passage, or for
a chain of lumps, symbolically or with an engine's numbers put in. SymPy is imported
only here and in the derivation (an optional dependency, ``freepiston[symbolic]``).
"""

from __future__ import annotations

import argparse

from ..engine.kinematic import require_free_bodies
from ..errors import FreepistonError

SYSTEMS = ("mechanics", "flow", "chain")


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "equations", help="the equations of motion derived from the energy-state functions",
        description="Derive, by Lagrange's equation with co-energy, potential energy and a "
        "Rayleigh dissipation function (seed 001), the equations of motion of: the piston, "
        "displacer and casing of a beta engine (mechanics), the mass flow through one "
        "passage (flow), or a chain of N lumps between two pistons (chain). With ENGINE, "
        "the engine's masses, areas, springs and dampers (SI) are put into the mechanics.",
    )
    p.add_argument("engine", nargs="?", metavar="ENGINE",
                   help="bundled engine name or TOML path (mechanics only; default: symbolic)")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="PATH=VALUE",
                   help="override an engine field (repeatable)")
    p.add_argument("--system", choices=SYSTEMS, default="mechanics",
                   help="which system to derive (default: mechanics)")
    p.add_argument("--lumps", type=int, default=2, metavar="N",
                   help="flow coordinates of the chain (1 to 6, default 2)")
    p.add_argument("--latex", action="store_true", help="print LaTeX instead of plain text")
    p.set_defaults(func=run_equations)


def _sympy():
    try:
        import sympy
    except ImportError:  # pragma: no cover - depends on the installation
        raise FreepistonError("freepiston equations needs SymPy: "
                              "pip install 'freepiston[symbolic]'") from None
    return sympy


def engine_values(engine) -> dict[str, float]:
    """The mechanics symbols of :func:`~.systems.engine_mechanics` with an engine's SI values."""
    require_free_bodies(engine, "the equations of motion of the bodies")
    p, d, c = engine.piston, engine.displacer, engine.casing
    return {"M_p": p.mass, "M_d": d.mass, "M_c": c.mass, "A_p": p.area, "A_d": d.area,
            "A_r": d.rod_area, "k_p": p.spring_stiffness, "k_d": d.spring_stiffness,
            "k_m": c.mount_stiffness, "c_p": p.damping, "c_d": d.damping,
            "c_m": c.mount_damping,
            "V_e0": engine.expansion_space.mid_stroke_volume,
            "V_c0": engine.compression_space.mid_stroke_volume,
            "V_gs0": engine.gas_spring.mean_volume, "V_b0": engine.bounce_space.mean_volume}


def derived_equations(system: str, engine=None, lumps: int = 2) -> list[tuple[str, object]]:
    """``(label, expression = 0)`` of the chosen system's equations of motion."""
    from ..energy_state import (
        chain_equations,
        engine_mechanics,
        lagrange_equations,
        mass_flow_equation,
    )

    if system == "flow":
        w_dot, sym = mass_flow_equation()
        sp = _sympy()
        return [("mass flow", sp.Eq(sp.diff(sym["w"]), w_dot))]
    if system == "chain":
        if not 1 <= lumps <= 6:
            raise FreepistonError(f"--lumps: {lumps} is out of range; allowed: 1 to 6")
        eqs, sym = chain_equations(lumps)
        labels = ["x1", *(str(v.func) for v in sym["V"]), "x2"]
        return list(zip(labels, eqs, strict=True))
    fixed = engine is not None and engine.casing.fixed
    mech, sym = engine_mechanics(fixed_casing=fixed)
    eqs = lagrange_equations(mech)
    if engine is not None:
        values = {sym[k]: v for k, v in engine_values(engine).items()}
        eqs = [e.subs(values) for e in eqs]
    labels = ["y_p (piston)", "y_d (displacer)", "x_c (casing)"][:len(eqs)]
    return list(zip(labels, eqs, strict=True))


def run_equations(args: argparse.Namespace) -> int:
    sp = _sympy()
    engine = None
    if args.engine is not None:
        if args.system != "mechanics":
            raise FreepistonError(f"ENGINE {args.engine!r}: only --system mechanics takes an "
                                  "engine; the flow and chain equations are symbolic")
        from ..engine import load_engine, parse_overrides

        engine = load_engine(args.engine, overrides=parse_overrides(args.overrides))
    rows = derived_equations(args.system, engine, args.lumps)
    where = f" of {engine.name}" if engine is not None else ""
    print(f"Equations of motion{where} ({args.system}), from Lagrange's equation with a "
          "Rayleigh dissipation function (seed 001 Eq. 23), SI units:")
    show = sp.latex if args.latex else sp.sstr
    for label, expr in rows:
        lhs, rhs = (expr.lhs, expr.rhs) if isinstance(expr, sp.Equality) else (expr, 0)
        text = f"{show(lhs)} = {show(rhs)}"
        print(f"  {label}: {text}")
    return 0

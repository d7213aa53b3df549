"""Write an :class:`Engine` back to an engine file (plain SI numbers).

``load_engine(engine_to_raw(e)) == e`` for every engine: the canonical form
uses areas, volumes, tube count and diameter, and the mean pressure (a crank-driven
engine: its ``[kinematic]`` table instead of the bodies, spaces, springs and load).
"""

from __future__ import annotations

import math

from . import model as m
from .kinematic import SWEPT_FIELDS


def _body(b: m.Body, with_rod: bool) -> dict:
    out = {"mass": b.mass, "area": b.area, "spring_stiffness": b.spring_stiffness,
           "damping": b.damping, "stroke_limit": b.stroke_limit}
    if with_rod:
        out["rod_area"] = b.rod_area
    return out


def _exchanger(h: m.HeatExchanger) -> dict:
    out = {"tube_count": h.tube_count, "inner_diameter": h.inner_diameter, "length": h.length,
           "wall_temperature": h.wall_temperature,
           "turbulent_friction_factor": h.turbulent_friction_factor}
    if h.has_external_fluid:
        out["fluid_inlet_temperature"] = h.fluid_inlet_temperature
        out["fluid_heat_capacity_rate"] = h.fluid_heat_capacity_rate
    if h.wall is not None:
        w = h.wall
        out["wall_material"] = w.material.name
        for key, value in (("wall_thickness", w.thickness),
                           ("external_film_coefficient", w.film_coefficient),
                           ("external_conductance", w.external_conductance)):
            if value is not None:
                out[key] = value
    return out


def _gas_volume(g: m.GasVolume) -> dict:
    out = {"mean_volume": g.mean_volume, "model": g.model,
           "hysteresis_damping": g.hysteresis_damping, "temperature": g.temperature}
    if g.polytropic_index is not None:
        out["polytropic_index"] = g.polytropic_index
    if g.leak_time_constant is not None:
        out["leak_time_constant"] = g.leak_time_constant
    return out


def _load(load: m.Load) -> dict:
    if isinstance(load, m.DashpotLoad):
        return {"type": "dashpot", "damping": load.damping,
                "damping_exponent": load.damping_exponent, "stiffness": load.stiffness,
                "stiffness_exponent": load.stiffness_exponent}
    out = {"type": "alternator", "emf_constant": load.emf_constant,
           "coil_resistance": load.coil_resistance, "coil_inductance": load.coil_inductance,
           "resistance": load.resistance}
    if load.tuning_capacitance is not None:
        out["tuning_capacitance"] = load.tuning_capacitance
    return out


def engine_to_raw(e: m.Engine) -> dict:
    """The engine as a raw table of the file format, in SI."""
    casing = {"fixed": e.casing.fixed, "mount_stiffness": e.casing.mount_stiffness,
              "mount_damping": e.casing.mount_damping}
    if math.isfinite(e.casing.mass):
        casing["mass"] = e.casing.mass
    pressure_drop = {k: v for k, v in (("laminar", e.pressure_drop.laminar),
                                       ("turbulent", e.pressure_drop.turbulent)) if v is not None}
    r = e.regenerator
    free = e.drive is None  # a crank-driven engine: its [kinematic] table stands for the bodies
    bodies = {
        "piston": _body(e.piston, False), "displacer": _body(e.displacer, True),
        "casing": casing,
        "expansion_space": {"mid_stroke_volume": e.expansion_space.mid_stroke_volume},
        "compression_space": {"mid_stroke_volume": e.compression_space.mid_stroke_volume},
    } if free else {"kinematic": _drive(e.drive)}
    springs = {"gas_spring": _gas_volume(e.gas_spring),
               "bounce_space": _gas_volume(e.bounce_space)} if free else {}
    load = {"load": _load(e.load)} if free else {}
    return {
        "name": e.name, "description": e.description,
        "gas": {"species": e.gas.species, "mean_pressure": e.gas.mean_pressure,
                "real_gas": e.gas.real_gas},
        **bodies,
        "heater": _exchanger(e.heater),
        "regenerator": {"housing_area": r.housing_area, "length": r.length, "matrix": r.matrix,
                        "wire_diameter": r.wire_diameter, "porosity": r.porosity,
                        "material": r.material.name},
        "cooler": _exchanger(e.cooler),
        **springs, "pressure_drop": pressure_drop, **load,
        "solver": dict(vars(e.solver)),
        **({"conduction": _conduction(e.conduction)} if e.conduction != m.Conduction() else {}),
        **({"seals": {k: v for k, v in vars(e.seals).items() if v is not None}}
           if e.seals != m.Seals() else {}),
        **({"displacer_gap": dict(vars(e.displacer_gap))}
           if e.displacer_gap != m.DisplacerGap() else {}),
    }


def _drive(d: m.CrankDrive) -> dict:
    swept_d, swept_p = SWEPT_FIELDS[d.kind]
    return {"type": d.kind, "frequency": d.frequency, "phase": d.phase_deg,
            swept_d: d.displacer_swept_volume, swept_p: d.piston_swept_volume,
            "expansion_clearance_volume": d.expansion_clearance_volume,
            "compression_clearance_volume": d.compression_clearance_volume}


def _toml_value(value: object) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return repr(value)
    text = str(value).replace("\\", "\\\\").replace('"', '\\"')
    return f'"{text}"'


def engine_to_toml(e: m.Engine) -> str:
    """The engine as TOML text (SI numbers), loadable by ``load_engine``."""
    raw = engine_to_raw(e)
    lines = [f"{k} = {_toml_value(v)}" for k, v in raw.items() if not isinstance(v, dict)]
    for section, table in raw.items():
        if isinstance(table, dict):
            lines += ["", f"[{section}]"] + [f"{k} = {_toml_value(v)}" for k, v in table.items()]
    return "\n".join(lines) + "\n"


def _conduction(c) -> dict:
    out = {"matrix_factor": c.matrix_factor}
    for name in ("housing_wall_thickness", "cylinder_wall_thickness", "displacer_wall_thickness",
                 "wall_length"):
        if getattr(c, name) is not None:
            out[name] = getattr(c, name)
    for name in ("housing_material", "wall_material"):
        if getattr(c, name) is not None:
            out[name] = getattr(c, name).name
    return out

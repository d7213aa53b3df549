"""Read, override, validate and convert an engine file into an :class:`Engine`.

Every user mistake becomes one :class:`EngineInputError` naming the dotted field
path, the value given, and what is allowed, with a "did you mean" for misspelt
names. Physically impossible engines are refused here, before any solve.
"""

from __future__ import annotations

import difflib
import math
import tomllib
from collections.abc import Mapping, Sequence
from importlib import resources
from pathlib import Path

from ..errors import EngineInputError
from ..units import parse_quantity
from . import kinematic as kin
from . import model as m
from .plausibility import check_plausibility
from .schema import (
    ALTERNATOR_FIELDS,
    DASHPOT_FIELDS,
    RENAMED,
    REQUIRED,
    SECTIONS,
    TOP_LEVEL,
    Field,
)

MATERIALS = {
    # density kg/m^3, specific heat J/(kg K), conductivity W/(m K) at 300 K and its slope
    # W/(m K^2): Incropera et al., Fundamentals of Heat and Mass Transfer, Table A.1 (AISI
    # 304, pure Cu, pure Ni); the slopes fit the table within 2 % over 300-1000 K (304),
    # 300-800 K (Cu) and 300-600 K (Ni, whose Curie point bends the curve above)
    "stainless_steel": m.MatrixMaterial("stainless_steel", 7900.0, 477.0, 14.9, 0.0150),
    "copper": m.MatrixMaterial("copper", 8933.0, 385.0, 401.0, -0.070),
    "nickel": m.MatrixMaterial("nickel", 8900.0, 444.0, 90.7, -0.084),
}


# --- sources ----------------------------------------------------------------------
def bundled_engines() -> dict[str, Path]:
    """Names of the engines shipped with freepiston and their files."""
    folder = resources.files("freepiston") / "engines"
    return {Path(p.name).stem: Path(str(p)) for p in folder.iterdir() if p.name.endswith(".toml")}


def reference_engine_file(name: str) -> Path:
    """A reference input set shipped with freepiston but not bundled as an engine (e.g.
    ``re1000_2019``, the template of the SPRE-class sizing)."""
    path = Path(str(resources.files("freepiston") / "engines" / "reference" / f"{name}.toml"))
    if not path.is_file():
        raise EngineInputError("reference engine", name, "no such reference input set")
    return path


def read_engine_file(source: str | Path) -> tuple[dict, str]:
    """The raw TOML table of a bundled name or a file path, and a label for messages."""
    path = Path(source)
    bundled = bundled_engines()
    if str(source) in bundled and not path.exists():
        path = bundled[str(source)]
    if not path.is_file():
        allowed = f"a bundled engine ({', '.join(sorted(bundled))}) or a path to a TOML file"
        raise EngineInputError("ENGINE", str(source), allowed, _did_you_mean(str(source), bundled))
    try:
        return tomllib.loads(path.read_text(encoding="utf-8")), str(path)
    except tomllib.TOMLDecodeError as exc:
        raise EngineInputError(str(path), "file", f"is not valid TOML: {exc}") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise EngineInputError(str(path), "file", f"could not be read: {exc}") from None


def _did_you_mean(word: str, candidates) -> str:
    close = difflib.get_close_matches(word, list(candidates), n=1, cutoff=0.6)
    return f"did you mean {close[0]!r}?" if close else ""


# --- overrides --------------------------------------------------------------------
def parse_overrides(items: Sequence[str]) -> dict[str, object]:
    """``["load.resistance=2 ohm", "solver.max_cycles=50"]`` -> ``{path: value}``.

    A value that reads as a TOML literal (number, boolean, quoted text) is taken as
    that; anything else as text (so units need no quotes).
    """
    if isinstance(items, str) or not isinstance(items, Sequence):
        raise EngineInputError("--set", items, "a list of PATH=VALUE texts")
    out: dict[str, object] = {}
    for item in items:
        if not isinstance(item, str):
            raise EngineInputError("--set", item, "expected PATH=VALUE text")
        path, sep, text = item.partition("=")
        if not sep or not path.strip():
            raise EngineInputError("--set", item, "expected PATH=VALUE, e.g. load.resistance=2ohm")
        out[path.strip()] = _literal(text.strip())
    return out


CELL_FIELDS = ("solver.heater_cells", "solver.regenerator_cells", "solver.cooler_cells")


def cell_overrides(text: str | None) -> dict[str, int]:
    """``"4/32/4"`` (the command line's ``--cells H/R/K``) as the three ``solver``
    overrides (none for None); the schema checks each count's range."""
    if text is None:
        return {}
    parts = text.split("/")
    if len(parts) != 3 or not all(p.strip().isdigit() for p in parts):
        raise EngineInputError("--cells", text, "three whole cell counts heater/regenerator/"
                               "cooler, e.g. 1/4/1 or 4/32/4")
    return dict(zip(CELL_FIELDS, (int(p) for p in parts), strict=True))


def command_overrides(sets: Sequence[str], cells: str | None = None) -> dict[str, object]:
    """The command line's ``--set PATH=VALUE`` items and ``--cells H/R/K`` as one
    ``{dotted path: value}`` (``--cells`` wins over a ``--set`` of the same cell count)."""
    return {**parse_overrides(sets), **cell_overrides(cells)}


def _literal(text: str) -> object:
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text


def apply_overrides(raw: dict, overrides: Mapping[str, object]) -> dict:
    """A copy of ``raw`` with each dotted path set; unknown paths are refused."""
    out = {k: dict(v) if isinstance(v, dict) else v for k, v in raw.items()}
    top = {f.name for f in TOP_LEVEL}
    known = [f"{s}.{f.name}" for s, fs in SECTIONS.items() for f in fs] + sorted(top)
    for path, value in overrides.items():
        section, _, name = path.partition(".")
        if path in top:
            out[path] = value
        elif section in SECTIONS and name in {f.name for f in SECTIONS[section]}:
            out.setdefault(section, {})[name] = value
        else:
            _unknown_field(path, value, known, "not a field of the engine file")
    return out


def _unknown_field(path: str, value: object, known: Sequence[str],
                   reason: str = "unknown field") -> None:
    """Refuse a field the file format does not have: a renamed one says what to write."""
    if path in RENAMED:
        raise EngineInputError(path, value, RENAMED[path])
    name = path.rpartition(".")[2] if reason == "unknown field" else path
    raise EngineInputError(path, value, reason, _did_you_mean(name, known))


# --- field conversion ---------------------------------------------------------------
class _Table:
    """One table of the raw file, converting its fields on demand."""

    def __init__(self, section: str, data: object):
        if not isinstance(data, dict):
            raise EngineInputError(section, data, "expected a table [" + section + "]")
        self.section, self.data = section, data
        self.fields = {f.name: f for f in SECTIONS[section]}
        for key in data:
            if key not in self.fields:
                _unknown_field(f"{section}.{key}", data[key], list(self.fields))

    def path(self, name: str) -> str:
        return f"{self.section}.{name}"

    def has(self, name: str) -> bool:
        return name in self.data

    def get(self, name: str):
        f = self.fields[name]
        if name not in self.data:
            if f.default is REQUIRED:
                raise EngineInputError(self.path(name), None, f"missing required field; "
                                       f"{f.allowed()}")
            return f.default
        return convert(f, self.data[name], self.path(name))

    def one_of(self, *names: str) -> str:
        """The one field of ``names`` that is given (exactly one must be)."""
        given = [n for n in names if n in self.data]
        if len(given) != 1:
            value = {n: self.data[n] for n in given} if given else None
            raise EngineInputError(self.path(names[0]), value,
                                   f"give exactly one of {', '.join(names)}")
        return given[0]

    def reject(self, names, reason: str) -> None:
        for n in names:
            if n in self.data:
                raise EngineInputError(self.path(n), self.data[n], f"not allowed {reason}")


def convert(f: Field, value: object, path: str):
    """Check and convert one raw value of field ``f`` (SI for quantities)."""
    if f.kind == "quantity":
        number = parse_quantity(value, f.unit, path)
        _check_bounds(f, number, value, path)
        return number
    if f.kind == "int":
        if isinstance(value, bool) or not isinstance(value, int):
            raise EngineInputError(path, value, f.allowed())
        _check_bounds(f, value, value, path)
        return value
    if f.kind == "bool":
        if not isinstance(value, bool):
            raise EngineInputError(path, value, f.allowed())
        return value
    if f.kind == "choice":
        if value not in f.choices:
            raise EngineInputError(path, value, f.allowed(), _did_you_mean(str(value), f.choices))
        return value
    if not isinstance(value, str):
        raise EngineInputError(path, value, f.allowed())
    return value


def _check_bounds(f: Field, number: float, raw: object, path: str) -> None:
    too_low = f.low is not None and (number <= f.low if f.low_open else number < f.low)
    too_high = f.high is not None and (number >= f.high if f.high_open else number > f.high)
    if too_low or too_high:
        raise EngineInputError(path, raw, f.allowed())


# --- sections -------------------------------------------------------------------------
# fields of one section of which the file gives exactly one (the others are derived)
ALTERNATIVES = (("diameter", "area"), ("rod_diameter", "rod_area"),
                ("hydraulic_diameter", "wetted_area"), ("mid_stroke_volume", "mid_stroke_length"),
                ("mean_pressure", "charge_mass", "cycle_mean_pressure"))


def _area(t: _Table, diameter: str, area: str, default: float | None = None) -> float:
    if default is not None and not (t.has(diameter) or t.has(area)):
        return default
    name = t.one_of(diameter, area)
    value = t.get(name)
    return m.circle_area(value) if name == diameter else value


def _body(t: _Table) -> m.Body:
    rod = _area(t, "rod_diameter", "rod_area", 0.0) if "rod_area" in t.fields else 0.0
    return m.Body(
        mass=t.get("mass"), area=_area(t, "diameter", "area"), rod_area=rod,
        spring_stiffness=t.get("spring_stiffness"), damping=t.get("damping"),
        stroke_limit=t.get("stroke_limit"),
    )


def _exchanger(t: _Table) -> m.HeatExchanger:
    fluid = [t.has("fluid_inlet_temperature"), t.has("fluid_heat_capacity_rate")]
    if any(fluid) and not all(fluid):
        missing = "fluid_heat_capacity_rate" if fluid[0] else "fluid_inlet_temperature"
        raise EngineInputError(t.path(missing), None,
                               "give both fluid_inlet_temperature and fluid_heat_capacity_rate")
    length = t.get("length")
    if t.has("tube_count") or t.has("inner_diameter"):
        t.reject(("free_flow_area", "hydraulic_diameter", "wetted_area"),
                 "with tube_count/inner_diameter")
        count, diameter = t.get("tube_count"), t.get("inner_diameter")
        if count is None or diameter is None:
            raise EngineInputError(t.path("tube_count" if count is None else "inner_diameter"),
                                   None, "give both tube_count and inner_diameter")
    else:
        area = t.get("free_flow_area")
        if area is None:
            raise EngineInputError(t.path("free_flow_area"), None,
                                   "give tube_count and inner_diameter, or free_flow_area with "
                                   "hydraulic_diameter or wetted_area")
        second = t.one_of("hydraulic_diameter", "wetted_area")
        diameter = t.get(second) if second == "hydraulic_diameter" else (
            4.0 * area * length / t.get("wetted_area"))
        count = area / m.circle_area(diameter)
        if count < 1.0 - 1e-9:  # no passage of a given area has a larger hydraulic diameter
            raise EngineInputError(t.path(second), t.data[second],
                                   f"gives one passage wider than free_flow_area {area:.6g} m^2 "
                                   f"allows: a hydraulic diameter of at most "
                                   f"{math.sqrt(4.0 * area / math.pi):.6g} m")
    inlet = t.get("fluid_inlet_temperature")
    wall = t.get("wall_temperature")
    if wall is None:
        if inlet is None:
            raise EngineInputError(t.path("wall_temperature"), None,
                                   "missing: give wall_temperature or an external fluid")
        wall = inlet
    return m.HeatExchanger(
        tube_count=count, inner_diameter=diameter, length=length, wall_temperature=wall,
        fluid_inlet_temperature=inlet, fluid_heat_capacity_rate=t.get("fluid_heat_capacity_rate"),
        turbulent_friction_factor=t.get("turbulent_friction_factor"), wall=_exchanger_wall(t),
    )


WALL_PATH_FIELDS = ("wall_thickness", "external_film_coefficient", "external_conductance")


def _exchanger_wall(t: _Table) -> m.ExchangerWall | None:
    """The tube wall and outside film between the source (sink) at ``wall_temperature`` and
    the gas-side wall; None without them (the gas-side wall held at ``wall_temperature``)."""
    material = MATERIALS[t.get("wall_material")]  # a valid choice first
    if not any(t.has(n) for n in WALL_PATH_FIELDS):
        if t.has("wall_material"):
            raise EngineInputError(t.path("wall_material"), t.data["wall_material"],
                                   "needs wall_thickness (the tube wall it is the material of)")
        return None
    t.reject(("fluid_inlet_temperature", "fluid_heat_capacity_rate"),
             "with a wall path (wall_thickness, external_film_coefficient or "
             "external_conductance): the source is at wall_temperature")
    if t.has("external_film_coefficient"):
        t.reject(("external_conductance",), "with external_film_coefficient (give one)")
    return m.ExchangerWall(
        thickness=t.get("wall_thickness"), material=material,
        film_coefficient=t.get("external_film_coefficient"),
        external_conductance=t.get("external_conductance"))


def _regenerator(t: _Table) -> m.Regenerator:
    return m.Regenerator(
        housing_area=_area(t, "housing_diameter", "housing_area"), length=t.get("length"),
        matrix=t.get("matrix"), wire_diameter=t.get("wire_diameter"),
        porosity=t.get("porosity"), material=MATERIALS[t.get("material")],
    )


def _gas_volume(t: _Table, cold_temperature: float) -> m.GasVolume:
    model = t.get("model")
    index = t.get("polytropic_index")
    if model == "polytropic" and index is None:
        raise EngineInputError(t.path("polytropic_index"), None,
                               "required with model = 'polytropic'; expected a number in [1, 2]")
    if model != "polytropic":
        t.reject(("polytropic_index",), f"with model = {model!r}")
    temperature = t.get("temperature")
    return m.GasVolume(
        mean_volume=t.get("mean_volume"), model=model, polytropic_index=index,
        hysteresis_damping=t.get("hysteresis_damping"),
        temperature=cold_temperature if temperature is None else temperature,
        leak_time_constant=t.get("leak_time_constant"),
        wall_area=t.get("wall_area"), hydraulic_diameter=t.get("hydraulic_diameter"),
    )


def _load(t: _Table) -> m.Load:
    kind = t.get("type")
    if kind == "dashpot":
        t.reject(set(t.fields) - DASHPOT_FIELDS, "for a load of type 'dashpot'")
        damping = t.get("damping")
        if damping is None:
            raise EngineInputError(t.path("damping"), None, "required for a dashpot load")
        stiffness = t.get("stiffness")
        return m.DashpotLoad(
            damping=damping, damping_exponent=t.get("damping_exponent"),
            stiffness=0.0 if stiffness is None else stiffness,
            stiffness_exponent=t.get("stiffness_exponent"),
        )
    t.reject(set(t.fields) - ALTERNATOR_FIELDS, "for a load of type 'alternator'")
    values = {n: t.get(n) for n in ("emf_constant", "coil_resistance", "coil_inductance",
                                    "resistance")}
    for name, value in values.items():
        if value is None:
            raise EngineInputError(t.path(name), None, "required for an alternator load")
    return m.AlternatorLoad(**values, tuning_capacitance=t.get("tuning_capacitance"))


def _space(t: _Table, face_area: float) -> m.WorkingSpace:
    name = t.one_of("mid_stroke_volume", "mid_stroke_length")
    value = t.get(name)
    return m.WorkingSpace(value if name == "mid_stroke_volume" else value * face_area,
                          t.get("wall_area"), t.get("hydraulic_diameter"))


def _gas(t: _Table, crank: bool) -> tuple[str, float | None, float | None, float | None, bool]:
    t.one_of("mean_pressure", "charge_mass", "cycle_mean_pressure")
    if not crank:
        t.reject(("cycle_mean_pressure",), "without [kinematic]: the cycle mean depends on "
                 "the motion, which only a crank-driven engine states; give mean_pressure "
                 "(at mid-stroke) or charge_mass")
    return (t.get("species"), t.get("mean_pressure"), t.get("charge_mass"),
            t.get("cycle_mean_pressure"), t.get("real_gas"))


# --- assembly -------------------------------------------------------------------------
def build_engine(raw: Mapping) -> m.Engine:
    """Validate a raw engine table (as read from TOML) and convert it to SI."""
    for key in raw:
        if key not in SECTIONS and key not in {f.name for f in TOP_LEVEL}:
            raise EngineInputError(key, raw[key], "unknown table or field",
                                   _did_you_mean(key, [*SECTIONS, "name", "description"]))
    tables = {s: _Table(s, raw.get(s, {})) for s in SECTIONS}
    crank = "kinematic" in raw
    for section in ("gas", "heater", "regenerator", "cooler",
                    *(() if crank else FREE_BODY_REQUIRED)):
        if section not in raw:
            raise EngineInputError(section, None, f"missing required table [{section}]")
    top = {f.name: convert(f, raw[f.name], f.name) if f.name in raw else f.default
           for f in TOP_LEVEL}
    if top["name"] is REQUIRED:
        raise EngineInputError("name", None, "missing required field; expected text")
    heater, cooler = _exchanger(tables["heater"]), _exchanger(tables["cooler"])
    species, pressure, charge, cycle_mean, real_gas = _gas(tables["gas"], crank)
    parts = (_crank_parts(raw, tables["kinematic"], cooler.wall_temperature) if crank
             else _free_body_parts(tables, cooler.wall_temperature))
    engine = m.Engine(
        name=top["name"], description=top["description"],
        gas=m.Gas(species, pressure if pressure is not None else 1.0, real_gas),
        heater=heater, regenerator=_regenerator(tables["regenerator"]), cooler=cooler,
        pressure_drop=m.PressureDrop(tables["pressure_drop"].get("laminar"),
                                     tables["pressure_drop"].get("turbulent")),
        solver=m.SolverSettings(**{f.name: tables["solver"].get(f.name)
                                   for f in SECTIONS["solver"]}),
        conduction=_conduction(tables["conduction"]) if "conduction" in raw else m.Conduction(),
        seals=_seals(tables["seals"]) if "seals" in raw else m.Seals(),
        displacer_gap=(m.DisplacerGap(*(tables["displacer_gap"].get(n)
                                        for n in ("width", "length", "sealed")))
                       if "displacer_gap" in raw else m.DisplacerGap()),
        **parts,
    )
    if charge is not None:
        engine = _with_charge(engine, charge)
    if cycle_mean is not None:
        engine = _with_pressure(engine, cycle_mean / kin.cycle_mean_factor(engine))
    check_physics(engine)
    check_plausibility(engine)
    return engine


def _seals(t: _Table) -> m.Seals:
    """Each seal needs its gap and its length together."""
    values = {}
    for seal in ("piston", "rod", "body"):
        gap, length = t.get(f"{seal}_gap"), t.get(f"{seal}_length")
        if (gap is None) != (length is None):
            missing = f"{seal}_length" if length is None else f"{seal}_gap"
            raise EngineInputError(t.path(missing), None, f"required with seals.{seal}_"
                                   f"{'gap' if length is None else 'length'}; expected a "
                                   "quantity in m > 0")
        values[f"{seal}_gap"], values[f"{seal}_length"] = gap, length
    return m.Seals(**values, eccentricity=t.get("eccentricity"))
# tables of the bodies' own dynamics: a crank-driven engine has none of them
FREE_BODY_REQUIRED = ("piston", "displacer", "expansion_space", "compression_space",
                      "gas_spring", "bounce_space", "load")
FREE_BODY_TABLES = (*FREE_BODY_REQUIRED, "casing")


def _free_body_parts(tables: Mapping[str, _Table], cold_temperature: float) -> dict:
    piston, displacer = _body(tables["piston"]), _body(tables["displacer"])
    return {
        "piston": piston, "displacer": displacer, "casing": _casing(tables["casing"]),
        "expansion_space": _space(tables["expansion_space"], displacer.area),
        "compression_space": _space(tables["compression_space"], piston.area),
        "gas_spring": _gas_volume(tables["gas_spring"], cold_temperature),
        "bounce_space": _gas_volume(tables["bounce_space"], cold_temperature),
        "load": _load(tables["load"]),
    }


def _crank_parts(raw: Mapping, t: _Table, cold_temperature: float) -> dict:
    for section in FREE_BODY_TABLES:
        if section in raw:
            raise EngineInputError(section, raw[section], "not allowed with [kinematic]: a "
                                   "crank-driven engine is entered by its volumes and its "
                                   "motion is prescribed (docs/kinematic-engines.md)")
    kind = t.get("type")
    swept = kin.SWEPT_FIELDS[kind]
    t.reject({n for names in kin.SWEPT_FIELDS.values() for n in names} - set(swept),
             f"for type = {kind!r} (give {' and '.join(swept)})")
    for name in swept:
        if not t.has(name):
            raise EngineInputError(t.path(name), None, f"required for type = {kind!r}; "
                                   f"{t.fields[name].allowed()}")
    drive = m.CrankDrive(
        kind=kind, frequency=t.get("frequency"), phase_deg=t.get("phase"),
        displacer_swept_volume=t.get(swept[0]), piston_swept_volume=t.get(swept[1]),
        expansion_clearance_volume=t.get("expansion_clearance_volume"),
        compression_clearance_volume=t.get("compression_clearance_volume"))
    return kin.crank_parts(drive, cold_temperature)


def _conduction(t: _Table) -> m.Conduction:
    walls = [t.get(n) for n in ("cylinder_wall_thickness", "displacer_wall_thickness")]
    length = t.get("wall_length")
    if any(w is not None for w in walls) and length is None:
        raise EngineInputError(t.path("wall_length"), None, "required with a cylinder or "
                               "displacer wall thickness; expected a quantity in m > 0")
    return m.Conduction(
        matrix_factor=t.get("matrix_factor"),
        housing_wall_thickness=t.get("housing_wall_thickness"),
        housing_material=MATERIALS[t.get("housing_material")],
        cylinder_wall_thickness=walls[0], displacer_wall_thickness=walls[1],
        wall_length=length, wall_material=MATERIALS[t.get("wall_material")],
    )


def _casing(t: _Table) -> m.Casing:
    fixed = t.get("fixed")
    mass = t.get("mass")
    if not fixed and mass is None:
        raise EngineInputError("casing.mass", None, "required when casing.fixed = false")
    return m.Casing(fixed, mass if mass is not None else math.inf, t.get("mount_stiffness"),
                    t.get("mount_damping"))


def _with_charge(engine: m.Engine, charge: float) -> m.Engine:
    from ..physics.gas import gas_properties

    r = gas_properties(engine.gas.species).gas_constant
    return _with_pressure(engine, charge * r / engine.reduced_volume())


def _with_pressure(engine: m.Engine, pressure: float) -> m.Engine:
    return engine.with_changes(gas=m.Gas(engine.gas.species, pressure, engine.gas.real_gas))


def check_physics(e: m.Engine) -> None:
    """Refuse engines that cannot exist, naming the field that makes it so."""
    if e.displacer.rod_area >= e.displacer.area and e.drive is None:
        raise EngineInputError("displacer.rod_diameter", _diameter(e.displacer.rod_area),
                               f"must be smaller than the displacer diameter "
                               f"{_diameter(e.displacer.area):.6g} m")
    if e.heater.wall_temperature <= e.cooler.wall_temperature:
        raise EngineInputError("heater.wall_temperature", e.heater.wall_temperature,
                               f"must be above cooler.wall_temperature "
                               f"({e.cooler.wall_temperature:g} K) for an engine")
    h_in, k_in = e.heater.fluid_inlet_temperature, e.cooler.fluid_inlet_temperature
    if h_in is not None and k_in is not None and h_in <= k_in:
        raise EngineInputError("heater.fluid_inlet_temperature", h_in,
                               f"must be above cooler.fluid_inlet_temperature ({k_in:g} K)")
    swings = (
        ("displacer.stroke_limit", e.displacer.stroke_limit, e.displacer.area,
         e.expansion_space.mid_stroke_volume, "expansion space"),
        ("piston.stroke_limit", e.piston.stroke_limit, e.piston.area,
         e.compression_space.mid_stroke_volume, "compression space"),
        ("displacer.stroke_limit", e.displacer.stroke_limit, e.displacer.rod_area,
         e.gas_spring.mean_volume, "gas spring"),
        ("piston.stroke_limit", e.piston.stroke_limit, e.piston.area,
         e.bounce_space.mean_volume, "bounce space"),
    )
    for path, limit, area, volume, space in swings:
        if area * limit >= volume:
            raise EngineInputError(path, limit, f"must leave the {space} a positive volume: "
                                   f"below {volume / area:.6g} m")
    if e.casing.fixed and (e.casing.mount_stiffness or e.casing.mount_damping):
        raise EngineInputError("casing.mount_stiffness", e.casing.mount_stiffness,
                               "has no effect with casing.fixed = true; set fixed = false")


def _diameter(area: float) -> float:
    return math.sqrt(4.0 * area / math.pi)


def load_engine(source: str | Path | Mapping, overrides: Mapping[str, object] | None = None
                ) -> m.Engine:
    """Load a bundled engine by name, a TOML file, or a raw table, with overrides.

    >>> engine = load_engine("re1000", overrides={"load.damping": "600 N*s/m"})

    Anything else than these (``None``, overrides as a list or text, a key that is not
    a dotted field name) raises :class:`EngineInputError`, like a mistake in the file.
    """
    if isinstance(source, Mapping):
        raw = dict(source)
    elif isinstance(source, str | Path):
        raw = read_engine_file(source)[0]
    else:
        raise EngineInputError("source", source, "a bundled engine name, a path to a TOML "
                               "file, or a table (dict) of the engine file")
    if overrides is None:
        overrides = {}
    if not isinstance(overrides, Mapping):
        raise EngineInputError("overrides", overrides, 'a mapping of dotted field to value, '
                               'e.g. {"load.damping": "600 N*s/m"} (parse_overrides reads '
                               '["PATH=VALUE", ...])')
    for key in overrides:
        if not isinstance(key, str):
            raise EngineInputError("overrides", key, "keys are dotted field names (text), "
                                   "e.g. 'load.damping'")
    return build_engine(apply_overrides(raw, overrides))

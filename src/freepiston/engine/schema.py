"""The engine file format: every table and field, its unit, default and bounds.

This table is the single source of truth for parsing, validation, the
field-by-field documentation (``docs/engine-file.md`` is generated from it by
``python -m freepiston.engine.schema``) and ``--set`` overrides.
"""

from __future__ import annotations

from dataclasses import dataclass

REQUIRED = object()  # marker: the field has no default
MATERIAL_NAMES = ("stainless_steel", "copper", "nickel")  # solids of matrices and walls


@dataclass(frozen=True)
class Field:
    """One field of an engine table.

    ``unit``: SI unit of a quantity (text with units accepted), ``None`` for a
    non-quantity. ``kind``: ``quantity``, ``number``, ``int``, ``bool``, ``choice``
    or ``text``. ``low``/``high`` bound the SI value (``low_open``: strictly above).
    """

    name: str
    doc: str
    kind: str = "quantity"
    unit: str | None = None
    default: object = None
    low: float | None = None
    high: float | None = None
    low_open: bool = False
    high_open: bool = False
    choices: tuple[str, ...] = ()

    def allowed(self) -> str:
        """Human description of the accepted values."""
        if self.kind == "choice":
            return "allowed: " + ", ".join(repr(c) for c in self.choices)
        if self.kind == "bool":
            return "allowed: true or false"
        if self.kind == "text":
            return "expected text"
        parts = []
        if self.low is not None:
            parts.append(f"{'>' if self.low_open else '>='} {self.low:g}")
        if self.high is not None:
            parts.append(f"{'<' if self.high_open else '<='} {self.high:g}")
        what = {"int": "a whole number", "number": "a number"}.get(self.kind, "a quantity")
        unit = f" in {self.unit}" if self.unit and self.unit != "dimensionless" else ""
        bounds = f" {' and '.join(parts)}" if parts else ""
        return f"expected {what}{unit}{bounds}"


def _q(name, unit, doc, default=REQUIRED, low=None, high=None, low_open=False, high_open=False):
    return Field(name, doc, "quantity", unit, default, low, high, low_open, high_open)


def _positive(name, unit, doc, default=REQUIRED):
    return _q(name, unit, doc, default, low=0.0, low_open=True)


def _nonneg(name, unit, doc, default=0.0):
    return _q(name, unit, doc, default, low=0.0)


def _body(kind: str) -> tuple[Field, ...]:
    fields = [
        _positive("mass", "kg", f"{kind} mass"),
        _positive("diameter", "m", f"{kind} diameter (or give `area`)", None),
        _positive("area", "m^2", f"{kind} face area (or give `diameter`)", None),
        _nonneg("spring_stiffness", "N/m", "mechanical spring to the casing"),
        _nonneg("damping", "N*s/m", "viscous friction on the velocity relative to the casing"),
        _positive("stroke_limit", "m",
                  "clearance to the stops: largest displacement from mid-stroke (an amplitude)"),
    ]
    if kind == "displacer":
        fields[3:3] = [
            _nonneg("rod_diameter", "m", "displacer rod diameter (or give `rod_area`)", None),
            _nonneg("rod_area", "m^2", "displacer rod area (or give `rod_diameter`)", None),
        ]
    return tuple(fields)


def _exchanger(kind: str) -> tuple[Field, ...]:
    return (
        _q("tube_count", "dimensionless", "number of parallel tubes (with `inner_diameter`)",
           None, low=1.0),
        _positive("inner_diameter", "m", "tube inner diameter", None),
        _positive("free_flow_area", "m^2",
                  "total free-flow area (instead of tube count and diameter)", None),
        _positive("hydraulic_diameter", "m", "hydraulic diameter (with `free_flow_area`)", None),
        _positive("wetted_area", "m^2", "wetted area (with `free_flow_area`)", None),
        _positive("length", "m", "tube length"),
        _positive("wall_temperature", "K",
                  f"{kind} wall temperature; with a wall path (`wall_thickness`, "
                  f"`external_film_coefficient` or `external_conductance`) the temperature of "
                  f"the {'heat source' if kind == 'heater' else 'heat sink'} behind it, and the "
                  "gas-side wall temperature follows from the heat flux (docs/physics.md, "
                  "\"Heater and cooler walls\"; default: the external fluid's inlet "
                  "temperature)", None),
        _positive("fluid_inlet_temperature", "K",
                  "external fluid inlet temperature (with `fluid_heat_capacity_rate`)", None),
        _positive("fluid_heat_capacity_rate", "W/K", "external fluid heat-capacity rate m'c_p",
                  None),
        _nonneg("turbulent_friction_factor", "dimensionless",
                "constant (turbulent) term C_tr of the Darcy law f = 64/Re + C_tr", 0.03),
        _positive("wall_thickness", "m", "tube wall thickness: conduction through it from "
                  "the source (sink) at `wall_temperature` to the gas-side wall (omit: no wall "
                  "resistance)", None),
        Field("wall_material", "tube wall material", "choice", None, "stainless_steel",
              choices=MATERIAL_NAMES),
        _positive("external_film_coefficient", "W/(m^2*K)", "film coefficient from the "
                  "source (sink) at `wall_temperature` to the tubes' outer surface (omit: the "
                  "source at the outer surface)", None),
        _positive("external_conductance", "W/K", "conductance from the source (sink) to the "
                  "tubes' outer surface of the whole exchanger (instead of "
                  "`external_film_coefficient`)", None),
    )


def _gas_volume(kind: str) -> tuple[Field, ...]:
    return (
        _positive("mean_volume", "m^3", f"{kind} volume at mid-stroke"),
        Field("model", "pressure-volume law p V^n = const", "choice", None, "adiabatic",
              choices=("adiabatic", "isothermal", "polytropic")),
        _q("polytropic_index", "dimensionless", "n of the polytropic model", None, 1.0, 2.0),
        _nonneg("hysteresis_damping", "N*s/m", "equivalent viscous damping of the hysteresis "
                "loss; given, it overrides the wall heat transfer of an adiabatic volume "
                "(default: the loss from the wall's complex Nusselt number)", None),
        _positive("temperature", "K", "gas temperature (default: the cooler wall temperature)",
                  None),
        _positive("leak_time_constant", "s",
                  "time constant, with the port open, of the centering port that equalizes the "
                  "mean pressure with the working gas (the nodal model opens it near mid-stroke, "
                  "see docs/nodal.md); omit for a sealed volume", None),
        *_wall_fields(f"the {kind}"),
    )


def _wall_fields(space: str) -> tuple[Field, ...]:
    return (
        _positive("wall_area", "m^2", f"wall area of {space} for the wall heat transfer "
                  "(default: a cylinder of the face's diameter and the volume's length, side "
                  "and ends)", None),
        _positive("hydraulic_diameter", "m", f"hydraulic diameter 4 V / A_w of {space} for "
                  "the wall heat transfer (default: from the wall area)", None),
    )


def _working_space(face: str) -> tuple[Field, ...]:
    return (
        _positive("mid_stroke_volume", "m^3", "volume with both bodies at mid-stroke (not the "
                  "clearance, the smallest volume; or give `mid_stroke_length`)", None),
        _positive("mid_stroke_length", "m", f"volume at mid-stroke / {face} area", None),
        *_wall_fields("the space"),
    )


SECTIONS: dict[str, tuple[Field, ...]] = {
    "gas": (
        Field("species", "working gas", "choice", None, REQUIRED,
              choices=("helium", "hydrogen", "nitrogen", "air")),
        _positive("mean_pressure", "Pa",
                  "pressure with both bodies at mid-stroke and every space at its nominal "
                  "temperature (not the cycle mean; or give `charge_mass` or "
                  "`cycle_mean_pressure`)", None),
        _positive("charge_mass", "kg", "working-gas mass (instead of `mean_pressure`)", None),
        _positive("cycle_mean_pressure", "Pa",
                  "time-mean pressure of the Schmidt cycle at the crank's motion, as classical "
                  "analyses quote it (instead of `mean_pressure`; with [kinematic] only)", None),
        Field("real_gas", "real-gas density (needs CoolProp)", "bool", None, False),
    ),
    "piston": _body("power piston"),
    "displacer": _body("displacer"),
    "casing": (
        Field("fixed", "casing fixed to ground (true) or free on its mount", "bool", None, True),
        _positive("mass", "kg", "casing mass (required when not fixed)", None),
        _nonneg("mount_stiffness", "N/m", "stiffness of the casing mount"),
        _nonneg("mount_damping", "N*s/m", "damping of the casing mount"),
    ),
    "expansion_space": _working_space("displacer"),
    "compression_space": _working_space("piston"),
    "kinematic": (
        Field("type", "crank-driven engine: alpha (two pistons), beta (piston and displacer in "
              "one cylinder), gamma (in two cylinders); docs/kinematic-engines.md", "choice",
              None, REQUIRED, choices=("alpha", "beta", "gamma")),
        _positive("frequency", "Hz", "crank speed"),
        _q("phase", "deg", "phase angle by which the expansion side (displacer, or an alpha's "
           "expansion piston) leads the piston", REQUIRED, -180.0, 180.0),
        _positive("expansion_swept_volume", "m^3", "swept volume of the expansion piston "
                  "(alpha)", None),
        _positive("compression_swept_volume", "m^3", "swept volume of the compression piston "
                  "(alpha)", None),
        _positive("displacer_swept_volume", "m^3", "volume the displacer sweeps (beta, gamma)",
                  None),
        _positive("piston_swept_volume", "m^3", "volume the power piston sweeps (beta, gamma)",
                  None),
        _positive("expansion_clearance_volume", "m^3", "smallest volume of the expansion space"),
        _positive("compression_clearance_volume", "m^3", "smallest volume of the compression "
                  "space (beta: with the piston's and displacer's overlap)"),
    ),
    "heater": _exchanger("heater"),
    "regenerator": (
        _positive("housing_area", "m^2", "frontal area of the housing (or `housing_diameter`)",
                  None),
        _positive("housing_diameter", "m", "housing diameter", None),
        _positive("length", "m", "matrix length"),
        Field("matrix", "matrix type", "choice", None, "woven_screen",
              choices=("woven_screen", "random_fiber")),
        _positive("wire_diameter", "m", "wire (fibre) diameter"),
        _q("porosity", "dimensionless", "void fraction of the matrix", REQUIRED, 0.0, 1.0,
           True, True),
        Field("material", "matrix material", "choice", None, "stainless_steel",
              choices=MATERIAL_NAMES),
    ),
    "cooler": _exchanger("cooler"),
    "conduction": (
        _q("matrix_factor", "dimensionless", "scale of the matrix's parallel-slab axial "
           "conductivity (1 - porosity) k_s: 1 is the upper bound, 0 no matrix conduction",
           1.0, 0.0, 1.0),
        _positive("housing_wall_thickness", "m", "regenerator housing wall (omit: no housing "
                  "conduction)", None),
        Field("housing_material", "regenerator housing material", "choice", None,
              "stainless_steel", choices=MATERIAL_NAMES),
        _positive("cylinder_wall_thickness", "m", "displacer cylinder wall between the hot "
                  "and cold ends (omit: none)", None),
        _positive("displacer_wall_thickness", "m", "displacer shell wall (omit: none)", None),
        _positive("wall_length", "m", "conduction length of the cylinder and displacer walls "
                  "between the hot and cold ends", None),
        Field("wall_material", "cylinder and displacer wall material", "choice", None,
              "stainless_steel", choices=MATERIAL_NAMES),
    ),
    "seals": (
        _positive("piston_gap", "m", "radial clearance of the piston's seal between the "
                  "compression space and the bounce space (omit: sealed)", None),
        _positive("piston_length", "m", "axial length of the piston's seal", None),
        _positive("rod_gap", "m", "radial clearance of the displacer rod's seal between the "
                  "compression space and the gas spring (omit: sealed)", None),
        _positive("rod_length", "m", "axial length of the rod's seal", None),
        _positive("body_gap", "m", "radial clearance of the displacer body's seal between "
                  "the expansion and compression spaces (omit: sealed, or the open displacer "
                  "gap of [displacer_gap] with `sealed = false`)", None),
        _positive("body_length", "m", "axial length of the displacer body's seal", None),
        _q("eccentricity", "dimensionless", "offset of the bodies in their bores over the gap: "
           "leakage x (1 + 1.5 e^2), drag x 1/sqrt(1 - e^2)", 0.0, 0.0, 1.0, False, True),
    ),
    "displacer_gap": (
        _positive("width", "m", "radial width of the annular gap between the displacer and its "
                  "cylinder (shuttle and appendix-gap losses)", REQUIRED),
        _positive("length", "m", "length of the gap along the hot-to-cold temperature "
                  "gradient (the displacer's length between the hot and cold ends)", REQUIRED),
        Field("sealed", "a seal closes the gap at its cold end (true); false: the working gas "
              "leaks through the open gap from the expansion to the compression space (the "
              "displacer body's leak at the gap's width and length, unless [seals] gives "
              "`body_gap`)", "bool", None, True),
    ),
    "gas_spring": _gas_volume("displacer gas spring"),
    "bounce_space": _gas_volume("bounce space"),
    "pressure_drop": (
        _nonneg("laminar", "Pa*s/m^3", "Psi_lm of dp = Psi_lm V' + Psi_tr V'|V'| (seed 000 Eq. 9)",
                None),
        _nonneg("turbulent", "Pa*s^2/m^6", "Psi_tr of the same law", None),
    ),
    "load": (
        Field("type", "load kind", "choice", None, REQUIRED, choices=("dashpot", "alternator")),
        _nonneg("damping", "N*s/m", "dashpot D of F = -S y|y|^(nS-1) - D v|v|^(nD-1)", None),
        _q("damping_exponent", "dimensionless", "dashpot exponent nD", 1.0, 1.0, 5.0),
        _nonneg("stiffness", "N/m", "load spring S", None),
        _q("stiffness_exponent", "dimensionless", "spring exponent nS", 1.0, 1.0, 5.0),
        _positive("emf_constant", "V*s/m", "alternator EMF (= force) constant K", None),
        _nonneg("coil_resistance", "ohm", "alternator coil resistance", None),
        _nonneg("coil_inductance", "H", "alternator coil inductance", None),
        _positive("tuning_capacitance", "F", "series tuning capacitor (omit for none)", None),
        _positive("resistance", "ohm", "load resistance of the alternator", None),
    ),
    "solver": (
        Field("heater_cells", "gas cells in the heater (nodal model; the default 1/4/1 grid is "
              "coarse: check a grid with freepiston convergence, override with --cells H/R/K)",
              "int", None, 1, 1, 50),
        Field("cooler_cells", "gas cells in the cooler (nodal model)", "int", None, 1, 1, 50),
        Field("regenerator_cells", "gas/matrix cells in the regenerator (nodal model)", "int",
              None, 4, 1, 100),
        _q("rtol", "dimensionless", "relative tolerance of time integration", 1e-7, 0.0, 0.1,
           True),
        _q("atol", "dimensionless", "absolute tolerance (scaled states)", 1e-10, 0.0, 1.0, True),
        Field("max_cycles", "cycles before giving up on a steady state", "int", None, 400, 1,
              1_000_000),
        _q("steady_tolerance", "dimensionless", "cycle-to-cycle relative change at steady state",
           1e-4, 0.0, 0.1, True),
        _positive("initial_displacement", "m", "starting disturbance of a free run", 1e-4),
    ),
}

TOP_LEVEL = (
    Field("name", "engine name", "text", None, REQUIRED),
    Field("description", "one-line description", "text", None, ""),
)

# fields that changed meaning or name: the file is refused with what to write instead
RENAMED = {
    f"{space}.{old}": (f"renamed: this field held the volume at mid-stroke, not the clearance "
                       f"(smallest) volume; write {space}.{new} for that meaning (a crank-driven "
                       f"engine gives its clearance volumes in [kinematic])")
    for space in ("expansion_space", "compression_space")
    for old, new in (("clearance_volume", "mid_stroke_volume"),
                     ("clearance_length", "mid_stroke_length"))
}

DASHPOT_FIELDS = {"type", "damping", "damping_exponent", "stiffness", "stiffness_exponent"}
ALTERNATOR_FIELDS = {"type", "emf_constant", "coil_resistance", "coil_inductance",
                     "tuning_capacitance", "resistance"}


def section_fields(section: str) -> dict[str, Field]:
    return {f.name: f for f in SECTIONS[section]}


def markdown_reference() -> str:
    """The field-by-field reference of the engine file, as Markdown."""
    lines = ["# Engine file reference", "",
             "Generated from `freepiston/engine/schema.py` by "
             "`python -m freepiston.engine.schema`. Quantities are plain SI numbers or "
             "text with units (`\"57.18 mm\"`, `\"7.1 MPa\"`).", "",
             "## Top level", "", "| field | kind | default | meaning |", "|---|---|---|---|"]
    lines += [_row(f) for f in TOP_LEVEL]
    for section, fields in SECTIONS.items():
        lines += ["", f"## `[{section}]`", "", "| field | unit / values | default | meaning |",
                  "|---|---|---|---|"]
        lines += [_row(f) for f in fields]
    lines += ["", "## Renamed fields", "", "A file that still uses one of these names is refused "
              "with this message:", "", "| field | message |", "|---|---|"]
    lines += [f"| `{path}` | {message} |" for path, message in RENAMED.items()]
    return "\n".join([*lines, "", *plausibility_section()]) + "\n"


def plausibility_section() -> list[str]:
    """The ranges of :mod:`freepiston.engine.plausibility`, as Markdown lines."""
    from . import plausibility as pl

    return ["## Plausibility", "",
            "Beyond each field's own bounds, the engine as a whole is checked "
            "(`freepiston/engine/plausibility.py`, the one place these bounds live; "
            "`--set` overrides and the Python API pass the same checks). A value outside "
            "the first range is refused (exit status 2, the field, the value and the range "
            "named); outside the second it is accepted with a warning on stderr.", "",
            pl.markdown_table(), "",
            "Geometry consistent with itself (refused otherwise): the regenerator's wire "
            f"diameter and its hydraulic diameter below 1/{pl.MATRIX_WIRES_ACROSS:g} of the "
            f"housing diameter, the matrix at least {pl.MATRIX_LAYERS:g} wire diameters long; "
            "an exchanger's hydraulic diameter at most that of one circular passage of its "
            "free-flow area (no shape of that area is wider), at least one tube; a seal's gap "
            f"below {pl.SEAL_GAP_FRACTION:g} of its diameter, the displacer gap below "
            f"{pl.GAP_WIDTH_FRACTION:g} of the displacer's, a gas space's given wall at least "
            "the sphere's around its volume. Warned: "
            "exchanger passages shorter than their bore, a seal shorter than "
            f"{pl.SEAL_LENGTH_GAPS:g} gaps, and a piston natural frequency on "
            f"its gas springs outside {pl.NATURAL_FREQUENCY_USUAL[0]:g} to "
            f"{pl.NATURAL_FREQUENCY_USUAL[1]:g} Hz."]


def _row(f: Field) -> str:
    if f.default is REQUIRED:
        default = "required"
    elif f.default is None:
        default = "-"
    else:
        default = f"`{f.default}`"
    unit = f.unit if f.kind == "quantity" else f.kind
    if f.kind == "choice":
        unit = ", ".join(f"`{c}`" for c in f.choices)
    return f"| `{f.name}` | {unit} | {default} | {f.doc}; {f.allowed()} |"


if __name__ == "__main__":  # pragma: no cover
    print(markdown_reference(), end="")

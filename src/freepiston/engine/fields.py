"""Reading and changing one field of an engine by its dotted path (``load.resistance``).

The one home of path editing, for sweeps, critical values, design, onset and targets:

* :func:`field_of` and :func:`numeric_field` look a path up in the file's schema;
* :func:`model_paths` lists the numeric fields of the SI model;
* :func:`field_value` reads a field, :func:`with_field` returns a changed copy. Model
  fields (``load.resistance``, ``piston.area``...) are replaced directly; other fields
  of the engine file (``piston.diameter``, ``expansion_space.mid_stroke_length``...) go
  through the file loader, which validates them and derives the model again.
"""

from __future__ import annotations

from dataclasses import fields, is_dataclass, replace

from ..errors import EngineInputError
from .loading import ALTERNATIVES, apply_overrides, load_engine
from .model import Engine
from .schema import SECTIONS, TOP_LEVEL, Field
from .writing import engine_to_raw


def field_of(path: str) -> Field | None:
    """The schema field at a dotted path, or None."""
    if "." not in path:
        return next((f for f in TOP_LEVEL if f.name == path), None)
    section, _, name = path.partition(".")
    return next((f for f in SECTIONS.get(section, ()) if f.name == name), None)


def numeric_field(path: str, value: object) -> Field:
    """The schema field of a path that holds a number; unknown paths get the loader's
    message with its did-you-mean, other fields a clear refusal."""
    f = field_of(path)
    if f is None:
        apply_overrides({}, {path: value})  # raises: unknown path, with did-you-mean
    if f is None or f.kind not in ("quantity", "int"):
        raise EngineInputError(path, value, "not a numeric field of the engine file")
    return f


def _numeric(value: object) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def model_paths(engine: Engine) -> list[str]:
    """Every numeric dotted field path of the engine model (``load.resistance``...); a crank
    drive's fields are edited as the file's ``kinematic.*``, from which the geometry derives."""
    out = []
    for section in fields(engine):
        value = getattr(engine, section.name)
        if is_dataclass(value) and section.name != "drive":  # a crank's: kinematic.* fields
            out += [f"{section.name}.{f.name}" for f in fields(value)
                    if _numeric(getattr(value, f.name)) or getattr(value, f.name) is None]
    return out


def with_field(engine: Engine, path: str, value: float) -> Engine:
    """A copy of the engine with the field at dotted ``path`` set to ``value`` (SI)."""
    section, _, name = path.partition(".")
    if path in model_paths(engine):
        part = getattr(engine, section)
        return replace(engine, **{section: replace(part, **{name: float(value)})})
    raw = engine_to_raw(engine)
    if not isinstance(raw.get(section), dict):
        _unknown(engine, path, value)
    for group in ALTERNATIVES:  # the file gives one of a group: the new one replaces it
        if name in group:
            for other in group:
                raw[section].pop(other, None)
    return load_engine(raw, overrides={path: float(value)})


def field_value(engine: Engine, path: str) -> float:
    """Current SI value of a model field or of a numeric field of the engine file."""
    section, _, name = path.partition(".")
    if path in model_paths(engine):
        value = getattr(getattr(engine, section), name)
    else:
        value = engine_to_raw(engine).get(section, {})
        value = value.get(name) if isinstance(value, dict) else None
    if not _numeric(value):
        _unknown(engine, path, value)
    return float(value)


def _unknown(engine: Engine, path: str, value: object) -> None:
    raise EngineInputError(path, value, "a numeric engine field, one of: "
                           + ", ".join(model_paths(engine))
                           + " (or a numeric field of the engine file)")

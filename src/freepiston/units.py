"""Quantities with units at the edges: ``"57.18 mm"`` in, SI floats inside.

:func:`parse_quantity` is the one parser of every quantity a user gives: engine-file
fields, ``--set`` overrides, command-line options, operating targets and the bounds of
sweeps. Parsing uses Pint, created once on first use (it costs ~0.3 s). A plain number
(or a bare number in text, ``"2.5"``) is taken in the field's unit: SI, or degrees for
an angle given in ``"deg"``. A quantity of the wrong dimension, or text that is not a
quantity, raises :class:`~freepiston.errors.EngineInputError` naming the field (or the
option), the value and the unit expected.
"""

from __future__ import annotations

import math
import re
from functools import lru_cache

from .errors import EngineInputError

_NUMBER_UNIT = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*([^\d\s].*)?$")


@lru_cache(maxsize=1)
def registry():
    import pint

    ureg = pint.UnitRegistry()
    ureg.define("percent = 0.01 = %")
    return ureg


@lru_cache(maxsize=256)
def _si_unit(unit: str):
    ureg = registry()
    return ureg.Quantity(1.0, unit).to_base_units()


def parse_quantity(value: object, unit: str, field: str = "value") -> float:
    """Convert ``value`` (number = SI, or text with units) to a float in SI.

    ``unit`` names the SI unit the field is expressed in (``"m"``, ``"N*s/m"``,
    ``"dimensionless"``); it fixes the dimension the text must have.
    """
    example = f"a number in {unit} or text with units, e.g. \"1.5 {unit}\""
    if isinstance(value, bool):
        raise EngineInputError(field, value, f"expected {example}")
    if isinstance(value, int | float):
        number = float(value)
    elif isinstance(value, str):
        number = _parse_text(value, unit, field, example)
    else:
        raise EngineInputError(field, value, f"expected {example}")
    if not math.isfinite(number):
        raise EngineInputError(field, value, "expected a finite number")
    return number


def _parse_text(text: str, unit: str, field: str, example: str) -> float:
    ureg = registry()
    match = _NUMBER_UNIT.match(text)
    if match and not match.group(2):  # a bare number in quotes is SI, like a plain number
        return float(match.group(1))
    try:
        if match and match.group(2):  # "541 degC": offset units need number and unit apart
            quantity = ureg.Quantity(float(match.group(1)), match.group(2))
        else:
            quantity = ureg.Quantity(text.strip())
    except Exception:  # Pint's parser raises anything on junk text (TokenError, ...)
        raise EngineInputError(field, text, f"expected {example}") from None
    target = _si_unit(unit)
    if not isinstance(quantity, ureg.Quantity):  # a bare number in quotes
        return float(quantity)
    if quantity.dimensionality != target.dimensionality:
        raise EngineInputError(
            field, text, f"expected a quantity in {unit} (dimension {target.dimensionality})"
        )
    return float(quantity.to_base_units().magnitude / target.magnitude)


def format_quantity(value: float, unit: str, digits: int = 4) -> str:
    """``1.2e-3, "m" -> "1.2 mm"``: a readable quantity in a compact SI prefix."""
    if unit in ("", "dimensionless"):
        return f"{value:.{digits}g}"
    ureg = registry()
    q = ureg.Quantity(value, unit)
    display = DISPLAY_UNITS.get(unit)
    q = q.to(display) if display and value != 0 else q.to_compact()
    return f"{q.magnitude:.{digits}g} {q.units:~P}"


DISPLAY_UNITS = {"m^3": "cm^3", "m^2": "cm^2", "Pa": "MPa"}

"""JSON-safe numbers: what every result's ``to_dict`` and the CLI's JSON go through.

JSON has no NaN or infinity, and a result must never show one as a figure: a value
that is not finite becomes ``None`` (``null``), which readers see as "not available".
"""

from __future__ import annotations

import math

import numpy as np


def json_safe(value: object) -> object:
    """``value`` with finite floats kept, NaN/inf as None, recursively through containers.

    Integers stay integers, complex numbers become ``[real, imag]``, strings, booleans
    and None pass unchanged.
    """
    if isinstance(value, dict):
        return {k: json_safe(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [json_safe(v) for v in value]
    if isinstance(value, bool | str) or value is None:
        return value
    if isinstance(value, int | np.integer):
        return int(value)
    if isinstance(value, complex | np.complexfloating):
        return [json_safe(float(value.real)), json_safe(float(value.imag))]
    number = float(value)  # type: ignore[arg-type]
    return number if math.isfinite(number) else None


def finite_float(value: object) -> float | None:
    """``value`` as a finite float, else None (also for what is not a number)."""
    try:
        x = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        return None
    return x if math.isfinite(x) else None

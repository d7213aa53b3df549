"""Onset of oscillation: the linear modes of both solvers at rest, side by side.

At vanishing stroke the equivalent linearization is exact (every ``a``, ``b`` -> 1), so
the zero-amplitude eigenvalue of the linearized model (seed 000 Eqs. 23-24) and the
eigenvalue of the nodal model linearized about its equilibrium (gas at rest at
uniform pressure and nominal temperatures, bodies centred) are the same quantity:
the frequency and the growth rate with which the engine leaves rest, and the
displacer/piston ratio and phase of that motion. Whatever differs between them is a
difference of the two models' *linear* physics, not of the method; the comparison is
cheap (one finite-difference Jacobian) and sharp, so it is the first check of the two
solvers against each other (docs/validation.md, section "Onset").

The nodal mode at rest and the Jacobian it comes from are the nodal package's
(:mod:`freepiston.nodal.onset`); this module puts the two solvers' modes side by side.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

from ..engine.model import Engine
from ..errors import SolverError

if TYPE_CHECKING:
    from ..nodal import NodalOptions


@dataclass(frozen=True)
class OnsetMode:
    """The dominant oscillatory mode at rest (SI: 1/s, rad).

    ``eigenvalue`` ``sigma + i w``; ``ratio``: displacer over piston (relative
    motions) in that mode, so ``abs(ratio)`` is the stroke ratio and ``angle(ratio)``
    the phase by which the displacer leads.
    """

    solver: str
    eigenvalue: complex
    ratio: complex

    @property
    def frequency_hz(self) -> float:
        return self.eigenvalue.imag / (2.0 * math.pi)

    @property
    def growth_rate(self) -> float:
        """``sigma`` (1/s): > 0, the engine starts by itself; < 0, it returns to rest."""
        return self.eigenvalue.real

    @property
    def stroke_ratio(self) -> float:
        return abs(self.ratio)

    @property
    def phase_deg(self) -> float:
        return math.degrees(math.atan2(self.ratio.imag, self.ratio.real))

    def to_dict(self) -> dict[str, object]:
        return {"solver": self.solver, "frequency_hz": self.frequency_hz,
                "growth_rate_per_s": self.growth_rate, "stroke_ratio": self.stroke_ratio,
                "phase_deg": self.phase_deg}


def linearized_onset(engine: Engine, elements: str = "all") -> OnsetMode:
    """Zero-amplitude dominant mode of the linearized model with ``elements``."""
    from ..linearized.solver import machine

    lam, r, phi = machine(engine, elements).linear_mode()
    return OnsetMode("linearized", complex(lam), r * complex(math.cos(phi), math.sin(phi)))


def nodal_onset(engine: Engine, options: NodalOptions | None = None) -> OnsetMode:
    """Dominant oscillatory mode of the free nodal model about its equilibrium
    (:func:`freepiston.nodal.mode_at_rest`; ``options``: its
    :class:`~freepiston.nodal.NodalOptions`, mode and initial displacement overridden)."""
    from ..nodal import mode_at_rest

    mode = mode_at_rest(engine, options)
    return OnsetMode("nodal", mode.eigenvalue, mode.ratio)


@dataclass(frozen=True)
class OnsetComparison:
    """Both solvers' onset modes and their differences (lin - nodal)."""

    linearized: OnsetMode
    nodal: OnsetMode

    @property
    def frequency_difference(self) -> float:
        """Relative to the nodal frequency."""
        return self.linearized.frequency_hz / self.nodal.frequency_hz - 1.0

    @property
    def eigenvalue_difference(self) -> float:
        """``|lambda_lin - lambda_nodal| / |lambda_nodal|``: one number for both parts."""
        return abs(self.linearized.eigenvalue - self.nodal.eigenvalue) / abs(
            self.nodal.eigenvalue)

    def to_dict(self) -> dict[str, object]:
        return {"linearized": self.linearized.to_dict(), "nodal": self.nodal.to_dict(),
                "frequency_difference": self.frequency_difference,
                "growth_rate_difference_per_s": self.linearized.growth_rate
                - self.nodal.growth_rate,
                "stroke_ratio_difference": self.linearized.stroke_ratio
                / self.nodal.stroke_ratio - 1.0,
                "phase_difference_deg": self.linearized.phase_deg - self.nodal.phase_deg,
                "eigenvalue_difference": self.eigenvalue_difference}


def compare_onset(engine: Engine, elements: str = "all",
                  options: NodalOptions | None = None) -> OnsetComparison:
    """Onset modes of ``engine``: linearized with ``elements``, nodal with ``options``."""
    return OnsetComparison(linearized_onset(engine, elements), nodal_onset(engine, options))


def nodal_critical(engine: Engine, param: str, bracket: tuple[float, float],
                   options: NodalOptions | None = None) -> tuple[float, OnsetMode]:
    """Value of ``param`` in ``bracket`` where the nodal onset growth rate is zero (the
    nodal model's critical load), and the mode there. Raises
    :class:`~freepiston.errors.SolverError` if the growth rate does not change sign."""
    from scipy.optimize import brentq

    from ..engine.fields import with_field

    def growth(value: float) -> float:
        return nodal_onset(with_field(engine, param, value), options).growth_rate

    lo, hi = bracket
    g_lo, g_hi = growth(lo), growth(hi)
    if g_lo * g_hi > 0.0:
        raise SolverError("no_sign_change", f"the nodal growth rate at rest does not change "
                          f"sign over {param} = {lo:g}..{hi:g} ({g_lo:.4g}, {g_hi:.4g} 1/s)")
    value = brentq(growth, lo, hi, xtol=1e-10 * abs(hi), rtol=1e-10)
    return value, nodal_onset(with_field(engine, param, value), options)

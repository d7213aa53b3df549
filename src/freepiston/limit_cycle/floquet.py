"""Floquet multipliers of a limit cycle from the monodromy matrix of the period map.

With ``M = dP/dx`` the monodromy matrix at the cycle (active states, scaled by their
nominal sizes, which leaves the eigenvalues unchanged), two multipliers are 1 for
structural reasons:

* the **phase mode**: ``M f(x*) = f(x*)``, a shift along the orbit;
* the **mass mode**: the total gas mass ``w^T x`` is conserved, ``w^T M = w^T``, so
  1 is an eigenvalue with left eigenvector ``w``. Perturbing the mass moves the
  state to a neighbouring cycle of another period: in general the two unit
  multipliers form a Jordan block, which an error of the derivatives would split into
  ``1 +- O(sqrt(eps))``.

The mass mode is therefore divided out exactly: ``M`` maps the mass-conserving
subspace ``{d : w^T d = 0}`` into itself; with ``Q`` an orthonormal basis of it, the
``m - 1`` eigenvalues of ``Q^T M Q`` are the multipliers of the mass-conserving
dynamics, among them the (now simple) phase multiplier. The mass multiplier is
reported as the Rayleigh quotient ``w^T M w / w^T w`` (1 up to the error of the
derivatives). The cycle is orbitally stable when every non-trivial multiplier lies
inside the unit circle.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import null_space


@dataclass(frozen=True)
class FloquetResult:
    """Multipliers of a cycle.

    ``nontrivial``: the multipliers other than the phase and mass modes, sorted by
    decreasing modulus. ``phase``: the multiplier identified as the phase mode (its
    eigenvector closest to the vector field). ``mass``: the conserved-mass multiplier.
    """

    nontrivial: np.ndarray
    phase: complex
    mass: float
    phase_alignment: float

    @property
    def max_abs(self) -> float:
        """Largest modulus of the non-trivial multipliers (the orbital stability margin)."""
        return float(np.max(np.abs(self.nontrivial))) if self.nontrivial.size else 0.0

    @property
    def stable(self) -> bool:
        return self.max_abs < 1.0

    @property
    def all(self) -> np.ndarray:
        """Every multiplier: phase, mass, then the non-trivial ones."""
        return np.concatenate(([self.phase, self.mass], self.nontrivial))

    @property
    def unstable_count(self) -> int:
        return int(np.sum(np.abs(self.nontrivial) >= 1.0))


def floquet_multipliers(monodromy: np.ndarray, field: np.ndarray,
                        mass_row: np.ndarray) -> FloquetResult:
    """Multipliers of a scaled monodromy matrix ``M`` (``m x m``).

    ``field``: the vector field at the section point (scaled like ``M``'s states);
    ``mass_row``: ``w`` with ``w^T x`` the total gas mass in the scaled states.
    """
    m = monodromy.shape[0]
    if monodromy.shape != (m, m) or field.shape != (m,) or mass_row.shape != (m,):
        raise ValueError("monodromy must be square and match field and mass_row")
    w = mass_row / np.linalg.norm(mass_row)
    q = null_space(w[None, :])
    reduced = q.T @ monodromy @ q
    values, right = np.linalg.eig(reduced)
    f = q.T @ field
    f_norm = np.linalg.norm(f)
    if f_norm > 0.0:
        align = np.abs(np.conj(right).T @ f) / (np.linalg.norm(right, axis=0) * f_norm)
        # the phase mode: eigenvector along the field among multipliers near 1
        k = int(np.argmax(align - np.abs(values - 1.0)))
        alignment = float(align[k])
    else:
        k = int(np.argmin(np.abs(values - 1.0)))
        alignment = 0.0
    phase = complex(values[k])
    rest = np.delete(values, k)
    rest = rest[np.argsort(-np.abs(rest), kind="stable")]
    mass = float(w @ monodromy @ w)
    return FloquetResult(rest, phase, mass, alignment)


def crossing_kind(before: FloquetResult, after: FloquetResult) -> str | None:
    """How the number of multipliers outside the unit circle changed between two cycles.

    ``fold`` (a real multiplier through +1: saddle-node of cycles, a turning point of
    the branch), ``period_doubling`` (through -1), ``torus`` (a complex pair:
    Neimark-Sacker), or None if the count did not change.
    """
    if before.unstable_count == after.unstable_count:
        return None
    changed = after if after.unstable_count > before.unstable_count else before
    outside = changed.nontrivial[np.abs(changed.nontrivial) >= 1.0]
    # the crossing multiplier: the outside one nearest the unit circle
    mu = outside[np.argmin(np.abs(np.abs(outside) - 1.0))]
    if abs(mu.imag) > 1e-6 * max(1.0, abs(mu)):
        return "torus"
    return "fold" if mu.real > 0.0 else "period_doubling"


def fold_test(result: FloquetResult) -> float:
    """``prod (mu_i - 1)`` over the non-trivial multipliers: real, changes sign at a fold."""
    return float(np.prod(result.nontrivial - 1.0).real)

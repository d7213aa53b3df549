"""The linearized machine at one state: kernel call, Eqs. (23)-(32), eigenvalues.

:class:`Machine` wraps the parameter array of one engine and evaluates the
equivalently linearized coefficients; the residuals of the solver (rows of
Eqs. 23-24 at ``s = sigma + i w``, heat balances Eqs. 43-44) are built here.
"""

from __future__ import annotations

import math

import numpy as np

from ..engine.fields import with_field
from ..engine.model import Engine
from . import parameters as P  # noqa: N812
from .elements import Elements
from .kernel import NOUT, O, dominant_mode, evaluate
from .kernel import heat_balance as kernel_heat_balance
from .kernel import rows as kernel_rows


def characteristic(sp: np.ndarray, dp: np.ndarray) -> tuple[float, float, float, float]:
    """``(alpha, beta, gamma, delta)`` of ``s^4 + alpha s^3 + beta s^2 + gamma s + delta``."""
    alpha = dp[0, 0] + dp[1, 1]
    beta = sp[0, 0] + sp[1, 1] + dp[0, 0] * dp[1, 1] - dp[0, 1] * dp[1, 0]
    gamma = dp[0, 0] * sp[1, 1] + dp[1, 1] * sp[0, 0] - dp[0, 1] * sp[1, 0] - dp[1, 0] * sp[0, 1]
    delta = sp[0, 0] * sp[1, 1] - sp[0, 1] * sp[1, 0]
    return alpha, beta, gamma, delta


def state_matrix(sp: np.ndarray, dp: np.ndarray) -> np.ndarray:
    """First-order form of Eqs. (23)-(24): ``d/dt [x, x'] = A [x, x']``."""
    a = np.zeros((4, 4))
    a[0, 2] = a[1, 3] = 1.0
    a[2:, :2] = -sp
    a[2:, 2:] = -dp
    return a


class Machine:
    """One engine with chosen elements, evaluated at states ``(X_p, r, phi, w, T_wh, T_wk)``."""

    def __init__(self, engine: Engine, elements: Elements, method: str = "quadrature",
                 order: int = 7):
        self.engine, self.elements, self.method, self.order = engine, elements, method, order
        self.par = P.engine_parameters(engine, elements, method, order)
        self.out = np.zeros(NOUT)
        self.heat = elements.heat_transfer
        self.x_ref = engine.piston.stroke_limit
        self.t_hot, self.t_cold = self.par[P.THS], self.par[P.TKS]
        self.w_ref = 1.0
        self.evaluate(1e-9 * self.x_ref, 1.0, 0.0, 1.0)
        self.w_ref = math.sqrt(abs(self.out[O.Spp]) + abs(self.out[O.Sdd])) or 1.0

    def set_param(self, path: str, value: float) -> None:
        """Change one engine field (fast in the array when possible)."""
        self.engine = with_field(self.engine, path, value)
        if not P.set_fast(self.par, path, value):
            self.par = P.engine_parameters(self.engine, self.elements, self.method, self.order)
            self.t_hot, self.t_cold = self.par[P.THS], self.par[P.TKS]

    def evaluate(self, xp: float, r: float, phi: float, omega: float,
                 twh: float | None = None, twk: float | None = None) -> np.ndarray:
        twh = self.t_hot if twh is None else twh
        twk = self.t_cold if twk is None else twk
        evaluate(self.par, xp, r, phi, omega, twh, twk, self.out)
        return self.out

    # --- pieces of the residual ---------------------------------------------------
    def matrices(self) -> tuple[np.ndarray, np.ndarray]:
        o = self.out
        sp = o[O.Spp:O.Spp + 4].reshape(2, 2).copy()
        dp = o[O.Dpp:O.Dpp + 4].reshape(2, 2).copy()
        return sp, dp

    def rows(self, s: complex, r: float, phi: float) -> tuple[float, float, float, float]:
        """Piston and displacer rows of Eqs. (23)-(24) at ``s`` for ``(1, r e^{i phi})``."""
        res = np.empty(4)
        kernel_rows(self.out, s, r, phi, self.w_ref, res)
        return tuple(res)

    def heat_balance(self, twh: float, twk: float) -> tuple[float, float]:
        """Eqs. (43)-(44) as temperature residuals, scaled by the source temperatures."""
        return kernel_heat_balance(self.par, self.out, twh, twk)

    def eigen(self) -> tuple[np.ndarray, np.ndarray]:
        """Eigenvalues and eigenvectors of the frozen linearized system."""
        sp, dp = self.matrices()
        return np.linalg.eig(state_matrix(sp, dp))

    def dominant(self) -> tuple[complex, complex]:
        """Dominant oscillatory eigenvalue (largest real part, Im > 0) and ``x_d/x_p``."""
        lam, ratio = dominant_mode(self.out, self.w_ref)
        return complex(lam), complex(ratio)

    def linear_mode(self, omega: float | None = None, iterations: int = 20):
        """Zero-amplitude dominant mode (lambda, r, phi), iterating on w for w-dependent loads."""
        omega = omega or self.w_ref
        lam, ratio = complex(0.0, omega), complex(1.0)
        for _ in range(iterations):
            self.evaluate(1e-12 * self.x_ref, 1.0, 0.0, omega)
            lam, ratio = self.dominant()
            if abs(lam.imag - omega) < 1e-12 * omega:
                break
            omega = lam.imag
        return lam, abs(ratio), math.atan2(ratio.imag, ratio.real)

    def amplitude_fraction(self) -> tuple[float, str]:
        """Largest relative amplitude over its stroke limit, and the body it belongs to."""
        fp = self.out[O.Yp] / self.par[P.LIMP]
        fd = self.out[O.Yd] / self.par[P.LIMD]
        return (fp, "piston") if fp >= fd else (fd, "displacer")

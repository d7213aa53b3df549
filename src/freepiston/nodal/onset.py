"""The nodal model linearized about its equilibrium: the mode with which it leaves rest.

At rest (gas at uniform pressure and nominal temperatures, no flow, bodies centred)
the free nodal model's Jacobian ``df/dy`` over the physical states has, among its
eigenvalues, the engine's oscillatory mode ``sigma + i w``: the growth rate and the
frequency with which the engine starts (``sigma`` > 0) or returns to rest, and the
displacer/piston ratio and phase of that motion (docs/validation.md, section "Onset",
compares it with the linearized model's zero-amplitude mode).

The Jacobian is taken by central differences of the NumPy right-hand side
(:mod:`freepiston.nodal.reference`). At rest every flow is zero, where the upwind
switch of the enthalpy a flow carries has a kink; the central difference takes the
mean of the two one-sided slopes, which is the describing-function (fundamental)
linearization of the switched flux for an oscillating flow.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from ..engine.model import Engine
from ..errors import SolverError
from .model import BODY_STATES, NodalModel, NodalOptions, build_model
from .reference import make_rhs

FD_STEP = 1e-7  # central-difference step, relative to each state's nominal size
FREQUENCY_WINDOW = (0.2, 5.0)  # engine modes searched within these multiples of the estimate


@dataclass(frozen=True)
class RestMode:
    """The dominant oscillatory mode at rest: ``eigenvalue`` ``sigma + i w`` (1/s) and
    ``ratio``, the displacer over the piston motion (relative to the casing) in it."""

    eigenvalue: complex
    ratio: complex


def state_jacobian(model: NodalModel, y: np.ndarray | None = None) -> np.ndarray:
    """Jacobian of the nodal model's physical states at ``y`` (default: its initial state,
    at rest), by central differences of steps ``FD_STEP`` times each state's nominal size."""
    f = make_rhs(model.scal, model.cell, model.ip)
    n = model.n_physical
    y0 = model.y0 if y is None else y
    jac = np.empty((n, n))
    for j in range(n):
        h = FD_STEP * model.scale[j]
        up, down = y0.copy(), y0.copy()
        up[j] += h
        down[j] -= h
        jac[:, j] = (f(0.0, up)[:n] - f(0.0, down)[:n]) / (2.0 * h)
    if not np.all(np.isfinite(jac)):
        where = "at rest" if y is None else "at the given state"
        raise SolverError("nonfinite", f"the nodal right-hand side is not finite {where}")
    return jac


def dominant_mode(eigenvalues: np.ndarray, frequency_estimate: float) -> int | None:
    """Index of the engine's mode among ``eigenvalues`` (1/s): of those whose frequency lies
    within ``FREQUENCY_WINDOW`` of ``frequency_estimate`` (Hz), which leaves out the fast
    flow modes and the real thermal ones, the first of largest real part; None if none."""
    w_est = 2.0 * math.pi * frequency_estimate
    lo, hi = (k * w_est for k in FREQUENCY_WINDOW)
    pick = [i for i in range(eigenvalues.size) if lo < eigenvalues[i].imag < hi]
    return max(pick, key=lambda k: eigenvalues[k].real) if pick else None


def mode_at_rest(engine: Engine, options: NodalOptions | None = None) -> RestMode:
    """Dominant oscillatory mode of the free nodal model about its equilibrium.

    ``options``: :class:`NodalOptions` (mode and initial displacement are overridden:
    free, at rest). The eigenvalue :func:`dominant_mode` picks; raises
    :class:`~freepiston.errors.SolverError` if there is none.
    """
    opts = replace(options or NodalOptions(), mode="free", initial_displacement=0.0)
    model = build_model(engine, opts)
    lam, vec = np.linalg.eig(state_jacobian(model))
    i = dominant_mode(lam, model.frequency_estimate)
    if i is None:
        lo, hi = (k * model.frequency_estimate for k in FREQUENCY_WINDOW)
        raise SolverError("no_mode", f"the nodal model has no oscillatory mode between "
                          f"{lo:.3g} and {hi:.3g} Hz at rest")
    ratio = vec[model.body_index("y_d"), i] / vec[model.body_index("y_p"), i]
    return RestMode(complex(lam[i]), complex(ratio))


@dataclass(frozen=True)
class PressureResponse:
    """The working gas's first-order pressure per unit displacement of each body (Pa/m,
    complex: ``p' = P y'`` for ``y = Re(y' e^{i w t})``) at ``frequency_hz``, the other body
    at rest: ``expansion_*`` and ``compression_*`` of the two working spaces."""

    frequency_hz: float
    expansion_piston: complex
    compression_piston: complex
    expansion_displacer: complex
    compression_displacer: complex

    def mean(self, body: str) -> complex:
        """The two spaces' mean for ``body`` (``piston``, ``displacer``): the lumped model's
        working-gas pressure, which splits the circuit's pressure drop evenly."""
        return 0.5 * (getattr(self, f"expansion_{body}") + getattr(self, f"compression_{body}"))


def pressure_response(engine: Engine, frequency_hz: float,
                      options: NodalOptions | None = None) -> PressureResponse:
    """The gas circuit's linear response at rest to each body's sinusoidal motion.

    With the Jacobian ``J`` at rest (:func:`state_jacobian`) split into the bodies'
    positions and velocities ``b`` and every other state ``g``, a motion ``y e^{i w t}``
    of one body (``v = i w y``) drives ``(i w - J_gg) g = J_gb b``; the pressures follow
    from the states to first order. The linearized model's complex ``P_p``, ``P_d`` are the
    same quantity (docs/linearized.md, Section 4b): this is the check of its gas circuit
    without the bodies' dynamics.
    """
    from . import rhs as compiled

    opts = replace(options or NodalOptions(), mode="free", initial_displacement=0.0)
    model = build_model(engine, opts)
    n = model.n_physical
    jac = state_jacobian(model)
    bodies = [model.body_index(k) for k in BODY_STATES]
    gas = np.array([i for i in range(n) if i not in bodies])
    steps = FD_STEP * model.scale[:n]
    probes = np.repeat(model.y0[None, :], 2 * n, axis=0)
    probes[np.arange(n), np.arange(n)] += steps
    probes[n + np.arange(n), np.arange(n)] -= steps
    p = compiled.diagnostics(np.zeros(2 * n), probes, model.scal, model.cell, model.ip)[0]
    ends = [0, model.n_cells - 1]  # expansion and compression space
    grad = (p[:n, ends] - p[n:, ends]) / (2.0 * steps[:, None])  # (state, space)
    w = 2.0 * math.pi * frequency_hz
    solve = np.linalg.inv(1j * w * np.eye(gas.size) - jac[np.ix_(gas, gas)])
    out = []
    for body in ("p", "d"):
        iy, iv = model.body_index(f"y_{body}"), model.body_index(f"v_{body}")
        ds = np.zeros(n, complex)
        ds[gas] = solve @ (jac[gas, iy] + 1j * w * jac[gas, iv])
        ds[iy], ds[iv] = 1.0, 1j * w
        out += list(ds @ grad)
    return PressureResponse(frequency_hz, *(complex(z) for z in out))

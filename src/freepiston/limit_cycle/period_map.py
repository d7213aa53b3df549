"""Compiled one-period map of the free-mode nodal model (fixed-step RK4).

The map ``P(y, T)`` integrates the autonomous nodal ODE over ``[0, T]`` with exactly
``n_steps`` classical Runge-Kutta steps of ``h = T / n_steps``. With the step count
fixed, ``P`` is a smooth function of the state *and* of the period, so its
derivatives can be taken by finite differences (an adaptive integrator's step
selection would make them noisy). The cycle integrals (accumulator states after
the physical ones) start from zero, so after one map they hold the cycle's work
and heat integrals.

Everything here is Numba-compiled and calls the nodal right-hand side
:func:`freepiston.nodal.kernels.rhs` directly (module-level function: cached).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from ..nodal.kernels import NWORK, rhs
from ..nodal.layout import I_N, I_NPHYS

JIT = {"cache": True, "error_model": "numpy"}


@njit(**JIT)
def rk4_period(y_start, period, n_steps, scal, cell, ip, y_end, traj):
    """Integrate one period from ``y_start`` into ``y_end``; False if the state became non-finite.

    Accumulators (indices ``>= ip[I_NPHYS]``) start at zero. If ``traj`` has
    ``n_steps + 1`` rows, the state after every step is stored there (row 0: start).
    """
    ny = y_start.shape[0]
    nphys = ip[I_NPHYS]
    h = period / n_steps
    k1 = np.empty(ny)
    k2 = np.empty(ny)
    k3 = np.empty(ny)
    k4 = np.empty(ny)
    ytmp = np.empty(ny)
    wk = np.empty((NWORK, ip[I_N]))
    record = traj.shape[0] == n_steps + 1
    for i in range(ny):
        y_end[i] = y_start[i] if i < nphys else 0.0
    if record:
        traj[0, :] = y_end
    t = 0.0
    for step in range(n_steps):
        rhs(t, y_end, scal, cell, ip, k1, wk)
        for i in range(ny):
            ytmp[i] = y_end[i] + 0.5 * h * k1[i]
        rhs(t + 0.5 * h, ytmp, scal, cell, ip, k2, wk)
        for i in range(ny):
            ytmp[i] = y_end[i] + 0.5 * h * k2[i]
        rhs(t + 0.5 * h, ytmp, scal, cell, ip, k3, wk)
        for i in range(ny):
            ytmp[i] = y_end[i] + h * k3[i]
        rhs(t + h, ytmp, scal, cell, ip, k4, wk)
        finite = True
        for i in range(ny):
            y_end[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
            finite = finite and math.isfinite(y_end[i])
        if not finite:
            return False
        t = (step + 1) * h
        if record:
            traj[step + 1, :] = y_end
    return True


@njit(**JIT)
def _embed(y_base, active, x, out):
    """Full state: ``y_base`` with the active entries replaced by ``x``."""
    out[:] = y_base
    for j in range(active.shape[0]):
        out[active[j]] = x[j]


@njit(parallel=True, **JIT)
def map_jacobian(y_base, active, x, period, n_steps, steps, scal, cell, ip):
    """Central-difference derivatives of the map: columns d/dx_j (active states), then d/dT.

    Returns ``(jac, ok)``: ``jac[:, j]`` is the derivative of the *full* end state
    (physical states and cycle integrals) with respect to active state ``j``
    (step ``steps[j]``); the last column is the derivative in the period (step
    ``steps[-1]``). ``ok`` is False if a perturbed integration failed.
    """
    m = active.shape[0]
    ny = y_base.shape[0]
    ncol = m + 1
    plus = np.empty((ncol, ny))
    minus = np.empty((ncol, ny))
    flags = np.ones(2 * ncol, dtype=np.bool_)
    for task in prange(2 * ncol):
        col = task // 2
        sign = 1.0 if task % 2 == 0 else -1.0
        y0 = np.empty(ny)
        traj = np.empty((0, ny))
        xs = x.copy()
        per = period
        if col < m:
            xs[col] += sign * steps[col]
        else:
            per += sign * steps[m]
        _embed(y_base, active, xs, y0)
        out = plus[col] if sign > 0.0 else minus[col]
        flags[task] = rk4_period(y0, per, n_steps, scal, cell, ip, out, traj)
    jac = np.empty((ny, ncol))
    for col in range(ncol):
        for i in range(ny):
            jac[i, col] = (plus[col, i] - minus[col, i]) / (2.0 * steps[col])
    return jac, flags.all()


"""Compiled one-period map of the free-mode nodal model (fixed-step RK4).

The map ``P(y, T)`` integrates the autonomous nodal ODE over ``[0, T]`` with exactly
``n_steps`` classical Runge-Kutta steps of ``h = T / n_steps``. With the step count
fixed, ``P`` is a smooth function of the state *and* of the period, so its
derivatives can be taken by finite differences (an adaptive integrator's step
selection would make them noisy). The cycle integrals (accumulator states after
the physical ones) start from zero, so after one map they hold the cycle's work
and heat integrals.

Everything here is Numba-compiled and calls the nodal right-hand side
:func:`freepiston.nodal.kernels.rhs` directly (a module-level function, so the
compiled code is cached), reached through the adapter :mod:`._nodal`.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from ._nodal import (
    C_AFLOW,
    C_DH,
    C_DVD,
    C_DVP,
    C_HT,
    C_V0,
    HT_TUBE,
    I_N,
    I_NPHYS,
    I_NSPR,
    I_OF,
    I_OM,
    I_OMECH,
    I_OSPR,
    I_OU,
    M_YD,
    M_YP,
    NWORK,
    S_AP,
    S_AR,
    S_B,
    S_CV,
    S_G_B,
    S_G_GS,
    S_NB,
    S_NGS,
    S_PB0,
    S_PGS0,
    S_PR,
    S_R,
    S_RHO_B0,
    S_RHO_GS0,
    S_VB0,
    S_VGS0,
    rhs,
    viscosity,
)

JIT = {"cache": True, "error_model": "numpy"}


@njit(**JIT)
def rk4_step(t, y, h, k1, scal, cell, ip, out, k2, k3, k4, ytmp, wk):
    """One classical RK4 step from ``(t, y)`` with ``k1 = f(y)`` given; result in ``out``."""
    ny = y.shape[0]
    for i in range(ny):
        ytmp[i] = y[i] + 0.5 * h * k1[i]
    rhs(t + 0.5 * h, ytmp, scal, cell, ip, k2, wk)
    for i in range(ny):
        ytmp[i] = y[i] + 0.5 * h * k2[i]
    rhs(t + 0.5 * h, ytmp, scal, cell, ip, k3, wk)
    for i in range(ny):
        ytmp[i] = y[i] + h * k3[i]
    rhs(t + h, ytmp, scal, cell, ip, k4, wk)
    for i in range(ny):
        out[i] = y[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])


@njit(**JIT)
def hermite_value(theta, h, a, fa, b, fb):
    """Cubic Hermite interpolant between ``(a, fa)`` and ``(b, fb)`` at ``theta`` in [0, 1]."""
    t2 = theta * theta
    t3 = t2 * theta
    return ((2 * t3 - 3 * t2 + 1) * a + (t3 - 2 * t2 + theta) * h * fa
            + (-2 * t3 + 3 * t2) * b + (t3 - t2) * h * fb)


@njit(**JIT)
def switch_value(kind, j, theta, h, y0, f0, y1, f1, scal, cell, ip):
    """Switching function of a kink of the right-hand side on the step's cubic interpolant.

    ``kind`` 0: the flow ``mdot_j`` (upwind enthalpy, ``|mdot|`` terms reverse at 0);
    ``kind`` 1: ``Re - Re*`` of tube cell ``j`` (Re* where Dittus-Boelter meets 3.66);
    ``kind`` 2: ``p_c - p`` of centering port ``j`` (0: gas spring, 1: bounce space), whose
    leak flow reverses there (upwind enthalpy).
    """
    of = ip[I_OF]
    if kind == 0:
        return hermite_value(theta, h, y0[of + j], f0[of + j], y1[of + j], f1[of + j])
    if kind == 2:
        return port_switch(j, theta, h, y0, f0, y1, f1, scal, cell, ip)
    n = ip[I_N]
    flow = 0.0
    if j > 0:
        k = of + j - 1
        flow += abs(hermite_value(theta, h, y0[k], f0[k], y1[k], f1[k]))
    if j < n - 1:
        k = of + j
        flow += abs(hermite_value(theta, h, y0[k], f0[k], y1[k], f1[k]))
    km, ku = ip[I_OM] + j, ip[I_OU] + j
    m = hermite_value(theta, h, y0[km], f0[km], y1[km], f1[km])
    u = hermite_value(theta, h, y0[ku], f0[ku], y1[ku], f1[ku])
    temp = u / (m * scal[S_CV])
    mu = viscosity(temp, math.log(temp), scal)
    # the kink of correlations.tube_nusselt: max(3.66, 0.023 Re^0.8 Pr^0.4)
    re_kink = (3.66 / (0.023 * scal[S_PR] ** 0.4)) ** 1.25
    return 0.5 * flow * cell[C_DH, j] / (cell[C_AFLOW, j] * mu) - re_kink


@njit(**JIT)
def port_switch(j, theta, h, y0, f0, y1, f1, scal, cell, ip):
    """``p_c - p`` across centering port ``j`` on the step's interpolant (the leak
    ``m' = G w(y) (p_c - p)`` reverses at zero; kernels.springs gives the laws)."""
    n, om, ou, ome, osp = ip[I_N], ip[I_OM], ip[I_OU], ip[I_OMECH], ip[I_OSPR]
    yp = hermite_value(theta, h, y0[ome + M_YP], f0[ome + M_YP], y1[ome + M_YP], f1[ome + M_YP])
    yd = hermite_value(theta, h, y0[ome + M_YD], f0[ome + M_YD], y1[ome + M_YD], f1[ome + M_YD])
    kc, ku, ks = om + n - 1, ou + n - 1, osp + j
    m = hermite_value(theta, h, y0[kc], f0[kc], y1[kc], f1[kc])
    u = hermite_value(theta, h, y0[ku], f0[ku], y1[ku], f1[ku])
    ms = hermite_value(theta, h, y0[ks], f0[ks], y1[ks], f1[ks])
    vol = cell[C_V0, n - 1] + cell[C_DVP, n - 1] * yp + cell[C_DVD, n - 1] * yd
    rho = m / vol
    p_c = rho * scal[S_R] * (u / (m * scal[S_CV])) * (1.0 + scal[S_B] * rho)
    if j == 0:
        p = scal[S_PGS0] * (ms / (scal[S_VGS0] - scal[S_AR] * yd) / scal[S_RHO_GS0]) ** scal[S_NGS]
    else:
        p = scal[S_PB0] * (ms / (scal[S_VB0] - scal[S_AP] * yp) / scal[S_RHO_B0]) ** scal[S_NB]
    return p_c - p


@njit(**JIT)
def first_switch(y0, f0, y1, f1, h, scal, cell, ip, skip_kind, skip):
    """Earliest ``theta`` in (0, 1] where a switching function changes sign in the step
    (bisection on the interpolant), with its ``(kind, index)``; ``theta = 2`` if none.
    The switch just located (``skip_kind, skip``) is ignored."""
    best, best_kind, best_j = 2.0, -1, -1
    n = ip[I_N]
    for kind in range(3):
        for j in range(n - 1 if kind == 0 else (n if kind == 1 else ip[I_NSPR])):
            if (kind == skip_kind and j == skip) or (kind == 1 and cell[C_HT, j] != HT_TUBE):
                continue
            if kind == 2 and scal[S_G_GS if j == 0 else S_G_B] <= 0.0:
                continue
            a = switch_value(kind, j, 0.0, h, y0, f0, y1, f1, scal, cell, ip)
            b = switch_value(kind, j, 1.0, h, y0, f0, y1, f1, scal, cell, ip)
            if a == 0.0 or (a > 0.0) == (b > 0.0) or not (math.isfinite(a) and math.isfinite(b)):
                continue
            lo, hi = 0.0, 1.0
            for _ in range(50):
                mid = 0.5 * (lo + hi)
                g = switch_value(kind, j, mid, h, y0, f0, y1, f1, scal, cell, ip)
                if (g > 0.0) == (a > 0.0):
                    lo = mid
                else:
                    hi = mid
            theta = 0.5 * (lo + hi)
            if theta < best:
                best, best_kind, best_j = theta, kind, j
    return best, best_kind, best_j


@njit(**JIT)
def rk4_period(y_start, period, n_steps, scal, cell, ip, y_end, traj):
    """Integrate one period from ``y_start`` into ``y_end``; False if the state became non-finite.

    ``n_steps`` RK4 steps of ``h = T / n_steps``; a step in which a flow reverses is
    split at the reversal (located on the cubic Hermite interpolant of the step),
    where the right-hand side has kinks (upwind enthalpy, ``|mdot|`` in the Reynolds
    number): both parts are then smooth, the local error stays fourth order, and
    the map stays smooth in the state. Accumulators (indices ``>= ip[I_NPHYS]``)
    start at zero. If ``traj`` has ``n_steps + 1`` rows, the state after every
    step is stored there (row 0: start).
    """
    ny = y_start.shape[0]
    nphys = ip[I_NPHYS]
    of = ip[I_OF]
    h = period / n_steps
    k1 = np.empty(ny)
    k2 = np.empty(ny)
    k3 = np.empty(ny)
    k4 = np.empty(ny)
    f1 = np.empty(ny)
    ytmp = np.empty(ny)
    y1 = np.empty(ny)
    wk = np.empty((NWORK, ip[I_N]))
    record = traj.shape[0] == n_steps + 1
    for i in range(ny):
        y_end[i] = y_start[i] if i < nphys else 0.0
    if record:
        traj[0, :] = y_end
    rhs(0.0, y_end, scal, cell, ip, k1, wk)
    for step in range(n_steps):
        t, t_stop, skip_kind, skip = step * h, (step + 1) * h, -1, -1
        for _ in range(4 * ip[I_N]):
            hs = t_stop - t
            rk4_step(t, y_end, hs, k1, scal, cell, ip, y1, k2, k3, k4, ytmp, wk)
            rhs(t_stop, y1, scal, cell, ip, f1, wk)
            theta, kind, which = first_switch(y_end, k1, y1, f1, hs, scal, cell, ip, skip_kind,
                                              skip)
            if theta >= 1.0 or theta * hs < 1e-12 * h:
                break
            hk = theta * hs  # step exactly to the switch, then on from there
            rk4_step(t, y_end, hk, k1, scal, cell, ip, y1, k2, k3, k4, ytmp, wk)
            if kind == 0:
                y1[of + which] = 0.0
            y_end[:] = y1
            t += hk
            rhs(t, y_end, scal, cell, ip, k1, wk)
            skip_kind, skip = kind, which
        finite = True
        for i in range(ny):
            y_end[i] = y1[i]
            k1[i] = f1[i]
            finite = finite and math.isfinite(y_end[i])
        if not finite:
            return False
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


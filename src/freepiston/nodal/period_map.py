"""Compiled one-period map of the free-mode nodal model (RK4 on a fixed grid) and its
exact derivatives (tangent-linear RK4).

The map ``P(y, T)`` integrates the autonomous nodal ODE over ``[0, T]`` with classical
Runge-Kutta steps between the points ``T grid[k]`` of a grid of fractions of the period.
With the grid fixed, ``P`` is a smooth function of the state *and* of the period (an
adaptive integrator's step selection would make it rough). Steps are split where the
right-hand side has a kink (:func:`first_switch`). The derivatives of ``P`` are those
of the discrete map itself: the tangents are carried through the same steps and
stages (:func:`tangent_step`) and through the moving split points
(:func:`split_tangents`), the Jacobian-vector products by directional differences of
the right-hand side on the branch of each kink the stage state is on
(:func:`directional`). The cycle integrals (accumulator states after the physical ones)
start from zero, so after one map they hold the cycle's work and heat integrals.

Everything here is Numba-compiled and calls the nodal right-hand side
:func:`freepiston.nodal.rhs.rhs` directly (a module-level function, so the
compiled code is cached); code above the nodal package reaches it through
:class:`freepiston.nodal.driver.PeriodMap`.
"""

from __future__ import annotations

import math
import os

import numpy as np
from numba import config, njit, prange

from ..physics import laws

# The parallel kernels below must leave the process able to fork (the sweep's worker pool
# forks): GNU OpenMP, Numba's default layer on Linux, aborts a forked child that runs a
# parallel kernel. "forksafe" is TBB where installed, else Numba's own workqueue.
if "NUMBA_THREADING_LAYER" not in os.environ:
    config.THREADING_LAYER = "forksafe"
from .layout import (
    C_AFLOW,
    C_DH,
    C_DVD,
    C_DVP,
    C_HT,
    C_ISO,
    C_TNOM,
    C_V0,
    HT_TUBE,
    I_N,
    I_NPHYS,
    I_NSPR,
    I_NSPS,
    I_OF,
    I_OM,
    I_OMECH,
    I_OSPR,
    I_OSPS,
    I_OU,
    M_YD,
    M_YP,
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
    S_SEAL_B,
    S_SEAL_GS,
    S_VB0,
    S_VGS0,
)
from .rhs import NWORK, face_stencil, rhs, viscosity

JIT = {"cache": True, "error_model": "numpy"}
tube_laminar_reynolds = njit(**JIT)(laws.tube_laminar_reynolds)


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
    leak flow reverses there (upwind enthalpy); ``kind`` 3: the minmod limiter of the face
    temperature of flow ``j // 3`` (:func:`limiter_switch`).
    """
    of = ip[I_OF]
    if kind == 0:
        return hermite_value(theta, h, y0[of + j], f0[of + j], y1[of + j], f1[of + j])
    if kind == 2:
        return port_switch(j, theta, h, y0, f0, y1, f1, scal, cell, ip)
    if kind == 3:
        return limiter_switch(j, theta, h, y0, f0, y1, f1, scal, cell, ip)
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
    re_kink = tube_laminar_reynolds(scal[S_PR])  # the kink of laws.tube_nusselt
    return 0.5 * flow * cell[C_DH, j] / (cell[C_AFLOW, j] * mu) - re_kink


@njit(**JIT)
def port_switch(j, theta, h, y0, f0, y1, f1, scal, cell, ip):
    """``p_c - p`` across centering port ``j`` on the step's interpolant (the leak
    ``m' = G w(y) (p_c - p)`` reverses at zero; rhs.springs gives the laws)."""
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
    if ip[I_NSPS] > 0:  # the entropy factor of the spring's wall heat transfer
        ks = ip[I_OSPS] + j
        p *= hermite_value(theta, h, y0[ks], f0[ks], y1[ks], f1[ks])
    return p_c - p


@njit(**JIT)
def cell_temperature(i, theta, h, y0, f0, y1, f1, scal, cell, ip):
    """Gas temperature of cell ``i`` on the step's interpolant (as rhs.gas_state)."""
    if cell[C_ISO, i] != 0.0:
        return cell[C_TNOM, i]
    km, ku = ip[I_OM] + i, ip[I_OU] + i
    m = hermite_value(theta, h, y0[km], f0[km], y1[km], f1[km])
    u = hermite_value(theta, h, y0[ku], f0[ku], y1[ku], f1[ku])
    return u / (m * scal[S_CV])


@njit(**JIT)
def limiter_slopes(face, forward, theta, h, y0, f0, y1, f1, scal, cell, ip):
    """``(limited, s1, s2)``: the minmod slopes ``s1 = T_up - T_far``, ``s2 = T_down - T_up``
    of the face temperature of flow ``face`` in the direction ``forward`` (the kernel's own
    stencil), on the step's interpolant; ``limited`` False if that face is not limited."""
    up, down, far, limited = face_stencil(face, forward, cell, ip[I_N])
    if not limited:
        return False, 0.0, 0.0
    t_up = cell_temperature(up, theta, h, y0, f0, y1, f1, scal, cell, ip)
    s1 = t_up - cell_temperature(far, theta, h, y0, f0, y1, f1, scal, cell, ip)
    s2 = cell_temperature(down, theta, h, y0, f0, y1, f1, scal, cell, ip) - t_up
    return True, s1, s2


@njit(**JIT)
def limiter_switch(j, theta, h, y0, f0, y1, f1, scal, cell, ip):
    """Kinks of the minmod-limited face temperature ``T_up + minmod(s1, s2) / 2`` of flow
    ``face = j // 3``: ``s1`` (``j % 3 == 0``), ``s2`` (1) and ``s1 - s2`` (2; where
    ``|s1| = |s2|`` with a common sign; :func:`limiter_slopes`). The flow direction is that
    at the start of the step (at its end if the flow starts at 0, after a reversal): the
    part of a step beyond a reversal is a step of its own once the reversal is split off.
    1 if the face is not limited."""
    face, which = j // 3, j % 3
    k = ip[I_OF] + face
    forward = (y0[k] >= 0.0) if y0[k] != 0.0 else (y1[k] >= 0.0)
    limited, s1, s2 = limiter_slopes(face, forward, theta, h, y0, f0, y1, f1, scal, cell, ip)
    if not limited:
        return 1.0
    return s1 if which == 0 else (s2 if which == 1 else s1 - s2)


@njit(**JIT)
def first_switch(y0, f0, y1, f1, h, g0, g1, scal, cell, ip, skip_kind, skip):
    """Earliest ``theta`` in (0, 1] where a switching function changes sign in the step
    (bisection on the interpolant), with its ``(kind, index)``; ``theta = 2`` if none.
    ``g0``, ``g1``: the switching functions at the ends (:func:`kink_values`). The switch
    just located (``skip_kind, skip``) is ignored."""
    best, best_kind, best_j = 2.0, -1, -1
    n, of = ip[I_N], ip[I_OF]
    counts = (n - 1, n, ip[I_NSPR], 3 * (n - 1))
    pos = -1
    for kind in range(4):
        for j in range(counts[kind]):
            pos += 1
            if (kind == skip_kind and j == skip) or not kink_active(kind, j, scal, cell):
                continue
            a, b = g0[pos], g1[pos]
            k = of + j // 3
            if kind == 3 and (y0[k] == 0.0 or (y0[k] > 0.0) != (y1[k] > 0.0)):
                # the flow reverses: the limiter of the direction at the start, both ends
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
def rk4_period(y_start, period, grid, scal, cell, ip, y_end, traj):
    """Integrate one period from ``y_start`` into ``y_end``; False if the state became non-finite.

    RK4 steps from ``t = T grid[k]`` to ``T grid[k + 1]`` (``grid``: increasing fractions of
    the period from 0 to 1, fixed while Newton iterates); a step in which a switching
    function changes sign (:func:`switch_value`: a flow reversal, with upwind enthalpy and
    ``|mdot|`` terms, the tube Nusselt law, a centering-port reversal, a limiter kink) is
    split there (located on the cubic Hermite interpolant of the step): both parts are
    then smooth, the local error stays fourth order, and the map stays smooth in the
    state. Accumulators (indices ``>= ip[I_NPHYS]``) start at zero. If ``traj`` has a row
    per grid point, the state after every step is stored there (row 0: start).
    """
    none = np.empty((0, y_start.shape[0]))
    return _period(y_start, period, grid, scal, cell, ip, y_end, traj, none, np.empty(0),
                   np.empty(0), 1.0)


@njit(**JIT)
def _period(y_start, period, grid, scal, cell, ip, y_end, traj, tang, rate, scale, rel):
    """:func:`rk4_period`, and the tangents ``tang`` (rows) carried along by the same steps.

    ``tang[c]`` is a tangent vector of the start state; on return it is the derivative of
    the end state along it, and of the period for ``rate[c] = 1`` (the derivative of the
    discrete map: :func:`tangent_step` for each step, :func:`switch_shift` for the moving
    split points; ``rel``: relative step of the directional differences).
    """
    ny, ncol = y_start.shape[0], tang.shape[0]
    nphys = ip[I_NPHYS]
    of = ip[I_OF]
    n_steps = grid.shape[0] - 1
    k1 = np.empty(ny)
    f1 = np.empty(ny)
    y1 = np.empty(ny)
    ys = np.empty(ny)
    rk = np.empty((5, ny))
    wk = np.empty((NWORK, ip[I_N]))
    work = np.empty((9, ny))
    scratch = np.empty((4, ny))
    gk = np.empty((6, kink_count(ip)))
    g_end, g_trial = np.empty(kink_count(ip)), np.empty(kink_count(ip))
    trial = np.empty_like(tang)  # tangents of the trial step, and J(y) tang of its start
    dk1 = np.empty_like(tang)
    dt = np.empty(ncol)  # derivatives of the current time, of the step end, of a step length
    dstop = np.empty(ncol)
    dh = np.empty(ncol)
    record = traj.shape[0] == n_steps + 1
    for i in range(ny):
        y_end[i] = y_start[i] if i < nphys else 0.0
    if record:
        traj[0, :] = y_end
    rhs(0.0, y_end, scal, cell, ip, k1, wk)
    kink_values(y_end, scal, cell, ip, g_end)
    for step in range(n_steps):
        t, t_stop, skip_kind, skip = period * grid[step], period * grid[step + 1], -1, -1
        h = t_stop - t
        for c in range(ncol):
            dt[c], dstop[c] = rate[c] * t, rate[c] * t_stop
        for _ in range(4 * ip[I_N]):
            hs = t_stop - t
            rk4_step(t, y_end, hs, k1, scal, cell, ip, y1, rk[0], rk[1], rk[2], rk[3], wk)
            rhs(t_stop, y1, scal, cell, ip, f1, wk)
            kink_values(y1, scal, cell, ip, g_trial)
            for c in range(ncol):
                dh[c] = dstop[c] - dt[c]
            tangent_step(t, y_end, hs, k1, tang, dh, trial, dk1, scale, rel, scal, cell, ip,
                         work, scratch, gk, wk)
            theta, kind, which = first_switch(y_end, k1, y1, f1, hs, g_end, g_trial, scal, cell,
                                              ip, skip_kind, skip)
            if theta >= 1.0 or theta * hs < 1e-12 * h:
                break
            hk = theta * hs  # step exactly to the switch, then on from there
            rk4_step(t, y_end, hk, k1, scal, cell, ip, ys, rk[0], rk[1], rk[2], rk[3], wk)
            if kind == 0:
                ys[of + which] = 0.0
            split_tangents(t, hs, theta, kind, which, y_end, k1, y1, f1, g_trial, tang, trial,
                           dk1, dh, dt, scale, rel, scal, cell, ip, work, scratch, gk, rk[4], wk)
            y_end[:] = ys
            t += hk
            rhs(t, y_end, scal, cell, ip, k1, wk)
            kink_values(y_end, scal, cell, ip, g_end)
            skip_kind, skip = kind, which
        finite = True
        g_end[:] = g_trial
        for i in range(ny):
            y_end[i] = y1[i]
            k1[i] = f1[i]
            finite = finite and math.isfinite(y_end[i])
        for c in range(ncol):
            for i in range(ny):
                tang[c, i] = trial[c, i]
                finite = finite and math.isfinite(tang[c, i])
        if not finite:
            return False
        if record:
            traj[step + 1, :] = y_end
    return True


@njit(**JIT)
def kink_active(kind, j, scal, cell):
    """True if switching function ``(kind, j)`` marks a kink of this model."""
    if kind == 1:
        return cell[C_HT, j] == HT_TUBE
    if kind == 2:  # a centering port or a clearance seal
        return (scal[S_G_GS if j == 0 else S_G_B] > 0.0
                or scal[S_SEAL_GS if j == 0 else S_SEAL_B] > 0.0)
    return True


@njit(**JIT)
def kink_count(ip):
    """Number of switching functions: flows, tube cells, centering ports, limiter kinks."""
    n = ip[I_N]
    return (n - 1) + n + ip[I_NSPR] + 3 * (n - 1)


@njit(**JIT)
def kink_values(y, scal, cell, ip, out):
    """Every switching function (:func:`switch_value`, in the order of :func:`kink_count`) at
    the state ``y``; 1 where the kink is absent from the model."""
    n, of, nspr = ip[I_N], ip[I_OF], ip[I_NSPR]
    for j in range(n - 1):
        out[j] = y[of + j]
    for kind, first, count in ((1, n - 1, n), (2, 2 * n - 1, nspr)):
        for j in range(count):
            out[first + j] = switch_value(kind, j, 0.0, 1.0, y, y, y, y, scal, cell, ip) \
                if kink_active(kind, j, scal, cell) else 1.0
    pos = 2 * n - 1 + nspr
    for face in range(n - 1):  # the limiter, as limiter_switch but its slopes once
        limited, s1, s2 = limiter_slopes(face, y[of + face] >= 0.0, 0.0, 1.0, y, y, y, y,
                                         scal, cell, ip)
        if limited:
            out[pos], out[pos + 1], out[pos + 2] = s1, s2, s1 - s2
        else:
            out[pos:pos + 3] = 1.0
        pos += 3


@njit(**JIT)
def kink_track(traj, scal, cell, ip):
    """The switching functions (:func:`kink_values`) at every row of a recorded map."""
    out = np.empty((traj.shape[0], kink_count(ip)))
    for i in range(traj.shape[0]):
        kink_values(traj[i], scal, cell, ip, out[i])
    return out


@njit(**JIT)
def stencil(y, g0, v, eps, scal, cell, ip, ytmp, g1):
    """Side and step of a difference of the right-hand side along ``v`` from ``y`` that stays
    on ``y``'s side of every kink (``g0``: the switching functions at ``y``).

    A kink within two steps makes the difference one-sided, away from it (``side`` +-1);
    if two such kinks lie on opposite sides, the step is cut to half the nearer distance
    and the difference is central (``side`` 0). Returns ``(side, eps)``.
    """
    for i in range(y.shape[0]):
        ytmp[i] = y[i] + eps * v[i]
    kink_values(ytmp, scal, cell, ip, g1)
    side, conflict, nearest = 0.0, False, math.inf
    for i in range(g0.shape[0]):
        dg = g1[i] - g0[i]  # change over one step along v (the functions are smooth)
        if dg == 0.0 or g0[i] == 0.0 or abs(g0[i]) >= 2.0 * abs(dg):
            continue  # not moved, on the kink itself (no side), or beyond two steps
        away = 1.0 if g0[i] * dg > 0.0 else -1.0
        conflict = conflict or (side != 0.0 and side != away)
        side = away
        nearest = min(nearest, abs(g0[i] / dg))
    if conflict:
        return 0.0, eps * max(0.5 * nearest, 1e-4)
    return side, eps


@njit(**JIT)
def directional(t, y, fy, g0, v, scale, rel, scal, cell, ip, out, work, g1, wk):
    """``out = J(y) v``, the derivative of the right-hand side along ``v`` (``fy = f(y)``,
    ``g0`` its switching functions): central differences with step ``rel`` in the largest
    scaled component of ``v``, one-sided (second order) next to a kink (:func:`stencil`).
    ``work``: 4 scratch rows."""
    ny, nphys = y.shape[0], ip[I_NPHYS]
    size = 0.0
    for i in range(nphys):
        size = max(size, abs(v[i]) / scale[i])
    if size == 0.0:
        out[:] = 0.0
        return
    ytmp, fp, fm = work[0], work[1], work[2]
    side, eps = stencil(y, g0, v, rel / size, scal, cell, ip, ytmp, g1)
    a, b = (eps, -eps) if side == 0.0 else (side * eps, 2.0 * side * eps)
    for i in range(ny):
        ytmp[i] = y[i] + a * v[i]
    rhs(t, ytmp, scal, cell, ip, fp, wk)
    for i in range(ny):
        ytmp[i] = y[i] + b * v[i]
    rhs(t, ytmp, scal, cell, ip, fm, wk)
    for i in range(ny):
        if side == 0.0:
            out[i] = (fp[i] - fm[i]) / (2.0 * eps)
        else:
            out[i] = (4.0 * fp[i] - fm[i] - 3.0 * fy[i]) / (2.0 * a)


@njit(**JIT)
def tangent_step(t, y, h, k1, src, dh, dst, dk1, scale, rel, scal, cell, ip, work, scratch,
                 gk, wk):
    """Tangents ``dst`` (rows) after the RK4 step ``(t, y, h)`` (``k1 = f(y)``) of the tangents
    ``src`` at its start, with step-length derivatives ``dh`` (``dst`` may be ``src``).

    The derivative of :func:`rk4_step`: stage tangents ``dY_i = v + c_i h dK_(i-1) +
    c_i dh K_(i-1)``, ``dK_i = J(Y_i) dY_i`` (:func:`directional`), ``d out = v + h/6 sum
    b_i dK_i + dh/6 sum b_i K_i``; ``dk1`` receives ``J(y) v``. ``work``: 9 rows,
    ``scratch``: 4 rows, ``gk``: 6 rows for switching functions.
    """
    ncol = src.shape[0]
    if ncol == 0:
        return
    ny = y.shape[0]
    d, dk, acc = work[6], work[7], work[8]
    kink_values(y, scal, cell, ip, gk[0])
    prev = k1
    for s in range(3):  # stages Y2..Y4 in rows 0-2, their slopes K2..K4 in rows 3-5
        c = 1.0 if s == 2 else 0.5
        stage = work[s]
        for i in range(ny):
            stage[i] = y[i] + c * h * prev[i]
        prev = work[3 + s]
        rhs(t + c * h, stage, scal, cell, ip, prev, wk)
        kink_values(stage, scal, cell, ip, gk[1 + s])
    for col in range(ncol):
        v, r = src[col], dh[col] / h
        directional(t, y, k1, gk[0], v, scale, rel, scal, cell, ip, dk, scratch, gk[5], wk)
        for i in range(ny):
            dk1[col, i] = dk[i]
            acc[i] = dk[i] + r * k1[i]
        prev = k1
        for s in range(3):
            c = 1.0 if s == 2 else 0.5
            for i in range(ny):
                d[i] = v[i] + c * h * (dk[i] + r * prev[i])
            prev = work[3 + s]
            directional(t + c * h, work[s], prev, gk[1 + s], d, scale, rel, scal, cell, ip, dk,
                        scratch, gk[5], wk)
            w = 1.0 if s == 2 else 2.0
            for i in range(ny):
                acc[i] += w * (dk[i] + r * prev[i])
        out = dst[col]
        for i in range(ny):
            out[i] = v[i] + h / 6.0 * acc[i]


@njit(**JIT)
def split_tangents(t, hs, theta, kind, which, y0, k1, y1, f1, g1, tang, trial, dk1, dh, dt,
                   scale, rel, scal, cell, ip, work, scratch, gk, df1, wk):
    """Carry the tangents ``tang`` to the switch ``(kind, which)`` at ``t + theta hs`` that
    splits the trial step from ``(t, y0)`` to ``(t + hs, y1)`` (``k1``, ``f1``: the slopes,
    ``g1``: the switching functions at ``y1``; ``trial``: the trial step's tangents, ``dk1``:
    ``J(y0) tang``; ``dh``: the derivatives of ``hs``). The split point moves with the
    data of the step (:func:`switch_shift`), which changes the length of the part up to it
    (``dh`` on return) and the time (``dt`` advanced); a reversed flow is set to 0 there,
    so its tangent is 0 too."""
    for c in range(tang.shape[0]):
        directional(t + hs, y1, f1, g1, trial[c], scale, rel, scal, cell, ip, df1, scratch,
                    gk[5], wk)
        shift = switch_shift(kind, which, theta, hs, y0, k1, y1, f1, tang[c], dk1[c], trial[c],
                             df1, dh[c], scale, rel, scal, cell, ip, scratch)
        dh[c] = hs * shift + theta * dh[c]
        dt[c] += dh[c]
    tangent_step(t, y0, theta * hs, k1, tang, dh, tang, dk1, scale, rel, scal, cell, ip, work,
                 scratch, gk, wk)
    if kind == 0:
        for c in range(tang.shape[0]):
            tang[c, ip[I_OF] + which] = 0.0


@njit(**JIT)
def switch_shift(kind, j, theta, h, y0, f0, y1, f1, d0, df0, d1, df1, dh, scale, rel, scal,
                 cell, ip, work):
    """Derivative of the split point ``theta`` of switch ``(kind, j)`` (the root of
    :func:`switch_value` on the step's interpolant) along the derivatives ``(d0, df0, d1,
    df1, dh)`` of its data ``(y0, f0, y1, f1, h)``: ``-dG / (dG/dtheta)``, both by central
    differences. ``work``: 4 scratch rows."""
    size = 0.0
    for i in range(ip[I_NPHYS]):
        size = max(size, abs(d0[i]) / scale[i], abs(d1[i]) / scale[i])
    eta = 1e-7
    g_theta = (switch_value(kind, j, theta + eta, h, y0, f0, y1, f1, scal, cell, ip)
               - switch_value(kind, j, theta - eta, h, y0, f0, y1, f1, scal, cell, ip)) / (2 * eta)
    if (size == 0.0 and dh == 0.0) or g_theta == 0.0:
        return 0.0
    eps = rel / max(size, abs(dh) / h)
    a, fa, b, fb = work[0], work[1], work[2], work[3]
    g = np.empty(2)
    for k in range(2):
        e = eps if k == 0 else -eps
        for i in range(y0.shape[0]):
            a[i], fa[i] = y0[i] + e * d0[i], f0[i] + e * df0[i]
            b[i], fb[i] = y1[i] + e * d1[i], f1[i] + e * df1[i]
        g[k] = switch_value(kind, j, theta, h + e * dh, a, fa, b, fb, scal, cell, ip)
    return -(g[0] - g[1]) / (2.0 * eps) / g_theta


@njit(**JIT)
def _embed(y_base, active, x, out):
    """Full state: ``y_base`` with the active entries replaced by ``x``."""
    out[:] = y_base
    for j in range(active.shape[0]):
        out[active[j]] = x[j]


@njit(parallel=True, **JIT)
def map_jacobian(y_base, active, x, period, grid, steps, scal, cell, ip):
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
        flags[task] = rk4_period(y0, per, grid, scal, cell, ip, out, traj)
    jac = np.empty((ny, ncol))
    for col in range(ncol):
        for i in range(ny):
            jac[i, col] = (plus[col, i] - minus[col, i]) / (2.0 * steps[col])
    return jac, flags.all()



@njit(parallel=True, **JIT)
def map_tangent(y_base, active, x, period, grid, scale, rel, chunks, scal, cell, ip):
    """Exact derivatives of the map (tangent-linear RK4): columns d/dx_j, then d/dT.

    Returns ``(jac, y_end, ok)`` like :func:`map_jacobian`, plus the end state of the
    unperturbed map. The columns are integrated in ``chunks`` parallel groups, each
    with its own copy of the (identical) base trajectory; ``rel``: relative step of the
    directional differences of the right-hand side (:func:`directional`).
    """
    m, ny = active.shape[0], y_base.shape[0]
    y0 = np.empty(ny)
    _embed(y_base, active, x, y0)
    jac = np.empty((ny, m + 1))
    ends = np.empty((chunks, ny))
    flags = np.ones(chunks, dtype=np.bool_)
    for part in prange(chunks):
        lo, hi = part * (m + 1) // chunks, (part + 1) * (m + 1) // chunks
        tang = np.zeros((hi - lo, ny))
        rate = np.zeros(hi - lo)
        for c in range(lo, hi):
            if c < m:
                tang[c - lo, active[c]] = 1.0
            else:
                rate[c - lo] = 1.0  # the period: d ln T = 1 (the column is T dP/dT)
        flags[part] = _period(y0, period, grid, scal, cell, ip, ends[part],
                              np.empty((0, ny)), tang, rate, scale, rel)
        for c in range(lo, hi):
            for i in range(ny):
                jac[i, c] = tang[c - lo, i] / (period if c == m else 1.0)
    return jac, ends[0].copy(), flags.all()

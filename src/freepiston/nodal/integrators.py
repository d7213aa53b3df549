"""Compiled integrators of the nodal model: the stepping loop (DOPRI5 or the ROS34PW2
Rosenbrock W-method), its step control, events and continuous extension.

Numba-compiled like the right-hand side they step (:mod:`freepiston.nodal.rhs`), on
the flat arrays of :mod:`freepiston.nodal.layout`.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from .layout import (
    I_N,
    I_NPHYS,
    I_NSPR,
    I_OM,
    I_OMECH,
    I_OSPR,
    M_VD,
    M_YD,
    M_YP,
    METHOD_DOPRI5,
    METHOD_ROSENBROCK,
    S_LIM_D,
    S_LIM_P,
)
from .rhs import JIT, KERNEL, NWORK, rhs

# integrator status codes
ST_CYCLE, ST_COLLISION, ST_TIMEOUT, ST_FAIL, ST_MAXSTEPS = range(5)


# --- integrators -------------------------------------------------------------------------
# Both methods share the stepping loop (:func:`integrate_loop`): step-size control, events,
# samples and the continuous extension, held as the five coefficient rows of Hairer's CONTD5.

# DOPRI5 (Dormand-Prince 5(4), Hairer & Wanner's DOPRI5 coefficients)
A21 = 1.0 / 5.0
A31, A32 = 3.0 / 40.0, 9.0 / 40.0
A41, A42, A43 = 44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0
A51, A52, A53, A54 = 19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0
A61, A62, A63, A64, A65 = (9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0,
                           -5103.0 / 18656.0)
B1, B3, B4, B5, B6 = 35.0 / 384.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0
PI_BETA = 0.08
E1, E3, E4, E5, E6, E7 = (71.0 / 57600.0, -71.0 / 16695.0, 71.0 / 1920.0, -17253.0 / 339200.0,
                          22.0 / 525.0, -1.0 / 40.0)
D1, D3, D4, D5, D6, D7 = (-12715105075.0 / 11282082432.0, 87487479700.0 / 32700410799.0,
                          -10690763975.0 / 1880347072.0, 701980252875.0 / 199316789632.0,
                          -1453857185.0 / 822651844.0, 69997945.0 / 29380423.0)


def _ros34pw2() -> tuple[float, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """ROS34PW2 (Rang & Angermann 2005): 4 stages, order 3 for any Jacobian approximation (a
    W-method), embedded order 2, stiffly accurate and L-stable. Returned in the form without
    Jacobian-vector products (Hairer & Wanner IV.7): ``(gamma, A, C, m, e, c)``."""
    g = 4.3586652150845900e-01
    alpha = np.zeros((4, 4))
    gam = np.diag(np.full(4, g))
    alpha[1, 0] = 8.7173304301691801e-01
    alpha[2, :2] = 8.4457060015369423e-01, -1.1299064236484185e-01
    alpha[3, 2] = 1.0
    gam[1, 0] = -8.7173304301691801e-01
    gam[2, :2] = -9.0338057013044082e-01, 5.4180672388095326e-02
    gam[3, :3] = 2.4212380706095346e-01, -1.2232505839045147e+00, 5.4526025533510214e-01
    b = np.array([2.4212380706095346e-01, -1.2232505839045147e+00, 1.5452602553351020e+00, g])
    b_hat = np.array([3.7810903145819369e-01, -9.6042292212423178e-02, 0.5,
                      2.1793326075422950e-01])
    inv = np.linalg.inv(gam)
    return (g, alpha @ inv, np.diag(1.0 / np.diag(gam)) - inv, b @ inv, (b - b_hat) @ inv,
            alpha.sum(axis=1))


ROS_GAMMA, ROS_A, ROS_C, ROS_M, ROS_E, ROS_CT = _ros34pw2()
ROS_JAC_STEPS = 40  # a Jacobian serves at most this many accepted steps,
ROS_RETRY_AGE = 5  # and is refreshed after a rejection once it is this many steps old
ROS_HOLD = 1.5  # keep the step (and its LU factors) while the controller asks for < 50 % more
SQRT_EPS = 1.4901161193847656e-08
R_HLU, R_AGE = 0, 1  # Rosenbrock state: step of the current LU, steps since the Jacobian


@njit(**KERNEL)
def dopri_step(t, y, h, k, ytmp, scal, cell, ip, wk):
    """One DOPRI5 step from ``(t, y)`` with ``k[0] = f(t, y)``; fills ``ytmp`` (new state),
    ``k[6]`` (its derivative, FSAL) and returns the error estimate vector in ``k[1]``."""
    ny = y.shape[0]
    for i in range(ny):
        ytmp[i] = y[i] + h * A21 * k[0, i]
    rhs(t + 0.2 * h, ytmp, scal, cell, ip, k[1], wk)
    for i in range(ny):
        ytmp[i] = y[i] + h * (A31 * k[0, i] + A32 * k[1, i])
    rhs(t + 0.3 * h, ytmp, scal, cell, ip, k[2], wk)
    for i in range(ny):
        ytmp[i] = y[i] + h * (A41 * k[0, i] + A42 * k[1, i] + A43 * k[2, i])
    rhs(t + 0.8 * h, ytmp, scal, cell, ip, k[3], wk)
    for i in range(ny):
        ytmp[i] = y[i] + h * (A51 * k[0, i] + A52 * k[1, i] + A53 * k[2, i] + A54 * k[3, i])
    rhs(t + h * 8.0 / 9.0, ytmp, scal, cell, ip, k[4], wk)
    for i in range(ny):
        ytmp[i] = y[i] + h * (A61 * k[0, i] + A62 * k[1, i] + A63 * k[2, i] + A64 * k[3, i]
                              + A65 * k[4, i])
    rhs(t + h, ytmp, scal, cell, ip, k[5], wk)
    for i in range(ny):
        ytmp[i] = y[i] + h * (B1 * k[0, i] + B3 * k[2, i] + B4 * k[3, i] + B5 * k[4, i]
                              + B6 * k[5, i])
    rhs(t + h, ytmp, scal, cell, ip, k[6], wk)
    for i in range(ny):
        k[1, i] = h * (E1 * k[0, i] + E3 * k[2, i] + E4 * k[3, i] + E5 * k[4, i] + E6 * k[5, i]
                       + E7 * k[6, i])


@njit(**KERNEL)
def copy_into(dst, src):
    for i in range(dst.shape[0]):
        dst[i] = src[i]


@njit(**KERNEL)
def error_norm(y, ynew, errv, nphys, rtol, atol):
    """RMS error norm over the physical states (Hairer & Wanner), NaN-safe (NaN -> inf)."""
    s = 0.0
    for i in range(nphys):
        sc = atol[i] + rtol * max(abs(y[i]), abs(ynew[i]))
        s += (errv[i] / sc) ** 2
    err = math.sqrt(s / nphys)
    if not math.isfinite(err):
        return np.inf
    for i in range(ynew.shape[0]):
        if not math.isfinite(ynew[i]):
            return np.inf
    return err


@njit(**KERNEL)
def fd_jacobian(t, y, f0, scal, cell, ip, wk, jac, ytmp, ftmp, rtol, atol):
    """Forward-difference Jacobian ``jac[:, j] = df/dy_j`` over the physical states ``j`` (the
    cycle integrals feed nothing back), increments ``sqrt(eps) max(|y_j|, atol_j/rtol)``.

    The mass rows are corrected so that every column sums to zero over the gas masses, as
    the exact Jacobian does: the method then conserves the gas mass to round-off."""
    ny, nphys = y.shape[0], ip[I_NPHYS]
    for i in range(ny):
        ytmp[i] = y[i]
    for j in range(nphys):
        ytmp[j] = y[j] + SQRT_EPS * max(abs(y[j]), atol[j] / rtol)
        inv = 1.0 / (ytmp[j] - y[j])
        rhs(t, ytmp, scal, cell, ip, ftmp, wk)
        ytmp[j] = y[j]
        finite = True
        for i in range(ny):
            jac[i, j] = (ftmp[i] - f0[i]) * inv
            finite = finite and math.isfinite(jac[i, j])
        if not finite:  # an unphysical neighbour: any approximation keeps the W-method's order
            for i in range(ny):
                jac[i, j] = 0.0
    conserve_mass_rows(jac, ip)


@njit(**KERNEL)
def conserve_mass_rows(jac, ip):
    """Subtract from each gas-mass row its share of the column sum over those rows."""
    share = -1.0 / (ip[I_N] + ip[I_NSPR])
    for j in range(jac.shape[1]):
        add_to_masses(jac[:, j], share * mass_sum(jac[:, j], ip), ip)


@njit(**KERNEL)
def lu_factor(a, piv):
    """In-place LU decomposition with partial pivoting (``piv[k]``: the row swapped with k)."""
    n = a.shape[0]
    for k in range(n):
        p = k
        for i in range(k + 1, n):
            if abs(a[i, k]) > abs(a[p, k]):
                p = i
        piv[k] = p
        if p != k:
            for j in range(n):
                a[k, j], a[p, j] = a[p, j], a[k, j]
        inv = 1.0 / a[k, k]
        for i in range(k + 1, n):
            a[i, k] *= inv
            f = a[i, k]
            if f != 0.0:
                for j in range(k + 1, n):
                    a[i, j] -= f * a[k, j]


@njit(**KERNEL)
def lu_solve(a, piv, b):
    """Solve ``A x = b`` in place (first ``n`` entries of ``b``) with :func:`lu_factor`'s output."""
    n = a.shape[0]
    for k in range(n):
        p = piv[k]
        if p != k:
            b[k], b[p] = b[p], b[k]
    for i in range(n):
        s = b[i]
        for j in range(i):
            s -= a[i, j] * b[j]
        b[i] = s
    for i in range(n - 1, -1, -1):
        s = b[i]
        for j in range(i + 1, n):
            s -= a[i, j] * b[j]
        b[i] = s / a[i, i]


@njit(**KERNEL)
def ros_matrix(jac, lu, piv, h):
    """LU factors of ``I/(gamma h) - J`` over the physical states."""
    n = lu.shape[0]
    g = 1.0 / (ROS_GAMMA * h)
    for i in range(n):
        for j in range(n):
            lu[i, j] = -jac[i, j]
        lu[i, i] += g
    lu_factor(lu, piv)


@njit(**KERNEL)
def mass_sum(v, ip):
    """Sum of the gas-mass components of ``v`` (cells, and gas spring and bounce if leaking)."""
    om, osp = ip[I_OM], ip[I_OSPR]
    s = 0.0
    for i in range(ip[I_N]):
        s += v[om + i]
    for i in range(ip[I_NSPR]):
        s += v[osp + i]
    return s


@njit(**KERNEL)
def ros_solve(jac, lu, piv, h, r, u, ip):
    """Stage increment ``u`` from ``(I/(gamma h) - J) u = r``: the physical block by the LU
    factors, the cycle integrals (zero columns of ``J``) from their rows,
    ``u_a = gamma h (r_a + J_a u_p)`` (treating them explicitly costs accuracy in the powers:
    their integrands see the stiff stage transients). With the mass-conserving ``J`` the mass
    components sum to ``gamma h`` times those of ``r``; the solve's round-off is removed from
    that sum."""
    nphys = lu.shape[0]
    gh = ROS_GAMMA * h
    target = gh * mass_sum(r, ip)
    lu_solve(lu, piv, r)
    for i in range(nphys):
        u[i] = r[i]
    for i in range(nphys, r.shape[0]):
        s = r[i]
        for j in range(nphys):
            s += jac[i, j] * r[j]
        u[i] = gh * s
    add_to_masses(u, (target - mass_sum(u, ip)) / (ip[I_N] + ip[I_NSPR]), ip)


@njit(**KERNEL)
def add_to_masses(v, d, ip):
    """Add ``d`` to every gas-mass component of ``v``."""
    om, osp = ip[I_OM], ip[I_OSPR]
    for i in range(ip[I_N]):
        v[om + i] += d
    for i in range(ip[I_NSPR]):
        v[osp + i] += d


@njit(**KERNEL)
def ros_step(t, y, h, k, ytmp, scal, cell, ip, wk, jac, lu, piv):
    """One ROS34PW2 step from ``(t, y)`` with ``k[0] = f(t, y)`` and the factors of the current
    step: stage increments in ``k[1..4]``, new state in ``ytmp``, error vector in ``k[6]``."""
    ny = y.shape[0]
    r = k[5]
    for s in range(4):
        if s == 0:
            copy_into(r, k[0])
        else:
            for i in range(ny):
                acc = y[i]
                for j in range(s):
                    acc += ROS_A[s, j] * k[1 + j, i]
                ytmp[i] = acc
            rhs(t + ROS_CT[s] * h, ytmp, scal, cell, ip, r, wk)
            for i in range(ny):
                acc = 0.0
                for j in range(s):
                    acc += ROS_C[s, j] * k[1 + j, i]
                r[i] += acc / h
        ros_solve(jac, lu, piv, h, r, k[1 + s], ip)
    for i in range(ny):
        ytmp[i] = y[i] + (ROS_M[0] * k[1, i] + ROS_M[1] * k[2, i] + ROS_M[2] * k[3, i]
                          + ROS_M[3] * k[4, i])
        k[6, i] = (ROS_E[0] * k[1, i] + ROS_E[1] * k[2, i] + ROS_E[2] * k[3, i]
                   + ROS_E[3] * k[4, i])


@njit(**KERNEL)
def attempt(method, t, y, h, k, ytmp, scal, cell, ip, wk, rtol, atol, jac, lu, piv, rstate,
            retry):
    """One trial step of ``method``; returns its error norm (> 1: reject). The Rosenbrock
    Jacobian is refreshed after ``ROS_JAC_STEPS`` steps or when a step with an older one
    failed (``retry``); the LU factors whenever the step or the Jacobian changed."""
    nphys = ip[I_NPHYS]
    if method == METHOD_DOPRI5:
        dopri_step(t, y, h, k, ytmp, scal, cell, ip, wk)
        return error_norm(y, ytmp, k[1], nphys, rtol, atol)
    if rstate[R_AGE] >= ROS_JAC_STEPS or (retry and rstate[R_AGE] >= ROS_RETRY_AGE):
        fd_jacobian(t, y, k[0], scal, cell, ip, wk, jac, ytmp, k[6], rtol, atol)
        rstate[R_AGE] = 0.0
        rstate[R_HLU] = 0.0
    if h != rstate[R_HLU]:
        ros_matrix(jac, lu, piv, h)
        rstate[R_HLU] = h
    ros_step(t, y, h, k, ytmp, scal, cell, ip, wk, jac, lu, piv)
    return error_norm(y, ytmp, k[6], nphys, rtol, atol)


@njit(**KERNEL)
def dense_coefficients(method, h, y0, f0, y1, k, rc):
    """Continuous extension of the last step in Hairer's CONTD5 form (``k[0] = f(y1)``):
    DOPRI5's 4th-order one, or with ``rc[4] = 0`` the cubic Hermite interpolant of
    ``y0, f0, y1, f1`` (Rosenbrock, 3rd order)."""
    for i in range(y0.shape[0]):
        r2 = y1[i] - y0[i]
        r3 = h * f0[i] - r2
        rc[0, i] = y0[i]
        rc[1, i] = r2
        rc[2, i] = r3
        rc[3, i] = r2 - h * k[0, i] - r3
        rc[4, i] = 0.0
        if method == METHOD_DOPRI5:
            rc[4, i] = h * (D1 * f0[i] + D3 * k[2, i] + D4 * k[3, i] + D5 * k[4, i]
                            + D6 * k[5, i] + D7 * k[0, i])


@njit(**KERNEL)
def dense(theta, rc, i):
    """Component ``i`` of the continuous extension at ``t0 + theta h``."""
    return rc[0, i] + theta * (rc[1, i] + (1.0 - theta) * (
        rc[2, i] + theta * (rc[3, i] + (1.0 - theta) * rc[4, i])))


@njit(**KERNEL)
def dense_all(theta, rc, out):
    for i in range(out.shape[0]):
        out[i] = dense(theta, rc, i)


@njit(**KERNEL)
def dense_root(rc, i, level):
    """``theta`` in [0, 1] where component ``i`` crosses ``level`` (bisection, dense output)."""
    lo, hi = 0.0, 1.0
    g_lo = rc[0, i] - level
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        g = dense(mid, rc, i) - level
        if (g > 0.0) == (g_lo > 0.0):
            lo, g_lo = mid, g
        else:
            hi = mid
    return 0.5 * (lo + hi)


@njit(**KERNEL)
def collision_check(y0, y1, rc, ip, scal, info):
    """Earliest stroke-limit crossing in the step: ``theta`` (or 2.0 if none); fills ``info``.
    ``rc`` must hold the step's dense coefficients when :func:`at_stroke_limit` is true."""
    ome = ip[I_OMECH]
    best = 2.0
    for body, idx, lim in ((0.0, ome + M_YP, scal[S_LIM_P]), (1.0, ome + M_YD, scal[S_LIM_D])):
        if lim > 0.0 and abs(y1[idx]) >= lim:
            level = lim if y1[idx] > 0.0 else -lim
            theta = dense_root(rc, idx, level) if abs(y0[idx]) < lim else 0.0
            if theta < best:
                best = theta
                info[0] = body
                info[1] = level
    return best


@njit(**KERNEL)
def at_stroke_limit(y1, ip, scal):
    """True if piston or displacer ends the step at or beyond its stroke limit."""
    ome = ip[I_OMECH]
    lp, ld = scal[S_LIM_P], scal[S_LIM_D]
    return ((lp > 0.0 and abs(y1[ome + M_YP]) >= lp)
            or (ld > 0.0 and abs(y1[ome + M_YD]) >= ld))


@njit(**KERNEL)
def store_samples(t, h, theta_end, rc, t_samp0, dt_samp, samp, nsamp, ts_out):
    """Dense output at ``t_samp0 + k dt`` inside ``(t, t + theta_end h]``; returns the new count."""
    while nsamp < samp.shape[0]:
        ts = t_samp0 + nsamp * dt_samp
        theta = (ts - t) / h
        if theta > theta_end:
            break
        dense_all(max(theta, 0.0), rc, samp[nsamp])
        ts_out[nsamp] = ts
        nsamp += 1
    return nsamp


@njit(**KERNEL)
def sample_due(t, h, theta_end, t_samp0, dt_samp, samp, nsamp):
    """True if a sample falls inside ``(t, t + theta_end h]``."""
    return nsamp < samp.shape[0] and (t_samp0 + nsamp * dt_samp - t) / h <= theta_end


@njit(**KERNEL)
def step_events(method, t, h, y0, f0, y, k, rc, ip, scal, crossing, t_samp0, dt_samp, samp,
                nsamp, ts_out, ycross, info):
    """Collision, cycle end (``crossing``: the displacer velocity crosses zero downwards) and
    samples inside the accepted step from ``t``, on its dense output (built only if needed).
    Returns ``(code, theta, n_samples)``, ``code`` ``ST_COLLISION``, ``ST_CYCLE`` or -1."""
    ready = False
    if at_stroke_limit(y, ip, scal):
        dense_coefficients(method, h, y0, f0, y, k, rc)
        ready = True
        theta = collision_check(y0, y, rc, ip, scal, info)
        if theta <= 1.0:
            dense_all(theta, rc, ycross)
            info[2] = t + theta * h
            nsamp = store_samples(t, h, theta, rc, t_samp0, dt_samp, samp, nsamp, ts_out)
            return ST_COLLISION, theta, nsamp
    code, theta = -1, 1.0
    if crossing:
        if not ready:
            dense_coefficients(method, h, y0, f0, y, k, rc)
            ready = True
        theta = dense_root(rc, ip[I_OMECH] + M_VD, 0.0)
        dense_all(theta, rc, ycross)
        code = ST_CYCLE
    if sample_due(t, h, theta, t_samp0, dt_samp, samp, nsamp):
        if not ready:
            dense_coefficients(method, h, y0, f0, y, k, rc)
        nsamp = store_samples(t, h, theta, rc, t_samp0, dt_samp, samp, nsamp, ts_out)
    return code, theta, nsamp


@njit(**KERNEL)
def step_factor(method, err, err_old, h_ratio):
    """Step-size factor after an accepted step (Hairer & Wanner). DOPRI5: the PI controller
    ``0.9 err^-(1/5 - 0.75 beta) err_old^beta`` in [0.2, 5], ``beta`` = 0.08 (suits
    stability-bound steps). ROS34PW2: ``0.9 err^-1/3``, at most Gustafsson's predictive
    ``0.9 (h/h_old) err^-2/3 err_old^1/3`` (fewer rejections), in [0.2, 5], held at 1 below
    ``ROS_HOLD`` (the LU factors stay valid)."""
    if method == METHOD_DOPRI5:
        return min(5.0, max(0.2, 0.9 * err ** (-0.2 + 0.75 * PI_BETA) * err_old**PI_BETA))
    fac = 0.9 * err ** (-1.0 / 3.0)
    if h_ratio > 0.0:
        fac = min(fac, fac * h_ratio * (max(err_old, 1e-2) / err) ** (1.0 / 3.0))
    fac = min(5.0, max(0.2, fac))
    return 1.0 if 1.0 <= fac < ROS_HOLD else fac


@njit(**KERNEL)
def reject_factor(method, err):
    """Step reduction after a rejected step (``1/4`` after a non-finite one)."""
    if err == np.inf:
        return 0.25
    return max(0.2, 0.9 * err ** (-0.2 if method == METHOD_DOPRI5 else -1.0 / 3.0))


@njit(**KERNEL)
def finish_step(method, t, y, k, scal, cell, ip, wk, rstate):
    """Derivative at the new step end into ``k[0]`` (DOPRI5: its last stage)."""
    if method == METHOD_DOPRI5:
        copy_into(k[0], k[6])
    else:
        rhs(t, y, scal, cell, ip, k[0], wk)
        rstate[R_AGE] += 1.0


@njit(**KERNEL)
def integrate_loop(y, t, h, scal, cell, ip, ctl, out, work):
    """The stepping loop of :func:`advance` (its arguments, and the work arrays ``work``)."""
    method, rtol, atol, hmax, max_steps = ctl.method, ctl.rtol, ctl.atol, ctl.hmax, ctl.max_steps
    t_end, by_crossing, arm_level = ctl.t_end, ctl.by_crossing, ctl.arm_level
    t_samp0, dt_samp = ctl.t_sample0, ctl.dt_sample
    samp, ts_out, ycross, info = out
    k, ytmp, y0, f0, rc, wk, jac, lu, piv, rstate = work
    ivd = ip[I_OMECH] + M_VD
    rhs(t, y, scal, cell, ip, k[0], wk)
    armed = False
    retry = False
    err_old = 1e-4
    h_old = 0.0
    nsamp = 0
    steps = 0
    rejected = 0
    hmin = 1e-14 * max(1.0, abs(t_end))
    while steps < max_steps:
        last = False
        hstep = min(h, hmax)
        if not by_crossing and t + hstep >= t_end:
            hstep = t_end - t
            last = True
        err = attempt(method, t, y, hstep, k, ytmp, scal, cell, ip, wk, rtol, atol, jac, lu,
                      piv, rstate, retry)
        retry = err > 1.0
        if retry:
            rejected += 1
            h = hstep * reject_factor(method, err)
            if h < hmin:
                info[2] = t
                return ST_FAIL, t, h, t, nsamp
            continue
        steps += 1
        copy_into(y0, y)
        copy_into(f0, k[0])
        copy_into(y, ytmp)
        t_old = t
        t = t_old + hstep
        finish_step(method, t, y, k, scal, cell, ip, wk, rstate)
        err = max(err, 1e-10)
        fac = step_factor(method, err, err_old, hstep / h_old if h_old > 0.0 else 0.0)
        err_old = max(err, 1e-4)
        h_old = hstep
        h = hstep * fac if not last else max(h, hstep * fac)
        armed = armed or (by_crossing and y[ivd] < -arm_level)
        crossing = armed and y0[ivd] > 0.0 and y[ivd] <= 0.0
        code, theta, nsamp = step_events(method, t_old, hstep, y0, f0, y, k, rc, ip, scal,
                                         crossing, t_samp0, dt_samp, samp, nsamp, ts_out,
                                         ycross, info)
        info[3], info[4] = steps, rejected
        if code >= 0:
            return code, t, h, t_old + theta * hstep, nsamp
        if last:
            copy_into(ycross, y)
            return ST_CYCLE, t, h, t, nsamp
        if by_crossing and t >= t_end:
            return ST_TIMEOUT, t, h, t, nsamp
    info[3], info[4] = steps, rejected
    return ST_MAXSTEPS, t, h, t, nsamp


class Controls(NamedTuple):
    """How :func:`advance` steps and when it stops: one tuple, compiled as such (build it
    with :func:`controls`, which fixes each field's type, so that one compiled loop serves).

    ``method``: ``layout.METHODS`` code; ``rtol``, ``atol`` (per state): the error control;
    ``hmax``: largest step; ``max_steps``: the step budget of one call. ``by_crossing``
    false: the call ends at ``t_end`` exactly (prescribed period). True: it ends at the
    first downward zero crossing of the displacer velocity (top dead centre) after it
    fell below ``-arm_level``; ``t_end`` is then a timeout. Samples are taken at
    ``t_sample0 + k dt_sample``."""

    method: int
    rtol: float
    atol: np.ndarray
    hmax: float
    max_steps: int
    t_end: float
    by_crossing: bool
    arm_level: float
    t_sample0: float
    dt_sample: float


class Outputs(NamedTuple):
    """Where :func:`advance` writes: ``samples`` (rows: states) at ``sample_times``, the state
    at the cycle end or event ``y_event``, and ``info = [body, position, t_event, steps,
    rejected]``."""

    samples: np.ndarray
    sample_times: np.ndarray
    y_event: np.ndarray
    info: np.ndarray


def controls(method: int, rtol: float, atol: np.ndarray, hmax: float, max_steps: int,
             t_end: float, by_crossing: bool = False, arm_level: float = 0.0,
             t_sample0: float = 0.0, dt_sample: float = 1.0) -> Controls:
    """:class:`Controls` with every field of its compiled type."""
    return Controls(int(method), float(rtol), np.ascontiguousarray(atol, dtype=float),
                    float(hmax), int(max_steps), float(t_end), bool(by_crossing),
                    float(arm_level), float(t_sample0), float(dt_sample))


def outputs(n_samples: int, n_states: int) -> Outputs:
    """Empty :class:`Outputs` for up to ``n_samples`` samples of ``n_states`` states."""
    return Outputs(np.empty((n_samples, n_states)), np.empty(n_samples), np.empty(n_states),
                   np.zeros(5))


@njit(**JIT)
def advance(y, t, h, scal, cell, ip, ctl, out):
    """Integrate to the end of one cycle (or an event) under the :class:`Controls` ``ctl``
    with its method (DOPRI5, or the ROS34PW2 Rosenbrock W-method) and its continuous
    extension, writing into the :class:`Outputs` ``out``.

    On exit ``y`` holds the state at the last step end (continue from it), ``out.y_event``
    the state at the cycle end or event. Returns ``(status, t, h_next, t_cross, n_samples)``.
    """
    ny, nphys = y.shape[0], ip[I_NPHYS]
    nj = nphys if ctl.method == METHOD_ROSENBROCK else 0  # Jacobian and LU factors
    work = (np.empty((7, ny)), np.empty(ny), np.empty(ny), np.empty(ny), np.empty((5, ny)),
            np.empty((NWORK, ip[I_N])), np.zeros((ny, nj)), np.empty((nj, nj)),
            np.zeros(nj, np.int64), np.array([0.0, float(ROS_JAC_STEPS)]))
    return integrate_loop(y, t, h, scal, cell, ip, ctl, out, work)

"""Compiled kernels of the nodal model: right-hand side and the stepping loop (DOPRI5 or the
ROS34PW2 Rosenbrock W-method).

Everything here is Numba-compiled (``cache=True``, ``error_model='numpy'``) and
works on the flat arrays described in :mod:`freepiston.nodal.layout`. Nothing
above :mod:`freepiston.nodal.solver` sees these functions. The equations are
those of ``docs/nodal.md``; :mod:`freepiston.nodal.reference` evaluates the same
equations with NumPy (baseline and cross-check).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..physics import laws
from .layout import (
    A_DISS,
    A_HLEAK,
    A_LOAD,
    A_MECH,
    A_QCOND_H,
    A_QCOND_K,
    A_SPRING,
    A_USEFUL,
    A_WC,
    A_WE,
    C_ACC,
    C_AFLOW,
    C_AW,
    C_CM,
    C_DH,
    C_DVD,
    C_DVP,
    C_FLAM,
    C_FMU,
    C_FRHO,
    C_FTUR,
    C_GAX,
    C_HALF_I,
    C_HT,
    C_HTMULT,
    C_ISO,
    C_MATIDX,
    C_NUA,
    C_NUB,
    C_RECON,
    C_TFACE,
    C_TNOM,
    C_TWALL,
    C_V0,
    C_WALL,
    HT_NONE,
    HT_TUBE,
    I_N,
    I_NH,
    I_NK,
    I_NPHYS,
    I_NR,
    I_NSPR,
    I_NY,
    I_OACC,
    I_OALT,
    I_OF,
    I_OM,
    I_OMECH,
    I_OSPR,
    I_OT,
    I_OU,
    LOAD_ALTERNATOR,
    M_VC,
    M_VD,
    M_VP,
    M_XC,
    M_YD,
    M_YP,
    METHOD_DOPRI5,
    METHOD_ROSENBROCK,
    MODE_DRIVEN,
    MODE_DRIVEN_PRESSURE,
    MODE_FREE,
    MODE_KINEMATIC,
    S_AD,
    S_ALT_INVC,
    S_ALT_K,
    S_ALT_LC,
    S_ALT_R,
    S_ALT_RC,
    S_AP,
    S_AR,
    S_B,
    S_CASING_FREE,
    S_CDD,
    S_CMD,
    S_COND_E,
    S_COND_EP,
    S_COND_K0,
    S_COND_KIND,
    S_COND_KP,
    S_CP,
    S_CPD,
    S_CV,
    S_FLUID_C_H,
    S_FLUID_C_K,
    S_FLUID_TIN_H,
    S_FLUID_TIN_K,
    S_G_B,
    S_G_GS,
    S_KD,
    S_KM,
    S_KP,
    S_LD_D,
    S_LD_ND,
    S_LD_NS,
    S_LD_S,
    S_LIM_D,
    S_LIM_P,
    S_LOAD_KIND,
    S_MC,
    S_MD,
    S_MODE,
    S_MP,
    S_NB,
    S_NGS,
    S_OMEGA,
    S_PB0,
    S_PDRIVE,
    S_PGS0,
    S_PHI,
    S_PORT_B,
    S_PORT_GS,
    S_PR,
    S_R,
    S_RE_LAM,
    S_RHO_B0,
    S_RHO_GS0,
    S_SUTH_S,
    S_SUTH_T0,
    S_TCOND_H,
    S_TCOND_K,
    S_VB0,
    S_VGS0,
    S_VISC_A,
    S_VISC_B,
    S_VISC_KIND,
    S_XD,
    S_XP,
    WALL_FIXED,
    WALL_FLUID,
    WALL_MATRIX,
)

JIT = {"cache": True, "error_model": "numpy"}
# Kernels that allocate nothing run without Numba's reference-counting runtime: with it, every
# array argument of every call costs an atomic incref/decref pair, measured at half the time of
# the right-hand side (1.5 -> 0.8 us per call, 33-state RE-1000). Allocating code uses ``JIT``.
KERNEL = {**JIT, "_nrt": False}

matrix_nusselt = njit(**KERNEL)(laws.matrix_nusselt)

# work-array rows
W_P, W_RHO, W_T, W_DV, W_H, W_MU, W_HA, W_Q, W_DM, W_E, W_LNT = range(11)
NWORK = 11

# integrator status codes
ST_CYCLE, ST_COLLISION, ST_TIMEOUT, ST_FAIL, ST_MAXSTEPS = range(5)


_viscosity_law = njit(**KERNEL)(laws.viscosity)
_conductivity_law = njit(**KERNEL)(laws.conductivity)
_tube_nusselt = njit(**KERNEL)(laws.tube_nusselt_factored)
_prandtl_factor = njit(**KERNEL)(laws.dittus_boelter_prandtl_factor)
TUBE_LAMINAR_NUSSELT = laws.TUBE_LAMINAR_NUSSELT
_cell_pressure = njit(**KERNEL)(laws.cell_pressure)
_polytropic_pressure = njit(**KERNEL)(laws.polytropic_pressure)


@njit(**KERNEL)
def viscosity(temperature, log_t, scal):
    """Dynamic viscosity of the gas (:func:`freepiston.physics.laws.viscosity`)."""
    return _viscosity_law(temperature, log_t, scal[S_VISC_KIND], scal[S_VISC_A],
                          scal[S_VISC_B], scal[S_SUTH_T0], scal[S_SUTH_S])


@njit(**KERNEL)
def conductivity(log_t, pressure, mu, scal):
    """Thermal conductivity of the gas (:func:`freepiston.physics.laws.conductivity`)."""
    return _conductivity_law(log_t, pressure, mu, scal[S_COND_KIND], scal[S_COND_K0],
                             scal[S_COND_KP], scal[S_COND_E], scal[S_COND_EP], scal[S_CP],
                             scal[S_PR])


@njit(**KERNEL)
def prescribed_motion(t, scal):
    """``(y_p, v_p, a_p, y_d, v_d, a_d)`` of the prescribed sinusoids (kinematic/driven)."""
    w = scal[S_OMEGA]
    sd, cd = math.sin(w * t), math.cos(w * t)
    sp, cp = math.sin(w * t - scal[S_PHI]), math.cos(w * t - scal[S_PHI])
    xp, xd = scal[S_XP], scal[S_XD]
    return xp * sp, xp * w * cp, -w * w * xp * sp, xd * sd, xd * w * cd, -w * w * xd * sd


@njit(**KERNEL)
def fill_nan(dy):
    for k in range(dy.shape[0]):
        dy[k] = np.nan


@njit(**KERNEL)
def gas_state(y, scal, cell, ip, yp, vp, yd, vd, wk):
    """Volumes, pressures, densities, temperatures, enthalpies of the cells; False if unphysical."""
    n, om, ou = ip[I_N], ip[I_OM], ip[I_OU]
    r, cv, b = scal[S_R], scal[S_CV], scal[S_B]
    for i in range(n):
        vol = cell[C_V0, i] + cell[C_DVP, i] * yp + cell[C_DVD, i] * yd
        m = y[om + i]
        temp = cell[C_TNOM, i] if cell[C_ISO, i] != 0.0 else y[ou + i] / (m * cv)
        if not (vol > 0.0 and m > 0.0 and temp > 0.0):
            return False
        rho = m / vol
        p = _cell_pressure(rho, r, temp, b)
        wk[W_P, i] = p
        wk[W_RHO, i] = rho
        wk[W_T, i] = temp
        wk[W_DV, i] = cell[C_DVP, i] * vp + cell[C_DVD, i] * vd
        wk[W_H, i] = cv * temp + p / rho
        if cell[C_HT, i] != HT_NONE:
            wk[W_LNT, i] = math.log(temp)
            wk[W_MU, i] = viscosity(temp, wk[W_LNT, i], scal)
        else:
            wk[W_MU, i] = 0.0
        wk[W_DM, i] = 0.0
        wk[W_E, i] = 0.0
    return True


@njit(**KERNEL)
def face_stencil(a, forward, cell, n):
    """``(up, down, far, limited)`` of the flow from cell ``a`` to ``a + 1`` in the direction
    ``forward``: its upstream and downstream cells, the cell beyond the upstream one, and
    whether its face temperature is minmod-limited (not a fixed profile face, the upstream
    cell reconstructed, the far cell inside the chain). Shared with the limit-cycle code,
    whose switch functions must follow the same cells."""
    up, down, far = (a, a + 1, a - 1) if forward else (a + 1, a, a + 2)
    limited = cell[C_TFACE, a] <= 0.0 and cell[C_RECON, up] != 0.0 and 0 <= far < n
    return up, down, far, limited


@njit(**KERNEL)
def face_enthalpy(scal, cell, wk, a, n, md):
    """Enthalpy carried by the flow between cells ``a`` and ``a + 1``: that of the upstream
    cell (switching on the flow direction), at the upstream cell's face temperature. With
    ``C_RECON`` set, the face temperature is reconstructed linearly inside the upstream
    cell, slope limited by minmod (bounded by the neighbours; first-order upwind otherwise)."""
    up, down, far, limited = face_stencil(a, md >= 0.0, cell, n)
    t_up = wk[W_T, up]
    if cell[C_TFACE, a] > 0.0:  # between ideal exchanger cells: the profile's face value
        return (scal[S_CV] + scal[S_R] * (1.0 + scal[S_B] * wk[W_RHO, up])) * cell[C_TFACE, a]
    if not limited:
        return wk[W_H, up]
    s1 = t_up - wk[W_T, far]
    s2 = wk[W_T, down] - t_up
    t_face = t_up
    if s1 * s2 > 0.0:
        t_face += 0.5 * (s1 if abs(s1) < abs(s2) else s2)
    return (scal[S_CV] + scal[S_R] * (1.0 + scal[S_B] * wk[W_RHO, up])) * t_face


@njit(**KERNEL)
def half_cell_friction(cell, wk, i, md):
    """Pressure drop of flow ``md`` across half of cell ``i``: two-term law at the cell's own
    viscosity and density, or (``C_FRHO`` > 0) at the fixed ``C_FMU``, ``C_FRHO`` (matched)."""
    if cell[C_FRHO, i] > 0.0:
        mu, rho = cell[C_FMU, i], cell[C_FRHO, i]
    else:
        mu, rho = wk[W_MU, i], wk[W_RHO, i]
    return (cell[C_FLAM, i] * mu * md + cell[C_FTUR, i] * md * abs(md)) / rho


@njit(**KERNEL)
def flows(y, scal, cell, ip, wk, dy):
    """Flow momentum ``I dm'/dt = p_j - p_j+1 - dp_friction``, upwind enthalpy and mass fluxes.

    Returns the flow-friction dissipation rate (sum of dp_friction times volume flow).
    """
    n, of = ip[I_N], ip[I_OF]
    diss = 0.0
    for j in range(n - 1):
        md = y[of + j]
        a, b = j, j + 1
        dpa = half_cell_friction(cell, wk, a, md)
        dpb = half_cell_friction(cell, wk, b, md)
        inertance = cell[C_HALF_I, a] + cell[C_HALF_I, b]
        dy[of + j] = (wk[W_P, a] - wk[W_P, b] - dpa - dpb) / inertance
        diss += (dpa / wk[W_RHO, a] + dpb / wk[W_RHO, b]) * md
        h_up = face_enthalpy(scal, cell, wk, a, n, md)
        wk[W_DM, a] -= md
        wk[W_DM, b] += md
        wk[W_E, a] -= md * h_up
        wk[W_E, b] += md * h_up
    return diss


@njit(**KERNEL)
def film_conductances(y, scal, cell, ip, wk):
    """``h A_w`` of every cell from the tube or matrix Nusselt number at the local state."""
    n, of = ip[I_N], ip[I_OF]
    pr = scal[S_PR]
    pr_04 = _prandtl_factor(pr)  # Dittus-Boelter's, once per call
    for i in range(n):
        kind = cell[C_HT, i]
        if kind == HT_NONE:
            wk[W_HA, i] = 0.0
            continue
        m_in = abs(y[of + i - 1]) if i > 0 else 0.0
        m_out = abs(y[of + i]) if i < n - 1 else 0.0
        mu = wk[W_MU, i]
        re = 0.5 * (m_in + m_out) * cell[C_DH, i] / (cell[C_AFLOW, i] * mu)
        if kind == HT_TUBE:
            # below Re_lam the laminar value governs: skip the power law (same value)
            nu = TUBE_LAMINAR_NUSSELT if re < scal[S_RE_LAM] else _tube_nusselt(re, pr_04)
        else:
            nu = matrix_nusselt(re, pr, 1.0, cell[C_NUA, i], 0.0) * cell[C_NUB, i]
        k = conductivity(wk[W_LNT, i], wk[W_P, i], mu, scal)
        wk[W_HA, i] = cell[C_HTMULT, i] * nu * k / cell[C_DH, i] * cell[C_AW, i]


@njit(**KERNEL)
def fluid_march(cell, wk, first, last, step, t_in, c_rate):
    """Wall at the local temperature of an external stream (inlet ``t_in``, capacity rate ``C``).

    Cell by cell from the inlet: ``Q = hA (T_f - T) / (1 + hA / 2C)``, ``T_f -= Q / C``.
    """
    t_f = t_in
    i = first
    while True:
        if cell[C_WALL, i] == WALL_FLUID:
            ha = wk[W_HA, i]
            q = ha * (t_f - wk[W_T, i]) / (1.0 + ha / (2.0 * c_rate))
            wk[W_Q, i] = q
            t_f -= q / c_rate
        if i == last:
            break
        i += step


@njit(**KERNEL)
def wall_heat(y, scal, cell, ip, wk):
    """Heat flow from wall (fixed, matrix node or external fluid) into each cell's gas."""
    n, ot = ip[I_N], ip[I_OT]
    for i in range(n):
        wall = cell[C_WALL, i]
        if wall == WALL_FIXED:
            wk[W_Q, i] = wk[W_HA, i] * (cell[C_TWALL, i] - wk[W_T, i])
        elif wall == WALL_MATRIX:
            wk[W_Q, i] = wk[W_HA, i] * (y[ot + int(cell[C_MATIDX, i])] - wk[W_T, i])
        else:
            wk[W_Q, i] = 0.0
    nh, nk = ip[I_NH], ip[I_NK]
    if scal[S_FLUID_C_H] > 0.0:
        fluid_march(cell, wk, 1, nh, 1, scal[S_FLUID_TIN_H], scal[S_FLUID_C_H])
    if scal[S_FLUID_C_K] > 0.0:
        fluid_march(cell, wk, n - 2, n - 1 - nk, -1, scal[S_FLUID_TIN_K], scal[S_FLUID_C_K])


@njit(**KERNEL)
def energy(scal, cell, ip, wk, dy):
    """Mass and open-system energy equations of the cells, matrix nodes, heat integrals."""
    n, om, ou, ot, oc = ip[I_N], ip[I_OM], ip[I_OU], ip[I_OT], ip[I_OACC]
    cv = scal[S_CV]
    for i in range(n):
        dm = wk[W_DM, i]
        work = wk[W_P, i] * wk[W_DV, i]
        isothermal = cell[C_ISO, i] != 0.0
        if isothermal:
            du = cv * wk[W_T, i] * dm
            wk[W_Q, i] = du - wk[W_E, i] + work
        else:
            du = wk[W_E, i] - work + wk[W_Q, i]
        dy[om + i] = dm
        dy[ou + i] = du
        if cell[C_WALL, i] == WALL_MATRIX:
            dy[ot + int(cell[C_MATIDX, i])] = 0.0 if isothermal else -wk[W_Q, i] / cell[C_CM, i]
        dy[oc + int(cell[C_ACC, i])] += wk[W_Q, i]
    dy[oc + A_WE] = wk[W_P, 0] * wk[W_DV, 0]
    dy[oc + A_WC] = wk[W_P, n - 1] * wk[W_DV, n - 1]


@njit(**KERNEL)
def solid_temperature(y, scal, cell, ip, i, end):
    """Temperature of the solid of cell ``i``: its matrix node, else the wall at ``end``."""
    if cell[C_WALL, i] == WALL_MATRIX:
        return y[ip[I_OT] + int(cell[C_MATIDX, i])]
    return scal[end]


@njit(**KERNEL)
def axial_conduction(y, scal, cell, ip, dy):
    """Solid conduction along the regenerator: hot wall - matrix nodes - cold wall
    (``C_GAX`` of each link, docs/physics.md, "Static conduction"); the end links' heat
    integrated."""
    nh, nr, ot, oc = ip[I_NH], ip[I_NR], ip[I_OT], ip[I_OACC]
    for i in range(nh, nh + nr + 1):
        g = cell[C_GAX, i]
        if g == 0.0:
            continue
        q = g * (solid_temperature(y, scal, cell, ip, i, S_TCOND_H)
                 - solid_temperature(y, scal, cell, ip, i + 1, S_TCOND_K))
        for j in (i, i + 1):  # out of the hot-side node, into the cold-side node
            if cell[C_WALL, j] == WALL_MATRIX and cell[C_ISO, j] == 0.0:
                dy[ot + int(cell[C_MATIDX, j])] += (q if j > i else -q) / cell[C_CM, j]
        if i == nh:
            dy[oc + A_QCOND_H] += q
        if i == nh + nr:
            dy[oc + A_QCOND_K] += q


@njit(**KERNEL)
def port_window(y, width):
    """Open fraction of a centering port at body position ``y``: ``exp(-(y/width)^2)``
    (``width`` > 0), or 1 (a plain leak, ``width`` = 0)."""
    if width <= 0.0:
        return 1.0
    z = y / width
    return math.exp(-z * z)


@njit(**KERNEL)
def springs(y, scal, ip, wk, dy, yp, yd):
    """Gas-spring and bounce pressures ``(p_gs, p_b)`` and the leaks (centering ports) to the
    compression space; NaN pressures if a volume or mass is not positive.

    Sealed: ``p = p_0 (V_0/V)^n``. With a leak the volume's mass ``m`` is a state and
    ``p = p_0 (rho/rho_0)^n``, ``rho = m/V``; the leak ``m' = G w(y) (p_c - p)`` carries the
    enthalpy of the cell it leaves (docs/nodal.md)."""
    n, oc = ip[I_N], ip[I_OACC]
    ar, ap_ = scal[S_AR], scal[S_AP]
    v_gs = scal[S_VGS0] - ar * yd
    v_b = scal[S_VB0] - ap_ * yp
    if not (v_gs > 0.0 and v_b > 0.0):
        return np.nan, np.nan
    if ip[I_NSPR] == 0:
        return (_polytropic_pressure(scal[S_PGS0], scal[S_VGS0], v_gs, scal[S_NGS]),
                _polytropic_pressure(scal[S_PB0], scal[S_VB0], v_b, scal[S_NB]))
    osp = ip[I_OSPR]
    r, cv, b = scal[S_R], scal[S_CV], scal[S_B]
    p_c, h_c = wk[W_P, n - 1], wk[W_H, n - 1]
    p_gs = p_b = 0.0
    for k in range(2):
        if k == 0:
            vol, p0, rho0, nx = v_gs, scal[S_PGS0], scal[S_RHO_GS0], scal[S_NGS]
            g = scal[S_G_GS] * port_window(yd, scal[S_PORT_GS])
        else:
            vol, p0, rho0, nx = v_b, scal[S_PB0], scal[S_RHO_B0], scal[S_NB]
            g = scal[S_G_B] * port_window(yp, scal[S_PORT_B])
        m = y[osp + k]
        if not m > 0.0:
            return np.nan, np.nan
        rho = m / vol
        p = p0 * (rho / rho0) ** nx
        if k == 0:
            p_gs = p
        else:
            p_b = p
        md = g * (p_c - p)  # into the volume
        h = h_c if md >= 0.0 else cv * p / (rho * r * (1.0 + b * rho)) + p / rho
        dy[osp + k] = md
        wk[W_DM, n - 1] -= md
        wk[W_E, n - 1] -= md * h
        dy[oc + A_HLEAK] -= md * h
    return p_gs, p_b


@njit(**KERNEL)
def load_force(y, scal, ip, yp, vp, dy):
    """Load force on the piston (dashpot, seed 000 Eq. 18, or alternator circuit); sets circuit
    derivatives. Returns ``(force, useful power)``."""
    oa = ip[I_OALT]
    dy[oa] = 0.0
    dy[oa + 1] = 0.0
    if scal[S_LOAD_KIND] == LOAD_ALTERNATOR:
        k, rc, lc, r, inv_c = (scal[S_ALT_K], scal[S_ALT_RC], scal[S_ALT_LC], scal[S_ALT_R],
                               scal[S_ALT_INVC])
        q = y[oa + 1]
        if lc > 0.0:
            cur = y[oa]
            dy[oa] = (k * vp - (rc + r) * cur - q * inv_c) / lc
        else:
            cur = (k * vp - q * inv_c) / (rc + r)
        if inv_c > 0.0:
            dy[oa + 1] = cur
        return -k * cur, cur * cur * r
    ns, nd = scal[S_LD_NS], scal[S_LD_ND]
    spring = scal[S_LD_S] * yp * (1.0 if ns == 1.0 else abs(yp) ** (ns - 1.0))
    damper = scal[S_LD_D] * vp * (1.0 if nd == 1.0 else abs(vp) ** (nd - 1.0))
    force = -spring - damper
    return force, -force * vp


@njit(**KERNEL)
def mechanics(t, y, scal, ip, wk, dy, yp, vp, yd, vd, xc, vc, app, add, p_gs, p_b):
    """Piston, displacer and casing (seed 000 Eqs. 1-4 with a casing mount); the gas-spring and
    bounce pressures come from :func:`springs`."""
    n, ome, oc = ip[I_N], ip[I_OMECH], ip[I_OACC]
    mode = scal[S_MODE]
    ap_, ad_, ar = scal[S_AP], scal[S_AD], scal[S_AR]
    dy[oc + A_SPRING] = -p_gs * ar * vd - p_b * ap_ * vp
    p_e, p_c = wk[W_P, 0], wk[W_P, n - 1]
    f_load, useful = load_force(y, scal, ip, yp, vp, dy)
    f_p = (p_c - p_b) * ap_ - scal[S_KP] * yp - scal[S_CPD] * vp + f_load
    f_d = p_e * ad_ - p_c * (ad_ - ar) - p_gs * ar - scal[S_KD] * yd - scal[S_CDD] * vd
    if scal[S_PDRIVE] != 0.0:
        f_d -= ar * scal[S_PDRIVE] * math.sin(scal[S_OMEGA] * t)
    acc_c = 0.0
    if mode == MODE_FREE and scal[S_CASING_FREE] > 0.0:
        acc_c = (-(f_p + f_d) - scal[S_KM] * xc - scal[S_CMD] * vc) / scal[S_MC]
    if mode == MODE_FREE:
        app = f_p / scal[S_MP] - acc_c
    if mode == MODE_FREE or mode == MODE_DRIVEN_PRESSURE:  # noqa: SIM109 (Numba)
        add = f_d / scal[S_MD] - acc_c
    dy[ome + M_YP] = vp
    dy[ome + M_VP] = app
    dy[ome + M_YD] = vd
    dy[ome + M_VD] = add
    dy[ome + M_XC] = vc
    dy[ome + M_VC] = acc_c
    dy[oc + A_LOAD] = -f_load * vp
    dy[oc + A_USEFUL] = useful
    dy[oc + A_MECH] = scal[S_CPD] * vp * vp + scal[S_CDD] * vd * vd + scal[S_CMD] * vc * vc


@njit(**KERNEL)
def body_motion(t, y, scal, ip):
    """``(y_p, v_p, y_d, v_d, x_c, v_c, a_p, a_d)``: the states in the free mode; the
    prescribed sinusoids (piston locked when driven, casing fixed) otherwise, with their
    accelerations (zero where the mechanics compute them)."""
    ome = ip[I_OMECH]
    mode = scal[S_MODE]
    yp, vp, yd, vd = y[ome + M_YP], y[ome + M_VP], y[ome + M_YD], y[ome + M_VD]
    xc, vc = y[ome + M_XC], y[ome + M_VC]
    app, add = 0.0, 0.0
    if mode != MODE_FREE:
        pp, pv, pa, dp_, dv, da = prescribed_motion(t, scal)
        xc, vc = 0.0, 0.0
        if mode == MODE_KINEMATIC:
            yp, vp, app = pp, pv, pa
        else:
            yp, vp = 0.0, 0.0
        if mode == MODE_KINEMATIC or mode == MODE_DRIVEN:  # noqa: SIM109 (Numba)
            yd, vd, add = dp_, dv, da
    return yp, vp, yd, vd, xc, vc, app, add


@njit(**KERNEL)
def rhs(t, y, scal, cell, ip, dy, wk):
    """Right-hand side ``dy/dt`` of the nodal model (all equations of docs/nodal.md).

    An unphysical state (non-positive mass, temperature or volume) gives NaN
    derivatives, which the step control rejects.
    """
    oc = ip[I_OACC]
    yp, vp, yd, vd, xc, vc, app, add = body_motion(t, y, scal, ip)
    for k in range(oc, ip[I_NY]):
        dy[k] = 0.0
    if not gas_state(y, scal, cell, ip, yp, vp, yd, vd, wk):
        fill_nan(dy)
        return
    dy[oc + A_DISS] = flows(y, scal, cell, ip, wk, dy)
    p_gs, p_b = springs(y, scal, ip, wk, dy, yp, yd)
    if not (p_gs > 0.0 and p_b > 0.0):
        fill_nan(dy)
        return
    film_conductances(y, scal, cell, ip, wk)
    wall_heat(y, scal, cell, ip, wk)
    energy(scal, cell, ip, wk, dy)
    axial_conduction(y, scal, cell, ip, dy)
    mechanics(t, y, scal, ip, wk, dy, yp, vp, yd, vd, xc, vc, app, add, p_gs, p_b)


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
def integrate_loop(method, y, t, h, scal, cell, ip, rtol, atol, t_end, hmax, by_crossing,
                   arm_level, t_samp0, dt_samp, samp, ts_out, max_steps, ycross, info, work):
    """The stepping loop of :func:`advance` (its arguments, and the work arrays ``work``)."""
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


@njit(**JIT)
def advance(y, t, h, scal, cell, ip, rtol, atol, t_end, hmax, by_crossing, arm_level,
            t_samp0, dt_samp, samp, ts_out, max_steps, ycross, info, method=METHOD_DOPRI5):
    """Integrate to the end of one cycle (or an event) with ``method`` (``layout.METHODS``: DOPRI5
    by default, or the ROS34PW2 Rosenbrock W-method) and its continuous extension.

    ``by_crossing`` false: the cycle ends at ``t_end`` exactly (prescribed period). True:
    it ends at the first downward zero crossing of the displacer velocity (top dead
    centre) after it fell below ``-arm_level``; ``t_end`` is then a timeout. On exit
    ``y`` holds the state at the last step end (continue from it), ``ycross`` the state
    at the cycle end or event, ``info = [body, position, t_event, steps, rejected]``.
    Returns ``(status, t, h_next, t_cross, n_samples)``.
    """
    ny, nphys = y.shape[0], ip[I_NPHYS]
    nj = nphys if method == METHOD_ROSENBROCK else 0  # Jacobian and LU factors
    work = (np.empty((7, ny)), np.empty(ny), np.empty(ny), np.empty(ny), np.empty((5, ny)),
            np.empty((NWORK, ip[I_N])), np.zeros((ny, nj)), np.empty((nj, nj)),
            np.zeros(nj, np.int64), np.array([0.0, float(ROS_JAC_STEPS)]))
    return integrate_loop(method, y, t, h, scal, cell, ip, rtol, atol, t_end, hmax, by_crossing,
                          arm_level, t_samp0, dt_samp, samp, ts_out, max_steps, ycross, info, work)


@njit(**JIT)
def diagnostics(ts, ys, scal, cell, ip):
    """The time series' derived quantities at samples ``(ts[k], ys[k])``: ``(p, V, T)`` of
    every cell (``(ns, n)`` each), ``(p_gs, p_b)`` and ``(y_p, y_d)`` (``(ns, 2)`` each); NaN
    at an unphysical state. The same functions as :func:`rhs`, so the same numbers."""
    ns, n = ts.shape[0], ip[I_N]
    p, vol, temp = np.full((ns, n), np.nan), np.full((ns, n), np.nan), np.full((ns, n), np.nan)
    spr, pos = np.full((ns, 2), np.nan), np.empty((ns, 2))
    wk = np.empty((NWORK, n))
    dy = np.empty(ys.shape[1])
    for k in range(ns):
        y = ys[k]
        yp, vp, yd, vd, _, _, _, _ = body_motion(ts[k], y, scal, ip)
        pos[k, 0], pos[k, 1] = yp, yd
        if not gas_state(y, scal, cell, ip, yp, vp, yd, vd, wk):
            continue
        for i in range(n):
            p[k, i], temp[k, i] = wk[W_P, i], wk[W_T, i]
            vol[k, i] = cell[C_V0, i] + cell[C_DVP, i] * yp + cell[C_DVD, i] * yd
        spr[k, 0], spr[k, 1] = springs(y, scal, ip, wk, dy, yp, yd)
    return p, vol, temp, spr, pos


@njit(**JIT)
def rhs_into(t, y, scal, cell, ip):
    """Allocate and return ``dy/dt`` (for Python callers: tests, baseline, post-processing)."""
    dy = np.empty(y.shape[0])
    wk = np.empty((NWORK, ip[I_N]))
    rhs(t, y, scal, cell, ip, dy, wk)
    return dy

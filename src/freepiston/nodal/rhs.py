"""Compiled right-hand side of the nodal model: ``dy/dt`` and its parts.

Everything here is Numba-compiled (``cache=True``, ``error_model='numpy'``) and
works on the flat arrays described in :mod:`freepiston.nodal.layout`. The equations
are those of ``docs/nodal.md``; :mod:`freepiston.nodal.reference` evaluates the same
equations with NumPy (baseline and cross-check). The integrators that step it are
:mod:`freepiston.nodal.integrators`.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..physics import laws
from .layout import (
    A_APPENDIX,
    A_BODY_SEAL,
    A_DISS,
    A_HLEAK,
    A_HREG_H,
    A_HREG_K,
    A_LOAD,
    A_MECH,
    A_QCOND_H,
    A_QCOND_K,
    A_SEAL,
    A_SHUTTLE,
    A_SPRING,
    A_USEFUL,
    A_WALL_GS,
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
    C_GWALL,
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
    HT_SPACE,
    HT_TUBE,
    I_N,
    I_NH,
    I_NK,
    I_NR,
    I_NSPR,
    I_NSPS,
    I_NY,
    I_OACC,
    I_OALT,
    I_OF,
    I_OM,
    I_OMECH,
    I_OSPR,
    I_OSPS,
    I_OT,
    I_OU,
    LOAD_ALTERNATOR,
    M_VC,
    M_VD,
    M_VP,
    M_XC,
    M_YD,
    M_YP,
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
    S_APPENDIX,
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
    S_SEAL_B,
    S_SEAL_BODY,
    S_SEAL_GS,
    S_SHUTTLE,
    S_SUTH_S,
    S_SUTH_T0,
    S_TCOND_H,
    S_TCOND_K,
    S_VB0,
    S_VGS0,
    S_VISC_A,
    S_VISC_B,
    S_VISC_KIND,
    S_WALL_NU_C,
    S_WALL_NU_E,
    S_WALL_OMEGA,
    S_WB_A,
    S_WB_D,
    S_WB_T,
    S_WGS_A,
    S_WGS_D,
    S_WGS_T,
    S_XD,
    S_XP,
    SP_GS,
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

# work-array rows (W_LAG: the lag coefficient k A_w Nu_i / (D_h w) of a working space's wall)
W_P, W_RHO, W_T, W_DV, W_H, W_MU, W_HA, W_Q, W_DM, W_E, W_LNT, W_LAG = range(12)
NWORK = 12

_viscosity_law = njit(**KERNEL)(laws.viscosity)
_conductivity_law = njit(**KERNEL)(laws.conductivity)
_tube_nusselt = njit(**KERNEL)(laws.tube_nusselt_factored)
_prandtl_factor = njit(**KERNEL)(laws.dittus_boelter_prandtl_factor)
TUBE_LAMINAR_NUSSELT = laws.TUBE_LAMINAR_NUSSELT
_cell_pressure = njit(**KERNEL)(laws.cell_pressure)
_polytropic_pressure = njit(**KERNEL)(laws.polytropic_pressure)
_seal_mass_flow = njit(**KERNEL)(laws.seal_mass_flow)
_oscillating_film = njit(**KERNEL)(laws.oscillating_film)
_lagged_wall_heat = njit(**KERNEL)(laws.lagged_wall_heat)
_series_conductance = njit(**KERNEL)(laws.series_conductance)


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
    n, of, oc = ip[I_N], ip[I_OF], ip[I_OACC]
    hot_face, cold_face = ip[I_NH], ip[I_NH] + ip[I_NR]  # heater|regenerator, regenerator|cooler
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
        if j == hot_face:
            dy[oc + A_HREG_H] = md * h_up
        if j == cold_face:
            dy[oc + A_HREG_K] = md * h_up
    return diss


@njit(**KERNEL)
def film_conductances(y, scal, cell, ip, wk):
    """``h A_w`` of every cell from the tube or matrix Nusselt number at the local state."""
    n, of = ip[I_N], ip[I_OF]
    pr = scal[S_PR]
    pr_04 = _prandtl_factor(pr)  # Dittus-Boelter's, once per call
    for i in range(n):
        kind = cell[C_HT, i]
        wk[W_LAG, i] = 0.0
        if kind == HT_NONE:
            wk[W_HA, i] = 0.0
            continue
        if kind == HT_SPACE:
            wk[W_HA, i], wk[W_LAG, i] = space_film(wk[W_LNT, i], wk[W_P, i], wk[W_MU, i],
                                                   wk[W_RHO, i], cell[C_AW, i], cell[C_DH, i],
                                                   cell[C_HTMULT, i], scal)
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
def space_film(log_t, pressure, mu, rho, area, d_h, mult, scal):
    """``(k A_w Nu_r / D_h, k A_w Nu_i / (D_h w))`` of a gas space's wall at the local state
    (:func:`freepiston.physics.laws.oscillating_film`, ``Nu_i = Nu_r``)."""
    omega = scal[S_WALL_OMEGA]
    k = conductivity(log_t, pressure, mu, scal)
    h = mult * _oscillating_film(k, rho, scal[S_CP], omega, area, d_h, scal[S_WALL_NU_C],
                                 scal[S_WALL_NU_E])
    return h, h / omega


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
def source_conductance(cell, wk, i):
    """Conductance (W/K) from the source or sink at ``C_TWALL`` to the gas of cell ``i``: its
    film ``h A_w`` alone (the wall held at ``C_TWALL``), or in series with the tube wall and
    outside film ``C_GWALL`` (quasi-steady wall, docs/physics.md, "Heater and cooler walls")."""
    return _series_conductance(wk[W_HA, i], cell[C_GWALL, i])


@njit(**KERNEL)
def wall_heat(y, scal, cell, ip, wk):
    """Heat flow from wall (fixed, matrix node or external fluid) into each cell's gas."""
    n, ot = ip[I_N], ip[I_OT]
    for i in range(n):
        wall = cell[C_WALL, i]
        if wall == WALL_FIXED:
            wk[W_Q, i] = source_conductance(cell, wk, i) * (cell[C_TWALL, i] - wk[W_T, i])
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
def energy(y, scal, cell, ip, wk, dy):
    """Mass and open-system energy equations of the cells, matrix nodes, heat integrals; a
    working space's wall heat with its ``dT/dt`` term (``W_LAG``) solved algebraically
    (:func:`freepiston.physics.laws.lagged_wall_heat`)."""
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
            if wk[W_LAG, i] > 0.0:  # the wall's dT/dt term, solved with the cell's own balance
                temp = wk[W_T, i]
                heat_capacity = cv * y[om + i]
                wk[W_Q, i] = _lagged_wall_heat(wk[W_HA, i], wk[W_LAG, i], cell[C_TWALL, i],
                                               temp, heat_capacity,
                                               wk[W_E, i] - work - cv * temp * dm)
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
def gap_heat(scal, cell, ip, wk, dy, yd):
    """Heat the displacer gap carries from the hot to the cold end past the gas (integrated
    only; docs/physics.md, "The displacer gap"): shuttle ``C y_d^2`` and appendix gap
    ``K p_e'^2``, ``p_e'`` from the expansion space's mass and energy rates (after
    :func:`energy`)."""
    c_shu, k_app = scal[S_SHUTTLE], scal[S_APPENDIX]
    if c_shu == 0.0 and k_app == 0.0:
        return
    oc, om, ou = ip[I_OACC], ip[I_OM], ip[I_OU]
    dy[oc + A_SHUTTLE] = c_shu * yd * yd
    rho, temp, r, b, cv = wk[W_RHO, 0], wk[W_T, 0], scal[S_R], scal[S_B], scal[S_CV]
    vol = cell[C_V0, 0] + cell[C_DVD, 0] * yd
    m = rho * vol
    rho_dot = (dy[om] - rho * wk[W_DV, 0]) / vol
    t_dot = 0.0 if cell[C_ISO, 0] != 0.0 else (dy[ou] - cv * temp * dy[om]) / (m * cv)
    p_dot = r * temp * (1.0 + 2.0 * b * rho) * rho_dot + rho * r * (1.0 + b * rho) * t_dot
    dy[oc + A_APPENDIX] = k_app * p_dot * p_dot


@njit(**KERNEL)
def port_window(y, width):
    """Open fraction of a centering port at body position ``y``: ``exp(-(y/width)^2)``
    (``width`` > 0), or 1 (a plain leak, ``width`` = 0)."""
    if width <= 0.0:
        return 1.0
    z = y / width
    return math.exp(-z * z)


@njit(**KERNEL)
def gap_flow(scal, kk, rho_a, t_a, p_a, rho_b, t_b, p_b):
    """Laminar flow (kg/s) from side ``a`` to side ``b`` through a gap of geometric
    conductance ``kk`` (m^3) at the viscosity of the two sides' mean temperature
    (:func:`freepiston.physics.laws.seal_mass_flow`); 0 without the gap."""
    if kk == 0.0:
        return 0.0
    t_m = 0.5 * (t_a + t_b)
    return _seal_mass_flow(kk, rho_a, rho_b, viscosity(t_m, math.log(t_m), scal), p_a - p_b)


@njit(**KERNEL)
def seal_flow(scal, k, rho_c, t_c, p_c, rho, t, p):
    """Laminar flow (kg/s) from the compression space into volume ``k`` (``SP_GS``: through
    the rod's seal, ``SP_B``: the piston's); 0 without the seal (:func:`gap_flow`)."""
    kk = scal[S_SEAL_GS] if k == SP_GS else scal[S_SEAL_B]
    return gap_flow(scal, kk, rho_c, t_c, p_c, rho, t, p)


@njit(**KERNEL)
def body_seal(scal, ip, wk, dy):
    """The leak past the displacer body, from the expansion space (cell 0) to the compression
    space (cell ``n - 1``), parallel to heater, regenerator and cooler (docs/nodal.md,
    "Displacer body seal"): laminar gap flow driven by ``p_e - p_c``, carrying the upwind
    cell's enthalpy; the enthalpy it carries is integrated."""
    kk = scal[S_SEAL_BODY]
    if kk == 0.0:
        return
    c = ip[I_N] - 1
    md = gap_flow(scal, kk, wk[W_RHO, 0], wk[W_T, 0], wk[W_P, 0],
                  wk[W_RHO, c], wk[W_T, c], wk[W_P, c])
    h = wk[W_H, 0] if md >= 0.0 else wk[W_H, c]
    wk[W_DM, 0] -= md
    wk[W_DM, c] += md
    wk[W_E, 0] -= md * h
    wk[W_E, c] += md * h
    dy[ip[I_OACC] + A_BODY_SEAL] = md * h


@njit(**KERNEL)
def spring_wall_heat(scal, k, rho, p, temp, vol, dvol, md, nx):
    """``(Q, d sigma/dt / sigma)`` of the gas spring (``k = SP_GS``) or bounce space's wall
    heat transfer: ``Q`` (W) from the wall into the gas by the complex Nusselt number
    (:func:`freepiston.physics.laws.lagged_wall_heat`, ``dT/dt`` from the polytrope
    ``T ~ sigma rho^(n - 1) / (1 + b rho)``), which changes the gas's entropy factor by
    ``sigma'/sigma = Q / (m c_v T)``; ``(0, 0)`` without the wall."""
    i_a, i_d, i_t = (S_WGS_A, S_WGS_D, S_WGS_T) if k == SP_GS else (S_WB_A, S_WB_D, S_WB_T)
    if scal[i_a] == 0.0:
        return 0.0, 0.0
    log_t = math.log(temp)
    mu = viscosity(temp, log_t, scal)
    film, lag = space_film(log_t, p, mu, rho, scal[i_a], scal[i_d], 1.0, scal)
    b, cv = scal[S_B], scal[S_CV]
    heat_capacity = rho * vol * cv
    rho_rate = (md - rho * dvol) / (vol * rho)  # rho'/rho
    adiabatic = heat_capacity * temp * (nx - 1.0 - b * rho / (1.0 + b * rho)) * rho_rate
    q = _lagged_wall_heat(film, lag, scal[i_t], temp, heat_capacity, adiabatic)
    return q, q / (heat_capacity * temp)


@njit(**KERNEL)
def springs(y, scal, ip, wk, dy, yp, vp, yd, vd):
    """Gas-spring and bounce pressures ``(p_gs, p_b)``, the leaks (centering ports, seals) to
    the compression space and the wall heat transfer; NaN pressures if a volume or mass is
    not positive.

    Sealed: ``p = p_0 (V_0/V)^n``. With a leak the volume's mass ``m`` is a state and
    ``p = p_0 (rho/rho_0)^n``, ``rho = m/V``; the leak ``m' = G w(y) (p_c - p)``, plus the
    clearance seal's laminar flow (:func:`seal_flow`), carries the enthalpy of the cell it
    leaves (docs/nodal.md); the seal's flow work ``m' dp / rho`` is integrated. With the
    wall heat transfer (``I_NSPS`` > 0) the entropy factor ``sigma`` is a state,
    ``p = p_0 sigma (rho/rho_0)^n`` (:func:`spring_wall_heat`)."""
    n, oc = ip[I_N], ip[I_OACC]
    ar, ap_ = scal[S_AR], scal[S_AP]
    v_gs = scal[S_VGS0] - ar * yd
    v_b = scal[S_VB0] - ap_ * yp
    if not (v_gs > 0.0 and v_b > 0.0):
        return np.nan, np.nan
    leaks, walls = ip[I_NSPR] > 0, ip[I_NSPS] > 0
    if not (leaks or walls):
        return (_polytropic_pressure(scal[S_PGS0], scal[S_VGS0], v_gs, scal[S_NGS]),
                _polytropic_pressure(scal[S_PB0], scal[S_VB0], v_b, scal[S_NB]))
    osp, oss = ip[I_OSPR], ip[I_OSPS]
    r, cv, b = scal[S_R], scal[S_CV], scal[S_B]
    p_c, h_c = wk[W_P, n - 1], wk[W_H, n - 1]
    p_gs = p_b = 0.0
    for k in range(2):
        if k == 0:
            vol, v0, p0, rho0, nx = v_gs, scal[S_VGS0], scal[S_PGS0], scal[S_RHO_GS0], scal[S_NGS]
            g = scal[S_G_GS] * port_window(yd, scal[S_PORT_GS])
            dvol = -ar * vd
        else:
            vol, v0, p0, rho0, nx = v_b, scal[S_VB0], scal[S_PB0], scal[S_RHO_B0], scal[S_NB]
            g = scal[S_G_B] * port_window(yp, scal[S_PORT_B])
            dvol = -ap_ * vp
        m = y[osp + k] if leaks else rho0 * v0
        if not m > 0.0:
            return np.nan, np.nan
        rho = m / vol
        p = p0 * (rho / rho0) ** nx if leaks else _polytropic_pressure(p0, v0, vol, nx)
        if walls:
            p *= y[oss + k]
            if not p > 0.0:
                return np.nan, np.nan
        if k == 0:
            p_gs = p
        else:
            p_b = p
        t = p / (rho * r * (1.0 + b * rho))
        md = 0.0
        if leaks:
            seal = seal_flow(scal, k, wk[W_RHO, n - 1], wk[W_T, n - 1], p_c, rho, t, p)
            dy[oc + A_SEAL] += seal * (p_c - p) / (0.5 * (wk[W_RHO, n - 1] + rho))
            md = g * (p_c - p) + seal  # into the volume
            h = h_c if md >= 0.0 else cv * p / (rho * r * (1.0 + b * rho)) + p / rho
            dy[osp + k] = md
            wk[W_DM, n - 1] -= md
            wk[W_E, n - 1] -= md * h
            dy[oc + A_HLEAK] -= md * h
        if walls:
            q, rate = spring_wall_heat(scal, k, rho, p, t, vol, dvol, md, nx)
            dy[oss + k] = y[oss + k] * rate
            dy[oc + A_WALL_GS + k] = -q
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
    body_seal(scal, ip, wk, dy)
    p_gs, p_b = springs(y, scal, ip, wk, dy, yp, vp, yd, vd)
    if not (p_gs > 0.0 and p_b > 0.0):
        fill_nan(dy)
        return
    film_conductances(y, scal, cell, ip, wk)
    wall_heat(y, scal, cell, ip, wk)
    energy(y, scal, cell, ip, wk, dy)
    axial_conduction(y, scal, cell, ip, dy)
    gap_heat(scal, cell, ip, wk, dy, yd)
    mechanics(t, y, scal, ip, wk, dy, yp, vp, yd, vd, xc, vc, app, add, p_gs, p_b)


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
        spr[k, 0], spr[k, 1] = springs(y, scal, ip, wk, dy, yp, vp, yd, vd)
    return p, vol, temp, spr, pos


@njit(**JIT)
def rhs_into(t, y, scal, cell, ip):
    """Allocate and return ``dy/dt`` (for Python callers: tests, baseline, post-processing)."""
    dy = np.empty(y.shape[0])
    wk = np.empty((NWORK, ip[I_N]))
    rhs(t, y, scal, cell, ip, dy, wk)
    return dy


@njit(**JIT)
def rhs_batch(ts, ys, scal, cell, ip, out):
    """``out[j] = dy/dt (ts[j], ys[j])`` of full states (a batch of samples)."""
    wk = np.empty((NWORK, ip[I_N]))
    for j in range(ts.shape[0]):
        rhs(ts[j], ys[j], scal, cell, ip, out[j], wk)


@njit(**JIT)
def jacobian_batch(ts, ys, active, steps, scal, cell, ip, out, central):
    """``out[j, :, l] = d(dy/dt)[active] / dy[active[l]]`` at each sample, by central
    differences of step ``steps[l]`` (at a kink: the mean of the two one-sided slopes), or
    (``central`` False) forward differences from the sample: half the right-hand sides."""
    m = active.shape[0]
    wk = np.empty((NWORK, ip[I_N]))
    up, down = np.empty(ys.shape[1]), np.empty(ys.shape[1])
    y = np.empty(ys.shape[1])
    for j in range(ts.shape[0]):
        y[:] = ys[j]
        if not central:
            rhs(ts[j], y, scal, cell, ip, down, wk)
        for col in range(m):
            k, h = active[col], steps[col]
            y[k] = ys[j, k] + h
            rhs(ts[j], y, scal, cell, ip, up, wk)
            if central:
                y[k] = ys[j, k] - h
                rhs(ts[j], y, scal, cell, ip, down, wk)
            y[k] = ys[j, k]
            width = 2.0 * h if central else h
            for row in range(m):
                out[j, row, col] = (up[active[row]] - down[active[row]]) / width

"""The nodal equations written with NumPy array operations (no Numba).

An independent transcription of the equations of ``docs/nodal.md``, used three ways:
as the baseline right-hand side of the benchmark (driven by ``scipy.integrate.solve_ivp``),
as a cross-check of the compiled kernel in the tests, and to compute derived outputs
(pressures, volumes, temperatures, heat flows) of stored samples.
"""

from __future__ import annotations

import numpy as np

from ..physics import laws
from . import layout as lay


def _motion(t: float, y: np.ndarray, scal: np.ndarray, ip: np.ndarray) -> tuple:
    ome = int(ip[lay.I_OMECH])
    yp, vp, yd, vd, xc, vc = y[ome:ome + lay.NMECH]
    mode = scal[lay.S_MODE]
    app = add = 0.0
    if mode != lay.MODE_FREE:
        w, phi, xp, xd = scal[lay.S_OMEGA], scal[lay.S_PHI], scal[lay.S_XP], scal[lay.S_XD]
        xc = vc = 0.0
        yp, vp, app = 0.0, 0.0, 0.0
        if mode == lay.MODE_KINEMATIC:
            yp, vp = xp * np.sin(w * t - phi), xp * w * np.cos(w * t - phi)
            app = -w * w * yp
        if mode in (lay.MODE_KINEMATIC, lay.MODE_DRIVEN):
            yd, vd, add = xd * np.sin(w * t), xd * w * np.cos(w * t), -w * w * xd * np.sin(w * t)
    return yp, vp, yd, vd, xc, vc, app, add


def transport_properties(temp: np.ndarray, p: np.ndarray,
                         scal: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Viscosity and conductivity of the gas in each cell (the laws the model's scalars hold)."""
    log_t = np.log(temp)
    mu = laws.viscosity(temp, log_t, scal[lay.S_VISC_KIND], scal[lay.S_VISC_A],
                        scal[lay.S_VISC_B], scal[lay.S_SUTH_T0], scal[lay.S_SUTH_S])
    k = laws.conductivity(log_t, p, mu, scal[lay.S_COND_KIND], scal[lay.S_COND_K0],
                          scal[lay.S_COND_KP], scal[lay.S_COND_E], scal[lay.S_COND_EP],
                          scal[lay.S_CP], scal[lay.S_PR])
    return mu, k


def film_conductances(cell: np.ndarray, scal: np.ndarray, mdot: np.ndarray, mu, k) -> np.ndarray:
    """``h A_w`` per cell (tube: max(3.66, Dittus-Boelter); matrix: Gedeon-Wood)."""
    flow = np.concatenate(([0.0], np.abs(mdot))) + np.concatenate((np.abs(mdot), [0.0]))
    with np.errstate(divide="ignore", invalid="ignore"):
        re = np.abs(0.5 * flow * cell[lay.C_DH] / (cell[lay.C_AFLOW] * mu))
    pr = scal[lay.S_PR]
    nu_tube = laws.tube_nusselt(re, pr)
    nu_matrix = laws.matrix_nusselt(re, pr, 1.0, cell[lay.C_NUA], 0.0) * cell[lay.C_NUB]
    nu = np.where(cell[lay.C_HT] == lay.HT_TUBE, nu_tube, nu_matrix)
    with np.errstate(divide="ignore", invalid="ignore"):
        ha = cell[lay.C_HTMULT] * nu * k / cell[lay.C_DH] * cell[lay.C_AW]
    return np.where(cell[lay.C_HT] == lay.HT_NONE, 0.0, ha)


def _wall_heat(cell, scal, ip, y, ha, temp) -> np.ndarray:
    ot = int(ip[lay.I_OT])
    tm = y[ot + cell[lay.C_MATIDX].astype(int)]
    wall = cell[lay.C_WALL]
    g = cell[lay.C_GWALL]
    with np.errstate(divide="ignore", invalid="ignore"):  # series with the tube wall
        ha_s = np.where((g > 0.0) & (ha > 0.0), ha * g / (ha + g), ha)
    q = np.where(wall == lay.WALL_FIXED, ha_s * (cell[lay.C_TWALL] - temp), 0.0)
    q = np.where(wall == lay.WALL_MATRIX, ha * (tm - temp), q)
    n, nh, nk = (int(ip[k]) for k in (lay.I_N, lay.I_NH, lay.I_NK))
    for cols, tin, crate in ((range(1, nh + 1), lay.S_FLUID_TIN_H, lay.S_FLUID_C_H),
                             (range(n - 2, n - 2 - nk, -1), lay.S_FLUID_TIN_K, lay.S_FLUID_C_K)):
        c_rate, t_f = scal[crate], scal[tin]
        if c_rate <= 0.0:
            continue
        for i in cols:
            if wall[i] == lay.WALL_FLUID:
                q[i] = ha[i] * (t_f - temp[i]) / (1.0 + ha[i] / (2.0 * c_rate))
                t_f -= q[i] / c_rate
    return q


def _face_enthalpy(cell, scal, temp, rho, h, mdot) -> np.ndarray:
    """Upwind enthalpy per flow, at the minmod-limited linear face temperature of the upstream
    cell where ``C_RECON`` is set."""
    n = temp.size
    j = np.arange(n - 1)
    fwd = mdot >= 0.0
    up, down, far = np.where(fwd, j, j + 1), np.where(fwd, j + 1, j), np.where(fwd, j - 1, j + 2)
    valid = (cell[lay.C_RECON][up] != 0.0) & (far >= 0) & (far < n)
    s1 = temp[up] - temp[np.clip(far, 0, n - 1)]
    s2 = temp[down] - temp[up]
    slope = np.where(s1 * s2 > 0.0, np.where(np.abs(s1) < np.abs(s2), s1, s2), 0.0)
    t_face = temp[up] + 0.5 * slope
    fixed = cell[lay.C_TFACE][:-1]
    t_face = np.where(fixed > 0.0, fixed, t_face)
    valid = valid | (fixed > 0.0)
    h_face = (scal[lay.S_CV] + scal[lay.S_R] * (1.0 + scal[lay.S_B] * rho[up])) * t_face
    return np.where(valid, h_face, h[up])


def _load(y, scal, ip, yp, vp) -> tuple[float, float, float, float]:
    """``(force, useful power, di/dt, dq/dt)``."""
    oa = int(ip[lay.I_OALT])
    if scal[lay.S_LOAD_KIND] == lay.LOAD_ALTERNATOR:
        k, rc, lc, r, inv_c = (scal[s] for s in (lay.S_ALT_K, lay.S_ALT_RC, lay.S_ALT_LC,
                                                 lay.S_ALT_R,
                                                 lay.S_ALT_INVC))
        cur, q = y[oa], y[oa + 1]
        di = 0.0
        if lc > 0.0:
            di = (k * vp - (rc + r) * cur - q * inv_c) / lc
        else:
            cur = (k * vp - q * inv_c) / (rc + r)
        return -k * cur, cur * cur * r, di, (cur if inv_c > 0.0 else 0.0)
    spring = scal[lay.S_LD_S] * yp * np.abs(yp) ** (scal[lay.S_LD_NS] - 1.0)
    damper = scal[lay.S_LD_D] * vp * np.abs(vp) ** (scal[lay.S_LD_ND] - 1.0)
    force = -spring - damper
    return force, -force * vp, 0.0, 0.0


def evaluate(t: float, y: np.ndarray, scal: np.ndarray, cell: np.ndarray,
             ip: np.ndarray) -> tuple[np.ndarray, dict]:
    """``(dy/dt, diagnostics)`` at one state, with NumPy; diagnostics are the cell pressures,
    volumes, temperatures, wall heat flows, gas-spring and bounce pressures, load force."""
    n, om, ou, of = (int(ip[k]) for k in (lay.I_N, lay.I_OM, lay.I_OU, lay.I_OF))
    ot, ome, oa, oc = (int(ip[k]) for k in (lay.I_OT, lay.I_OMECH, lay.I_OALT, lay.I_OACC))
    yp, vp, yd, vd, xc, vc, app, add = _motion(t, y, scal, ip)
    r, cv, b = scal[lay.S_R], scal[lay.S_CV], scal[lay.S_B]
    iso = cell[lay.C_ISO] != 0.0
    vol = cell[lay.C_V0] + cell[lay.C_DVP] * yp + cell[lay.C_DVD] * yd
    dvol = cell[lay.C_DVP] * vp + cell[lay.C_DVD] * vd
    m, u, mdot = y[om:om + n], y[ou:ou + n], y[of:of + n - 1]
    temp = np.where(iso, cell[lay.C_TNOM], u / (m * cv))
    rho = m / vol
    p = laws.cell_pressure(rho, r, temp, b)
    h = cv * temp + p / rho
    mu_all, k_all = transport_properties(temp, p, scal)
    mu = np.where(cell[lay.C_HT] == lay.HT_NONE, 0.0, mu_all)
    fixed = cell[lay.C_FRHO] > 0.0  # matched physics: fixed friction coefficients
    mu_f, rho_f = np.where(fixed, cell[lay.C_FMU], mu), np.where(fixed, cell[lay.C_FRHO], rho)
    lam, tur = cell[lay.C_FLAM] * mu_f / rho_f, cell[lay.C_FTUR] / rho_f
    dp_a = lam[:-1] * mdot + tur[:-1] * mdot * np.abs(mdot)  # upstream half-cells
    dp_b = lam[1:] * mdot + tur[1:] * mdot * np.abs(mdot)  # downstream half-cells
    inertance = cell[lay.C_HALF_I][:-1] + cell[lay.C_HALF_I][1:]
    dy = np.zeros_like(y)
    dy[of:of + n - 1] = (p[:-1] - p[1:] - dp_a - dp_b) / inertance
    h_up = _face_enthalpy(cell, scal, temp, rho, h, mdot)
    dm = np.concatenate((-mdot, [0.0])) + np.concatenate(([0.0], mdot))
    flux = mdot * h_up
    nh, nr = int(ip[lay.I_NH]), int(ip[lay.I_NR])
    e_in = np.concatenate((-flux, [0.0])) + np.concatenate(([0.0], flux))
    _body_seal(scal, dm, e_in, dy, oc, p, rho, temp, h)
    p_gs, p_b, leak, h_leak, seal_work = _springs(y, scal, ip, yp, yd, p[-1], h[-1], rho[-1],
                                                  temp[-1])
    dy[oc + lay.A_SEAL] = seal_work
    dm[-1] -= leak.sum()
    e_in[-1] -= np.sum(leak * h_leak)
    osp = int(ip[lay.I_OSPR])
    dy[osp:osp + int(ip[lay.I_NSPR])] = leak[: int(ip[lay.I_NSPR])]
    dy[oc + lay.A_HLEAK] = -np.sum(leak * h_leak)
    dy[oc + lay.A_HREG_H], dy[oc + lay.A_HREG_K] = flux[nh], flux[nh + nr]
    ha = film_conductances(cell, scal, mdot, mu_all, k_all)
    q = _wall_heat(cell, scal, ip, y, ha, temp)
    q = np.where(iso, cv * temp * dm - e_in + p * dvol, q)
    du = e_in - p * dvol + q
    dy[om:om + n], dy[ou:ou + n] = dm, du
    matrix = (cell[lay.C_WALL] == lay.WALL_MATRIX) & ~iso
    dy[ot + cell[lay.C_MATIDX][matrix].astype(int)] = -q[matrix] / cell[lay.C_CM][matrix]
    np.add.at(dy, oc + cell[lay.C_ACC].astype(int), q)
    _axial_conduction(y, scal, cell, ip, matrix, dy)
    _gap_heat(scal, cell, dy, oc, rho[0], temp[0], vol[0], dvol[0], yd, iso[0])
    dy[oc + lay.A_WE], dy[oc + lay.A_WC] = p[0] * dvol[0], p[-1] * dvol[-1]
    dy[oc + lay.A_DISS] = np.sum((dp_a / rho[:-1] + dp_b / rho[1:]) * mdot)
    dy[oc + lay.A_SPRING] = -p_gs * scal[lay.S_AR] * vd - p_b * scal[lay.S_AP] * vp
    mech, extra = _mechanics(t, y, scal, ip, p, (yp, vp, yd, vd, xc, vc, app, add), p_gs, p_b)
    dy[ome:ome + lay.NMECH] = mech
    f_load, useful, di, dq = _load(y, scal, ip, yp, vp)
    dy[oa], dy[oa + 1] = di, dq
    dy[oc + lay.A_LOAD], dy[oc + lay.A_USEFUL] = -f_load * vp, useful
    dy[oc + lay.A_MECH] = (scal[lay.S_CPD] * vp**2 + scal[lay.S_CDD] * vd**2
                           + scal[lay.S_CMD] * vc**2)
    diag = {"pressure": p, "volume": vol, "temperature": temp, "heat": q, "density": rho,
            "y_p": yp, "y_d": yd, "load_force": f_load, **extra}
    return dy, diag


def _axial_conduction(y, scal, cell, ip, matrix, dy) -> None:
    """Solid conduction hot wall - matrix nodes - cold wall (links ``C_GAX``)."""
    nh, nr, ot, oc = (int(ip[k]) for k in (lay.I_NH, lay.I_NR, lay.I_OT, lay.I_OACC))
    cols = np.arange(nh, nh + nr + 2)  # heater end, matrix cells, cooler end
    is_matrix = cell[lay.C_WALL, cols] == lay.WALL_MATRIX
    ends = np.where(np.arange(cols.size) == 0, scal[lay.S_TCOND_H], scal[lay.S_TCOND_K])
    solid = np.where(is_matrix, y[ot + cell[lay.C_MATIDX, cols].astype(int) * is_matrix], ends)
    q = cell[lay.C_GAX, cols[:-1]] * (solid[:-1] - solid[1:])
    net = np.concatenate(([0.0], q)) - np.concatenate((q, [0.0]))  # into each node
    evolving = matrix[cols]
    idx = ot + cell[lay.C_MATIDX, cols[evolving]].astype(int)
    dy[idx] += net[evolving] / cell[lay.C_CM, cols[evolving]]
    dy[oc + lay.A_QCOND_H] += q[0]
    dy[oc + lay.A_QCOND_K] += q[-1]


def _body_seal(scal, dm, e_in, dy, oc, p, rho, temp, h) -> None:
    """Laminar leak past the displacer body, expansion to compression space, upwind
    enthalpy (``rhs.body_seal``)."""
    t_m = 0.5 * (temp[0] + temp[-1])
    mu = transport_properties(np.array([t_m]), p[:1], scal)[0][0]
    md = laws.seal_mass_flow(scal[lay.S_SEAL_BODY], rho[0], rho[-1], mu, p[0] - p[-1])
    flux = md * (h[0] if md >= 0.0 else h[-1])
    dm[0] -= md
    dm[-1] += md
    e_in[0] -= flux
    e_in[-1] += flux
    dy[oc + lay.A_BODY_SEAL] = flux


def _gap_heat(scal, cell, dy, oc, rho, temp, vol, dvol, yd, iso) -> None:
    """Shuttle ``C y_d^2`` and appendix gap ``K p_e'^2`` (``rhs.gap_heat``)."""
    r, b, cv = scal[lay.S_R], scal[lay.S_B], scal[lay.S_CV]
    dm, du = dy[0], dy[cell.shape[1]]
    rho_dot = (dm - rho * dvol) / vol
    t_dot = 0.0 if iso else (du - cv * temp * dm) / (rho * vol * cv)
    p_dot = r * temp * (1.0 + 2.0 * b * rho) * rho_dot + rho * r * (1.0 + b * rho) * t_dot
    dy[oc + lay.A_SHUTTLE] = scal[lay.S_SHUTTLE] * yd * yd
    dy[oc + lay.A_APPENDIX] = scal[lay.S_APPENDIX] * p_dot * p_dot


def _springs(y, scal, ip, yp, yd, p_c, h_c, rho_c, t_c) -> tuple:
    """``(p_gs, p_b, leak mass flows into the volumes, enthalpies they carry, flow work of
    the clearance seals)``."""
    vol = np.array([scal[lay.S_VGS0] - scal[lay.S_AR] * yd, scal[lay.S_VB0] - scal[lay.S_AP] * yp])
    v0 = np.array([scal[lay.S_VGS0], scal[lay.S_VB0]])
    p0 = np.array([scal[lay.S_PGS0], scal[lay.S_PB0]])
    nx = np.array([scal[lay.S_NGS], scal[lay.S_NB]])
    if int(ip[lay.I_NSPR]) == 0:
        p = laws.polytropic_pressure(p0, v0, vol, nx)
        return p[0], p[1], np.zeros(2), np.zeros(2), 0.0
    osp = int(ip[lay.I_OSPR])
    rho = y[osp:osp + lay.NSPR] / vol
    p = p0 * (rho / np.array([scal[lay.S_RHO_GS0], scal[lay.S_RHO_B0]])) ** nx
    width = np.array([scal[lay.S_PORT_GS], scal[lay.S_PORT_B]])
    pos = np.array([yd, yp])
    with np.errstate(divide="ignore", invalid="ignore"):
        window = np.where(width > 0.0, np.exp(-(pos / np.where(width > 0.0, width, 1.0)) ** 2), 1.0)
    r, cv, b = scal[lay.S_R], scal[lay.S_CV], scal[lay.S_B]
    t = p / (rho * r * (1.0 + b * rho))
    t_m = 0.5 * (t_c + t)
    mu = transport_properties(t_m, p, scal)[0]
    seal = laws.seal_mass_flow(np.array([scal[lay.S_SEAL_GS], scal[lay.S_SEAL_B]]), rho_c, rho,
                               mu, p_c - p)
    leak = np.array([scal[lay.S_G_GS], scal[lay.S_G_B]]) * window * (p_c - p) + seal
    h_own = cv * p / (rho * r * (1.0 + b * rho)) + p / rho
    work = float(np.sum(seal * (p_c - p) / (0.5 * (rho_c + rho))))
    return p[0], p[1], leak, np.where(leak >= 0.0, h_c, h_own), work


def _mechanics(t, y, scal, ip, p, motion, p_gs, p_b) -> tuple[np.ndarray, dict]:
    yp, vp, yd, vd, xc, vc, app, add = motion
    ap_, ad_, ar = scal[lay.S_AP], scal[lay.S_AD], scal[lay.S_AR]
    f_load = _load(y, scal, ip, yp, vp)[0]
    f_p = (p[-1] - p_b) * ap_ - scal[lay.S_KP] * yp - scal[lay.S_CPD] * vp + f_load
    f_d = (p[0] * ad_ - p[-1] * (ad_ - ar) - p_gs * ar - scal[lay.S_KD] * yd - scal[lay.S_CDD] * vd
           - ar * scal[lay.S_PDRIVE] * np.sin(scal[lay.S_OMEGA] * t))
    mode = scal[lay.S_MODE]
    acc_c = 0.0
    if mode == lay.MODE_FREE and scal[lay.S_CASING_FREE] > 0.0:
        acc_c = (-(f_p + f_d) - scal[lay.S_KM] * xc - scal[lay.S_CMD] * vc) / scal[lay.S_MC]
    if mode == lay.MODE_FREE:
        app = f_p / scal[lay.S_MP] - acc_c
    if mode in (lay.MODE_FREE, lay.MODE_DRIVEN_PRESSURE):
        add = f_d / scal[lay.S_MD] - acc_c
    mech = np.array([vp, app, vd, add, vc, acc_c])
    return mech, {"gas_spring_pressure": p_gs, "bounce_pressure": p_b}


def make_rhs(scal: np.ndarray, cell: np.ndarray, ip: np.ndarray):
    """``f(t, y)`` for ``scipy.integrate.solve_ivp``."""

    def f(t: float, y: np.ndarray) -> np.ndarray:
        return evaluate(t, y, scal, cell, ip)[0]

    return f

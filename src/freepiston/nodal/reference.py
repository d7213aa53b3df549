"""The nodal equations written with NumPy array operations (no Numba).

An independent transcription of the equations of ``docs/nodal.md``, used three ways:
as the baseline right-hand side of the benchmark (driven by ``scipy.integrate.solve_ivp``),
as a cross-check of the compiled kernel in the tests, and to compute derived outputs
(pressures, volumes, temperatures, heat flows) of stored samples.
"""

from __future__ import annotations

import numpy as np

from . import layout as L


def _motion(t: float, y: np.ndarray, scal: np.ndarray, ip: np.ndarray) -> tuple:
    ome = int(ip[L.I_OMECH])
    yp, vp, yd, vd, xc, vc = y[ome:ome + L.NMECH]
    mode = scal[L.S_MODE]
    app = add = 0.0
    if mode != L.MODE_FREE:
        w, phi, xp, xd = scal[L.S_OMEGA], scal[L.S_PHI], scal[L.S_XP], scal[L.S_XD]
        xc = vc = 0.0
        yp, vp, app = 0.0, 0.0, 0.0
        if mode == L.MODE_KINEMATIC:
            yp, vp = xp * np.sin(w * t - phi), xp * w * np.cos(w * t - phi)
            app = -w * w * yp
        if mode in (L.MODE_KINEMATIC, L.MODE_DRIVEN):
            yd, vd, add = xd * np.sin(w * t), xd * w * np.cos(w * t), -w * w * xd * np.sin(w * t)
    return yp, vp, yd, vd, xc, vc, app, add


def _transport(temp: np.ndarray, p: np.ndarray, scal: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    if scal[L.S_VISC_KIND] == 0.0:
        mu = scal[L.S_VISC_A] * temp ** scal[L.S_VISC_B]
        p_bar = p * 1e-5
        k = 2.682e-3 * (1.0 + 1.123e-3 * p_bar) * temp ** (0.71 * (1.0 - 2e-4 * p_bar))
        return mu, k
    t0, s = scal[L.S_SUTH_T0], scal[L.S_SUTH_S]
    mu = scal[L.S_VISC_A] * (temp / t0) ** 1.5 * (t0 + s) / (temp + s)
    return mu, mu * scal[L.S_CP] / scal[L.S_PR]


def _film(cell: np.ndarray, scal: np.ndarray, mdot: np.ndarray, temp, p) -> np.ndarray:
    """``h A_w`` per cell (tube: max(3.66, Dittus-Boelter); matrix: Gedeon-Wood)."""
    mu, k = _transport(temp, p, scal)
    flow = np.concatenate(([0.0], np.abs(mdot))) + np.concatenate((np.abs(mdot), [0.0]))
    with np.errstate(divide="ignore", invalid="ignore"):
        re = 0.5 * flow * cell[L.C_DH] / (cell[L.C_AFLOW] * mu)
    pr = scal[L.S_PR]
    nu_tube = np.maximum(3.66, 0.023 * np.abs(re) ** 0.8 * pr**0.4)
    nu_matrix = (1.0 + cell[L.C_NUA] * np.abs(re * pr) ** 0.66) * cell[L.C_NUB]
    nu = np.where(cell[L.C_HT] == L.HT_TUBE, nu_tube, nu_matrix)
    with np.errstate(divide="ignore", invalid="ignore"):
        ha = cell[L.C_HTMULT] * nu * k / cell[L.C_DH] * cell[L.C_AW]
    return np.where(cell[L.C_HT] == L.HT_NONE, 0.0, ha)


def _wall_heat(cell, scal, ip, y, ha, temp) -> np.ndarray:
    ot = int(ip[L.I_OT])
    tm = y[ot + cell[L.C_MATIDX].astype(int)]
    wall = cell[L.C_WALL]
    q = np.where(wall == L.WALL_FIXED, ha * (cell[L.C_TWALL] - temp), 0.0)
    q = np.where(wall == L.WALL_MATRIX, ha * (tm - temp), q)
    n, nh, nk = (int(ip[k]) for k in (L.I_N, L.I_NH, L.I_NK))
    for cols, tin, crate in ((range(1, nh + 1), L.S_FLUID_TIN_H, L.S_FLUID_C_H),
                             (range(n - 2, n - 2 - nk, -1), L.S_FLUID_TIN_K, L.S_FLUID_C_K)):
        c_rate, t_f = scal[crate], scal[tin]
        if c_rate <= 0.0:
            continue
        for i in cols:
            if wall[i] == L.WALL_FLUID:
                q[i] = ha[i] * (t_f - temp[i]) / (1.0 + ha[i] / (2.0 * c_rate))
                t_f -= q[i] / c_rate
    return q


def _load(y, scal, ip, yp, vp) -> tuple[float, float, float, float]:
    """``(force, useful power, di/dt, dq/dt)``."""
    oa = int(ip[L.I_OALT])
    if scal[L.S_LOAD_KIND] == L.LOAD_ALTERNATOR:
        k, rc, lc, r, inv_c = (scal[s] for s in (L.S_ALT_K, L.S_ALT_RC, L.S_ALT_LC, L.S_ALT_R,
                                                 L.S_ALT_INVC))
        cur, q = y[oa], y[oa + 1]
        di = 0.0
        if lc > 0.0:
            di = (k * vp - (rc + r) * cur - q * inv_c) / lc
        else:
            cur = (k * vp - q * inv_c) / (rc + r)
        return -k * cur, cur * cur * r, di, (cur if inv_c > 0.0 else 0.0)
    spring = scal[L.S_LD_S] * yp * np.abs(yp) ** (scal[L.S_LD_NS] - 1.0)
    damper = scal[L.S_LD_D] * vp * np.abs(vp) ** (scal[L.S_LD_ND] - 1.0)
    force = -spring - damper
    return force, -force * vp, 0.0, 0.0


def evaluate(t: float, y: np.ndarray, scal: np.ndarray, cell: np.ndarray,
             ip: np.ndarray) -> tuple[np.ndarray, dict]:
    """``(dy/dt, diagnostics)`` at one state, with NumPy; diagnostics are the cell pressures,
    volumes, temperatures, wall heat flows, gas-spring and bounce pressures, load force."""
    n, om, ou, of = (int(ip[k]) for k in (L.I_N, L.I_OM, L.I_OU, L.I_OF))
    ot, ome, oa, oc = (int(ip[k]) for k in (L.I_OT, L.I_OMECH, L.I_OALT, L.I_OACC))
    yp, vp, yd, vd, xc, vc, app, add = _motion(t, y, scal, ip)
    r, cv, b = scal[L.S_R], scal[L.S_CV], scal[L.S_B]
    isothermal = scal[L.S_THERMAL] == L.THERMAL_ISOTHERMAL
    vol = cell[L.C_V0] + cell[L.C_DVP] * yp + cell[L.C_DVD] * yd
    dvol = cell[L.C_DVP] * vp + cell[L.C_DVD] * vd
    m, u, mdot = y[om:om + n], y[ou:ou + n], y[of:of + n - 1]
    temp = cell[L.C_TNOM].copy() if isothermal else u / (m * cv)
    rho = m / vol
    p = rho * r * temp * (1.0 + b * rho)
    h = cv * temp + p / rho
    mu, _ = _transport(temp, p, scal)
    mu = np.where(cell[L.C_HT] == L.HT_NONE, 0.0, mu)
    lam, tur = cell[L.C_FLAM] * mu / rho, cell[L.C_FTUR] / rho
    dp_a = lam[:-1] * mdot + tur[:-1] * mdot * np.abs(mdot)  # upstream half-cells
    dp_b = lam[1:] * mdot + tur[1:] * mdot * np.abs(mdot)  # downstream half-cells
    inertance = cell[L.C_HALF_I][:-1] + cell[L.C_HALF_I][1:]
    dy = np.zeros_like(y)
    dy[of:of + n - 1] = (p[:-1] - p[1:] - dp_a - dp_b) / inertance
    h_up = np.where(mdot >= 0.0, h[:-1], h[1:])
    dm = np.concatenate((-mdot, [0.0])) + np.concatenate(([0.0], mdot))
    flux = mdot * h_up
    e_in = np.concatenate((-flux, [0.0])) + np.concatenate(([0.0], flux))
    ha = _film(cell, scal, mdot, temp, p)
    q = _wall_heat(cell, scal, ip, y, ha, temp)
    if isothermal:
        du = cv * temp * dm
        q = du - e_in + p * dvol
    else:
        du = e_in - p * dvol + q
    dy[om:om + n], dy[ou:ou + n] = dm, du
    matrix = cell[L.C_WALL] == L.WALL_MATRIX
    if not isothermal:
        dy[ot + cell[L.C_MATIDX][matrix].astype(int)] = -q[matrix] / cell[L.C_CM][matrix]
    np.add.at(dy, oc + cell[L.C_ACC].astype(int), q)
    dy[oc + L.A_WE], dy[oc + L.A_WC] = p[0] * dvol[0], p[-1] * dvol[-1]
    dy[oc + L.A_DISS] = np.sum((dp_a / rho[:-1] + dp_b / rho[1:]) * mdot)
    mech, extra = _mechanics(t, y, scal, ip, p, (yp, vp, yd, vd, xc, vc, app, add))
    dy[ome:ome + L.NMECH] = mech
    f_load, useful, di, dq = _load(y, scal, ip, yp, vp)
    dy[oa], dy[oa + 1] = di, dq
    dy[oc + L.A_LOAD], dy[oc + L.A_USEFUL] = -f_load * vp, useful
    dy[oc + L.A_MECH] = scal[L.S_CPD] * vp**2 + scal[L.S_CDD] * vd**2 + scal[L.S_CMD] * vc**2
    diag = {"pressure": p, "volume": vol, "temperature": temp, "heat": q, "density": rho,
            "y_p": yp, "y_d": yd, "load_force": f_load, **extra}
    return dy, diag


def _mechanics(t, y, scal, ip, p, motion) -> tuple[np.ndarray, dict]:
    yp, vp, yd, vd, xc, vc, app, add = motion
    ap_, ad_, ar = scal[L.S_AP], scal[L.S_AD], scal[L.S_AR]
    p_gs = scal[L.S_PGS0] * (scal[L.S_VGS0] / (scal[L.S_VGS0] - ar * yd)) ** scal[L.S_NGS]
    p_b = scal[L.S_PB0] * (scal[L.S_VB0] / (scal[L.S_VB0] - ap_ * yp)) ** scal[L.S_NB]
    f_load = _load(y, scal, ip, yp, vp)[0]
    f_p = (p[-1] - p_b) * ap_ - scal[L.S_KP] * yp - scal[L.S_CPD] * vp + f_load
    f_d = (p[0] * ad_ - p[-1] * (ad_ - ar) - p_gs * ar - scal[L.S_KD] * yd - scal[L.S_CDD] * vd
           - ar * scal[L.S_PDRIVE] * np.sin(scal[L.S_OMEGA] * t))
    mode = scal[L.S_MODE]
    acc_c = 0.0
    if mode == L.MODE_FREE and scal[L.S_CASING_FREE] > 0.0:
        acc_c = (-(f_p + f_d) - scal[L.S_KM] * xc - scal[L.S_CMD] * vc) / scal[L.S_MC]
    if mode == L.MODE_FREE:
        app = f_p / scal[L.S_MP] - acc_c
    if mode in (L.MODE_FREE, L.MODE_DRIVEN_PRESSURE):
        add = f_d / scal[L.S_MD] - acc_c
    mech = np.array([vp, app, vd, add, vc, acc_c])
    return mech, {"gas_spring_pressure": p_gs, "bounce_pressure": p_b}


def make_rhs(scal: np.ndarray, cell: np.ndarray, ip: np.ndarray):
    """``f(t, y)`` for ``scipy.integrate.solve_ivp``."""

    def f(t: float, y: np.ndarray) -> np.ndarray:
        return evaluate(t, y, scal, cell, ip)[0]

    return f

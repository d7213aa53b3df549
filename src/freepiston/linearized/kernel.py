"""Compiled kernel: the equivalently linearized coefficients at one operating state.

``evaluate(par, xp, r, phi, omega, twh, twk, out)`` fills ``out`` (indices in
``OUT``) with the stiffness and damping coefficients per unit mass (Appendix B),
every a and b (Appendix A), the relative motions (Appendix C), the powers
(Eqs. 39-42) and the heat flows (Eqs. 43-44). State: absolute piston amplitude
``xp`` (m), displacer/piston amplitude ratio ``r``, displacer lead ``phi`` (rad),
``omega`` (rad/s), heater and cooler gas temperatures ``twh``, ``twk`` (K).
Phasors follow ``y = Im(y_hat e^{i w t})``: ``x_p_hat = xp e^{-i phi}``,
``x_d_hat = r xp``.
"""

from __future__ import annotations

import math
from collections import namedtuple

import numpy as np
from numba import njit

from ..physics import laws
from .parameters import (
    AD,
    AP,
    AR,
    CDM,
    CH,
    CK,
    CMAT,
    CP,
    CPM,
    CSHU,
    CSP,
    CSR,
    CTUNE,
    DBH,
    DGS,
    EB,
    EGS,
    F_ADIABATIC,
    F_APPENDIX_GAP,
    F_BODY_SEAL,
    F_BOUNCE,
    F_CHARGE_EXCHANGE,
    F_CONDUCTION,
    F_EXCHANGER_WALLS,
    F_FRICTION_STATE,
    F_GAS,
    F_GAS_INERTIA,
    F_GAS_SPRING,
    F_HEAT_TRANSFER,
    F_LOAD,
    F_PASSAGE_FLOWS,
    F_PRESSURE_DROP,
    F_SEAL_DRAG,
    F_SEAL_LEAKAGE,
    F_SHUTTLE,
    F_THERMAL_LAG,
    F_WALL_HEAT_TRANSFER,
    FLH,
    FLK,
    FLR,
    FTH,
    FTK,
    FTR,
    GAMMA,
    GCOND,
    GCONDM,
    GSB,
    GSGS,
    GWH,
    GWK,
    HWC,
    HWE,
    IW,
    KAH,
    KAK,
    KAPB,
    KAPGS,
    KAPP,
    KAR,
    KDM,
    KEMF,
    KEXR,
    KPM,
    LCOIL,
    LD,
    LKIND,
    LND,
    LNS,
    LS,
    MD,
    METHOD,
    MP,
    MR,
    MUA,
    MUB,
    MUD,
    MUKIND,
    MUP,
    MUS,
    MUT0,
    NB,
    NGS,
    NUA,
    NUB,
    ORDER,
    PM,
    POR,
    PR,
    PSILM,
    PSITR,
    QBS,
    QSB,
    QSGS,
    RCOIL,
    REH,
    REK,
    RER,
    RGAS,
    RLOAD,
    SBS,
    SGS,
    TFH,
    TFK,
    THS,
    TKS,
    TRN,
    TWC,
    TWE,
    VB,
    VC0,
    VE0,
    VGS,
    VH,
    VK,
    VR,
)

OUT_NAMES = (
    "Spp", "Spd", "Sdp", "Sdd", "Dpp", "Dpd", "Ddp", "Ddd",
    "Yp", "Yd", "theta", "phi_yd", "b_w", "a_w", "b_gs", "a_gs", "b_b", "a_b", "b_wD",
    "b_ldS", "b_ldD", "P_p", "P_d", "P_p_im", "P_d_im", "G_gs", "B_b", "p_w0", "p_gs0", "p_b0",
    "T_e", "T_c", "T_r",
    "W_e", "W_c", "W_u", "W_dis", "W_el", "Q_rg", "eps_rg", "G_h", "G_k", "Q_h", "Q_k",
    "S_ld", "D_ld", "Vdot_max", "Psi_wl", "D_fldp", "D_flp", "D_fld", "UA_h", "UA_k",
    "eps_h", "eps_k", "m_dot_max", "W_dis_tr", "Q_cond", "dpdm_w", "W_seal", "W_drag",
    "Q_shu", "Q_app", "Q_bs", "T_wall_h", "T_wall_k", "I_w", "W_hgs", "W_hb", "Q_we", "Q_wc",
    "Psi_lm", "Psi_tr", "G_fp", "G_fp_im", "G_fd", "G_fd_im", "Kf_pp", "Kf_pd", "Kf_dp",
    "Kf_dd", "Cf_pp", "Cf_pd", "Cf_dp", "Cf_dd", "W_flow", "dp_w", "DP_p", "DP_p_im", "DP_d",
    "DP_d_im",
)
OUT = {name: i for i, name in enumerate(OUT_NAMES)}
O = namedtuple("OutIndex", OUT_NAMES)(*range(len(OUT_NAMES)))  # noqa: E741 (short on purpose)
NOUT = len(OUT_NAMES)
NQ = 64  # quadrature points over a cycle: exact for trigonometric polynomials of degree < 64
_T = 2.0 * np.pi * np.arange(NQ) / NQ
SIN = np.sin(_T)
COS = np.cos(_T)

_tube_nu = njit(cache=True)(laws.tube_nusselt)
_matrix_nu = njit(cache=True)(laws.matrix_nusselt)
_alternator_impedance = njit(cache=True)(laws.alternator_impedance)
_turbulent_dissipation = njit(cache=True)(laws.turbulent_dissipation)
_series_conductance = njit(cache=True)(laws.series_conductance)
_complex_index = njit(cache=True)(laws.complex_index)
_viscosity = njit(cache=True)(laws.viscosity)
_referred_pressure_drop = njit(cache=True)(laws.referred_pressure_drop)


# --- nonlinear coefficients (Appendix A) ----------------------------------------------
@njit(cache=True, error_model="numpy")
def binomial_series(n: float, order: int) -> np.ndarray:
    """``c_m`` of ``(1 - s)^-n = sum c_m s^m``, m = 0..order."""
    c = np.ones(order + 1)
    for m in range(1, order + 1):
        c[m] = c[m - 1] * (n + m - 1.0) / m
    return c


@njit(cache=True, error_model="numpy")
def spring_b(xi: float, n: float, series: bool, order: int) -> float:
    """``b`` of a gas spring ``p = p0 (1 - s)^-n``, ``s = A y/V0`` (Eq. 17, quarter cycle).

    ``xi = A Y / V0`` (area x amplitude / mean volume). Exact form:
    ``b = (I+ - I-)/(n xi^2)``, ``I+- = int_0^xi (1 -+ s)^-n ds``; series:
    ``b = 1 + sum_{m=3,5..} 2 c_m xi^(m-1) / ((m+1) n)``.
    """
    xi = min(abs(xi), 0.99)
    if series or xi < 1e-3:
        top = order if series else 15
        c = binomial_series(n, top)
        b = 1.0
        for m in range(3, top + 1, 2):
            b += 2.0 * c[m] * xi ** (m - 1) / ((m + 1.0) * n)
        return b
    if abs(n - 1.0) < 1e-12:
        ip, im = -math.log(1.0 - xi), math.log(1.0 + xi)
    else:
        ip = ((1.0 - xi) ** (1.0 - n) - 1.0) / (n - 1.0)
        im = (1.0 - (1.0 + xi) ** (1.0 - n)) / (n - 1.0)
    return (ip - im) / (n * xi * xi)


@njit(cache=True, error_model="numpy")
def spring_a(xi: float, n: float, series: bool, order: int) -> float:
    """``a`` of a gas spring (Eq. 16): cycle mean of ``(1 - xi sin wt)^-n``.

    Series: ``1 + sum_{m=2,4..} c_m xi^m C(m, m/2) / 2^m``.
    """
    xi = min(abs(xi), 0.99)
    if series:
        c = binomial_series(n, order)
        a, mean_sin = 1.0, 1.0
        for m in range(2, order + 1, 2):
            mean_sin *= (m - 1.0) / m  # <sin^m> = (m-1)!!/m!!
            a += c[m] * xi**m * mean_sin
        return a
    s = 0.0
    for j in range(NQ):
        s += (1.0 - xi * SIN[j]) ** (-n)
    return s / NQ


@njit(cache=True, error_model="numpy")
def load_b_stiffness(amplitude: float, n_s: float) -> float:
    """``b_ld,S = 2/(n_S+1) Y^(n_S-1)`` (Eq. 22; Y the relative piston amplitude)."""
    return 2.0 / (n_s + 1.0) * amplitude ** (n_s - 1.0)


@njit(cache=True, error_model="numpy")
def load_b_damping(speed_amplitude: float, n_d: float) -> float:
    """``b_ld,D = 2 (w Y)^(n_D-1) B(n_D/2+1, 1/2)/pi`` (Eq. 21, beta function)."""
    beta = math.exp(math.lgamma(0.5 * n_d + 1.0) + math.lgamma(0.5) - math.lgamma(0.5 * n_d + 1.5))
    return 2.0 * speed_amplitude ** (n_d - 1.0) * beta / math.pi


@njit(cache=True, error_model="numpy")
def pressure_series(a: float, gamma: float, order: int) -> np.ndarray:
    """Taylor coefficients ``x_m`` of the reduced working-gas pressure ``x(w) = p/p0``.

    ``x`` solves ``a (1+w) x^(1/gamma) + (1-a) x = 1`` (see :func:`pressure_exact`);
    with ``z = x^(1/gamma)`` the power recursion of ``x = z^gamma`` gives ``z_m``.
    """
    z = np.zeros(order + 1)
    x = np.zeros(order + 1)
    z[0] = 1.0
    x[0] = 1.0
    for m in range(1, order + 1):
        rest = 0.0
        for k in range(1, m):
            rest += ((gamma + 1.0) * k - m) * z[k] * x[m - k]
        rest /= m
        z[m] = -(a * z[m - 1] + (1.0 - a) * rest) / (a + (1.0 - a) * gamma)
        x[m] = rest + gamma * z[m]
    return x


@njit(cache=True, error_model="numpy")
def pressure_exact(w: float, a: float, gamma: float, taylor: np.ndarray) -> float:
    """Reduced pressure ``x = p/p0`` of the working gas at ``w = u / S_s0``.

    Working spaces of reduced volume ``S_s = S_s0 (1 + w)`` (adiabatic, gas at
    ``T = T_bar (p/p0)^((gamma-1)/gamma)``) and dead spaces ``S_d`` (isothermal),
    ``a = S_s0/(S_s0 + S_d)``. Mass conservation reads ``a (1+w) x^(1/gamma) +
    (1-a) x = 1``; for ``gamma = 1`` (isothermal) ``x = 1/(1 + a w)`` (Schmidt).
    Newton from the Taylor polynomial ``taylor`` (coefficients of :func:`pressure_series`;
    17 terms in the exact method).
    """
    if abs(gamma - 1.0) < 1e-14:
        return 1.0 / (1.0 + a * w)
    x = 0.0
    for m in range(taylor.size - 1, -1, -1):
        x = x * w + taylor[m]
    if abs(w) < 0.05 and taylor.size > 16:
        return x  # Taylor remainder < 1e-20
    if not x > 0.0 or abs(w) > 0.5:
        x = 1.0 / (1.0 + a * w)
    g = 1.0 / gamma
    for _ in range(40):
        xg = x**g
        f = a * (1.0 + w) * xg + (1.0 - a) * x - 1.0
        dx = f / (a * (1.0 + w) * g * xg / x + (1.0 - a))
        x -= dx
        if abs(dx) < 1e-7 * x:
            break  # quadratic convergence: the remaining error is ~dx^2 < 1e-14
    return x


@njit(cache=True, error_model="numpy")
def gas_b_a(a: float, gamma: float, kp: float, kd: float, s0: float, yp: float, yd: float,
            theta: float, ap: float, ar: float, series: bool, order: int) -> tuple:
    """``(b_w, a_w)`` of Eqs. (6)-(8) for ``y_d = Yd sin t``, ``y_p = Yp sin(t - theta)``.

    The pressure depends on the motions only through ``w = (k_p y_p + k_d y_d)/S_s0``,
    so the double Maclaurin series (Eq. 5) collapses to ``sum x_m w^m``. Work is
    taken on ``d(V_c + V_e) = A_p dy_p + A_r dy_d`` (Eq. 7).
    """
    ct, st = math.cos(theta), math.sin(theta)
    coeffs = pressure_series(a, gamma, order if series else 17)
    x1 = coeffs[1]
    num, den, mean, scale_w, scale_v = 0.0, 0.0, 0.0, 0.0, 0.0
    for j in range(NQ):
        s, c = SIN[j], COS[j]
        w = (kp * yp * (s * ct - c * st) + kd * yd * s) / s0
        dv = ap * yp * (c * ct + s * st) + ar * yd * c
        den += w * dv
        scale_w = max(scale_w, abs(w))
        scale_v = max(scale_v, abs(dv))
        if series:
            wm = w
            for m in range(2, order + 1):
                wm *= w
                if m % 2 == 1:
                    num += coeffs[m] * wm * dv
                else:
                    mean += coeffs[m] * wm
        else:
            x = pressure_exact(w, a, gamma, coeffs)
            num += (x - 1.0 - x1 * w) * dv
            mean += x - 1.0
    if abs(den) <= 1e-9 * scale_w * scale_v * NQ or scale_w == 0.0:
        b = 1.0  # in-phase motions: no cyclic work, b undefined; take the linear value
    else:
        b = 1.0 + num / (x1 * den)
    return b, 1.0 + mean / NQ


# --- working gas (isothermal / adiabatic) ---------------------------------------------
@njit(cache=True, error_model="numpy")
def gas_state(par, te: float, tc: float, twh: float, twk: float, gamma: float) -> tuple:
    """Mid-stroke pressure and first derivatives (``P_p``, ``P_d``) of ``p_w``.

    ``S_s0 = V_e0/T_e + V_c0/T_c``, ``S_d = V_h/T_wh + V_r/T_r + V_k/T_wk``,
    ``p0 = M R/(S_s0 + S_d)``, ``dp/dy_j = -p0 k_j/(S_s0/gamma + S_d)`` with
    ``k_p = A_p/T_c``, ``k_d = A_d/T_e - (A_d - A_r)/T_c``.
    """
    tr = twh if abs(twh - twk) < 1e-9 * twh else (twh - twk) / math.log(twh / twk)
    ss0 = par[VE0] / te + par[VC0] / tc
    sd = par[VH] / twh + par[VR] / tr + par[VK] / twk
    p0 = par[MR] / (ss0 + sd)
    kp = par[AP] / tc
    kd = par[AD] / te - (par[AD] - par[AR]) / tc
    dpdu = -p0 / (ss0 / gamma + sd)
    return p0, ss0 / (ss0 + sd), ss0, kp, kd, dpdu * kp, dpdu * kd, tr


@njit(cache=True, error_model="numpy")
def wall_index(gamma: float, coefficient: float, pressure: float, omega: float) -> complex:
    """``n* = 1 + (gamma - 1)/(1 - i eps)`` of a gas space whose wall exchanges heat with it
    by the complex Nusselt number, ``eps = E w^(e - 1) (1 + i) / p`` with
    ``E = (gamma - 1) T H_1 / V`` (``H_1`` the wall's film at 1 rad/s; physics/walls.py)."""
    eps = coefficient * omega ** (laws.OSCILLATING_NUSSELT_EXPONENT - 1.0) * (1.0 + 1.0j) / pressure
    return _complex_index(gamma, eps)


@njit(cache=True, error_model="numpy")
def working_space_walls_on(par, omega: float) -> bool:
    """Whether the expansion and compression spaces exchange heat with their walls: the
    element ``wall_heat_transfer`` with adiabatic spaces (isothermal ones state their
    heat exchange themselves), at a frequency."""
    return (par[F_WALL_HEAT_TRANSFER] == 1.0 and par[F_ADIABATIC] == 1.0 and omega > 0.0)


@njit(cache=True, error_model="numpy")
def space_indices(par, te: float, tc: float, p0: float, omega: float, gam: float) -> tuple:
    """``(n*_e, n*_c)``: the working spaces' complex polytropic indices at their gas
    temperatures ``te``, ``tc`` and the pressure ``p0`` (docs/linearized.md, "Wall heat
    transfer"); ``gam`` (the spaces' own index) without walls."""
    n_e, n_c = complex(gam, 0.0), complex(gam, 0.0)
    if working_space_walls_on(par, omega):
        g1 = par[GAMMA] - 1.0
        if par[HWE] > 0.0:
            n_e = wall_index(par[GAMMA], g1 * te * par[HWE] / par[VE0], p0, omega)
        if par[HWC] > 0.0:
            n_c = wall_index(par[GAMMA], g1 * tc * par[HWC] / par[VC0], p0, omega)
    return n_e, n_c


@njit(cache=True, error_model="numpy")
def space_compliance(par, te: float, tc: float, n_e: complex, n_c: complex) -> complex:
    """``V_e0/(n_e T_e) + V_c0/(n_c T_c)``: the working spaces' share of ``-dS/d ln p``
    (``S_s0/gamma`` for adiabatic spaces without walls)."""
    return par[VE0] / (n_e * te) + par[VC0] / (n_c * tc)


@njit(cache=True, error_model="numpy")
def space_mean_temperature(par, tx: float, tw: float, film_1: float, p0: float, v0: float,
                           vh: complex, ph: complex, n: complex, omega: float) -> tuple:
    """``(T, Q)``: cycle-mean temperature of a working space's gas and the mean heat its wall
    gives it, first order in stroke (docs/linearized.md, section 3 and "Wall heat
    transfer").

    Gas enters at the exchanger's ``tx`` and leaves at its own ``T = tx + tau1 + c``,
    ``tau1 = tx (1 - 1/n*) p1/p0``; the mass in the space swings by
    ``m = (p0 V + V0 p/n*)/(R tx)``. Over a cycle the enthalpy carried out in excess,
    the wall's heat ``H (T_w - T)`` and the work balance:
    ``c (C + H) = H (T_w - tx) - P + (w/4) c_p Im(tau1 conj(m))``, ``C = c_p w |m|/pi`` the
    capacity rate of the gas the space breathes, ``P = (w/2) Im(p conj(V))`` its power.
    Without a wall (``H = 0``, ``n* = gamma``) this is the ideal-adiabatic
    ``c = -P/(2 C)``. Per unit frequency here, so that ``w = 0`` is the limit."""
    h_w = 0.0
    if working_space_walls_on(par, omega) and film_1 > 0.0:
        h_w = film_1 * omega ** (laws.OSCILLATING_NUSSELT_EXPONENT - 1.0)  # H/w
    m = (p0 * vh + v0 * ph / n) / (par[RGAS] * tx)
    tau = tx * (1.0 - 1.0 / n) * ph / p0
    cp = par[CP]
    num = (h_w * (tw - tx) - 0.5 * (ph * vh.conjugate()).imag
           + 0.25 * cp * (tau * m.conjugate()).imag)
    den = cp * abs(m) / math.pi + h_w
    c = num / den if den > 0.0 else 0.0
    return tx + c, h_w * omega * (tw - tx - c)


@njit(cache=True, error_model="numpy")
def adiabatic_mean_temperatures(par, yph: complex, ydh: complex, omega: float, twh: float,
                                twk: float) -> tuple:
    """``(T_e, T_c, Q_we, Q_wc)``: cycle-mean temperatures of the adiabatic working spaces,
    first order in stroke, and the mean heats through their walls (into the expansion
    space's gas, out of the compression space's; zero without the walls).

    Without walls ``T_e = T_wh [1 - (gamma-1) W_e / (4 gamma |p0 V_e + V_e0 p/gamma|)]`` and
    ``T_c = T_wk [1 + (gamma-1) W_c / (4 gamma |p0 V_c + V_c0 p/gamma|)]`` (phasors;
    works per cycle, ``W_c`` rejected > 0), from the linear pressure at the exchanger
    temperatures (:func:`space_mean_temperature`; derivation in docs/linearized.md).
    """
    gam = par[GAMMA]
    p0, _, ss0, kp, kd, _, _, _ = gas_state(par, twh, twk, twh, twk, gam)
    n_e, n_c = space_indices(par, twh, twk, p0, omega, gam)
    sd = par[MR] / p0 - ss0
    ph = -p0 / (space_compliance(par, twh, twk, n_e, n_c) + sd) * (kp * yph + kd * ydh)
    ve = par[AD] * ydh
    vc = par[AP] * yph - (par[AD] - par[AR]) * ydh
    te, q_e = space_mean_temperature(par, twh, par[TWE], par[HWE], p0, par[VE0], ve, ph, n_e,
                                     omega)
    tc, q_c = space_mean_temperature(par, twk, par[TWC], par[HWC], p0, par[VC0], vc, ph, n_c,
                                     omega)
    return te, tc, q_e, -q_c


# --- load -----------------------------------------------------------------------------
@njit(cache=True, error_model="numpy")
def load_coefficients(par, omega: float) -> tuple:
    """``(S_ld, D_ld, useful fraction)`` of the load at ``omega``.

    Alternator: ``Z_m = K^2 i w / (R_c + R + i w L_c + 1/(i w C))``,
    ``S = Re Z_m``, ``D = Im Z_m / w`` (:func:`freepiston.physics.laws.alternator_impedance`).
    """
    if par[LKIND] == 0.0:
        return par[LS], par[LD], 1.0
    inv_c = 1.0 / par[CTUNE] if par[CTUNE] > 0.0 else 0.0
    zm = _alternator_impedance(par[KEMF], par[RCOIL], par[RLOAD], par[LCOIL], inv_c, omega)
    return zm.real, zm.imag / omega, par[RLOAD] / (par[RLOAD] + par[RCOIL])


# --- the whole state ------------------------------------------------------------------
@njit(cache=True, error_model="numpy")
def evaluate(par, xp, r, phi, omega, twh, twk, out):
    """Fill ``out`` with everything the linearized machine needs at one state."""
    series = par[METHOD] == 1.0
    order = int(par[ORDER])
    mup, mud = par[MUP], par[MUD]
    xph = xp * complex(math.cos(phi), -math.sin(phi))
    xdh = complex(r * xp, 0.0)
    yph = (1.0 + mup) * xph + mud * xdh  # Eqs. (3)-(4)
    ydh = mup * xph + (1.0 + mud) * xdh
    yp, yd = abs(yph), abs(ydh)
    theta = math.atan2((ydh * yph.conjugate()).imag, (ydh * yph.conjugate()).real)
    out[O.Yp], out[O.Yd], out[O.theta] = yp, yd, theta
    out[O.phi_yd] = -math.atan2(ydh.imag, ydh.real)
    out[O.Vdot_max] = 0.5 * omega * abs(par[AP] * yph - (2.0 * par[AD] - par[AR]) * ydh)
    out[O.a_gs], out[O.a_b] = spring_means(par, yp, yd, series, order)
    _working_gas(par, yph, ydh, yp, yd, theta, omega, twh, twk, series, order, out)
    _pressure_drop(par, omega, yph, ydh, twh, twk, out)
    _springs(par, yp, yd, series, order, out)
    _load(par, yp, omega, out)
    _matrices(par, omega, out)
    _powers(par, yph, ydh, omega, out)
    _heat(par, omega, twh, twk, out)
    _gap_heats(par, yph, ydh, omega, out)


@njit(cache=True, error_model="numpy")
def exchanger_ua(par, m_mean: float) -> tuple:
    """``(UA_h, UA_r, UA_k)`` (W/K): film conductances at the cycle-mean mass flow."""
    ua_h = _tube_nu(m_mean * par[REH], par[PR]) * par[KAH]
    ua_r = _matrix_nu(m_mean * par[RER], par[PR], par[POR], par[NUA], par[NUB]) * par[KAR]
    ua_k = _tube_nu(m_mean * par[REK], par[PR]) * par[KAK]
    return ua_h, ua_r, ua_k


@njit(cache=True, error_model="numpy")
def mean_mass_flow(par, p0: float, vmax: float, twh: float, twk: float) -> tuple:
    """``(m_max, 2 m_max/pi)``: amplitude and cycle mean of the circuit's mass flow."""
    mmax = p0 * vmax / ((par[CP] - par[CP] / par[GAMMA]) * 0.5 * (twh + twk))
    return mmax, 2.0 * mmax / math.pi


@njit(cache=True, error_model="numpy")
def lag_fraction(volume: float, temp: float, p0: float, ua: complex, omega: float,
                 par) -> complex:
    """``i w tau/(1 + i w tau)``, ``tau = m c_p/UA``, ``m = p0 V/(R T)``: the part of its own
    temperature swing that exchanger gas keeps at frequency ``w`` (0: it follows the wall,
    1: no heat exchange)."""
    if volume <= 0.0 or omega <= 0.0:
        return 0j
    if ua == 0.0:
        return 1.0 + 0j
    cp = par[CP]
    iwt = 1j * omega * p0 * volume * cp / ((cp - cp / par[GAMMA]) * temp * ua)
    return iwt / (1.0 + iwt)


@njit(cache=True, error_model="numpy")
def relaxing_volume(volume: float, temp: float, p0: float, ua: complex, omega: float,
                    par) -> complex:
    """Reduced volume ``f V/T`` of exchanger gas exchanging heat with its wall.

    A gas element of the exchanger (mass ``m = p0 V/(R T)``) obeys
    ``m c_p T' ' = V p' ' + UA (T_wall - T)'`` (open-cell energy balance at first order).
    At frequency ``w`` with ``tau = m c_p/UA``: ``rho'/rho = f p'/p``,
    ``f = 1 - (1 - 1/gamma) i w tau/(1 + i w tau)`` (:func:`lag_fraction`): 1 isothermal
    (``UA`` large), ``1/gamma`` adiabatic; in between, the pressure lags the volume (a
    hysteresis loss).
    """
    lag = lag_fraction(volume, temp, p0, ua, omega, par)
    return volume / temp * (1.0 - (1.0 - 1.0 / par[GAMMA]) * lag)


NO_STIFFNESS = np.zeros((2, 2))
REGENERATOR_SEGMENTS = 16  # of the regenerator's first-order response along its profile


@njit(cache=True, error_model="numpy")
def exchanger_volumes(par, p0: float, m_mean: float, omega: float, twh: float,
                      twk: float) -> tuple:
    """``(s_h, s_k)``: the reduced volumes ``f V/T`` of heater and cooler gas, each term times
    its relaxation factor (:func:`relaxing_volume`; ``f = 1``, isothermal, with
    ``thermal_lag`` off)."""
    if par[F_THERMAL_LAG] != 1.0 or omega <= 0.0:
        return complex(par[VH] / twh, 0.0), complex(par[VK] / twk, 0.0)
    ua_h, _, ua_k = exchanger_ua(par, m_mean)
    return (relaxing_volume(par[VH], twh, p0, ua_h, omega, par),
            relaxing_volume(par[VK], twk, p0, ua_k, omega, par))


@njit(cache=True, error_model="numpy")
def regenerator_transfer(par, p0: float, m_mean: float, omega: float, twh: float,
                         twk: float, tr: float) -> tuple:
    """``(alpha, beta)``: the regenerator's gas at first order, ``q_h = alpha q_k + beta p'/p0``.

    ``q`` is the gas displaced through a section towards the hot end, in reduced volume
    (``R/p0`` times the mass, m^3/K), ``q_k`` at the cold face and ``q_h`` at the hot one.
    With the pressure uniform and a linear mean profile ``T(x)`` from ``T_wk`` to ``T_wh``,
    the open-cell energy balance of the gas against the matrix, in ``s = ln T``, is

        dq/ds = -(A/T') f p'/p0 - g q,   g = i w tau/(1 + i w tau),   f = 1 - (1 - 1/gamma) g

    (``A`` the free-flow area, ``T' = dT/dx``, ``tau = m c_p/UA`` of the gas and the film per
    unit length at the local temperature: the film's conductivity ``~ T^KEXR``, its
    Reynolds number at the local viscosity, the matrix through its capacity; derivation in
    docs/linearized.md, Section 4b). Exact in each of :data:`REGENERATOR_SEGMENTS`
    segments at its mid temperature. Isothermal (``thermal_lag`` off, or an ideal
    matrix): ``alpha = 1``, ``beta = -V_r/T_r`` (its storage at the log-mean temperature).
    ``tr``: the log-mean of ``T_wh`` and ``T_wk`` (:func:`gas_state`).
    """
    if par[F_THERMAL_LAG] != 1.0 or omega <= 0.0:
        return 1.0 + 0j, complex(-par[VR] / tr, 0.0)
    return chain_segments(*regenerator_segments(par, p0, m_mean, omega, twh, twk))


@njit(cache=True, error_model="numpy")
def regenerator_segments(par, p0: float, m_mean: float, omega: float, twh: float,
                         twk: float) -> tuple:
    """``(decay, storage)`` of each segment of :func:`regenerator_transfer`, cold face to
    hot: the gas displaced through a segment's hot face is ``q_b = decay q_a - storage
    p'/p0``, ``q_a`` through its cold face. Without ``thermal_lag`` the isothermal gas:
    ``decay = 1``, ``storage`` its ``V/T`` (their sum ``V_r/T_r``, the log-mean's)."""
    n = REGENERATOR_SEGMENTS
    vol = par[VR] / n
    lagging = par[F_THERMAL_LAG] == 1.0 and omega > 0.0
    decays, storages = np.ones(n, dtype=np.complex128), np.zeros(n, dtype=np.complex128)
    mu_n = _viscosity(par[TRN], math.log(par[TRN]), par[MUKIND], par[MUA], par[MUB],
                      par[MUT0], par[MUS])
    for i in range(n):
        ta = twk + (twh - twk) * i / n
        tb = twk + (twh - twk) * (i + 1) / n
        tm = 0.5 * (ta + tb)
        ds = math.log(tb / ta) if tb != ta else 0.0
        per_kelvin = ds / (tb - ta) if tb != ta else 1.0 / tm
        if not lagging:
            storages[i] = vol * per_kelvin
            continue
        mu = _viscosity(tm, math.log(tm), par[MUKIND], par[MUA], par[MUB], par[MUT0],
                        par[MUS])
        ua = (_matrix_nu(m_mean * par[RER] * mu_n / mu, par[PR], par[POR], par[NUA],
                         par[NUB]) * par[KAR] / n * (tm / par[TRN]) ** par[KEXR] + 0j)
        if par[CMAT] > 0.0:
            ua = ua / (1.0 + ua * n / (1j * omega * par[CMAT]))
        g = lag_fraction(vol, tm, p0, ua, omega, par)
        f = 1.0 - (1.0 - 1.0 / par[GAMMA]) * g
        gds = g * ds
        decays[i] = np.exp(-gds)
        spread = (1.0 - decays[i]) / gds if abs(gds) > 1e-8 else 1.0 - 0.5 * gds
        storages[i] = vol * per_kelvin * f * spread
    return decays, storages


@njit(cache=True, error_model="numpy")
def chain_segments(decays, storages) -> tuple:
    """``(alpha, beta)`` of ``q_h = alpha q_k + beta p'/p0`` through the segments of
    :func:`regenerator_segments`, cold face to hot."""
    alpha, beta = 1.0 + 0j, 0j
    for i in range(decays.size):
        alpha, beta = decays[i] * alpha, decays[i] * beta - storages[i]
    return alpha, beta


@njit(cache=True, error_model="numpy")
def passage_friction(par, omega: float, y, pi, flows, decays, storages, p_mean: float,
                     twh: float, twk: float) -> tuple:
    """``(G, W_tr)``: the exchangers' friction ``p_e - p_c = -i w (G_p y_p + G_d y_d)`` with
    each passage at its own first-order flow and gas temperature (``passage_flows``,
    docs/linearized.md, section 4), and the mean power of its turbulent part (W).

    ``y`` the motions ``(y_p, y_d)``, ``pi`` the pressure ``p'/p0`` per unit motion,
    ``flows`` the reduced-volume displacements (m^3/K per unit motion) towards the expansion
    space at the four faces: expansion-heater, heater-regenerator, regenerator-cooler,
    cooler-compression. Heater and cooler carry the mean of their faces' flows at ``T_wh``,
    ``T_wk``; the regenerator segment by segment (:func:`regenerator_segments`) at its
    profile's temperature. A passage at ``T`` carrying ``u`` (reduced volume) moves the volume
    ``Q = i w T u`` and needs ``dp = i w z u``, ``z = Psi_lm w_l mu T + (8/3 pi) w Psi_tr w_t
    (p/T_s) T^2 |u|`` (Eq. 9 per passage with the describing function of Eq. 11; ``w_l``,
    ``w_t`` its weights, the gas state ``mu``, ``p/T_s`` at the passage's temperature with
    ``friction_state``, at the nominal one otherwise)."""
    state = par[F_FRICTION_STATE] == 1.0
    p_s = p_mean if state else par[PM]
    g = np.zeros(2, dtype=np.complex128)
    w_tr = 0.0
    passages = ((0.5 * (flows[0] + flows[1]), twh, par[TFH], par[FLH], par[FTH]),
                (0.5 * (flows[2] + flows[3]), twk, par[TFK], par[FLK], par[FTK]))
    for c, t, t_nominal, w_l, w_t in passages:
        dg, dw = _passage_term(par, omega, c, y, t, t if state else t_nominal, p_s, w_l, w_t)
        g += dg
        w_tr += dw
    n = decays.size
    q = flows[2].copy()
    for i in range(n):
        q_next = decays[i] * q - storages[i] * pi
        t = twk + (twh - twk) * (i + 0.5) / n
        t_s = t if state else par[TFK] + (par[TFH] - par[TFK]) * (i + 0.5) / n
        dg, dw = _passage_term(par, omega, 0.5 * (q + q_next), y, t, t_s, p_s, par[FLR] / n,
                               par[FTR] / n)
        g += dg
        w_tr += dw
        q = q_next
    return g, w_tr


@njit(cache=True, error_model="numpy")
def _passage_term(par, omega: float, c, y, t: float, t_s: float, p_s: float, w_l: float,
                  w_t: float) -> tuple:
    """``(z c, W_tr)`` of one passage or segment of :func:`passage_friction`."""
    u = abs(c[0] * y[0] + c[1] * y[1])
    mu = _viscosity(t_s, math.log(t_s), par[MUKIND], par[MUA], par[MUB], par[MUT0], par[MUS])
    z_tr = 0.0
    if par[F_PRESSURE_DROP] == 1.0:
        z_tr = 8.0 / (3.0 * math.pi) * omega * par[PSITR] * w_t * p_s / t_s * t * t * u
    z = par[PSILM] * w_l * mu * t + z_tr
    return z * c, 0.5 * z_tr * omega * omega * t * u * u


@njit(cache=True, error_model="numpy")
def spring_means(par, yp: float, yd: float, series: bool, order: int) -> tuple:
    """``(a_gs, a_b)``: the springs' cycle-mean pressure over their mid-stroke pressure
    (Eq. 16; 1 with the element ``gas_spring`` or ``bounce`` off, or without the volume)."""
    xi_gs = par[AR] * yd / par[VGS] if par[VGS] > 0 else 0.0
    xi_b = par[AP] * yp / par[VB] if par[VB] > 0 else 0.0
    a_gs = spring_a(xi_gs, par[NGS], series, order) if par[F_GAS_SPRING] == 1.0 else 1.0
    a_b = spring_a(xi_b, par[NB], series, order) if par[F_BOUNCE] == 1.0 else 1.0
    return a_gs, a_b


@njit(cache=True, error_model="numpy")
def shared_charge_pressure(par, p0: float, a_w: float, a_gs: float, a_b: float) -> float:
    """The working gas's mid-stroke pressure when it shares one charge with the gas spring
    and the bounce space (``charge_exchange``; ``p0``, its own fixed charge's, otherwise).

    Equal cycle means ``P = a_w p_w0 = a_gs p_gs0 = a_b p_b0`` (Eqs. 23-24) and the total
    charge ``M R = p0 S + p_gs0 S_gs + p_b0 S_b`` (``S = S_s0 + S_d`` the working gas's
    reduced volume at its temperatures, ``S_gs``, ``S_b`` the springs' at mid-stroke), the
    whole charged at ``p_m`` at the nominal state, give
    ``p_w0 = M R / (S + a_w (S_gs/a_gs + S_b/a_b))`` (docs/linearized.md, section 3)."""
    if par[F_CHARGE_EXCHANGE] != 1.0:
        return p0
    s_w = par[MR] / p0  # S of gas_state's p0 = M_w R / S
    total = par[MR] + par[PM] * (par[SGS] + par[SBS])
    return total / (s_w + a_w * (par[SGS] / a_gs + par[SBS] / a_b))


@njit(cache=True, error_model="numpy")
def face_flows(par, pi, te: float, tc: float, c_e: complex, c_c: complex, s_h: complex,
               s_k: complex) -> np.ndarray:
    """Reduced-volume displacements (m^3/K per unit ``y_p``, ``y_d``; rows: the faces
    expansion-heater, heater-regenerator, regenerator-cooler, cooler-compression) towards
    the expansion space, from the first-order mass balance of the gas each side holds:
    ``A_d y_d/T_e + c_e p'/p0`` into the expansion space, ``s_h p'/p0`` more through the
    heater; ``-(V_c'/T_c + c_c p'/p0)`` out of the compression space, ``s_k p'/p0`` less
    through the cooler (``c = V_0/(n T)`` a space's compliance, ``s`` an exchanger's
    reduced volume, :func:`exchanger_volumes`; ``pi`` the pressure ``p'/p0`` per unit
    motion)."""
    flows = np.empty((4, 2), dtype=np.complex128)
    flows[0, 0], flows[0, 1] = c_e * pi[0], par[AD] / te + c_e * pi[1]
    flows[3, 0] = -(par[AP] / tc + c_c * pi[0])
    flows[3, 1] = -(-(par[AD] - par[AR]) / tc + c_c * pi[1])
    flows[1] = flows[0] + s_h * pi
    flows[2] = flows[3] - s_k * pi
    return flows


@njit(cache=True, error_model="numpy")
def _working_gas(par, yph, ydh, yp, yd, theta, omega, twh, twk, series, order, out):
    """Working-gas pressure: mean state, the complex first derivatives ``P_p``, ``P_d``
    (complex with finite heat transfer in the exchangers or the working spaces' walls)
    and ``b_w``, ``a_w``; the mean heats through the working spaces' walls."""
    adiabatic = par[F_ADIABATIC] == 1.0
    gam = par[GAMMA] if adiabatic else 1.0
    te, tc, q_we, q_wc = twh, twk, 0.0, 0.0
    if adiabatic:
        te, tc, q_we, q_wc = adiabatic_mean_temperatures(par, yph, ydh, omega, twh, twk)
    p0, a, ss0, kp, kd, _, _, tr = gas_state(par, te, tc, twh, twk, gam)
    b_w, a_w = 1.0, 1.0
    if par[F_GAS] == 1.0:
        b_w, a_w = gas_b_a(a, gam, kp, kd, ss0, yp, yd, theta, par[AP], par[AR], series, order)
    p0 = shared_charge_pressure(par, p0, a_w, out[O.a_gs], out[O.a_b])
    n_e, n_c = space_indices(par, te, tc, p0, omega, gam)
    m_mean = mean_mass_flow(par, p0, out[O.Vdot_max], twh, twk)[1]
    s_h, s_k = exchanger_volumes(par, p0, m_mean, omega, twh, twk)
    passages = par[F_PASSAGE_FLOWS] == 1.0
    if passages:
        decays, storages = regenerator_segments(par, p0, m_mean, omega, twh, twk)
        alpha, beta = chain_segments(decays, storages)
    else:
        decays = storages = np.empty(0, dtype=np.complex128)
        alpha, beta = regenerator_transfer(par, p0, m_mean, omega, twh, twk, tr)
    # mass conservation: the hot side's gain M_h, the cold side's M_k and the regenerator's
    # q_h = alpha q_k + beta p'/p0 with q_k = -M_k, q_h = M_h, normalised by (1 + alpha)/2
    norm = 2.0 / (1.0 + alpha)
    dpdu = -p0 / (norm * (par[VE0] / (n_e * te) + s_h
                          + alpha * (par[VC0] / (n_c * tc) + s_k) - beta))
    kp_lag = norm * alpha * kp
    kd_lag = norm * (par[AD] / te - alpha * (par[AD] - par[AR]) / tc)
    out[O.T_e], out[O.T_c], out[O.T_r], out[O.p_w0] = te, tc, tr, p0
    out[O.Q_we], out[O.Q_wc] = q_we, q_wc
    pp, pd = dpdu * kp_lag, dpdu * kd_lag
    out[O.P_p], out[O.P_d], out[O.P_p_im], out[O.P_d_im] = pp.real, pd.real, pp.imag, pd.imag
    if passages:
        pi = np.array([b_w * pp / p0, b_w * pd / p0])
        flows = face_flows(par, pi, te, tc, par[VE0] / (n_e * te), par[VC0] / (n_c * tc),
                           s_h, s_k)
        g, out[O.W_dis_tr] = passage_friction(par, omega, np.array([yph, ydh]), pi, flows,
                                              decays, storages, p0 * a_w, twh, twk)
        out[O.G_fp], out[O.G_fp_im], out[O.G_fd], out[O.G_fd_im] = (
            g[0].real, g[0].imag, g[1].real, g[1].imag)
    out[O.dpdm_w] = -par[RGAS] * dpdu.real / p0  # pressure per unit mass added, R / S
    out[O.b_w], out[O.a_w] = b_w, a_w


@njit(cache=True, error_model="numpy")
def _springs(par, yp, yd, series, order, out):
    """Gas spring and bounce space: ``b`` (Eq. 15), ``a`` (Eq. 16) and the linear stiffness.

    Eqs. (23)-(24) hold because the mean pressures of gas spring, bounce space and
    working gas are equal (centering ports make them so). A volume whose pressure at
    mid-stroke is ``p_x0`` has the cycle mean ``a_x p_x0``, so equal means fix its charge:
    ``p_x0 = a_w p_w0 / a_x``, and its stiffness is ``n p_x0 A/V_x0`` (docs/linearized.md).
    Must run after :func:`_working_gas` (it reads ``a_w``, ``p_w0``, and the springs'
    ``a_gs``, ``a_b`` that :func:`evaluate` puts in ``out`` for both).
    """
    xi_gs = par[AR] * yd / par[VGS] if par[VGS] > 0 else 0.0
    xi_b = par[AP] * yp / par[VB] if par[VB] > 0 else 0.0
    on_gs, on_b = par[F_GAS_SPRING] == 1.0, par[F_BOUNCE] == 1.0
    out[O.b_gs] = spring_b(xi_gs, par[NGS], series, order) if on_gs else 1.0
    out[O.b_b] = spring_b(xi_b, par[NB], series, order) if on_b else 1.0
    p_mean = out[O.a_w] * out[O.p_w0]
    out[O.p_gs0], out[O.p_b0] = p_mean / out[O.a_gs], p_mean / out[O.a_b]
    out[O.G_gs] = par[NGS] * out[O.p_gs0] * par[AR] / par[VGS] if par[VGS] > 0 else 0.0
    out[O.B_b] = par[NB] * out[O.p_b0] * par[AP] / par[VB] if par[VB] > 0 else 0.0


@njit(cache=True, error_model="numpy")
def state_friction(par, p_mean: float, twh: float, tr: float, twk: float) -> tuple:
    """``(Psi_lm, Psi_tr)`` of Eq. (9) at the gas state: each passage's coefficients at its
    gas temperature (heater ``T_wh``, regenerator ``T_r``, cooler ``T_wk``) and the mean
    pressure, laminar ``~ mu(T)`` and turbulent ``~ rho = p/(R T)``, referred to the volume
    flow at ``T_ref = (T_wh + T_wk)/2`` (:func:`freepiston.physics.laws.referred_pressure_drop`);
    the file's (or the geometry's) values at the nominal state, which they scale. With
    ``friction_state`` off, those nominal values."""
    if par[F_FRICTION_STATE] != 1.0:
        return par[PSILM], par[PSITR]
    t_ref = 0.5 * (twh + twk)
    lam, tur = 0.0, 0.0
    for t, fl, ft in ((twh, par[FLH], par[FTH]), (tr, par[FLR], par[FTR]),
                      (twk, par[FLK], par[FTK])):
        mu = _viscosity(t, math.log(t), par[MUKIND], par[MUA], par[MUB], par[MUT0], par[MUS])
        lm, tb = _referred_pressure_drop(fl * mu, ft * p_mean / t, t, t_ref)
        lam += lm
        tur += tb
    return par[PSILM] * lam, par[PSITR] * tur


@njit(cache=True, error_model="numpy")
def _pressure_drop(par, omega, yph, ydh, twh, twk, out):
    """``b_wD = 8/(3 pi) V_max`` (Eq. 11), ``Psi_wl = Psi_lm + b_wD Psi_tr`` (Eq. 12,
    :func:`state_friction`) and the gas inertance ``I_w``; with the leak past the displacer
    body (conductance ``K/mu``) in parallel, the real and imaginary parts of
    ``Z/(1 + Z K/mu)``, ``Z = Psi_wl + i w I_w`` (docs/linearized.md, section 7). The
    friction's stiffness and damping on the motions (:func:`friction_matrices`), the
    exchangers' ``p_e - p_c = DP_p y_p + DP_d y_d`` (friction and inertia) and its
    amplitude ``dp_w``. Reads ``V_max``, the gas state and, with
    ``passage_flows``, the passages' friction (:func:`_working_gas`) from ``out``."""
    ap, ad, ar = par[AP], par[AD], par[AR]
    vmax = out[O.Vdot_max]
    b_wd = 8.0 / (3.0 * math.pi) * vmax if par[F_PRESSURE_DROP] == 1.0 else 0.0
    psi_lm, psi_tr = state_friction(par, out[O.p_w0] * out[O.a_w], twh, out[O.T_r], twk)
    out[O.Psi_lm], out[O.Psi_tr] = psi_lm, psi_tr
    psi = psi_lm + b_wd * psi_tr
    iw = par[IW] if par[F_GAS_INERTIA] == 1.0 else 0.0
    leak = 1.0 + 0j  # the share of the exchangers' flow the leak leaves them
    if par[F_BODY_SEAL] == 1.0 and par[QBS] > 0.0:  # the leak in parallel: Z / (1 + Z K/mu)
        leak = 1.0 / (1.0 + complex(psi, omega * iw) * par[QBS])
    e = 2.0 * ad - ar
    if par[F_PASSAGE_FLOWS] == 1.0:
        # the leak's share of the inertia's drop in phase with the flow acts as friction
        extra = -omega * iw * leak.imag
        g_p = leak * complex(out[O.G_fp], out[O.G_fp_im]) - 0.5 * extra * ap
        g_d = leak * complex(out[O.G_fd], out[O.G_fd_im]) + 0.5 * extra * e
        iw = leak.real * iw
    else:
        z = complex(psi, omega * iw) * leak
        psi, iw = z.real, (z.imag / omega if omega > 0.0 else iw)
        g_p, g_d = -0.5 * psi * ap + 0j, 0.5 * psi * e + 0j
    out[O.Vdot_max], out[O.b_wD], out[O.Psi_wl], out[O.I_w] = vmax, b_wd, psi, iw
    out[O.D_fldp] = 0.5 * psi * ap * (ad - 0.5 * ar)
    out[O.D_flp] = 0.25 * psi * ap * ((2.0 * ad - ar) - ap)
    out[O.D_fld] = 0.5 * psi * ((2.0 * ad - ar) - ap) * (ad - 0.5 * ar)
    friction_matrices(par, omega, g_p, g_d, out)
    # p_e - p_c = DP_p y_p + DP_d y_d: the friction and the inertia dp = I_w dV_w/dt
    dp_p = -1j * omega * g_p - 0.5 * omega * omega * iw * ap
    dp_d = -1j * omega * g_d + 0.5 * omega * omega * iw * e
    out[O.DP_p], out[O.DP_p_im], out[O.DP_d], out[O.DP_d_im] = (dp_p.real, dp_p.imag,
                                                                 dp_d.real, dp_d.imag)
    out[O.dp_w] = abs(dp_p * yph + dp_d * ydh)


@njit(cache=True, error_model="numpy")
def friction_matrices(par, omega: float, g_p: complex, g_d: complex, out) -> None:
    """Stiffness ``K_f`` and damping ``C_f`` (N/m, N s/m; ``F = -K_f y - C_f y'``) of the
    friction ``dp = p_e - p_c = -i w (G_p y_p + G_d y_d)``, which acts as ``p_c = p_w -
    dp/2`` on the piston and ``p_e = p_w + dp/2`` on the displacer: ``F_p = -A_p dp/2``,
    ``F_d = e dp/2``, ``e = 2 A_d - A_r``. One circuit flow (Eq. 10): ``G_p = -Psi A_p/2``,
    ``G_d = Psi e/2``, so ``C_f = Psi/4 [[A_p^2, -A_p e], [-A_p e, e^2]]``, ``K_f = 0``."""
    e = 2.0 * par[AD] - par[AR]
    for i, arm in enumerate((-0.5 * par[AP], 0.5 * e)):
        for j, g in enumerate((g_p, g_d)):
            out[O.Cf_pp + 2 * i + j] = arm * g.real
            out[O.Kf_pp + 2 * i + j] = -arm * omega * g.imag


@njit(cache=True)
def friction_of(out) -> tuple:
    """``(K_f, C_f)`` of :func:`friction_matrices`, as new 2 x 2 arrays."""
    k, c = np.empty((2, 2)), np.empty((2, 2))
    for i in range(2):
        for j in range(2):
            k[i, j], c[i, j] = out[O.Kf_pp + 2 * i + j], out[O.Cf_pp + 2 * i + j]
    return k, c


@njit(cache=True, error_model="numpy")
def _load(par, yp, omega, out):
    s_ld, d_ld, _ = load_coefficients(par, omega)
    b_s, b_d = 1.0, 1.0
    if par[F_LOAD] == 1.0 and par[LKIND] == 0.0:
        b_s = load_b_stiffness(yp, par[LNS])
        b_d = load_b_damping(omega * yp, par[LND])
    out[O.S_ld], out[O.D_ld] = s_ld, d_ld
    out[O.b_ldS], out[O.b_ldD] = b_s, b_d


@njit(cache=True, error_model="numpy")
def relative_stiffness_damping(par, out) -> tuple:
    """Stiffness ``K`` and damping ``C`` (N/m, N s/m) on the relative motions y.

    Forces: ``F = -K y - C y'`` from Eqs. (1)-(2) with the linearized pressures,
    pressure drop (Eqs. 13-14, :func:`friction_matrices`), hysteresis, load (Eq. 19) and
    mechanical parts.
    """
    ap, ar = par[AP], par[AR]
    bw = out[O.b_w]
    k, c = friction_of(out)
    k[0, 0] += (-ap * bw * out[O.P_p] + ap * out[O.b_b] * out[O.B_b]
                + out[O.b_ldS] * out[O.S_ld] + par[KPM])
    k[0, 1] += -ap * bw * out[O.P_d]
    k[1, 0] += -ar * bw * out[O.P_p]
    k[1, 1] += -ar * bw * out[O.P_d] + ar * out[O.b_gs] * out[O.G_gs] + par[KDM]
    c[0, 0] += par[DBH] + par[CPM]
    c[1, 1] += par[DGS] + par[CDM]
    if par[F_SEAL_DRAG] == 1.0:
        c[0, 0] += par[CSP]
        c[1, 1] += par[CSR]
    load_damping = out[O.b_ldD] * out[O.D_ld]
    return k, c, load_damping


@njit(cache=True, error_model="numpy")
def gas_inertia_matrix(par, out) -> np.ndarray:
    """``N`` (kg) of the gas inertia force ``-N y''`` on the relative motions.

    The circuit needs ``dp = I_w dV_w/dt`` (``physics.correlations.lumped_inertance``)
    with ``V_w = (A_p y_p' - e y_d')/2``, ``e = 2 A_d - A_r`` (Eq. 10); ``dp`` acts as the
    pressure drop does (``p_e = p_w + dp/2``, ``p_c = p_w - dp/2``), so
    ``N = (I_w/4) [[A_p^2, -A_p e], [-A_p e, e^2]]``. Zero with the element off.
    """
    n = np.zeros((2, 2))
    if par[F_GAS_INERTIA] == 1.0:
        ap, e, q = par[AP], 2.0 * par[AD] - par[AR], 0.25 * out[O.I_w]
        n[0, 0], n[0, 1], n[1, 0], n[1, 1] = q * ap * ap, -q * ap * e, -q * ap * e, q * e * e
    return n


@njit(cache=True, error_model="numpy")
def gas_hysteresis_damping(par, omega: float, out) -> np.ndarray:
    """Damping (N s/m) of the working-gas force's quadrature part: the pressure
    ``b_w (P_p y_p + P_d y_d)`` with complex ``P`` acts on the piston (``A_p``) and on the
    rod (``A_r``) as ``-K y - C y'`` with ``C_ij = -A_i b_w Im(P_j)/w``. Its loss is in
    the indicated work (Eqs. 39-40 with the complex pressure), not in ``W_dis``."""
    c = np.zeros((2, 2))
    if omega > 0.0:
        bw = out[O.b_w]
        for i, area in enumerate((par[AP], par[AR])):
            c[i, 0] = -area * bw * out[O.P_p_im] / omega
            c[i, 1] = -area * bw * out[O.P_d_im] / omega
    return c


@njit(cache=True, error_model="numpy")
def spring_wall_terms(par, omega: float, out) -> tuple:
    """``(dK, dC)`` (N/m, N s/m, diagonal: piston-bounce, displacer-gas spring) of the springs'
    wall heat transfer (docs/linearized.md, "Wall heat transfer"): the complex index
    ``n* = 1 + (gamma - 1)/(1 - i eps)``, ``eps = E w^(e - 1) (1 + i) / p_x0``, turns the
    stiffness ``A b n p A/V`` into ``A b Re(n*) p A/V`` and adds the damping
    ``A b Im(n*) p A/(V w)``. Zero with the element off or without the volumes' walls."""
    dk, dc = np.zeros((2, 2)), np.zeros((2, 2))
    if par[F_WALL_HEAT_TRANSFER] != 1.0 or not omega > 0.0:
        return dk, dc
    rows = ((par[EB], par[AP] * out[O.b_b] * out[O.B_b], par[NB], out[O.p_b0]),
            (par[EGS], par[AR] * out[O.b_gs] * out[O.G_gs], par[NGS], out[O.p_gs0]))
    for i in range(2):
        e, stiffness, n, p = rows[i]
        if e > 0.0:
            index = wall_index(par[GAMMA], e, p, omega)
            dk[i, i] = stiffness * (index.real / n - 1.0)
            dc[i, i] = stiffness * index.imag / (n * omega)
    return dk, dc


@njit(cache=True, error_model="numpy")
def seal_leakage_damping(par, omega: float, out) -> np.ndarray:
    """Damping (N s/m) of the seal leaks on the relative motions (docs/linearized.md,
    "Seal leakage"), first order in ``G/(w m)`` (the leak moves a small part of a volume's
    gas per cycle).

    Seal ``x`` (bounce space ``b``, gas spring ``gs``) carries ``m_x' = G_x (p_w - p_x)``;
    over a cycle ``m_x = G_x Delta_x/(i w)`` with the sealed ``Delta_x = sum_j a_xj y_j``
    (``a_b = (b_w P_p - b_b B_b, b_w P_d)``, ``a_gs = (b_w P_p, b_w P_d - b_gs G_gs)``). It lowers
    the working-gas pressure by ``kappa_w m_x`` and raises ``p_x`` by ``kappa_x m_x``, so the
    forces ``A_p (p_w - p_b)``, ``A_r (p_w - p_gs)`` get ``-C y'`` with
    ``C_ij = -A_i sum_x c_ix G_x a_xj / w^2``, ``c_ix = kappa_w + kappa_x [x acts on i]``."""
    c = np.zeros((2, 2))
    if par[F_SEAL_LEAKAGE] != 1.0 or omega <= 0.0:
        return c
    bw, kw = out[O.b_w], out[O.dpdm_w]
    pp, pd = bw * out[O.P_p], bw * out[O.P_d]
    a = np.array([[pp - out[O.b_b] * out[O.B_b], pd], [pp, pd - out[O.b_gs] * out[O.G_gs]]])
    g = np.array([par[GSB], par[GSGS]])
    kap = np.array([[kw + par[KAPB], kw], [kw, kw + par[KAPGS]]])  # [body i, seal x]
    for i, area in enumerate((par[AP], par[AR])):
        for j in range(2):
            for x in range(2):
                c[i, j] -= area * kap[i, x] * g[x] * a[x, j] / (omega * omega)
    return c


@njit(cache=True, error_model="numpy")
def _force_power(k, c, yph: complex, ydh: complex, omega: float) -> float:
    """Mean power (W) the force ``-K y - C y'`` takes from the motions,
    ``Re(sum_i ((K + i w C) y)_i conj(i w y_i))/2``: ``w^2/2 Re(y^H C y)`` for a damping,
    and the antisymmetric part of ``K`` (``K``, ``C`` need not be symmetric)."""
    y = (yph, ydh)
    p = 0.0
    for i in range(2):
        f = (k[i, 0] + 1j * omega * c[i, 0]) * y[0] + (k[i, 1] + 1j * omega * c[i, 1]) * y[1]
        p += 0.5 * (f * (1j * omega * y[i]).conjugate()).real
    return p


@njit(cache=True, error_model="numpy")
def _gap_heats(par, yph: complex, ydh: complex, omega: float, out):
    """Heat leaks of the displacer gap (docs/physics.md, "The displacer gap"), the means of
    ``C y_d^2`` (shuttle) and ``K p'^2`` (appendix gap) for the sinusoidal motion:
    ``C |y_d|^2/2`` and ``K w^2 |p_w|^2/2``, ``p_w = b_w (P_p y_p + P_d y_d)``."""
    on_shu, on_app = par[F_SHUTTLE] == 1.0, par[F_APPENDIX_GAP] == 1.0
    out[O.Q_shu] = 0.5 * par[CSHU] * abs(ydh) ** 2 if on_shu else 0.0
    pw = out[O.b_w] * (complex(out[O.P_p], out[O.P_p_im]) * yph
                       + complex(out[O.P_d], out[O.P_d_im]) * ydh)
    out[O.Q_app] = 0.5 * par[KAPP] * (omega * abs(pw)) ** 2 if on_app else 0.0


@njit(cache=True, error_model="numpy")
def _seal_throttling(par, yph: complex, ydh: complex, out) -> float:
    """Mean power (W) the seals dissipate, ``sum_x (K/mu)_x |Delta_x|^2 / 2``: the flow work
    ``m' dp / rho`` of the laminar gap flow (the reported seal loss; zero with the element
    off)."""
    if par[F_SEAL_LEAKAGE] != 1.0:
        return 0.0
    bw = out[O.b_w]
    pw = bw * (out[O.P_p] * yph + out[O.P_d] * ydh)
    d_b = pw - out[O.b_b] * out[O.B_b] * yph
    d_gs = pw - out[O.b_gs] * out[O.G_gs] * ydh
    return 0.5 * (par[QSB] * abs(d_b) ** 2 + par[QSGS] * abs(d_gs) ** 2)


@njit(cache=True, error_model="numpy")
def _matrices(par, omega, out):
    """``S' = (M + N T)^-1 K T``, ``D' = (M + N T)^-1 C T`` with ``y = T x`` (Appendix B,
    casing Eq. 4; ``N`` the gas inertia, :func:`gas_inertia_matrix`; ``M`` diagonal;
    ``C`` with the gas hysteresis, :func:`gas_hysteresis_damping`)."""
    k, c, dl = relative_stiffness_damping(par, out)
    c += gas_hysteresis_damping(par, omega, out)
    c += seal_leakage_damping(par, omega, out)
    dk, dc = spring_wall_terms(par, omega, out)
    k += dk
    c += dc
    c[0, 0] += dl
    mup, mud = par[MUP], par[MUD]
    t = np.array([[1.0 + mup, mud], [mup, 1.0 + mud]])
    mass = gas_inertia_matrix(par, out) @ t
    mass[0, 0] += par[MP]
    mass[1, 1] += par[MD]
    inv = np.linalg.inv(mass)
    s = inv @ (k @ t)
    d = inv @ (c @ t)
    for i in range(2):
        for j in range(2):
            out[O.Spp + 2 * i + j] = s[i, j]
            out[O.Dpp + 2 * i + j] = d[i, j]


@njit(cache=True, error_model="numpy")
def _powers(par, yph, ydh, omega, out):
    """Eqs. (39)-(42): mean powers of the linearized motions (W)."""
    bw = out[O.b_w]
    ph = bw * (complex(out[O.P_p], out[O.P_p_im]) * yph + complex(out[O.P_d], out[O.P_d_im]) * ydh)
    ve = par[AD] * ydh
    vc = par[AP] * yph - (par[AD] - par[AR]) * ydh
    out[O.W_e] = 0.5 * omega * (ph * ve.conjugate()).imag
    out[O.W_c] = -0.5 * omega * (ph * vc.conjugate()).imag
    _, c, dl = relative_stiffness_damping(par, out)
    w2 = 0.5 * omega * omega
    out[O.W_u] = w2 * dl * abs(yph) ** 2
    out[O.W_el] = out[O.W_u] * load_coefficients(par, omega)[2]
    on = par[F_SEAL_DRAG] == 1.0
    out[O.W_drag] = w2 * (par[CSP] * abs(yph) ** 2 + par[CSR] * abs(ydh) ** 2) if on else 0.0
    out[O.W_seal] = _seal_throttling(par, yph, ydh, out)
    leak = _force_power(NO_STIFFNESS, seal_leakage_damping(par, omega, out), yph, ydh, omega)
    dc = spring_wall_terms(par, omega, out)[1]
    out[O.W_hb], out[O.W_hgs] = w2 * dc[0, 0] * abs(yph) ** 2, w2 * dc[1, 1] * abs(ydh) ** 2
    k_f, c_f = friction_of(out)
    out[O.W_flow] = _force_power(k_f, c_f, yph, ydh, omega)
    out[O.W_dis] = _force_power(k_f, c, yph, ydh, omega) + leak + out[O.W_hb] + out[O.W_hgs]
    if par[F_PASSAGE_FLOWS] != 1.0:  # the passages' own, from _working_gas otherwise
        on = par[F_PRESSURE_DROP] == 1.0  # b_wD Psi_tr V_max^2 / 2, b_wD = 8/(3 pi) V_max
        out[O.W_dis_tr] = _turbulent_dissipation(out[O.Psi_tr], out[O.Vdot_max]) if on else 0.0


@njit(cache=True, error_model="numpy")
def _heat(par, omega, twh, twk, out):
    """Eqs. (43)-(44): heater and cooler heat, regenerator loss, exchanger conductances.

    ``m_max = p0 V_max/(R T_ref)``, ``T_ref = (T_wh + T_wk)/2``; film coefficients at the
    cycle-mean mass flow ``2 m_max/pi``; ``Q_rg = c_p m_max (T_wh - T_wk)/pi``;
    regenerator ``eps = NTU/(1+NTU)`` with the matrix-capacity correction
    ``1 - 1/(9 C_r^1.93)``; exchanger ``G = C (1 - exp(-UA/C))`` or ``UA`` if the wall is held.
    With ``conduction``, the matrix's ``G_m (T_wh - T_wk)`` joins the regenerator loss (the
    nodal matrix's end faces touch the gas only) and the walls' ``G (T_h - T_k)`` bypasses
    the gas (``Q_cond``).
    """
    cp = par[CP]
    mmax, mmean = mean_mass_flow(par, out[O.p_w0], out[O.Vdot_max], twh, twk)
    out[O.m_dot_max] = mmax
    q_rg = cp * mmax * (twh - twk) / math.pi
    eps_rg = 1.0
    ua_h, ua_r, ua_k = exchanger_ua(par, mmean)
    if par[F_HEAT_TRANSFER] == 1.0 and mmax > 0.0:
        ntu = ua_r / (cp * mmean)
        cr = par[CMAT] * omega / (2.0 * cp * mmax)
        eps_rg = ntu / (1.0 + ntu) * max(0.0, 1.0 - 1.0 / (9.0 * cr**1.93))
    walls = par[F_EXCHANGER_WALLS] == 1.0
    g_h, eps_h = _conductance(_with_wall(ua_h, par[GWH], walls), par[CH])
    g_k, eps_k = _conductance(_with_wall(ua_k, par[GWK], walls), par[CK])
    conduction = par[F_CONDUCTION] == 1.0
    # the matrix conducts between its ends, which the gas holds: the exchangers carry it
    matrix = par[GCONDM] * (twh - twk) if conduction else 0.0
    loss = q_rg * (1.0 - eps_rg) + _body_seal_heat(par, out) + matrix
    out[O.Q_rg], out[O.eps_rg] = q_rg, eps_rg
    out[O.UA_h], out[O.UA_k], out[O.G_h], out[O.G_k] = ua_h, ua_k, g_h, g_k
    out[O.eps_h], out[O.eps_k] = eps_h, eps_k
    out[O.Q_h] = out[O.W_e] + loss
    out[O.Q_k] = out[O.W_c] + loss
    on = walls and par[F_HEAT_TRANSFER] == 1.0
    q_heater, q_cooler = exchanger_heats(out)
    out[O.T_wall_h] = par[THS] - (q_heater / par[GWH] if on and par[GWH] > 0.0 else 0.0)
    out[O.T_wall_k] = par[TKS] + (q_cooler / par[GWK] if on and par[GWK] > 0.0 else 0.0)
    # the walls' static conduction, source to sink past the gas (the exchangers do not see it)
    out[O.Q_cond] = par[GCOND] * (par[THS] - par[TKS]) if conduction else 0.0


@njit(cache=True)
def exchanger_heats(out) -> tuple:
    """``(Q_h - Q_we, Q_k - Q_wc)``: the heat the heater gives and the cooler takes, the hot
    and cold sides' heats (Eqs. 43-44) less what the working spaces' walls carry."""
    return out[O.Q_h] - out[O.Q_we], out[O.Q_k] - out[O.Q_wc]


@njit(cache=True, error_model="numpy")
def _with_wall(ua: float, g_wall: float, on: bool) -> float:
    """The gas-side film ``UA`` in series with the source-to-wall conductance (0: none)."""
    return _series_conductance(ua, g_wall) if on else ua


@njit(cache=True, error_model="numpy")
def _body_seal_heat(par, out) -> float:
    """Mean enthalpy (W) the leak past the displacer body carries from the expansion to the
    compression space, ``c_p (T_e - T_c) rho (K/mu) |dp| / pi``: the laminar flow of the
    exchangers' pressure drop ``dp_w`` (friction and inertia, :func:`_pressure_drop`, the
    leak in parallel), at the mean density ``rho`` of the two spaces, carries ``c_p T_e``
    while positive and ``c_p T_c`` while negative, and the mean of a sinusoid's positive
    half is its amplitude over pi (docs/linearized.md, section 7). Zero with the element
    off; stored in ``out``."""
    q = 0.0
    if par[F_BODY_SEAL] == 1.0 and par[QBS] > 0.0:
        te, tc = out[O.T_e], out[O.T_c]
        dp = out[O.dp_w]
        rho = 0.5 * out[O.p_w0] / par[RGAS] * (1.0 / te + 1.0 / tc)
        q = par[CP] * (te - tc) * rho * par[QBS] * dp / math.pi
    out[O.Q_bs] = q
    return q


@njit(cache=True, error_model="numpy")
def _conductance(ua: float, capacity_rate: float) -> tuple:
    """Heat conductance: ``G = eps C``, ``eps = 1 - exp(-UA/C)``; ``G = UA`` if C = 0."""
    if capacity_rate <= 0.0:
        return ua, math.nan
    eps = 1.0 - math.exp(-ua / capacity_rate)
    return eps * capacity_rate, eps


# --- residuals of the solver (one compiled call per evaluation) -----------------------
@njit(cache=True, error_model="numpy")
def rows(out, s: complex, r: float, phi: float, w_ref: float, res) -> None:
    """Piston and displacer rows of Eqs. (23)-(24) at ``s`` for ``(e^{-i phi}, r)``,
    divided by ``w_ref^2``, into ``res[0:4]``."""
    xp = complex(math.cos(phi), -math.sin(phi))
    s2 = s * s
    ep = (s2 + s * out[O.Dpp] + out[O.Spp]) * xp + (s * out[O.Dpd] + out[O.Spd]) * r
    ed = (s * out[O.Ddp] + out[O.Sdp]) * xp + (s2 + s * out[O.Ddd] + out[O.Sdd]) * r
    k = 1.0 / (w_ref * w_ref)
    res[0], res[1], res[2], res[3] = ep.real * k, ep.imag * k, ed.real * k, ed.imag * k


@njit(cache=True, error_model="numpy")
def heat_balance(par, out, twh: float, twk: float) -> tuple:
    """Eqs. (43)-(44) as temperature residuals scaled by the source temperatures (the
    exchangers' heats: :func:`exchanger_heats`)."""
    th, tk = par[THS], par[TKS]
    q_h, q_k = exchanger_heats(out)
    return (th - twh - q_h / out[O.G_h]) / th, (twk - tk - q_k / out[O.G_k]) / tk


@njit(cache=True, error_model="numpy")
def gas_temperatures(u, par, heat):
    """``T_wh, T_wk``: unknowns ``u[4], u[5]`` (scaled by the sources) with finite heat
    transfer, else the source temperatures."""
    if heat:
        return u[4] * par[THS], u[5] * par[TKS]
    return par[THS], par[TKS]


@njit(cache=True, error_model="numpy")
def steady_residual(u, par, x_ref, w_ref, out):
    """Unknowns ``[ln(X_p/X_ref), r, phi, w/w_ref, (T_wh/T_h, T_wk/T_k)]``."""
    heat = par[F_HEAT_TRANSFER] == 1.0
    omega = u[3] * w_ref
    twh, twk = gas_temperatures(u, par, heat)
    evaluate(par, x_ref * math.exp(u[0]), u[1], u[2], omega, twh, twk, out)
    res = np.empty(u.size)
    rows(out, complex(0.0, omega), u[1], u[2], w_ref, res)
    if heat:
        res[4], res[5] = heat_balance(par, out, twh, twk)
    return res


@njit(cache=True, error_model="numpy")
def scan_residual(u, par, xp, w_ref, out):
    """At fixed ``X_p``: unknowns ``[r, phi, w/w_ref, growth/w_ref, (T_wh/T_h, T_wk/T_k)]``."""
    heat = par[F_HEAT_TRANSFER] == 1.0
    omega = u[2] * w_ref
    twh, twk = gas_temperatures(u, par, heat)
    evaluate(par, xp, u[0], u[1], omega, twh, twk, out)
    res = np.empty(u.size)
    rows(out, complex(u[3] * w_ref, omega), u[0], u[1], w_ref, res)
    if heat:
        res[4], res[5] = heat_balance(par, out, twh, twk)
    return res


@njit(cache=True)
def dominant_mode(out, w_ref: float) -> tuple:
    """Dominant oscillatory eigenvalue of the frozen Eqs. (23)-(24) (largest real part
    with Im > 0) and its eigenvector ratio ``x_d/x_p``."""
    a = np.zeros((4, 4), dtype=np.complex128)
    a[0, 2] = a[1, 3] = 1.0
    for i in range(2):
        for j in range(2):
            a[2 + i, j] = -out[O.Spp + 2 * i + j]
            a[2 + i, 2 + j] = -out[O.Dpp + 2 * i + j]
    vals, vecs = np.linalg.eig(a)
    pick, best = -1, -np.inf
    for i in range(4):
        if vals[i].imag > 1e-9 * w_ref and vals[i].real > best:
            pick, best = i, vals[i].real
    if pick < 0:
        for i in range(4):
            if vals[i].real > best:
                pick, best = i, vals[i].real
    v0, v1 = vecs[0, pick], vecs[1, pick]
    ratio = v1 / v0 if v0 != 0 else complex(np.inf, 0.0)
    return vals[pick], ratio


@njit(cache=True, error_model="numpy")
def track_mode(out, lam0: complex) -> tuple:
    """The eigenvalue of the frozen Eqs. (23)-(24) nearest ``lam0`` (Newton on the
    characteristic quartic, continued from a neighbouring state) and ``x_d/x_p`` from
    the displacer row; ``converged`` False if Newton did not settle."""
    spp, spd, sdp, sdd = out[O.Spp], out[O.Spd], out[O.Sdp], out[O.Sdd]
    dpp, dpd, ddp, ddd = out[O.Dpp], out[O.Dpd], out[O.Ddp], out[O.Ddd]
    al = dpp + ddd
    be = spp + sdd + dpp * ddd - dpd * ddp
    ga = dpp * sdd + ddd * spp - dpd * sdp - ddp * spd
    de = spp * sdd - spd * sdp
    s = lam0
    converged = False
    for _ in range(30):
        f = (((s + al) * s + be) * s + ga) * s + de
        df = ((4.0 * s + 3.0 * al) * s + 2.0 * be) * s + ga
        ds = f / df
        s -= ds
        if abs(ds) < 1e-13 * abs(s):
            converged = True
            break
    ratio = -(s * ddp + sdp) / ((s + ddd) * s + sdd)
    return s, ratio, converged

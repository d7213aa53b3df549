"""Solving the equivalently linearized machine (seed 000).

* :func:`steady` -- performance prediction: ``X_p, r, w, phi`` (+ ``T_wh, T_wk``) from
  Eqs. (28)-(31) with (43)-(44), then the powers. Starts from the linear (zero
  amplitude) mode, continues in amplitude with the growth rate as unknown, and
  reports ``stall`` or ``collision`` (with the growth rate) when there is no
  steady state inside the stroke limits.
* :func:`critical` -- the single critical value of a parameter of the linear machine.
* :func:`design` -- load (and one more parameter) for a given power and frequency.
* :func:`sweep` -- one parameter over many values, warm-started along the branch.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from scipy.optimize import brentq, root

from ..engine.fields import field_value
from ..engine.model import Engine
from ..errors import EngineInputError, SolverError
from .elements import Elements, parse_elements
from .kernel import O, exchanger_heats, scan_residual, steady_residual, track_mode
from .parameters import THS, TKS
from .results import CriticalResult, DesignResult, LinearizedResult, SweepResult
from .system import Machine, characteristic

TOL = 1e-11  # hybr xtol
ACCEPT = 1e-8  # largest residual accepted as a solution
SCAN = np.geomspace(1e-4, 1.0, 13)  # piston amplitudes scanned, as fractions of its limit
QUICK = np.geomspace(1e-3, 1.0, 10)  # the same, for the quick bracketing pass
COEFFICIENT_KEYS = ("b_w", "a_w", "b_gs", "a_gs", "b_b", "a_b", "b_wD", "b_ldS", "b_ldD",
                    "P_p", "P_d", "p_w0", "p_gs0", "p_b0", "Psi_wl", "S_ld", "D_ld", "eps_rg",
                    "eps_h", "eps_k", "G_h", "G_k", "W_dis_tr", "Vdot_max", "W_flow")


def machine(engine: Engine, elements: Elements | str | None = None, method: str = "quadrature",
            order: int = 7) -> Machine:
    """The linearized machine of an engine with the chosen elements and coefficient method."""
    return Machine(engine, parse_elements(elements), method, order)


# --- residuals ------------------------------------------------------------------------
def _temperatures(m: Machine, u: np.ndarray, start: int) -> tuple[float, float]:
    if m.heat:
        return u[start] * m.t_hot, u[start + 1] * m.t_cold
    return m.t_hot, m.t_cold


def _steady_residual(u: np.ndarray, m: Machine) -> np.ndarray:
    """Unknowns ``[ln(X_p/X_ref), r, phi, w/w_ref, (T_wh/T_h, T_wk/T_k)]``."""
    return steady_residual(u, m.par, m.x_ref, m.w_ref, m.out)


def _scan_residual(u: np.ndarray, m: Machine, xp: float) -> np.ndarray:
    """At fixed ``X_p``: unknowns ``[r, phi, w/w_ref, growth/w_ref, (T_wh, T_wk)]``."""
    return scan_residual(u, m.par, xp, m.w_ref, m.out)


def _solve(fun, u0: np.ndarray, args: tuple, settle: bool = False) -> tuple[np.ndarray, float]:
    """hybr from ``u0``; returns the root and its largest residual (inf on failure)."""
    try:
        sol = root(fun, u0, args=args, method="hybr", options={"xtol": TOL})
    except (ValueError, ArithmeticError, np.linalg.LinAlgError):
        return u0, math.inf
    if settle:
        fun(sol.x, *args)  # leave the machine at the returned point
    err = float(np.max(np.abs(sol.fun))) if np.all(np.isfinite(sol.fun)) else math.inf
    return sol.x, err


def _heat_guess(m: Machine) -> list[float]:
    return [1.0, 1.0] if m.heat else []


# --- performance prediction -----------------------------------------------------------
def steady(engine: Engine, elements: Elements | str | None = None, method: str = "quadrature",
           order: int = 7) -> LinearizedResult:
    """Periodic steady state of the engine and its load (Eqs. 28-31, 43-44; powers 39-42)."""
    return solve_machine(machine(engine, elements, method, order))


def solve_machine(m: Machine, guess: np.ndarray | None = None) -> LinearizedResult:
    """Steady state of a prepared :class:`Machine`, optionally warm-started at ``guess``.

    A warm start is used only while the machine at rest is unstable (else: ``stall``,
    as from a cold start)."""
    if guess is not None and m.linear_mode()[0].real > 0.0:
        u, err = _solve(_steady_residual, guess, (m,))
        if err < ACCEPT and math.exp(u[0]) > 1e-6 and u[1] > 0:
            return _steady_result(m, u, err)
    return _scan(m)


def _scan(m: Machine) -> LinearizedResult:
    """Continue in amplitude from the linear mode; bracket the zero of the growth rate.

    A quick pass (frozen eigenvalues, one fixed-point step per amplitude) brackets the
    steady amplitude; if the steady solve from it fails, or no bracket is found, the
    careful pass solves the growth rate at every amplitude.
    """
    lam, r, phi = m.linear_mode()
    if lam.real <= 0.0:
        return _rest_result(m, lam, r, phi)
    kind, guess = _quick_bracket(m, lam, r, phi)
    if kind == "bracket":
        u, err = _solve(_steady_residual, guess, (m,))
        if err < ACCEPT and abs(u[0] - guess[0]) < 1.0:
            return _steady_result(m, u, err)
    start = (SCAN[0] * m.x_ref,
             np.array([r, phi, lam.imag / m.w_ref, lam.real / m.w_ref, *_heat_guess(m)]))
    if kind == "limit":  # growing all the way: locate the limit from the last quick point
        x_last, u_last, x_hit = guess
        u, err = _solve(_scan_residual, u_last, (m, x_last), settle=True)
        if err < ACCEPT and u[3] > 0.0 and m.amplitude_fraction()[0] < 1.0:
            res = _collision(m, (x_last, u), (x_hit, u), "", strict=True)
            if res is not None:
                return res
            start = (x_last, u)
    return _careful_scan(m, *start)


def _quick_bracket(m: Machine, lam: complex, r: float, phi: float) -> tuple[str, object]:
    """Frozen eigenvalues along ``QUICK`` amplitudes: ``("bracket", steady guess)``,
    ``("limit", (X_p, scan unknowns))`` at the last amplitude inside the limits when the
    oscillation grows up to them, or ``("none", None)``."""
    omega, twh, twk = lam.imag, m.t_hot, m.t_cold
    prev = None
    for fraction in QUICK:
        xp = fraction * m.x_ref
        for _ in range(2):
            m.evaluate(xp, r, phi, omega, twh, twk)
            if m.heat:
                q_h, q_k = exchanger_heats(m.out)
                twh = m.t_hot - q_h / m.out[O.G_h]
                twk = m.t_cold + q_k / m.out[O.G_k]
                if not m.t_cold <= twk < twh <= m.t_hot:
                    # the fixed point diverges where a wall's heat outweighs a weak
                    # exchanger's (gain H/G > 1): the careful pass solves them with the motion
                    return "none", None
                m.evaluate(xp, r, phi, omega, twh, twk)
            lam, ratio, ok = track_mode(m.out, lam)
            if not ok:
                lam, ratio = m.dominant()
            r, phi, omega = abs(ratio), math.atan2(ratio.imag, ratio.real), lam.imag
        if not (math.isfinite(lam.real) and r > 0):
            return "none", None
        state = np.array([math.log(fraction), r, phi, omega / m.w_ref,
                          twh / m.t_hot, twk / m.t_cold, lam.real])
        if lam.real <= 0.0:
            if prev is None:
                return "none", None
            t = prev[-1] / (prev[-1] - state[-1])
            mid = (1 - t) * prev + t * state
            return "bracket", (mid[:6] if m.heat else mid[:4])
        if m.amplitude_fraction()[0] >= 1.0:
            if prev is None:
                return "none", None
            u = [prev[1], prev[2], prev[3], prev[-1] / m.w_ref, *prev[4:6]]
            return "limit", (math.exp(prev[0]) * m.x_ref, np.array(u[:6] if m.heat else u[:4]),
                             xp)
        prev = state
    return "none", None


def _careful_scan(m: Machine, xp: float, u: np.ndarray) -> LinearizedResult:
    """Growth rate solved at each amplitude from ``xp`` up; steps shrink on failure and
    near a limit."""
    prev, over = None, 0.0
    while xp < 30.0 * m.x_ref:
        for _ in range(8):
            u_new, err = _solve(_scan_residual, u, (m, xp), settle=True)
            if err < ACCEPT or prev is None:
                break
            xp = prev[0] * math.sqrt(xp / prev[0])  # halve the step in log
        if err > ACCEPT:
            return _failed(m, f"amplitude continuation failed at X_p = {xp:.3g} m")
        over, body = m.amplitude_fraction()
        if u_new[3] <= 0.0:
            return _bracketed(m, prev, (xp, u_new))
        if over >= 1.0:
            return _collision(m, prev, (xp, u_new), body)
        prev, u = (xp, u_new), u_new
        xp *= 3.0 if over < 0.3 else min(1.5, max(1.02, 1.1 / over))
    return _failed(m, "no steady state and no collision found up to 30 x the stroke limit")


def _bracketed(m: Machine, lo, hi) -> LinearizedResult:
    """Steady solve from the interpolated bracket ``growth(lo) > 0 >= growth(hi)``."""
    x1, u1 = hi
    if lo is None:
        guess = np.array([0.0, *u1[:3], *u1[4:]])
        guess[0] = math.log(x1 / m.x_ref)
    else:
        x0, u0 = lo
        t = u0[3] / (u0[3] - u1[3])
        lx = (1 - t) * math.log(x0) + t * math.log(x1)
        mid = (1 - t) * u0 + t * u1
        guess = np.array([lx - math.log(m.x_ref), *mid[:3], *mid[4:]])
    u, err = _solve(_steady_residual, guess, (m,))
    if err > ACCEPT:
        return _failed(m, "steady solve failed inside a bracket of the growth rate")
    return _steady_result(m, u, err)


def _unpack_steady(m: Machine, u: np.ndarray) -> tuple:
    twh, twk = _temperatures(m, u, 4)
    return m.x_ref * math.exp(u[0]), u[1], u[2], u[3] * m.w_ref, twh, twk


def _steady_result(m: Machine, u: np.ndarray, err: float) -> LinearizedResult:
    state = _unpack_steady(m, u)
    m.evaluate(*state)
    over, body = m.amplitude_fraction()
    if over > 1.0:
        res = _build(m, "collision", f"steady {body} amplitude exceeds its stroke limit "
                     f"({over:.3g} x)", state, 0.0, err)
        res.collision_body = body
    else:
        res = _build(m, "ok", "periodic steady state", state, 0.0, err)
    res.warm_start = u  # for a sweep
    return res


def _collision(m: Machine, lo, hi, body: str, strict: bool = False) -> LinearizedResult | None:
    """The oscillation still grows where a body reaches its stroke limit.

    The limit amplitude is found by Brent's method on ``ln(amplitude / limit)`` between
    the last scan point inside the limits and the first one outside. ``strict``: return
    None instead of the outside point when that search fails or the growth rate is not
    positive at the limit.
    """
    x1, u1 = hi
    if lo is not None:
        warm = {"u": lo[1]}

        def excess(log_x: float) -> float:
            u, err = _solve(_scan_residual, warm["u"], (m, math.exp(log_x)), settle=True)
            if err > ACCEPT:
                raise SolverError("not_converged", "growth rate not solved near the limit")
            warm["u"] = u
            return math.log(m.amplitude_fraction()[0])

        try:
            log_x = brentq(excess, math.log(lo[0]), math.log(x1), xtol=1e-9)
            x1, u1 = math.exp(log_x), warm["u"]
        except (SolverError, ValueError):
            if strict:
                return None
    if strict and not u1[3] > 0.0:
        return None
    state = (x1, u1[0], u1[1], u1[2] * m.w_ref, *_temperatures(m, u1, 4))
    m.evaluate(*state)
    body = m.amplitude_fraction()[1]
    growth = u1[3] * m.w_ref
    res = _build(m, "collision", f"oscillation grows (rate {growth:.4g} 1/s) until the {body} "
                 "reaches its stroke limit", state, growth, 0.0)
    res.collision_body = body
    return res


def _rest_result(m: Machine, lam: complex, r: float, phi: float) -> LinearizedResult:
    state = (1e-9 * m.x_ref, r, phi, lam.imag, m.t_hot, m.t_cold)
    m.evaluate(*state)
    res = _build(m, "stall", f"oscillation decays (rate {lam.real:.4g} 1/s)", state,
                 lam.real, 0.0)
    _zero_motion(res)
    return res


def _zero_motion(res: LinearizedResult) -> None:
    for name in ("piston_amplitude_abs", "piston_amplitude", "displacer_amplitude",
                 "power_expansion", "power_compression", "power_useful", "power_electric",
                 "power_dissipated", "heat_in", "heat_out", "regenerator_heat",
                 "power_seal_leakage", "power_seal_drag", "heat_shuttle",
                 "heat_appendix_gap", "heat_body_seal", "heat_wall_expansion",
                 "heat_wall_compression", "power_hysteresis_gas_spring",
                 "power_hysteresis_bounce"):
        setattr(res, name, 0.0)


def _failed(m: Machine, message: str) -> LinearizedResult:
    return LinearizedResult("not_converged", message, m.elements.label(), m.method,
                            order=m.order if m.method == "series" else None)


def _build(m: Machine, status: str, message: str, state: tuple, growth: float,
           err: float) -> LinearizedResult:
    """Result from the kernel output at ``state`` (the kernel must hold that state)."""
    o = m.out
    xp, r, phi, omega, twh, twk = state
    sp, dp = m.matrices()
    leaks = o[O.Q_cond] + o[O.Q_shu] + o[O.Q_app]  # past the gas, source to sink
    return LinearizedResult(
        status, message, m.elements.label(), m.method,
        piston_amplitude_abs=xp, amplitude_ratio_abs=r, phase_abs=phi, omega=omega,
        piston_amplitude=o[O.Yp], displacer_amplitude=o[O.Yd], phase=o[O.theta],
        T_wh=twh, T_wk=twk, T_e=o[O.T_e], T_c=o[O.T_c],
        power_expansion=o[O.W_e], power_compression=o[O.W_c], power_useful=o[O.W_u],
        power_electric=o[O.W_el], power_dissipated=o[O.W_dis], heat_in=o[O.Q_h] + leaks,
        heat_out=o[O.Q_k] + leaks, heat_conduction=o[O.Q_cond],
        heat_shuttle=o[O.Q_shu], heat_appendix_gap=o[O.Q_app], heat_body_seal=o[O.Q_bs],
        T_wall_h=o[O.T_wall_h], T_wall_k=o[O.T_wall_k], T_source_h=m.par[THS],
        T_source_k=m.par[TKS],
        power_seal_leakage=o[O.W_seal], power_seal_drag=o[O.W_drag],
        power_hysteresis_gas_spring=o[O.W_hgs], power_hysteresis_bounce=o[O.W_hb],
        heat_wall_expansion=o[O.Q_we], heat_wall_compression=o[O.Q_wc],
        regenerator_heat=o[O.Q_rg], growth_rate=growth,
        hurwitz=characteristic(sp, dp), eigenvalues=list(m.eigen()[0]),
        coefficients={k: float(o[getattr(O, k)]) for k in COEFFICIENT_KEYS}, residual=err,
        order=m.order if m.method == "series" else None,
    )


# --- equations of the seed, as a check ------------------------------------------------
def seed_equations(m: Machine, result: LinearizedResult) -> dict[str, float]:
    """Relative residuals of Eqs. (28)-(32) and (43)-(44) at a steady state.

    With ``A + iB = S'dd - w^2 + i w D'dd`` and ``C + iD = -(S'dp + i w D'dp)``:
    (30) ``r = |C+iD|/|A+iB|``, (31) ``phi = arg((C+iD)/(A+iB))``; (32) the piston
    row, ``|S'pp - w^2 + i w D'pp| = r |S'pd + i w D'pd|`` with the matching phase.
    """
    r, phi, w = result.amplitude_ratio_abs, result.phase_abs, result.omega
    m.evaluate(result.piston_amplitude_abs, r, phi, w, result.T_wh, result.T_wk)
    sp, dp = m.matrices()
    al, be, ga, de = characteristic(sp, dp)
    a, b = sp[1, 1] - w * w, w * dp[1, 1]
    c, d = -sp[1, 0], -w * dp[1, 0]
    row_p = complex(sp[0, 0] - w * w, w * dp[0, 0]) * complex(math.cos(phi), -math.sin(phi)) \
        + complex(sp[0, 1], w * dp[0, 1]) * r
    out = {
        "eq28": (be - ga / al - de * al / ga) / be,
        "eq29": (w * w - ga / al) / (w * w),
        "eq30": r - math.sqrt((c * c + d * d) / (a * a + b * b)),
        "eq31": math.remainder(phi - math.atan2(a * d - b * c, a * c + b * d), 2 * math.pi),
        "eq32": abs(row_p) / (w * w),
    }
    if m.heat:
        rh, rk = m.heat_balance(result.T_wh, result.T_wk)
        out["eq43"], out["eq44"] = rh, rk
    return out


# --- critical value of the linear machine ---------------------------------------------
def critical(engine: Engine, param: str, elements: Elements | str | None = "none",
             bracket: tuple[float, float] | None = None, step: float = 1.02) -> CriticalResult:
    """Value of ``param`` where the zero-amplitude machine has a pure imaginary pair.

    ``elements="none"`` is the seed's linear case; other elements give the Hopf point
    of the equivalently linearized machine (all a, b -> 1 at vanishing stroke).
    """
    m = machine(engine, elements)
    start = _nonzero_value(engine, param)

    def growth(value: float) -> float:
        m.set_param(param, value)
        return m.linear_mode()[0].real

    lo, hi = bracket if bracket else _bracket(growth, start)
    if bracket:
        g_lo, g_hi = growth(lo), growth(hi)
        if not (math.isfinite(g_lo) and math.isfinite(g_hi)) or g_lo * g_hi > 0.0:
            raise SolverError("no_sign_change", f"the linearized growth rate at rest does not "
                              f"change sign over {param} = {lo:g}..{hi:g} ({g_lo:.4g}, "
                              f"{g_hi:.4g} 1/s)")
    value = brentq(growth, lo, hi, xtol=1e-14 * abs(start or 1.0), rtol=1e-13)
    m.set_param(param, value)
    lam, r, phi = m.linear_mode()
    sides = []
    for v in (value / step, value * step):
        m.set_param(param, v)
        m.linear_mode()
        sides.append((v, sorted(m.eigen()[0], key=lambda z: -z.real)))
    return CriticalResult(param, value, lam.imag, r, phi, m.elements.label(), *sides)


def _nonzero_value(engine: Engine, path: str) -> float:
    value = field_value(engine, path)
    if value == 0.0:
        raise EngineInputError(path, value, "a nonzero starting value (the search is relative)")
    return value


def _bracket(fun, start: float, factor: float = 1.6, tries: int = 60) -> tuple[float, float]:
    """Expand geometrically around ``start`` until ``fun`` changes sign."""
    f0 = fun(start)
    lo = hi = start
    for _ in range(tries):
        lo, hi = lo / factor, hi * factor
        if fun(lo) * f0 <= 0:
            return lo, lo * factor
        if fun(hi) * f0 <= 0:
            return hi / factor, hi
    raise SolverError("not_converged", f"no sign change of the growth rate between "
                      f"{lo:.4g} and {hi:.4g}")


# --- design mode ----------------------------------------------------------------------
def design(engine: Engine, power: float, frequency: float,
           unknowns: Sequence[str] = ("load.resistance", "piston.mass"),
           elements: Elements | str | None = None, power_basis: str = "useful",
           method: str = "quadrature", order: int = 7,
           amplitude_guess: float | None = None, stroke_ratio: float | None = None,
           phase_deg: float | None = None) -> DesignResult:
    """Solve the load and one more parameter for a useful power and frequency.

    Unknowns ``X_p, r, phi``, the parameters (and ``T_wh, T_wk``); equations: rows of
    Eqs. (23)-(24) at ``s = i w`` (= Eqs. 28-31), the power (Eq. 41, or the share in
    the load resistance with ``power_basis="electric"``) and Eqs. (43)-(44).
    Optional targets ``stroke_ratio`` (``r``) and ``phase_deg`` (``phi``) each take one
    more unknown field (the displacer row fixes ``r``, ``phi`` at a given frequency,
    so these are displacer-side fields). Restriction (27) is checked on the result.
    """
    targets = [(i, v) for i, v in ((1, stroke_ratio), (2, None if phase_deg is None
                                                        else math.radians(phase_deg)))
               if v is not None]
    _check_design_input(power, frequency, power_basis, unknowns, 2 + len(targets))
    m = machine(engine, elements, method, order)
    starts = [_nonzero_value(engine, p) for p in unknowns]
    n, omega = len(unknowns), 2 * math.pi * frequency
    key = O.W_u if power_basis == "useful" else O.W_el

    def residual(u: np.ndarray) -> np.ndarray:
        for path, start, scale in zip(unknowns, starts, u[3:3 + n], strict=True):
            m.set_param(path, start * scale)
        xp, r, phi = m.x_ref * math.exp(u[0]), u[1], u[2]
        twh, twk = _temperatures(m, u, 3 + n)
        m.evaluate(xp, r, phi, omega, twh, twk)
        res = [*m.rows(complex(0.0, omega), r, phi), m.out[key] / power - 1.0]
        res += [u[i] - v for i, v in targets]
        if m.heat:
            res += m.heat_balance(twh, twk)
        return np.array(res)

    sol, err = None, math.inf
    guesses = _design_guesses(m, engine, unknowns, starts, omega, power, power_basis,
                              amplitude_guess, targets)
    tried = 0
    for tried, u0 in enumerate(guesses, start=1):  # noqa: B007 - the count is reported
        for i, v in targets:
            u0[i] = v
        try:
            sol = root(residual, u0, method="hybr", options={"xtol": TOL})
        except (ValueError, ArithmeticError, np.linalg.LinAlgError):
            continue  # a guess that leaves the machine's domain (a singular system)
        err = float(np.max(np.abs(sol.fun))) if np.all(np.isfinite(sol.fun)) else math.inf
        if err < 1e-7:
            break
    if not err < 1e-7:
        raise SolverError("not_converged", f"design solve failed from {tried} starting "
                          f"guesses (last residual {err:.3g}; hybr on {len(unknowns)} unknowns "
                          f"{', '.join(unknowns)} with elements {m.elements.label()}): try "
                          "other unknowns, other elements or an amplitude guess")
    residual(sol.x)
    values = {p: s * v for p, s, v in zip(unknowns, starts, sol.x[3:3 + n], strict=True)}
    u_state = np.array([sol.x[0], sol.x[1], sol.x[2], omega / m.w_ref, *sol.x[3 + n:]])
    result = _steady_result(m, u_state, err)
    if not result.hurwitz_ok:
        result.message += "; restriction (27) violated: alpha, beta, gamma, delta not all > 0"
    return DesignResult(values, m.engine, result, power, frequency, power_basis)


def _check_design_input(power, frequency, basis, unknowns, count) -> None:
    if not (isinstance(power, int | float) and power > 0 and math.isfinite(power)):
        raise EngineInputError("power", power, "a positive power in W")
    if not (isinstance(frequency, int | float) and frequency > 0 and math.isfinite(frequency)):
        raise EngineInputError("frequency", frequency, "a positive frequency in Hz")
    if basis not in ("useful", "electric"):
        raise EngineInputError("power_basis", basis, "allowed: useful, electric")
    if len(unknowns) != count:
        raise EngineInputError("unknowns", tuple(unknowns), f"{count} dotted engine field "
                               "paths (2, plus one per stroke-ratio or phase target)")


def _design_guesses(m: Machine, engine: Engine, unknowns, starts, omega, power, basis,
                    amplitude_guess, targets):
    """Starting points: the engine's own steady state, its linear mode, the linear design."""
    heat, ones = _heat_guess(m), [1.0] * len(unknowns)

    def reset() -> None:
        for path, start in zip(unknowns, starts, strict=True):
            m.set_param(path, start)

    if amplitude_guess is None:
        reset()
        res = solve_machine(m)
        if res.status == "ok":
            yield np.array([math.log(res.piston_amplitude_abs / m.x_ref),
                            res.amplitude_ratio_abs, res.phase_abs, *ones,
                            *([res.T_wh / m.t_hot, res.T_wk / m.t_cold] if m.heat else [])])
    reset()
    _, r, phi = m.linear_mode()
    x0 = amplitude_guess or 0.5 * m.x_ref
    yield np.array([math.log(x0 / m.x_ref), r, phi, *ones, *heat])
    if not m.elements.is_linear:
        kw = {"stroke_ratio": None, "phase_deg": None}
        for i, v in targets:
            kw["stroke_ratio" if i == 1 else "phase_deg"] = v if i == 1 else math.degrees(v)
        try:
            lin = design(engine, power, omega / (2 * math.pi), unknowns, "none", basis,
                         amplitude_guess=amplitude_guess, **kw)
        except SolverError:
            return
        r0 = lin.result
        yield np.array([math.log(r0.piston_amplitude_abs / m.x_ref), r0.amplitude_ratio_abs,
                        r0.phase_abs, *(lin.values[p] / s for p, s in zip(unknowns, starts,
                                                                         strict=True)), *heat])


# --- sweeps ---------------------------------------------------------------------------
def sweep(engine: Engine, param: str, values: Sequence[float],
          elements: Elements | str | None = None, method: str = "quadrature",
          order: int = 7) -> SweepResult:
    """Steady states along ``param`` (dotted engine field) for each value, warm-started."""
    m = machine(engine, elements, method, order)
    _nonzero_value(engine, param)
    values = np.asarray(values, dtype=float)
    rows = []
    guess = None
    for v in values:
        m.set_param(param, float(v))
        res = solve_machine(m, guess)
        guess = res.warm_start
        rows.append(res)
    return _sweep_arrays(param, values, rows)


def _sweep_arrays(param: str, values: np.ndarray, rows: list[LinearizedResult]) -> SweepResult:
    def col(name: str) -> np.ndarray:
        return np.array([float(getattr(r, name)) for r in rows])

    return SweepResult(
        param, values, [r.status for r in rows], col("piston_amplitude"),
        col("displacer_amplitude"), col("frequency"), col("phase"), col("power_indicated"),
        col("power_useful"), col("power_dissipated"), col("heat_in"), col("growth_rate"),
        col("T_wh"), col("T_wk"),
    )

"""The generic harmonic-balance core on small ODEs with closed forms: the forced linear
oscillator (exact at N = 1), Duffing's equation (its N = 1 frequency response, and the
converged orbit periodic under time integration), van der Pol's oscillator (amplitude
and frequency of its small-mu expansion), and Hill's multipliers against Liouville's
formula on a stable and an unstable orbit."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from freepiston.harmonic import (
    Constraint,
    FourierBasis,
    HarmonicBalance,
    hill_monodromy,
    solve,
    solve_in_steps,
)


class Oscillator:
    """``x'' + delta x' + alpha x + beta x^3 = gamma cos(w t)`` (``beta = 0``: linear)."""

    size = 2

    def __init__(self, delta: float, alpha: float, beta: float, gamma: float, w: float):
        self.delta, self.alpha, self.beta, self.gamma, self.w = delta, alpha, beta, gamma, w

    def rhs(self, t, z):
        x, v = z[:, 0], z[:, 1]
        force = self.gamma * np.cos(self.w * t)
        return np.column_stack((v, force - self.delta * v - self.alpha * x - self.beta * x**3))

    def jacobian(self, t, z):
        g = np.zeros((t.size, 2, 2))
        g[:, 0, 1] = 1.0
        g[:, 1, 0] = -self.alpha - 3.0 * self.beta * z[:, 0] ** 2
        g[:, 1, 1] = -self.delta
        return g


class VanDerPol:
    """``x'' - mu (1 - x^2) x' + x = 0``."""

    size = 2

    def __init__(self, mu: float):
        self.mu = mu

    def rhs(self, t, z):
        x, v = z[:, 0], z[:, 1]
        return np.column_stack((v, self.mu * (1.0 - x**2) * v - x))

    def jacobian(self, t, z):
        x, v = z[:, 0], z[:, 1]
        g = np.zeros((t.size, 2, 2))
        g[:, 0, 1] = 1.0
        g[:, 1, 0] = -2.0 * self.mu * x * v - 1.0
        g[:, 1, 1] = self.mu * (1.0 - x**2)
        return g


def forced(system, harmonics: int):
    """The forced response by steps in N from rest."""
    problems = {}

    def make(n):
        problems[n] = HarmonicBalance(system, FourierBasis(n, 4 * n + 4), omega=system.w)
        return problems[n]

    sol, _ = solve_in_steps(make, harmonics, np.zeros((1, 2)), system.w, tolerance=1e-12)
    assert sol.ok, sol.message
    return problems[harmonics], sol


def limit_cycle(mu: float, harmonics: int):
    basis = FourierBasis(harmonics, 4 * harmonics + 4)
    hb = HarmonicBalance(VanDerPol(mu), basis, phase=0)
    c0 = np.zeros((basis.size, 2))
    c0[1, 0], c0[2, 1] = 2.0, -2.0  # x = 2 cos t
    sol = solve(hb, c0, 1.0, tolerance=1e-12)
    assert sol.ok, sol.message
    return hb, sol


def test_basis_is_exact_on_its_harmonics():
    basis = FourierBasis(3, 7)  # the least M for N = 3
    rng = np.random.default_rng(1)
    c = rng.standard_normal((basis.size, 2))
    assert basis.analysis() @ (basis.synthesis() @ c) == pytest.approx(c, abs=1e-13)
    # d/dtheta of the series, against the derivative of the sampled functions
    theta = np.linspace(0.0, 6.0, 11)
    h = 1e-6
    numeric = (basis.synthesis(theta + h) - basis.synthesis(theta - h)) @ c / (2 * h)
    assert basis.synthesis(theta) @ (basis.derivative() @ c) == pytest.approx(numeric, abs=1e-8)
    with pytest.raises(ValueError, match="M >= 2N"):
        FourierBasis(3, 6)


def test_linear_oscillator_is_exact_at_one_harmonic():
    delta, w, gamma = 0.3, 1.4, 2.0
    _, sol = forced(Oscillator(delta, 1.0, 0.0, gamma, w), 1)
    # x = Re(X e^{i w t}), X = gamma / (1 - w^2 + i delta w): a = Re X, b = -Im X
    x = gamma / complex(1.0 - w * w, delta * w)
    assert sol.coefficients[1, 0] == pytest.approx(x.real, rel=1e-12)
    assert sol.coefficients[2, 0] == pytest.approx(-x.imag, rel=1e-12)
    assert sol.coefficients[0, 0] == pytest.approx(0.0, abs=1e-14)
    assert sol.iterations == 1  # a linear problem: one Newton step from rest
    _, more = forced(Oscillator(delta, 1.0, 0.0, gamma, w), 5)
    assert np.max(np.abs(more.coefficients[3:])) < 1e-13  # no higher harmonics
    assert more.coefficients[:3] == pytest.approx(sol.coefficients, rel=1e-12)


def test_duffing_first_harmonic_follows_the_frequency_response():
    delta, alpha, beta, gamma, w = 0.2, 1.0, 0.5, 0.4, 1.3
    _, sol = forced(Oscillator(delta, alpha, beta, gamma, w), 1)
    amp = float(np.hypot(sol.coefficients[1, 0], sol.coefficients[2, 0]))
    # the classical one-harmonic balance: ((alpha - w^2) A + 3/4 beta A^3)^2 + (delta w A)^2
    lhs = ((alpha - w * w) * amp + 0.75 * beta * amp**3) ** 2 + (delta * w * amp) ** 2
    assert lhs == pytest.approx(gamma**2, rel=1e-12)
    assert amp > 0.3  # a response, not the trivial solution


@pytest.mark.parametrize(("beta", "harmonics"), [(0.5, 15), (4.0, 40)])
def test_duffing_converged_orbit_is_periodic_under_integration(beta, harmonics):
    system = Oscillator(0.2, 1.0, beta, 0.8, 0.6)  # below resonance: one response
    hb, sol = forced(system, harmonics)
    z0 = (hb.basis.synthesis(np.zeros(1)) @ sol.coefficients)[0]
    period = 2.0 * math.pi / system.w
    end = solve_ivp(lambda t, z: system.rhs(np.array([t]), z[None, :])[0], (0.0, period), z0,
                    method="DOP853", rtol=1e-12, atol=1e-12).y[:, -1]
    assert end == pytest.approx(z0, abs=1e-8)
    # with few harmonics the orbit is only approximately periodic: the error falls with N
    hb3, sol3 = forced(system, 3)
    z3 = (hb3.basis.synthesis(np.zeros(1)) @ sol3.coefficients)[0]
    assert np.max(np.abs(z3 - z0)) > 10 * np.max(np.abs(end - z0))


def test_van_der_pol_small_mu_amplitude_and_frequency():
    mu = 0.1
    _, one = limit_cycle(mu, 1)
    # one harmonic: x = 2 cos t exactly (the describing function of the van der Pol term)
    assert one.omega == pytest.approx(1.0, abs=1e-12)
    assert np.hypot(one.coefficients[1, 0], one.coefficients[2, 0]) == pytest.approx(2.0, 1e-12)
    hb, sol = limit_cycle(mu, 12)
    assert sol.omega == pytest.approx(1.0 - mu**2 / 16 + 17 * mu**4 / 3072, abs=1e-9)
    amp = hb.basis.amplitudes(sol.coefficients)[1, 0]
    assert abs(amp - 2.0) < mu**2 / 10  # 2 + O(mu^2)
    assert sol.coefficients[2, 0] == pytest.approx(0.0, abs=1e-14)  # the phase condition


def test_convergence_in_harmonics_is_fast_on_a_smooth_orbit():
    mu = 1.0
    omegas = {n: limit_cycle(mu, n)[1].omega for n in (3, 6, 12, 24)}
    errors = [abs(omegas[n] - omegas[24]) for n in (3, 6, 12)]
    assert errors[0] > 10 * errors[1] > 100 * errors[2]
    assert omegas[24] == pytest.approx(0.94295, abs=5e-5)  # van der Pol, mu = 1: T = 6.6633


def hill_moduli(mu: float, harmonics: int) -> tuple[float, float, float]:
    """``(phase multiplier, other multiplier, Liouville's value)`` of the van der Pol cycle."""
    hb, sol = limit_cycle(mu, harmonics)
    monodromy = hill_monodromy(hb.harmonic_jacobian(sol.coefficients, sol.omega), 2,
                               harmonics)
    mus = np.abs(np.linalg.eigvals(monodromy))
    theta = np.linspace(0.0, 2 * math.pi, 4096, endpoint=False)
    x = hb.basis.synthesis(theta) @ sol.coefficients[:, 0]
    exact = math.exp(np.mean(mu * (1.0 - x**2)) * 2 * math.pi / sol.omega)
    i = int(np.argmin(np.abs(mus - 1.0)))
    return float(mus[i]), float(mus[1 - i]), exact


@pytest.mark.parametrize("mu", [0.5, -0.5])
def test_hill_multipliers_match_liouville(mu):
    """In two states the non-trivial multiplier is ``exp(oint tr A dt)`` (the phase one is 1):
    inside the unit circle for mu > 0 (stable cycle), outside for mu < 0 (unstable). The
    Koopman-Hill projection converges with N like the solution."""
    phase, other, exact = hill_moduli(mu, 32)
    assert phase == pytest.approx(1.0, abs=1e-8)
    assert other == pytest.approx(exact, rel=1e-8)
    assert (other < 1.0) == (mu > 0.0)
    coarse_phase, coarse_other, _ = hill_moduli(mu, 8)
    assert abs(coarse_phase - 1.0) > 1e3 * abs(phase - 1.0)
    assert abs(coarse_other / exact - 1.0) > 1e3 * abs(other / exact - 1.0)


def test_failed_solve_says_so():
    """A nonlinear response given one Newton iteration: not converged, and the message says
    where the iteration stopped."""
    system = Oscillator(0.2, 1.0, 4.0, 0.8, 0.6)
    hb = HarmonicBalance(system, FourierBasis(3, 16), omega=system.w)
    sol = solve(hb, np.zeros((7, 2)), system.w, max_iterations=1)
    assert sol.status == "not_converged" and not sol.ok
    assert sol.message.startswith("residual") and "after 1 Newton iterations" in sol.message
    assert sol.residual > 1e-9 and len(sol.history) == 2


def test_rest_state_is_a_solution_of_the_autonomous_equations():
    """The equilibrium balances every harmonic at any frequency: the solver reports it, and
    the nodal solver classifies such a result as a stall."""
    hb = HarmonicBalance(VanDerPol(1.0), FourierBasis(4, 20), phase=0)
    sol = solve(hb, np.zeros((9, 2)), 1.0)
    assert sol.ok and sol.iterations == 0 and np.all(sol.coefficients == 0.0)


@pytest.mark.parametrize("autonomous", [True, False])
def test_jacobian_is_the_derivative_of_the_residual(autonomous):
    """The assembled sparse Jacobian (blocks, frequency column, phase and constraint rows)
    against central differences of the residual, at a point off the solution."""
    basis = FourierBasis(3, 16)
    if autonomous:
        hb = HarmonicBalance(VanDerPol(0.7), basis, phase=0,
                             constraints=[Constraint(np.array([1.0, 0.5]), 0.3, replaces=1)])
    else:
        system = Oscillator(0.2, 1.0, 2.0, 0.8, 0.6)
        hb = HarmonicBalance(system, basis, omega=system.w)
    rng = np.random.default_rng(3)
    u = hb.pack(rng.standard_normal((basis.size, 2)), 1.1)
    jac = hb.jacobian(u).toarray()
    h = 1e-6
    numeric = np.column_stack([(hb.residual(u + h * e) - hb.residual(u - h * e)) / (2 * h)
                               for e in np.eye(u.size)])
    assert jac == pytest.approx(numeric, abs=1e-7)

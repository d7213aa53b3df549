"""Continuation through harmonic balance: pseudo-arclength continuation locates the two
folds of Duffing's frequency response at their closed-form frequencies and amplitudes,
with the middle sheet unstable by Hill's method, and ends a branch at a Hopf point
(the cycle's amplitude 2 sqrt(mu) of a van der Pol variant); on the nodal model the branch agrees
with independent solves; operating targets through harmonic balance are met and
reproduced by a plain run (small models: 1 + 2 + 1 cells)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from scipy.optimize import fsolve

import freepiston as fp
from engine_files import SMALL_CELLS, SMALL_CELLS_ARGS
from freepiston.cli import main
from freepiston.harmonic import (
    FourierBasis,
    HarmonicBalance,
    HarmonicOptions,
    find_periodic_state,
    hill_monodromy,
    solve,
)
from freepiston.harmonic.arclength import ArcOptions, crossings, interpolate, trace
from freepiston.harmonic.continuation import continue_periodic_states
from test_harmonic_core import Oscillator

DELTA, ALPHA, BETA, GAMMA = 0.1, 1.0, 0.5, 0.3  # a hardening response with two folds


def duffing(w: float) -> HarmonicBalance:
    """One harmonic (exact for the cubic's first harmonic at M = 16 samples)."""
    return HarmonicBalance(Oscillator(DELTA, ALPHA, BETA, GAMMA, w), FourierBasis(1, 16),
                           omega=w)


def response(amp: float, w: float) -> float:
    """The classical one-harmonic frequency response, zero on the branch."""
    q = ALPHA - w * w + 0.75 * BETA * amp * amp
    return (q * q + (DELTA * w) ** 2) * amp * amp - GAMMA**2


def closed_form_folds() -> list[tuple[float, float]]:
    """``(w, A)`` where the response curve turns in ``w``: ``G = 0`` and ``dG/dA = 0``."""
    def equations(x):
        amp, w = x
        q = ALPHA - w * w + 0.75 * BETA * amp * amp
        return [response(amp, w), 3.0 * BETA * q * amp**3 + 2.0 * (q * q + (DELTA * w) ** 2)
                * amp]

    return sorted(tuple(fsolve(equations, start, xtol=1e-13)[::-1])
                  for start in ((1.9, 1.55), (0.75, 1.26)))


@pytest.fixture(scope="module")
def duffing_branch():
    hb = duffing(0.6)
    sol = solve(hb, np.zeros((3, 2)), 0.6, tolerance=1e-12)
    arc = trace(duffing, hb.pack(sol.coefficients, 0.6), 0.6, (0.6, 2.2), 1.0,
                ArcOptions(step=0.05, max_step=0.1, tolerance=1e-11))
    return arc


def amplitude(u: np.ndarray) -> float:
    return float(np.hypot(u[1], u[2]))  # x's a_1, b_1 (state-major unknowns)


def test_arclength_passes_and_locates_both_folds_of_duffing(duffing_branch):
    arc = duffing_branch
    assert arc.status == "left_range" and arc.points[-1].parameter > 2.2
    folds = arc.folds
    assert len(folds) == 2  # up the upper sheet to the first fold, back along the middle one
    for fold, (w, amp) in zip(folds, [closed_form_folds()[1], closed_form_folds()[0]],
                              strict=True):
        assert fold.parameter == pytest.approx(w, rel=1e-8)
        assert amplitude(fold.u) == pytest.approx(amp, rel=1e-6)
    assert folds[0].parameter > folds[1].parameter  # the upper fold comes first
    for point in arc.points:  # every point of the arc is on the frequency response
        assert response(amplitude(point.u), point.parameter) == pytest.approx(0.0, abs=1e-10)


def test_branch_passes_a_value_between_the_folds_three_times(duffing_branch):
    """At w = 1.4 the branch crosses the three sheets; the middle one (between the folds) is
    unstable by Hill's method, the outer two stable. (Hill's projection needs a few
    harmonics: at N = 1 it misses the saddle, so each orbit is refined to N = 8 first.)"""
    arc = duffing_branch
    passes = crossings(arc.points, np.array([1.4]))
    assert len(passes) == 3
    amps, moduli = [], []
    for index, value in passes:
        hb = duffing(value)
        c, _ = hb.unpack(interpolate(arc.points, index, value))
        sol = solve(hb, c, value, tolerance=1e-12)
        assert sol.ok
        amps.append(float(np.hypot(*sol.coefficients[1:3, 0])))
        assert response(amps[-1], value) == pytest.approx(0.0, abs=1e-12)
        fine = HarmonicBalance(hb.system, FourierBasis(8, 72), omega=value)
        start = np.zeros((fine.k, 2))
        start[:3] = sol.coefficients
        refined = solve(fine, start, value, tolerance=1e-12)
        monodromy = hill_monodromy(fine.harmonic_jacobian(refined.coefficients, value), 2, 8)
        moduli.append(float(np.max(np.abs(np.linalg.eigvals(monodromy)))))
    assert amps[0] > amps[1] > amps[2]  # upper, middle, lower sheet in arc order
    assert moduli[0] < 1.0 and moduli[1] > 1.5 and moduli[2] < 1.0
    # the product of the multipliers is exp(-delta T) on every sheet (Liouville)
    assert moduli[2] == pytest.approx(math.exp(-DELTA * math.pi / 1.4), rel=1e-6)


class Hopf:
    """``x'' - (mu - x^2) x' + x = 0``: a cycle of one-harmonic amplitude ``2 sqrt(mu)``
    born at ``mu = 0`` (supercritical Hopf); ``mu`` set by the continuation."""

    size = 2

    def __init__(self, mu: float):
        self.mu = mu

    def rhs(self, t, z):
        x, v = z[:, 0], z[:, 1]
        return np.column_stack((v, (self.mu - x**2) * v - x))

    def jacobian(self, t, z):
        x, v = z[:, 0], z[:, 1]
        g = np.zeros((t.size, 2, 2))
        g[:, 0, 1] = 1.0
        g[:, 1, 0] = -2.0 * x * v - 1.0
        g[:, 1, 1] = self.mu - x**2
        return g


def test_terminal_event_ends_the_branch_at_the_hopf_point():
    """Continued from mu = 1 down to -0.5, the cycle shrinks as 2 sqrt(mu) at N = 1 and
    the branch ends where its fundamental (held at phase 0) changes sign: mu = 0."""
    def problem(mu):
        return HarmonicBalance(Hopf(mu), FourierBasis(1, 16), phase=0)

    hb = problem(1.0)
    c0 = np.zeros((3, 2))
    c0[1, 0], c0[2, 1] = 2.0, -2.0
    sol = solve(hb, c0, 1.0, tolerance=1e-12)
    arc = trace(problem, hb.pack(sol.coefficients, sol.omega), 1.0, (-0.5, 1.0), -1.0,
                ArcOptions(tolerance=1e-11), event=lambda u, mu: float(u[1]))
    assert arc.status == "event" and arc.points[-1].kind == "event"
    # the branch meets the rest state's (a1 = 0 for every mu) at the Hopf point, where the
    # corrector's matrix is singular: the last cycle found is within 1e-5 of it
    assert 0.0 < arc.points[-1].parameter < 1e-5
    for point in arc.points[1:-1]:
        assert amplitude(point.u) == pytest.approx(2.0 * math.sqrt(point.parameter), rel=1e-9)
    assert not arc.folds


@pytest.fixture(scope="module")
def re1000() -> fp.Engine:
    return fp.load_engine("re1000")


OPTIONS = HarmonicOptions(harmonics=4, **SMALL_CELLS)


def test_nodal_continuation_agrees_with_independent_solves(re1000):
    values = [450.0, 550.0]
    states = continue_periodic_states(re1000, "load.damping", values, OPTIONS)
    assert [s.parameter for s in states] == values
    assert all(s.status == "ok" and s.stable for s in states)
    assert not any(s.events for s in states)  # no fold, no stability change here
    for state in states[1:]:
        alone = find_periodic_state(fp.load_engine(
            "re1000", overrides={"load.damping": state.parameter}), OPTIONS)
        for key in ("power_indicated_w", "piston_amplitude_m", "frequency_hz", "heat_in_w"):
            assert getattr(state.summary, key) == pytest.approx(getattr(alone.summary, key),
                                                                rel=1e-7), key
        assert state.floquet_max_abs == pytest.approx(alone.floquet_max_abs, rel=1e-6)
    assert states[0].summary.power_indicated_w > states[1].summary.power_indicated_w


def test_continue_command(capsys):
    argv = ["periodic", "re1000", "--harmonics", "4", "--no-stability", "--continue",
            "load.damping", "--from", "500 N*s/m", "--to", "600", "--points", "2", "--json",
            *SMALL_CELLS_ARGS]
    assert main(argv) == 0
    data = json.loads(capsys.readouterr().out)["continuation"]
    assert data["field"] == "load.damping" and data["unit"] == "N*s/m"
    assert [s["parameter"] for s in data["states"]] == [500.0, 600.0]
    assert all(s["status"] == "ok" and s["events"] == [] for s in data["states"])


def test_continue_command_rejects_incomplete_input(capsys):
    assert main(["periodic", "re1000", "--continue", "load.damping", "--from", "400"]) == 2
    err = capsys.readouterr().err
    assert "--continue/--from/--to" in err and "Traceback" not in err
    with pytest.raises(fp.EngineInputError, match="finite numbers"):
        continue_periodic_states(fp.load_engine("re1000"), "load.damping", ["a lot"])
    with pytest.raises(fp.EngineInputError, match=r"arc\.step"):
        ArcOptions(step=1.0, max_step=0.5)
    with pytest.raises(fp.EngineInputError, match=r"arc\.max_points"):
        ArcOptions(max_points=0)


def test_target_through_harmonic_balance_is_met_and_reproduced(capsys):
    argv = ["periodic", "re1000", "--harmonics", "4", "--no-stability", "--json",
            "--target", "piston_amplitude=9 mm", "--vary", "load.damping", *SMALL_CELLS_ARGS]
    assert main(argv) == 0
    out = json.loads(capsys.readouterr().out)
    damping = out["targets"]["solved"]["load.damping"]["value"]
    assert out["harmonic_balance"]["piston_amplitude_m"] == pytest.approx(9e-3, rel=1e-4)
    plain = find_periodic_state(fp.load_engine("re1000", overrides={"load.damping": damping}),
                                HarmonicOptions(harmonics=4, stability=False, **SMALL_CELLS))
    assert plain.summary.piston_amplitude_m == pytest.approx(9e-3, rel=1e-4)
    assert math.isclose(plain.summary.power_indicated_w,
                        out["harmonic_balance"]["power_indicated_w"], rel_tol=1e-6)

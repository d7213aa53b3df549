"""The bodies' balance from a harmonic-balance state (harmonic/balance.py) against the one
from a stepped run of the same imposed motion (nodal/balance.py), and its errors."""

from __future__ import annotations

import math

import pytest

from freepiston import load_engine
from freepiston.errors import EngineInputError
from freepiston.harmonic import HarmonicOptions, PeriodicState, find_periodic_state
from freepiston.harmonic.balance import body_balance as state_balance
from freepiston.nodal import NodalOptions, simulate
from freepiston.nodal.balance import body_balance as run_balance

CELLS = dict(heater_cells=1, regenerator_cells=2, cooler_cells=1)
MOTION = dict(mode="kinematic", frequency=30.1, piston_amplitude=0.010,
              displacer_amplitude=0.009, phase=math.radians(57.5))


@pytest.fixture(scope="module")
def engine():
    return load_engine("re1000")


@pytest.fixture(scope="module")
def both(engine):
    """The imposed motion's balance by harmonic balance and by stepping to steady state."""
    state = find_periodic_state(engine, HarmonicOptions(stability=False, **MOTION, **CELLS))
    run = simulate(engine, NodalOptions(**MOTION, **CELLS, samples_per_cycle=720))
    assert state.status == "ok", state.message
    assert run.status == "ok", run.message
    return state, state_balance(engine, state), run, run_balance(engine, run)


def test_the_balance_of_a_state_is_that_of_the_stepped_run(both):
    """The two solvers of one model give one balance: masses, stiffnesses, gas powers and
    dampings to 1e-3, the agreement of their cycles (the stepped run's steady tolerance
    1e-4 and the series' N = 10: their indicated powers agree to 2e-4)."""
    state, hb, run, stepped = both
    assert state.summary.power_indicated_w == pytest.approx(run.final.power_indicated_w,
                                                            rel=1e-3)
    for body in ("piston", "displacer"):
        a, b = hb[body], stepped[body]
        assert a.frequency_hz == pytest.approx(b.frequency_hz, rel=1e-12)
        assert a.amplitude_m == pytest.approx(b.amplitude_m, rel=1e-9)
        for name in ("required_mass_kg", "gas_stiffness_n_per_m", "gas_power_w",
                     "required_damping_n_s_per_m"):
            assert getattr(a, name) == pytest.approx(getattr(b, name), rel=1e-3), name


def test_the_gas_powers_of_a_state_add_up_to_its_indicated_power(both):
    """The bodies receive the indicated power plus the work of the gas spring and the
    bounce gas on them (``power_springs_w``: their wall heat transfer's loss), to
    round-off: the cycle integrals and the balance read the same series."""
    state, hb, _, _ = both
    c = state.summary
    total = hb["piston"].gas_power_w + hb["displacer"].gas_power_w
    assert total == pytest.approx(c.power_indicated_w + c.power_springs_w, rel=1e-9)


def test_a_free_state_or_one_without_a_cycle_has_no_balance(engine):
    free = PeriodicState("ok", "converged", options=HarmonicOptions(**CELLS))
    with pytest.raises(EngineInputError, match="kinematic or driven"):
        state_balance(engine, free)
    failed = PeriodicState("not_converged", "no", options=HarmonicOptions(**MOTION))
    with pytest.raises(EngineInputError, match="a harmonic-balance state with a cycle"):
        state_balance(engine, failed)

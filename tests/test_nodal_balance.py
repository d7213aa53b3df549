"""The force balance of the bodies at an imposed motion (nodal/balance.py) against closed forms."""

from __future__ import annotations

import math

import pytest

from engine_files import RE1000_2019, coarse_engine
from freepiston import load_engine
from freepiston.errors import EngineInputError
from freepiston.nodal import NodalOptions, simulate
from freepiston.nodal.balance import body_balance
from freepiston.physics.schmidt import schmidt_cycle

XP, XD, PHI, FREQ = 0.008, 0.008, math.radians(60.0), 30.0
SCHMIDT = dict(thermal="isothermal", friction_scale=0.0, inertance_scale=1e-2, max_cycles=2,
               samples_per_cycle=3600, stop_at_steady=False, regenerator_cells=2)


@pytest.fixture(scope="module")
def re1000():
    return load_engine(RE1000_2019)


def kinematic(engine, xp=XP, xd=XD, **kw):
    opts = NodalOptions(mode="kinematic", frequency=FREQ, piston_amplitude=xp,
                        displacer_amplitude=xd, phase=PHI, **kw)
    return simulate(engine, opts)


def test_schmidt_limit_splits_the_work_between_the_bodies(re1000):
    """Uniform pressure: the piston gets W_c + (1 - A_r/A_d) W_e, the displacer (A_r/A_d) W_e.

    With ``p`` uniform, ``oint p dV`` is linear in the volume's sine and cosine parts
    (physics/schmidt.py), and ``V_c = V_c0 + A_p y_p - (A_d - A_r) y_d``, ``V_e = V_e0 +
    A_d y_d``; the sealed lossless gas spring and bounce space do no net work.
    """
    result = kinematic(re1000, **SCHMIDT)
    balance = body_balance(re1000, result)
    ref = schmidt_cycle(re1000, XP, XD, PHI, FREQ)
    share = re1000.displacer.rod_area / re1000.displacer.area
    piston = FREQ * (ref.compression_work + (1.0 - share) * ref.expansion_work)
    displacer = FREQ * share * ref.expansion_work
    scale = 2e-4 * abs(ref.indicated_power)  # the residual flow inertance's pressure drops
    assert balance["piston"].gas_power_w == pytest.approx(piston, abs=scale)
    assert balance["displacer"].gas_power_w == pytest.approx(displacer, abs=scale)


def test_small_piston_motion_sees_the_isothermal_and_adiabatic_springs(re1000):
    """Displacer at rest, 0.2 mm piston: k = p A_p^2 / (T_k S0) + gamma p_b A_p^2 / V_b."""
    result = kinematic(re1000, xp=2e-4, xd=0.0, **SCHMIDT)
    piston = body_balance(re1000, result)["piston"]
    ap, p = re1000.piston.area, re1000.gas.mean_pressure
    working = p * ap**2 / (re1000.cold_temperature * re1000.reduced_volume())
    bounce = 5.0 / 3.0 * p * ap**2 / re1000.bounce_space.mean_volume
    assert piston.gas_stiffness_n_per_m == pytest.approx(working + bounce, rel=1e-3)
    assert piston.required_mass_kg == pytest.approx(
        (working + bounce) / (2 * math.pi * FREQ) ** 2, rel=1e-3)
    assert abs(piston.gas_power_w) < 1e-6 * piston.gas_stiffness_n_per_m * 2e-4**2 * FREQ


def test_gas_powers_add_up_to_the_indicated_power(re1000):
    """Full physics, in a transient: the bodies receive the indicated power plus the work
    that the gas spring and bounce gas do on them (``power_springs_w``)."""
    result = kinematic(re1000, max_cycles=3, stop_at_steady=False, regenerator_cells=2,
                       samples_per_cycle=3600)
    balance = body_balance(re1000, result)
    cycle = result.final
    total = balance["piston"].gas_power_w + balance["displacer"].gas_power_w
    # 1e-4: a transient cycle is not periodic, so its Fourier sums carry the cycle's drift
    assert total == pytest.approx(cycle.power_indicated_w + cycle.power_springs_w, rel=1e-4)
    # the damping that absorbs a body's power is the power over (w X)^2 / 2
    b = balance["displacer"]
    w = 2 * math.pi * FREQ
    assert b.required_damping_n_s_per_m == pytest.approx(
        2 * b.gas_power_w / (w * XD) ** 2, rel=1e-9)


def test_a_free_run_has_no_imposed_motion_to_balance(re1000):
    result = simulate(re1000, NodalOptions(max_cycles=1, stop_at_steady=False,
                                           regenerator_cells=2))
    with pytest.raises(EngineInputError, match="kinematic or driven"):
        body_balance(re1000, result)


def test_a_crank_engine_has_no_balance():
    """A crank-driven engine's bodies are nominal: no mass or damping to set against them."""
    gpu3 = coarse_engine("gpu3")
    result = simulate(gpu3, NodalOptions(mode="kinematic", max_cycles=1, stop_at_steady=False))
    assert result.series is not None and body_balance(gpu3, result) == {}

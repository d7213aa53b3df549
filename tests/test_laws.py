"""One source per law: the compiled kernels evaluate the laws of ``physics`` exactly.

The nodal kernels, the linearized kernel and the NumPy transcription all compile or
call :mod:`freepiston.physics.laws`; these tests tie what each of them computes to the
gas data of :mod:`freepiston.physics.gas` and to closed forms of the laws themselves.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from freepiston import load_engine
from freepiston.linearized.elements import parse_elements
from freepiston.linearized.kernel import load_coefficients
from freepiston.linearized.parameters import engine_parameters
from freepiston.nodal import rhs as kernels
from freepiston.nodal.model import build_model
from freepiston.physics import laws
from freepiston.physics.gas import GASES
from freepiston.physics.loads import equivalent_load

TEMPERATURES = np.linspace(250.0, 1100.0, 18)
PRESSURES = (1e5, 3e6, 7e6, 15e6)


@pytest.fixture(scope="module", params=sorted(GASES))
def gas_model(request):
    engine = load_engine("re1000", overrides={"gas.species": request.param})
    return GASES[request.param], build_model(engine)


def test_compiled_transport_equals_gas_properties(gas_model):
    """The kernel's viscosity and conductivity at every (T, p) are the gas's own, to round-off."""
    gas, model = gas_model
    for t in TEMPERATURES:
        mu = kernels.viscosity(t, math.log(t), model.scal)
        assert mu == pytest.approx(float(gas.viscosity(t)), rel=1e-14)
        for p in PRESSURES:
            k = kernels.conductivity(math.log(t), p, mu, model.scal)
            assert k == pytest.approx(float(gas.conductivity(t, p)), rel=1e-14)


@pytest.mark.parametrize("prandtl", [0.67, 0.71])
def test_tube_nusselt_kink_is_continuous(prandtl):
    """At the laminar kink Dittus-Boelter equals 3.66; below it the laminar value governs."""
    re_kink = laws.tube_laminar_reynolds(prandtl)
    db = laws.DITTUS_BOELTER * re_kink**0.8 * prandtl**0.4
    assert db == pytest.approx(laws.TUBE_LAMINAR_NUSSELT, rel=1e-13)
    assert laws.tube_nusselt(0.5 * re_kink, prandtl) == laws.TUBE_LAMINAR_NUSSELT
    assert laws.tube_nusselt(2.0 * re_kink, prandtl) == pytest.approx(3.66 * 2.0**0.8)


def test_alternator_at_resonance_is_a_pure_damper():
    """With the tuning capacitor resonating the coil, ``Z_m = K^2/(R_c + R)``: no stiffness."""
    k, rc, r, lc, c = 40.0, 0.1, 1.9, 2e-3, 5e-4
    omega = 1.0 / math.sqrt(lc * c)
    z = laws.alternator_impedance(k, rc, r, lc, 1.0 / c, omega)
    assert z.real == pytest.approx(0.0, abs=1e-9 * abs(z))
    assert z.imag / omega == pytest.approx(k**2 / (rc + r), rel=1e-12)


def test_linearized_alternator_equals_physics_loads():
    """The linearized kernel's load coefficients are those of ``physics.loads``."""
    overrides = {"load.tuning_capacitance": "1 mF"}
    engine = load_engine("spre", overrides=overrides)
    par = engine_parameters(engine, parse_elements("all"))
    for omega in (300.0, 660.0, 900.0):
        s, d, frac = load_coefficients(par, omega)
        eq = equivalent_load(engine.load, omega)
        assert (s, d, frac) == pytest.approx((eq.stiffness, eq.damping, eq.useful_fraction),
                                             rel=1e-12)


def test_turbulent_dissipation_is_the_cycle_mean():
    """``<Psi V|V| V>`` over a sine cycle, by quadrature, is ``Psi 4/(3 pi) V_max^3``."""
    phase = 2.0 * np.pi * (np.arange(4096) + 0.5) / 4096
    v = 2.5e-3 * np.sin(phase)
    mean = np.mean(3.6e7 * v * np.abs(v) * v)
    assert laws.turbulent_dissipation(3.6e7, 2.5e-3) == pytest.approx(mean, rel=1e-6)

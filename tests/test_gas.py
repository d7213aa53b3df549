"""Gas properties: ideal-gas data, transport laws at their reference points, real-gas option."""

from __future__ import annotations

import pytest

from freepiston.physics.gas import GASES, gas_properties


def test_ideal_gas_constants():
    he = gas_properties("helium")
    assert he.gas_constant == pytest.approx(2077.1, rel=1e-4)
    assert he.cp - he.cv == pytest.approx(he.gas_constant)
    assert he.cp / he.cv == pytest.approx(5 / 3)
    assert gas_properties("air").gas_constant == pytest.approx(287.05, rel=1e-4)


@pytest.mark.parametrize(("species", "t", "mu"), [
    ("helium", 300.0, 1.99e-5), ("helium", 600.0, 3.23e-5), ("air", 300.0, 1.846e-5),
    ("nitrogen", 300.0, 1.78e-5), ("hydrogen", 300.0, 8.96e-6)])
def test_viscosity_against_handbook_values(species, t, mu):
    # handbook values (Incropera et al., Table A.4), within the 2 % of the correlations
    assert float(gas_properties(species).viscosity(t)) == pytest.approx(mu, rel=0.02)


def test_sutherland_reference_point_and_helium_conductivity():
    for gas in GASES.values():
        law = gas.viscosity_law
        if law.t0:  # Sutherland's law passes through its reference point
            assert float(gas.viscosity(law.t0)) == pytest.approx(law.a, rel=1e-12)
    helium_k = float(gas_properties("helium").conductivity(300.0, 1e5))
    assert helium_k == pytest.approx(0.152, rel=0.03)


def test_unknown_gas_is_refused():
    with pytest.raises(ValueError, match="allowed: helium"):
        gas_properties("argon")


def test_real_gas_tends_to_ideal_at_low_pressure_and_departs_at_high():
    pytest.importorskip("CoolProp")
    from freepiston.physics.gas import compressibility, real_density, real_enthalpy_change

    he = gas_properties("helium")
    assert compressibility("helium", 1e4, 300.0) == pytest.approx(1.0, abs=1e-4)
    # second virial coefficient of helium at 300 K, 11.8 cm^3/mol (Dymond & Smith, The Virial
    # Coefficients of Pure Gases, 1980): Z = 1 + B p / (R_u T), linear in p at these pressures
    b_he, r_u = 11.8e-6, 8.314462618
    for p in (1e6, 3e6):
        virial = b_he * p / (r_u * 300.0)
        assert compressibility("helium", p, 300.0) - 1.0 == pytest.approx(virial, rel=0.05)
        ideal = p / (he.gas_constant * 300.0)
        assert real_density("helium", p, 300.0) == pytest.approx(ideal / (1.0 + virial),
                                                                 rel=1e-3)
    dh = real_enthalpy_change("helium", 1e5, 300.0, 600.0)
    assert dh == pytest.approx(he.cp * 300.0, rel=2e-3)

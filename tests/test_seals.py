"""Clearance seals: laminar leakage and Couette drag (docs/physics.md, "Clearance seals").

Closed forms: the plane-Poiseuille gap law against the exact flow of a concentric annulus
and the integral around an eccentric one; the mean-density law against isothermal
compressible gap flow; the drag against the integrated wall shear. The nodal seal flow
against the law at a fixed pressure difference; total gas mass conserved with seals; the
seals switched off reproduce the engine without seals to the bit, in both solvers; the
two solvers' seal losses at small stroke; the limit cycle with seals and no ideal
centering sets the bodies' mean positions and closes its energy balance.
"""

from __future__ import annotations

import math
import tomllib
import warnings
from pathlib import Path

import numpy as np
import pytest

from engine_files import SMALL_CELLS, load_refused
from freepiston import load_engine
from freepiston.engine.loading import build_engine
from freepiston.engine.model import Seals
from freepiston.engine.writing import engine_to_toml
from freepiston.errors import EngineWarning
from freepiston.limit_cycle.shooting import LimitCycleOptions, find_limit_cycle
from freepiston.linearized.elements import ELEMENT_NAMES
from freepiston.linearized.kernel import O, seal_leakage_damping
from freepiston.linearized.solver import machine, steady
from freepiston.nodal import NodalOptions, simulate
from freepiston.nodal import layout as lay
from freepiston.nodal.model import build_model
from freepiston.nodal.reference import evaluate as reference_rhs
from freepiston.nodal.rhs import rhs_into
from freepiston.physics import laws
from freepiston.physics.gas import gas_properties
from freepiston.physics.seals import annular_conductance, couette_damping, seal_paths

FLEXURE = str(Path(__file__).parent / "data" / "re1000_flexure_seals.toml")
SEALS = {"seals.piston_gap": "15 um", "seals.piston_length": "50 mm",
         "seals.rod_gap": "10 um", "seals.rod_length": "30 mm"}


@pytest.fixture(scope="module")
def sealed_re1000():
    return load_engine("re1000", overrides=SEALS)


def test_gap_law_is_the_concentric_annulus_in_its_limit():
    """``K dp/mu`` is the exact laminar flow of a concentric annulus as ``g/R -> 0``
    (``Q = pi dp/(8 mu L) [R2^4 - R1^4 - (R2^2 - R1^2)^2 / ln(R2/R1)]``), to ``O((g/D)^2)``."""
    d, length, mu, dp = 0.057, 0.05, 2e-5, 1e5
    for gap in (1e-4, 3e-4, 1e-3):  # wide enough for the exact form's cancellation
        r1, r2 = 0.5 * d - 0.5 * gap, 0.5 * d + 0.5 * gap  # the gap about the mean diameter
        exact = math.pi * dp / (8 * mu * length) * (r2**4 - r1**4
                                                   - (r2**2 - r1**2) ** 2 / math.log(r2 / r1))
        gap_law = annular_conductance(d, gap, length) * dp / mu
        assert gap_law == pytest.approx(exact, rel=2 * (gap / d) ** 2 + 1e-12)


@pytest.mark.parametrize("ecc", [0.0, 0.3, 0.8])
def test_eccentric_leakage_and_drag_are_the_integrals_around_the_gap(ecc):
    """With ``h = g (1 + e cos theta)``: leakage ``int h^3/(12 L) D/2 dtheta``, drag
    ``int mu/h D/2 dtheta L``."""
    d, gap, length, mu = 0.057, 2e-5, 0.05, 2e-5
    theta = np.linspace(0.0, 2 * math.pi, 20001)
    h = gap * (1 + ecc * np.cos(theta))
    leak = np.trapezoid(h**3 / (12 * length) * 0.5 * d, theta)
    drag = np.trapezoid(mu / h * 0.5 * d * length, theta)
    assert annular_conductance(d, gap, length, ecc) == pytest.approx(leak, rel=1e-9)
    assert couette_damping(mu, d, gap, length, ecc) == pytest.approx(drag, rel=1e-7)


def test_mean_density_law_is_isothermal_compressible_gap_flow():
    """For an ideal gas at one temperature, ``K (rho_a + rho_b)/2 dp/mu`` is
    ``K (p_a^2 - p_b^2)/(2 R T mu)``, the integral of ``dm' = K rho dp/mu`` along the gap."""
    r, t, mu, k = 2077.0, 300.0, 2e-5, 1e-15
    pa, pb = 7.5e6, 6.1e6
    flow = laws.seal_mass_flow(k, pa / (r * t), pb / (r * t), mu, pa - pb)
    assert flow == pytest.approx(k * (pa**2 - pb**2) / (2 * r * t * mu), rel=1e-14)


def test_seals_table_round_trips_and_refuses_bad_input():
    e = load_engine(FLEXURE)
    s = e.seals
    assert np.allclose([s.piston_gap, s.piston_length, s.rod_gap, s.rod_length, s.eccentricity],
                       [25e-6, 0.05, 15e-6, 0.03, 0.0], rtol=1e-14, atol=0.0)
    assert s.body_gap is None and s.body_length is None
    assert build_engine(tomllib.loads(engine_to_toml(e))).seals == e.seals
    load_refused("re1000", {"seals.rod_gap": "10 um"}, r"seals\.rod_length")
    load_refused("re1000", {"seals.piston_gap": "0.8 mm", "seals.piston_length": "50 mm"},
                 r"seals\.piston_gap.*needs a gap below")
    load_refused("re1000", {**SEALS, "seals.eccentricity": 1.0}, r"seals\.eccentricity")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        load_engine("re1000", overrides={"seals.piston_gap": "50 um",
                                         "seals.piston_length": "3 mm"})
    assert any(issubclass(w.category, EngineWarning) and "seals.piston_length" in str(w.message)
               for w in caught)


def _at_pressure_difference(engine, dp):
    """A motionless kinematic model with the bounce space ``dp`` below the compression space
    and the gas spring ``dp`` above it; ``(model, y)``."""
    model = build_model(engine, NodalOptions(mode="kinematic", piston_amplitude=0.0,
                                             displacer_amplitude=0.0, frequency=30.0,
                                             **SMALL_CELLS))
    y = model.y0.copy()
    osp, s = model.offset("springs"), model.scal
    for k, i_rho, i_n, i_v, sign in ((lay.SP_GS, lay.S_RHO_GS0, lay.S_NGS, lay.S_VGS0, 1.0),
                                     (lay.SP_B, lay.S_RHO_B0, lay.S_NB, lay.S_VB0, -1.0)):
        p_c = engine.gas.mean_pressure  # uniform at t = 0
        y[osp + k] = s[i_rho] * ((p_c + sign * dp) / s[lay.S_PGS0]) ** (1 / s[i_n]) * s[i_v]
    return model, y


def test_nodal_seal_flow_is_annular_poiseuille(sealed_re1000):
    """At a fixed pressure difference the rod and piston seals carry ``K rho dp/mu`` (mean
    density of the two sides, viscosity at their mean temperature), out of the compression
    space and into the volumes, with the compression space's enthalpy when it is upstream;
    the NumPy transcription gives the same."""
    e, dp = sealed_re1000, 2e5
    model, y = _at_pressure_difference(e, dp)
    f = rhs_into(0.0, y, model.scal, model.cell, model.ip)
    ref, _ = reference_rhs(0.0, y, model.scal, model.cell, model.ip)
    gas, paths = gas_properties(e.gas.species), seal_paths(e)
    n, osp, oc = model.n_cells, model.offset("springs"), model.offset("acc")
    p_c, t_c = e.gas.mean_pressure, e.cold_temperature
    rho_c = p_c / (gas.gas_constant * t_c)
    expected = {}
    for k, cond, vol, sign in ((lay.SP_GS, paths.rod, e.gas_spring, 1.0),
                               (lay.SP_B, paths.piston, e.bounce_space, -1.0)):
        rho = y[osp + k] / vol.mean_volume
        p = p_c + sign * dp
        t = p / (rho * gas.gas_constant)
        mu = float(gas.viscosity(0.5 * (t + t_c)))
        expected[k] = cond * 0.5 * (rho + rho_c) * (p_c - p) / mu
        assert f[osp + k] == pytest.approx(expected[k], rel=1e-9)
        assert ref[osp + k] == pytest.approx(f[osp + k], rel=1e-12)
    assert expected[lay.SP_B] > 0 > expected[lay.SP_GS]
    assert f[n - 1] == pytest.approx(-(expected[lay.SP_B] + expected[lay.SP_GS]), rel=1e-9)
    work = sum(expected[k] * (p_c - (p_c + s * dp)) / (0.5 * (y[osp + k] / v + rho_c))
               for k, v, s in ((lay.SP_GS, e.gas_spring.mean_volume, 1.0),
                               (lay.SP_B, e.bounce_space.mean_volume, -1.0)))
    assert f[oc + lay.A_SEAL] == pytest.approx(work, rel=1e-9) and work > 0


def test_seals_conserve_the_total_gas_mass(sealed_re1000):
    """Free run from rest, 3 cycles: working gas + gas spring + bounce space to round-off."""
    result = simulate(sealed_re1000, NodalOptions(max_cycles=3, stop_at_steady=False,
                                                  **SMALL_CELLS))
    model = build_model(sealed_re1000, NodalOptions(**SMALL_CELLS))
    assert model.leaks and result.final.power_seal_leakage_w > 0
    assert model.total_mass(result.final_state) == pytest.approx(model.total_mass(model.y0),
                                                                 rel=1e-13)


def test_seals_switched_off_reproduce_the_engine_without_seals(sealed_re1000):
    """Nodal (seals and drag off) and linearized (elements off): the same run to the bit."""
    plain = simulate(load_engine("re1000"), NodalOptions(max_cycles=2, stop_at_steady=False,
                                                         **SMALL_CELLS)).to_dict()
    off = simulate(sealed_re1000, NodalOptions(max_cycles=2, stop_at_steady=False, seals=False,
                                               seal_drag=False, **SMALL_CELLS)).to_dict()
    for key in ("piston_amplitude_m", "power_indicated_w", "heat_in_w", "energy_closure"):
        assert plain[key] == off[key]
    assert off["power_seal_leakage_w"] == off["power_seal_drag_w"] == 0.0
    names = ",".join(n for n in ELEMENT_NAMES
                     if n not in ("seal_leakage", "seal_drag", "exchanger_walls", "body_seal"))
    lin_plain, lin_off = steady(load_engine("re1000")), steady(sealed_re1000, elements=names)
    assert lin_plain.to_dict()["piston_amplitude_m"] == lin_off.to_dict()["piston_amplitude_m"]
    assert lin_plain.power_useful == lin_off.power_useful
    lin_on = steady(sealed_re1000)
    assert lin_on.power_seal_leakage > 0 and lin_on.power_useful < lin_plain.power_useful


@pytest.fixture(scope="module")
def kinematic_runs(sealed_re1000):
    """Small stroke (1 mm both bodies, 60 deg, 40 Hz), the linearized model's physics
    (adiabatic spaces, ideal exchangers), 6 cycles, with the seals on and off."""
    runs = {}
    for on in (True, False):
        opt = NodalOptions(mode="kinematic", piston_amplitude=1e-3, displacer_amplitude=1e-3,
                           phase=math.radians(60.0), frequency=40.0, physics="matched",
                           thermal="ideal", seals=on, seal_drag=on, max_cycles=6,
                           stop_at_steady=False, **SMALL_CELLS)
        runs[on] = simulate(sealed_re1000, opt).cycles[-1]
    return runs


def test_linearized_seal_terms_match_the_nodal_ones_at_small_stroke(sealed_re1000,
                                                                    kinematic_runs):
    """The same motion in both solvers: the seals' flow work (the reported loss) and the
    power the leak takes from the bodies through the pressures (the linearized damping;
    nodal: the change of indicated plus spring power), within 3 % and 5 %."""
    w = 2 * math.pi * 40.0
    m = machine(sealed_re1000, "gas,gas_spring,bounce,adiabatic,seal_leakage", "quadrature", 7)
    out = m.evaluate(1e-3, 1.0, math.radians(60.0), w, sealed_re1000.hot_temperature,
                     sealed_re1000.cold_temperature)
    c = seal_leakage_damping(m.par, w, out)
    y = np.array([1e-3 * np.exp(-1j * math.radians(60.0)), 1e-3])
    damping_power = 0.5 * w * w * float(np.real(y.conj() @ c @ y))
    on, off = kinematic_runs[True], kinematic_runs[False]
    nodal_power = (off.power_indicated_w + off.power_springs_w
                   - on.power_indicated_w - on.power_springs_w)
    assert on.power_seal_leakage_w == pytest.approx(out[O.W_seal], rel=0.03)
    assert nodal_power == pytest.approx(damping_power, rel=0.05)
    assert damping_power > out[O.W_seal] > 0  # more than the flow work: the mass in phase


def test_seal_drag_is_couette_and_small(sealed_re1000, kinematic_runs):
    """Sinusoidal motion: ``c w^2 X^2 / 2`` per body in the nodal run, the same in the
    linearized one, against a useful power ~1e6 times larger on the bundled engine."""
    paths = seal_paths(sealed_re1000)
    w, x = 2 * math.pi * 40.0, 1e-3
    expected = 0.5 * w * w * x * x * (paths.piston_drag + paths.rod_drag)
    assert kinematic_runs[True].power_seal_drag_w == pytest.approx(expected, rel=1e-6)
    m = machine(sealed_re1000, "seal_drag", "quadrature", 7)
    assert m.evaluate(x, 1.0, 1.0, w)[O.W_drag] == pytest.approx(expected, rel=1e-12)
    lin = steady(sealed_re1000)
    assert 0 < lin.power_seal_drag < 1e-4 * lin.power_useful


@pytest.fixture(scope="module")
def flexure_cycles():
    """Limit cycles of the flexure engine with its seals and with the springs sealed."""
    e = load_engine(FLEXURE)
    opt = LimitCycleOptions(**SMALL_CELLS)
    return find_limit_cycle(e, options=opt), find_limit_cycle(e.with_changes(seals=Seals()),
                                                              options=opt)


def test_seals_set_the_mean_positions_without_ideal_centering(flexure_cycles):
    """Sealed, the heated working gas holds the piston ~4 mm out on its flexure; with the
    seals the spring charges follow the working gas and the bodies oscillate within
    ~2 mm of their centres (the residue is the seals' pumping, which the working spaces'
    wall heat transfer raises from ~1.5 mm: docs/nodal.md), the periodic state closes its
    energy balance and is stable."""
    seals, sealed = flexure_cycles
    assert seals.status == sealed.status == "ok"
    s, t = seals.summary, sealed.summary
    assert t.piston_mean_position_m > 3e-3
    assert abs(s.piston_mean_position_m) < 0.5 * t.piston_mean_position_m
    assert abs(s.displacer_mean_position_m) < 1e-3
    assert s.bounce_pressure_mean_pa == pytest.approx(s.pressure_mean_pa, rel=3e-3)
    assert abs(s.energy_closure) < 1e-4
    assert seals.stable and s.power_seal_leakage_w > 0

"""The leak past the displacer body: laminar gap flow from the expansion to the compression
space, parallel to heater, regenerator and cooler (docs/physics.md, "Clearance seals";
docs/nodal.md, section 3).

The nodal leak against the annular Poiseuille law at a fixed pressure difference and,
over a cycle, against the law applied to the run's own pressures and temperatures; mass
conserved to round-off; the leak switched off reproduces the sealed engine to the bit in
both solvers; the linearized leak against the nodal one at small stroke, their difference
that of the pressure drops the two solvers compute.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from engine_files import SMALL_CELLS, load_refused
from freepiston import load_engine
from freepiston.linearized.elements import ELEMENT_NAMES
from freepiston.linearized.kernel import O
from freepiston.linearized.solver import machine, steady
from freepiston.nodal import NodalOptions, simulate
from freepiston.nodal import layout as lay
from freepiston.nodal.model import build_model
from freepiston.nodal.reference import evaluate as reference_rhs
from freepiston.nodal.rhs import rhs_into
from freepiston.physics.gas import gas_properties
from freepiston.physics.seals import annular_conductance, body_seal_geometry, seal_paths

BODY = {"seals.body_gap": "30 um", "seals.body_length": "20 mm"}
X, FREQ = 1e-3, 40.0
NO_BODY = ",".join(n for n in ELEMENT_NAMES if n != "body_seal")  # every other element


@pytest.fixture(scope="module")
def leaky():
    return load_engine("re1000", overrides=BODY)


def test_geometry_is_the_body_seal_or_the_open_displacer_gap(leaky):
    d = math.sqrt(4 * leaky.displacer.area / math.pi)
    assert seal_paths(leaky).body == pytest.approx(annular_conductance(d, 30e-6, 0.02),
                                                   rel=1e-14)
    gap = {"displacer_gap.width": "0.24 mm", "displacer_gap.length": "64.46 mm"}
    assert body_seal_geometry(load_engine("re1000", overrides=gap)) is None  # sealed gap
    assert body_seal_geometry(load_engine("re1000", overrides={
        **gap, "displacer_gap.sealed": False})) == pytest.approx((0.24e-3, 64.46e-3))
    assert body_seal_geometry(load_engine("re1000", overrides={
        **gap, **BODY, "displacer_gap.sealed": False})) == pytest.approx((30e-6, 0.02))
    load_refused("re1000", {"seals.body_gap": "30 um"}, r"seals\.body_length")
    load_refused("re1000", {"seals.body_gap": "1 mm", "seals.body_length": "20 mm"},
                 r"seals\.body_gap")


def test_nodal_leak_is_annular_poiseuille_at_a_fixed_pressure_difference(leaky):
    """Bodies at rest, no flow, the expansion space 20 kPa above the rest: the expansion
    space loses ``K rho dp / mu`` (mean density, viscosity at the mean temperature) with its
    own enthalpy, the compression space gains it; the NumPy transcription agrees."""
    model = build_model(leaky, NodalOptions(mode="kinematic", piston_amplitude=0.0,
                                            displacer_amplitude=0.0, frequency=30.0, **SMALL_CELLS))
    y = model.y0.copy()
    n, cv = model.n_cells, model.scal[lay.S_CV]
    p0, dp = leaky.gas.mean_pressure, 2e4
    t_e = y[n] / (y[0] * cv)
    y[0] *= (p0 + dp) / p0  # more mass at the same temperature
    y[n] = y[0] * cv * t_e
    f = rhs_into(0.0, y, model.scal, model.cell, model.ip)
    ref, _ = reference_rhs(0.0, y, model.scal, model.cell, model.ip)
    gas = gas_properties(leaky.gas.species)
    r = gas.gas_constant
    t_c = y[2 * n - 1] / (y[n - 1] * cv)
    rho_e, rho_c = y[0] / model.cell[lay.C_V0, 0], y[n - 1] / model.cell[lay.C_V0, n - 1]
    p_e, p_c = rho_e * r * t_e, rho_c * r * t_c
    mu = float(gas.viscosity(0.5 * (t_e + t_c)))
    flow = seal_paths(leaky).body * 0.5 * (rho_e + rho_c) * (p_e - p_c) / mu
    oc = model.offset("acc")
    assert p_e - p_c == pytest.approx(dp, rel=1e-9)
    assert f[0] == pytest.approx(-flow, rel=1e-9)
    assert f[n - 1] == pytest.approx(flow, rel=1e-9)
    assert f[oc + lay.A_BODY_SEAL] == pytest.approx(flow * (cv * t_e + p_e / rho_e), rel=1e-9)
    assert ref[: 2 * n] == pytest.approx(f[: 2 * n], rel=1e-12, abs=1e-12 * abs(f[n]))
    assert ref[oc + lay.A_BODY_SEAL] == pytest.approx(f[oc + lay.A_BODY_SEAL], rel=1e-12)


@pytest.fixture(scope="module")
def kinematic(leaky):
    """1 mm strokes at 40 Hz in matched physics (the linearized model's assumptions), the
    leak on and off, 6 cycles, the last one recorded."""
    runs = {}
    for on in (True, False):
        runs[on] = simulate(leaky, NodalOptions(
            mode="kinematic", piston_amplitude=X, displacer_amplitude=X,
            phase=math.radians(60.0), frequency=FREQ, physics="matched", body_seal=on,
            max_cycles=6, stop_at_steady=False, record_cycles=1, **SMALL_CELLS))
    return runs


def _pressure_drop(series) -> np.ndarray:
    return series.columns["pressure_expansion_pa"] - series.columns["pressure_compression_pa"]


def test_cycle_leak_is_the_gap_law_on_the_runs_own_states(leaky, kinematic):
    """The enthalpy carried over the recorded cycle is the mean of ``K rho dp/mu c_p T_up``
    evaluated on the recorded pressures and temperatures (sampling: 1e-4)."""
    run = kinematic[True]
    s, gas = run.series, gas_properties(leaky.gas.species)
    t = s.time
    te, tc = s.columns["temperature_expansion_k"], s.columns["temperature_compression_k"]
    pe, pc = s.columns["pressure_expansion_pa"], s.columns["pressure_compression_pa"]
    rho = 0.5 * (pe / te + pc / tc) / gas.gas_constant
    flow = seal_paths(leaky).body * rho * (pe - pc) / gas.viscosity(0.5 * (te + tc))
    mean = np.trapezoid(flow * gas.cp * np.where(flow >= 0, te, tc), t) / (t[-1] - t[0])
    assert run.final.heat_body_seal_w == pytest.approx(mean, rel=1e-4)
    assert run.final.heat_body_seal_w > 0


def test_leak_conserves_the_gas_mass(leaky):
    """Free run from rest, 3 cycles: the working gas's mass to round-off."""
    result = simulate(leaky, NodalOptions(max_cycles=3, stop_at_steady=False, **SMALL_CELLS))
    model = build_model(leaky, NodalOptions(**SMALL_CELLS))
    assert result.final.heat_body_seal_w != 0.0
    assert model.total_mass(result.final_state) == pytest.approx(model.total_mass(model.y0),
                                                                 rel=1e-13)


def test_leak_off_reproduces_the_sealed_engine(leaky):
    """Nodal (``body_seal=False``) and linearized (element off): the engine without the leak
    to the bit; on, the leak raises the heat input and lowers the efficiency."""
    opt = {"max_cycles": 2, "stop_at_steady": False, **SMALL_CELLS}
    plain = simulate(load_engine("re1000"), NodalOptions(**opt)).final
    off = simulate(leaky, NodalOptions(body_seal=False, **opt)).final
    for key in ("piston_amplitude_m", "power_indicated_w", "heat_in_w", "energy_closure"):
        assert getattr(off, key) == getattr(plain, key)
    assert off.heat_body_seal_w == 0.0
    lin_plain, lin_off = steady(load_engine("re1000")), steady(leaky, elements=NO_BODY)
    assert lin_plain.piston_amplitude == lin_off.piston_amplitude
    assert lin_plain.heat_in == lin_off.heat_in
    lin_on = steady(leaky)
    assert lin_on.heat_body_seal > 0 and lin_on.efficiency < lin_plain.efficiency


def test_linearized_leak_matches_the_nodal_one_at_small_stroke(leaky, kinematic):
    """The same motion: the two leaks within 10 % (measured 8.2 %), and their ratio that of
    the pressure-drop amplitudes the two solvers compute (the linearized drop acts on the
    mean volume flow of seed 000's Eq. 10; 10.2 % apart) to 3 % (measured 1.9 %: the
    instantaneous temperatures and densities the nodal flow carries)."""
    m = machine(leaky, "gas,gas_spring,bounce,adiabatic,pressure_drop,gas_inertia,body_seal",
                "quadrature", 7)
    w = 2 * math.pi * FREQ
    out = m.evaluate(X, 1.0, math.radians(60.0), w, leaky.hot_temperature,
                     leaky.cold_temperature)
    run = kinematic[True]
    t, dp = run.series.time, _pressure_drop(run.series)
    nodal_dp = abs(2 / (t[-1] - t[0]) * np.trapezoid(dp * np.exp(-1j * w * t), t))
    lin_dp = abs(complex(out[O.Psi_wl], w * out[O.I_w])) * out[O.Vdot_max]
    ratio = run.final.heat_body_seal_w / out[O.Q_bs]
    assert ratio == pytest.approx(1.0, rel=0.1)
    assert ratio == pytest.approx(nodal_dp / lin_dp, rel=0.03)
    assert kinematic[False].final.heat_body_seal_w == 0.0

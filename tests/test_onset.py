"""The two solvers at vanishing stroke: onset eigenvalues and critical loads agree.

At rest the equivalent linearization is exact, so under the same linear physics the
nodal model's eigenvalue about its equilibrium must be the linearized model's
zero-amplitude eigenvalue. The residual comes from the small inertance the nodal flows
keep (x 0.01 here) and the spread of the mass flow along the circuit.
"""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from engine_files import RE1000_2019
from freepiston import load_engine
from freepiston.linearized.elements import ELEMENT_NAMES
from freepiston.linearized.solver import critical
from freepiston.nodal import NodalOptions
from freepiston.studies.onset import compare_onset, nodal_critical, nodal_onset

MATCHED = "gas,gas_spring,bounce,pressure_drop,load,adiabatic"
# the measured gaps below were taken on the first SPRE sizing (linear design mode), kept as
# a fixture; the bundled spre is now sized with every element on
SPRE_SEED = str(Path(__file__).parent / "data" / "spre_seed_sizing.toml")
ENGINES = [RE1000_2019, pytest.param(SPRE_SEED, id="spre_seed_sizing")]
SEALED = {"physics": "matched", "leak_time_constant": math.inf, "inertance_scale": 0.01}


@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("thermal", ["ideal", "isothermal"])
def test_onset_modes_agree_under_matched_physics(engine, thermal):
    elements = MATCHED if thermal == "ideal" else "none"
    cmp = compare_onset(load_engine(engine), elements, NodalOptions(thermal=thermal, **SEALED))
    assert cmp.eigenvalue_difference < 0.008  # measured 0.003 (re1000), 0.0056 (spre)
    assert abs(cmp.frequency_difference) < 0.007
    assert abs(cmp.linearized.stroke_ratio / cmp.nodal.stroke_ratio - 1.0) < 0.008
    assert abs(cmp.linearized.phase_deg - cmp.nodal.phase_deg) < 0.8


def test_onset_residual_vanishes_with_the_inertance():
    """The gap at rest is the flows' inertance: it shrinks as the inertance goes to zero."""
    spre = load_engine(SPRE_SEED)
    gaps = [compare_onset(spre, MATCHED, NodalOptions(**{**SEALED, "inertance_scale": s}))
            .eigenvalue_difference for s in (0.1, 0.01, 0.001)]
    assert gaps[0] > 2.0 * gaps[1] > 2.0 * gaps[2]


def test_nodal_and_linearized_critical_loads_agree():
    """The load at which the machine at rest starts by itself (Hopf point), both solvers."""
    spre = load_engine(SPRE_SEED)
    opts = NodalOptions(thermal="isothermal", **SEALED)
    value, mode = nodal_critical(spre, "load.resistance", (1.2, 2.5), opts)
    lin = critical(spre, "load.resistance", "none")
    assert value == pytest.approx(lin.value, rel=0.012)  # measured 0.8 %
    assert mode.growth_rate == pytest.approx(0.0, abs=1e-6)
    assert mode.frequency_hz == pytest.approx(lin.omega / (2 * math.pi), rel=0.007)


def test_centering_leak_damps_the_onset():
    """A leak open at every position (the centering port at small stroke) is a loss: it
    lowers the growth rate at rest, which is why it is not part of matched physics."""
    spre = load_engine(SPRE_SEED)
    sealed = nodal_onset(spre, NodalOptions(**SEALED))
    leaky = nodal_onset(spre, NodalOptions(**{**SEALED, "leak_time_constant": 0.1}))
    assert leaky.growth_rate < sealed.growth_rate - 5.0


@pytest.mark.parametrize("engine", ENGINES)
def test_gas_inertia_element_is_the_nodal_flow_inertia(engine):
    """The nodal flows with their full inertance against the linearized gas_inertia element
    (one lumped I_w on V_w): the onset modes agree; without the element they do not."""
    eng = load_engine(engine)
    opts = NodalOptions(**{**SEALED, "inertance_scale": 1.0})
    with_it = compare_onset(eng, MATCHED + ",gas_inertia", opts)
    without = compare_onset(eng, MATCHED, opts)
    assert with_it.eigenvalue_difference < 0.008  # measured 0.002 (re1000), 0.0035 (spre)
    assert without.eigenvalue_difference > 5.0 * with_it.eigenvalue_difference


@pytest.mark.parametrize("engine", ENGINES)
def test_thermal_lag_brings_the_full_models_together_at_rest(engine):
    """Full physics at rest: the nodal model's finite gas-to-matrix heat transfer (16
    regenerator cells, converged) shifts frequency, phase and growth; the linearized
    thermal_lag element (regenerator lag, exchanger gas relaxation) follows it, the seed's
    model (isothermal exchanger gas, ideal regenerator at first order) does not. The gas
    spaces' wall heat transfer is off in both (the linearized model has it for the springs
    only, at the eigenvalue's frequency: docs/linearized.md, Section 4d)."""
    eng = load_engine(engine)
    grid = NodalOptions(regenerator_cells=16, wall_heat_transfer=False)
    every = ",".join(name for name in ELEMENT_NAMES if name != "wall_heat_transfer")
    nodal = nodal_onset(eng, grid)
    best = compare_onset(eng, every, grid)
    seed = compare_onset(eng, "seed", grid)
    assert abs(best.frequency_difference) < 0.05  # measured -3.4 % (re1000), -2.4 % (spre)
    assert abs(best.linearized.phase_deg - nodal.phase_deg) < 3.0  # 1.9, 2.1 deg
    assert abs(seed.frequency_difference) > 0.10  # +12.8 %, +46 %
    assert abs(seed.linearized.phase_deg - nodal.phase_deg) > 15.0


def test_relaxing_exchanger_gas_spans_isothermal_to_adiabatic():
    from freepiston.linearized import parameters as P  # noqa: N812
    from freepiston.linearized.kernel import regenerator_lag_terms, relaxing_volume
    from freepiston.linearized.solver import machine

    par = machine(load_engine(RE1000_2019), "all").par
    v, t, p0, w, gam = 1e-4, 500.0, 7e6, 190.0, par[P.GAMMA]
    assert relaxing_volume(v, t, p0, 1e12, w, par) == pytest.approx(v / t, rel=1e-8)
    assert relaxing_volume(v, t, p0, 1e-12, w, par) == pytest.approx(v / (gam * t), rel=1e-8)
    lossy = relaxing_volume(v, t, p0, 30.0, w, par)
    assert lossy.imag < 0.0 and v / (gam * t) < lossy.real < v / t
    # no heat exchange with the matrix: most of the displacer's drive k_d vanishes (82 %)
    th, tk = 2.0 * 300.0, 300.0
    kd = par[P.AD] / th - (par[P.AD] - par[P.AR]) / tk
    dkp, dkd, _ = regenerator_lag_terms(par, 1.0 + 0j, th, tk, th, tk, par[P.GAMMA],
                                       par[P.GAMMA])
    assert abs((kd + dkd).real) < 0.25 * abs(kd) and dkp.real < 0.0


def test_cli_onset_json_and_critical(capsys):
    import json

    from freepiston.cli import main

    rc = main(["onset", SPRE_SEED, "--physics", "matched", "--elements", "seed", "--json",
               "--critical", "load.resistance", "--from", "1 ohm", "--to", "4 ohm"])
    assert rc == 0
    data = json.loads(capsys.readouterr().out)
    assert set(data) >= {"linearized", "nodal", "frequency_difference", "critical"}
    assert data["critical"]["unit"] == "ohm" and 1.0 < data["critical"]["nodal"] < 4.0
    assert main(["onset", RE1000_2019]) == 0
    assert "starts by itself" in capsys.readouterr().out


def test_bundled_spre_starts_at_its_design_load_in_both_solvers(capsys):
    """Full physics at rest (the README's example): both solvers find the load below which
    the engine does not start by itself, and the design load 1.66 ohm lies above it."""
    import json

    from freepiston.cli import main

    assert main(["onset", "spre", "--json", "--critical", "load.resistance", "--from", "1 ohm",
                 "--to", "4 ohm"]) == 0
    data = json.loads(capsys.readouterr().out)
    for solver in ("linearized", "nodal"):
        assert 1.0 < data["critical"][solver] < 1.66, solver
        assert data[solver]["growth_rate_per_s"] > 0.0  # at 1.66 ohm


def test_cli_onset_bad_input_names_the_field(capsys):
    from freepiston.cli import main

    assert main(["onset", "spre", "--critical", "load.resistance"]) == 2
    assert "--from/--to" in capsys.readouterr().err
    assert main(["onset", "spre", "--critical", "load.resistance", "--from", "3 ohm",
                 "--to", "4 ohm"]) == 2  # no sign change in the bracket: said, not raised
    assert "does not change sign" in capsys.readouterr().err

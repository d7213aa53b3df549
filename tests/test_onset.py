"""The two solvers at vanishing stroke: onset eigenvalues and critical loads agree.

At rest the equivalent linearization is exact, so under the same linear physics the
nodal model's eigenvalue about its equilibrium must be the linearized model's
zero-amplitude eigenvalue. The residual comes from the small inertance the nodal flows
keep (x 0.01 here) and the spread of the mass flow along the circuit.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from engine_files import RE1000_2019
from freepiston import load_engine
from freepiston.linearized import parameters as P  # noqa: N812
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


# engine, the bound on the onset phase difference (deg) and on the growth-rate
# difference (relative to the nodal one): measured 3.7 deg, 4.6 % (re1000_2019; 3.9 deg,
# 0.3 % on one circuit flow, without passage_flows); 11.5 deg, 14 % (spre_seed_sizing,
# whose strong lag, w tau_r = 7.8, parts the two: 2.2 deg and 22 % with the friction 1000
# times smaller in both; each passage at its own flow leaves it as it is)
LAG_BOUNDS = [(RE1000_2019, 5.0, 0.05), pytest.param(SPRE_SEED, 12.5, 0.2, id="spre_seed_sizing")]
EVERY_BUT_WALLS = ",".join(name for name in ELEMENT_NAMES if name != "wall_heat_transfer")


@pytest.mark.parametrize(("engine", "phase_bound", "growth_bound"), LAG_BOUNDS)
def test_thermal_lag_brings_the_full_models_together_at_rest(engine, phase_bound,
                                                             growth_bound):
    """Full physics at rest: the nodal model's finite gas-to-matrix heat transfer (16
    regenerator cells, converged) shifts frequency, phase and growth; the linearized
    thermal_lag element (regenerator lag, exchanger gas relaxation) follows it, the seed's
    model (isothermal exchanger gas, ideal regenerator at first order) does not. The gas
    spaces' wall heat transfer is off in both (the linearized model has it for the springs
    only, at the eigenvalue's frequency: docs/linearized.md, Section 4d)."""
    eng = load_engine(engine)
    grid = NodalOptions(regenerator_cells=16, wall_heat_transfer=False)
    nodal = nodal_onset(eng, grid)
    best = compare_onset(eng, EVERY_BUT_WALLS, grid)
    seed = compare_onset(eng, "seed", grid)
    assert abs(best.frequency_difference) < 0.04  # measured -2.6 % (re1000), -1.6 % (spre)
    assert abs(best.linearized.phase_deg - nodal.phase_deg) < phase_bound
    assert abs(best.linearized.growth_rate / nodal.growth_rate - 1.0) < growth_bound
    assert abs(seed.frequency_difference) > 0.10  # +12.8 %, +46 %
    assert abs(seed.linearized.phase_deg - nodal.phase_deg) > 15.0


@pytest.mark.parametrize("engine", [RE1000_2019, pytest.param(SPRE_SEED, id="spre_seed_sizing"),
                                    "re1000", "spre"])
def test_thermal_lag_gives_the_nodal_gas_response(engine):
    """The working gas's pressure per unit motion of each body at rest, the bodies'
    dynamics aside (:func:`freepiston.nodal.pressure_response`, 16 regenerator cells): the
    linearized ``P_p``, ``P_d`` with the regenerator's profile integrated
    (``kernel.regenerator_transfer``) against the nodal working spaces' mean, at half and at
    the onset frequency. Measured within 1.8 % and 0.7 deg on all four; the seed's model
    (isothermal exchanger gas, ideal regenerator) 19 % to 315 % off for the displacer."""
    from freepiston.linearized.kernel import O
    from freepiston.linearized.solver import machine
    from freepiston.nodal import pressure_response

    eng = load_engine(engine)
    grid = NodalOptions(regenerator_cells=16, wall_heat_transfer=False)
    f0 = nodal_onset(eng, grid).frequency_hz
    for f in (0.5 * f0, f0):
        nodal = pressure_response(eng, f, grid)
        for elements in (EVERY_BUT_WALLS, "seed"):
            m = machine(eng, elements)
            o = m.evaluate(1e-12 * m.x_ref, 1.0, 0.0, 2.0 * math.pi * f)
            ratios = {"piston": complex(o[O.P_p], o[O.P_p_im]) / nodal.mean("piston"),
                      "displacer": complex(o[O.P_d], o[O.P_d_im]) / nodal.mean("displacer")}
            if elements == "seed":
                if f == f0:
                    assert abs(ratios["displacer"] - 1.0) > 0.15
                continue
            for body, z in ratios.items():
                assert abs(abs(z) - 1.0) < 0.025, (body, f)
                assert abs(math.degrees(math.atan2(z.imag, z.real))) < 1.0, (body, f)


@pytest.mark.parametrize("engine", ["re1000", "spre"])
def test_passage_flows_give_the_nodal_pressure_drop(engine):
    """The exchangers' drop ``p_e - p_c`` per unit motion of each body at rest against the
    nodal model's (:func:`freepiston.nodal.pressure_response`, 16 regenerator cells), at
    half and at the onset frequency: each passage at its own first-order flow and
    temperature (``passage_flows``) measured within 1.5 % and 3.9 deg on both engines; one
    circuit flow (seed 000 Eq. 10) 2 % to 14 % low and 2.3 to 9.0 deg off."""
    from freepiston.linearized.kernel import O
    from freepiston.linearized.solver import machine
    from freepiston.nodal import pressure_response

    eng = load_engine(engine)
    grid = NodalOptions(regenerator_cells=16, wall_heat_transfer=False)
    circuit = ",".join(n for n in EVERY_BUT_WALLS.split(",") if n != "passage_flows")
    f0 = nodal_onset(eng, grid).frequency_hz
    for f in (0.5 * f0, f0):
        nodal = pressure_response(eng, f, grid)
        for elements in (EVERY_BUT_WALLS, circuit):
            m = machine(eng, elements)
            o = m.evaluate(1e-12 * m.x_ref, 1.0, 0.0, 2.0 * math.pi * f)
            for body, key in (("piston", "DP_p"), ("displacer", "DP_d")):
                lumped = complex(o[getattr(O, key)], o[getattr(O, f"{key}_im")])
                z = lumped / (getattr(nodal, f"expansion_{body}")
                              - getattr(nodal, f"compression_{body}"))
                phase = abs(math.degrees(math.atan2(z.imag, z.real)))
                if elements == circuit:
                    assert abs(z) < 0.985 and phase > 2.0, (body, f)
                else:
                    assert abs(abs(z) - 1.0) < 0.02, (body, f)
                    assert phase < 4.5, (body, f)


def test_relaxing_exchanger_gas_spans_isothermal_to_adiabatic():
    from freepiston.linearized.kernel import relaxing_volume
    from freepiston.linearized.solver import machine

    par = machine(load_engine(RE1000_2019), "all").par
    v, t, p0, w, gam = 1e-4, 500.0, 7e6, 190.0, par[P.GAMMA]
    assert relaxing_volume(v, t, p0, 1e12, w, par) == pytest.approx(v / t, rel=1e-8)
    assert relaxing_volume(v, t, p0, 1e-12, w, par) == pytest.approx(v / (gam * t), rel=1e-8)
    lossy = relaxing_volume(v, t, p0, 30.0, w, par)
    assert lossy.imag < 0.0 and v / (gam * t) < lossy.real < v / t


def _regenerator_par(film_scale: float):
    from freepiston.linearized.solver import machine

    par = machine(load_engine(RE1000_2019), "all").par.copy()
    par[P.KAR] *= film_scale
    return par


def test_regenerator_transfer_limits():
    """Isothermal matrix: the gas stored at the log-mean temperature, the flow through
    unchanged; no heat exchange: the volume flow through unchanged (q T constant) and the
    gas compressed adiabatically, seen at the hot face."""
    from freepiston.linearized.kernel import regenerator_transfer

    th, tk, p0, w = 873.0, 298.0, 7e6, 190.0
    t_log = (th - tk) / np.log(th / tk)
    iso = _regenerator_par(1e12)
    iso[P.CMAT] = 0.0  # a matrix of unlimited heat capacity
    alpha, beta = regenerator_transfer(iso, p0, 0.0, w, th, tk, t_log)
    assert alpha == pytest.approx(1.0, abs=1e-6)
    assert beta == pytest.approx(-iso[P.VR] / t_log, rel=1e-6)
    ada = _regenerator_par(0.0)
    alpha, beta = regenerator_transfer(ada, p0, 0.0, w, th, tk, t_log)
    assert alpha == pytest.approx(tk / th, rel=1e-12)
    assert beta == pytest.approx(-ada[P.VR] / (ada[P.GAMMA] * th), rel=1e-12)
    # with thermal_lag off the regenerator is isothermal whatever its film
    off = ada.copy()
    off[P.F_THERMAL_LAG] = 0.0
    assert regenerator_transfer(off, p0, 0.0, w, th, tk, t_log) == (1.0, -off[P.VR] / t_log)


def test_regenerator_transfer_integrates_its_profile():
    """The segments' exact solutions against a fine integration of the same ODE
    (dq/ds = -(A/T') f p'/p0 - g q in s = ln T, local film), at a lag of the engine's
    order (w tau about 1 at the hot end)."""
    from scipy.integrate import solve_ivp

    from freepiston.linearized.kernel import lag_fraction, regenerator_transfer

    th, tk, p0, w, m_mean = 873.0, 298.0, 7e6, 190.0, 0.0
    par = _regenerator_par(0.05)
    n = 4000  # the film per unit length at T: KAR (T/TRN)^KEXR at rest (Nu constant)
    nu = (1.0 + 0.0) * par[P.POR] ** par[P.NUB]
    length_film = nu * par[P.KAR]
    c_m = par[P.CMAT]

    def lag(t):
        ua = length_film / n * (t / par[P.TRN]) ** par[P.KEXR]
        ua = ua / (1.0 + ua * n / (1j * w * c_m))
        return lag_fraction(par[P.VR] / n, t, p0, ua, w, par)

    def rhs(s, y, pressure):
        t = np.exp(s)
        g = lag(t)
        f = 1.0 - (1.0 - 1.0 / par[P.GAMMA]) * g
        q = y[0] + 1j * y[1]
        dq = -(par[P.VR] / (th - tk)) * f * pressure - g * q
        return [dq.real, dq.imag]

    def through(q0, pressure):
        sol = solve_ivp(rhs, (np.log(tk), np.log(th)), [q0.real, q0.imag], args=(pressure,),
                        rtol=1e-10, atol=1e-16)
        return sol.y[0, -1] + 1j * sol.y[1, -1]

    t_log = (th - tk) / np.log(th / tk)
    alpha, beta = regenerator_transfer(par, p0, m_mean, w, th, tk, t_log)
    assert abs(lag(th)) > 0.3  # a real lag, not a limit
    assert alpha == pytest.approx(through(1.0 + 0j, 0.0), rel=2e-3)
    assert beta == pytest.approx(through(0j, 1.0), rel=2e-3)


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

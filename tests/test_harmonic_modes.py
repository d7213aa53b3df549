"""Harmonic balance in the other operating modes and physics (docs/harmonic.md, section 1b):
``driven_pressure`` against the nodal model stepped to its periodic state in the same mode,
``matched`` physics (ideal centering as a constraint) against the nodal stepping with its
once-per-cycle re-centering and against the linearized model near onset, and the folds
that ``sweep --method harmonic`` finds between its points (small models)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import freepiston as fp
from engine_files import RE1000_2019, SMALL_CELLS, SMALL_CELLS_ARGS, coarse_engine
from freepiston.cli import main
from freepiston.harmonic import HarmonicOptions, find_periodic_state
from freepiston.harmonic.continuation import FieldProblem, next_on_branch
from freepiston.harmonic.core import solve
from freepiston.linearized.solver import critical, steady
from freepiston.nodal import NodalOptions, simulate
from freepiston.physics.correlations import pressure_drop_coefficients
from freepiston.results import PERIODIC
from freepiston.studies.validation import MATCHED_ELEMENTS

FIGURES = ("frequency_hz", "piston_amplitude_m", "displacer_amplitude_m", "power_indicated_w",
           "heat_in_w")
COLD = {"heater.wall_temperature": "450 K"}  # the displacer alone does not run away


@pytest.fixture(scope="module")
def cold_re1000() -> fp.Engine:
    return fp.load_engine("re1000", overrides=COLD)


def drive(engine: fp.Engine) -> float:
    return 0.03 * engine.gas.mean_pressure


def test_driven_pressure_agrees_with_stepping(cold_re1000):
    """Piston locked, the gas-spring pressure driven by 3 % of the mean pressure at the
    default frequency: the forced displacer response by harmonic balance is the periodic
    state the nodal model reaches by stepping in the same mode."""
    state = find_periodic_state(cold_re1000, HarmonicOptions(
        harmonics=8, mode="driven_pressure", drive_pressure=drive(cold_re1000), **SMALL_CELLS))
    assert state.status == "ok", state.message
    stepped = simulate(cold_re1000, NodalOptions(mode="driven_pressure",
                                                 drive_pressure=drive(cold_re1000), **SMALL_CELLS))
    assert stepped.status == PERIODIC, stepped.message
    a, b = state.summary, stepped.final
    assert a.frequency_hz == pytest.approx(b.frequency_hz, rel=1e-6)  # the drive's
    assert a.piston_amplitude_m == 0.0 == b.piston_amplitude_m
    assert a.displacer_amplitude_m == pytest.approx(b.displacer_amplitude_m, rel=1e-4)
    assert a.displacer_amplitude_m > 1e-3  # a response, not the rest state
    # the mean position is what the stepping settles last (its steady test reads the
    # cycle's figures): to 1 %
    assert a.displacer_mean_position_m == pytest.approx(b.displacer_mean_position_m, rel=1e-2)
    assert a.heat_in_w == pytest.approx(b.heat_in_w, rel=1e-3)
    assert a.power_indicated_w == pytest.approx(b.power_indicated_w, rel=3e-3)
    # a prescribed drive has no phase mode; the forced response is stable here
    assert math.isnan(state.floquet.phase.real) and state.stable


def test_driven_pressure_command_has_the_keys_of_the_free_mode(capsys):
    args = ["periodic", "re1000", *SMALL_CELLS_ARGS, "--set", "heater.wall_temperature=450 K",
            "--harmonics", "4", "--no-stability", "--json"]
    assert main([*args, "--mode", "driven_pressure", "--drive-pressure", "210 kPa"]) == 0
    driven = json.loads(capsys.readouterr().out)["harmonic_balance"]
    assert driven["status"] == "ok" and driven["settings"]["mode"] == "driven_pressure"
    assert driven["settings"]["drive_pressure"] == pytest.approx(2.1e5)
    assert main(args) == 0  # the free mode: the engine stalls, but the keys are the same
    free = json.loads(capsys.readouterr().out)["harmonic_balance"]
    assert set(driven) == set(free)
    assert main([*args, "--mode", "driven_pressure", "--phase", "30"]) == 2
    err = capsys.readouterr().err
    assert "--phase" in err and "driven_pressure" in err and "Traceback" not in err


def test_prescribed_motion_is_in_the_cycle_summary():
    """The bodies a prescribed motion moves are no unknowns; the cycle's summary reads
    their motion all the same (amplitudes, phase), as the stepping's does."""
    state = find_periodic_state(fp.load_engine("re1000"), HarmonicOptions(
        harmonics=4, mode="kinematic", frequency=30.0, piston_amplitude=0.008,
        displacer_amplitude=0.007, phase=math.radians(50.0), stability=False, **SMALL_CELLS))
    assert state.status == "ok", state.message
    c = state.summary
    assert c.piston_amplitude_m == pytest.approx(0.008, rel=1e-9)
    assert c.displacer_amplitude_m == pytest.approx(0.007, rel=1e-9)
    assert c.phase_deg == pytest.approx(50.0, abs=1e-7)
    assert c.frequency_hz == pytest.approx(30.0, rel=1e-12)


# --- matched physics ------------------------------------------------------------------------


@pytest.fixture(scope="module")
def matched_options() -> HarmonicOptions:
    return HarmonicOptions(harmonics=8, physics="matched", friction_scale=2.0,
                           regenerator_cells=2)


@pytest.fixture(scope="module")
def matched(matched_options):
    """The 2019 RE-1000 under matched physics with its friction doubled (with the file's it
    grows into its stops, as the linearized model says), 2 regenerator cells."""
    state = find_periodic_state(fp.load_engine(RE1000_2019), matched_options)
    assert state.status == "ok", state.message
    return state


def test_matched_agrees_with_stepping_and_its_recentering(matched):
    """Ideal centering re-charges the springs once per cycle until the bodies' mean
    positions vanish; its fixed point is the constraint that harmonic balance solves
    with the charges as unknowns: the same charges, the same cycle."""
    stepped = simulate(fp.load_engine(RE1000_2019), NodalOptions(
        physics="matched", friction_scale=2.0, regenerator_cells=2, max_cycles=300))
    assert stepped.status == PERIODIC, stepped.message
    charges = stepped.settings["spring_charge_pressures_pa"]
    assert matched.spring_charges.keys() == charges.keys() == {"gas_spring", "bounce_space"}
    for name, value in charges.items():
        assert matched.spring_charges[name] == pytest.approx(value, rel=1e-5)
    # the charges moved: the file's charge does not centre the bodies
    file_charge = fp.load_engine(RE1000_2019).gas.mean_pressure
    assert abs(matched.spring_charges["bounce_space"] / file_charge - 1.0) > 1e-3
    a, b = matched.summary, stepped.final
    assert abs(a.piston_mean_position_m) < 1e-12 and abs(a.displacer_mean_position_m) < 1e-12
    for key in FIGURES:
        assert getattr(a, key) == pytest.approx(getattr(b, key), rel=2e-4), key
    assert matched.to_dict()["spring_charge_pressures_pa"] == matched.spring_charges
    assert matched.stable  # Floquet multipliers with the charges held


def test_matched_meets_the_linearized_model_near_onset():
    """Near onset (heater 5 % above the linearized model's critical temperature, pressure
    drop doubled) the cycle is small, the equivalent linearization exact in the limit:
    frequency, stroke ratio and phase of harmonic balance under matched physics meet the
    linearized model's steady state; the amplitudes, which grow like the square root of
    the distance to the Hopf point, to the difference of the two critical temperatures."""
    base = fp.load_engine(RE1000_2019)
    laminar, turbulent = pressure_drop_coefficients(base)
    doubled = {"pressure_drop.laminar": 2 * laminar, "pressure_drop.turbulent": 2 * turbulent}
    t_crit = critical(fp.load_engine(RE1000_2019, overrides=doubled), "heater.wall_temperature",
                      MATCHED_ELEMENTS, bracket=(400.0, 900.0)).value
    engine = fp.load_engine(RE1000_2019, overrides={**doubled,
                                                    "heater.wall_temperature": 1.05 * t_crit})
    lin = steady(engine, MATCHED_ELEMENTS).to_dict()
    hb = find_periodic_state(engine, HarmonicOptions(harmonics=4, physics="matched",
                                                     regenerator_cells=2, stability=False))
    assert lin["status"] == "ok" and hb.status == "ok", hb.message
    got = hb.to_dict()
    assert got["displacer_amplitude_m"] < 0.1 * engine.displacer.stroke_limit  # small
    assert got["frequency_hz"] == pytest.approx(lin["frequency_hz"], rel=5e-3)
    assert got["stroke_ratio"] == pytest.approx(lin["stroke_ratio"], rel=5e-3)
    assert got["phase_deg"] == pytest.approx(lin["phase_deg"], abs=0.5)
    for key in ("piston_amplitude_m", "displacer_amplitude_m"):
        assert got[key] == pytest.approx(lin[key], rel=0.1), key


def test_matched_command_reports_the_charges(capsys):
    assert main(["periodic", RE1000_2019, "--physics", "matched", "--harmonics", "3",
                 "--set", "solver.regenerator_cells=2", "--set", "pressure_drop.laminar=7e6",
                 "--set", "pressure_drop.turbulent=6e9", "--no-stability", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)["harmonic_balance"]
    assert data["settings"]["physics"] == "matched"
    assert set(data["spring_charge_pressures_pa"]) == {"gas_spring", "bounce_space"}


# --- folds between the points of a sweep ------------------------------------------------------


SPRE = HarmonicOptions(harmonics=4, stability=False, max_warmup_cycles=20)  # on 1/4/1 cells


@pytest.fixture(scope="module")
def spre_step():
    """spre from 1.0 ohm down to 0.9 ohm: the large cycle turns back at a fold between."""
    at = lambda r: coarse_engine("spre", {"load.resistance": r})  # noqa: E731
    start = find_periodic_state(at(1.0), SPRE)
    assert start.status == "ok", start.message
    return start, next_on_branch(at(0.9), "load.resistance", start, 1.0, 0.9, SPRE)


def test_fold_between_sweep_points_is_found_and_is_a_turning_point(spre_step):
    """The step reports the fold and leaves the branch; the fold is a turning point: there
    the Jacobian of the equations in the unknowns is singular (its smallest singular value
    a thousandth of that at the regular cycle of 1.0 ohm), and just below it no cycle is
    found from it (Newton fails, or falls to the rest state)."""
    start, step = spre_step
    # no cycle at 0.9 ohm from a cold start (the free run comes to rest; its budget is cut
    # short here, so the status may be not_converged instead of stall)
    assert not step.same_branch and step.state.status in ("stall", "not_converged")
    assert len(step.folds) == 1 and step.events[0].startswith("fold:")
    assert "another branch" in step.events[-1]
    fold = step.folds[0]
    r_fold = fold.parameter
    assert 0.9 < r_fold < 1.0
    problem = FieldProblem(coarse_engine("spre", {"load.resistance": 1.0}), "load.resistance",
                           1.0, SPRE)

    def smallest_singular_value(state) -> float:
        hb = problem(state.parameter if state.parameter is not None else 1.0)
        jac = hb.jacobian(hb.pack(state.coefficients, 2.0 * math.pi / state.period))
        return float(np.linalg.svd(jac.toarray(), compute_uv=False)[-1])

    assert smallest_singular_value(fold) < 1e-3 * smallest_singular_value(start)
    below = solve(problem(0.99 * r_fold), fold.coefficients, 2.0 * math.pi / fold.period,
                  SPRE.tolerance, SPRE.max_iterations)
    floor = SPRE.stall_fraction * problem.first.displacer_limit
    assert not below.ok or problem.amplitude(
        problem(0.99 * r_fold).pack(below.coefficients, below.omega), 0.99 * r_fold) < floor


def test_sweep_reports_folds_and_branches(spre_step, tmp_path):
    """The rows of the harmonic method carry the fold and the branch numbers; the summary
    names the fold and the points of each branch, and the plots mark it."""
    from freepiston.studies.plots import plot_sweep
    from freepiston.studies.summary import fold_lines
    from freepiston.studies.sweep import fold_values

    _, step = spre_step
    rows = [{"index": 0, "method": "harmonic", "value": 1.0, "status": "ok", "branch": 1.0,
             "folds": "", "events": "", "piston_amplitude_m": 1e-3,
             "displacer_amplitude_m": 1.5e-3, "power_indicated_w": 300.0},
            {"index": 1, "method": "harmonic", "value": 0.9, "status": step.state.status,
             "branch": None, "folds": ";".join(repr(f.parameter) for f in step.folds),
             "events": "; ".join(step.events)}]
    assert fold_values(rows[1]) == [step.folds[0].parameter]
    lines = fold_lines(rows, "ohm")
    assert lines[0].startswith(f"  fold at {step.folds[0].parameter:.8g} ohm (between points "
                               "0 and 1")
    assert lines[-1] == "  branch 1: points 0"
    paths = plot_sweep(rows, tmp_path, param="load.resistance", unit="ohm",
                       stroke_limits=(0.01, 0.01), methods=("harmonic",))
    assert all(p.stat().st_size > 0 for p in paths)


def test_hopf_point_of_the_branch_against_the_onset_at_rest():
    """spre's small cycles (past the fold) shrink into the rest state at the branch's Hopf
    point, below the onset's critical resistance (1.301 ohm). Measured reasons
    (docs/harmonic.md, section 7): the rest state is not unique (no static conduction in
    spre's regenerator: its temperatures at rest are free, zero eigenvalues), and the
    vanishing cycle selects regenerator temperatures well below the nominal profile the
    onset linearizes at; at that mean state the growth rate at rest is much nearer zero.
    What remains is the describing function of the kinks at zero flow, which does not
    become the central-difference slope as the amplitude vanishes (the kinks are
    homogeneous: the cycle's shape, not its size, is what they see)."""
    from freepiston.harmonic.arclength import ArcOptions, trace
    from freepiston.harmonic.continuation import HOPF_FRACTION
    from freepiston.nodal.onset import dominant_mode, mode_at_rest

    # from the large cycle at 1.2 ohm (a cold start near the fold may land on the small
    # cycles, which are periodic states too), down through the fold (0.956 ohm at N = 4)
    # and up the small cycles' branch
    engine = coarse_engine("spre", {"load.resistance": 1.2})
    start = find_periodic_state(engine, SPRE)
    assert start.status == "ok", start.message
    problem = FieldProblem(engine, "load.resistance", 1.2, SPRE)
    floor = HOPF_FRACTION * problem.first.displacer_limit
    u0 = problem(1.2).pack(start.coefficients, 2.0 * math.pi / start.period)
    assert problem.amplitude(u0, 1.2) > 0.1 * problem.first.displacer_limit  # the large one
    arc = trace(problem, u0, 1.2, (0.9, 1.4), -1.0, ArcOptions(tolerance=SPRE.tolerance),
                lambda u, p: "rest" if problem.amplitude(u, p) < floor else None,
                problem.fundamental)
    assert [p.kind for p in arc.points if p.kind] == ["fold", "event"], arc.message
    end = arc.points[-1]
    r_end = end.parameter
    assert problem.amplitude(end.u, r_end) < 1e-3 * problem.first.displacer_limit
    assert 1.15 < r_end < 1.301  # past the 1e-3 amplitude floor, short of the onset
    onset = mode_at_rest(coarse_engine("spre", {"load.resistance": r_end}), NodalOptions())
    assert onset.eigenvalue.real < 0.0  # the nominal rest is still stable there
    hb, system = problem(r_end), problem.system(r_end)
    c, _ = hb.unpack(end.u)
    nominal = system.y_initial[system.active] / hb.system.s
    names = system.names()
    matrix = [i for i, name in enumerate(names) if name.startswith("Tm_")]
    offsets = (c[0] - nominal)[matrix] * hb.system.s[matrix]
    assert np.max(np.abs(offsets)) > 5.0  # K: the vanishing cycle's regenerator
    jac = hb.system.jacobian(np.zeros(1), c[:1])[0]
    values = np.linalg.eigvals(jac)
    at_mean = values[dominant_mode(values, system.frequency_estimate)].real
    assert onset.eigenvalue.real < at_mean < 0.0
    assert abs(at_mean) < 0.7 * abs(onset.eigenvalue.real)
    rest = np.linalg.eigvals(jac)  # the degenerate rest: zero eigenvalues
    assert np.sum(np.abs(rest) < 1e-9 * np.max(np.abs(rest))) >= 1


# --- every mode and physics on the bundled engine, whose full model has more states -------

@pytest.mark.parametrize("settings", [
    dict(physics="matched"),
    dict(mode="kinematic", thermal="isothermal", friction_scale=0.0, inertance_scale=1e-2,
         conduction=False),
    dict(mode="kinematic", thermal="ideal", friction_scale=0.0, inertance_scale=1e-2,
         conduction=False),
    dict(mode="driven_pressure", drive_pressure=2.1e5),
], ids=["matched", "isothermal", "ideal", "driven_pressure"])
def test_every_mode_of_the_bundled_engine_closes_its_energy(settings):
    """The bundled re1000 has wall heat transfer in its springs (their entropy factors are
    states of the full model, not of these): each mode's periodic state is read in its own
    model's layout, so its cycle integrals close the gas's first law (they read a
    neighbouring state's when the full model's layout was used: matched physics then
    reported no indicated power)."""
    cold = {"heater.wall_temperature": 450.0} if settings.get("mode") == "driven_pressure" \
        else {}
    engine = fp.load_engine("re1000", overrides={"load.damping": 700.0, **cold})
    state = find_periodic_state(engine, HarmonicOptions(harmonics=4, stability=False,
                                                        **SMALL_CELLS, **settings))
    assert state.status == "ok", state.message
    s = state.summary
    assert abs(s.energy_closure) < 1e-6
    assert abs(s.power_indicated_w) > 1.0
    assert s.power_indicated_w == pytest.approx(s.power_expansion_w + s.power_compression_w,
                                                rel=1e-12)


def test_matched_physics_along_a_branch_and_at_a_target(capsys):
    """Matched physics (the spring charges unknowns) through continuation and operating
    targets: each continued state is the independent solve at its load, and the load
    solved for a stroke gives that stroke, with the charges that centre the bodies."""
    from freepiston.harmonic import continue_periodic_states
    engine = fp.load_engine("re1000")
    opt = HarmonicOptions(harmonics=4, physics="matched", stability=False, **SMALL_CELLS)
    states = continue_periodic_states(engine, "load.damping", [650.0, 750.0], opt)
    assert [s.status for s in states] == ["ok", "ok"]
    for state in states:
        alone = find_periodic_state(fp.load_engine(
            "re1000", overrides={"load.damping": state.parameter}), opt)
        for key in ("power_indicated_w", "piston_amplitude_m", "frequency_hz"):
            assert getattr(state.summary, key) == pytest.approx(getattr(alone.summary, key),
                                                                rel=1e-6), key
        assert state.spring_charges == pytest.approx(alone.spring_charges, rel=1e-6)
    x_p = states[1].summary.piston_amplitude_m  # a stroke the branch reaches
    assert main(["periodic", "re1000", "--physics", "matched", "--harmonics", "4",
                 "--no-stability", *SMALL_CELLS_ARGS,
                 "--set", "load.damping=650 N*s/m",  # the file's load collides when matched
                 "--target", f"piston_amplitude={x_p * 1e3:.6f} mm",
                 "--vary", "load.damping", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    state = out["harmonic_balance"]
    assert state["piston_amplitude_m"] == pytest.approx(x_p, rel=2e-4)
    assert out["targets"]["solved"]["load.damping"]["value"] == pytest.approx(750.0, rel=2e-3)
    assert abs(state["piston_mean_position_m"]) < 1e-12
    assert set(state["spring_charge_pressures_pa"]) == {"gas_spring", "bounce_space"}

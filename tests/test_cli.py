"""The command line's edges: one quantity parser, option names that mean one thing, exit
statuses, one output style, progress lines, physics presets (through ``cli.main``)."""

from __future__ import annotations

import io
import json
import math

import pytest

from engine_files import RE1000_2019
from freepiston import load_engine
from freepiston.cli import build_parser, main
from freepiston.cli.common import result_line
from freepiston.physics.schmidt import schmidt_cycle
from freepiston.studies.progress import StatusLine

XP, XD, PHI, FREQ = 0.008, 0.008, math.radians(60.0), 30.0
KINEMATIC = ("--mode", "kinematic", "--frequency", "30 Hz", "--piston-amplitude", "8 mm",
             "--displacer-amplitude", "0.008", "--phase", f"{math.radians(60.0)} rad",
             "--cycles", "2", "--no-steady", "--set", "solver.regenerator_cells=2", "--quiet")


def run_cli(capsys, *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def error_line(err: str) -> str:
    assert "Traceback" not in err
    return err.strip().splitlines()[-1]


@pytest.mark.parametrize(("argv", "words"), [
    (("simulate", "re1000", "--mode", "driven", "--frequency", "fast"),
     ["--frequency", "'fast'", "Hz"]),
    (("simulate", "re1000", "--mode", "kinematic", "--phase", "3 mm"), ["--phase", "deg"]),
    (("design", "spre", "--power", "12 kg", "--frequency", "105 Hz"), ["--power", "W"]),
    (("sweep", "spre", "--param", "load.resistance", "--from", "1 m", "--to", "2",
      "--points", "3"), ["--from", "'1 m'", "ohm"]),
    (("steady", "re1000", "--target", "piston_amplitude=14 W", "--vary", "load.damping"),
     ["--target piston_amplitude_m", "m"]),
    (("steady", "re1000", "--set", "load.damping=lots"), ["load.damping", "'lots'", "N*s/m"]),
])
def test_every_quantity_is_read_by_one_parser(capsys, argv, words):
    """Options, targets and --set: the same message, naming option, value and unit."""
    code, _, err = run_cli(capsys, *argv)
    line = error_line(err)
    assert code == 2 and "expected" in line
    for word in words:
        assert word in line, (word, line)


def test_an_angle_in_any_unit_is_the_same_angle(capsys):
    """``show --phase``: 60 (degrees), "60 deg" and "1.0472 rad" give one Schmidt estimate."""
    outputs = []
    for phase in ("60", "60 deg", f"{math.radians(60.0)} rad"):
        code, out, _ = run_cli(capsys, "show", "re1000", "--phase", phase, "--json")
        assert code == 0
        outputs.append(json.loads(out)["derived"])
    for key in ("schmidt_phase", "schmidt_indicated_power"):
        values = [o[key]["value"] for o in outputs]
        assert values[1] == pytest.approx(values[0], rel=1e-12), key
        assert values[2] == pytest.approx(values[0], rel=1e-9), key
    assert outputs[0]["schmidt_indicated_power"]["value"] > 0.0  # 60 deg: an engine


def test_method_names_the_solver_only(capsys):
    """``simulate --method`` is the integrator's former name (warned); ``steady --method``
    is gone."""
    code, _, err = run_cli(capsys, "steady", "re1000", "--method", "linearized")
    assert code == 2 and "unrecognized arguments: --method" in err
    args = build_parser().parse_args(["simulate", "re1000", "--method", "rosenbrock"])
    from freepiston.cli.nodal import options_from_args

    engine = load_engine("re1000")
    with pytest.warns(UserWarning, match="use --integrator rosenbrock"):
        assert options_from_args(args, engine).method == "rosenbrock"
    args = build_parser().parse_args(["simulate", "re1000", "--integrator", "rosenbrock"])
    assert options_from_args(args, engine).method == "rosenbrock"


def test_spre_study_and_validate_take_engine_and_set(monkeypatch, tmp_path, capsys):
    """Both default to the bundled engines they study; --set reaches the study; validate
    writes under --out (default ./validation), not into the source tree."""
    from freepiston.studies import spre, validation

    seen = {}

    def fake_validation(engines, points, report, out, **kw):
        seen.update(engines=engines, report=report, out=out, **kw)
        return report

    monkeypatch.setattr(validation, "run_validation", fake_validation)
    monkeypatch.chdir(tmp_path)
    assert run_cli(capsys, "validate", "--section", "solvers")[0] == 0
    assert seen["engines"] == ["re1000", "spre"]
    assert seen["report"] == tmp_path.joinpath("validation", "validation.md").relative_to(
        tmp_path) and str(seen["out"]) == "validation/sweeps"
    assert run_cli(capsys, "validate", "spre", "--set", "load.resistance=2 ohm", "--out",
                   "docs", "--sweeps", "out/v")[0] == 0
    assert seen["engines"] == ["spre"] and seen["overrides"] == {"load.resistance": "2 ohm"}
    assert str(seen["report"]) == "docs/validation.md" and str(seen["out"]) == "out/v"

    def fake_study(engine, *args, overrides=None, **kw):
        seen.update(study_engine=engine, study_overrides=overrides)
        raise SystemExit(0)

    monkeypatch.setattr(spre, "run_spre_study", fake_study)
    with pytest.raises(SystemExit):
        main(["spre-study", "--set", "load.resistance=2 ohm"])
    assert seen["study_engine"] == "spre"
    assert seen["study_overrides"] == {"load.resistance": "2 ohm"}


def test_spre_study_applies_set_to_every_curve(tmp_path):
    """A --set field is on every curve's engine, and the table says so."""
    from freepiston.studies import spre

    given = {"piston.mass": 3.0}
    table = spre.run_spre_study("spre", 1.0, 2.0, 3, tmp_path, figures="2", workers=1,
                                overrides=given)
    assert table.overrides == (("piston.mass", 3.0),)
    assert all(("piston.mass", 3.0) in c.overrides for c in table.fig2)
    assert "Set on every curve: `piston.mass = 3.0`." in table.markdown()
    from freepiston.linearized.solver import steady

    curve = table.fig2[0]
    row = next(r for r in curve.rows if r["status"] == "ok")
    engine = load_engine("spre", overrides={**dict(curve.overrides),
                                            "load.resistance": float(row["value"])})
    assert engine.piston.mass == 3.0
    assert float(row["frequency_hz"]) == pytest.approx(steady(engine, curve.elements).frequency,
                                                       rel=1e-9)


def test_sweep_exit_status_follows_the_result_rule(tmp_path, capsys):
    """A sweep whose points include a failed solve (the toy's not_converged at 2.5 ohm) is a
    failure (2, the CSV kept); stalls and collisions are results (0)."""
    import test_sweep  # noqa: F401  (registers the toy method)

    base = ["sweep", "spre", "--param", "load.resistance", "--method", "toy", "--points",
            "4", "--workers", "1", "--no-plots", "--quiet", "--to", "3"]
    code, out, err = run_cli(capsys, *base, "--from", "1.5", "--out", str(tmp_path / "a"))
    assert code == 2 and "1 not_converged" in error_line(err) and "rows" in out
    code, out, err = run_cli(capsys, *base, "--from", "1.0", "--out", str(tmp_path / "b"))
    assert code == 0, err
    assert "stall" in out


def test_printed_quantities_carry_their_units(capsys):
    """``steady``: every figure on one ``label value unit`` line, the value that of the
    JSON in the unit shown."""
    code, text, _ = run_cli(capsys, "steady", "spre")
    data = json.loads(run_cli(capsys, "steady", "spre", "--json")[1])
    assert code == 0
    lines = {line.split("  ")[1].strip(): line for line in text.splitlines()[1:]}
    amplitude = lines["piston amplitude"].split()
    assert amplitude[-1] == "mm"
    assert float(amplitude[-2]) == pytest.approx(1e3 * data["piston_amplitude_m"], rel=1e-5)
    assert lines["frequency"].endswith(" Hz") and lines["phase"].endswith(" deg")
    assert lines["heat in"].endswith(" W")
    assert result_line({"pressure_mean_pa": 2.5e6}, "pressure_mean_pa").split()[-2:] == \
        ["2500", "kPa"]


class FakeTerminal(io.StringIO):
    def isatty(self) -> bool:
        return True


@pytest.mark.parametrize(("stream", "tty"), [(io.StringIO(), False), (FakeTerminal(), True)])
def test_progress_redraws_only_on_a_terminal(stream, tty):
    """``\\r`` only on a terminal; a file gets whole lines (throttled, the last one always)."""
    line = StatusLine(stream, every=0.0)
    for k in range(3):
        line.show(f"cycle {k}")
    line.show("done", final=True)
    line.close()
    text = stream.getvalue()
    assert ("\r" in text) == tty
    assert text.endswith("done\n")
    if not tty:
        assert text.splitlines() == ["cycle 0", "cycle 1", "cycle 2", "done"]


GRID_COMMANDS = ("simulate", "limit-cycle", "periodic", "sweep", "onset")
SWEPT = ("--param", "load.damping", "--from", "300", "--to", "400", "--points", "2")


def grid_command(command: str, *argv: str) -> list[str]:
    """``command`` on re1000 with ``argv`` (and the range a sweep needs)."""
    return [command, "re1000", *(SWEPT if command == "sweep" else ()), *argv]


@pytest.mark.parametrize("command", GRID_COMMANDS)
def test_cells_sets_the_three_solver_fields(command):
    """``--cells H/R/K`` on every nodal command: the engine's three ``solver`` cell counts,
    whatever its ``[solver]`` table holds; with ``--set`` of one of them, ``--cells`` wins."""
    from freepiston.cli.common import engine_from_args

    parser = build_parser()
    solver = engine_from_args(parser.parse_args(grid_command(command, "--cells", "2/5/3"))).solver
    assert (solver.heater_cells, solver.regenerator_cells, solver.cooler_cells) == (2, 5, 3)
    both = parser.parse_args(grid_command(command, "--set", "solver.regenerator_cells=8",
                                          "--set", "solver.rtol=1e-6", "--cells", "2/5/3"))
    solver = engine_from_args(both).solver
    assert (solver.regenerator_cells, solver.rtol) == (5, 1e-6)
    file_grid = engine_from_args(parser.parse_args(grid_command(command))).solver
    assert file_grid.regenerator_cells == load_engine("re1000").solver.regenerator_cells


def test_simulate_runs_on_the_cells_given(capsys):
    """The run's model is built on the ``--cells`` grid (its settings say so)."""
    code, out, err = run_cli(capsys, "simulate", "re1000", "--cells", "2/5/3", "--cycles", "1",
                             "--no-steady", "--quiet", "--json")
    assert code == 0, err
    assert json.loads(out)["settings"]["cells"] == {"heater": 2, "regenerator": 5, "cooler": 3}


@pytest.mark.parametrize("command", GRID_COMMANDS)
@pytest.mark.parametrize(("cells", "words"), [
    ("1/4", ["--cells", "'1/4'", "heater/regenerator/cooler"]),
    ("a/b/c", ["--cells", "'a/b/c'", "heater/regenerator/cooler"]),
    ("1.5/4/1", ["--cells", "'1.5/4/1'", "whole"]),
    ("0/4/1", ["solver.heater_cells", "got 0", ">= 1"]),
    ("1/101/1", ["solver.regenerator_cells", "got 101", "<= 100"]),
])
def test_bad_cells_are_refused_by_name(capsys, tmp_path, command, cells, words):
    """A malformed grid names ``--cells``, a count out of range names its field: exit 2,
    one error line, no traceback, before any solve."""
    out = ("--out", str(tmp_path)) if command == "sweep" else ()
    code, _, err = run_cli(capsys, *grid_command(command, f"--cells={cells}", *out))
    line = error_line(err)
    assert code == 2
    for word in words:
        assert word in line, (word, line)


def test_physics_ideal_is_the_schmidt_limit(capsys):
    """``--physics ideal`` on a kinematic engine: isothermal, frictionless, the works and
    pressure swing of Schmidt's closed form (the limit tests/test_nodal_physics.py checks
    with explicit options)."""
    code, out, err = run_cli(capsys, "simulate", RE1000_2019, *KINEMATIC, "--physics", "ideal",
                             "--json")
    assert code == 0, err
    data = json.loads(out)
    ref = schmidt_cycle(load_engine(RE1000_2019), XP, XD, PHI, FREQ)
    options = data["settings"]["options"]
    assert (options["thermal"], options["friction_scale"], options["conduction"]) == \
        ("isothermal", 0.0, False)
    assert data["physics_preset"] == "ideal"
    assert data["power_expansion_w"] / FREQ == pytest.approx(ref.expansion_work, rel=1e-4)
    assert data["power_compression_w"] / FREQ == pytest.approx(ref.compression_work, rel=1e-4)
    assert data["pressure_amplitude_pa"] == pytest.approx(ref.pressure_amplitude, rel=1e-4)
    # no friction, no conduction: heat in is the expansion work (isothermal first law)
    assert data["heat_in_w"] == pytest.approx(data["power_expansion_w"], rel=1e-5)


def test_physics_presets_refuse_what_they_cannot_mean(capsys):
    """--thermal against a preset that fixes it; a preset a solver cannot model."""
    code, _, err = run_cli(capsys, "simulate", "re1000", "--physics", "ideal", "--thermal",
                           "adiabatic")
    assert code == 2 and "--thermal" in error_line(err) and "isothermal" in error_line(err)
    args = build_parser().parse_args(["simulate", "re1000", "--no-friction", "--quiet"])
    from freepiston.cli.nodal import options_from_args

    options = options_from_args(args, load_engine("re1000"))
    assert options.friction_scale == 0.0 and options.thermal == "normal"


def test_no_friction_on_the_linearized_commands(capsys):
    """``steady --no-friction``: the lumped pressure-drop law off, no flow dissipation, the
    same result as the two coefficients set to 0; a --set of either is refused."""
    data = json.loads(run_cli(capsys, "steady", "spre", "--no-friction", "--json")[1])
    by_hand = json.loads(run_cli(capsys, "steady", "spre", "--set", "pressure_drop.laminar=0",
                                 "--set", "pressure_drop.turbulent=0", "--json")[1])
    assert data == by_hand
    assert data["power_dissipated_w"] == 0.0 and data["power_indicated_w"] > 0.0
    with_friction = json.loads(run_cli(capsys, "steady", "spre", "--json")[1])
    assert with_friction["power_dissipated_w"] > 0.0
    code, _, err = run_cli(capsys, "steady", "spre", "--no-friction", "--set",
                           "pressure_drop.turbulent=1e7")
    assert code == 2 and "--no-friction" in error_line(err)

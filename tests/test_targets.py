"""Operating targets (freepiston.studies.targets): solved fields meet their targets, and a
plain run at the solved fields reproduces them, in both solvers and in sweeps."""

from __future__ import annotations

import json
import math

import pytest

from engine_files import RE1000_2019
from freepiston.cli import main
from freepiston.errors import EngineInputError
from freepiston.studies.targets import (
    Target,
    TargetError,
    Unknown,
    output_unit,
    parse_target,
    solve_targets,
)

OLD = RE1000_2019  # converges at 5.3 mm, 580 N s/m


def _run(capsys, *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


# --- the solver on closed forms -------------------------------------------------------
def _square(fields, warm):
    """``y = a^2`` (m), a collision beyond a = 5, the warm state counting calls."""
    a = fields["x.a"]
    status = "collision" if a > 5.0 else "ok"
    return {"status": status, "y_m": a * a, "z": 3.0 * a}, (warm or 0) + 1


A = Unknown("x.a", "m", 0.1, 10.0)


def test_one_target_closed_form():
    sol = solve_targets(_square, [A], [Target("y", "4 m")], {"x.a": 1.0}, tolerance=1e-9)
    assert sol.keys == ("y_m",)
    assert abs(sol.fields["x.a"] - 2.0) <= 2e-9
    assert abs(sol.achieved()["y_m"] / 4.0 - 1.0) <= 1e-9
    assert sol.state == sol.evaluations  # each evaluation started from the previous state
    assert sol.to_dict()["solved"]["x.a"]["unit"] == "m"


def test_two_targets_linear_system():
    def linear(fields, warm):
        a, b = fields["p.a"], fields["p.b"]
        return {"status": "ok", "u_w": a + 2 * b, "v_hz": 3 * a - b}, None

    unknowns = [Unknown("p.a", "m", 0.01, 100.0), Unknown("p.b", "m", 0.01, 100.0)]
    sol = solve_targets(linear, unknowns, [Target("u_w", "7"), Target("v", "5 Hz")],
                        {"p.a": 1.0, "p.b": 1.0}, tolerance=1e-10)
    assert math.isclose(sol.fields["p.a"], 17 / 7, rel_tol=1e-9)
    assert math.isclose(sol.fields["p.b"], 16 / 7, rel_tol=1e-9)


def test_unreachable_says_what_was_searched():
    with pytest.raises(TargetError, match=r"not reachable: searched x\.a from .* y_m ranged"):
        solve_targets(_square, [Unknown("x.a", "m", 0.1, 3.0)], [Target("y", "16 m")],
                      {"x.a": 1.0})


def test_collision_before_the_target():
    with pytest.raises(TargetError, match=r"^collision before the target"):
        solve_targets(_square, [A], [Target("y", "36 m")], {"x.a": 1.0})


def test_a_start_without_output_probes_next_to_it():
    """A start whose solve gives no output (a collision without a cycle) is replaced by the
    nearest probe beside it that gives one; the target is then met from there."""
    def blind_above_5(fields, warm):
        a = fields["x.a"]
        return ({"status": "collision", "y_m": None} if a > 5.0 else
                {"status": "ok", "y_m": a * a}), None

    sol = solve_targets(blind_above_5, [A], [Target("y", "4 m")], {"x.a": 6.0},
                        tolerance=1e-9)
    assert abs(sol.fields["x.a"] - 2.0) <= 2e-9
    first = [f["x.a"] for f, _ in sol.history[:2]]
    assert first[0] == 6.0 and first[1] != 6.0  # the start, then a probe beside it
    with pytest.raises(TargetError, match=r"^collision before the target"):  # none helps
        solve_targets(lambda f, w: ({"status": "collision", "y_m": None}, None), [A],
                      [Target("y", "4 m")], {"x.a": 6.0})


def test_input_errors():
    with pytest.raises(EngineInputError, match=r"known numeric outputs: y_m, z$"):
        solve_targets(_square, [A], [Target("power", "1 W")], {"x.a": 1.0})
    with pytest.raises(EngineInputError, match="one --vary FIELD for each --target"):
        solve_targets(_square, [A], [Target("y", "1"), Target("z", "1")], {"x.a": 1.0})
    with pytest.raises(EngineInputError, match="--target y_m"):
        solve_targets(_square, [A], [Target("y", "3 Hz")], {"x.a": 1.0})
    assert parse_target("piston_amplitude=14 mm") == Target("piston_amplitude", "14 mm")
    assert output_unit("growth_rate_per_s") == "1/s" and output_unit("stroke_ratio") == \
        "dimensionless"


# --- the linearized solver: steady ------------------------------------------------------
def _json_of(*argv: str) -> dict:
    """The JSON a command prints (module fixtures cannot use capsys)."""
    from contextlib import redirect_stdout
    from io import StringIO

    buf = StringIO()
    with redirect_stdout(buf):
        assert main(list(argv)) == 0
    return json.loads(buf.getvalue())


@pytest.fixture(scope="module")
def steady_target():
    return _json_of("steady", OLD, "--target", "piston_amplitude=7.5 mm", "--vary",
                    "load.damping", "--json")


def test_steady_target_met_and_reproduced(steady_target, capsys):
    t = steady_target["targets"]
    damping = t["solved"]["load.damping"]["value"]
    assert t["solved"]["load.damping"]["unit"] == "N*s/m"
    assert abs(t["achieved"]["piston_amplitude_m"]["value"] / 0.0075 - 1) <= t["tolerance"]
    code, out, _ = _run(capsys, "steady", OLD, "--set", f"load.damping={damping!r}", "--json")
    free = json.loads(out)
    assert code == 0 and free["status"] == "ok"
    assert abs(free["piston_amplitude_m"] / 0.0075 - 1) <= t["tolerance"]
    for key in ("frequency_hz", "power_useful_w", "phase_deg"):
        assert math.isclose(free[key], steady_target[key], rel_tol=1e-6)


@pytest.mark.parametrize("argv, message", [
    (["--target", "piston_amplitude=5 mm"], "1 target(s), 0 varied field(s)"),
    (["--target", "bogus=5", "--vary", "load.damping"], "known numeric outputs: frequency_hz"),
    (["--target", "piston_amplitude=40 mm", "--vary", "load.damping=1000..1500"],
     "not reachable: searched load.damping"),
    (["--target", "piston_amplitude=5 mm", "--vary", "load.colour"], "load.colour"),
])
def test_steady_target_errors_exit_2(capsys, argv, message):
    code, _, err = _run(capsys, "steady", OLD, *argv)
    assert code == 2 and message in err and "Traceback" not in err


# --- the nonlinear solver: limit-cycle --------------------------------------------------
@pytest.fixture(scope="module")
def cycle_target():
    return _json_of("limit-cycle", OLD, "--target", "piston_amplitude=5 mm", "--vary",
                    "load.damping", "--json")


def test_limit_cycle_target_met_and_reproduced(cycle_target, capsys):
    t = cycle_target["targets"]
    assert cycle_target["shooting"]["status"] == "ok"
    assert abs(cycle_target["shooting"]["piston_amplitude_m"] / 0.005 - 1) <= t["tolerance"]
    damping = t["solved"]["load.damping"]["value"]
    code, out, _ = _run(capsys, "limit-cycle", OLD, "--set", f"load.damping={damping!r}",
                        "--json")
    free = json.loads(out)["shooting"]
    assert code == 0 and free["status"] == "ok"
    assert abs(free["piston_amplitude_m"] / 0.005 - 1) <= t["tolerance"]
    assert math.isclose(free["frequency_hz"], cycle_target["shooting"]["frequency_hz"],
                        rel_tol=1e-6)


# --- sweeps of a target -------------------------------------------------------------------
def test_sweep_of_a_target(tmp_path, capsys):
    code, out, _ = _run(capsys, "sweep", OLD, "--target", "piston_amplitude", "--vary",
                        "load.damping", "--from", "7.2 mm", "--to", "7.8 mm", "--points", "2",
                        "--out", str(tmp_path), "--no-plots", "--quiet", "--workers", "1",
                        "--json")
    assert code == 0
    from freepiston.studies.sweep import read_sweep

    rows = read_sweep(tmp_path)
    assert [r["status"] for r in rows] == ["ok", "ok"]
    for row in rows:
        assert abs(row["piston_amplitude_m"] / row["value"] - 1) <= 1e-4
        damping = json.loads(str(row["solved"]))["load.damping"]
        code, out, _ = _run(capsys, "steady", OLD, "--set", f"load.damping={damping!r}",
                            "--json")
        assert abs(json.loads(out)["piston_amplitude_m"] / row["value"] - 1) <= 1e-4

"""SPRE studies and cross-validation: transitions, ranking, differences, report pieces."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from engine_files import RE1000_2019
from freepiston import load_engine
from freepiston.studies import spre
from freepiston.studies.spre import Curve, StudyTable, analyse, transitions
from freepiston.studies.sweep import SweepSpec, linear_values, turbulent_power
from freepiston.studies.validation import Comparison, difference


def rows(statuses, start=1.0, step=0.5):
    return [{"value": start + step * i, "status": s, "piston_amplitude_m": 0.001 * i}
            for i, s in enumerate(statuses)]


def test_transitions_lists_each_change_of_status():
    got = transitions(rows(["stall", "stall", "ok", "ok", "collision"]))
    assert got == [(1, "stall", "ok"), (3, "ok", "collision")]


def test_analyse_bisects_onset_and_collision(monkeypatch):
    """With a status law stall < 1.7 <= ok < 2.9 <= collision, the refined loads are found."""
    def status_at(spec, value):
        status = "stall" if value < 1.7 else ("ok" if value < 2.9 else "collision")
        return {"value": value, "status": status,
                "message": "the displacer hits" if status == "collision" else status}

    monkeypatch.setattr(spre, "status_at", status_at)
    curve = Curve("gas", "p_w", "gas", ())
    curve.rows = rows(["stall", "stall", "ok", "ok", "collision"])
    analyse(curve, SweepSpec("spre", "load.resistance", (1.0, 3.0)))
    assert curve.onset == pytest.approx(1.7, rel=2e-4)
    assert curve.collision == pytest.approx(2.9, rel=2e-4)
    assert curve.collision_body == "displacer"
    assert [r["status"] for r in curve.refined] == ["ok", "stall", "collision", "ok"]
    coarse = Curve("gas", "p_w", "gas", ())  # the stable band falls between two points
    coarse.rows = rows(["stall", "collision"], start=1.5, step=1.5)
    analyse(coarse, SweepSpec("spre", "load.resistance", (1.0, 3.0)))
    assert (coarse.onset, coarse.collision) == pytest.approx((1.7, 2.9), rel=2e-4)


def test_analyse_keeps_the_sweeps_collision_when_the_cold_solve_misses_it(monkeypatch):
    """A stroke limit reached only just: the sweep, warm-started along the branch, reports
    the collision, the point solved from scratch at the same load does not; the curve's
    collision is then the sweep's row, not "beyond the range"."""
    def status_at(spec, value):
        return {"value": value, "status": "ok", "message": "periodic steady state"}

    monkeypatch.setattr(spre, "status_at", status_at)
    curve = Curve("all", "all", "all", ())
    curve.rows = rows(["ok", "ok", "collision"])
    curve.rows[2]["message"] = "steady piston amplitude exceeds its stroke limit (1 x)"
    analyse(curve, SweepSpec("spre", "load.resistance", (1.0, 3.0)))
    assert curve.collision == pytest.approx(curve.rows[2]["value"])
    assert curve.collision_body == "piston"


def test_the_table_ranks_elements_by_reach_beyond_the_critical_load():
    table = StudyTable("spre", (1.0, 4.0), critical=1.66)
    ok = rows(["ok", "ok", "collision"])
    table.fig1 = [Curve("gas", "p_w", "gas", (), ok, 1.66, 2.0, "displacer"),
                  Curve("pressure_drop", "dp", "pressure_drop", (), ok, 1.66, 3.1, "piston"),
                  Curve("none", "linear", "none", (), rows(["collision"] * 3)),
                  Curve("all", "all", "all", (), rows(["ok"] * 3), 1.66, None)]
    ranked = [c.key for c in table.ranked()]
    assert ranked == ["all", "pressure_drop", "gas", "none"]
    assert table.margin(table.fig1[1]) == pytest.approx(3.1 - 1.66)
    text = table.markdown()
    assert "| 1 | all | `all` | 1.66 | > 4 |" in text
    assert "| 2 | dp | `pressure_drop` | 1.66 | 3.1 | piston | 1.44 |" in text
    assert table.to_json()["fig1"][0]["key"] == "all"


def test_turbulent_dissipation_matches_the_linearized_coefficient():
    from freepiston.linearized.elements import ELEMENT_NAMES
    from freepiston.linearized.solver import steady

    # the nominal Psi_tr on one circuit flow: without the pressure drop at the gas state and
    # without the passages' own flows
    engine = load_engine("spre")
    result = steady(engine, ",".join(n for n in ELEMENT_NAMES
                                     if n not in ("friction_state", "passage_flows")))
    assert turbulent_power(engine, result.to_dict()) == pytest.approx(
        result.coefficients["W_dis_tr"], rel=1e-9)
    assert turbulent_power(engine, {"frequency_hz": math.nan}) is None


def test_differences_are_linearized_minus_nonlinear():
    assert difference(101.0, 100.0, "pct") == pytest.approx(1.0)
    assert difference(40.0, 43.0, "abs") == pytest.approx(-3.0)
    assert difference(None, 1.0, "pct") is None


def test_comparison_checks_the_goals_over_points_where_both_are_steady():
    def row(status, f, xp, phase):
        return {"value": 1.0, "status": status, "frequency_hz": f, "piston_amplitude_m": xp,
                "displacer_amplitude_m": xp, "stroke_ratio": 1.0, "phase_deg": phase,
                "power_useful_w": 1.0}

    pairs = [(row("ok", 100.5, 0.0102, 40.0), row("ok", 100.0, 0.0100, 42.0)),
             (row("ok", 150.0, 0.02, 10.0), row("collision", 100.0, 0.01, 40.0))]
    comp = Comparison("spre", "matched", "load.resistance", "ohm", pairs)
    worst = comp.worst()
    assert worst["frequency_hz"] == pytest.approx(0.5)
    assert worst["piston_amplitude_m"] == pytest.approx(2.0)
    assert worst["phase_deg"] == pytest.approx(2.0)
    assert all(line.endswith(": met") for line in comp.goals())
    text = "\n".join(comp.markdown())
    assert "ok / collision" in text and "+0.50" in text


def test_spre_study_runs_a_small_figure_2(tmp_path):
    table = spre.run_spre_study("spre", 1.0, 2.0, 3, tmp_path, figures="2", workers=1)
    assert [len(c.rows) for c in table.fig2] == [3] * 6  # three Psi_tr, seed and all
    assert [c.elements for c in table.fig2] == ["seed"] * 3 + ["all"] * 3
    assert (tmp_path / "spre_fig2.png").stat().st_size > 10_000
    assert "Fig. 2" in (tmp_path / "table.md").read_text()
    values = linear_values(1.0, 2.0, 3)
    for c in table.fig2:
        assert [r["value"] for r in c.rows] == pytest.approx(values)
        ok = [r["status"] == "ok" for r in c.rows]
        assert ok[-1] and all(ok[ok.index(True):])  # a stall only below the running loads
    for elements in ("seed", "all"):  # the curves in ascending Psi_tr
        strokes = np.array([[r["piston_amplitude_m"] if r["status"] == "ok" else np.nan
                             for r in c.rows] for c in table.fig2 if c.elements == elements])
        assert np.isfinite(strokes).sum() >= 6
        along_load, across_psi = np.diff(strokes, axis=1), np.diff(strokes, axis=0)
        assert np.all(along_load[np.isfinite(along_load)] > 0)  # the stroke grows with load
        assert np.all(across_psi[np.isfinite(across_psi)] < 0)  # more friction, less stroke


def test_validate_writes_the_side_by_side_report(tmp_path, monkeypatch):
    """The report machinery, with a stand-in for the nodal solver (kept fast)."""
    from freepiston.studies import methods, validation

    class ScaledLinearized(methods.LinearizedMethod):
        """The linearized answer with the frequency 0.5 % low: a known difference."""

        def __init__(self, elements="all", physics="full"):
            super().__init__("all", physics)

        def evaluate(self, point, warm):
            data = super().evaluate(point, warm)
            if data["frequency_hz"] is not None:
                data["frequency_hz"] /= 1.005
            return data

    monkeypatch.setitem(methods._METHODS, "nonlinear", ScaledLinearized)
    monkeypatch.setattr(validation, "NONLINEAR_METHOD", "nonlinear")
    monkeypatch.setitem(validation.CASES, RE1000_2019, ("load.damping", 400.0, 800.0, "N s/m"))
    monkeypatch.setitem(validation.MATCHED_FRICTION_VARIANTS, RE1000_2019, 2.0)
    spans = {"all": (500.0, 700.0), validation.MATCHED_ELEMENTS: None}
    monkeypatch.setattr(validation, "stable_range", lambda engine, elements, workers, *_: spans[
        elements])
    report = validation.run_validation([RE1000_2019], 3, tmp_path / "validation.md",
                                       tmp_path / "out", workers=1, sections=("solvers",))
    text = report.read_text()
    assert "## 2. Matched physics" in text and "## 3. Full physics" in text
    assert "## 1. At rest" in text and "| matched | `" in text  # the real onset ladder
    assert f"### {RE1000_2019}, matched physics, pressure drop x2" in text  # a variant
    assert "| 600 | ok / ok |" in text  # full physics: the stable span
    assert "finds no steady state for load.damping from 400 to 800" in text  # matched
    assert "frequency: largest difference 0.5%" in text
    assert "(goal 5%): met" in text and "(goal 3 deg): met" in text
    # the energy checks by kinematic harmonic balance: every one converged (one of them
    # started from a stepped period whose last sample fell beyond the run by round-off)
    assert re.search(r"\| load \| load power \(W\) \|.*\n\|---.*\n\| [0-9]", text)
    assert "has no periodic state by harmonic balance" not in text


def test_the_stable_range_is_where_the_linearized_model_is_steady():
    from freepiston.studies.validation import stable_range

    lo, hi = stable_range("spre", "seed", workers=1)
    assert lo < load_engine("spre").load.resistance * 1.2 < hi


def test_the_report_sweeps_by_harmonic_balance_on_the_engines_grid():
    """Both physics by the harmonic method, without Hill's stability (the rows carry no
    multipliers), and the report's note says so with the engine's own grid."""
    from freepiston.studies import methods, validation

    assert validation.NONLINEAR_METHOD == "harmonic"
    method = methods.make_method("harmonic", physics="matched")
    assert method.options.stability is False and method.options.physics == "matched"
    s = load_engine("re1000").solver
    assert validation.method_text("harmonic", "re1000") == (
        f"harmonic balance at N = {method.options.harmonics}, {s.heater_cells}/"
        f"{s.regenerator_cells}/{s.cooler_cells} heater/regenerator/cooler cells, continued "
        "along the load")
    assert "1/8/2 heater" in validation.method_text("harmonic", "re1000", (
        ("solver.heater_cells", 1), ("solver.regenerator_cells", 8), ("solver.cooler_cells", 2)))


def test_a_failed_energy_check_is_reported_below_its_table(monkeypatch):
    from freepiston.errors import SolverError
    from freepiston.studies import agreement, validation

    def failing(engine, param, value, *args, **kwargs):
        raise SolverError("not_converged", "tried: the gas at rest")

    monkeypatch.setattr(agreement, "energy_check", failing)
    ok = {"value": 500.0, "status": "ok"}
    comparison = Comparison("re1000", "matched", "load.damping", "N s/m", [(ok, ok)])
    text = "\n".join(validation.energy_section(comparison))
    assert "At load.damping = 500 N s/m: not_converged: tried: the gas at rest." in text


def test_the_stable_range_is_the_branch_of_the_files_load():
    """The RE-1000 with every element runs at its file's load and stalls above about
    600 N s/m; a second, slow branch (17 Hz, the displacer's stroke 2.4 times the
    piston's) comes back above 4000 N s/m. The report's range is the file load's branch."""
    from freepiston.studies.validation import stable_range

    lo, hi = stable_range("re1000", "all", workers=1)
    assert lo < load_engine("re1000").load.damping < hi < 1000.0

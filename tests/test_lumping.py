"""The report section that puts the lumped model, harmonic balance at N = 1 and at the
converged N, and shooting side by side (``validate --section harmonic``): its table and
verdict from given figures, and its place in the report (the other sections kept)."""

from __future__ import annotations

import pytest

from freepiston.studies import lumping, validation

FIGURES = {"frequency_hz": 40.0, "piston_amplitude_m": 0.010, "displacer_amplitude_m": 0.012,
           "phase_deg": 40.0, "power_indicated_w": 1000.0, "power_useful_w": 900.0,
           "heat_in_w": 3000.0, "efficiency": 0.3}


def solutions(power: dict[str, float], status: dict[str, str]) -> dict[str, lumping.Solution]:
    return {c: lumping.Solution(c, {**FIGURES, "power_indicated_w": power[c],
                                    "status": status.get(c, "ok"), "message": "why"})
            for c in lumping.COLUMNS}


# lumped, N = 1, converged N; converged N and shooting on the coarse grid
POWER = dict(zip(lumping.COLUMNS, (1500.0, 1200.0, 1000.0, 950.0, 950.0), strict=True))


def test_table_separates_lumping_linearization_and_method():
    sols = solutions(POWER, {"N = 1": "collision"})
    rows = lumping.table(sols)
    power = next(r for r in rows if r.startswith("| indicated power"))
    # lumped against N = 1: +25 %; N = 1 against converged N: +20 %; the coarse grid
    # against the default one: -5 %; the method on the coarse grid: 0
    assert power.endswith("| +25.00 % | +20.00 % | -5.00 % | +0.00 % |")
    assert rows[2] == "| status | ok | collision | ok | ok | ok | | | | |"
    assert rows[0].count("|") == rows[2].count("|")  # the status row spans the table
    assert lumping.status_notes(sols) == ["- N = 1: **collision**: why"]
    line = lumping.verdict("engine", sols)
    assert "lumping (lumped against N = 1) up to 25 % in power and heat" in line
    assert "lumping costs 1.2 times what linearization costs" in line


def test_section_replaces_only_its_part_of_the_report(tmp_path, monkeypatch):
    report = tmp_path / "validation.md"
    report.write_text("# report\n\nsolver part\n\n" + validation.TEST_MARK + "\ntest part\n\n"
                      + validation.HARMONIC_MARK + "\nold table\n")
    monkeypatch.setattr(lumping, "solutions", lambda engine: solutions(POWER, {}))
    validation.run_validation(["re1000"], 3, report, tmp_path, sections=("harmonic",))
    text = report.read_text()
    assert "solver part" in text and "test part" in text and "old table" not in text
    assert text.index(validation.TEST_MARK) < text.index(validation.HARMONIC_MARK)
    assert "### 5.1 re1000" in text and "| +25.00 % | +20.00 % | -5.00 % | +0.00 % |" in text
    assert validation.kept_part(report, validation.TEST_MARK) == [
        validation.TEST_MARK, "test part"]
    with pytest.raises(Exception, match="allowed: solvers, re1000-test, harmonic"):
        validation.run_validation(["re1000"], 3, report, tmp_path, sections=("bogus",))


def test_the_lumped_column_counts_the_power_into_the_load():
    """The nodal ``power_useful_w`` of an alternator is the load resistance's ``R i^2``:
    the lumped column takes its ``power_electric_w`` (the coil's loss left out) and the
    efficiency on that basis; a dashpot's power is the same on both."""
    from freepiston import load_engine
    from freepiston.linearized.solver import steady
    from freepiston.studies.lumping import in_the_load

    spre = steady(load_engine("spre")).to_dict()
    d = in_the_load(spre)
    assert d["power_useful_w"] == spre["power_electric_w"] < spre["power_useful_w"]
    assert d["efficiency"] == pytest.approx(spre["power_electric_w"] / spre["heat_in_w"])
    re1000 = steady(load_engine("re1000")).to_dict()
    assert in_the_load(re1000)["efficiency"] == pytest.approx(re1000["efficiency"], rel=1e-12)

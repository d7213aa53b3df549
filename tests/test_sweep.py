"""Parameter sweeps: resumable CSV, statuses never dropped, parallel runs, clean input errors."""

from __future__ import annotations

import csv
import math
import subprocess
import sys
import time

import pytest

from freepiston.cli import main
from freepiston.errors import EngineInputError, FreepistonError, SolverError
from freepiston.studies.methods import register_method
from freepiston.studies.sweep import (
    COLUMNS,
    SweepSpec,
    classify,
    linear_values,
    read_sweep,
    run_sweep,
    validate,
)

CRITICAL, COLLISION = 1.66, 3.0


class HopfToy:
    """A normal form of the Hopf bifurcation in the load: stall below ``CRITICAL``, a
    stroke growing as sqrt(R - R_c), collision beyond ``COLLISION``; it fails to
    converge at R = 2.5 and checks its warm start is the previous point's row."""

    name = "toy"

    def __init__(self, elements: str = "all", physics: str = "full"):
        self.previous = None

    def check(self) -> None:
        pass

    def evaluate(self, point, warm):
        r = point.engine.load.resistance
        if self.previous is not None:  # warm start: the previous point of the chain
            assert warm is not None and warm["value"] == self.previous
        if warm is not None and warm["status"] == "ok":  # its state, even after a resume
            assert warm["state"] == ("toy state", warm["value"])
        self.previous = r
        if math.isclose(r, 2.5):
            raise SolverError("not_converged", "toy: no convergence at 2.5 ohm")
        if r < CRITICAL:
            return {"status": "stall", "piston_amplitude_m": 0.0, "displacer_amplitude_m": 0.0}
        amplitude = 0.0166 * math.sqrt((r - CRITICAL) / (COLLISION - CRITICAL))
        return {"status": "ok", "state": ("toy state", r), "frequency_hz": 100.0 + r / 3.0,
                "piston_amplitude_m": amplitude, "displacer_amplitude_m": 0.9 * amplitude,
                "stroke_ratio": 0.9, "phase_deg": 50.0 + r / 7.0,
                "power_indicated_w": 1e6 * amplitude, "power_useful_w": 8e5 * amplitude}


register_method("toy", HopfToy)


def toy_spec(points: int = 21, batch: int = 0) -> SweepSpec:
    return SweepSpec("spre", "load.resistance", linear_values(1.0, 4.0, points), ("toy",),
                     batch_size=batch)


class StopError(Exception):
    pass


def stop_after(k: int):
    seen = []

    def on_row(row):
        seen.append(row)
        if len(seen) >= k:
            raise StopError

    return on_row


def test_rows_have_one_header_stable_columns_and_sorted_indices(tmp_path):
    result = run_sweep(toy_spec(), tmp_path, workers=1, progress=False)
    with open(tmp_path / "sweep.csv", newline="") as f:
        reader = csv.reader(f)
        header = next(reader)
        rows = list(reader)
    assert tuple(header) == COLUMNS
    assert [int(r[0]) for r in rows] == list(range(21))
    assert result.computed == 21 and len(result.rows) == 21
    assert {"frequency_hz", "piston_amplitude_m", "phase_deg", "T_wh_k"} <= set(header)


def test_collision_stall_and_failures_are_reported_never_dropped(tmp_path):
    result = run_sweep(toy_spec(points=31), tmp_path, workers=1, progress=False)
    by_value = {round(r["value"], 6): r["status"] for r in result.rows}
    assert by_value[1.0] == by_value[1.6] == "stall"
    assert by_value[2.0] == "ok"
    assert by_value[2.5] == "not_converged"
    assert by_value[3.4] == by_value[4.0] == "collision"  # beyond the 16.64 mm limit
    assert len(read_sweep(tmp_path)) == 31
    message = next(r["message"] for r in result.rows if r["status"] == "collision")
    assert "stroke limit" in message


def test_classify_turns_an_ok_beyond_the_stroke_limit_into_collision():
    from freepiston import load_engine

    engine = load_engine("spre")
    over = {"status": "ok", "piston_amplitude_m": 1.01 * engine.piston.stroke_limit,
            "displacer_amplitude_m": 0.0}
    assert classify(engine, over)["status"] == "collision"
    assert classify(engine, {**over, "piston_amplitude_m": 0.01})["status"] == "ok"


@pytest.mark.parametrize("workers", [1, 2])
def test_an_interrupted_sweep_resumes_to_the_same_bytes(tmp_path, workers):
    spec = toy_spec(points=24, batch=4)
    run_sweep(spec, tmp_path / "full", workers=workers, progress=False)
    with pytest.raises(StopError):
        run_sweep(spec, tmp_path / "cut", workers=workers, progress=False,
                  on_row=stop_after(7))
    partial = read_sweep(tmp_path / "cut")
    assert 7 <= len(partial) < 24
    assert (tmp_path / "cut" / "states").is_dir()  # warm-start states saved with the rows
    resumed = run_sweep(spec, tmp_path / "cut", workers=workers, progress=False)
    assert resumed.computed == 24 - len(partial)
    assert not (tmp_path / "cut" / "states").exists()  # dropped once the sweep is complete
    assert (tmp_path / "cut" / "sweep.csv").read_bytes() == \
        (tmp_path / "full" / "sweep.csv").read_bytes()


def test_a_row_cut_by_the_interruption_is_recomputed(tmp_path):
    spec = toy_spec(points=8)
    run_sweep(spec, tmp_path / "full", workers=1, progress=False)
    text = (tmp_path / "full" / "sweep.csv").read_text()
    lines = text.splitlines(keepends=True)
    (tmp_path / "cut").mkdir()
    (tmp_path / "cut" / "sweep.json").write_text((tmp_path / "full" / "sweep.json").read_text())
    (tmp_path / "cut" / "sweep.csv").write_text("".join(lines[:4]) + lines[4][:17])
    resumed = run_sweep(spec, tmp_path / "cut", workers=1, progress=False)
    assert resumed.computed == 5
    assert (tmp_path / "cut" / "sweep.csv").read_text() == text


def test_a_corrupted_row_is_reported_by_line_and_recomputed(tmp_path):
    """A junk line and a row with a number that is no number, in the middle of a resume
    file: each named with its line number, its point recomputed, the file as if whole."""
    from freepiston.errors import FreepistonWarning

    spec = toy_spec(points=8)
    run_sweep(spec, tmp_path / "full", workers=1, progress=False)
    text = (tmp_path / "full" / "sweep.csv").read_text()
    lines = text.splitlines(keepends=True)
    bad = lines[5].split(",")
    bad[8] = "1.2.3"
    (tmp_path / "cut").mkdir()
    (tmp_path / "cut" / "sweep.json").write_text((tmp_path / "full" / "sweep.json").read_text())
    (tmp_path / "cut" / "sweep.csv").write_text(
        "".join(lines[:3]) + "junk\n" + lines[4] + ",".join(bad) + "".join(lines[6:]))
    with pytest.warns(FreepistonWarning) as caught:
        resumed = run_sweep(spec, tmp_path / "cut", workers=1, progress=False)
    messages = [str(w.message) for w in caught]
    assert any("line 4: a corrupted row" in m for m in messages)
    assert any("line 6: a corrupted row" in m for m in messages)
    assert resumed.computed == 2
    assert (tmp_path / "cut" / "sweep.csv").read_text() == text


def test_a_different_sweep_in_the_same_directory_is_refused(tmp_path):
    run_sweep(toy_spec(points=5), tmp_path, workers=1, progress=False)
    with pytest.raises(FreepistonError, match="different sweep"):
        run_sweep(toy_spec(points=6), tmp_path, workers=1, progress=False)
    assert len(run_sweep(toy_spec(points=6), tmp_path, workers=1, progress=False,
                         overwrite=True).rows) == 6


def test_progress_is_shown_on_stderr(tmp_path, capsys):
    run_sweep(toy_spec(points=5), tmp_path, workers=1)
    err = capsys.readouterr().err
    assert "sweep: 5/5" in err and "100%" in err


def test_a_sweep_runs_on_a_local_dask_cluster(tmp_path):
    distributed = pytest.importorskip("distributed")
    spec = toy_spec(points=12, batch=3)
    run_sweep(spec, tmp_path / "local", workers=1, progress=False)
    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=False,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        run_sweep(spec, tmp_path / "dask", scheduler=client, progress=False)
    assert (tmp_path / "dask" / "sweep.csv").read_bytes() == \
        (tmp_path / "local" / "sweep.csv").read_bytes()


def test_linearized_warm_start_gives_the_cold_answer(tmp_path):
    spec = SweepSpec("spre", "load.resistance", linear_values(1.2, 2.4, 4), ("linearized",),
                     batch_size=4)
    warm = run_sweep(spec, tmp_path / "warm", workers=1, progress=False).rows
    cold = run_sweep(SweepSpec(**{**spec.__dict__, "batch_size": 1}), tmp_path / "cold",
                     workers=1, progress=False).rows
    for a, b in zip(warm, cold, strict=True):
        assert a["status"] == b["status"]
        for key in ("frequency_hz", "piston_amplitude_m", "phase_deg", "power_useful_w"):
            if a[key] is not None:
                assert a[key] == pytest.approx(b[key], rel=1e-7, abs=1e-9)


# --- the command line ---------------------------------------------------------------------
def cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "freepiston.cli", *args], capture_output=True,
                          text=True, check=False)


@pytest.mark.parametrize("change, words", [
    ({"--param": "load.resistence"}, ["load.resistence", "did you mean 'load.resistance'"]),
    ({"--points": "1"}, ["--points", ">= 2"]),
    ({"--to": "1 ohm"}, ["--to", "must differ"]),
    ({"--param": "regenerator.matrix"}, ["regenerator.matrix", "not a numeric field"]),
    ({"--from": "1 m"}, ["--from", "ohm"]),
    ({"--method": "magic"}, ["--method", "allowed"]),
    ({"--to": "-1 ohm"}, ["load.resistance", "> 0"]),
])
def test_bad_input_is_one_clear_message_and_exit_2(change, words, capsys, tmp_path):
    options = {"--param": "load.resistance", "--from": "1 ohm", "--to": "2 ohm",
               "--points": "3", **change}
    argv = ["sweep", "spre", "--out", str(tmp_path), "--quiet"]
    for key, value in options.items():
        argv += [key, value]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.startswith("freepiston: error:")
    for word in words:
        assert word in err


def test_non_numeric_field_is_refused():
    with pytest.raises(EngineInputError, match="not a numeric field"):
        validate(SweepSpec("spre", "name", ("a", "b"), ("toy",)))  # type: ignore[arg-type]


def test_cli_sweep_writes_csv_and_plots(tmp_path, capsys):
    out = tmp_path / "s"
    argv = ["sweep", "spre", "--param", "load.resistance", "--from", "1.2", "--to", "2 ohm",
            "--points", "3", "--workers", "1", "--out", str(out), "--quiet"]
    assert main(argv) == 0
    out_text = capsys.readouterr().out
    assert "3 rows (3 computed now)" in out_text and "linearized: " in out_text
    assert {p.name for p in out.iterdir()} >= {"sweep.csv", "sweep.json", "stroke.png",
                                               "power.png"}
    rows = read_sweep(out)
    assert [r["value"] for r in rows] == pytest.approx([1.2, 1.6, 2.0])


def test_a_killed_sweep_process_resumes_to_the_same_bytes(tmp_path):
    args = ["sweep", "spre", "--param", "load.resistance", "--from", "1", "--to", "3",
            "--points", "40", "--workers", "1", "--no-plots", "--quiet"]
    assert cli(*args, "--out", str(tmp_path / "full")).returncode == 0
    cut = tmp_path / "cut"
    proc = subprocess.Popen([sys.executable, "-m", "freepiston.cli", *args, "--out", str(cut)],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 60
    while time.time() < deadline and proc.poll() is None:
        path = cut / "sweep.csv"
        if path.exists() and path.read_text().count("\n") >= 4:
            break
        time.sleep(0.01)
    proc.kill()
    proc.wait()
    done = read_sweep(cut) if (cut / "sweep.csv").exists() else []
    assert len(done) < 40, "the sweep finished before it could be killed"
    assert cli(*args, "--out", str(cut)).returncode == 0
    assert (cut / "sweep.csv").read_bytes() == (tmp_path / "full" / "sweep.csv").read_bytes()


def test_sweep_help_lists_the_options():
    out = cli("sweep", "--help").stdout
    for word in ("--param", "--from", "--points", "--method", "--elements", "--scheduler",
                 "--workers", "--out"):
        assert word in out


def test_values_are_linear_or_geometric_and_whole_fields_take_whole_values():
    assert linear_values(1.0, 100.0, 3, "log") == pytest.approx((1.0, 10.0, 100.0))
    assert linear_values(1.0, 100.0, 3, "log")[-1] == 100.0
    with pytest.raises(EngineInputError, match="same sign"):
        linear_values(-1.0, 1.0, 3, "log")
    spec = SweepSpec("spre", "solver.regenerator_cells", (2.0, 3.0), ("linearized",))
    assert validate(spec) == "dimensionless"
    assert spec.point_overrides(3.0)["solver.regenerator_cells"] == 3
    with pytest.raises(EngineInputError, match="whole"):
        validate(SweepSpec("spre", "solver.regenerator_cells", (2.0, 2.5), ("linearized",)))


def test_nonlinear_method_is_shooting_with_full_physics_and_nodal_when_matched():
    """The issue's `--method nonlinear` sweeps the limit cycles by shooting; matched physics,
    which the shooting code does not model, falls to the nodal time-domain run."""
    from freepiston.studies.methods import NodalMethod, ShootingMethod, make_method

    assert isinstance(make_method("nonlinear"), ShootingMethod)
    assert isinstance(make_method("nonlinear", physics="matched"), NodalMethod)
    assert isinstance(make_method("nodal", physics="full"), NodalMethod)


def test_rows_of_another_engine_file_are_not_resumed(tmp_path):
    """A sweep resumes only rows made by the same solver sources and engine file: after the
    file changes, the directory is refused, and with ``overwrite`` every row is new."""
    from freepiston.engine.loading import bundled_engines

    path = tmp_path / "engine.toml"
    path.write_text(bundled_engines()["re1000"].read_text())
    spec = SweepSpec(str(path), "load.damping", (400.0, 450.0))
    assert run_sweep(spec, tmp_path / "out", workers=1, progress=False).computed == 2
    assert run_sweep(spec, tmp_path / "out", workers=1, progress=False).computed == 0
    path.write_text(path.read_text().replace('damping = "418.7 N*s/m"', 'damping = "420 N*s/m"'))
    with pytest.raises(FreepistonError, match="another version of freepiston or of the engine"):
        run_sweep(spec, tmp_path / "out", workers=1, progress=False)
    again = run_sweep(spec, tmp_path / "out", workers=1, progress=False, overwrite=True)
    assert again.computed == 2

"""Hostile input: exit status 2 with one line naming field, value and bound, never a
traceback; numerical failures classified; misleading figures marked; workers tied to
their sweep (docs/reliability.md)."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
import time
import warnings

import numpy as np
import pytest

from engine_files import COARSE_CELLS
from freepiston import load_engine
from freepiston.cli import main
from freepiston.errors import EngineInputError, EngineWarning, classify
from freepiston.nodal.steady import WINDOW, SteadyTest


def run_cli(capsys, *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def assert_clean_error(code: int, err: str, *words: str) -> None:
    """Exit 2, one line on stderr naming what is wrong, no traceback."""
    assert code == 2
    assert "Traceback" not in err
    line = err.strip().splitlines()[-1]
    assert line.startswith("freepiston: error: ")
    for word in words:
        assert word in line, (word, line)


SWEEP = ("sweep", "re1000", "--param", "load.damping", "--from", "100", "--to", "200",
         "--quiet", "--no-plots")


@pytest.mark.parametrize(("argv", "words"), [
    (("steady", "re1000", "--set", "gas.mean_pressure=1e30 Pa"),
     ("gas.mean_pressure", "1e+30 Pa", "1e+08 Pa")),
    (("steady", "re1000", "--set", "piston.mass=1e30"), ("piston.mass", "1e+30 kg", "100000")),
    (("steady", "re1000", "--set", "piston.mass=1e-30"), ("piston.mass", "1e-30 kg", "0.0001")),
    (("show", "re1000", "--set", "regenerator.wire_diameter=1 m"),
     ("regenerator.wire_diameter", "1 m", "0.01 m")),
    (("show", "re1000", "--set", "regenerator.wire_diameter=5 mm"),
     ("regenerator.wire_diameter", "housing diameter")),
    (("show", "re1000", "--set", "heater.hydraulic_diameter=1 m"),
     ("heater.hydraulic_diameter", "free_flow_area")),
    (("steady", "re1000", "--elements", ""), ("elements", "none")),
    (("onset", "spre", "--physics", "matched", "--critical", "load.resistance", "--from",
      "1 ohm", "--to", "4 ohm"), ("no_sign_change", "load.resistance")),
    (("simulate", "re1000", "--frequency", "30 Hz", "--cycles", "2", "--quiet", *COARSE_CELLS),
     ("--frequency", "--mode free")),
    (("simulate", "re1000", "--mode", "kinematic", "--displacer-amplitude", "30 mm", "--quiet",
      *COARSE_CELLS),
     ("nonfinite", "compression space through zero volume before a body reaches its stop")),
    ((*SWEEP, "--points", "1000000000"), ("--points", "1000000000", "100000")),
])
def test_hostile_input_is_one_clear_line(capsys, argv, words):
    assert_clean_error(*run_cli(capsys, *argv)[::2], *words)


def test_output_paths_that_cannot_be_used(capsys, tmp_path):
    a_file = tmp_path / "a_file"
    a_file.write_text("not a directory")
    assert_clean_error(*run_cli(capsys, *SWEEP, "--points", "3", "--out", str(a_file))[::2],
                       "--out", "a file")
    code, _, err = run_cli(capsys, "simulate", "re1000", "--mode", "kinematic", "--cycles", "1",
                           "--no-steady", "--quiet", "--cells", "1/1/1", "--out", "/proc/nope")
    assert_clean_error(code, err, "/proc/nope")


def test_numerical_failures_are_classified(capsys, monkeypatch):
    """A singular system or an overflow deep in a solver: exit 2 naming the failure."""
    import freepiston.linearized.solver as solver

    for exc, word in ((np.linalg.LinAlgError("Singular matrix"), "singular"),
                      (OverflowError("math range error"), "nonfinite"),
                      (MemoryError(), "memory")):
        def fail(*args, exc=exc, **kw):
            raise exc

        monkeypatch.setattr(solver, "steady", fail)
        assert_clean_error(*run_cli(capsys, "steady", "re1000")[::2], word, "`steady`")
    assert "ran out of memory" in str(classify(MemoryError(), "sweep"))


def test_a_failed_solve_exits_2_with_its_output_and_a_result_exits_0(capsys, monkeypatch):
    """not_converged is a failure (2, the output still printed); collision is a result (0)."""
    code, out, err = run_cli(capsys, "simulate", "re1000", "--cycles", "3", "--quiet",
                             "--cells", "1/1/1")
    assert code == 2 and "status: not_converged" in out
    assert err.strip().endswith("--cycles, or `freepiston limit-cycle` finds the steady state "
                                "by shooting)")
    import freepiston.cli.limit_cycle as lc
    from freepiston.limit_cycle.shooting import LimitCycle

    monkeypatch.setattr(lc, "find_limit_cycle", lambda e: LimitCycle("not_converged", "toy"))
    code, out, err = run_cli(capsys, "limit-cycle", "re1000", "--json",
                             "--set", "solver.max_cycles=1")
    assert code == 2 and json.loads(out)["shooting"]["status"] == "not_converged"
    assert "freepiston: warning: solver.max_cycles has no effect on limit-cycle" in err
    monkeypatch.setattr(lc, "find_limit_cycle", lambda e: LimitCycle("collision", "toy"))
    assert run_cli(capsys, "limit-cycle", "re1000")[0] == 0


def test_a_transient_cycle_is_not_shown_as_the_engine_figures(capsys):
    """The matched RE-1000 collides in its third cycle: the cycle shown is marked as a
    transient, without efficiency and energy closure, and the JSON says not periodic."""
    code, out, _ = run_cli(capsys, "simulate", "re1000", "--physics", "matched", "--quiet",
                           *COARSE_CELLS)
    assert code == 0 and out.startswith("status: collision")
    assert "a transient, not the periodic state" in out
    assert "efficiency" not in out and "energy closure" not in out
    code, out, _ = run_cli(capsys, "simulate", "re1000", "--physics", "matched", "--quiet",
                           "--json", *COARSE_CELLS)
    data = json.loads(out)
    assert data["status"] == "collision" and data["periodic"] is False


@pytest.mark.parametrize(("source", "overrides", "field"), [
    (None, None, "source"), (42, None, "source"),
    ("re1000", "load.damping=600", "overrides"), ("re1000", ["load.damping=600"], "overrides"),
    ("re1000", {1: 600.0}, "overrides"),
])
def test_python_api_refuses_wrong_types_with_engine_input_error(source, overrides, field):
    with pytest.raises(EngineInputError) as info:
        load_engine(source, overrides=overrides)
    assert info.value.field == field


def test_unusual_values_are_warned_and_bundled_engines_are_not():
    with warnings.catch_warnings():
        warnings.simplefilter("error", EngineWarning)
        for name in ("re1000", "spre"):
            load_engine(name)
    with pytest.warns(EngineWarning, match=r"gas.mean_pressure = 5e\+07 Pa is unusual"):
        load_engine("re1000", overrides={"gas.mean_pressure": "50 MPa"})


def test_the_cli_prints_a_warning_as_one_line(capsys):
    code, _, err = run_cli(capsys, "show", "re1000", "--set", "gas.mean_pressure=50 MPa")
    assert code == 0
    assert err.strip() == ("freepiston: warning: gas.mean_pressure = 5e+07 Pa is unusual for a "
                           "Stirling engine (usually 100000 to 3e+07 Pa)")


# --- the steady-state test -------------------------------------------------------------------
def feed(test: SteadyTest, changes) -> int | None:
    """The 1-based count of changes after which ``test`` said steady (None: never)."""
    for k, change in enumerate(changes, start=1):
        if test.add(np.atleast_1d(change)):
            return k
    return None


def test_a_geometric_approach_stops_when_its_tail_is_below_the_tolerance():
    """d_k = r^k: the remaining drift d_k/(1 - r) is below 1e-5 from k = ln(1e-5 (1-r))/ln r."""
    r, tol = 0.8, 1e-5
    stop = feed(SteadyTest(tol), [r**k for k in range(1, 200)])
    first = int(np.ceil(np.log(tol * (1 - r)) / np.log(r)))
    assert stop == first + 2  # the estimate holds three cycles in a row


def test_integration_noise_below_the_tolerance_is_steady_and_a_slow_drift_is_not():
    """Changes at a noise floor (random sign, no decay) stop a run once the noise is below
    the tolerance; the same size of change in a slow monotone drift (r = 0.995) does not."""
    rng = np.random.default_rng(3)
    noise = 2e-7 * rng.choice([-1.0, 1.0], size=(60, 3)) * rng.uniform(0.5, 1.0, (60, 3))
    stop = feed(SteadyTest(1e-5), noise)
    assert stop is not None and stop <= 2 * WINDOW + 3
    drift = [np.full(3, 2e-7 * 0.995**k) for k in range(60)]
    assert feed(SteadyTest(1e-5), drift) is None


# --- sweep workers die with their parent ------------------------------------------------
WORKER_SCRIPT = textwrap.dedent("""
    import os, sys, time
    from freepiston.studies.methods import register_method
    from freepiston.studies.sweep import SweepSpec, linear_values, run_sweep

    class Sleeper:
        def __init__(self, elements="all", physics="full"):
            pass
        def check(self):
            pass
        def evaluate(self, point, warm):
            time.sleep(60)
            return {"status": "ok"}

    register_method("sleeper", Sleeper)
    print(os.getpid(), flush=True)
    spec = SweepSpec("spre", "load.resistance", linear_values(1.0, 4.0, 4), ("sleeper",),
                     batch_size=1)
    run_sweep(spec, sys.argv[1], workers=2, progress=False)
""")


def children(pid: int) -> list[int]:
    out = []
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/stat") as f:
                    fields = f.read().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == pid:
                out.append(int(entry))
    return out


def alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_sweep_workers_die_when_the_sweep_is_killed(tmp_path):
    proc = subprocess.Popen([sys.executable, "-c", WORKER_SCRIPT, str(tmp_path / "sweep")],
                            stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    try:
        parent = int(proc.stdout.readline())
        deadline = time.time() + 60
        while len(children(parent)) < 2 and time.time() < deadline:
            time.sleep(0.1)
        workers = children(parent)
        assert len(workers) >= 2, "the sweep did not start its workers"
    finally:
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait()
    deadline = time.time() + 5
    while any(alive(w) for w in workers) and time.time() < deadline:
        time.sleep(0.1)
    left = [w for w in workers if alive(w)]
    for w in left:
        os.kill(w, signal.SIGKILL)
    assert not left, f"workers {left} outlived their sweep"


"""Property-based fuzzing of the engine input and the command line (Hypothesis).

Generated ``--set`` overrides of every field, engine files mutated from the bundled
ones (fields dropped, replaced, misspelt), and argument lists of the cheap commands.
Properties of every case: exit status 0 or 2, never an exception out of
:func:`freepiston.cli.main`, no traceback, no NaN or inf printed, JSON output that
parses (strict: no NaN), a one-line error on exit 2, and a small energy closure
whenever a nodal result says it is periodic.

Two profiles: the fast one runs by default (about a hundred cases); the long one,
``pytest -m fuzz_long tests/test_fuzz.py``, runs ``FUZZ_LONG_CASES`` cases (set
``FREEPISTON_FUZZ_LOG=file`` to get one JSON line per case with its duration;
docs/reliability.md reports the last run).
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import re
import tempfile
import time
import tomllib
from pathlib import Path

import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from freepiston.cli import main
from freepiston.engine.loading import bundled_engines
from freepiston.engine.schema import SECTIONS

PERIODIC_SEEN: list[float] = []  # closures of the periodic results the cases produced
FUZZ_LONG_CASES = int(os.environ.get("FREEPISTON_FUZZ_CASES", "10000"))
NONFINITE = re.compile(r"(?<![\w.])-?(nan|inf|infinity)(?![\w.])", re.I)
ENGINES = ("re1000", "spre")
FIELDS = [f"{s}.{f.name}" for s, fs in SECTIONS.items() for f in fs]
UNITS = ["", " Pa", " MPa", " bar", " kg", " g", " m", " mm", " um", " K", " degC", " ohm",
         " N/m", " N*s/m", " Hz", " s", " m^2", " cm^3", " W", " furlong", " V*s/m", " H", " F"]
COMMON = settings(deadline=None, derandomize=False, database=None,
                  suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


def _profile(fast: int, share: float):
    """Settings of the fast profile (the same cases every run), and of the long one (new
    cases every run) with ``share`` of its cases."""
    return (settings(COMMON, max_examples=fast, derandomize=True),
            settings(COMMON, max_examples=max(1, int(share * FUZZ_LONG_CASES))))


# --- running one case --------------------------------------------------------------------
def _strict_json(text: str) -> object:
    def refuse(name: str) -> object:
        raise AssertionError(f"non-finite {name} in the JSON output")

    return json.loads(text, parse_constant=refuse)


def check(argv: list[str]) -> None:
    """Run one command line and assert the properties of the module docstring."""
    out, err = io.StringIO(), io.StringIO()
    clock = time.perf_counter()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(argv)
    _log(argv, code, time.perf_counter() - clock)
    stdout, stderr = out.getvalue(), err.getvalue()
    assert code in (0, 2), (argv, code, stderr)
    assert "Traceback" not in stdout + stderr
    if code == 2:
        assert stderr.strip(), argv
        errors = [line for line in stderr.splitlines() if line.startswith("freepiston")
                  and ": error" in line]
        assert len(errors) <= 1 or "usage:" in stderr, stderr
    if "--json" in argv and "--help" not in argv and stdout.strip():  # exit 2 too: not_converged
        data = _strict_json(stdout)
        _periodic_closure(data)
    else:
        assert not NONFINITE.search(stdout), (argv, stdout)


def _periodic_closure(data: object) -> None:
    if isinstance(data, dict) and data.get("periodic"):
        assert abs(data["energy_closure"]) < 1e-3, data["energy_closure"]
        PERIODIC_SEEN.append(data["energy_closure"])


def _log(argv: list[str], code: int, seconds: float) -> None:
    path = os.environ.get("FREEPISTON_FUZZ_LOG")
    if path:
        with open(path, "a", encoding="utf-8") as f:
            f.write(json.dumps({"argv": argv, "code": code, "s": round(seconds, 4)}) + "\n")


# --- strategies ---------------------------------------------------------------------------
numbers = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0.0, -1.0, 1e-30, 1e30, 1e-9, 1e9, 0.5, 2.0, 100.0]),
    st.integers(min_value=-10**12, max_value=10**12),
)
unit_texts = st.builds(lambda x, u: f"{x!r}{u}", numbers, st.sampled_from(UNITS))
junk = st.text(alphabet=st.characters(codec="utf-8", exclude_categories=["Cs"]), max_size=12)
values = st.one_of(numbers.map(repr), unit_texts, junk, st.sampled_from(
    ["true", "false", '"text"', "[1, 2]", "{a = 1}", "adiabatic", "alternator", "helium"]))
field_paths = st.one_of(st.sampled_from(FIELDS), st.sampled_from(FIELDS).map(lambda p: p[:-1]),
                        junk)
overrides = st.lists(st.builds(lambda p, v: ["--set", f"{p}={v}"], field_paths, values),
                     min_size=1, max_size=3).map(lambda pairs: [w for p in pairs for w in p])
cheap = st.sampled_from([["show"], ["show", "--json"], ["steady", "--json"], ["steady"],
                         ["onset", "--json"]])


def _mutate(raw: dict, section: str, name: str, action: str, value: object) -> dict:
    out = {k: dict(v) if isinstance(v, dict) else v for k, v in raw.items()}
    table = out.setdefault(section, {})
    if not isinstance(table, dict):
        return out
    if action == "drop":
        table.pop(name, None)
    elif action == "misspell":
        if name in table:
            table[name + "x"] = table.pop(name)
    elif action == "drop_table":
        out.pop(section, None)
    else:
        table[name] = value
    return out


def _toml_value(value: object) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return json.dumps(value)  # a TOML basic string is a JSON string
    if isinstance(value, float) and value != value:
        return "nan"
    if isinstance(value, float) and value in (float("inf"), -float("inf")):
        return "inf" if value > 0 else "-inf"
    return repr(value)


def to_toml(raw: dict) -> str:
    top = [f"{k} = {_toml_value(v)}" for k, v in raw.items() if not isinstance(v, dict)]
    tables = [f"\n[{k}]\n" + "\n".join(f"{n} = {_toml_value(x)}" for n, x in v.items())
              for k, v in raw.items() if isinstance(v, dict)]
    return "\n".join(top) + "\n" + "\n".join(tables) + "\n"


RAW = {name: tomllib.loads(path.read_text(encoding="utf-8"))
       for name, path in bundled_engines().items() if name in ENGINES}
mutation = st.builds(
    lambda engine, field, action, value: (engine, *field.split(".", 1), action, value),
    st.sampled_from(ENGINES), st.sampled_from(FIELDS),
    st.sampled_from(["set", "set", "set", "drop", "misspell", "drop_table"]),
    st.one_of(st.floats(), st.integers(-10**6, 10**6), unit_texts, junk, st.booleans()))

COMMANDS = st.sampled_from(["show", "steady", "onset", "critical", "design", "sweep",
                            "simulate", "engines", "limit-cycle", "nonsense"])
WORDS = st.sampled_from(["--json", "--elements", "all", "seed", "none", "gas,load", "",
                         "--points", "2", "3", "-1", "1000000000", "--from", "--to", "1 ohm",
                         "2 ohm", "1e30", "--param", "load.resistance", "load.damping",
                         "piston.mass", "--power", "1 kW", "--frequency", "30 Hz", "--set",
                         "gas.mean_pressure=1e30", "--physics", "matched", "--spacing", "log",
                         "--coefficients", "series", "--order", "0", "--basis", "electric",
                         "re1000", "spre", "nope.toml", "--critical", "--help"])


# --- the properties -------------------------------------------------------------------------
def overrides_case(engine: str, command: list[str], sets: list[str]) -> None:
    check([command[0], engine, *command[1:], *sets])


def mutated_file_case(m: tuple) -> None:
    engine, section, name, action, value = m
    raw = _mutate(RAW[engine], section, name, action, value)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "engine.toml"
        path.write_text(to_toml(raw), encoding="utf-8")
        check(["show", str(path), "--json"])
        check(["steady", str(path), "--json"])


def argv_case(command: str, words: list[str]) -> None:
    if command == "limit-cycle" and "--help" not in words:
        words = [*words, "--set", "gas.mean_pressure=-1"]  # refused before any shooting
    with tempfile.TemporaryDirectory() as tmp:
        argv = [command, *words]
        if command == "sweep":
            argv += ["--out", tmp, "--quiet", "--no-plots", "--workers", "1"]
        if command == "simulate":
            argv += ["--cycles", "2", "--quiet", "--mode", "kinematic", "--cells", "1/1/1",
                     "--no-steady"]
        check(argv)


def periodic_case(xp: float, xd: float, phase: float, frequency: float) -> None:
    """A kinematic run to its periodic state (1/1/1 cells, the default steady tolerance
    1e-4): where it says periodic, its first law must close to 1e-3 (the closure property
    is not vacuous). The closure of a steady run is the energy still stored per cycle, of
    the order of the steady tolerance: at 1e-3 a run at 10 Hz and 4 deg, little heat in,
    closed to 1.2e-3 only."""
    check(["simulate", "re1000", "--mode", "kinematic", "--json", "--quiet", "--cycles", "400",
           "--piston-amplitude", f"{xp} mm", "--displacer-amplitude", f"{xd} mm",
           "--phase", f"{phase}", "--frequency", f"{frequency} Hz",
           "--cells", "1/1/1", "--set", "solver.steady_tolerance=1e-4"])


FAST_O, LONG_O = _profile(60, 0.5)
FAST_P, LONG_P = settings(COMMON, max_examples=3, derandomize=True), settings(
    COMMON, max_examples=max(1, FUZZ_LONG_CASES // 200))
periodic_given = given(st.floats(0.5, 10.0), st.floats(0.5, 10.0), st.floats(0.0, 180.0),
                       st.floats(10.0, 60.0))
FAST_F, LONG_F = _profile(25, 0.25)
FAST_A, LONG_A = _profile(40, 0.25)
overrides_given = given(st.sampled_from(ENGINES), cheap, overrides)
argv_given = given(COMMANDS, st.lists(WORDS, max_size=8))


@FAST_O
@overrides_given
def test_overrides(engine, command, sets):
    overrides_case(engine, command, sets)


@FAST_F
@given(mutation)
def test_mutated_engine_files(m):
    mutated_file_case(m)


@FAST_A
@argv_given
def test_argument_lists(command, words):
    argv_case(command, words)


@FAST_P
@periodic_given
@example(10.0, 8.0, 4.0, 10.0)  # found by the long profile at steady tolerance 1e-3
def test_periodic_runs_close_the_first_law(xp, xd, phase, frequency):
    periodic_case(xp, xd, phase, frequency)


@pytest.mark.fuzz_long
@LONG_P
@periodic_given
def test_periodic_runs_close_the_first_law_long(xp, xd, phase, frequency):
    periodic_case(xp, xd, phase, frequency)


@pytest.mark.fuzz_long
@LONG_O
@overrides_given
def test_overrides_long(engine, command, sets):
    overrides_case(engine, command, sets)


@pytest.mark.fuzz_long
@LONG_F
@given(mutation)
def test_mutated_engine_files_long(m):
    mutated_file_case(m)


@pytest.mark.fuzz_long
@LONG_A
@argv_given
def test_argument_lists_long(command, words):
    argv_case(command, words)


def test_some_cases_reach_a_periodic_state():
    """The fast profile produced periodic results (their closures checked), when it ran."""
    if os.environ.get("PYTEST_XDIST_WORKER"):
        pytest.skip("cases ran in other processes")
    periodic_case(5.0, 5.0, 60.0, 30.0)
    assert PERIODIC_SEEN


def test_the_checks_can_fail():
    """The properties are not vacuous: non-finite JSON and printed NaN are caught."""
    with pytest.raises(AssertionError):
        _strict_json('{"a": NaN}')
    assert NONFINITE.search("  efficiency   nan") and not NONFINITE.search("information")
    with pytest.raises(AssertionError):
        _periodic_closure({"periodic": True, "energy_closure": 0.5})

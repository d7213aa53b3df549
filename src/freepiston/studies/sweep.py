"""Parameter sweeps: any numeric engine field, any method, resumable, in parallel.

A :class:`SweepSpec` names the engine, the dotted field path, its values and the
methods. :func:`run_sweep` evaluates every (point, method) and writes one CSV row
per point as soon as it is known (one ``write`` of a whole line, flushed and
synced), so an interrupted sweep restarted with the same spec computes only the
missing points. When every point is done the file is rewritten sorted by point
index (atomically), so a resumed sweep and an uninterrupted one give the same
bytes.

Points run on *continuation chains*: contiguous runs of ``batch_size`` points of
one method, evaluated in order, each receiving the previous point's row as a
warm start. Chains are the unit of parallel work (local processes by default, a
Dask cluster with ``scheduler=``). Chain boundaries depend only on the spec, never
on the number of workers, so results do not depend on how the sweep was run.
"""

from __future__ import annotations

import contextlib
import csv
import hashlib
import io
import json
import math
import os
import pickle
import shutil
import warnings
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import asdict, dataclass, field
from functools import lru_cache
from pathlib import Path

from ..engine.fields import field_of, numeric_field
from ..engine.loading import bundled_engines, load_engine, read_engine_file
from ..engine.model import Engine
from ..errors import EngineInputError, FreepistonError, FreepistonWarning, SolverError
from .methods import RESULT_KEYS, PointInput, make_method, method_names
from .progress import Progress

COLUMNS = (
    "index", "parameter", "value", "unit", "method", "elements", "physics", "status",
    "frequency_hz", "piston_amplitude_m", "displacer_amplitude_m", "stroke_ratio", "phase_deg",
    "power_indicated_w", "power_useful_w", "power_dissipated_w", "heat_in_w", "efficiency",
    "T_wh_k", "T_wk_k", "power_turbulent_w", "message", "solved", "branch", "folds",
    "events",
)
# text columns: folds, the parameter values of the folds passed since the previous point
# (";"-separated); events, what happened there (method harmonic)
NUMERIC_COLUMNS = tuple(c for c in COLUMNS[8:] if c not in ("message", "solved", "folds",
                                                            "events"))
CSV_NAME, SPEC_NAME = "sweep.csv", "sweep.json"
MAX_POINTS = 100_000  # points of one sweep (a row each; more would not fit a plot or memory)
DEFAULT_CHAINS = 8  # a sweep is cut into this many continuation chains per method

Row = dict[str, str]
Done = tuple[Row, object]  # a row and the solver's warm-start state (or None)


# --- the specification ------------------------------------------------------------------
@dataclass(frozen=True)
class SweepSpec:
    """What to sweep. ``values`` in SI; ``overrides`` apply to every point."""

    engine: str
    param: str
    values: tuple[float, ...]
    methods: tuple[str, ...] = ("linearized",)
    elements: str = "all"
    physics: str = "full"
    overrides: tuple[tuple[str, object], ...] = ()
    batch_size: int = 0  # 0: len(values) / DEFAULT_CHAINS, rounded up
    # operating targets (freepiston.studies.targets): (output, value text or None: the
    # swept quantity, then ``param`` names that output) and the fields solved for them
    targets: tuple[tuple[str, str | None], ...] = ()
    vary: tuple[str, ...] = ()

    @property
    def chain_length(self) -> int:
        return self.batch_size or max(1, math.ceil(len(self.values) / DEFAULT_CHAINS))

    @property
    def swept_target(self) -> bool:
        """The swept quantity is an operating target's value, not an engine field."""
        return any(text is None for _, text in self.targets)

    def point_overrides(self, value: float) -> dict[str, object]:
        if self.swept_target:
            return dict(self.overrides)
        f = field_of(self.param)
        whole = f is not None and f.kind == "int" and float(value).is_integer()
        return {**dict(self.overrides), self.param: int(value) if whole else float(value)}

    def to_json(self) -> dict:
        data = asdict(self)
        data["values"] = [repr(float(v)) for v in self.values]
        data["overrides"] = [[k, v] for k, v in self.overrides]
        data["targets"] = [list(t) for t in self.targets]
        data["vary"] = list(self.vary)
        return data


SPACINGS = ("linear", "log")


def linear_values(start: float, stop: float, points: int, spacing: str = "linear"
                  ) -> tuple[float, ...]:
    """``points`` values from ``start`` to ``stop`` (both included), evenly spaced
    (``linear``) or in geometric progression (``log``, same-signed ends)."""
    if isinstance(points, bool) or int(points) != points or not 2 <= points <= MAX_POINTS:
        raise EngineInputError("--points", points, f"expected a whole number >= 2 and <= "
                               f"{MAX_POINTS} (split a larger sweep into ranges)")
    if not (math.isfinite(start) and math.isfinite(stop)):
        raise EngineInputError("--from/--to", (start, stop), "expected finite numbers")
    if start == stop:
        raise EngineInputError("--to", stop, "must differ from --from")
    if spacing not in SPACINGS:
        raise EngineInputError("--spacing", spacing, "allowed: " + ", ".join(SPACINGS))
    n = int(points)
    if spacing == "linear":
        return tuple(start + (stop - start) * i / (n - 1) for i in range(n))
    if start * stop <= 0:
        raise EngineInputError("--from/--to", (start, stop),
                               "log spacing needs two nonzero values of the same sign")
    ratio = stop / start
    return (*(start * ratio ** (i / (n - 1)) for i in range(n - 1)), stop)


def parse_methods(text: str | Sequence[str]) -> tuple[str, ...]:
    """``"both"`` -> linearized and nonlinear; ``"a,b"`` -> both names, checked."""
    parts = [text] if isinstance(text, str) else list(text)
    names: list[str] = []
    for part in parts:
        for word in str(part).split(","):
            word = word.strip()
            chosen = ("linearized", "nonlinear") if word == "both" else (word,)
            for name in chosen:
                if name not in method_names():
                    raise EngineInputError("--method", word,
                                           "allowed: both, " + ", ".join(method_names()))
                if name not in names:
                    names.append(name)
    if not names:
        raise EngineInputError("--method", text, "give at least one method")
    return tuple(names)


@lru_cache(maxsize=16)
def _raw(source: str) -> dict:
    return read_engine_file(source)[0]


def engine_at(spec: SweepSpec, value: float) -> Engine:
    """The engine of ``spec`` with the swept field set to ``value``."""
    return load_engine(_raw(spec.engine), overrides=spec.point_overrides(value))


def validate(spec: SweepSpec) -> str:
    """Check the spec before any solve (clear input errors); return the field's SI unit."""
    if len(spec.values) < 2:
        raise EngineInputError("--points", len(spec.values), "expected a whole number >= 2")
    if len(set(spec.values)) != len(spec.values):
        raise EngineInputError("--from/--to", spec.values, "the values must be distinct")
    f = None if spec.swept_target else numeric_field(spec.param, spec.values[0])
    if spec.targets or spec.vary:
        from .targets import check_sweep

        unit = check_sweep(spec)
    else:
        unit = f.unit or "dimensionless"
    if f is not None and f.kind == "int" and any(not float(v).is_integer()
                                                 for v in spec.values):
        raise EngineInputError(spec.param, list(spec.values),
                               "a whole-number field: choose --points to give whole values")
    engine_at(spec, spec.values[0])
    for value in spec.values[1:]:
        engine_at(spec, value)  # every value must be a valid engine (bounds, physics)
    if spec.batch_size < 0:
        raise EngineInputError("--batch-size", spec.batch_size, "expected a whole number >= 1")
    for name in spec.methods:
        make_method(name, spec.elements, spec.physics).check()
    return unit


# --- rows ---------------------------------------------------------------------------------
def format_value(value: object) -> str:
    """A CSV cell: floats in shortest round-trip form, None empty."""
    if value is None:
        return ""
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, int | float):
        return repr(float(value))
    return str(value)


def parse_row(row: Mapping[str, str]) -> dict[str, object]:
    """A CSV row back to numbers (empty cells: None); exact for what we wrote."""
    out: dict[str, object] = dict(row)
    for key in ("value", *NUMERIC_COLUMNS):
        text = row.get(key, "")
        out[key] = float(text) if text not in ("", None) else None
    out["index"] = int(row["index"])
    return out


def fold_values(row: Mapping[str, object]) -> list[float]:
    """The parameter values of the folds passed between the previous point and ``row``."""
    text = str(row.get("folds") or "")
    return [float(v) for v in text.split(";") if v]


def turbulent_power(engine: Engine, result: Mapping[str, object]) -> float | None:
    """Cycle-mean power of the turbulent term ``Psi_tr V|V|`` at the fundamental motion.

    ``V_w = (A_p y_p' - (2 A_d - A_r) y_d')/2`` (seed 000 Eq. 10) with
    ``y_d = X_d sin wt``, ``y_p = X_p sin(wt - phi)``: amplitude
    ``V_max = (w/2) |A_p X_p e^{-i phi} - (2 A_d - A_r) X_d|`` and mean
    ``Psi_tr <|V|^3> = Psi_tr (4/(3 pi)) V_max^3``, with the nominal ``Psi_tr`` (the file's
    mean pressure and the source temperatures: the linearized element ``friction_state``
    takes it at the gas state instead, and ``passage_flows`` each passage at its own flow).
    """
    from ..physics.correlations import pressure_drop_coefficients
    from ..physics.laws import turbulent_dissipation

    try:
        f = float(result["frequency_hz"])  # type: ignore[arg-type]
        xp = float(result["piston_amplitude_m"])  # type: ignore[arg-type]
        xd = float(result["displacer_amplitude_m"])  # type: ignore[arg-type]
        phi = math.radians(float(result["phase_deg"]))  # type: ignore[arg-type]
    except (KeyError, TypeError, ValueError):
        return None
    if not all(math.isfinite(x) for x in (f, xp, xd, phi)):
        return None
    ap, ad, ar = engine.piston.area, engine.displacer.area, engine.displacer.rod_area
    amplitude = math.pi * f * abs(ap * xp * complex(math.cos(phi), -math.sin(phi))
                                  - (2 * ad - ar) * xd)
    return turbulent_dissipation(pressure_drop_coefficients(engine)[1], amplitude)


def classify(engine: Engine, result: dict[str, object]) -> dict[str, object]:
    """Report a stroke beyond a stroke limit as ``collision`` even if the solver did not."""
    if result.get("status") != "ok":
        return result
    for body, key in ((engine.piston, "piston_amplitude_m"),
                      (engine.displacer, "displacer_amplitude_m")):
        amplitude = result.get(key)
        if amplitude is not None and abs(float(amplitude)) > body.stroke_limit * (1 + 1e-9):
            return {**result, "status": "collision",
                    "message": f"{key} {float(amplitude):.4g} m beyond the stroke limit "
                               f"{body.stroke_limit:.4g} m"}
    return result


def make_row(spec: SweepSpec, unit: str, index: int, method: str,
             result: Mapping[str, object], engine: Engine | None) -> Row:
    """One formatted CSV row from a method's result."""
    data: dict[str, object] = {
        "index": index, "parameter": spec.param, "value": spec.values[index], "unit": unit,
        "method": method, "elements": spec.elements, "physics": spec.physics,
        **{k: result.get(k) for k in RESULT_KEYS}, "solved": result.get("solved"),
        "branch": result.get("branch"), "folds": result.get("folds"),
        "events": result.get("events"),
    }
    if data["power_turbulent_w"] is None and engine is not None \
            and data["status"] in ("ok", "collision"):
        data["power_turbulent_w"] = turbulent_power(engine, result)
    row = {k: format_value(data.get(k)) for k in COLUMNS}
    row["index"] = str(index)
    return row


def evaluate_point(spec: SweepSpec, unit: str, index: int, method: str, evaluator,
                   warm: Mapping[str, object] | None) -> Done:
    """Evaluate one point: its row and the solver's warm-start state (or None).

    A failure becomes a row with its status, never a lost point.
    """
    engine, state = None, None
    try:
        value = spec.values[index]
        engine = engine_at(spec, value)
        point = PointInput(engine, spec.engine, spec.point_overrides(value), spec.elements,
                           spec.physics)
        if spec.vary:
            from .targets import solve_point

            result, state = solve_point(spec, index, point, evaluator, warm)
        else:
            result = dict(evaluator.evaluate(point, warm))
            state = result.pop("state", None)
        result = classify(engine, result)
        if not result.get("status"):
            result["status"] = "ok"
    except SolverError as exc:
        result = {"status": exc.status, "message": str(exc)}
    except FreepistonError as exc:
        result = {"status": "error", "message": str(exc)}
    except Exception as exc:  # a solver bug must not lose the sweep; recomputed on resume
        result = {"status": "error", "message": f"{type(exc).__name__}: {exc}"}
    return make_row(spec, unit, index, method, result, engine), state


# --- chains -----------------------------------------------------------------------------
@dataclass
class Chain:
    """Contiguous points of one method, evaluated in order with warm starts.

    ``done`` holds rows already on file (by index); they are not recomputed but
    still serve as warm starts for the next point, with the solver state saved
    with them (``states``, for the points just before a missing one).
    """

    method: str
    indices: tuple[int, ...]
    done: dict[int, Row] = field(default_factory=dict)
    states: dict[int, object] = field(default_factory=dict)

    @property
    def missing(self) -> int:
        return sum(i not in self.done for i in self.indices)


def make_chains(spec: SweepSpec, done: Mapping[tuple[str, int], Row],
                load_state: Callable[[str, int], object] | None = None) -> list[Chain]:
    """The chains with missing points, with their done rows and the states they need."""
    n = len(spec.values)
    chains = []
    for method in spec.methods:
        whole = getattr(make_method(method, spec.elements, spec.physics), "whole_chain", False)
        size = n if whole else spec.chain_length
        for start in range(0, n, size):
            idx = tuple(range(start, min(n, start + size)))
            chain = Chain(method, idx, {i: done[(method, i)] for i in idx
                                        if (method, i) in done})
            if load_state is not None:
                chain.states = {i: load_state(method, i) for i in idx
                                if i in chain.done and i + 1 in idx and i + 1 not in chain.done}
            chains.append(chain)
    return [c for c in chains if c.missing]


def run_chain(spec: SweepSpec, unit: str, chain: Chain,
              emit: Callable[[Done], None] | None = None) -> list[Done]:
    """Evaluate the missing points of a chain in order; ``emit`` each new (row, state).

    The warm start of a point is the previous point's row, parsed as written on
    file, with the solver's state under ``"state"`` when it left one.
    """
    evaluator = make_method(chain.method, spec.elements, spec.physics)
    warm: dict[str, object] | None = None
    out = []
    for i in chain.indices:
        row, state = chain.done.get(i), chain.states.get(i)
        if row is None:
            row, state = evaluate_point(spec, unit, i, chain.method, evaluator, warm)
            out.append((row, state))
            if emit is not None:
                emit((row, state))
        warm = parse_row(row)
        if state is not None:
            warm["state"] = state
    return out


# --- the results file -----------------------------------------------------------------------
def _line(row: Row) -> str:
    buf = io.StringIO()
    csv.writer(buf, lineterminator="\n").writerow([row[c] for c in COLUMNS])
    return buf.getvalue()


def model_fingerprint(engine: str) -> str:
    """A digest of the models a sweep's rows come from: freepiston's Python sources and the
    engine file (a bundled name or a path). A sweep resumes only rows of the same
    fingerprint, so that a changed solver or engine file never passes off old rows."""
    h = hashlib.sha256(_sources_digest().encode())
    path = bundled_engines().get(engine) or Path(engine)
    if path.is_file():
        h.update(path.read_bytes())
    return h.hexdigest()[:16]


@lru_cache(maxsize=1)
def _sources_digest() -> str:
    root = Path(__file__).resolve().parents[1]
    h = hashlib.sha256()
    for path in sorted(root.rglob("*.py")):
        h.update(path.relative_to(root).as_posix().encode())
        h.update(path.read_bytes())
    return h.hexdigest()


class SweepStore:
    """``DIR/sweep.csv`` (rows) and ``DIR/sweep.json`` (the spec that wrote them)."""

    def __init__(self, out_dir: str | Path, spec: SweepSpec):
        self.dir = Path(out_dir)
        self.csv, self.spec_file = self.dir / CSV_NAME, self.dir / SPEC_NAME
        self.spec = spec
        self.rows: dict[tuple[str, int], Row] = {}

    def open(self, overwrite: bool = False) -> None:
        """Create the directory, or reload the rows of the same sweep, dropping errors.

        A different sweep in the directory is an error, or with ``overwrite`` discarded.
        """
        if self.dir.exists() and not self.dir.is_dir():
            raise EngineInputError("--out", str(self.dir), "a directory for the sweep's files; "
                                   "this is a file")
        self.dir.mkdir(parents=True, exist_ok=True)
        data = {**self.spec.to_json(), "model": model_fingerprint(self.spec.engine)}
        spec_json = json.dumps(data, indent=1, sort_keys=True)
        if self.spec_file.exists():
            same = self.spec_file.read_text(encoding="utf-8") == spec_json
            if not same and not overwrite:
                raise FreepistonError(
                    f"{self.dir} holds a different sweep ({self.spec_file}: another spec, "
                    "or made by another version of freepiston or of the engine file); use "
                    "another --out, or --overwrite to start again")
            self.rows = self._read() if same else {}
        self._atomic_write(self.spec_file, spec_json)
        self._atomic_write(self.csv, self._text(self.rows.values()))

    def _read(self) -> dict[tuple[str, int], Row]:
        if not self.csv.exists():
            return {}
        text = self.csv.read_text(encoding="utf-8")
        if not text.endswith("\n"):  # a line cut by the interruption
            text = text[: text.rfind("\n") + 1]
        reader = csv.DictReader(io.StringIO(text))
        if tuple(reader.fieldnames or ()) != COLUMNS:
            raise FreepistonError(f"{self.csv}: unexpected columns; use --overwrite")
        rows = {}
        for row in reader:
            problem = self._problem(row)
            if problem:
                warnings.warn(FreepistonWarning(
                    f"{self.csv}, line {reader.line_num}: {problem}; the point is recomputed"),
                    stacklevel=2)
            elif row["status"] != "error":
                rows[(row["method"], int(row["index"]))] = dict(row)
        return rows

    def _problem(self, row: Mapping[str, str | None]) -> str:
        """Why a row read back cannot be kept ("" if it can): cut, corrupted or foreign."""
        if None in row or any(row[c] is None for c in COLUMNS):
            return "a corrupted row (wrong number of cells)"
        try:
            i = int(row["index"])
            parse_row(row)
        except ValueError as exc:
            return f"a corrupted row ({exc})"
        if not (0 <= i < len(self.spec.values) and row["method"] in self.spec.methods
                and row["value"] == format_value(self.spec.values[i])):
            return "a row of no point of this sweep"
        return ""

    def _text(self, rows: Iterable[Row]) -> str:
        return _line({c: c for c in COLUMNS}) + "".join(_line(r) for r in rows)

    @staticmethod
    def _atomic_write(path: Path, text: str) -> None:
        tmp = path.with_name(path.name + ".tmp")
        with open(tmp, "w", encoding="utf-8", newline="") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)

    def state_path(self, method: str, index: int) -> Path:
        return self.dir / "states" / f"{method}-{index}.pickle"

    def load_state(self, method: str, index: int) -> object:
        """The warm-start state saved with a row, or None."""
        path = self.state_path(method, index)
        try:
            return pickle.loads(path.read_bytes())
        except (OSError, pickle.UnpicklingError, EOFError, AttributeError):
            return None

    def append(self, row: Row, state: object = None) -> None:
        """Append one row as one write, flushed to disk (its state saved first)."""
        if state is not None:
            path = self.state_path(row["method"], int(row["index"]))
            path.parent.mkdir(exist_ok=True)
            tmp = path.with_name(path.name + ".tmp")
            tmp.write_bytes(pickle.dumps(state))
            os.replace(tmp, path)
        self.rows[(row["method"], int(row["index"]))] = row
        with open(self.csv, "a", encoding="utf-8", newline="") as f:
            f.write(_line(row))
            f.flush()
            os.fsync(f.fileno())

    def sorted_rows(self) -> list[Row]:
        order = {m: k for k, m in enumerate(self.spec.methods)}
        return [self.rows[k] for k in sorted(self.rows, key=lambda k: (k[1], order[k[0]]))]

    def finish(self) -> None:
        """Rewrite the file sorted by point index, then method; drop the saved states."""
        self._atomic_write(self.csv, self._text(self.sorted_rows()))
        shutil.rmtree(self.dir / "states", ignore_errors=True)


# --- running -------------------------------------------------------------------------------
@dataclass
class SweepResult:
    """The rows of a finished sweep and where they are."""

    spec: SweepSpec
    rows: list[dict[str, object]]
    csv_path: Path | None
    computed: int

    def by_method(self, method: str) -> list[dict[str, object]]:
        return [r for r in self.rows if r["method"] == method]

    def status_counts(self) -> dict[str, int]:
        counts: dict[str, int] = {}
        for r in self.rows:
            counts[str(r["status"])] = counts.get(str(r["status"]), 0) + 1
        return counts


def run_sweep(spec: SweepSpec, out_dir: str | Path | None = None, *, workers: int | None = None,
              scheduler: object | None = None, progress: bool = True, overwrite: bool = False,
              on_row: Callable[[Row], None] | None = None) -> SweepResult:
    """Run (or resume) a sweep; rows go to ``out_dir/sweep.csv`` as they finish.

    ``workers``: local processes (default: the number of cores; 1 runs in this
    process). ``scheduler``: a Dask scheduler address or ``distributed.Client``.
    ``on_row`` is called in this process after each row is on disk. The same sweep
    already in ``out_dir`` is resumed; a different one is refused unless ``overwrite``.
    """
    from .parallel import run_chains

    unit = validate(spec)
    store = SweepStore(out_dir, spec) if out_dir is not None else None
    if store is not None:
        store.open(overwrite=overwrite)
    done = store.rows if store is not None else {}
    chains = make_chains(spec, done, store.load_state if store is not None else None)
    total = len(spec.values) * len(spec.methods)
    bar = Progress(total, total - sum(c.missing for c in chains), enabled=progress)
    collected: dict[tuple[str, int], Row] = dict(done)

    def handle(item: Done) -> None:
        row, state = item
        collected[(row["method"], int(row["index"]))] = row
        if store is not None:
            store.append(row, state)
        bar.advance()
        if on_row is not None:
            on_row(row)

    try:
        run_chains(spec, unit, chains, handle, workers=workers, scheduler=scheduler)
    finally:
        bar.close()
    if store is not None:
        store.finish()
    order = {m: k for k, m in enumerate(spec.methods)}
    keys = sorted(collected, key=lambda k: (k[1], order[k[0]]))
    rows = [parse_row(collected[k]) for k in keys]
    return SweepResult(spec, rows, store.csv if store else None,
                       computed=sum(c.missing for c in chains))


def read_sweep(path: str | Path) -> list[dict[str, object]]:
    """The rows of a sweep CSV (a file or a sweep directory), numbers parsed."""
    path = Path(path)
    if path.is_dir():
        path = path / CSV_NAME
    with contextlib.ExitStack() as stack:
        f = stack.enter_context(open(path, encoding="utf-8", newline=""))
        return [parse_row(r) for r in csv.DictReader(f)]

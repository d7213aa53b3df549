"""Benchmark of the nodal driver's options object against the positional ``advance``.

``integrators.advance`` takes its step controls and output buffers as two NamedTuples
(:class:`~freepiston.nodal.integrators.Controls`, ``Outputs``) instead of 20 positional
arguments. This measures, in one process, that the compiled loop is not slower: the
RE-1000 nodal model (free mode) is integrated by the current ``advance`` and by the
positional one of revision ``--baseline`` (its ``nodal/integrators.py``, loaded beside
the current right-hand side, so that only the loop's calling convention differs), two
ways: one call over ``--span`` periods (the hot loop) and ``--cycles`` calls of one
cycle each (the call overhead, as ``simulate`` pays it). Runs alternate, the best of
``--repeats`` counts. Prints the wall times, the ratios (current / baseline) and the
largest difference between the two end states (it should be 0: the same arithmetic).

    python benchmarks/nodal_driver.py [--baseline REV] [--span 20] [--cycles 40]
                                      [--repeats 5] [--method dopri5|rosenbrock]
"""

from __future__ import annotations

import argparse
import importlib.util
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

BASELINE = "f524562"  # the split of kernels.py: advance with positional arguments
ROOT = Path(__file__).resolve().parents[1]


def load_baseline(rev: str, directory: str):
    """The module ``nodal/integrators.py`` of ``rev``, imported inside ``freepiston.nodal``."""
    source = subprocess.run(["git", "show", f"{rev}:src/freepiston/nodal/integrators.py"],
                            cwd=ROOT, check=True, capture_output=True, text=True).stdout
    path = Path(directory) / "baseline_integrators.py"
    path.write_text(source)
    name = "freepiston.nodal.baseline_integrators"
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


def build(method: str):
    from freepiston import load_engine
    from freepiston.engine.loading import reference_engine_file
    from freepiston.nodal import NodalOptions, build_model

    engine = load_engine(reference_engine_file("re1000_2019"))
    return build_model(engine, NodalOptions(method=method))


def run_current(model, span: float, to_crossing: bool, calls: int):
    from freepiston.nodal import integrators

    rtol, atol = model.tolerances()
    period = 1.0 / model.frequency_estimate
    out = integrators.outputs(8, model.y0.size)
    y, t, h = model.y0.copy(), 0.0, period * 1e-4
    start = time.perf_counter()
    for _ in range(calls):
        ctl = integrators.controls(model.method_code, rtol, atol, period / 20.0, 10**8,
                                   t + span * period, to_crossing, 0.0, t, period)
        _, t, h, _, _ = integrators.advance(y, t, h, model.scal, model.cell, model.ip, ctl, out)
    return time.perf_counter() - start, y


def run_baseline(old, model, span: float, to_crossing: bool, calls: int):
    rtol, atol = model.tolerances()
    period = 1.0 / model.frequency_estimate
    samp, ts, ycross, info = np.empty((8, model.y0.size)), np.empty(8), np.empty(
        model.y0.size), np.zeros(5)
    y, t, h = model.y0.copy(), 0.0, period * 1e-4
    start = time.perf_counter()
    for _ in range(calls):
        _, t, h, _, _ = old.advance(y, t, h, model.scal, model.cell, model.ip, rtol, atol,
                                    t + span * period, period / 20.0, to_crossing, 0.0, t,
                                    period, samp, ts, 10**8, ycross, info, model.method_code)
    return time.perf_counter() - start, y


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--baseline", default=BASELINE)
    ap.add_argument("--span", type=float, default=20.0, help="periods of the one long call")
    ap.add_argument("--cycles", type=int, default=40, help="calls of one cycle each")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--method", default="dopri5", choices=("dopri5", "rosenbrock"))
    args = ap.parse_args()
    model = build(args.method)
    with tempfile.TemporaryDirectory() as directory:
        old = load_baseline(args.baseline, directory)
        cases = {"one call": (args.span, False, 1), "cycle by cycle": (20.0, True, args.cycles)}
        for label, (span, crossing, calls) in cases.items():
            run_current(model, 0.05, crossing, 1)  # compile both first
            run_baseline(old, model, 0.05, crossing, 1)
            new_t, old_t = [], []
            for _ in range(args.repeats):
                wall, y_new = run_current(model, span, crossing, calls)
                new_t.append(wall)
                wall, y_old = run_baseline(old, model, span, crossing, calls)
                old_t.append(wall)
            diff = float(np.max(np.abs(y_new - y_old) / model.scale))
            print(f"{label:>15}: options object {min(new_t):.3f} s, positional "
                  f"{min(old_t):.3f} s, ratio {min(new_t) / min(old_t):.3f}, "
                  f"largest scaled state difference {diff:.1e}")


if __name__ == "__main__":
    main()

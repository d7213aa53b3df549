"""``python -m freepiston.limit_cycle ENGINE [--set path=value ...] [--compare] [--json]``

Prints the limit cycle found by shooting, its Floquet multipliers and the timing;
``--compare`` also integrates to steady state by brute force and prints both.
"""

from __future__ import annotations

import argparse
import json
import sys
import time

from ..engine import load_engine, parse_overrides
from ..errors import FreepistonError
from .brute_force import steady_by_integration
from .shooting import LimitCycle, find_limit_cycle

KEYS = ("status", "frequency_hz", "piston_amplitude_m", "displacer_amplitude_m",
        "stroke_ratio", "phase_deg", "power_indicated_w", "power_useful_w",
        "power_dissipated_w", "heat_in_w", "efficiency", "floquet_max_abs", "stable")


def _report(cycle: LimitCycle, seconds: float, label: str) -> None:
    data = cycle.to_dict()
    print(f"{label}: {cycle.status} in {seconds:.2f} s ({cycle.message})")
    for key in KEYS[1:]:
        if data.get(key) is not None:
            print(f"  {key:24s} {data[key]:.7g}" if not isinstance(data[key], bool)
                  else f"  {key:24s} {data[key]}")
    fl = cycle.floquet
    if fl is not None:
        print(f"  phase multiplier         {fl.phase.real:.9f}  (|mu - 1| = "
              f"{abs(fl.phase - 1.0):.1e}, eigenvector alignment {fl.phase_alignment:.6f})")
        print(f"  mass multiplier          {fl.mass:.12f}")
        print("  largest others           " + ", ".join(
            f"{m.real:.5f}" + (f"{m.imag:+.5f}j" if m.imag else "") for m in fl.nontrivial[:8]))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m freepiston.limit_cycle",
                                     description="Limit cycle of the nodal model by shooting.")
    parser.add_argument("engine", help="bundled engine name or TOML file")
    parser.add_argument("--set", action="append", default=[], metavar="PATH=VALUE",
                        help="override an engine field (repeatable)")
    parser.add_argument("--compare", action="store_true",
                        help="also integrate to steady state by brute force")
    parser.add_argument("--json", action="store_true", help="print JSON instead of text")
    args = parser.parse_args(argv)
    try:
        engine = load_engine(args.engine, overrides=parse_overrides(args.set))
        clock = time.perf_counter()
        cycle = find_limit_cycle(engine)
        t_shoot = time.perf_counter() - clock
        reference, t_ref = None, 0.0
        if args.compare:
            clock = time.perf_counter()
            reference = steady_by_integration(engine)
            t_ref = time.perf_counter() - clock
    except FreepistonError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    if args.json:
        out = {"shooting": cycle.to_dict(), "shooting_s": t_shoot}
        if reference is not None:
            out.update(brute_force=reference.to_dict(), brute_force_s=t_ref)
        print(json.dumps(out, indent=2, allow_nan=False))
        return 0
    _report(cycle, t_shoot, "shooting")
    if reference is not None:
        _report(reference, t_ref, "brute force")
        if cycle.summary is not None and reference.summary is not None:
            for key in ("piston_amplitude_m", "displacer_amplitude_m"):
                a, b = getattr(cycle.summary, key), getattr(reference.summary, key)
                print(f"  relative difference in {key}: {(a - b) / b:.2e}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

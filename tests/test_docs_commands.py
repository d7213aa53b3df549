"""Every ``freepiston`` command shown in README.md and docs/*.md runs as documented.

The commands are read from the fenced code blocks: each ``freepiston ...`` line of a
``bash`` block (continuation lines joined, comments dropped; of the install lines
only the command they end with), and each ``$ freepiston ...`` line of a plain block,
whose following lines are the output the text shows. Each runs in this process
through :func:`freepiston.cli.main` with its output paths (``--out``, ``--plots``,
``--figures``, ``--sweeps``) moved into a temporary directory, and must exit 0 and
print what the text says it prints: the output lines of its ``$`` block, or of the
``text`` block that follows its ``bash`` block (progress lines, which carry timings,
left out). The commands of ``SLOW`` take minutes and run with ``pytest -m slow``.
"""

from __future__ import annotations

import re
import shlex
from dataclasses import dataclass
from pathlib import Path

import pytest

from freepiston.cli import main

ROOT = Path(__file__).resolve().parents[1]
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
FENCE = re.compile(r"^```(\w*)\n(.*?)^```\n(?:\s*\n)?(?:```text\n(.*?)^```)?", re.S | re.M)
OUTPUT_OPTIONS = ("--out", "--plots", "--figures", "--sweeps")
INSTALL = re.compile(r"^.*&& \.venv/bin/(?=freepiston )")
TIMING = re.compile(r"elapsed|\d s\b|wall")  # a line with a wall time is not compared
# commands that take minutes: run with ``pytest -m slow`` (the whole SPRE study of 2 x 121
# points per curve; the brute-force integration of a thousand cycles next to shooting;
# shooting after a free run of some 700 cycles with centering ports; continuation through
# the spre's fold at N = 12 and a sweep across it; the RE-1000 test section of the
# validation report, four solves by operating targets and a stroke series; the
# grid-convergence tables up to 16/64/16 cells and the calibration on the converged grid)
REFERENCE = "src/freepiston/engines/reference/re1000_2019.toml"
GRIDS = "1/4/1,2/8/2,2/16/2,4/16/4,4/32/4,8/32/8,8/64/8,16/64/16"
SLOW = ("spre-study --out out/spre-study --figures docs/figures",
        f"limit-cycle {REFERENCE} --compare",
        f"limit-cycle {REFERENCE} --set gas_spring.leak_time_constant=0.1 "
        "--set bounce_space.leak_time_constant=0.1",
        "periodic spre --cells 1/4/1 --continue load.resistance --from 1.5 --to 0.8 "
        "--points 8 --harmonics 12",
        "sweep spre --cells 1/4/1 --param load.resistance --from '1.0 ohm' --to '0.9 ohm' "
        "--points 3 --method harmonic --out out/spre-fold --quiet",
        "validate --section re1000-test --out out/validation",
        "convergence re1000 --mode kinematic --frequency 38.84Hz --piston-amplitude 14mm "
        f"--displacer-amplitude 12.27mm --phase 40 --grids {GRIDS} --harmonics 8",
        f"convergence re1000 --grids {GRIDS} --harmonics 8,16",
        f"convergence spre --grids {GRIDS} --harmonics 8,16",
        f"convergence gpu3 --mode kinematic --grids {GRIDS} --harmonics 8,16",
        "periodic re1000 --harmonics 8 --no-stability --set solver.heater_cells=8 --set "
        "solver.regenerator_cells=32 --set solver.cooler_cells=8 --set "
        "'displacer.damping=62 N*s/m' --set 'load.damping=500 N*s/m' --target "
        "'piston_amplitude=14 mm' --target 'displacer_amplitude=12.27 mm' --vary load.damping "
        "--vary displacer.damping")


@dataclass(frozen=True)
class Command:
    source: str
    line: str
    expected: tuple[str, ...]

    @property
    def id(self) -> str:
        return f"{self.source}: {self.line}"


def _bash_commands(body: str) -> list[str]:
    text = body.replace("\\\n", " ")
    lines = [INSTALL.sub("", line.strip()) for line in text.splitlines()]
    return [shlex.join(shlex.split(line, comments=True))[len("freepiston "):]
            for line in lines if line.startswith("freepiston ")]


def _dollar_commands(body: str) -> list[tuple[str, tuple[str, ...]]]:
    out: list[tuple[str, list[str]]] = []
    for line in re.sub(r"\\\n\s*", " ", body).splitlines():
        if line.startswith("$ freepiston "):
            out.append((shlex.join(shlex.split(line[len("$ freepiston "):])), []))
        elif out:
            out[-1][1].append(line)
    return [(cmd, tuple(lines)) for cmd, lines in out]


def documented_commands() -> list[Command]:
    found = []
    for path in DOCS:
        name = path.relative_to(ROOT).as_posix()
        for lang, body, after in FENCE.findall(path.read_text(encoding="utf-8")):
            if lang == "bash":
                lines = _bash_commands(body)
                shown = tuple(after.splitlines()) if after and len(lines) == 1 else ()
                found += [Command(name, line, shown) for line in lines]
            elif lang in ("", "text", "console"):
                found += [Command(name, cmd, shown) for cmd, shown in _dollar_commands(body)]
    return found


def unique_commands(commands: list[Command]) -> list[Command]:
    """One command per distinct line (a command shown in several places runs once), with
    every place's output lines to check."""
    merged: dict[str, Command] = {}
    for c in commands:
        seen = merged.get(c.line)
        merged[c.line] = c if seen is None else Command(
            f"{seen.source}, {c.source}", c.line,
            seen.expected + tuple(x for x in c.expected if x not in seen.expected))
    return list(merged.values())


COMMANDS = unique_commands(documented_commands())


def test_the_docs_show_commands():
    """The parser finds the commands (a parser that finds none would pass every test)."""
    sources = {c.source for c in COMMANDS}
    assert {"README.md", "docs/sweeps.md", "docs/linearized.md"} <= sources
    assert any(c.line == "periodic re1000" for c in COMMANDS)  # the install line's
    assert len(COMMANDS) >= 15


def _argv(line: str, tmp_path: Path) -> tuple[list[str], dict[str, str]]:
    """The arguments with output paths moved into ``tmp_path``, and the moves."""
    argv, moved = shlex.split(line), {}
    for i, word in enumerate(argv[:-1]):
        if word in OUTPUT_OPTIONS:
            moved[argv[i + 1]] = str(tmp_path / re.sub(r"\W", "_", argv[i + 1]))
            argv[i + 1] = moved[argv[i + 1]]
    return argv, moved


def _params():
    for c in COMMANDS:
        yield pytest.param(c, id=c.id, marks=[pytest.mark.slow] if c.line in SLOW else [])


@pytest.mark.parametrize("command", list(_params()))
def test_documented_command_runs_as_documented(command, tmp_path, capsys):
    argv, moved = _argv(command.line, tmp_path)
    code = main(argv)
    out, err = capsys.readouterr()
    assert code == 0, err
    printed = {line.strip() for line in (out + err).splitlines()}
    for line in command.expected:
        if not line.strip() or TIMING.search(line):
            continue
        for doc_path, tmp in sorted(moved.items(), key=lambda m: -len(m[0])):
            line = line.replace(doc_path, tmp)
        assert line.strip() in printed, line

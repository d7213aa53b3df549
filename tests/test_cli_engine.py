"""The command line on engine descriptions: output, JSON and clean failures."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import pytest

from freepiston import load_engine
from freepiston.cli import main
from freepiston.physics.schmidt import schmidt_cycle


def test_engines_lists_the_bundled_engines(capsys):
    assert main(["engines", "--json"]) == 0
    names = {row["name"] for row in json.loads(capsys.readouterr().out)}
    assert {"re1000", "spre"} <= names


@pytest.mark.parametrize("name", ["re1000", "spre"])
def test_show_prints_a_complete_summary(name, capsys):
    assert main(["show", name]) == 0
    out = capsys.readouterr().out
    for text in ("[gas]", "[regenerator]", "[load]", "dead volume", "working-gas charge",
                 "temperature ratio", "Schmidt: indicated power", "hydraulic diameter"):
        assert text in out


def test_show_json_reports_the_schmidt_estimate_at_the_stated_stroke(capsys):
    args = ["show", "re1000", "--json", "--piston-amplitude", "10 mm",
            "--displacer-amplitude", "9 mm", "--phase", "55", "--frequency", "30 Hz",
            "--set", "load.damping=600 N*s/m"]
    assert main(args) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["engine"]["load"]["damping"] == 600.0
    expected = schmidt_cycle(load_engine("re1000"), 0.010, 0.009, math.radians(55), 30.0)
    got = data["derived"]["schmidt_indicated_power"]
    assert got["unit"] == "W"
    assert got["value"] == pytest.approx(expected.indicated_power, rel=1e-12)


@pytest.mark.parametrize(("args", "field"), [
    (["show", "re1000", "--set", "regenerator.porosity=1.2"], "regenerator.porosity"),
    (["show", "re1000", "--set", "load.dampng=3"], "load.dampng"),
    (["show", "re1000", "--set", "noequals"], "--set"),
    (["show", "nosuchengine"], "ENGINE"),
    (["show", "re1000", "--frequency", "30 m"], "--frequency"),
])
def test_user_mistakes_exit_2_with_one_message(args, field, capsys):
    assert main(args) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"freepiston: error: {field}:")
    assert "Traceback" not in err


def test_console_script_runs_as_a_program():
    done = subprocess.run([sys.executable, "-m", "freepiston.cli", "show", "re1000",
                           "--set", "piston.mass=-1"], capture_output=True, text=True)
    assert done.returncode == 2
    assert "piston.mass" in done.stderr and "Traceback" not in done.stderr

"""``freepiston equations``: the derived equations of motion, as a user sees them."""

from __future__ import annotations

import sympy as sp

from freepiston.cli import main
from freepiston.cli.equations import derived_equations
from freepiston.engine import load_engine


def test_engine_mechanics_with_numbers_is_newtons_law(capsys):
    """With the engine's numbers in, the piston row is ``M_p (y_p'' + x_c'') + ... = F_L``."""
    engine = load_engine("re1000")
    rows = dict(derived_equations("mechanics", engine))
    piston = rows["y_p (piston)"]
    yp = sp.Function("y_p", real=True)(sp.Symbol("t", real=True))
    acc = sp.diff(yp, sp.Symbol("t", real=True), 2)
    assert float(piston.coeff(acc)) == engine.piston.mass
    assert main(["equations", "re1000"]) == 0
    out = capsys.readouterr().out
    assert "y_p (piston)" in out and "p_b" in out and "F_L" in out


def test_symbolic_systems_print(capsys):
    for system in ("mechanics", "flow", "chain"):
        assert main(["equations", "--system", system, "--latex"]) == 0
    out = capsys.readouterr().out
    assert "\\frac" in out and "mass flow" in out


def test_bad_requests_are_one_line_errors(capsys):
    assert main(["equations", "--system", "chain", "--lumps", "40"]) == 2
    assert main(["equations", "re1000", "--system", "flow"]) == 2
    err = capsys.readouterr().err
    assert "--lumps" in err and "allowed: 1 to 6" in err and "Traceback" not in err

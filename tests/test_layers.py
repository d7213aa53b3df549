"""The package graph has one direction: each layer imports only the layers below it.

engine/physics -> nodal, linearized (and energy_state) -> limit_cycle, harmonic
-> studies -> cli. Every import in the source counts, lazy ones inside functions too.
"""

from __future__ import annotations

import ast
from pathlib import Path

import freepiston

ROOT = Path(freepiston.__file__).parent
BOTTOM = {"errors", "units", "values", "results", "__init__"}  # shared by every layer
FACADE = Path("__init__.py")  # the package's public names: may gather from any layer
LAYERS = [{"engine", "physics", "engines"}, {"nodal", "linearized", "energy_state"},
          {"limit_cycle", "harmonic"}, {"studies"}, {"cli"}]
LEVEL = {name: i for i, layer in enumerate(LAYERS) for name in layer}


def package_of(path: Path) -> str:
    rel = path.relative_to(ROOT)
    return rel.parts[0] if len(rel.parts) > 1 else rel.stem


def imported_packages(path: Path) -> set[str]:
    """Top-level freepiston packages a module imports (relative or absolute)."""
    tree = ast.parse(path.read_text())
    depth = len(path.relative_to(ROOT).parts) - 1
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            if node.level == 0:
                parts = (node.module or "").split(".")
                if parts[0] == "freepiston" and len(parts) > 1:
                    out.add(parts[1])
            elif node.level > depth:  # reaches the package root
                target = (node.module or "").split(".")[0]
                names = [target] if target else [a.name for a in node.names]
                out.update(n if n in LEVEL or n in BOTTOM else "__init__" for n in names)
        elif isinstance(node, ast.Import):
            for alias in node.names:
                parts = alias.name.split(".")
                if parts[0] == "freepiston" and len(parts) > 1:
                    out.add(parts[1])
    return out


def test_every_package_has_a_layer():
    packages = {package_of(p) for p in ROOT.rglob("*.py")}
    assert packages - BOTTOM <= set(LEVEL), packages - BOTTOM - set(LEVEL)


def test_no_import_reaches_up_or_across_a_cycle():
    wrong = []
    for path in sorted(ROOT.rglob("*.py")):
        if path.relative_to(ROOT) == FACADE:
            continue
        own = package_of(path)
        for target in imported_packages(path) - BOTTOM - {own}:
            if own in BOTTOM or LEVEL[target] > LEVEL[own]:
                wrong.append(f"{path.relative_to(ROOT)} imports {target}")
    assert not wrong, "\n".join(wrong)


def test_no_test_imports_a_private_name():
    """Tests use the public names of each package (a private one is free to change)."""
    wrong = []
    for path in sorted(Path(__file__).parent.glob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("freepiston"):
                parts = node.module.split(".") + [a.name for a in node.names]
                private = [p for p in parts if p.startswith("_") and not p.startswith("__")]
                if private:
                    wrong.append(f"{path.name}:{node.lineno} imports {'.'.join(private)}")
    assert not wrong, "\n".join(wrong)

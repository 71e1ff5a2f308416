"""The house's arrows: every import of the package (function-level ones included)
points downwards, and the rooms stay small.

The import graph is read from the source with :mod:`ast` (nothing is imported),
so a lazy ``from ..scenarios import x`` inside a function counts like a
top-level one.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1] / "testbed"


def _modules():
    mods = {}
    for path in sorted(ROOT.rglob("*.py")):
        parts = list(path.relative_to(ROOT.parent).with_suffix("").parts)
        is_pkg = parts[-1] == "__init__"
        if is_pkg:
            parts = parts[:-1]
        mods[".".join(parts)] = (path, is_pkg)
    return mods


def _graph():
    """module -> the package modules it imports (a name that is a submodule counts as it)."""
    mods = _modules()
    edges = {}
    for name, (path, is_pkg) in mods.items():
        package = name if is_pkg else name.rpartition(".")[0]
        out = set()
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.ImportFrom):
                if node.level:
                    base = package.split(".")[:len(package.split(".")) - node.level + 1]
                    target = ".".join(base + ([node.module] if node.module else []))
                else:
                    target = node.module or ""
                if target.split(".")[0] != "testbed":
                    continue
                for alias in node.names:
                    sub = f"{target}.{alias.name}"
                    out.add(sub if sub in mods else target)
            elif isinstance(node, ast.Import):
                out.update(a.name for a in node.names if a.name.split(".")[0] == "testbed")
        out.discard(name)
        edges[name] = out
    return edges


GRAPH = _graph()


def _reach(start):
    seen, todo = set(), [start]
    while todo:
        for nxt in GRAPH.get(todo.pop(), ()):
            if nxt not in seen:
                seen.add(nxt)
                todo.append(nxt)
    return seen


def _in(module, room):
    return module == room or module.startswith(room + ".")


def test_the_graph_is_read():
    assert "testbed.run" in GRAPH["testbed.simulate"]
    assert "testbed.curves" in GRAPH["testbed.plots.identification"]


def test_no_import_circles():
    circles = sorted(m for m in GRAPH if m in _reach(m))
    assert not circles, circles


@pytest.mark.parametrize("module", ["testbed.simulate", "testbed.run", "testbed.least_squares"])
def test_the_loop_and_its_record_import_no_controller(module):
    bad = sorted(m for m in _reach(module) if _in(m, "testbed.controllers")
                 or _in(m, "testbed.scenarios") or _in(m, "testbed.plots"))
    assert not bad, bad


def test_figures_import_no_scenario():
    for module in GRAPH:
        if _in(module, "testbed.plots"):
            bad = sorted(m for m in _reach(module) if _in(m, "testbed.scenarios"))
            assert not bad, (module, bad)


def test_controllers_import_nothing_above_them():
    for module in GRAPH:
        if _in(module, "testbed.controllers"):
            bad = sorted(m for m in _reach(module) if any(_in(m, room) for room in (
                "testbed.scenarios", "testbed.plots", "testbed.simulate", "testbed.run",
                "testbed.cli")))
            assert not bad, (module, bad)


def test_scenarios_neither_design_controllers_nor_draw():
    # root finding and python-control belong to testbed.controllers, matplotlib to
    # testbed.plots
    for path in sorted((ROOT / "scenarios").glob("*.py")):
        text = path.read_text()
        for banned in ("brentq", "import control", "scipy.optimize", "matplotlib"):
            assert banned not in text, (path.name, banned)


@pytest.mark.parametrize("room", ["simulate.py", "run.py", "least_squares.py", "curves.py",
                                  "cli.py", "controllers", "scenarios", "plots"])
def test_rooms_stay_under_600_lines(room):
    paths = [ROOT / room] if room.endswith(".py") else sorted((ROOT / room).glob("*.py"))
    for path in paths:
        if path.name == "velocity.py":      # another room's module
            continue
        n = len(path.read_text().splitlines())
        assert n <= 600, (path.name, n)

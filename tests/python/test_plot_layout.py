"""The plotting modules' layout: no import cycle among them, one backend policy (_plotting's:
no backend chosen on import, Agg from a command line), and every public name importable from
where it was (dcservo.plot re-exports the sweep figures of dcservo.plot_sweep)."""
from __future__ import annotations

import ast
import itertools
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

import dcservo

PACKAGE = Path(dcservo.__file__).resolve().parent  # <build>/python/dcservo: copies of python/dcservo/*.py
PLOT_MODULES = ("plot", "plot_sweep", "plot_identify", "plot_rt")
PLOTTING = PLOT_MODULES + ("_plotting",)


def _imports(module: str) -> set[str]:
    """The dcservo submodules `module` imports anywhere (at the top or inside a function)."""
    tree = ast.parse((PACKAGE / f"{module}.py").read_text(encoding="utf-8"))
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            if node.level == 1 and node.module:          # from .x import y
                found.add(node.module.split(".")[0])
            elif node.level == 1:                          # from . import x, y
                found.update(a.name for a in node.names)
            elif node.module and node.module.startswith("dcservo."):
                found.add(node.module.split(".")[1])
        elif isinstance(node, ast.Import):
            found.update(a.name.split(".")[1] for a in node.names if a.name.startswith("dcservo."))
    return found


def _cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One cycle of the graph as a path, or None."""
    state: dict[str, int] = {}
    path: list[str] = []

    def visit(n):
        state[n] = 1
        path.append(n)
        for m in sorted(graph.get(n, ())):
            if state.get(m) == 1:
                return path[path.index(m):] + [m]
            if m not in state and (found := visit(m)):
                return found
        state[n] = 2
        path.pop()
        return None
    for n in sorted(graph):
        if n not in state and (found := visit(n)):
            return found
    return None


def test_the_plot_modules_import_each_other_without_a_cycle():
    graph = {m: _imports(m) & set(PLOTTING) for m in PLOTTING}
    assert _cycle(graph) is None, " -> ".join(_cycle(graph))
    assert graph["_plotting"] == set()  # the shared part imports none of them
    assert "plot" not in graph["plot_sweep"]
    # the cycle finder finds one when there is one
    assert _cycle({"plot": {"plot_sweep"}, "plot_sweep": {"plot"}}) == ["plot", "plot_sweep", "plot"]


def test_only_plotting_selects_a_backend():
    """One backend policy: matplotlib.use / pyplot.switch_backend appear in _plotting.py alone."""
    users = set()
    for path in PACKAGE.glob("*.py"):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute) \
                    and node.func.attr in ("use", "switch_backend"):
                users.add(path.stem)
    assert users == {"_plotting"}


_ORDER_CHECK = """
import importlib, json, sys
import matplotlib
import dcservo

def fresh(order):
    # a fresh import of every plot module, in this order; the first order of a process is fresh outright
    for m in [m for m in sys.modules if m.startswith("dcservo.plot") or m == "dcservo._plotting"]:
        del sys.modules[m]
        if hasattr(dcservo, m.split(".")[1]):
            delattr(dcservo, m.split(".")[1])
    matplotlib.use("svg")  # a backend of the caller's: importing a plot module must keep it
    for name in order:
        importlib.import_module("dcservo." + name)
    return check()

def check():
    from dcservo.plot import (plot_sweep_dir, plot_sweep_histograms, plot_sweep_scatter, write_sweep_report,
                              plot_figures, plot_run_dir, plot_paper_dir, write_report, CONTROLLER_ORDER)
    import dcservo.plot as plot, dcservo.plot_sweep as sweep
    assert plot.plot_sweep_dir is sweep.plot_sweep_dir and plot.write_sweep_report is sweep.write_sweep_report
    missing = {m: [n for n in sys.modules["dcservo." + m].__all__ if not hasattr(sys.modules["dcservo." + m], n)]
               for m in ("plot", "plot_sweep")}
    return {"backend": matplotlib.get_backend(), "missing": missing,
            "loaded": sorted(m for m in sys.modules if m.startswith("dcservo.plot") or m == "dcservo._plotting")}

print(json.dumps({o: fresh(o.split(",")) for o in sys.argv[1:]}))
"""


def _python(code: str, *args: str) -> subprocess.CompletedProcess:
    env = dict(os.environ, PYTHONPATH=str(PACKAGE.parent))
    env.pop("MPLBACKEND", None)
    return subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True, env=env, timeout=300)


@pytest.mark.parametrize("first", PLOT_MODULES)
def test_each_import_order_works_and_keeps_the_callers_backend(first):
    """Every order of the four imports (a process per first module, the others purged and imported again)."""
    orders = [",".join(o) for o in itertools.permutations(PLOT_MODULES) if o[0] == first]
    proc = _python(_ORDER_CHECK, *orders)
    assert proc.returncode == 0, proc.stderr
    results = json.loads(proc.stdout.strip().splitlines()[-1])
    assert list(results) == orders
    for order, out in results.items():
        assert out["backend"] == "svg", order
        assert out["missing"] == {"plot": [], "plot_sweep": []}, order
        assert {"dcservo._plotting", "dcservo.plot", "dcservo.plot_sweep"} <= set(out["loaded"]), order


@pytest.mark.parametrize("module,argv", [("plot", ["run", "/nonexistent"]), ("plot_identify", ["fit", "/nonexistent"]),
                                         ("plot_rt", ["/nonexistent"])])
def test_a_command_line_selects_agg(module, argv):
    """The command lines the CLI runs (python3 -m dcservo.plot ...) draw into files with Agg."""
    code = ("import json, sys, matplotlib\nmatplotlib.use('svg')\n"
            f"import dcservo.{module} as m\n"
            "try:\n    m.main(json.loads(sys.argv[1]))\nexcept (OSError, ValueError):\n    pass\n"
            "print(matplotlib.get_backend())\n")
    proc = _python(code, json.dumps(argv))
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.split()[-1].lower() == "agg"

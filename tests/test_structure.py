"""The package's layering: no import cycle, and no module reaching up the data flow
config -> scene -> solver -> diagnostics -> output -> studies."""
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import ROOT
from mpsflow.studies.sources import (PARAMETER_MODULES, module_file, package_imports,
                                    script_code)

PACKAGE = ROOT / "mpsflow"
MODULES = sorted(p for p in PACKAGE.rglob("*.py") if "__pycache__" not in p.parts)


def module_name(path: Path) -> str:
    rel = path.relative_to(ROOT).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def imports(path: Path):
    """(imported mpsflow module, line, at module level?) of every import in path."""
    return [(_existing(name), line, at_top) for name, line, at_top
            in package_imports(ROOT, path)]


def _existing(name: str) -> str:
    """The longest prefix of name that is a module of the package."""
    parts = name.split(".")
    while parts:
        if module_file(ROOT, ".".join(parts)) is not None:
            return ".".join(parts)
        parts.pop()
    return name


GRAPH = {module_name(p): {t for t, _, _ in imports(p)} - {module_name(p)} for p in MODULES}


def test_no_import_cycle():
    seen, stack = {}, []

    def visit(node):
        seen[node] = "open"
        stack.append(node)
        for nxt in sorted(GRAPH.get(node, ())):
            if seen.get(nxt) == "open":
                raise AssertionError("import cycle: " + " -> ".join(
                    stack[stack.index(nxt):] + [nxt]))
            if nxt not in seen:
                visit(nxt)
        stack.pop()
        seen[node] = "done"

    for node in sorted(GRAPH):
        if node not in seen:
            visit(node)


def reach(module: str) -> set:
    """Every mpsflow module that module imports, directly or not."""
    out, todo = set(), [module]
    while todo:
        for nxt in GRAPH.get(todo.pop(), ()):
            if nxt not in out:
                out.add(nxt)
                todo.append(nxt)
    return out


KERNELS = ("mpsflow.kernel", "mpsflow.neighbors", "mpsflow.linalg", "mpsflow.gauss_seidel",
           "mpsflow.operators", "mpsflow.pressure", "mpsflow.viscosity", "mpsflow.shifting",
           "mpsflow.coarse_grid", "mpsflow.sampling", "mpsflow.update")
SOLVER = {"mpsflow.step", "mpsflow.loop", "mpsflow.api", "mpsflow.checkpoint"}
ABOVE_KERNELS = SOLVER | {"mpsflow.scene", "mpsflow.boundary", "mpsflow.monitors",
                          "mpsflow.diagnostics", "mpsflow.output", "mpsflow.config",
                          "mpsflow.timescales"}


@pytest.mark.parametrize("kernel", KERNELS)
def test_kernels_import_nothing_above_them(kernel):
    assert not reach(kernel) & ABOVE_KERNELS, reach(kernel) & ABOVE_KERNELS


def test_scenes_import_neither_the_loop_nor_the_diagnostics():
    for module in ("mpsflow.scene", "mpsflow.boundary", "mpsflow.timescales"):
        assert not reach(module) & (SOLVER | {"mpsflow.diagnostics"}), module


def test_config_imports_no_physics():
    assert reach("mpsflow.config") <= {"mpsflow.schemes"}, reach("mpsflow.config")


def test_plots_import_no_solver():
    assert not reach("mpsflow.plots") & SOLVER, reach("mpsflow.plots") & SOLVER


def test_no_function_local_import_of_the_package():
    local = [f"{p.relative_to(ROOT)}:{line}" for p in MODULES
             for _, line, at_top in imports(p) if not at_top]
    assert not local, local


@pytest.mark.parametrize("path", MODULES, ids=lambda p: str(p.relative_to(ROOT)))
def test_no_module_over_400_lines(path):
    assert len(path.read_text().splitlines()) <= 400


SCRIPTS = sorted((ROOT / "workflow" / "scripts").glob("*.py"))


def _loaded(modules) -> set:
    """The package's module files a fresh interpreter has loaded after importing modules."""
    code = (f"import sys, {', '.join(modules)}\n"
            "print('\\n'.join(m.__file__ for n, m in sys.modules.items()\n"
            "      if n.split('.')[0] == 'mpsflow' and getattr(m, '__file__', None)))")
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True,
                         text=True, check=True).stdout
    return {Path(line).resolve() for line in out.split()}


@pytest.mark.parametrize("script", SCRIPTS, ids=lambda p: p.name)
def test_a_jobs_code_is_what_its_script_imports(script):
    """The static closure a rule lists as its code (script_code) is every package module
    that importing its script's modules loads, and nothing else; the case lists, which
    hand the script its parameters, are left out."""
    imported = {_existing(name) for name, _, _ in package_imports(ROOT, script)}
    modules = sorted(m for m in imported if not m.startswith(PARAMETER_MODULES))
    assert {Path(p) for p in script_code(ROOT, script)} == _loaded(modules)


def test_the_reference_is_not_made_by_the_mps_solver_nor_the_solver_by_the_reference():
    scripts = ROOT / "workflow" / "scripts"
    reference = set(script_code(ROOT, scripts / "grid_reference.py"))
    simulation = set(script_code(ROOT, scripts / "simulate.py"))
    for module in ("step", "pressure", "viscosity", "loop", "api", "diagnostics", "monitors",
                   "timescales"):
        assert str(ROOT / "mpsflow" / f"{module}.py") not in reference, module
    for module in ("reference/dataset.py", "comparison.py", "plots.py", "cli.py",
                   "studies/cases.py"):
        assert str(ROOT / "mpsflow" / module) not in simulation, module

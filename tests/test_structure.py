"""The package's layering: no import cycle, and no module reaching up the data flow
config -> scene -> solver -> diagnostics -> output -> studies."""
import ast
from pathlib import Path

import pytest

from conftest import ROOT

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
    tree = ast.parse(path.read_text())
    here = module_name(path)
    package = here if path.name == "__init__.py" else here.rsplit(".", 1)[0]
    top = {id(node) for node in tree.body}
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[:len(base) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            names = [f"{target}.{a.name}" for a in node.names]
        elif isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        else:
            continue
        for name in names:
            if name.startswith("mpsflow"):
                found.append((_existing(name), node.lineno, id(node) in top))
    return found


def _existing(name: str) -> str:
    """The longest prefix of name that is a module of the package."""
    parts = name.split(".")
    while parts:
        candidate = ROOT.joinpath(*parts)
        if candidate.with_suffix(".py").exists() or (candidate / "__init__.py").exists():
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

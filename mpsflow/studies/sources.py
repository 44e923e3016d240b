"""The code a workflow result is made by: the package modules its job's script imports,
directly or not, read from the import statements (nothing is imported or run).

A rule lists these files as its inputs, so a change to a module reruns exactly the
results whose code imports it: the grid reference does not import the MPS solver, and
the simulations do not import the reference, the comparisons or the plots.  The case
lists (mpsflow/studies/cases.py) hand a script its case, which reaches the job as its
Snakemake parameters, so a script's own import of them is not its code.
"""
from __future__ import annotations

import ast
from pathlib import Path


def module_file(root: Path, dotted: str) -> Path | None:
    """The file of a dotted module name under root, or None if it is not a module."""
    base = root.joinpath(*dotted.split("."))
    for candidate in (base.with_suffix(".py"), base / "__init__.py"):
        if candidate.is_file():
            return candidate
    return None


def package_imports(root: Path, path: Path, package: str = "mpsflow"):
    """(dotted name, line, at module level?) of every name of package that an import
    statement of path imports (`from .a import b` in package p: p.a.b)."""
    tree = ast.parse(path.read_text())
    top = {id(node) for node in tree.body}
    # the package relative imports start from (that of a/b/c.py and a/b/__init__.py is a.b)
    here = list(path.relative_to(root).with_suffix("").parts[:-1])
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = here[:len(here) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            names = [f"{target}.{alias.name}" for alias in node.names]
        elif isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        else:
            continue
        found.extend((name, node.lineno, id(node) in top) for name in names
                     if name == package or name.startswith(package + "."))
    return found


PARAMETER_MODULES = ("mpsflow.studies.cases",)  # what hands a workflow script its case


def _imported(root: Path, path: Path, package: str, skip=()) -> set[Path]:
    """The package's module files that the import statements of path load: each named
    module and every package above it (importing a.b runs a/__init__.py); names under
    a module of skip are left out."""
    found = set()
    for name, _, _ in package_imports(root, path, package):
        if any(name == m or name.startswith(m + ".") for m in skip):
            continue
        parts = name.split(".")
        for end in range(1, len(parts) + 1):
            module = module_file(root, ".".join(parts[:end]))
            if module is not None:
                found.add(module)
    return found


def import_closure(root, entries, package: str = "mpsflow") -> list[str]:
    """Sorted paths of the entry files and of every module of package (a directory under
    root) that they import, directly or not."""
    root = Path(root)
    todo = [Path(root, entry) for entry in entries]
    seen: set[Path] = set()
    while todo:
        path = todo.pop()
        if path in seen:
            continue
        seen.add(path)
        todo.extend(_imported(root, path, package) - seen)
    return sorted(str(p) for p in seen)


def script_code(root, script) -> list[str]:
    """Sorted paths of the package modules a workflow script (a path under root) runs:
    the import closure of what it imports, less its own import of the case lists."""
    root = Path(root)
    return import_closure(root, sorted(_imported(root, Path(root, script), "mpsflow",
                                                 skip=PARAMETER_MODULES)))

"""The package layout tools rely on: an import graph without circles, studies apart from
the validation, and a clear message when the checkout was never installed."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
#: source folder -> the import package it installs as (pyproject.toml's package-dir)
FOLDERS = {"hoist": "hoist", "galerkin": "hoist.galerkin", "lumped": "hoist.lumped"}
FOLDERS["validate"] = "hoist.validate"


def _modules() -> dict[str, Path]:
    found = {}
    for folder, package in FOLDERS.items():
        for path in (ROOT / folder).rglob("*.py"):
            parts = path.relative_to(ROOT / folder).with_suffix("").parts
            if parts[-1] == "__init__":
                parts = parts[:-1]
            found[".".join((package, *parts))] = path
    return found


def _imports(path: Path, modules: dict[str, Path]) -> set[str]:
    """The project modules ``path`` imports, deferred imports and those under
    ``if TYPE_CHECKING:`` included: a circle closed only for the type checker is still a
    circle in the design."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names if a.name in modules}
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            for alias in node.names:
                sub = f"{node.module}.{alias.name}"
                if sub in modules:
                    found.add(sub)
                elif node.module in modules:
                    found.add(node.module)
    return found


def test_import_graph_has_no_circle():
    modules = _modules()
    graph = {name: _imports(path, modules) for name, path in modules.items()}
    state: dict[str, str] = {}

    def visit(name: str, trail: list[str]) -> None:
        state[name] = "open"
        for dep in sorted(graph[name]):
            # a module importing its own package's __init__ is the package's own business
            if name.startswith(dep + "."):
                continue
            if state.get(dep) == "open":
                raise AssertionError("import circle: " + " -> ".join([*trail, name, dep]))
            if dep not in state:
                visit(dep, [*trail, name])
        state[name] = "done"

    for name in sorted(graph):
        if name not in state:
            visit(name, [])


def test_studies_do_not_import_the_validation():
    modules = _modules()
    for name, path in modules.items():
        if name.startswith("hoist.studies"):
            bad = {m for m in _imports(path, modules) if m.startswith("hoist.validate")}
            assert not bad, f"{name} imports {sorted(bad)}"


def test_uninstalled_checkout_says_install_first():
    """Without the package-dir mapping of an install, ``import hoist`` from the source
    tree names the fix in one line (no site-packages: no editable finder)."""
    done = subprocess.run(
        [sys.executable, "-S", "-c", "import hoist"], cwd=ROOT, capture_output=True, text=True
    )
    assert done.returncode == 1
    assert done.stderr == "install the package first: pip install -e .\n"

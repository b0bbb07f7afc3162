"""The sweeps, charts, reproduce and cli packages: every public name is
importable where it was when they were single modules, they import cleanly
on their own, their modules import each other without cycles, and none of
them parses message text with regular expressions."""

import ast
import importlib
import subprocess
import sys
from pathlib import Path

import pytest

import islider_rs as isl

PKG = Path(isl.__file__).parent
PACKAGES = ("sweeps", "charts", "reproduce", "cli", "studies")

PUBLIC = {
    "islider_rs.sweeps": [
        "sweep",
        "load_config",
        "run_config",
        "example_config",
        "metric_long_name",
        "STATUS_DOC",
    ],
    "islider_rs.charts": [
        "dwell_map",
        "dynamic_map",
        "line_chart",
        "chart_store",
        "open_store",
        "cam_comparison",
        "cam_peaks",
    ],
    "islider_rs.reproduce": ["reproduce", "PAPER", "OMEGA", "VT", "T_DC", "T_AVG", "SETTLE_BAND"],
    "islider_rs.cli": ["main", "build_parser", "CliError", "PROG"],
}


@pytest.mark.parametrize("module", sorted(PUBLIC))
def test_public_names_where_they_were(module):
    mod = importlib.import_module(module)
    assert Path(mod.__file__).name == "__init__.py"  # a package now
    for name in PUBLIC[module]:
        assert hasattr(mod, name), f"{module}.{name}"
    assert callable(mod.__dict__[PUBLIC[module][0]])


def test_functions_stay_functions_after_importing_the_packages():
    import islider_rs.charts
    import islider_rs.sweeps

    assert callable(isl.sweep) and isl.charts is islider_rs.charts
    assert callable(islider_rs.sweeps.sweep) and callable(islider_rs.charts.dwell_map)


@pytest.mark.parametrize("package", PACKAGES)
def test_each_package_imports_on_its_own(package):
    code = f"import islider_rs.{package}"
    subprocess.run([sys.executable, "-c", code], check=True)


def _modules() -> dict[str, Path]:
    out = {"islider_rs._config": PKG / "_config.py"}
    for package in PACKAGES:
        for f in (PKG / package).glob("*.py"):
            name = f"islider_rs.{package}" + ("" if f.stem == "__init__" else f".{f.stem}")
            out[name] = f
    return out


def _imports(name: str, path: Path, known: set[str]) -> set[str]:
    """The modules of ``known`` that module ``name`` imports (relative
    imports resolved; a package's own __init__ is not an edge of its
    submodules: Python runs it first)."""
    package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
    out = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parts = package.split(".")
                parts = parts[: len(parts) - node.level + 1]
                base = ".".join(parts + ([node.module] if node.module else []))
            targets = [base] + [f"{base}.{a.name}" for a in node.names]
        elif isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        else:
            continue
        for t in targets:
            # importing a.b.c runs the __init__ of package a.b first
            for parent in (t, *(t.rsplit(".", k)[0] for k in range(1, t.count(".")))):
                if parent not in known or parent == name:
                    continue
                if name.startswith(parent + ".") or (
                    parent == package and path.name != "__init__.py"
                ):
                    continue  # its own package: already running
                out.add(parent)
    return out


def test_no_import_cycles():
    mods = _modules()
    graph = {n: _imports(n, p, set(mods)) for n, p in mods.items()}
    # a submodule that imports its own package's __init__ would close a loop
    for n, deps in graph.items():
        pkg = n.rsplit(".", 1)[0]
        assert pkg not in deps or mods[n].name == "__init__.py", (n, pkg)
    state: dict[str, int] = {}

    def visit(n, stack):
        state[n] = 1
        for m in graph[n]:
            if state.get(m) == 1:
                raise AssertionError(" -> ".join([*stack, n, m]))
            if m not in state:
                visit(m, [*stack, n])
        state[n] = 2

    for n in graph:
        if n not in state:
            visit(n, [])


def test_no_regular_expressions_on_messages():
    """Only the TOML reader uses re (to find the line of each key in the
    file); nothing parses a message to find a parameter."""
    for name, path in _modules().items():
        if name == "islider_rs._config":
            continue
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                assert all(a.name != "re" for a in node.names), name
            if isinstance(node, ast.ImportFrom):
                assert node.module != "re", name


def test_one_idea_per_file_and_no_oversized_module():
    for name, path in _modules().items():
        lines = len(path.read_text(encoding="utf-8").splitlines())
        assert lines < 450, (name, lines)
        doc = ast.get_docstring(ast.parse(path.read_text(encoding="utf-8")))
        assert doc, f"{name} says what it holds"

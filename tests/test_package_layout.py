"""The package's layout: the sweeps, charts, reproduce and cli packages
keep every public name where it was when they were single modules; the
packages import cleanly on their own; every module belongs to one layer of
the stated bottom-up order (docs/architecture.md) and imports nothing from
a layer above it, no private name of another module, and no cycle; none
of them parses message text with regular expressions."""

import ast
import importlib
import subprocess
import sys
from pathlib import Path

import pytest

import islider_rs as isl

PKG = Path(isl.__file__).parent
PACKAGES = ("sweeps", "charts", "reproduce", "cli", "studies", "store")

# The layers, bottom-up (docs/architecture.md): a module may import from its
# own layer and those below it, never from one above. Each entry names the
# package's top-level modules and subpackages ("" is islider_rs/__init__.py,
# the facade: it imports the core's wrappers and loads the rest lazily, by
# name).
LAYERS = (
    ("vocabulary", ("_vocab",)),  # the core's tables
    # DesignError of a rule by name, values shown short; the diagnosis across designs
    ("errors", ("_errors", "_diagnosis")),
    ("units", ("units",)),  # the one parser of typed values, pint quantities to SI
    ("display", ("display",)),  # the one display vocabulary (shown units, texts)
    ("inputs", ("_params", "_options", "_drives")),
    ("core calls", ("_api", "_limit_columns", "_motor", "_load_limits", "")),
    ("on the core", ("design", "_config")),  # design_for; the one TOML reader
    ("store", ("store",)),  # the one Zarr store, grid and flat layouts
    ("sweeps", ("sweeps",)),
    ("studies", ("studies",)),
    ("charts", ("charts",)),
    ("applications", ("reproduce", "explorer")),
    ("command line", ("cli",)),
)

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


def _all_modules() -> dict[str, Path]:
    """Every module of the package (subpackages' __init__ included)."""
    out = {}
    for f in PKG.rglob("*.py"):
        parts = f.relative_to(PKG.parent).with_suffix("").parts
        out[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = f
    return out


def _is_type_checking(node: ast.AST) -> bool:
    test = node.test if isinstance(node, ast.If) else None
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"
    )


def _run_time_nodes(tree: ast.AST):
    """Every node of ``tree`` but those under ``if TYPE_CHECKING:`` (imports
    for the type checker only, never run: the facade names its lazily loaded
    functions' types there)."""
    stack = [tree]
    while stack:
        node = stack.pop()
        yield node
        if _is_type_checking(node):
            stack.extend(node.orelse)
            continue
        stack.extend(ast.iter_child_nodes(node))


def _imports(name: str, path: Path, known: set[str]) -> set[str]:
    """The modules of ``known`` that module ``name`` imports (relative
    imports resolved; a package's own __init__ is not an edge of its
    submodules: Python runs it first)."""
    package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
    out = set()
    for node in _run_time_nodes(ast.parse(path.read_text(encoding="utf-8"))):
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
    _assert_no_cycles(_modules())


def _assert_no_cycles(mods: dict[str, Path]) -> None:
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


def _layer(module: str) -> int:
    """The index in LAYERS of a module of the package."""
    top = module.split(".")[1] if "." in module else ""
    for i, (_, members) in enumerate(LAYERS):
        if top in members:
            return i
    raise AssertionError(f"{module} belongs to no layer of LAYERS: add it where it sits")


def test_every_module_belongs_to_one_layer():
    named = [m for _, members in LAYERS for m in members]
    assert len(named) == len(set(named)), "a name in two layers"
    for name in _all_modules():
        _layer(name)
    tops = {n.split(".")[1] for n in _all_modules() if "." in n}
    assert tops | {""} == set(named), set(named) ^ (tops | {""})  # no layer names a ghost


def test_no_module_imports_from_a_layer_above_it():
    mods = _all_modules()
    upward = []
    for name, path in mods.items():
        for dep in _imports(name, path, set(mods)):
            if _layer(dep) > _layer(name):
                upward.append(
                    f"{name} ({LAYERS[_layer(name)][0]}) imports {dep} ({LAYERS[_layer(dep)][0]})"
                )
    assert not upward, upward


def test_no_import_cycles_in_the_whole_package():
    _assert_no_cycles(_all_modules())


def _is_module(dotted: str, mods: dict[str, Path]) -> bool:
    """A module of the package: Python source, or the compiled core (its stub)."""
    stub = PKG.parent.joinpath(*dotted.split(".")).with_suffix(".pyi")
    return dotted in mods or stub.exists()


def test_no_module_imports_a_private_name_of_another():
    """``from .x import _name`` only for modules (the core's wrappers are
    private modules of the package), never a private function, class or
    constant of another module: what two modules share is public API of
    the one it lives in."""
    mods = _all_modules()
    private = []
    for name, path in mods.items():
        package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if not isinstance(node, ast.ImportFrom) or not (node.level or node.module):
                continue
            base = node.module or ""
            if node.level:
                parts = package.split(".")
                parts = parts[: len(parts) - node.level + 1]
                base = ".".join(parts + ([node.module] if node.module else []))
            if not base.startswith("islider_rs"):
                continue
            for a in node.names:
                dunder = a.name.startswith("__") and a.name.endswith("__")
                if a.name.startswith("_") and not dunder:
                    if not _is_module(f"{base}.{a.name}", mods) and base != name:
                        private.append(f"{name}: from {base} import {a.name}")
    assert not private, private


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

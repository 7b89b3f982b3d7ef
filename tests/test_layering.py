"""The architecture rules of the design card, enforced on every module's AST."""
import ast
import subprocess
import sys

from conftest import REPO

PACKAGES = ("turbines", "aero", "loads")
#: which project packages (and Exudyn) each layer may import
ALLOWED = {
    "turbines.definition": {"turbines.definition", "turbines.errors", "turbines.typed",
                            "turbines.registry"},
    "turbines.structure": {"turbines.definition", "turbines.structure", "turbines.errors",
                           "turbines.typed", "turbines.registry", "turbines.channels",
                           "turbines.compiled", "exudyn"},
    "turbines": {"turbines", "exudyn"},
    "aero": {"aero", "turbines.definition", "turbines.errors", "turbines.typed",
             "turbines.registry", "turbines.compiled"},
    "loads": {"loads", "aero", "turbines", "exudyn"},
}


def _modules():
    for pkg in PACKAGES:
        for path in sorted((REPO / pkg).rglob("*.py")):
            parts = path.relative_to(REPO).with_suffix("").parts
            name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
            yield name, path


def _imports(name, path):
    """Project (and exudyn) modules imported by ``name``, absolute, with line numbers."""
    tree = ast.parse(path.read_text())
    is_pkg = path.name == "__init__.py"
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out += [(a.name, node.lineno) for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = name.split(".")
                base = base[:len(base) - node.level + (1 if is_pkg else 0)]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module
            out.append((mod, node.lineno))
            if node.level or mod in {n for n, _ in _modules()}:
                out += [(f"{mod}.{a.name}", node.lineno) for a in node.names]
    known = {n for n, _ in _modules()}
    return [(m, line) for m, line in out
            if m.split(".")[0] in (*PACKAGES, "exudyn") and (m in known or m.startswith("exudyn"))]


def _layer(name):
    for prefix in sorted(ALLOWED, key=len, reverse=True):
        if name == prefix or name.startswith(prefix + "."):
            return prefix
    raise AssertionError(name)


def test_every_import_respects_the_layer_table():
    bad = []
    for name, path in _modules():
        allowed = ALLOWED[_layer(name)]
        for mod, line in _imports(name, path):
            if not any(mod == a or mod.startswith(a + ".") for a in allowed):
                bad.append(f"{path.relative_to(REPO)}:{line} imports {mod}")
    assert bad == []


def test_the_import_graph_has_no_cycle():
    graph = {name: {m for m, _ in _imports(name, path) if not m.startswith("exudyn")}
             for name, path in _modules()}
    # a package's own __init__ re-exports are edges package -> submodule; a submodule
    # importing a sibling through the package name is an edge to the package
    state, stack, cycles = {}, [], []

    def visit(n):
        state[n] = 1
        stack.append(n)
        for m in graph.get(n, ()):
            if m == n or (n.startswith(m + ".") and m in graph):   # parent package: not a cycle
                continue
            if state.get(m) == 1:
                cycles.append([*stack[stack.index(m):], m])
            elif m in graph and not state.get(m):
                visit(m)
        stack.pop()
        state[n] = 2
    for n in graph:
        if not state.get(n):
            visit(n)
    assert cycles == []


def test_imports_are_at_module_level():
    """Function-level imports hide cycles; the only ones allowed load optional extras."""
    optional = {"distributed", "dask", "windIO", "numba", "hipersim"}
    bad = []
    for _name, path in _modules():
        tree = ast.parse(path.read_text())
        for fn in ast.walk(tree):
            if isinstance(fn, (ast.FunctionDef, ast.AsyncFunctionDef)):
                for node in ast.walk(fn):
                    if isinstance(node, (ast.Import, ast.ImportFrom)):
                        mod = node.module if isinstance(node, ast.ImportFrom) else \
                            node.names[0].name
                        if (mod or "").split(".")[0] not in optional:
                            bad.append(f"{path.relative_to(REPO)}:{node.lineno} {mod}")
    assert bad == []


def test_no_module_over_600_lines():
    long = {str(p.relative_to(REPO)): n for _, p in _modules()
            if (n := len(p.read_text().splitlines())) > 600}
    assert long == {}


def _loads_exudyn(*modules) -> bool:
    """Whether importing ``modules`` in a fresh interpreter loads Exudyn."""
    code = f"import sys, {', '.join(modules)}; print('exudyn' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, cwd=REPO).stdout.strip()
    return out == "True"


def test_aero_never_imports_exudyn():
    assert not _loads_exudyn("aero.bem", "aero.coupling", "aero.operating", "aero.polars",
                             "aero.vawt", "aero.dms", "aero.keinan", "aero.tables")


def test_pure_structure_modules_load_without_exudyn():
    """The beam FE, the Craig-Bampton reduction and the mass properties are testable without
    Exudyn."""
    assert not _loads_exudyn("turbines.structure.beamfe", "turbines.structure.reduction",
                             "turbines.structure.mass")
    assert _loads_exudyn("turbines.structure.bodies")         # the check can fail


def test_version_from_the_package_metadata():
    from importlib.metadata import version
    out = subprocess.run([sys.executable, "-m", "loads.cli", "--version"], capture_output=True,
                         text=True, cwd=REPO)
    assert out.returncode == 0 and out.stdout.strip() == f"flexrotor {version('flexrotor')}"


def test_packaging_includes_every_sub_package():
    """A non-editable install (the README's main job) ships every package folder: the
    sub-packages are matched by the find-include patterns of pyproject.toml."""
    import fnmatch

    import pytest
    tomllib = pytest.importorskip("tomllib")          # Python >= 3.11
    cfg = tomllib.loads((REPO / "pyproject.toml").read_text())
    include = cfg["tool"]["setuptools"]["packages"]["find"]["include"]
    packages = [".".join(p.parent.relative_to(REPO).parts)
                for pkg in PACKAGES for p in (REPO / pkg).rglob("__init__.py")]
    assert "turbines.structure.bodies" in packages
    missing = [p for p in packages if not any(fnmatch.fnmatch(p, pat) for pat in include)]
    assert missing == []

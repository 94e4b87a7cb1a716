"""The code's layout, checked by parsing the sources (nothing is imported).

The sub-packages of ``hydrospice`` are layered, lowest first::

    ports <- components <- library <- solver <- analysis <- calibration <- cli

A package may import itself and the packages below it, never one above it (``netlists`` is
data only and imports nothing). On top of the layer order the tests check that

* there is no cycle between sub-packages (imports inside functions count too);
* imports sit at module top, except the optional extras listed in ``OPTIONAL_EXTRAS`` and
  the few in-package imports of ``LAZY_IMPORTS``, each with its reason, and the ``cli``
  package (see ``LAZY_PACKAGES``);
* no source file is longer than ``MAX_FILE_LINES`` lines and no function longer than
  ``MAX_FUNCTION_LINES`` (``tests/`` and ``bench/`` are exempt: they are not in the
  sub-package folders);
* no private name (leading underscore) of one sub-package is used from another one.

Every failure names ``file:line`` and what is wrong.
"""
import ast
from dataclasses import dataclass
from pathlib import Path

import networkx as nx
import pytest

ROOT = Path(__file__).resolve().parent.parent
TOP = "hydrospice"

# sub-package -> layer; a package may import packages of a strictly lower layer (and itself)
LAYERS = {
    "netlists": 0,          # data (YAML) only
    "ports": 0,
    "components": 1,
    "library": 2,
    "solver": 3,
    "analysis": 4,
    "calibration": 5,
    "cli": 6,
}
PACKAGES = list(LAYERS)

MAX_FILE_LINES = 650
MAX_FUNCTION_LINES = 80

# Imports that may sit inside a function anywhere: optional extras, or modules whose import
# has a side effect the caller must choose. Key: the imported top-level module.
OPTIONAL_EXTRAS = {
    "dask": "optional extra (dask[distributed]); only needed with --scheduler",
    "distributed": "optional extra (dask[distributed]); only needed with --scheduler",
    "matplotlib": "importing pyplot selects a backend; only plotting calls may do that",
    "fcntl": "POSIX only; file locking falls back where it is missing",
    "importlib": "plugin loading: the module to load is known only at run time",
    "xarray": "a file writer (netCDF) that costs ~0.4 s to import: imported where a file is "
              "written, so that map workers and the command line start fast",
    "pyarrow": "a file writer (Parquet), imported where the file is written (as xarray)",
    "pandas": "tables (0.3 s to import): the solver's Result makes one only when asked, so "
              "a map worker that never makes a table does not pay for it",
}

# In-package imports kept inside a function, by (file, imported module): each breaks an
# import cycle inside one sub-package that restructuring would not remove cleanly.
LAZY_IMPORTS = {
}

# Packages whose functions import lazily on purpose.
LAZY_PACKAGES = {
    "cli": "each command imports its machinery when it runs, so `hydrospice --help` and "
           "argument errors answer without loading casadi, pandas and the solver",
}


@dataclass(frozen=True)
class Import:
    path: str              # file, relative to the repository
    line: int
    module: str            # absolute module name ("hydrospice.solver.netlist", "numpy")
    names: tuple           # names taken with `from module import ...` (empty for `import`)
    in_function: bool
    bound: tuple = ()      # local names the statement binds

    @property
    def target(self):
        """The hydrospice sub-package imported, or None for anything else."""
        parts = self.module.split(".")
        if parts[0] == TOP and len(parts) > 1 and parts[1] in LAYERS:
            return parts[1]
        return None


def _source_files():
    for pkg in PACKAGES:
        for path in sorted((ROOT / pkg).rglob("*.py")):
            yield pkg, path


def _module_name(pkg, path):
    rel = path.relative_to(ROOT / pkg).with_suffix("")
    parts = [TOP, pkg, *rel.parts]
    is_init = parts[-1] == "__init__"
    if is_init:
        parts = parts[:-1]
    return ".".join(parts), is_init


def _resolve(module, level, this_module, is_init):
    """Absolute name of ``from <'.' * level><module> import ...`` in ``this_module``."""
    if level == 0:
        return module
    base = this_module.split(".")
    if not is_init:
        base = base[:-1]
    if level > 1:
        base = base[:-(level - 1)]
    return ".".join(base + ([module] if module else []))


class _Collector(ast.NodeVisitor):
    def __init__(self, rel, this_module, is_init):
        self.rel, self.this_module, self.is_init = rel, this_module, is_init
        self.depth = 0
        self.imports = []
        self.functions = []          # (name, line, n_lines)

    def _function(self, node):
        self.functions.append((node.name, node.lineno, node.end_lineno - node.lineno + 1))
        self.depth += 1
        self.generic_visit(node)
        self.depth -= 1

    visit_FunctionDef = visit_AsyncFunctionDef = _function

    def visit_Lambda(self, node):
        self.depth += 1
        self.generic_visit(node)
        self.depth -= 1

    def visit_Import(self, node):
        for alias in node.names:
            bound = (alias.asname,) if alias.asname else ()
            self.imports.append(Import(self.rel, node.lineno, alias.name, (), self.depth > 0,
                                       bound))

    def visit_ImportFrom(self, node):
        module = _resolve(node.module, node.level, self.this_module, self.is_init)
        names = tuple(a.name for a in node.names)
        bound = tuple(a.asname or a.name for a in node.names)
        self.imports.append(Import(self.rel, node.lineno, module, names, self.depth > 0,
                                   bound))

    def visit_Call(self, node):
        # importlib.import_module("hydrospice.x.y") is an import too
        func = node.func
        name = func.attr if isinstance(func, ast.Attribute) else getattr(func, "id", None)
        if name in ("import_module", "__import__") and node.args and \
                isinstance(node.args[0], ast.Constant) and isinstance(node.args[0].value, str) \
                and node.args[0].value.startswith(TOP + "."):
            self.imports.append(Import(self.rel, node.lineno, node.args[0].value, (),
                                       self.depth > 0))
        self.generic_visit(node)


@dataclass
class _Parsed:
    pkg: str
    rel: str
    tree: ast.Module
    n_lines: int
    imports: list
    functions: list


def _parse_all():
    out = []
    for pkg, path in _source_files():
        text = path.read_text(encoding="utf-8")
        rel = str(path.relative_to(ROOT))
        this_module, is_init = _module_name(pkg, path)
        tree = ast.parse(text, filename=rel)
        col = _Collector(rel, this_module, is_init)
        col.visit(tree)
        out.append(_Parsed(pkg, rel, tree, len(text.splitlines()), col.imports, col.functions))
    return out


PARSED = _parse_all()


def _report(problems, what):
    if problems:
        pytest.fail(f"{len(problems)} {what}:\n" + "\n".join(sorted(problems)), pytrace=False)


def test_sources_found():
    found = {p.pkg for p in PARSED}
    assert found >= set(LAYERS) - {"netlists"}, found
    assert sum(len(p.imports) for p in PARSED) > 100


def test_checker_sees_what_it_checks():
    """The collector itself: relative imports resolved, in-function imports and function
    lengths seen (a checker that sees nothing would pass everything)."""
    src = ("from ..solver.netlist import _builtin_dir\n"
           "from . import laws\n"
           "def f():\n"
           "    import hydrospice.analysis.rig as r\n"
           "    return r\n")
    col = _Collector("library/x.py", "hydrospice.library.x", False)
    col.visit(ast.parse(src))
    a, b, c = col.imports
    assert (a.module, a.target, a.names, a.in_function) == \
        ("hydrospice.solver.netlist", "solver", ("_builtin_dir",), False)
    assert (b.module, b.target) == ("hydrospice.library", "library")
    assert (c.module, c.target, c.in_function, c.bound) == \
        ("hydrospice.analysis.rig", "analysis", True, ("r",))
    assert col.functions == [("f", 3, 3)]
    assert _resolve(None, 1, "hydrospice.library.laws", True) == "hydrospice.library.laws"
    assert _resolve("y", 2, "hydrospice.library.laws.x", False) == "hydrospice.library.y"


def test_imports_follow_layer_order():
    problems = []
    for p in PARSED:
        for imp in p.imports:
            target = imp.target
            if target is None or target == p.pkg:
                continue
            if LAYERS[target] >= LAYERS[p.pkg]:
                problems.append(f"{imp.path}:{imp.line}: {p.pkg} imports {imp.module} "
                                f"({target} is not below {p.pkg} in the layer order)")
    _report(problems, "imports against the layer order "
                      "ports <- components <- library <- solver <- analysis <- calibration <- cli")


def test_no_package_cycle():
    graph = nx.DiGraph()
    where = {}
    for p in PARSED:
        graph.add_node(p.pkg)
        for imp in p.imports:
            if imp.target and imp.target != p.pkg:
                graph.add_edge(p.pkg, imp.target)
                where.setdefault((p.pkg, imp.target), f"{imp.path}:{imp.line}")
    problems = []
    for cycle in nx.simple_cycles(graph):
        edges = list(zip(cycle, cycle[1:] + cycle[:1]))
        problems.append("cycle " + " -> ".join(cycle + cycle[:1]) + ": " +
                        "; ".join(f"{where[e]}: {e[0]} imports {e[1]}" for e in edges))
    _report(problems, "package cycles")


def test_imports_at_module_top():
    problems = []
    used = set()
    for p in PARSED:
        if p.pkg in LAZY_PACKAGES:
            continue
        for imp in p.imports:
            if not imp.in_function:
                continue
            if imp.module.split(".")[0] in OPTIONAL_EXTRAS:
                continue
            if (imp.path, imp.module) in LAZY_IMPORTS:
                used.add((imp.path, imp.module))
                continue
            what = f"from {imp.module} import {', '.join(imp.names)}" if imp.names \
                else f"import {imp.module}"
            problems.append(f"{imp.path}:{imp.line}: '{what}' inside a function "
                            f"(move it to module top, or allow-list it with a reason)")
    for key in set(LAZY_IMPORTS) - used:
        problems.append(f"{key[0]}: stale LAZY_IMPORTS entry for {key[1]} (no such import)")
    _report(problems, "imports inside functions")


def test_allow_lists_give_reasons():
    for table in (OPTIONAL_EXTRAS, LAZY_IMPORTS, LAZY_PACKAGES):
        for key, reason in table.items():
            assert isinstance(reason, str) and len(reason) > 10, key


def test_file_and_function_length():
    problems = []
    for p in PARSED:
        if p.n_lines > MAX_FILE_LINES:
            problems.append(f"{p.rel}:1: file has {p.n_lines} lines (limit {MAX_FILE_LINES})")
        for name, line, n in p.functions:
            if n > MAX_FUNCTION_LINES:
                problems.append(f"{p.rel}:{line}: function {name}() has {n} lines "
                                f"(limit {MAX_FUNCTION_LINES})")
    _report(problems, "over-long files or functions")


def _is_private(name):
    return name.startswith("_") and not (name.startswith("__") and name.endswith("__"))


def test_no_private_names_across_packages():
    problems = []
    for p in PARSED:
        foreign = set()              # local names bound to another sub-package's objects
        for imp in p.imports:
            target = imp.target
            if target is None or target == p.pkg:
                continue
            private_modules = [m for m in imp.module.split(".") if _is_private(m)]
            if private_modules:
                problems.append(f"{imp.path}:{imp.line}: imports private module "
                                f"{imp.module} of {target}")
            for name in imp.names:
                if _is_private(name):
                    problems.append(f"{imp.path}:{imp.line}: imports private name {name} "
                                    f"from {imp.module} ({target})")
            foreign.update(imp.bound)
        if not foreign:
            continue
        # module_or_object._private, where the name came from another sub-package
        for node in ast.walk(p.tree):
            if isinstance(node, ast.Attribute) and _is_private(node.attr) and \
                    isinstance(node.value, ast.Name) and node.value.id in foreign:
                problems.append(f"{p.rel}:{node.lineno}: uses private {node.value.id}."
                                f"{node.attr} of another sub-package")
    _report(problems, "private names used across sub-packages")

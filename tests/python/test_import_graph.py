"""The Python package's import graph obeys the layer rule of docs/architecture.md.

Read from the source with ``ast`` (nothing of the package is imported): every ``import`` and
``from … import`` anywhere in every ``.py`` under ``python/sins`` — at module level, inside
functions, under ``if TYPE_CHECKING`` — with relative imports resolved to module names. The test
fails on

(a) any cycle: a strongly connected component of more than one module, or a module importing
    itself (a function-local import that dodges a circle is still a circle here);
(b) any import that runs up the layers (:data:`LAYERS`; a module may import its own layer or
    lower ones, the graph inside a layer being acyclic by (a)); a module absent from the table
    fails too, so that a new module has to be placed;
(c) any private name (``_x``, not a dunder) taken from another module: ``from m import _x``,
    or ``m._x`` through a module bound by an import. A private module (``sins._core``) may be
    imported. The extension's own underscored entry points (``_core._covariance``,
    ``_core._monte_carlo_moments``, ``_core._replay``, …) are the one exception: the bindings
    name them so that ``from ._core import *`` leaves them out of ``sins.*``, and the library
    module that wraps each is its intended caller;
(d) any module below the command layer that imports ``argparse``: only the commands parse.

Edges: ``from a.b import c`` is an edge to ``a.b``, and to ``a.b.c`` when that is a module.
``import a.b`` (or ``from a.b import c``) also runs every package ``__init__`` on the way, so it
is an edge to each enclosing package of the target that does not enclose the importer (a module
of ``sins.study`` importing ``sins.study.plan`` is inside the package already); the top package
``sins`` is the façade, loaded before anything else, and is an edge only when named
(``import sins``, ``from sins import x`` with ``x`` no module).

Run as a script (``python tests/python/test_import_graph.py [PACKAGE_DIR]``) it prints the
counts for another tree, e.g. a checkout of an older commit.
"""
from __future__ import annotations

import ast
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
PACKAGE = ROOT / "python" / "sins"

#: Layers, lowest first. A module may import modules of its own layer or of lower layers only.
LAYERS: dict[str, int] = {
    # 0 core: the compiled extension
    "sins._core": 0,
    # 1 foundation: files, statistics, datasheet units, bundled data, drawing primitives
    "sins.io": 1,
    "sins.stats": 1,
    "sins.sensors": 1,
    "sins.data": 1,
    "sins.plotting": 1,
    # 2 library: compute and return arrays/objects; write only what they are asked to write
    # (seed_paper: the paper's numbers, closed forms and the assembly of its job from a study run)
    "sins.trajectory": 2,
    "sins.allan": 2,
    "sins.poses": 2,
    "sins.replay": 2,
    "sins.gnss": 2,
    "sins.aided": 2,
    "sins.aiding": 2,
    "sins.montecarlo": 2,
    "sins.budget": 2,
    "sins.injection": 2,
    "sins.closed_loop": 2,
    "sins.alignment": 2,
    "sins.seed_paper": 2,
    "sins.calibration": 2,
    "sins.calibration_flight": 2,
    "sins.hil": 2,
    # 3 figures: the report's figures and the figure worker pool
    "sins.figures": 3,
    # 4 reports: the paper job's tables, Markdown, report.md and the files of a run
    "sins.reports": 4,
    # 5 study: a trade study from one TOML file, one module per stage (each imports the earlier ones)
    "sins.study": 5,
    "sins.study.schema": 5,
    "sins.study.units": 5,
    "sins.study.resolution": 5,
    "sins.study.planning": 5,
    "sins.study.running": 5,
    "sins.study.outputs": 5,
    # 6 jobs: the main job, which runs the paper's study and writes its report
    "sins.paper": 6,
    # 7 commands: one module per subcommand, and the shared argument/error machinery
    "sins.commands": 7,
    "sins.commands.common": 7,
    "sins.commands.paper": 7,
    "sins.commands.study": 7,
    "sins.commands.trajectory": 7,
    "sins.commands.montecarlo": 7,
    "sins.commands.budget": 7,
    "sins.commands.truth": 7,
    "sins.commands.replay": 7,
    "sins.commands.calibrate": 7,
    "sins.commands.emulate": 7,
    # 8 the façade: the public names of ``import sins``
    "sins": 8,
    # 9 the entry point ``python -m sins``
    "sins.__main__": 9,
}
LAYER_NAMES = ("core", "foundation", "library", "figures", "reports", "study", "jobs", "commands", "façade", "entry")


def module_files(package: Path) -> dict[str, Path]:
    """Module name -> file, for every .py (and the extension's .pyi stub) under ``package``."""
    top = package.name
    mods: dict[str, Path] = {}
    for f in sorted(package.rglob("*.py*")):
        if f.suffix not in (".py", ".pyi") or "__pycache__" in f.parts:
            continue
        if f.suffix == ".pyi" and f.with_suffix(".py").exists():
            continue  # a stub beside its module: the module is read
        rel = f.relative_to(package).with_suffix("")
        parts = [top, *rel.parts]
        if parts[-1] == "__init__":
            parts = parts[:-1]
        mods[".".join(parts)] = f
    return mods


def _is_package(name: str, mods: dict[str, Path]) -> bool:
    return mods[name].name.startswith("__init__.")


def _resolve(importer: str, level: int, module: str | None, mods: dict[str, Path]) -> str:
    if level == 0:
        return module or ""
    base = importer.split(".")
    if not _is_package(importer, mods):
        base = base[:-1]
    base = base[: len(base) - (level - 1)]
    return ".".join(base + ([module] if module else []))


def _facade_shadows(mods: dict[str, Path], top: str) -> set[str]:
    """Names the façade (the top ``__init__``) binds to something other than the submodule of the
    same name, e.g. ``from .replay import replay``: after it, ``from sins import replay`` (or
    ``from . import replay`` in a module of ``sins``) gets the façade's function, not the module,
    so such an import is an import of the façade."""
    init = mods.get(top)
    if init is None or init.suffix != ".py":
        return set()
    out = set()
    for node in ast.walk(ast.parse(init.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom):
            src = _resolve(top, node.level, node.module, mods)
            for a in node.names:
                bound = a.asname or a.name
                if f"{top}.{bound}" in mods and f"{src}.{a.name}" != f"{top}.{bound}":
                    out.add(bound)
    return out


def imports(package: Path = PACKAGE) -> tuple[dict[str, Path], list[tuple[str, str, int, str]], list[str]]:
    """(modules, edges, private uses). An edge is (importer, imported, line, how); a private use
    is a message ``file:line: ...``."""
    mods = module_files(package)
    top = package.name
    edges: list[tuple[str, str, int, str]] = []
    private: list[str] = []
    shadowed = _facade_shadows(mods, top)

    def add(importer: str, target: str, line: int, how: str) -> None:
        if target != top and not (target == importer or target.startswith(top + ".")):
            return
        if target not in mods:  # an attribute of a module, e.g. "sins.x.name": its module
            while target not in mods and "." in target:
                target = target.rsplit(".", 1)[0]
        edges.append((importer, target, line, how))
        # the enclosing packages that run on the way, except the top one and the importer's own
        parts = target.split(".")
        for k in range(2, len(parts)):
            pkg = ".".join(parts[:k])
            if pkg in mods and not (importer == pkg or importer.startswith(pkg + ".")):
                edges.append((importer, pkg, line, f"{how} (runs {pkg}/__init__)"))

    for name, path in mods.items():
        if path.suffix != ".py":
            continue
        tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
        bound: dict[str, str] = {}  # local name -> sins module it is bound to
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                for a in node.names:
                    if a.name == top or a.name.startswith(top + "."):
                        add(name, a.name, node.lineno, f"import {a.name}")
                        if a.asname:
                            bound[a.asname] = a.name
                        else:
                            bound[a.name.split(".")[0]] = top
            elif isinstance(node, ast.ImportFrom):
                src = _resolve(name, node.level, node.module, mods)
                if not (src == top or src.startswith(top + ".")):
                    continue
                how = f"from {'.' * node.level}{node.module or ''} import ..."
                for a in node.names:
                    full = f"{src}.{a.name}"
                    if full in mods and not (src == top and a.name in shadowed):
                        add(name, full, node.lineno, how)
                        bound[a.asname or a.name] = full
                        if src != top and src != name:  # a package's __init__ naming its own modules: no self-edge
                            add(name, src, node.lineno, how)
                    else:
                        add(name, src, node.lineno, how)
                        if (a.name.startswith("_") and not a.name.startswith("__") and src != name
                                and src != f"{top}._core"):
                            private.append(f"{path.relative_to(package.parent)}:{node.lineno}: "
                                           f"{name} takes the private {a.name} from {src}")
        for node in ast.walk(tree):
            if (isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name)
                    and node.value.id in bound and node.attr.startswith("_") and not node.attr.startswith("__")
                    and f"{bound[node.value.id]}.{node.attr}" not in mods and bound[node.value.id] != name
                    and bound[node.value.id] != f"{top}._core"):
                private.append(f"{path.relative_to(package.parent)}:{node.lineno}: "
                               f"{name} uses the private {node.value.id}.{node.attr} of {bound[node.value.id]}")
    return mods, edges, private


def cycles(mods: dict[str, Path], edges: list[tuple[str, str, int, str]]) -> list[list[str]]:
    """Strongly connected components of more than one module, and self-imports (Tarjan)."""
    graph: dict[str, set[str]] = {m: set() for m in mods}
    for a, b, *_ in edges:
        graph.setdefault(a, set()).add(b)
        graph.setdefault(b, set())
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    out: list[list[str]] = []
    counter = [0]
    sys.setrecursionlimit(max(10000, sys.getrecursionlimit()))

    def visit(v: str) -> None:
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1 or v in graph[v]:
                out.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def layer_violations(mods: dict[str, Path], edges: list[tuple[str, str, int, str]],
                     layers: dict[str, int] = LAYERS) -> list[str]:
    bad = [f"{m} ({mods[m].name}) is in no layer: place it in LAYERS (tests/python/test_import_graph.py) and docs/architecture.md"
           for m in mods if m not in layers]
    seen = set()
    for a, b, line, how in edges:
        if a in layers and b in layers and layers[b] > layers[a] and (a, b, line) not in seen:
            seen.add((a, b, line))
            bad.append(f"{a}:{line} ({LAYER_NAMES[layers[a]]}) imports {b} ({LAYER_NAMES[layers[b]]}), "
                       f"a layer above it: {how}")
    return bad


def test_no_cycles():
    mods, edges, _ = imports()
    found = cycles(mods, edges)
    assert not found, f"{len(found)} import cycle(s): " + "; ".join(" <-> ".join(c) for c in found)


def test_layer_rule():
    mods, edges, _ = imports()
    bad = layer_violations(mods, edges)
    assert not bad, f"{len(bad)} layer violation(s):\n" + "\n".join(bad)


def test_no_private_names_across_modules():
    _, _, private = imports()
    assert not private, f"{len(private)} private name(s) used across modules:\n" + "\n".join(private)


def argument_parsers(package: Path = PACKAGE, layers: dict[str, int] = LAYERS) -> list[str]:
    """Modules below the command layer that import ``argparse`` (anywhere in the file): the
    library computes and returns, the commands parse (docs/architecture.md)."""
    commands = LAYER_NAMES.index("commands")
    out = []
    for name, path in module_files(package).items():
        if path.suffix != ".py" or layers.get(name, commands) >= commands:
            continue
        tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
        if any(isinstance(n, ast.Import) and any(a.name.split(".")[0] == "argparse" for a in n.names)
               or isinstance(n, ast.ImportFrom) and n.level == 0 and (n.module or "").split(".")[0] == "argparse"
               for n in ast.walk(tree)):
            out.append(name)
    return out


def test_only_the_commands_parse_arguments():
    found = argument_parsers()
    assert not found, f"modules below the command layer import argparse: {', '.join(found)}"


def test_the_reader_sees_every_kind_of_import(tmp_path):
    """The reader itself can fail: a toy package with a function-local circle, an upward import,
    a private name and an unplaced module is reported on each count."""
    pkg = tmp_path / "sins"
    (pkg / "sub").mkdir(parents=True)
    (pkg / "__init__.py").write_text("from . import low\n")
    (pkg / "low.py").write_text("def f():\n    from .high import g  # dodges the circle\n    return g\n")
    (pkg / "high.py").write_text("from .low import f, _hidden\nfrom . import low\nx = low._secret\n")
    (pkg / "sub" / "__init__.py").write_text("from .leaf import y\n")
    (pkg / "sub" / "leaf.py").write_text("from .. import low\ny = 1\n")
    (pkg / "other.py").write_text("import sins.sub.leaf\n")
    mods, edges, private = imports(pkg)
    assert set(mods) == {"sins", "sins.low", "sins.high", "sins.sub", "sins.sub.leaf", "sins.other"}
    assert cycles(mods, edges) == [["sins.high", "sins.low"]]
    assert ("sins.other", "sins.sub", 1, "import sins.sub.leaf (runs sins.sub/__init__)") in edges
    assert not any(a == "sins.sub.leaf" and b == "sins.sub" for a, b, *_ in edges)  # inside its own package
    layers = {"sins.low": 1, "sins.high": 2, "sins.sub": 1, "sins.sub.leaf": 1, "sins": 3}
    bad = layer_violations(mods, edges, layers)
    assert any("sins.other" in b and "in no layer" in b for b in bad)
    assert any(b.startswith("sins.low:2 ") and "imports sins.high" in b for b in bad)
    assert len(private) == 2 and "_hidden" in private[0] and "low._secret" in private[1]


def test_a_module_the_facade_shadows_is_the_facade(tmp_path):
    """``sins/__init__`` doing ``from .replay import replay`` makes ``from . import replay`` elsewhere
    return the function: the reader counts that import as one of the façade."""
    pkg = tmp_path / "sins"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("from .replay import replay\nfrom . import low\n")
    (pkg / "replay.py").write_text("def replay():\n    pass\n")
    (pkg / "low.py").write_text("from . import replay\n")
    (pkg / "other.py").write_text("from .replay import replay\n")
    mods, edges, _ = imports(pkg)
    assert ("sins.low", "sins", 1, "from . import ...") in edges
    assert not any(a == "sins.low" and b == "sins.replay" for a, b, *_ in edges)
    assert ("sins.other", "sins.replay", 1, "from .replay import ...") in edges
    assert cycles(mods, edges) == [["sins", "sins.low"]]


def report(package: Path) -> str:
    mods, edges, private = imports(package)
    cyc = cycles(mods, edges)
    bad = layer_violations(mods, edges)
    unplaced = [b for b in bad if "is in no layer" in b]
    parsers = argument_parsers(package)
    lines = [f"{package}: {len(mods)} modules, {len(edges)} import edges",
             f"cycles: {len(cyc)}" + "".join(f"\n  {len(c)} modules: {' '.join(c)}" for c in cyc),
             f"layer violations: {len(bad)} ({len(unplaced)} modules in no layer, {len(bad) - len(unplaced)} upward imports)",
             *[f"  {b}" for b in bad],
             f"private names across modules: {len(private)}", *[f"  {p}" for p in private],
             f"modules below the commands that import argparse: {len(parsers)}" + "".join(f" {m}" for m in parsers)]
    return "\n".join(lines)


if __name__ == "__main__":
    print(report(Path(sys.argv[1]) if len(sys.argv) > 1 else PACKAGE))

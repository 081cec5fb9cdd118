"""The package's import graph against the layers of docs/architecture.md.

Every import of every module is read from the source (``ast``; imports
inside functions count too), so the test sees what a reader sees. It
asserts two facts the architecture document states: no import cycles
between modules, and no module importing a layer above its own. The
layers are parsed from the fenced ``layers`` block of the document, so
the document and the test cannot drift apart.
"""
import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "zfl_analysis"
DOC = ROOT / "docs" / "architecture.md"


def _modules():
    out = {}
    for path in PACKAGE.rglob("*.py"):
        parts = list(path.relative_to(ROOT).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = path
    return out


def import_graph():
    """``{module: set of modules it imports}`` within the package."""
    mods = _modules()
    graph = {m: set() for m in mods}
    for name, path in mods.items():
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            targets = []
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                if node.level:
                    base = package.split(".")
                    base = base[:len(base) - (node.level - 1)]
                    base = ".".join(base + ([node.module] if node.module else []))
                else:
                    base = node.module or ""
                for alias in node.names:
                    sub = f"{base}.{alias.name}"
                    targets.append(sub if sub in mods else base)
            for target in targets:
                while target and target not in mods:
                    target = target.rpartition(".")[0]
                if target and target != name:
                    graph[name].add(target)
    return graph


def cycles(graph):
    """Strongly connected components with more than one module (Tarjan)."""
    index, low, stack, on_stack, found = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def documented_layers():
    """``[(layer number, [module prefixes])]`` from the ``layers`` block."""
    text = DOC.read_text(encoding="utf-8")
    block = text.split("```layers", 1)[1].split("```", 1)[0]
    layers = []
    for line in block.strip().splitlines():
        number, _, names = line.partition(":")
        layers.append((int(number), names.split()))
    return layers


def layer_of(module, layers):
    best = None
    for number, prefixes in layers:
        for prefix in prefixes:
            if module == prefix or module.startswith(prefix + "."):
                if best is None or len(prefix) > best[1]:
                    best = (number, len(prefix))
    return None if best is None else best[0]


def test_cycle_finder_finds_a_cycle():
    # the oracle of the next test, on a hand-made graph
    graph = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}
    assert cycles(graph) == [["a", "b", "c"]]
    assert cycles({"a": {"b"}, "b": set()}) == []


def test_no_import_cycles():
    assert cycles(import_graph()) == []


def test_every_module_has_a_layer():
    layers = documented_layers()
    missing = [m for m in import_graph() if layer_of(m, layers) is None]
    assert not missing, f"modules without a layer in {DOC.name}: {missing}"


def test_no_upward_imports():
    layers = documented_layers()
    upward = sorted(
        (m, t) for m, targets in import_graph().items() for t in targets
        if layer_of(t, layers) > layer_of(m, layers))
    assert not upward, "imports of a higher layer: " + ", ".join(
        f"{m} -> {t}" for m, t in upward)


@pytest.mark.parametrize("library", ["zfl_analysis.fuzzy", "zfl_analysis.maps",
                                     "zfl_analysis.systems",
                                     "zfl_analysis.simulation",
                                     "zfl_analysis.analysis"])
def test_library_never_imports_the_application_or_the_cli(library):
    graph = import_graph()
    bad = sorted((m, t) for m, targets in graph.items()
                 if m == library or m.startswith(library + ".")
                 for t in targets
                 if t.startswith(("zfl_analysis.paper", "zfl_analysis.cli")))
    assert not bad


def test_package_never_reaches_into_benchmarks_or_tests():
    for path in PACKAGE.rglob("*.py"):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            if isinstance(node, (ast.Import, ast.ImportFrom)):
                names = ([a.name for a in node.names]
                         if isinstance(node, ast.Import) else [node.module or ""])
                assert not any(n.split(".")[0] in ("benchmarks", "tests")
                               for n in names), path

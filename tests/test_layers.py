"""The package's layers (docs/architecture.md, "Layers"): imports point only downwards.

An import-linter "layers" contract written as a test. Every ``import`` in photonlab is read
with :mod:`ast`, the ones inside functions too (a lazy import is still a dependency), and

- no module may import a module of a higher layer,
- the modules import no cycle, at any depth.

Modules of one layer may import each other (without cycles); siblings listed in one layer
(``grading``, ``figures``, ``cli``) may too, but none may reach above its layer.
"""

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parent.parent / "photonlab"

#: Lowest first. A module belongs to the layer of the longest prefix that names it; the
#: command-line modules (``*.cli``) sit at the top with the commands they run.
LAYERS = (
    ("utilities", ("photonlab.errors", "photonlab.files", "photonlab.cluster", "photonlab.forked",
                   "photonlab.allocator")),
    ("stages", ("photonlab.stages", "photonlab.pipeline", "photonlab.stats")),
    ("scenes", ("photonlab.scenes",)),
    ("geometry", ("photonlab.geometry",)),
    ("tracer and photon maps", ("photonlab.tracer", "photonlab.photonmap", "photonlab.io", "photonlab.tracing_cost",
                                "photonlab.trace_chunks")),
    ("render", ("photonlab.render",)),
    # The figures draw the photon maps with the 3D viewer.
    ("grading, figures, viewer", ("photonlab.grading", "photonlab.figures", "photonlab.viewer",
                                  "photonlab.viewer_html")),
    ("cli, bench", ("photonlab.cli", "photonlab.render.cli", "photonlab.grading.cli", "photonlab.figures.cli",
                    "photonlab.bench", "photonlab.__main__", "photonlab")),
)


def _modules():
    mods = {}
    for f in PACKAGE.rglob("*.py"):
        parts = f.relative_to(PACKAGE.parent).with_suffix("").parts
        mods[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = f
    return mods


def _imports(mods):
    """{module: {imported module: line}}, function-level imports included."""
    edges = {}
    for name, f in mods.items():
        base = name.split(".") if f.name == "__init__.py" else name.split(".")[:-1]
        out = edges[name] = {}
        for node in ast.walk(ast.parse(f.read_text(), str(f))):
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                head = node.module or ""
                if node.level:
                    head = ".".join(base[: len(base) - node.level + 1] + ([node.module] if node.module else []))
                targets = [head] + [f"{head}.{a.name}" for a in node.names]
            else:
                continue
            for t in targets:
                while t and t not in mods:
                    t = t.rpartition(".")[0]
                # A submodule importing through its own package's __init__ is no edge back.
                if t and t != name and not name.startswith(t + "."):
                    out.setdefault(t, node.lineno)
    return edges


def layer_of(module):
    """Index in :data:`LAYERS` of the layer that holds ``module``."""
    best, level = -1, None
    for i, (_, prefixes) in enumerate(LAYERS):
        for p in prefixes:
            if (module == p or module.startswith(p + ".")) and len(p) > best:
                best, level = len(p), i
    return level


MODULES = _modules()
EDGES = _imports(MODULES)


def test_every_module_has_a_layer():
    assert [m for m in MODULES if layer_of(m) is None] == []


def test_imports_point_downwards():
    upward = [f"{m} (layer {LAYERS[layer_of(m)][0]!r}) imports {t} (layer {LAYERS[layer_of(t)][0]!r}) "
              f"at {MODULES[m].relative_to(PACKAGE.parent)}:{line}"
              for m, targets in sorted(EDGES.items()) for t, line in sorted(targets.items())
              if layer_of(t) > layer_of(m)]
    assert upward == [], "imports from a lower layer to a higher one:\n" + "\n".join(upward)


def _cycles(edges):
    """The strongly connected sets of more than one module (Tarjan's algorithm, iterative)."""
    index, low, on, stack, found, counter = {}, {}, set(), [], [], [0]
    for root in edges:
        if root in index:
            continue
        work = [(root, iter(edges[root]))]
        index[root] = low[root] = counter[0]
        counter[0] += 1
        stack.append(root)
        on.add(root)
        while work:
            v, it = work[-1]
            w = next(it, None)
            if w is not None:
                if w not in index:
                    index[w] = low[w] = counter[0]
                    counter[0] += 1
                    stack.append(w)
                    on.add(w)
                    work.append((w, iter(edges[w])))
                elif w in on:
                    low[v] = min(low[v], index[w])
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[v])
            if low[v] == index[v]:
                comp = []
                while True:
                    w = stack.pop()
                    on.discard(w)
                    comp.append(w)
                    if w == v:
                        break
                if len(comp) > 1:
                    found.append(sorted(comp))
    return found


def test_no_import_cycles():
    assert _cycles(EDGES) == []


@pytest.mark.parametrize("edges, cycles", [
    ({"a": {"b"}, "b": {"a"}, "c": {"a"}}, [["a", "b"]]),
    ({"a": {"b"}, "b": {"c"}, "c": set()}, []),
])
def test_the_cycle_finder_finds_cycles(edges, cycles):
    assert _cycles(edges) == cycles

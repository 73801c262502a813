"""The package's folders are its layers (STYLE.md, "Layers"): nothing imports upward."""

from __future__ import annotations

import ast

from conftest import ROOT

PKG = ROOT / "gid_pin"
#: rank of each layer: a module may import its own layer and lower ranks only
RANK = {"": 0, "dynamics": 1, "reference": 1, "control": 2, "sim": 3, "config": 4, "studies": 5, "viz": 5, "cli": 6}
#: peers of one rank that may not import each other
PEERS_APART = {("dynamics", "reference"), ("reference", "dynamics"), ("studies", "viz"), ("viz", "studies")}


def layer_of(module: str) -> str:
    """gid_pin.control.law -> control; gid_pin.errors -> '' (the foundation)."""
    parts = module.split(".")
    return parts[1] if len(parts) > 2 else ""


def imports(path):
    """Absolute names of the gid_pin modules a file imports (lazy imports inside functions too)."""
    here = "gid_pin." + ".".join(path.relative_to(PKG).with_suffix("").parts)
    package = here.rsplit(".", 1)[0] if path.name != "__init__.py" else here.removesuffix(".__init__")
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            if mod.startswith("gid_pin"):
                if node.module is None:  # from . import a, b
                    yield from (f"{mod}.{a.name}" for a in node.names)
                else:
                    yield mod
        elif isinstance(node, ast.Import):
            yield from (a.name for a in node.names if a.name.startswith("gid_pin"))


def test_every_module_is_in_a_layer_folder():
    # the foundation: no gid_pin imports above errors/limits
    foundation = ("__init__", "errors", "limits", "arguments", "shipped", "signals")
    flat = sorted(p.stem for p in PKG.glob("*.py") if p.stem not in foundation)
    assert flat == [], f"modules outside the layer folders: {flat}"
    assert {p.name for p in PKG.iterdir() if p.is_dir() and (p / "__init__.py").exists()} == set(RANK) - {""}


def test_nothing_imports_upward():
    bad = []
    for path in PKG.rglob("*.py"):
        if path == PKG / "__init__.py":
            continue  # the package's API gathers every layer
        src = layer_of("gid_pin." + ".".join(path.relative_to(PKG).with_suffix("").parts))
        for mod in imports(path):
            if mod == "gid_pin" or mod.endswith(".__version__"):
                continue
            dst = layer_of(mod) if mod.count(".") >= 2 or layer_of(mod) else ""
            if mod.count(".") == 1 and mod.split(".")[1] in RANK:  # gid_pin.control (a package) itself
                dst = mod.split(".")[1]
            if RANK[dst] > RANK[src] or (src, dst) in PEERS_APART:
                bad.append(f"{path.relative_to(ROOT)} imports {mod}")
    assert bad == [], "\n".join(bad)


def import_graph() -> dict[str, set[str]]:
    """gid_pin's modules (a package is its __init__) -> the gid_pin modules each imports, lazy imports included; an
    import of a name inside a module is an edge to that module."""
    modules = {}
    for path in PKG.rglob("*.py"):
        modules["gid_pin." + ".".join(path.relative_to(PKG).with_suffix("").parts).removesuffix(".__init__")] = path
    graph = {}
    for name, path in modules.items():
        if name == "gid_pin":
            continue  # the package's API gathers every layer
        deps = set()
        for mod in imports(path):
            while mod not in modules and "." in mod:  # from .x import name: the module x
                mod = mod.rsplit(".", 1)[0]
            if mod in modules and mod not in (name, "gid_pin"):
                deps.add(mod)
        graph[name] = deps
    return graph


def circles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan): each is an import circle."""
    index, low, stack, on, found = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in graph.get(v, ()):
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
            if len(comp) > 1:
                found.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def test_the_circle_finder_finds_a_circle():
    assert circles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert circles({"a": {"b"}, "b": set()}) == []


def test_no_module_imports_a_module_that_imports_it_back():
    """No import circle anywhere in gid_pin (STYLE.md: a helper two modules need lives below both)."""
    found = circles(import_graph())
    assert found == [], "import circles: " + "; ".join(" <-> ".join(c) for c in found)


#: the largest a module may grow [lines] (STYLE.md: small modules, one concept each)
MAX_MODULE_LINES = 500


def test_no_module_is_longer_than_the_limit():
    long = {str(p.relative_to(ROOT)): n for p in PKG.rglob("*.py") if (n := len(p.read_text().splitlines()))
            > MAX_MODULE_LINES}  # fmt: skip
    assert long == {}, f"modules over {MAX_MODULE_LINES} lines: {long}"

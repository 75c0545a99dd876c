"""The package's modules import each other without cycles (read from the source, not run).

Every import statement counts, at module level and inside functions alike, relative imports
resolved against the importing module's package.  ``import a.b.c`` and ``from a.b import c``
(c a module) are edges to ``a.b.c``; ``from a.b import name`` (not a module) is an edge to
``a.b``.  Importing a submodule also runs the ``__init__`` of each package above it that
the importer is not inside (the importer's own packages are already running), so those
packages are edges too.
"""

from __future__ import annotations

import ast
import importlib.util
import pkgutil
from collections.abc import Iterator

import dynaclimb

def _modules() -> dict[str, tuple[str, bool]]:
    """{module name: (source path, is a package)} for the whole package."""
    found = {"dynaclimb": (dynaclimb.__file__, True)}
    for info in pkgutil.walk_packages(dynaclimb.__path__, "dynaclimb."):
        found[info.name] = (importlib.util.find_spec(info.name).origin, info.ispkg)
    return found


def _named(node: ast.AST, package: str) -> Iterator[str]:
    """The dotted names an import statement brings in (``from X import n`` gives X.n)."""
    if isinstance(node, ast.Import):
        yield from (alias.name for alias in node.names)
    elif isinstance(node, ast.ImportFrom):
        if node.level:
            parts = package.split(".")
            base = ".".join(parts[:len(parts) - node.level + 1])
            source = f"{base}.{node.module}" if node.module else base
        else:
            source = node.module
        for alias in node.names:
            yield f"{source}.{alias.name}"


def import_graph() -> dict[str, set[str]]:
    """{module: the dynaclimb modules it imports} from the source of every module."""
    modules = _modules()
    graph: dict[str, set[str]] = {name: set() for name in modules}
    for name, (path, is_package) in modules.items():
        package = name if is_package else name.rpartition(".")[0]
        with open(path, encoding="utf-8") as fh:
            tree = ast.parse(fh.read(), path)
        for node in ast.walk(tree):
            for dotted in _named(node, package):
                target = dotted if dotted in modules else dotted.rpartition(".")[0]
                parts = target.split(".")
                for k in range(1, len(parts) + 1):
                    above = ".".join(parts[:k])
                    inside = (name + ".").startswith(above + ".")
                    if above in modules and above != name and not (k < len(parts) and inside):
                        graph[name].add(above)
    return graph


def _components(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components with more than one module (Tarjan, iterative)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    out = []
    for root in sorted(graph):
        if root in index:
            continue
        work = [(root, iter(sorted(graph[root])))]
        index[root] = low[root] = len(index)
        stack.append(root)
        on_stack.add(root)
        while work:
            node, edges = work[-1]
            for nxt in edges:
                if nxt not in index:
                    index[nxt] = low[nxt] = len(index)
                    stack.append(nxt)
                    on_stack.add(nxt)
                    work.append((nxt, iter(sorted(graph[nxt]))))
                    break
                if nxt in on_stack:
                    low[node] = min(low[node], index[nxt])
            else:
                work.pop()
                if work:
                    low[work[-1][0]] = min(low[work[-1][0]], low[node])
                if low[node] == index[node]:
                    comp = []
                    while True:
                        member = stack.pop()
                        on_stack.discard(member)
                        comp.append(member)
                        if member == node:
                            break
                    if len(comp) > 1:
                        out.append(sorted(comp))
    return out


def _a_cycle(graph: dict[str, set[str]], members: list[str]) -> list[str]:
    """One cycle through the first member of a component: the shortest path back to it."""
    start, inside = members[0], set(members)
    paths = {start: [start]}
    queue = [start]
    while queue:
        node = queue.pop(0)
        for nxt in sorted(graph[node] & inside):
            if nxt == start:
                return paths[node] + [start]
            if nxt not in paths:
                paths[nxt] = paths[node] + [nxt]
                queue.append(nxt)
    raise AssertionError(f"no cycle through {start}")


def _cycles(graph: dict[str, set[str]]) -> list[str]:
    return [" -> ".join(_a_cycle(graph, comp)) for comp in _components(graph)]


def test_the_graph_sees_imports_at_any_depth():
    graph = import_graph()
    assert len(graph) >= 60
    # module level, inside a function, through a package's __init__, and a from-import of a name
    assert "dynaclimb.analysis.variational" in graph["dynaclimb.analysis.limitcycle"]
    assert "dynaclimb.simulation.reference" in graph["dynaclimb.simulation"]  # inside _reference
    assert "dynaclimb.simulation.compiled" in graph["dynaclimb.simulation.handover"]
    assert "dynaclimb.cli.run" in graph["dynaclimb.cli"]
    assert "dynaclimb.params" in graph["dynaclimb.cli.options"]
    # a module's own packages are already running when it imports below them
    assert "dynaclimb.cli" not in graph["dynaclimb.cli.run"]


def test_a_cycle_is_found_and_printed():
    graph = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}
    assert _cycles(graph) == ["a -> b -> c -> a"]
    assert _cycles({"a": {"b"}, "b": set()}) == []


def test_no_import_cycles():
    cycles = _cycles(import_graph())
    assert not cycles, "import cycles:\n  " + "\n  ".join(cycles)


# -- matplotlib stays inside dynaclimb.plot ----------------------------------------------------

def _imports_with_depth(path: str, package: str) -> Iterator[tuple[str, bool]]:
    """(dotted name, inside a function) for every import statement of the module at ``path``."""
    with open(path, encoding="utf-8") as fh:
        tree = ast.parse(fh.read(), path)

    def visit(node: ast.AST, in_function: bool) -> Iterator[tuple[str, bool]]:
        for dotted in _named(node, package):
            yield dotted, in_function
        for child in ast.iter_child_nodes(node):
            nested = in_function or isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda))
            yield from visit(child, nested)

    yield from visit(tree, False)


def _is(dotted: str, package: str) -> bool:
    return dotted == package or dotted.startswith(package + ".")


def _front_end(name: str) -> bool:
    return _is(name, "dynaclimb.cli") or name == "dynaclimb.control.gym_env"


def test_only_the_plot_package_imports_matplotlib():
    """Outside dynaclimb.plot nothing imports matplotlib; only the front ends -- the CLI and
    the Gymnasium environment -- import dynaclimb.plot, and only inside a function (so the
    commands that draw nothing, and an environment that renders nothing, never load it)."""
    wrong = []
    checked = 0
    for name, (path, is_package) in _modules().items():
        if _is(name, "dynaclimb.plot"):
            continue
        checked += 1
        package = name if is_package else name.rpartition(".")[0]
        for dotted, in_function in _imports_with_depth(path, package):
            if _is(dotted, "matplotlib"):
                wrong.append(f"{name} imports {dotted}")
            elif _is(dotted, "dynaclimb.plot") and not (_front_end(name) and in_function):
                wrong.append(f"{name} imports {dotted}" + (" at module level" if not in_function else ""))
    assert checked >= 50
    assert not wrong, "matplotlib outside dynaclimb.plot:\n  " + "\n  ".join(wrong)


def test_the_depth_of_an_import_is_seen(tmp_path):
    source = tmp_path / "m.py"
    source.write_text("import matplotlib\n\ndef f():\n    from dynaclimb.plot import climb\n"
                      "    g = lambda: __import__('x')\n\nclass C:\n    def m(self):\n"
                      "        from . import sibling\n")
    assert list(_imports_with_depth(str(source), "dynaclimb.cli")) == [
        ("matplotlib", False), ("dynaclimb.plot.climb", True), ("dynaclimb.cli.sibling", True)]


def test_the_commands_that_draw_nothing_never_load_matplotlib():
    import subprocess
    import sys

    code = ("import sys\nfrom typer.testing import CliRunner\nfrom dynaclimb.cli.app import app\n"
            "for args in (['analytic', '--json'], ['params', '--list'], ['simulate', '--leaps', '2']):\n"
            "    result = CliRunner().invoke(app, args)\n"
            "    assert result.exit_code == 0, result.output\n"
            "print('matplotlib' in sys.modules)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["False"]


# -- the top-level names -----------------------------------------------------------------------

def test_import_dynaclimb_loads_no_engine_and_no_plotting():
    """``import dynaclimb`` loads neither numba, scipy nor matplotlib; its names load on first
    use, and every name of ``__all__`` (and ``dir``) is there and is the module's own."""
    import subprocess
    import sys

    code = ("import sys, dynaclimb\n"
            "heavy = [m for m in ('numba', 'scipy', 'matplotlib', 'xarray') if m in sys.modules]\n"
            "print(heavy)\n"
            "missing = [n for n in dynaclimb.__all__ if not hasattr(dynaclimb, n)]\n"
            "print(missing, set(dynaclimb.__all__) <= set(dir(dynaclimb)))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split("\n")[:2] == ["[]", "[] True"], out.stdout


def test_the_top_level_names_are_the_modules_own():
    from dynaclimb.analysis import limitcycle, metrics
    from dynaclimb.model import analytic
    from dynaclimb.simulation import simulate
    from dynaclimb.trajectory import Status, Trajectory

    assert dynaclimb.simulate is simulate and dynaclimb.Trajectory is Trajectory
    assert dynaclimb.Status is Status and dynaclimb.summarize is metrics.summarize
    assert dynaclimb.limit_cycle is limitcycle.limit_cycle
    assert dynaclimb.closed_form is analytic.closed_form
    for name in ("simulate", "preset", "ClimberParams", "ParameterError", "Trajectory", "Status",
                 "limit_cycle", "closed_form", "summarize"):
        assert name in dynaclimb.__all__
    assert not hasattr(dynaclimb, "no_such_name")  # an unknown name is an AttributeError

"""Every public name of the package explains itself (names from the paper, units in the text)."""

import ast
import importlib
import inspect
import pkgutil

import dynaclimb


def _modules():
    for info in pkgutil.walk_packages(dynaclimb.__path__, "dynaclimb."):
        if not info.name.endswith("__main__"):
            yield importlib.import_module(info.name)


def test_every_module_and_public_name_has_a_docstring():
    missing = []
    for mod in _modules():
        if not (mod.__doc__ or "").strip():
            missing.append(mod.__name__)
        for name in getattr(mod, "__all__", []):
            obj = getattr(mod, name)
            if (inspect.isfunction(obj) or inspect.isclass(obj)) and not (obj.__doc__ or "").strip():
                missing.append(f"{mod.__name__}.{name}")
    assert not missing, f"public names without a docstring: {missing}"


def _imports(source: str) -> list[str]:
    """Every module an import statement names (at any depth of the module's code)."""
    out = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            out += [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module:
            out.append(node.module)
            out += [f"{node.module}.{a.name}" for a in node.names]
    return out


def test_physics_never_imports_plotting_or_cli():
    """One direction of dependencies: physics, simulation and analysis stay headless."""
    headless = ("dynaclimb.params", "dynaclimb.trajectory", "dynaclimb.model.", "dynaclimb.simulation.",
                "dynaclimb.analysis.")
    checked = 0
    for mod in _modules():
        if not mod.__name__.startswith(headless) and mod.__name__ not in ("dynaclimb.params",
                                                                          "dynaclimb.trajectory"):
            continue
        checked += 1
        for imported in _imports(inspect.getsource(mod)):
            for banned in ("matplotlib", "dynaclimb.plot", "dynaclimb.cli", "typer"):
                assert not (imported == banned or imported.startswith(banned + ".")), \
                    f"{mod.__name__} must not import {imported}"
    assert checked >= 20

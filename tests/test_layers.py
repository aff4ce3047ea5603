"""Dependencies point one way: core <- cad, report <- api <- gui.

Every import of every module of the package is checked, including imports
inside functions (found with ``ast``, so nothing is executed).  A module
may import from its own layer and the layers below it, never above.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "fixturing"

#: Layer of each part of the package (longest dotted prefix wins).
LAYERS = {
    "fixturing.core": 0,
    "fixturing.dependencies": 0,  # standard library only: InitGui and tools/install.py use it
    "fixturing.interrupts": 0,  # standard library only: cad and the CLI hold back Ctrl-C with it
    "fixturing.cad": 1,
    "fixturing.report": 1,
    "fixturing.api": 2,
    "fixturing.actions": 2,
    "fixturing.cli": 2,
    "fixturing.closure_run": 2,
    "fixturing.layouts_run": 2,
    "fixturing.alternatives": 2,
    "fixturing.batch": 2,
    "fixturing.outputs": 2,
    "fixturing.layouts_run": 2,
    "fixturing.closure_run": 2,
    "fixturing.__main__": 2,
    "fixturing.tests_freecad": 2,
    "fixturing.gui": 3,
}
#: The package itself holds only its version; everything may read it.
PACKAGE_NAMES = {"fixturing", "fixturing.__version__"}
#: Compatibility modules kept at old paths that re-export a module of a
#: higher layer (nothing in the package imports them).
SHIMS: dict[str, str] = {"fixturing.core.jsonout": "fixturing.report.jsonout"}
#: Outside modules a layer must never import, at any depth.
FORBIDDEN_OUTSIDE = {
    0: {"FreeCAD", "FreeCADGui", "Part", "Import", "Mesh", "PySide", "PySide2", "PySide6", "pivy"},
    1: {"FreeCADGui", "PySide", "PySide2", "PySide6", "pivy"},
    2: {"FreeCADGui", "PySide", "PySide2", "PySide6", "pivy"},
}


def module_name(path: Path) -> str:
    rel = path.relative_to(ROOT).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def layer_of(name: str) -> int | None:
    """Layer of a module of the package, None for a module outside it."""
    if name in PACKAGE_NAMES:
        return 0
    if name != "fixturing" and not name.startswith("fixturing."):
        return None
    best = None
    for prefix, layer in LAYERS.items():
        if (name == prefix or name.startswith(prefix + ".")) and (best is None or len(prefix) > len(best[0])):
            best = (prefix, layer)
    if best is None:
        raise AssertionError(f"{name} is in no layer: add it to LAYERS in {Path(__file__).name}")
    return best[1]


def imports_of(source: str, module: str, is_package: bool) -> list[tuple[int, str]]:
    """Every module named by an import statement anywhere in ``source``.

    ``from X import a`` gives ``X.a`` (``a`` may be a submodule), so that
    ``from fixturing import gui`` is seen as an import of ``fixturing.gui``.
    """
    out: list[tuple[int, str]] = []
    package = module if is_package else module.rpartition(".")[0]
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            out.extend((node.lineno, a.name) for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - (node.level - 1)]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            for a in node.names:
                out.append((node.lineno, target if a.name == "*" else f"{target}.{a.name}"))
    return out


def upward_imports(source: str, module: str, is_package: bool = False) -> list[str]:
    """Imports of ``module`` that go to a higher layer or a forbidden outside module."""
    own = layer_of(module)
    bad = []
    for line, target in imports_of(source, module, is_package):
        layer = layer_of(target)
        if layer is None:
            top = target.split(".")[0]
            if top in FORBIDDEN_OUTSIDE.get(own, set()):
                bad.append(f"{module}:{line} imports {target}")
            continue
        if layer > own and SHIMS.get(module) != _module_of(target):
            bad.append(f"{module}:{line} imports {target} (layer {layer} > {own})")
    return bad


def _module_of(target: str) -> str:
    """``target`` or its parent when ``target`` names an object in a module."""
    path = ROOT / Path(*target.split("."))
    return target if path.with_suffix(".py").exists() or path.is_dir() else target.rpartition(".")[0]


def package_modules() -> list[Path]:
    return sorted(p for p in PACKAGE.rglob("*.py") if "__pycache__" not in p.parts)


@pytest.mark.parametrize("path", package_modules(), ids=lambda p: str(p.relative_to(ROOT)))
def test_no_upward_import(path):
    name = module_name(path)
    assert upward_imports(path.read_text(encoding="utf-8"), name, path.name == "__init__.py") == []


def test_every_module_is_in_a_layer():
    for path in package_modules():
        assert layer_of(module_name(path)) is not None


def test_nothing_imports_a_shim():
    for path in package_modules():
        name = module_name(path)
        for _, target in imports_of(path.read_text(encoding="utf-8"), name, path.name == "__init__.py"):
            assert _module_of(target) not in SHIMS or name in SHIMS, f"{name} imports the shim {target}"


def test_root_scripts_import_only_the_gui_side_they_need():
    # InitGui.py runs inside FreeCAD's GUI; Init.py in every FreeCAD run.
    init = (ROOT / "Init.py").read_text(encoding="utf-8")
    assert not [t for _, t in imports_of(init, "Init", False) if t.split(".")[0] in FORBIDDEN_OUTSIDE[1]]


# --------------------------------------------------------------------------- the checker itself


def test_checker_finds_an_upward_import_inside_a_function():
    source = "def f():\n    from ..gui import viewproviders\n    return viewproviders\n"
    assert upward_imports(source, "fixturing.cad.results") == [
        "fixturing.cad.results:2 imports fixturing.gui.viewproviders (layer 3 > 1)"]


def test_checker_resolves_absolute_and_package_relative_imports():
    assert upward_imports("import fixturing.api\n", "fixturing.core.model")
    assert upward_imports("from .. import api\n", "fixturing.core", is_package=True)
    assert upward_imports("from .. import __version__\n", "fixturing.report.html") == []
    assert upward_imports("from ..core import model\n", "fixturing.gui.actions") == []


def test_checker_refuses_freecad_in_core():
    assert upward_imports("def f():\n    import FreeCAD\n", "fixturing.core.lp")
    assert upward_imports("import FreeCADGui\n", "fixturing.cad.results")
    assert upward_imports("import FreeCAD\n", "fixturing.cad.results") == []


def test_verification_shares_no_code_with_the_fixel_lp():
    """The check of a fixture must not reuse the formulation that found it."""
    path = PACKAGE / "core" / "verification.py"
    targets = {_module_of(t) for _, t in imports_of(path.read_text(encoding="utf-8"),
                                                      "fixturing.core.verification", False)}
    assert not targets & {"fixturing.core.fixel_lp", "fixturing.core.synthesis"}, targets
    assert "fixturing.core.fixels" in targets  # data classes only


def test_architecture_map_names_every_module():
    """ARCHITECTURE.md stays true: every module below the GUI is in its map."""
    text = (ROOT / "ARCHITECTURE.md").read_text(encoding="utf-8")
    missing = []
    for sub in ("core", "cad", "report"):
        for path in sorted((PACKAGE / sub).glob("*.py")):
            if path.name != "__init__.py" and f"{sub}/{path.name}" not in text:
                missing.append(f"{sub}/{path.name}")
    for name in ("api.py", "actions.py", "cli.py"):
        if f"fixturing/{name}" not in text:
            missing.append(name)
    assert not missing, f"add to ARCHITECTURE.md: {missing}"

"""The house rules of the package, read from its source (ast): what import-linter cannot say.

* no module over 400 lines, at most ten modules directly in ``rrrr_pin/``;
* no private name (leading underscore) imported from another module of the package;
* no module imports the facade (``__init__``) of its own subpackage, and only facades re-export;
* no default link lengths below the facade: ``PAPER_LINKS`` is never a parameter default.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parent.parent / "rrrr_pin"
MODULES = sorted(PACKAGE.rglob("*.py"))


def _name(path: Path) -> str:
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _absolute(path: Path, node: ast.ImportFrom) -> str:
    """The absolute module an ImportFrom names (resolving leading dots against ``path``)."""
    if node.level == 0:
        return node.module or ""
    package = _name(path).split(".")
    if path.name != "__init__.py":
        package = package[:-1]
    base = package[: len(package) - (node.level - 1)]
    return ".".join(base + ([node.module] if node.module else []))


def _imports(path: Path):
    tree = ast.parse(path.read_text(encoding="utf-8"))
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            yield node, _absolute(path, node)


def test_modules_are_small_and_the_root_is_short():
    long = {str(p.relative_to(PACKAGE)): n for p in MODULES if (n := len(p.read_text().splitlines())) > 400}
    assert not long, f"modules over 400 lines: {long}"
    root = [p.name for p in PACKAGE.glob("*.py")]
    assert len(root) <= 10, root


@pytest.mark.parametrize("path", MODULES, ids=lambda p: str(p.relative_to(PACKAGE)))
def test_no_private_name_crosses_a_module(path):
    for node, module in _imports(path):
        if not module.startswith("rrrr_pin"):
            continue
        private = [a.name for a in node.names if a.name.startswith("_") and not a.name.startswith("__")]
        assert not private, f"{path.name} imports private {private} from {module}"


@pytest.mark.parametrize("path", [p for p in MODULES if p.name != "__init__.py"],
                         ids=lambda p: str(p.relative_to(PACKAGE)))
def test_no_module_imports_its_own_facade(path):
    own = _name(path).rsplit(".", 1)[0]
    for node, module in _imports(path):
        targets = [module] if node.module else [f"{module}.{a.name}" for a in node.names]
        for target in targets:
            # importing a sibling module (``from . import x``) names own.x, which is fine; the facade is own itself
            assert not (module == own and node.module is not None and node.level > 0 and target == own), (
                f"{path.name} imports its own facade {own}")
        if node.level == 1 and node.module is None:
            for alias in node.names:
                sibling = PACKAGE.parent / Path(*f"{own}.{alias.name}".split("."))
                assert sibling.with_suffix(".py").exists() or sibling.is_dir(), (
                    f"{path.name}: `from . import {alias.name}` reads a name of its own facade")


def test_only_facades_re_export():
    """Implementation modules define what they list in __all__ (no re-export of another module's names)."""
    for path in MODULES:
        if path.name == "__init__.py":
            continue
        tree = ast.parse(path.read_text(encoding="utf-8"))
        exported = next((ast.literal_eval(n.value) for n in tree.body if isinstance(n, ast.Assign)
                         and any(isinstance(t, ast.Name) and t.id == "__all__" for t in n.targets)), [])
        imported = {a.asname or a.name for n in tree.body if isinstance(n, ast.ImportFrom) for a in n.names}
        assert not set(exported) & imported, f"{path.relative_to(PACKAGE)} re-exports {set(exported) & imported}"


def test_no_paper_links_defaults_below_the_facade():
    for path in MODULES:
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                defaults = node.args.defaults + [d for d in node.args.kw_defaults if d is not None]
                names = [d.id for d in defaults if isinstance(d, ast.Name)]
                assert "PAPER_LINKS" not in names, f"{path.relative_to(PACKAGE)}:{node.lineno} {node.name}"

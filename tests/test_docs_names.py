"""Every ``rrrr_pin.`` dotted name that README.md and docs/*.md mention exists: a module, or an attribute of one.

Also the names a ``from rrrr_pin... import a, b`` line in them imports. Modules move (subpackages, splits);
the docs must move with them.
"""

from __future__ import annotations

import importlib
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
DOTTED = re.compile(r"(?<![\w./-])rrrr_pin(?:\.[A-Za-z_]\w*)+")
FROM_IMPORT = re.compile(r"^[ \t]*from[ \t]+(rrrr_pin(?:\.\w+)*)[ \t]+import[ \t]+(\([^)]*\)|[\w ,]+)", re.MULTILINE)


def mentioned() -> dict[str, str]:
    """Dotted name -> the first doc that mentions it."""
    names: dict[str, str] = {}
    for doc in DOCS:
        text = doc.read_text(encoding="utf-8")
        found = DOTTED.findall(text)
        for module, imported in FROM_IMPORT.findall(text):
            found += [f"{module}.{name.strip()}" for name in imported.strip("()").split(",") if name.strip()]
        for name in found:
            names.setdefault(name, doc.name)
    return names


def resolve(name: str):
    """The module or attribute ``name`` names; ImportError or AttributeError when there is none."""
    parts = name.split(".")
    for cut in range(len(parts), 0, -1):
        module_name = ".".join(parts[:cut])
        try:
            obj = importlib.import_module(module_name)
        except ModuleNotFoundError as exc:
            if exc.name is not None and not module_name.startswith(exc.name) and exc.name != module_name:
                raise  # the module exists but one of its own imports is missing
            continue
        for attribute in parts[cut:]:
            obj = getattr(obj, attribute)
        return obj
    raise ImportError(name)


def test_the_docs_mention_names_at_all():
    names = mentioned()
    assert len(names) >= 20 and "rrrr_pin.RrrrPinError" in names  # README/ERRORS: from rrrr_pin import RrrrPinError


@pytest.mark.parametrize("name, doc", sorted(mentioned().items()))
def test_every_name_the_docs_mention_exists(name, doc):
    try:
        resolve(name)
    except (ImportError, AttributeError) as exc:
        pytest.fail(f"{doc} names {name}, which does not exist ({type(exc).__name__}: {exc})")


def test_a_missing_name_is_caught():
    with pytest.raises((ImportError, AttributeError)):
        resolve("rrrr_pin.geometric.paper_geometric")
    with pytest.raises(AttributeError):
        resolve("rrrr_pin.cli.common.NO_SUCH_NAME")
    assert resolve("rrrr_pin.paper.geometric.paper_geometric") is not None


def _quick_figures(text: str) -> set[str]:
    """How long the docs say ``bench --quick`` takes: 'under a minute', 'a few minutes', '40 s' ..."""
    flat = " ".join(text.split())
    found = set()
    for match in re.finditer(r"bench --quick`?[^.;]*?(under a minute|a few minutes|about \d+ s|\d+ s|\d+ minutes?)",
                             flat):
        found.add(match.group(1))
    return found


def test_readme_and_performance_give_one_figure_for_bench_quick():
    readme = _quick_figures((ROOT / "README.md").read_text(encoding="utf-8"))
    performance = _quick_figures((ROOT / "docs/PERFORMANCE.md").read_text(encoding="utf-8"))
    assert performance, "PERFORMANCE.md states how long bench --quick takes"
    assert readme == performance, (readme, performance)


def test_paths_md_says_which_runs_break_as_the_cli_finds(capsys):
    import json

    from rrrr_pin.cli import main

    text = " ".join((ROOT / "docs/PATHS.md").read_text(encoding="utf-8").split())
    assert "No break on any of them" not in text
    assert "one `cross-check` break at 1,200 (point 121" in text
    assert main(["path", "line", "1.5", "-1", "2.5", "-1.8", "0.5", "1.5", "--steps", "1200",
                 "--pitch-policy", "min-motion", "--json"]) == 1  # a break: not fully solved
    breaks = json.loads(capsys.readouterr().out)["breaks"]
    assert [(b["kind"], b["index"]) for b in breaks] == [("cross-check", 121)]

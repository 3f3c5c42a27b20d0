"""Every path and module the README and the pages in docs/ name exists.

A page names a file (`passive_haptic/sim/core.py`, `benchmarks/bench.txt`, a link
`[x](findings/beyond.md)`) or a module (`passive_haptic.analysis.criteria`,
`passive_haptic.sim.core.Core`); this test resolves each one, so a rename that leaves a page
behind fails here. Placeholders (`NAME`, `brakeN`, `*`, `{a,b}`, `<...>`) are not names.
"""

import importlib
import pathlib
import re

import pytest

from tests.conftest import ROOT

PAGES = sorted([ROOT / "README.md", *(ROOT / "docs").rglob("*.md")])
TOP = (
    "passive_haptic",
    "passive_haptic_lab",
    "benchmarks",
    "tests",
    "docs",
    "models",
    "scenarios",
    "examples",
)
PATH = re.compile(r"(?<![\w./-])((?:%s)/[\w./-]*\w)" % "|".join(TOP))
MODULE = re.compile(r"(?<![\w./-])((?:passive_haptic|passive_haptic_lab)(?:\.\w+)+)")
LINK = re.compile(r"\]\(([^)\s#]+)(?:#[^)]*)?\)")
# Entry-point groups are spelled like modules but are names in package metadata.
ENTRY_POINT_GROUPS = {"passive_haptic.commands", "passive_haptic.controllers"}
PLACEHOLDER = re.compile(r"[A-Z]{2,}|brakeN|\*|\{|<|\.\.\.|…|\bN\b")


def _names(page: pathlib.Path):
    text = page.read_text(encoding="utf-8")
    for span in re.findall(r"`([^`\n]+)`", text) + re.findall(r"^    .*$", text, re.M):
        for match in PATH.finditer(span):
            if span[match.end() : match.end() + 1] not in ("{", "*", "<"):  # a pattern, not a name
                yield "path", match.group(1)
        for module in MODULE.findall(span):
            yield "module", module
    for link in LINK.findall(text):
        if not re.match(r"[a-z]+:", link):
            yield "link", link


def _module_exists(dotted: str) -> bool:
    parts = dotted.split(".")
    for cut in range(len(parts), 0, -1):
        try:
            obj = importlib.import_module(".".join(parts[:cut]))
        except ImportError:
            continue
        try:
            for attr in parts[cut:]:
                obj = getattr(obj, attr)
        except AttributeError:
            return False
        return True
    return False


@pytest.mark.parametrize("page", PAGES, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_name_on_the_page_exists(page):
    missing = []
    for kind, name in _names(page):
        if PLACEHOLDER.search(name):
            continue
        if kind == "module":
            ok = name in ENTRY_POINT_GROUPS or _module_exists(name)
        elif kind == "link":
            ok = (page.parent / name).exists()
        else:
            name = re.split(r"::|:(?=[A-Za-z_])", name)[0].rstrip(".")
            ok = (ROOT / name).exists() or name.endswith(".rrd") or name.startswith("docs/reproduction/")
        if not ok:
            missing.append(f"{kind} {name}")
    assert not missing, f"{page.relative_to(ROOT)} names what does not exist: {sorted(set(missing))}"


def test_the_resolver_catches_a_stale_name(tmp_path):
    page = tmp_path / "p.md"
    page.write_text("`passive_haptic/schema.py`, `passive_haptic.sim.core.NoSuch`, [x](nowhere.md)\n")
    names = list(_names(page))
    assert ("path", "passive_haptic/schema.py") in names and not (ROOT / "passive_haptic/schema.py").exists()
    assert not _module_exists("passive_haptic.sim.core.NoSuch")
    assert _module_exists("passive_haptic.sim.core.Core")

"""Imports go one way (issue 17 item 5): no import cycles between the package's modules and
no import from a lower layer to a higher one, with every import counted, function-level and
`if TYPE_CHECKING:` ones included (walked with `ast`, nothing imported).

The layers, lowest first (a module may import its own layer and any lower one; a module's
layer is that of the longest prefix listed):

 0. the leaf modules: `errors`, `resources`, `version`, `analysis.metric_registry` (the
    metric table the schema reads; it imports nothing of the package)
 1. `scenario.schema`, `scenario.keys`, `scenario.json_schema`: the keys of a scenario file
 2. `environments`: walls, hands, operators (geometry and scripts, validated against below)
 3. `scenario`: validation (`scenario.loader`): no model compiled, no controller imported
 4. `device`: MJCF model, kinematics (the arm's in `device.arm_2r`), sensors, brakes
 5. `control`: the FME (`control.force_approximation`) and the controllers
 6. `analysis`: masks, metrics and criteria over a recording (a run computes them: below sim)
 7. `sim`: resolution (`sim.resolution`), setup, the tick, the run, `Simulation`
 8. `output`: files, provenance, traces, figures
 9. `passive_haptic` (`__init__`): the public facade
10. `suite_env`: the dm_env / gymnasium task suite
11. `studies`: leaderboard, sweeps, the reproduction report (may import all of the above;
    only the commands below import it, allow-listed)
12. `cli`, `__main__`: the command line

Nothing outside `studies` imports `studies` (it leaves the testbed), and `import passive_haptic`
loads no `studies` module. The known exceptions are allow-listed (`ALLOWED_UPWARD`,
`ALLOWED_STUDIES_IMPORTS`), each with the planned move that removes it.
"""

import ast
import pathlib
import subprocess
import sys

import passive_haptic

PACKAGE_DIR = pathlib.Path(passive_haptic.__file__).parent
LAYERS = (
    ("errors", "resources", "version", "analysis.metric_registry"),
    ("scenario.schema", "scenario.keys", "scenario.json_schema"),
    ("environments",),
    ("scenario",),
    ("device",),
    ("control",),
    ("analysis",),
    ("sim",),
    ("output",),
    ("",),  # passive_haptic/__init__.py, the public facade
    ("suite_env",),
    ("studies",),
    ("cli", "__main__"),
)
# Known upward edges, each removed by a planned move (not by changing these modules here).
ALLOWED_UPWARD = {
    # TODO(lead: environments/ -> world/, suite_env/ -> environments/): SPEC §8's
    # `passive_haptic.environments.load(task)` is then the suite environments' own package.
    ("passive_haptic.environments", "passive_haptic.suite_env"),
}
# `studies` leaves the testbed: nothing outside it imports it, but for these commands.
ALLOWED_STUDIES_IMPORTS = {
    # TODO(lead: studies/{leaderboard,board_markdown,leaderboard_figure,sweep}.py -> suite/):
    # the `suite` and `sweep` commands then import the suite layer.
    ("passive_haptic.cli.suite", "passive_haptic.studies.leaderboard"),
    ("passive_haptic.cli.suite", "passive_haptic.studies.leaderboard_figure"),
    ("passive_haptic.cli.suite", "passive_haptic.studies.sweep"),
    ("passive_haptic.cli.sweep", "passive_haptic.studies.sweep"),
    # TODO(lead: studies/reproduction -> passive_haptic_lab/): `reproduce` goes with it.
    ("passive_haptic.cli.reproduce", "passive_haptic.studies.reproduction.build"),
}


def _module_name(path: pathlib.Path) -> str:
    parts = list(path.relative_to(PACKAGE_DIR.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _modules() -> dict[str, pathlib.Path]:
    return {_module_name(p): p for p in PACKAGE_DIR.rglob("*.py")}


def _imports(name: str, path: pathlib.Path, modules) -> set[str]:
    """The package modules `name` imports anywhere in its source: `import a.b` → a.b;
    `from a import b` → a.b if that is a module, else a (b is a name in a's namespace)."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                module = ".".join(base + ([node.module] if node.module else []))
            else:
                module = node.module or ""
            targets = [
                f"{module}.{a.name}" if f"{module}.{a.name}" in modules else module for a in node.names
            ]
        else:
            continue
        for target in targets:
            if target != "passive_haptic" and not target.startswith("passive_haptic."):
                continue
            while target not in modules and "." in target:
                target = target.rpartition(".")[0]
            if target in modules and target != name:
                found.add(target)
    return found


def _graph():
    modules = _modules()
    return {name: _imports(name, path, modules) for name, path in modules.items()}


def _layer(module: str) -> int:
    inner = module.partition(".")[2]  # the path below passive_haptic ("" for the facade)
    best, rank = -1, None
    for i, prefixes in enumerate(LAYERS):
        for prefix in prefixes:
            hit = inner == prefix or (prefix and inner.startswith(prefix + "."))
            if hit and len(prefix) > best:
                best, rank = len(prefix), i
    assert rank is not None, f"{module}: not in any layer of tests/test_import_layers.py (add it)"
    return rank


def _cycles(graph) -> list[list[str]]:
    """Strongly connected components of more than one module (Tarjan), and self-loops."""
    index, low, stack, on, out = {}, {}, [], set(), []
    counter = [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in graph[v]:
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
                out.append(sorted(comp))

    sys.setrecursionlimit(max(10000, sys.getrecursionlimit()))
    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def test_the_import_walk_sees_function_level_imports():
    """The walk itself: a function-level import counts (the circles were hidden by them)."""
    graph = _graph()
    assert "passive_haptic.sim.runner" in graph["passive_haptic"]
    assert len(graph) > 100
    source = "def f():\n    from passive_haptic.control import force_approximation\n"
    tree_path = PACKAGE_DIR / "sim" / "core.py"
    modules = _modules()
    probe = tree_path.with_name("_probe_not_a_module.py")
    try:
        probe.write_text(source)
        assert _imports("passive_haptic.sim._probe_not_a_module", probe, modules) == {
            "passive_haptic.control.force_approximation"
        }
    finally:
        probe.unlink()


def test_no_import_cycles():
    cycles = _cycles(_graph())
    assert not cycles, "import cycles: " + "; ".join(" ↔ ".join(c) for c in cycles)


def test_every_module_sits_in_a_layer():
    for name in _modules():
        _layer(name)


def test_no_upward_imports():
    bad = []
    for name, targets in sorted(_graph().items()):
        for target in sorted(targets):
            if _layer(target) > _layer(name) and (name, target) not in ALLOWED_UPWARD:
                bad.append(f"{name} → {target}")
    assert not bad, "upward imports (layers in tests/test_import_layers.py):\n" + "\n".join(bad)


def test_only_studies_import_studies():
    """`studies` sits above every layer but the command line for its own imports, and nothing
    outside it, the command line included, imports it (it leaves the testbed)."""
    bad = [
        f"{name} → {target}"
        for name, targets in sorted(_graph().items())
        for target in sorted(targets)
        if target.startswith("passive_haptic.studies")
        and not name.startswith("passive_haptic.studies")
        and (name, target) not in ALLOWED_STUDIES_IMPORTS
    ]
    assert not bad, "imports of studies:\n" + "\n".join(bad)


def test_allow_list_holds_only_edges_that_exist():
    """A move that removes an allow-listed edge must remove it here too."""
    graph = _graph()
    stale = [
        edge for edge in ALLOWED_UPWARD | ALLOWED_STUDIES_IMPORTS if edge[1] not in graph.get(edge[0], ())
    ]
    assert not stale, f"allow-listed edges that no longer exist: {stale}"


def _fresh_python(code: str) -> str:
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, cwd=PACKAGE_DIR.parent, check=False
    )
    assert out.returncode == 0, out.stderr
    return out.stdout


def test_importing_the_package_loads_no_studies_module():
    loaded = _fresh_python(
        "import sys, passive_haptic\n"
        "print('\\n'.join(m for m in sys.modules if m.startswith('passive_haptic.studies')))"
    )
    assert loaded.strip() == "", f"`import passive_haptic` loads {loaded.split()}"


def _transitive(graph, start: str) -> set[str]:
    seen, todo = set(), [start]
    while todo:
        for target in graph[todo.pop()]:
            if target not in seen:
                seen.add(target)
                todo.append(target)
    return seen


def test_scenario_validation_imports_no_controller_and_no_model_compiler():
    """The loader (and all it imports) needs neither the controllers nor the device model:
    controller kinds resolve, and models compile, at setup (`passive_haptic.sim.setup`)."""
    reached = _transitive(_graph(), "passive_haptic.scenario.loader")
    bad = sorted(
        m
        for m in reached
        if m.startswith(("passive_haptic.control", "passive_haptic.device", "passive_haptic.sim"))
    )
    assert not bad, f"scenario validation imports {bad}"

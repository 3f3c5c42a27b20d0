"""Imports go one way (issue 17 item 5): no import cycles between the package's modules and
no import from a lower layer to a higher one, every runtime import counted, function-level ones
included (walked with `ast`, nothing imported). Imports under `if TYPE_CHECKING:` are
annotations only (mypy checks them) and are left out.

The layers, lowest first (a module may import its own layer and any lower one; a module's
layer is that of the longest prefix listed):

 0. the leaf modules: `errors`, `resources`, `version`, `analysis.metric_registry` (the
    metric table the schema reads; it imports nothing of the package)
 1. `config.schema`, `config.keys`, `config.sections`, `config.json_schema`: the keys
 2. `world`: walls, hands, operators (geometry and scripts, validated against below)
 3. `config`: validation (`config.loader`): no model compiled, no controller imported
 4. `device`: MJCF model, kinematics (the arm's in `device.arm_2r`), sensors, brakes
 5. `control`: the FME (`control.force_approximation`) and the controllers
 6. `sim.recording`: the signal table a run fills and the metrics read
 7. `analysis`: masks, metrics and criteria over a recording (a run computes them: below sim)
 8. `sim`: resolution (`sim.resolution`), setup, the tick, the run, `Simulation`
 9. `output`: files, provenance, progress, traces, figures
10. `suite`: sweeps, the leaderboard, the renderable-stiffness map
11. `passive_haptic` (`__init__`): the public facade
12. `environments`: the dm_env / Gymnasium task suite
13. `cli`, `__main__`: the command line

`passive_haptic_lab` (the reproduction report, studies, experiments) sits above all of it and
nothing in `passive_haptic` imports it: `import passive_haptic` and every command module load
no lab module (its `reproduce` command comes in through an entry point).
"""

import ast
import pathlib
import subprocess
import sys

import passive_haptic

PACKAGE_DIR = pathlib.Path(passive_haptic.__file__).parent
LAYERS = (
    ("errors", "resources", "version", "analysis.metric_registry"),
    ("config.schema", "config.keys", "config.sections", "config.json_schema"),
    ("world",),
    ("config",),
    ("device",),
    ("control",),
    ("sim.recording",),
    ("analysis",),
    ("sim",),
    ("output",),
    ("suite",),
    ("",),  # passive_haptic/__init__.py, the public facade
    ("environments",),
    ("cli", "__main__"),
)
# Known upward edges, each with its reason (none today).
ALLOWED_UPWARD: set[tuple[str, str]] = set()


def _module_name(path: pathlib.Path) -> str:
    parts = list(path.relative_to(PACKAGE_DIR.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _modules() -> dict[str, pathlib.Path]:
    return {_module_name(p): p for p in PACKAGE_DIR.rglob("*.py")}


def _type_checking_only(node: ast.AST) -> bool:
    test = getattr(node, "test", None)
    return isinstance(node, ast.If) and (
        (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING")
        or (isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING")
    )


def _runtime_nodes(tree: ast.AST):
    """Every node but those inside `if TYPE_CHECKING:` blocks (their `else:` is runtime)."""
    todo = [tree]
    while todo:
        node = todo.pop()
        yield node
        if _type_checking_only(node):
            todo.extend(getattr(node, "orelse", []))
            continue
        todo.extend(ast.iter_child_nodes(node))


def _imports(name: str, path: pathlib.Path, modules) -> set[str]:
    """The package modules `name` imports anywhere in its source: `import a.b` → a.b;
    `from a import b` → a.b if that is a module, else a (b is a name in a's namespace)."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = set()
    for node in _runtime_nodes(ast.parse(path.read_text(), str(path))):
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


def test_the_import_walk_sees_function_level_imports(tmp_path):
    """The walk itself: a function-level import counts (the circles were hidden by them). The
    probe is written outside the package (a parallel test run must never see it there)."""
    graph = _graph()
    assert "passive_haptic.sim.runner" in graph["passive_haptic"]
    assert len(graph) > 100
    source = "def f():\n    from passive_haptic.control import force_approximation\n"
    modules = _modules()
    probe = tmp_path / "_probe_not_a_module.py"
    probe.write_text(source)
    assert _imports("passive_haptic.sim._probe_not_a_module", probe, modules) == {
        "passive_haptic.control.force_approximation"
    }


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


def test_nothing_in_the_testbed_imports_the_lab():
    lab = PACKAGE_DIR.parent / "passive_haptic_lab"
    assert lab.is_dir()
    bad = []
    for path in sorted(PACKAGE_DIR.rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            names = (
                [a.name for a in node.names]
                if isinstance(node, ast.Import)
                else [node.module or ""]
                if isinstance(node, ast.ImportFrom)
                else []
            )
            bad += [f"{path.name}: {n}" for n in names if n.split(".")[0] == "passive_haptic_lab"]
    assert not bad, bad


def test_allow_list_holds_only_edges_that_exist():
    """A move that removes an allow-listed edge must remove it here too."""
    graph = _graph()
    stale = [edge for edge in ALLOWED_UPWARD if edge[1] not in graph.get(edge[0], ())]
    assert not stale, f"allow-listed edges that no longer exist: {stale}"


def _fresh_python(code: str) -> str:
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, cwd=PACKAGE_DIR.parent, check=False
    )
    assert out.returncode == 0, out.stderr
    return out.stdout


def test_importing_the_package_and_its_commands_loads_no_lab_module():
    loaded = _fresh_python(
        "import sys, passive_haptic, passive_haptic.cli.app as app\n"
        "[__import__(f'passive_haptic.cli.{app.MODULES.get(c, c)}') for c in app.COMMANDS]\n"
        "print('\\n'.join(m for m in sys.modules if m.startswith('passive_haptic_lab')))"
    )
    assert loaded.strip() == "", f"`import passive_haptic` and its commands load {loaded.split()}"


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
    reached = _transitive(_graph(), "passive_haptic.config.loader")
    bad = sorted(
        m
        for m in reached
        if m.startswith(("passive_haptic.control", "passive_haptic.device", "passive_haptic.sim"))
    )
    assert not bad, f"scenario validation imports {bad}"


def test_the_walk_leaves_out_annotation_only_imports_and_catches_an_upward_one(tmp_path):
    modules = _modules()
    probe = tmp_path / "_probe_not_a_module.py"
    probe.write_text(
        "from typing import TYPE_CHECKING\n"
        "if TYPE_CHECKING:\n    from passive_haptic.sim.simulation import RunResult\n"
        "else:\n    from passive_haptic.errors import ScenarioError\n"
        "def f():\n    from passive_haptic.cli import app\n"
    )
    found = _imports("passive_haptic.world._probe_not_a_module", probe, modules)
    assert found == {"passive_haptic.errors", "passive_haptic.cli.app"}
    assert _layer("passive_haptic.cli.app") > _layer("passive_haptic.world._probe_not_a_module")

"""The package as users install it: the wheel carries the models and scenarios, the package
list in pyproject.toml matches the tree, and imports run one way down the layers."""

from __future__ import annotations

import ast
import json
import os
import pathlib
import subprocess
import sys
import tomllib

import pytest

ROOT = pathlib.Path(__file__).resolve().parent.parent
PACKAGE = ROOT / "passive_haptic"

# Lower layers never import higher ones. Data flows scenario → device → runner → recording →
# analysis → trace / figures / report; walls and hands are geometry and scripts the loader
# validates against, so they sit below it.
LAYERS = (
    # The metric registry is a leaf (names, units, definitions) the schema reads.
    ("passive_haptic.errors", "passive_haptic.resources", "passive_haptic.analysis.metric_registry"),
    # The typed sections are the keys themselves (`scenario/sections.py`), below everything.
    ("passive_haptic.scenario.schema", "passive_haptic.scenario.keys", "passive_haptic.scenario.sections"),
    (
        "passive_haptic.environments.walls",
        "passive_haptic.environments.polygon_checks",
        "passive_haptic.environments.wall_base",
        "passive_haptic.environments.polygon",
    ),
    ("passive_haptic.environments",),
    ("passive_haptic.scenario",),
    ("passive_haptic.device",),
    ("passive_haptic.control",),
    ("passive_haptic.sim.recording",),
    ("passive_haptic.analysis",),
    ("passive_haptic.sim",),
    ("passive_haptic.suite_env",),
    ("passive_haptic.output",),
    ("passive_haptic.studies",),
    ("passive_haptic.cli", "passive_haptic.__init__", "passive_haptic.__main__"),
)
# Imports inside a function that go up on purpose, each with its reason.
ALLOWED_UPWARD = {
    # Validation resolves "the model's" [device] values by compiling the model (device layer).
    ("passive_haptic.scenario.loader", "passive_haptic.device.model"),
    # Validation accepts the [controller] keys registered controllers declare.
    ("passive_haptic.scenario.loader", "passive_haptic.control.controllers"),
    # A measuring helper that loads a shipped scenario for its own command-line entry.
    ("passive_haptic.analysis.indirect_mechanism", "passive_haptic.studies.reproduction.context"),
    # `environments.load(task)` (the dm_control.suite.load shape) builds the dm_env task, which
    # runs the control tick of the sim layer.
    ("passive_haptic.environments", "passive_haptic.suite_env"),
}


def _module_name(path: pathlib.Path) -> str:
    parts = path.relative_to(ROOT).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" and len(parts) > 2 else parts)


def _rank(module: str) -> int:
    best, rank = -1, None
    for i, prefixes in enumerate(LAYERS):
        for prefix in prefixes:
            if (module == prefix or module.startswith(prefix + ".")) and len(prefix) > best:
                best, rank = len(prefix), i
    assert rank is not None, f"{module} is in no layer of tests/test_packaging.py"
    return rank


def _type_only(tree: ast.AST) -> set[ast.AST]:
    """The nodes under `if TYPE_CHECKING:` (annotations only: nothing runs them)."""
    out: set[ast.AST] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and ast.unparse(node.test) in ("TYPE_CHECKING", "typing.TYPE_CHECKING"):
            for child in node.body:
                out.update(ast.walk(child))
    return out


def _imports(path: pathlib.Path):
    tree = ast.parse(path.read_text(encoding="utf-8"))
    type_only = _type_only(tree)
    for node in ast.walk(tree):
        if node in type_only:
            continue
        if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("passive_haptic"):
            names = [f"{node.module}.{a.name}" for a in node.names]
            yield node.module, names
        elif isinstance(node, ast.Import):
            for a in node.names:
                if a.name.startswith("passive_haptic"):
                    yield a.name, [a.name]


def _resolved(module: str, names: list[str]) -> list[str]:
    """`from passive_haptic.x import y`: y's module when y is a submodule, else x."""
    out = []
    for name in names:
        as_path = ROOT / pathlib.Path(*name.split("."))
        out.append(name if as_path.with_suffix(".py").is_file() or as_path.is_dir() else module)
    return out


@pytest.mark.slow
def test_imports_run_down_the_layers():
    upward = []
    for path in sorted(PACKAGE.rglob("*.py")):
        importer = _module_name(path)
        for module, names in _imports(path):
            for imported in _resolved(module, names):
                if imported == "passive_haptic" or imported.startswith(importer + "."):
                    continue
                if _rank(imported) > _rank(importer) and not any(
                    importer == a and (imported == b or imported.startswith(b + "."))
                    for a, b in ALLOWED_UPWARD
                ):
                    upward.append(f"{importer} imports {imported}")
    assert not upward, "imports up the layers:\n" + "\n".join(upward)


def test_the_layer_check_catches_an_upward_import(tmp_path):
    assert _rank("passive_haptic.sim.runner") > _rank("passive_haptic.device.model")
    mod = tmp_path / "m.py"
    mod.write_text(
        "from typing import TYPE_CHECKING\nimport passive_haptic.sim\n"
        "if TYPE_CHECKING:\n    from passive_haptic.scenario import Scenario\n"
    )
    assert [m for m, _ in _imports(mod)] == ["passive_haptic.sim"]  # the type-only one skipped
    assert _rank("passive_haptic.scenario.schema") < _rank("passive_haptic.scenario.loader")


def test_pyproject_lists_every_package():
    listed = set(tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"])
    tree = {".".join(p.parent.relative_to(ROOT).parts) for p in PACKAGE.rglob("__init__.py")}
    assert tree | {"passive_haptic.models", "passive_haptic.scenarios"} == listed


def test_no_module_is_over_600_lines():
    long = {
        str(p.relative_to(ROOT)): n
        for p in PACKAGE.rglob("*.py")
        if (n := len(p.read_text(encoding="utf-8").splitlines())) > 600
    }
    assert not long, long


MAX_FUNCTION_LINES = 120
# Functions allowed to be longer, each with its reason.
LONG_FUNCTIONS = {
    # The plain reference the fast tick is checked against bit for bit: one loop written out on
    # purpose, so that it shares no structure with sim/core.py's named steps.
    ("passive_haptic/sim/reference.py", "run_reference"),
}


def _long_functions(source: str, limit: int = MAX_FUNCTION_LINES) -> dict[str, int]:
    """{qualified name: lines} of the functions (methods, nested ones too) over `limit` lines,
    decorators included."""
    out: dict[str, int] = {}

    def visit(node, prefix: str) -> None:
        for child in ast.iter_child_nodes(node):
            if isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
                name = prefix + child.name
                if not isinstance(child, ast.ClassDef):
                    first = min([child.lineno] + [d.lineno for d in child.decorator_list])
                    if (n := child.end_lineno - first + 1) > limit:
                        out[name] = n
                visit(child, name + ".")
            else:
                visit(child, prefix)

    visit(ast.parse(source), "")
    return out


@pytest.mark.slow
def test_no_function_is_over_120_lines_but_the_plain_reference():
    long = {
        (str(p.relative_to(ROOT)), name): n
        for p in PACKAGE.rglob("*.py")
        for name, n in _long_functions(p.read_text(encoding="utf-8")).items()
    }
    assert {k: n for k, n in long.items() if k not in LONG_FUNCTIONS} == {}
    # The exception is still needed (else drop it), and names a function that exists.
    assert set(LONG_FUNCTIONS) <= set(long), set(LONG_FUNCTIONS) - set(long)


def test_the_function_length_check_counts_methods_nested_functions_and_decorators():
    def func(name: str, lines: int, indent: str = "", decorator: bool = False) -> str:
        """A function of `lines` lines in all (def, body and decorator)."""
        head = [f"{indent}@decorator"] if decorator else []
        head.append(f"{indent}def {name}():")
        return "\n".join(head + [f"{indent}    x = {i}" for i in range(lines - len(head))])

    source = "\n".join(
        [
            func("at_limit", 120),
            func("over", 121),
            func("decorated", 121, decorator=True),
            "class A:",
            func("method", 121, "    "),
            func("short_method", 120, "    "),
            "def outer():",
            func("inner", 121, "    "),
            "    y = 1",
        ]
    )
    assert _long_functions(source) == {
        "over": 121,
        "decorated": 121,
        "A.method": 121,
        "outer": 123,
        "outer.inner": 121,
    }


@pytest.mark.slow
def test_wheel_runs_a_shipped_scenario_by_name_from_an_empty_folder(tmp_path):
    """Build the wheel, install it into a fresh environment outside the checkout with the
    dependencies it declares (resolved by pip from the package index, or pip's cache after CI's
    own install), and run from an empty folder: the models and scenarios must come from the
    wheel, and the pins in pyproject.toml must give a working install."""
    wheels = tmp_path / "wheels"
    subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(wheels), str(ROOT)],
        check=True,
        capture_output=True,
    )
    wheel = next(wheels.glob("passive_haptic-*.whl"))
    import zipfile

    names = zipfile.ZipFile(wheel).namelist()
    assert "passive_haptic/py.typed" in names  # typed package (PEP 561)
    assert any(n.endswith(".dist-info/licenses/LICENSE") for n in names), names[-5:]
    env_dir = tmp_path / "env"
    subprocess.run([sys.executable, "-m", "venv", str(env_dir)], check=True)
    python = env_dir / "bin" / "python"
    installed = subprocess.run(
        [str(python), "-m", "pip", "install", "-q", "--disable-pip-version-check", str(wheel)],
        capture_output=True,
        text=True,
        timeout=900,
    )
    assert installed.returncode == 0, installed.stderr[-2000:]
    site = subprocess.run(
        [str(python), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
        check=True,
        capture_output=True,
        text=True,
    ).stdout.strip()
    empty = tmp_path / "empty"
    empty.mkdir()
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"} | {"MUJOCO_GL": "disabled"}

    def cli(*args):
        return subprocess.run(
            [str(python), "-m", "passive_haptic", *args],
            cwd=empty,
            env=env,
            capture_output=True,
            text=True,
            timeout=300,
        )

    where = subprocess.run(
        [str(python), "-c", "import passive_haptic; print(passive_haptic.__file__)"],
        cwd=empty,
        env=env,
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    assert where.startswith(site), where
    listing = cli("list")
    assert listing.returncode == 0, listing.stderr
    assert "plain_wall_50hz" in listing.stdout and "square_corners" in listing.stdout
    assert "five_bar/scene_pter" in listing.stdout
    run = cli("run", "plain_wall_50hz", "--controller", "direct", "--json", "m.json")
    assert run.returncode == 0, run.stderr
    metrics = json.loads((empty / "m.json").read_text())
    assert metrics["completed"] and metrics["max_penetration_m"] > 0.0
    assert sorted(p.name for p in empty.iterdir()) == ["m.json"]


def test_a_shipped_copy_of_a_suite_task_is_reached_by_its_folder():
    from passive_haptic import resources

    shipped = resources.shipped_scenarios()
    assert shipped["disc_convex"].parent.name == "suite"
    assert shipped["suite_five_bar/disc_convex"].parent.name == "suite_five_bar"
    assert (
        resources.resolve_scenario("suite_five_bar_pter/disc_convex")
        == shipped["suite_five_bar_pter/disc_convex"]
    )
    assert set(resources.shipped_models()) == {"coupled_tendon_arm", "five_bar", "five_bar_pter"}

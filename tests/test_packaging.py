"""The package as users install it: the wheel carries the models and scenarios and the package
list in pyproject.toml matches the tree (the import layers: tests/test_import_layers.py)."""

from __future__ import annotations

import ast
import importlib.util
import json
import os
import pathlib
import subprocess
import sys
import tomllib

import pytest

ROOT = pathlib.Path(__file__).resolve().parent.parent
PACKAGE = ROOT / "passive_haptic"
LAB = ROOT / "passive_haptic_lab"

# The import layers (one way down, no cycles) are checked in tests/test_import_layers.py.


def test_pyproject_lists_every_package():
    listed = set(tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"])
    inits = [*PACKAGE.rglob("__init__.py"), *LAB.rglob("__init__.py")]
    tree = {".".join(p.parent.relative_to(ROOT).parts) for p in inits}
    assert tree | {"passive_haptic.models", "passive_haptic.scenarios"} == listed


def test_no_module_is_over_600_lines():
    long = {
        str(p.relative_to(ROOT)): n
        for p in [*PACKAGE.rglob("*.py"), *LAB.rglob("*.py")]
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
    dependencies it declares (resolved from the package index by uv, the test extra's
    installer, or by pip where uv is missing), and run from an empty folder: the models and
    scenarios must come from the wheel, and the pins in pyproject.toml must give a working
    install."""
    wheels = tmp_path / "wheels"
    uv = importlib.util.find_spec("uv") is not None
    build = (
        [sys.executable, "-m", "uv", "build", "--wheel", "-q", "--out-dir", str(wheels), str(ROOT)]
        if uv
        else [sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(wheels), str(ROOT)]
    )
    subprocess.run(build, check=True, capture_output=True)
    wheel = next(wheels.glob("passive_haptic-*.whl"))
    import zipfile

    names = zipfile.ZipFile(wheel).namelist()
    assert "passive_haptic/py.typed" in names  # typed package (PEP 561)
    assert any(n.endswith(".dist-info/licenses/LICENSE") for n in names), names[-5:]
    env_dir = tmp_path / "env"
    python = env_dir / "bin" / "python"
    if uv:  # the test extra's installer: seconds, not a minute
        subprocess.run(
            [sys.executable, "-m", "uv", "venv", "-q", "--python", sys.executable, str(env_dir)], check=True
        )
        install = [sys.executable, "-m", "uv", "pip", "install", "-q", "--python", str(python), str(wheel)]
    else:
        subprocess.run([sys.executable, "-m", "venv", str(env_dir)], check=True)
        install = [str(python), "-m", "pip", "install", "-q", "--disable-pip-version-check", str(wheel)]
    installed = subprocess.run(install, capture_output=True, text=True, timeout=900)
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

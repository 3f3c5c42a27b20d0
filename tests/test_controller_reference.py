"""`--controller path/to/file.py:ClassName` and `module:ClassName`: a law tried without packaging,
on run, compare, sweep and suite, and every way a reference can be wrong named clearly."""

from __future__ import annotations

import csv
import json
import sys
import textwrap

import pytest

import passive_haptic as ph
from passive_haptic import cli
from passive_haptic.control.controllers import registry
from passive_haptic.errors import ScenarioError
from tests.conftest import SCENARIO_DIR

PLAIN = SCENARIO_DIR / "plain_wall_50hz.toml"
SHORT = ["--set", "duration_s=0.5"]

LAW = textwrap.dedent("""
    from passive_haptic import Controller
    from passive_haptic.config import schema


    class HalfBrake(Controller):
        \"\"\"Holds every brake at half its torque.\"\"\"

        name = "half_brake"

        def alpha(self, s):
            return 0.5


    class OwnKey(Controller):
        \"\"\"α from its own [controller] key.\"\"\"

        name = "own_key"
        PARAMETERS = (schema.Key("law_alpha", "float", 0.25, doc="the constant α", low=0.0, high=1.0),)

        def alpha(self, s):
            return self.params.law_alpha


    def helper():
        return 1
""")


@pytest.fixture
def law(tmp_path, monkeypatch):
    """A controller file in its own folder, the current folder during the test."""
    path = tmp_path / "my_law.py"
    path.write_text(LAW)
    monkeypatch.chdir(tmp_path)
    yield path
    for name in [n for n in registry.referenced()]:
        registry._referenced.pop(name)
    sys.modules.pop("my_law", None)


def _run_json(tmp_path, capsys, *extra):
    out = tmp_path / "m.json"
    code = cli.main(["run", str(PLAIN), *SHORT, "--json", str(out), *extra])
    printed = capsys.readouterr()
    return code, (json.loads(out.read_text()) if out.exists() else None), printed


def test_run_with_a_file_reference(law, tmp_path, capsys):
    code, metrics, _ = _run_json(tmp_path, capsys, "--controller", f"{law}:HalfBrake")
    assert code == 0
    assert metrics["controller"] == f"{law}:HalfBrake"  # labelled by the reference as written
    assert metrics["alpha_mean"] == 0.5


def test_run_with_a_relative_file_and_a_module_reference(law, tmp_path, capsys):
    for ref in ("my_law.py:HalfBrake", "my_law:HalfBrake"):
        code, metrics, _ = _run_json(tmp_path, capsys, "--controller", ref)
        assert code == 0 and metrics["controller"] == ref and metrics["alpha_mean"] == 0.5


def test_the_laws_own_key_validates_in_the_scenario_file(law, tmp_path, capsys):
    text = PLAIN.read_text().replace('kind = "none"', 'kind = "none"\nlaw_alpha = 0.75')
    scenario = tmp_path / "s.toml"
    scenario.write_text(text)
    out = tmp_path / "m.json"
    args = ["run", str(scenario), *SHORT, "--controller", "my_law.py:OwnKey", "--json", str(out)]
    assert cli.main(args) == 0
    assert json.loads(out.read_text())["alpha_mean"] == 0.75
    scenario.write_text(text.replace("law_alpha = 0.75", "law_alpha = 3.0"))  # its Key's range
    assert cli.main(args) == 2
    assert "law_alpha" in capsys.readouterr().err


def test_python_api_takes_a_reference(law):
    scenario = ph.load_scenario(PLAIN).with_overrides({"duration_s": 0.5})
    result = ph.run_scenario(scenario, controller="my_law.py:HalfBrake")
    assert result.controller == "my_law.py:HalfBrake" and result.metrics["alpha_mean"] == 0.5


@pytest.mark.slow
def test_compare_sweep_and_suite_take_references(law, tmp_path, capsys):
    plot = tmp_path / "c.png"
    controllers = "none,my_law.py:HalfBrake"
    assert cli.main(["compare", str(PLAIN), *SHORT, "--controllers", controllers, "--plot", str(plot)]) == 0
    assert "my_law.py:HalfBrake" in capsys.readouterr().out.splitlines()[0]
    out = tmp_path / "s.csv"
    code = cli.main(
        ["sweep", str(PLAIN), "--grid", "duration_s=0.5", "--controllers", controllers, "--workers", "1"]
        + ["--out", str(out)]
    )
    assert code == 0
    rows = {r["controller"]: r for r in csv.DictReader(out.open())}
    assert float(rows["my_law.py:HalfBrake"]["alpha_mean"]) == 0.5 and rows["none"]["alpha_mean"] == "1.0"
    board = tmp_path / "b.csv"
    code = cli.main(
        ["suite", "--controllers", "my_law:HalfBrake", "--seeds", "0", *SHORT, "--workers", "1"]
        + ["--out", str(board)]
    )
    assert code == 0
    rows = list(csv.DictReader(board.open()))
    assert rows and {r["controller"] for r in rows} == {"my_law:HalfBrake"}
    alphas = [float(r["alpha_mean"]) for r in rows if r["alpha_mean"]]  # empty: no contact in 0.5 s
    assert len(alphas) >= len(rows) - 1 and set(alphas) == {0.5}


@pytest.mark.parametrize(
    "ref, needles",
    [
        ("missing.py:HalfBrake", ["missing.py", "no such file"]),
        (".:HalfBrake", ["is a folder"]),
        ("my_law.py:Nope", ["no class 'Nope'", "my_law.py", "HalfBrake, OwnKey"]),
        ("my_law.py:helper", ["'helper'", "not a subclass of passive_haptic.Controller"]),
        ("my_law.py:Controller", ["Controller itself"]),
        ("my_law.py:", ["expected path/to/file.py:ClassName"]),
        ("no_such_module:X", ["no module 'no_such_module'"]),
        ("broken.py:X", ["running broken.py failed at line 3", "ZeroDivisionError"]),
        ("bad_syntax.py:X", ["running bad_syntax.py failed", "SyntaxError"]),
        ("broken:X", ["importing module 'broken' failed", "broken.py, line 3", "ZeroDivisionError"]),
        ("imports_missing.py:X", ["imports_missing.py", "ModuleNotFoundError", "not_installed_pkg"]),
    ],
)
def test_a_bad_reference_is_named_with_exit_2_before_anything_runs(law, tmp_path, capsys, ref, needles):
    (tmp_path / "broken.py").write_text("import math\n\nvalue = 1 / 0\n")
    (tmp_path / "bad_syntax.py").write_text("def f(:\n    pass\n")
    (tmp_path / "imports_missing.py").write_text("import not_installed_pkg\n")
    code, metrics, printed = _run_json(tmp_path, capsys, "--controller", ref)
    assert code == 2 and metrics is None
    assert "Traceback" not in printed.err
    assert printed.err.startswith(f"passive-haptic: error: --controller: controller '{ref}'")
    for needle in needles:
        assert needle in printed.err, printed.err
    sys.modules.pop("broken", None)


def test_a_bad_reference_fails_compare_and_sweep_with_exit_2(law, tmp_path, capsys):
    plot, out = tmp_path / "c.png", tmp_path / "s.csv"
    assert cli.main(["compare", str(PLAIN), "--controllers", "none,nope.py:X", "--plot", str(plot)]) == 2
    assert "--controllers: controller 'nope.py:X'" in capsys.readouterr().err
    code = cli.main(
        ["sweep", str(PLAIN), "--grid", "seed=0", "--controllers", "my_law.py:No", "--out", str(out)]
    )
    assert code == 2 and "no class 'No'" in capsys.readouterr().err
    assert not plot.exists() and not out.exists()


def test_a_scenario_file_never_imports_code(law, tmp_path):
    """Scenario validation does not resolve references: a file naming one is refused, and the
    file it names is not run."""
    (tmp_path / "loud.py").write_text("open('ran.txt', 'w').write('ran')\n")
    text = PLAIN.read_text().replace('kind = "none"', 'kind = "loud.py:X"')
    path = tmp_path / "s.toml"
    path.write_text(text)
    with pytest.raises(ScenarioError, match="given as --controller"):
        ph.load_scenario(path)
    assert not (tmp_path / "ran.txt").exists()


def test_references_are_not_listed_as_registered_names(law):
    registry.resolve("my_law.py:HalfBrake")
    assert "my_law.py:HalfBrake" not in registry.names()
    assert registry.get("my_law.py:HalfBrake").name == "half_brake"  # known once resolved
    assert registry.resolve("my_law.py:HalfBrake") is registry.resolve("my_law.py:HalfBrake")

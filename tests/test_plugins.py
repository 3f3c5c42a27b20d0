"""Pluggable controllers: registered from Python or through the entry-point group, run by name
through the API and the command line like the built-in four."""

import json
import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import passive_haptic as ph
from passive_haptic import cli
from passive_haptic.config import schema
from passive_haptic.control.controllers import registry
from tests.conftest import SCENARIO_DIR


class AlwaysRelease(ph.Controller):
    """α = 0: every brake released."""

    name = "always_release"

    def alpha(self, s):
        return 0.0


@pytest.fixture
def always_release():
    ph.register(AlwaysRelease)
    yield AlwaysRelease
    registry.unregister(AlwaysRelease.name)


@pytest.mark.slow
def test_registered_controller_runs_by_name_through_the_api(always_release):
    scenario = ph.load_scenario(SCENARIO_DIR / "plain_wall_50hz.toml").with_overrides({"duration_s": 1.0})
    result = ph.run_scenario(scenario, controller="always_release")
    assert result.controller == "always_release"
    assert np.all(result.recording["brake_command_N_m"] == 0.0)
    assert np.all(result.recording["alpha"] == 0.0)
    # Nothing resists the hand, so the handle goes deeper than with any braking controller.
    braked = ph.run_scenario(scenario, controller="none")
    assert result.metrics["max_penetration_m"] > 2 * braked.metrics["max_penetration_m"]


def test_registered_controller_runs_by_name_through_the_cli(always_release, tmp_path, capsys):
    out = tmp_path / "m.json"
    code = cli.main(
        [
            "run",
            str(SCENARIO_DIR / "plain_wall_50hz.toml"),
            "--controller",
            "always_release",
            "--json",
            str(out),
        ]
    )
    assert code == 0
    metrics = json.loads(out.read_text())
    assert metrics["controller"] == "always_release"
    assert metrics["alpha_mean"] == 0.0


def test_scenario_files_name_registered_controllers(always_release, tmp_path):
    text = (
        (SCENARIO_DIR / "plain_wall_50hz.toml")
        .read_text()
        .replace('kind = "none"', 'kind = "always_release"')
    )
    path = tmp_path / "s.toml"
    path.write_text(text)
    assert ph.load_scenario(path).controller.kind == "always_release"


def test_register_rejects_non_controllers():
    with pytest.raises(TypeError):
        ph.register(object)


@pytest.mark.slow
def test_entry_point_controller_runs_from_the_command_line(tmp_path):
    """A controller in an installed distribution's `passive_haptic.controllers` entry points
    runs by name without editing the package (a dist-info on the path is what pip installs)."""
    (tmp_path / "my_brake_law.py").write_text(
        textwrap.dedent("""
        from passive_haptic.control.controllers import Controller

        class HalfAlpha(Controller):
            name = "half_alpha"

            def alpha(self, s):
                return 0.5
    """)
    )
    dist = tmp_path / "my_brake_law-0.1.dist-info"
    dist.mkdir()
    (dist / "METADATA").write_text("Metadata-Version: 2.1\nName: my-brake-law\nVersion: 0.1\n")
    (dist / "entry_points.txt").write_text("[passive_haptic.controllers]\nhalf = my_brake_law:HalfAlpha\n")
    out = tmp_path / "m.json"
    env = dict(os.environ, PYTHONPATH=str(tmp_path) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "passive_haptic.cli",
            "run",
            str(SCENARIO_DIR / "plain_wall_50hz.toml"),
            "--controller",
            "half",
            "--json",
            str(out),
        ],
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr
    metrics = json.loads(out.read_text())
    assert metrics["controller"] == "half"  # the name it was registered and run by
    assert metrics["alpha_mean"] == 0.5


class ScaledAlpha(ph.Controller):
    """α from its own [controller] key."""

    name = "scaled_alpha"
    PARAMETERS = (schema.Key("my_alpha", "float", 0.5, doc="the constant α", low=0.0, high=1.0),)

    def alpha(self, s):
        return self.params.my_alpha


def test_a_plugins_own_keys_work_under_every_controller(tmp_path, capsys):
    """A file with a plugin's key still runs under the built-ins (compare, check re-validate
    it per controller), and the key is validated by the plugin's Key."""
    ph.register(ScaledAlpha)
    try:
        text = (SCENARIO_DIR / "pullout_50hz.toml").read_text().split("[expect]")[0]
        text = text.replace('kind = "none"', 'kind = "scaled_alpha"\nmy_alpha = 0.25')
        text = text.replace("duration_s = 2.0", "duration_s = 0.5")
        path = tmp_path / "s.toml"
        path.write_text(
            text + "[expect]\nbrake_energy_J = { max = 0.0 }\n\n[expect.none]\n[expect.scaled_alpha]\n"
        )
        assert cli.main(["check", str(path)]) == 0
        assert ph.run_scenario(ph.load_scenario(path)).metrics["alpha_mean"] == 0.25
        path.write_text(text.replace("my_alpha = 0.25", "my_alpha = 2.0"))
        with pytest.raises(ph.ScenarioError, match="my_alpha"):
            ph.load_scenario(path)
    finally:
        registry.unregister(ScaledAlpha.name)

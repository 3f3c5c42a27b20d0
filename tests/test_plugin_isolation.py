"""The project's tests do not depend on what else is installed: with a plugin controller
discovered through the entry points (simulated here), the batteries that run "every
controller" still run the built-in ones, and the studies and defaults built on them too."""

from __future__ import annotations

import importlib
import pathlib
import re

import pytest

import passive_haptic as ph
from passive_haptic.cli import compare as compare_cli
from passive_haptic.cli import schema as schema_cli
from passive_haptic.control.controllers import registry
from passive_haptic_lab import redundancy


class ReleaseAll(ph.Controller):
    """α = 0: the plugin of issue 18 that broke the five-bar battery."""

    name = "release_all"

    def alpha(self, s):
        return 0.0


class _EntryPoint:
    """What `importlib.metadata.entry_points(group=...)` yields for an installed plugin."""

    def __init__(self, name, target):
        self.name, self._target = name, target

    def load(self):
        return self._target


@pytest.fixture
def installed_plugin(monkeypatch):
    """A plugin installed under the `passive_haptic.controllers` entry-point group, discovered
    as the registry discovers one (its registrations undone afterwards)."""
    discovered = []

    def entry_points(group=None, **kwargs):
        discovered.append(group)
        return [_EntryPoint("release_all", ReleaseAll)] if group == registry.ENTRY_POINT_GROUP else []

    monkeypatch.setattr(registry, "_registry", dict(registry._registry))
    monkeypatch.setattr(registry, "_entry_points_loaded", False)
    monkeypatch.setattr(registry.metadata, "entry_points", entry_points)
    yield ReleaseAll
    assert registry.ENTRY_POINT_GROUP in discovered  # the discovery really ran


def test_the_simulated_plugin_is_registered(installed_plugin):
    assert "release_all" in registry.names()
    assert registry.get("release_all") is installed_plugin
    assert registry.names() == [*registry.BUILTIN, *registry.PRIVILEGED, "release_all"]


def test_the_five_bar_battery_runs_the_built_ins_only(installed_plugin):
    registry.names()  # the plugin is known before the battery module is (re)imported
    import tests.test_five_bar_runs as battery

    battery = importlib.reload(battery)
    assert battery.CONTROLLERS == registry.BUILTIN


def test_studies_and_defaults_are_unchanged_by_a_plugin(installed_plugin):
    registry.names()
    assert set(redundancy.controllers()) <= set(registry.BUILTIN)
    assert "release_all" not in redundancy.controllers()
    assert compare_cli._controllers(None) == list(registry.BUILTIN)
    shipped = pathlib.Path(__file__).resolve().parents[1] / "docs" / "scenario.schema.json"
    assert shipped.read_text(encoding="utf-8") == schema_cli.text(registry.BUILTIN + registry.PRIVILEGED)


def test_no_test_module_loops_over_the_registry():
    """A test that asks the registry for "every controller" would run the installed plugins
    too; the batteries name `registry.BUILTIN` instead."""
    here = pathlib.Path(__file__).parent
    pattern = re.compile(r"for \w+ in (ph\.|registry\.)?names\(\)|(CONTROLLERS|KINDS)\s*=.*names\(\)")
    offenders = [
        f"{path.name}:{i}"
        for path in sorted(here.glob("test_*.py"))
        for i, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1)
        if pattern.search(line)
    ]
    assert not offenders, offenders

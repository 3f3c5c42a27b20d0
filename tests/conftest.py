"""Shared fixtures: shipped scenarios, and small helpers for inline test scenarios."""

import os
import pathlib

os.environ.setdefault("MUJOCO_GL", "disabled")

import pytest

import passive_haptic as ph

ROOT = pathlib.Path(__file__).resolve().parent.parent
SCENARIO_DIR = ROOT / "scenarios"
SHIPPED = sorted(SCENARIO_DIR.glob("*.toml"))


@pytest.fixture(scope="session")
def plain_wall_50hz():
    return ph.load_scenario(SCENARIO_DIR / "plain_wall_50hz.toml")


def minimal_document(**sections):
    """A small valid scenario document; keyword arguments replace whole sections."""
    doc = {
        "name": "inline",
        "duration_s": 0.5,
        "wall": {"point_m": [0.0, 0.225], "normal": [0.0, -1.0]},
        "operator": {"kind": "slide", "start_m": [0.055, 0.215]},
    }
    doc.update(sections)
    return doc

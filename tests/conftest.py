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


def slow_except(params, quick, ids=None):
    """A battery's parameters with every case marked `slow` but those whose id is in `quick`.

    CI runs them all; `pytest -m "not slow"` keeps a representative few. `params` are
    `pytest.param(...)` objects (their own marks and ids kept) or plain values/tuples with `ids`.
    """
    quick = set(quick)
    out = []
    for i, p in enumerate(params):
        if not hasattr(p, "marks"):
            values = p if isinstance(p, tuple) else (p,)
            p = pytest.param(*values, id=None if ids is None else ids[i])
        assert p.id is not None, "slow_except needs an id for every case"
        marks = list(p.marks) + ([] if p.id in quick else [pytest.mark.slow])
        out.append(pytest.param(*p.values, id=p.id, marks=marks))
    missing = quick - {p.id for p in out}
    assert not missing, f"quick cases that are not in the battery: {sorted(missing)}"
    return out

"""The redundancy study (passive_haptic_lab/redundancy.py) on short runs: its figures and its section."""

from __future__ import annotations

import math

import numpy as np
import pytest

import passive_haptic as ph
from passive_haptic_lab import redundancy


def _short(name, controller, seed):
    s = ph.load_scenario(name).with_overrides({"seed": seed, "duration_s": 0.6})
    return ph.run_scenario(s, controller=controller)


def test_study_runs_only_built_in_controllers_that_support_both_brake_counts():
    from passive_haptic.control.controllers import Controller, registry

    class AnyCount(Controller):
        name = "test_any_brake_count"
        supported_brakes = None  # would run on both devices, but it is no built-in

    names = redundancy.controllers()
    assert "none" in names and "direct" in names
    assert "sdof" in names and "band" in names  # sdof runs on m brakes since issue 12's sdof work
    assert set(names) <= set(registry.BUILTIN)
    ph.register(AnyCount)
    try:
        assert redundancy.controllers() == names  # a plugin does not change the study
    finally:
        registry.unregister(AnyCount.name)


def test_run_measures_angle_is_zero_in_region_one_and_below_ninety():
    result = _short("five_bar_pter_plain_wall", "none", 0)
    m = redundancy.run_measures(result)
    gamma = m["gamma_deg"]
    assert gamma.size > 0
    assert np.all((gamma >= 0.0) & (gamma < 90.0))
    region = result.recording["region"]
    assert (region == 1).any()  # four brakes display some wall force exactly
    assert 0.0 <= m["released_share"] <= 1.0
    assert m["contacts"] >= 1


@pytest.mark.slow
def test_section_has_a_row_per_controller_and_device_and_a_verdict():
    data = redundancy.compute(_short, seeds=(0,))
    lines = redundancy.render_section(data)
    text = "\n".join(lines)
    for c in redundancy.controllers():
        assert f"| {c} | 2 |" in text and f"| {c} | 4 |" in text
    assert "What the numbers say" in text
    assert redundancy.render_section(None) == []
    v = redundancy.verdict(data)
    assert v["n"] == len(redundancy.controllers())
    assert all(0 <= k <= v["n"] for k in v["better"].values())
    assert not any(
        isinstance(r["gamma_mean_deg"], float) and math.isinf(r["gamma_mean_deg"])
        for r in data["rows"].values()
    )


@pytest.mark.slow
def test_report_renders_the_section_through_its_hook(monkeypatch):
    from passive_haptic_lab.reproduction import render

    data = redundancy.compute(_short, seeds=(0,))
    monkeypatch.setattr(render, "_studies_section", lambda studies, folder: [])
    text = render.render([], {"redundancy": data, "seed_dependence": []}, "fig")
    assert "## Redundancy: the five-bar with two and with four brakes" in text

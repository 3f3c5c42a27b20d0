"""The report's "What changed with the third round's instrument" section
(`passive_haptic_lab/reproduction/instrument.py`): the clamp test on both friction rows, the run cache's
base overrides (the whole reproduction on the soft row), and the section rendered from data."""

from __future__ import annotations

import math

import pytest

import passive_haptic as ph
from passive_haptic.device.clamp import clamped_slide
from passive_haptic_lab.reproduction import instrument
from passive_haptic_lab.reproduction.context import Context
from passive_haptic_lab.reproduction.criteria import NOT_REPRODUCED, PARTLY, REPRODUCED
from passive_haptic_lab.reproduction.results import ClaimResult


def test_a_clamped_brake_stops_on_the_hard_row_and_slides_on_the_soft_one():
    hard = clamped_slide(ph.load_scenario("plain_wall_50hz"), "hard")
    soft = clamped_slide(ph.load_scenario("plain_wall_50hz"), "soft")
    assert hard["slide_m"] < 50e-6 and hard["speed_after_1ms_m_per_s"] < 1e-4
    assert soft["slide_m"] > 0.3e-3  # measured 0.7 mm
    assert soft["speed_after_1ms_m_per_s"] > 0.5 * instrument.CLAMP_SPEED_M_PER_S


def test_context_base_overrides_reach_every_run_and_yield_to_a_runs_own():
    soft = Context(duration_s=0.3, seeds=(0,), base_overrides={instrument.ROW_KEY: "soft"})
    assert soft.scenario("plain_wall_50hz").device.brake_friction_row == "soft"
    own = soft.scenario("plain_wall_50hz", {instrument.ROW_KEY: "hard"})
    assert own.device.brake_friction_row == "hard"
    assert Context(seeds=(0,)).scenario("plain_wall_50hz").device.brake_friction_row == "hard"


def _claim(number: int, verdict: str) -> ClaimResult:
    return ClaimResult(number, "§", "paper", "setup", {"figure": "1"}, verdict, "why")


def _figures(contacts: int) -> dict:
    return {
        "contacts": contacts,
        "max_penetration_m": 1e-3,
        "stick1": 0.0,
        "stick2": 0.5,
        "passivity_min_J": -10.0 * contacts,
        "passivity_displayed_min_J": -0.03,
        "chatter_m_per_s": 0.01,
        "alpha_above": 0.5,
    }


def test_section_names_each_changed_verdict_and_its_cause():
    results = [_claim(1, PARTLY), _claim(3, REPRODUCED), _claim(7, NOT_REPRODUCED)]
    data = {
        "seeds": [0, 1],
        "clamp": {
            "hard": {"slide_m": 1.5e-5, "speed_after_1ms_m_per_s": 1e-6},
            "soft": {"slide_m": 7.1e-4, "speed_after_1ms_m_per_s": 0.081},
        },
        "timestep_s": 2.5e-4,
        # claim 7 reproduced on the soft row here, as in the earlier report: the row changed it
        "soft": {
            n: {"verdict": v, "figures": {"figure": "2"}, "values": {}}
            for n, v in ((1, PARTLY), (3, REPRODUCED), (7, REPRODUCED))
        },
        "table": {
            (name, label, row): [_figures(31 if label == "none" else 20)] * 2
            for name in instrument.TABLE_SCENARIOS
            for label, _, _ in instrument.TABLE_RUNS
            for row in instrument.ROWS
        },
    }
    text = "\n".join(instrument.render(data, results))
    assert "## What changed with the third round's instrument" in text
    assert "slides 0.71 mm on the soft row" in text and "within 15 µm" in text
    assert "**Claim 7: reproduced → not reproduced**" in text and "cause: the friction row" in text
    assert "Claim 1:" not in text and "Claim 3:" not in text  # unchanged verdicts are not listed
    for label, _, _ in instrument.TABLE_RUNS:
        assert f"| plain_wall_20hz | {label} | soft |" in text
    assert instrument.render(None, results) == []


def test_earlier_verdicts_cover_every_claim():
    from passive_haptic_lab.reproduction import claims

    assert sorted(instrument.EARLIER_VERDICTS) == list(range(1, len(claims.CLAIMS) + 1))
    assert set(instrument.EARLIER_VERDICTS.values()) <= {REPRODUCED, PARTLY, NOT_REPRODUCED}
    assert not math.isnan(instrument.CLAMP_SPEED_M_PER_S)


@pytest.mark.parametrize("row", instrument.ROWS)
def test_clamp_row_names_are_scenario_choices(row):
    assert (
        Context(seeds=(0,)).scenario("plain_wall_50hz", {instrument.ROW_KEY: row}).device.brake_friction_row
        == row
    )

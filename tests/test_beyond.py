"""The report's "Beyond the paper" and "Mechanisms, measured" sections, and the tilted walls.

- the shipped ±8° plain walls are the robustness variants the claims use (same geometry);
- the slide-geometry analysis: brake 2's shaft nearly stops (and reverses) on a slide along a
  wall turned −8°, never on one turned +8° (both sides of the goal's 0.2);
- the goal margins of `beyond.gap_rows` are negative exactly for the goals a run misses;
- the mechanisms section computes and renders from short runs (no run in `render`).
"""

import math

import numpy as np
import pytest

import passive_haptic as ph
from passive_haptic.analysis import slide_geometry
from passive_haptic.studies.reproduction import beyond, mechanisms_report
from passive_haptic.studies.reproduction.context import Context, plain_wall_overrides
from tests.conftest import SCENARIO_DIR


@pytest.mark.parametrize("hz", [50, 20])
@pytest.mark.parametrize("tag,deg", [("p8", 8.0), ("m8", -8.0)])
def test_tilted_plain_walls_are_the_rotation_variants(hz, tag, deg):
    base = ph.load_scenario(SCENARIO_DIR / f"plain_wall_{hz}hz.toml")
    shipped = ph.load_scenario(SCENARIO_DIR / f"plain_wall_{tag}_{hz}hz.toml")
    variant = base.with_overrides(plain_wall_overrides(wall_rotation_deg=deg, base=base))
    for a, b in (
        (shipped.wall.normal, variant.wall.normal),
        (shipped.wall.point_m, variant.wall.point_m),
        (shipped.operator.direction, variant.operator.direction),
        (shipped.operator.start_m, variant.operator.start_m),
    ):
        np.testing.assert_allclose(a, b, atol=1e-12)
    assert shipped.wall.update_rate_hz == hz


def _rotated(deg):
    base = ph.load_scenario(SCENARIO_DIR / "plain_wall_50hz.toml")
    return base.with_overrides(plain_wall_overrides(wall_rotation_deg=deg, base=base))


def test_slide_needs_brake_2_to_stop_on_the_minus_8_wall_only():
    minus, plus = _rotated(-8.0), _rotated(8.0)
    assert slide_geometry.stick_share(minus, brake=1) > beyond.STICK2_GOAL
    assert slide_geometry.stick_share(plus, brake=1) < beyond.STICK2_GOAL
    rate_minus = slide_geometry.ideal_slide(minus)["shaft_rate_rad_per_s"][:, 1]
    rate_plus = slide_geometry.ideal_slide(plus)["shaft_rate_rad_per_s"][:, 1]
    assert rate_minus.min() < 0.0 < rate_minus.max()  # shaft 2 reverses along the −8° slide
    assert (rate_plus > 0.0).all()
    # Brake 1 turns all along both slides.
    assert slide_geometry.stick_share(minus, brake=0) == 0.0


def test_ideal_slide_rates_scale_with_the_slide_speed():
    sc = _rotated(0.0)
    fast = sc.with_overrides({"operator.speed_m_per_s": 2 * sc.operator.speed_m_per_s})
    a = slide_geometry.ideal_slide(sc)["shaft_rate_rad_per_s"]
    b = slide_geometry.ideal_slide(fast)["shaft_rate_rad_per_s"]
    np.testing.assert_allclose(b, 2 * a, rtol=1e-12)


def _row(task, seed, controller, **m):
    base = {
        "task": task,
        "seed": seed,
        "controller": controller,
        "error": "",
        "contact_count": 1,
        "passivity_min_J": 0.0,
        "max_penetration_m": 1e-3,
        "steady_penetration_m": 5e-4,
        "tangential_distance_m": 0.1,
        "mean_tangential_hand_force_N": 0.5,
        "stick_fraction_brake2": 0.1,
    }
    return {**base, **m}


def test_gap_rows_report_only_missed_goals_with_their_margin():
    rows = [
        _row("plain_wall_50hz", 0, "none", max_penetration_m=1.4e-3),
        _row("plain_wall_50hz", 0, "direct_impedance"),
        _row(
            "plain_wall_50hz",
            0,
            "indirect_robust",
            contact_count=3,
            steady_penetration_m=1.5e-3,
            stick_fraction_brake2=0.2,
        ),
    ]
    gaps = beyond.gap_rows({"rows": rows}, scenarios=("plain_wall_50hz",))
    missed = {(g[1], g[2]): float(g[4]) for g in gaps}
    assert all(c == "indirect_robust" for c, _ in missed)
    assert missed[("indirect_robust", "contacts ≤ 2")] == -1.0
    assert math.isclose(missed[("indirect_robust", "steady pen. ≤ none's max [mm]")], -0.1, abs_tol=1e-3)
    assert ("indirect_robust", "brake 2 stuck < 0.2") in missed  # 0.2 is not < 0.2
    assert ("indirect_robust", "passivity ≥ 0 [J]") not in missed


def test_mechanisms_section_from_short_runs():
    ctx = Context(duration_s=1.0, seeds=(0, 1))
    data = mechanisms_report.compute(ctx)
    text = "\n".join(mechanisms_report.render(data))
    for heading in (
        "### Direct, literal reading",
        "### Direct at the defaults",
        "### Indirect: not",
        "### The `relative` α rate-limit mode",
    ):
        assert heading in text
    for rows in data["ratchet"].values():
        assert all(r["step"] == pytest.approx(0.01) for r in rows)
    for rows in data["indirect"].values():
        assert all(0.0 <= r["still_share"] <= 1.0 for r in rows)
    runs = ctx.run_count
    mechanisms_report.render(data)
    assert ctx.run_count == runs

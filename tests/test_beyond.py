"""The report's "Beyond the paper" and "Mechanisms, measured" sections, and the tilted walls.

- the shipped ±8° plain walls are the robustness variants the claims use (same geometry);
- the slide-geometry analysis: brake 2's shaft nearly stops (and reverses) on a slide along a
  wall turned −8°, never on one turned +8° (both sides of the goal's 0.2);
- the criteria's margins (`beyond.criterion_margins`) are negative exactly where the judge
  fails a run, and `beyond.gap_rows` reports those bounds only;
- the mechanisms section computes and renders from short runs (no run in `render`).
"""

import math

import numpy as np
import pytest

import passive_haptic as ph
from passive_haptic_lab.analysis import slide_geometry
from passive_haptic_lab.reproduction import beyond, mechanisms_report
from passive_haptic_lab.reproduction.context import Context, plain_wall_overrides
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


# A run that meets every criterion on plain_wall_50hz (direct_impedance's seed-0 figures).
GOOD = {
    "controller": "direct_impedance",
    "error": "",
    "contact_count": 1,
    "chatter_rms_m_per_s": 4e-4,
    "stall_fraction": 0.0,
    "passivity_displayed_min_J": -1.6e-4,
    "surface_error_rms_m": 5e-4,
    "surface_error_in_max_m": 6.4e-4,
    "surface_error_out_max_m": 0.0,
    "first_contact_penetration_m": 9.3e-4,
    "travel_fraction": 0.96,
    "tangential_distance_m": 0.115,
    "sim_time_s": 4.0,
    "mean_tangential_hand_force_N": 0.42,
    "wall_friction_drag_N": 0.0,
}
# One bound missed per case: (criterion, metric changes).
MISSES = (
    ("smooth", {"contact_count": 3}),
    ("smooth", {"chatter_rms_m_per_s": 0.01}),
    ("smooth", {"stall_fraction": 0.5}),
    ("passive", {"passivity_displayed_min_J": -0.01}),
    ("on_surface", {"surface_error_in_max_m": 1.5e-3}),
    ("on_surface", {"surface_error_out_max_m": 1.5e-3}),
    ("on_surface", {"first_contact_penetration_m": 1.9e-3}),
    ("on_surface", {"surface_error_rms_m": float("nan")}),
    ("free", {"travel_fraction": 0.5, "tangential_distance_m": 0.06}),
    ("free", {"mean_tangential_hand_force_N": 1.6}),
)


def _plain():
    return ph.load_scenario(SCENARIO_DIR / "plain_wall_50hz.toml")


@pytest.mark.parametrize("criterion,change", [("", {})] + list(MISSES))
def test_criterion_margins_miss_exactly_where_the_judge_fails(criterion, change):
    from passive_haptic.suite import leaderboard

    sc = _plain()
    row = {**GOOD, **change}
    verdict = leaderboard.judge_row(row, sc)
    margins = beyond.criterion_margins(row, sc)
    missed = {label.split(":")[0] for label, m in margins.items() if beyond.missed(m)}
    failed = {c for c in ("smooth", "passive", "on_surface", "free") if not verdict[c]}
    assert missed == failed == ({criterion} if criterion else set()), (margins, verdict)


def test_failed_run_has_no_margins():
    assert beyond.criterion_margins({**GOOD, "error": "boom"}, _plain()) == {}


def test_gap_rows_report_only_missed_bounds_with_their_margin():
    sc = _plain()
    rows = []
    for seed, change in enumerate(({}, {"contact_count": 4}, {"surface_error_in_max_m": 1.3e-3})):
        r = {**GOOD, **change, "task": "plain_wall_50hz", "seed": seed}
        rows.append({**r, "margins": beyond.criterion_margins(r, sc)})
    gaps = beyond.gap_rows({"rows": rows}, scenarios=("plain_wall_50hz",))
    missed = {g[2]: (g[3], float(g[4])) for g in gaps}
    assert set(missed) == {"smooth: contacts ≤ 2", "on_surface: in ≤ s [mm]"}
    assert missed["smooth: contacts ≤ 2"] == ("1/3 (seeds 1)", -2.0)
    assert missed["on_surface: in ≤ s [mm]"][0] == "1/3 (seeds 2)"
    assert math.isclose(missed["on_surface: in ≤ s [mm]"][1], -0.3, abs_tol=1e-3)


@pytest.mark.slow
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

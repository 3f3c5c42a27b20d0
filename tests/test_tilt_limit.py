"""The reverse-zone bound of `analysis.tilt_limit` on both sides of the angle where it appears."""

import math

import pytest

import passive_haptic as ph
from passive_haptic.analysis import tilt_limit
from passive_haptic.studies.reproduction.context import plain_wall_overrides


def _wall(rot_deg):
    base = ph.load_scenario("plain_wall_50hz")
    return base.with_overrides(plain_wall_overrides(wall_rotation_deg=rot_deg, base=base))


@pytest.mark.parametrize("rot", [0.0, 3.0, 8.0])
def test_no_reverse_zone_on_walls_turned_up_or_straight(rot):
    zone = tilt_limit.reverse_zone(_wall(rot))
    assert zone["s0_m"] == 0.0
    assert tilt_limit.hold_bound(_wall(rot), 0.08, 0.001, 0.0012)["sink_min_m"] == 0.0


def test_reverse_zone_grows_as_the_wall_turns_down_and_brake_1_gains_normal_share():
    z3, z8, z12 = (tilt_limit.reverse_zone(_wall(r)) for r in (-3.0, -8.0, -12.0))
    assert 0.0 < z3["s0_m"] < z8["s0_m"] < z12["s0_m"]
    assert 0.0 < z3["c1_max"] < z8["c1_max"] < z12["c1_max"] < 0.5
    # shaft 2 past the stick threshold needs v_min = ω_s / (−R2·n) of sinking (≈ 2 mm/s here)
    assert 1e-3 < z8["v_min_m_per_s"] < 4e-3


def test_hold_bound_at_minus_8_deg_50hz_exceeds_no_controls_margin():
    # First contact as no control settles it (seed 0): 1.25 mm deep, 1 mm along, at 0.074 s;
    # no control's max 1.36 mm leaves 0.11 mm. The bound asks for more sinking than that.
    b = tilt_limit.hold_bound(_wall(-8.0), 0.074, 0.001, 0.00125)
    assert b["forced_s"] > b["budget_s"]
    assert b["sink_min_m"] > 0.3e-3
    # a hand that pushes less deep (smaller normal push) is held sooner: the bound shrinks
    shallow = _wall(-8.0).with_overrides({"operator.depth_m": 0.003})
    assert tilt_limit.hold_bound(shallow, 0.074, 0.001, 0.00125)["t_star_s"] < b["t_star_s"]
    assert math.isfinite(b["t_star_s"])

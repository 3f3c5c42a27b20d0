"""The reverse-zone bound of `analysis.tilt_limit` (a bound given the first contact, not an
impossibility result) on both sides of the angle where it appears."""

import math

import pytest

import passive_haptic as ph
from passive_haptic_lab.analysis import tilt_limit
from passive_haptic_lab.reproduction.context import plain_wall_overrides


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


def test_hold_bound_follows_the_first_contact_it_is_given():
    # A bound given its inputs (no control's first contact: time, place, settled depth), not a
    # property of the wall alone: a later first contact shortens the forced hold and the
    # sinking it implies, a deeper one leaves the hand less to push. (Over seeds 0-5 and two
    # timesteps it excludes the goals at -8°, 50 Hz on some seeds only: passive_haptic_lab/experiments/tilt_bound.txt.)
    wall = _wall(-8.0)
    early = tilt_limit.hold_bound(wall, 0.074, 0.001, 0.00125)
    assert early["forced_s"] > early["budget_s"] and early["sink_min_m"] > 0.0
    assert math.isfinite(early["t_star_s"])
    late = tilt_limit.hold_bound(wall, 0.574, 0.001, 0.00125)
    assert late["forced_s"] < early["forced_s"] and late["sink_min_m"] < early["sink_min_m"]
    assert tilt_limit.hold_bound(wall, 0.074, 0.001, 0.003)["t_star_s"] < early["t_star_s"]
    # a hand that pushes less deep is held sooner
    shallow = wall.with_overrides({"operator.depth_m": 0.003})
    assert tilt_limit.hold_bound(shallow, 0.074, 0.001, 0.00125)["t_star_s"] < early["t_star_s"]


def test_hold_bound_gives_the_hand_damper_nothing_on_a_stalled_handle():
    # The scripted hand damps the handle's absolute velocity (F = k (r - x) - b v): a stalled
    # handle feels the spring only, so t* solves k (d - δ_c) = r k (u t* - s_c).
    wall = _wall(-8.0)
    a = tilt_limit.hold_bound(wall, 0.074, 0.001, 0.00125)
    damped = wall.with_overrides({"operator.damping_N_s_per_m": 80.0})
    assert tilt_limit.hold_bound(damped, 0.074, 0.001, 0.00125)["t_star_s"] == a["t_star_s"]
    op = wall.operator
    expected = ((op.depth_m - 0.00125) / a["ratio_max"] + 0.001) / op.speed_m_per_s
    assert a["t_star_s"] == pytest.approx(expected)

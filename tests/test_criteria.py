"""The criteria (`passive_haptic.judge`, analysis/criteria.py): adversarial laws written here must
fail, a law that holds the surface must pass, and every threshold is tested on both sides of its
boundary with metrics made up for the purpose."""

import math

import pytest

import passive_haptic as ph
from passive_haptic import resources
from passive_haptic.analysis import criteria
from passive_haptic.control.controllers import Controller, registry

SCENARIO = "plain_wall_50hz"


class ReleasesTheWall(Controller):
    """Never brakes: the hand sinks to its own reference."""

    name = "adv_release"

    def alpha(self, state):
        return 0.0


class Jams(Controller):
    """Asks for a huge force against the motion (or, at rest, against the hand): every brake
    that can resist does, at its limit, everywhere."""

    name = "adv_jam"

    def desired_force(self, state):
        vx, vy = state.v_x, state.v_y
        speed = math.hypot(vx, vy)
        if speed > 1e-4:
            return -1e4 * vx / speed, -1e4 * vy / speed
        fx, fy = state.fh_x, state.fh_y
        mag = math.hypot(fx, fy) or 1.0
        return -1e4 * fx / mag, -1e4 * fy / mag


class HoldsOff(Controller):
    """Displays the wall 2 mm early: a stiff wall on the measured gap shifted outward."""

    name = "adv_hold_off"
    offset_m = 2e-3

    def desired_force(self, state):
        depth = self.offset_m - state.gap_m
        if depth <= 0.0:
            return 0.0, 0.0
        k = 1e7
        return k * depth * state.nd_x, k * depth * state.nd_y


class SinksSlowly(Controller):
    """α fades from 1 to 0 over two seconds after the first touch: the wall gives way slowly."""

    name = "adv_sink"

    def reset(self):
        super().reset()
        self.touched_s = None

    def alpha(self, state):
        if state.in_wall and getattr(self, "touched_s", None) is None:
            self.touched_s = state.t_s
        if getattr(self, "touched_s", None) is None:
            return 1.0
        return max(0.0, 1.0 - (state.t_s - self.touched_s) / 2.0)


class Chatters(Controller):
    """Full brake and release alternating every 25 ms while the VE says contact."""

    name = "adv_chatter"

    def alpha(self, state):
        if not state.in_wall:
            return 1.0
        return 1.0 if int(state.t_s / 0.025) % 2 == 0 else 0.0


ADVERSARIES = {
    ReleasesTheWall: "on_surface",
    Jams: "free",
    HoldsOff: "on_surface",
    SinksSlowly: "on_surface",
    Chatters: "smooth",
}


@pytest.fixture(scope="module")
def registered():
    for cls in ADVERSARIES:
        registry.register(cls)
    yield
    for cls in ADVERSARIES:
        registry.unregister(cls.name)


@pytest.mark.parametrize("cls", list(ADVERSARIES), ids=[c.name for c in ADVERSARIES])
def test_an_adversarial_law_fails(registered, cls):
    result = ph.run_scenario(ph.load_scenario(SCENARIO), controller=cls.name)
    verdict = ph.judge(result)
    assert set(verdict) == {"smooth", "passive", "on_surface", "free", "all"}
    assert not verdict[ADVERSARIES[cls]], (cls.name, verdict, result.metrics)
    assert not verdict["all"]


@pytest.mark.slow
def test_a_law_that_holds_the_surface_passes():
    """`direct_impedance` (re-tuned) on the paper's 50 Hz wall: one entry, the handle within
    0.06 mm of the surface, normal speed 0.08 mm/s RMS, no stall, the displayed observer at 0."""
    result = ph.run_scenario(ph.load_scenario(SCENARIO), controller="direct_impedance")
    assert ph.judge(result) == {
        "smooth": True,
        "passive": True,
        "on_surface": True,
        "free": True,
        "all": True,
    }


def test_a_failed_run_meets_nothing():
    scenario = ph.load_scenario(SCENARIO)
    assert criteria.judge_metrics({}, scenario, failed=True) == dict.fromkeys(criteria.KEYS, False)


# -- both sides of every threshold, on made-up metrics ------------------------------------------
def _passing(scenario) -> dict:
    """Metrics of a run that meets every criterion with room to spare."""
    return {
        "surface_error_rms_m": 2e-4,
        "surface_error_in_max_m": 3e-4,
        "surface_error_out_max_m": 1e-4,
        "first_contact_penetration_m": 5e-4,
        "contact_count": 1,
        "chatter_rms_m_per_s": 1e-3,
        "stall_fraction": 0.0,
        "passivity_displayed_min_J": 0.0,
        "travel_fraction": 0.95,
        "tangential_distance_m": 0.95 * 0.03 * 4.0,
        "sim_time_s": 4.0,
        "mean_tangential_hand_force_N": 0.5,
        "wall_friction_drag_N": 0.0,
    }


BOUNDARIES = [
    # (metric, criterion, value just inside, value just outside) for the shipped operator:
    # depth 5 mm → s = 1 mm; F = 3 N → 3 mJ; v = 0.03 m/s → chatter 3 mm/s.
    ("surface_error_in_max_m", "on_surface", 0.99e-3, 1.01e-3),
    ("surface_error_out_max_m", "on_surface", 0.99e-3, 1.01e-3),
    ("first_contact_penetration_m", "on_surface", 0.99e-3, 1.01e-3),
    ("surface_error_rms_m", "on_surface", 5e-4, math.nan),
    ("contact_count", "smooth", 2, 3),
    ("chatter_rms_m_per_s", "smooth", 2.97e-3, 3.03e-3),
    ("stall_fraction", "smooth", 0.19, 0.21),
    ("passivity_displayed_min_J", "passive", -2.97e-3, -3.03e-3),
    ("travel_fraction", "free", 0.81, 0.79),
    ("mean_tangential_hand_force_N", "free", 1.49, 1.51),  # F/2 = 1.5 N
]


@pytest.mark.parametrize("metric,criterion,inside,outside", BOUNDARIES, ids=[b[0] for b in BOUNDARIES])
def test_threshold_both_sides(metric, criterion, inside, outside):
    scenario = ph.load_scenario("plain_wall_m8_50hz")  # operator: 0.03 m/s, 5 mm, 3 N
    good = _passing(scenario)
    assert criteria.judge_metrics(good, scenario)["all"]
    keep = {"travel_fraction": "tangential_distance_m"}  # v is read from travel over its share
    for value, expected in ((inside, True), (outside, False)):
        metrics = dict(good, **{metric: value})
        if metric in keep:
            metrics[keep[metric]] = good[keep[metric]] / good[metric] * value
        verdict = criteria.judge_metrics(metrics, scenario)
        assert verdict[criterion] is expected, (metric, value, verdict)
        assert verdict["all"] is expected


def test_an_expect_table_tightens_but_never_loosens(tmp_path):
    text = resources.shipped_scenarios()["plain_wall_m8_50hz"].read_text(encoding="utf-8")
    body = text.split("[expect]")[0]
    path = tmp_path / "tight.toml"
    path.write_text(
        body + "[expect]\nsurface_error_in_max_m = { max = 5e-4 }\ncontact_count = { max = 10 }\n",
        encoding="utf-8",
    )
    tight = ph.load_scenario(path)
    metrics = dict(_passing(tight), surface_error_in_max_m=6e-4)
    assert not criteria.judge_metrics(metrics, tight)["on_surface"]  # tightened to 0.5 mm
    assert criteria.judge_metrics(dict(metrics, surface_error_in_max_m=4e-4), tight)["on_surface"]
    assert not criteria.judge_metrics(dict(metrics, contact_count=3), tight)["smooth"]  # not loosened


def test_no_path_along_the_surface_leaves_travel_and_stall_unjudged():
    scenario = ph.load_scenario("pullout_50hz")
    metrics = dict(_passing(scenario), travel_fraction=math.nan, stall_fraction=math.nan)
    verdict = criteria.judge_metrics(metrics, scenario)
    assert verdict["free"] and verdict["smooth"]


def test_the_walls_own_friction_raises_the_drag_allowance():
    scenario = ph.load_scenario("plain_wall_m8_50hz")
    metrics = dict(_passing(scenario), mean_tangential_hand_force_N=2.0)
    assert not criteria.judge_metrics(metrics, scenario)["free"]
    assert criteria.judge_metrics(dict(metrics, wall_friction_drag_N=0.6), scenario)["free"]

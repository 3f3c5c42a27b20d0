"""`indirect_robust` (the force-free penetration servo) and the rate estimators it builds on."""

import math

import numpy as np
import pytest

import passive_haptic as ph
from passive_haptic.device import velocity
from passive_haptic.control.controllers import ControlState, registry
from passive_haptic.sim.runner import make_controller
from tests.conftest import SCENARIO_DIR

PLAIN_WALLS = ("plain_wall_50hz.toml", "plain_wall_20hz.toml")


def _run(path, controller="indirect_robust", **overrides):
    s = ph.load_scenario(SCENARIO_DIR / path).with_overrides(overrides)
    return ph.run_scenario(s, controller=controller)


@pytest.fixture(scope="module")
def noisy_run():
    # Velocity noise at the top of the goal range, the worst F/T noise, a 1.5 s run.
    return _run(
        "plain_wall_50hz.toml",
        duration_s=1.5,
        seed=2,
        **{"device.velocity_noise_rad_per_s": 0.3, "device.ft_noise_N": 0.2},
    )


def test_indirect_robust_is_a_builtin():
    assert "indirect_robust" in registry.BUILTIN
    assert registry.get("indirect_robust").name == "indirect_robust"


def test_alpha_stays_in_unit_interval(noisy_run):
    alpha = noisy_run.recording["alpha"]
    assert np.all(alpha >= 0.0) and np.all(alpha <= 1.0)
    # And the law does act: α falls far below 1 in contact.
    inside = np.any(noisy_run.recording["desired_force_N"] != 0.0, axis=1)
    assert np.median(alpha[inside]) < 1e-2


def test_brake_energy_is_never_positive(noisy_run):
    assert np.all(np.diff(noisy_run.recording["brake_energy_J"]) <= 1e-12)
    assert noisy_run.metrics["brake_energy_J"] <= 0.0


def _states(result):
    """The ControlStates the law saw, rebuilt from a recording (Fc as recorded)."""
    rec, s = result.recording, result.scenario
    nx, ny = s.wall.normal
    px, py = s.wall.point_m
    states = []
    for k in range(rec.n):
        st = ControlState(s.control_period_s)
        st.t_s = float(rec["t_s"][k])
        st.fd_x, st.fd_y = (float(v) for v in rec["desired_force_N"][k])
        st.in_wall = bool(st.fd_x or st.fd_y)
        st.nd_x, st.nd_y = nx, ny
        st.v_x, st.v_y = (float(v) for v in rec["handle_vel_est_m_per_s"][k])
        st.fh_x, st.fh_y = (float(v) for v in rec["hand_force_meas_N"][k])
        st.shaft_rate_rad_per_s[:] = rec["shaft_rate_est_rad_per_s"][k]
        st.fc_x, st.fc_y = (float(v) for v in rec["control_force_N"][k])
        st.region = int(rec["region"][k])
        xm, ym = (float(v) for v in rec["handle_pos_meas_m"][k])
        st.x_meas_m, st.y_meas_m = xm, ym
        st.gap_m = nx * (xm - px) + ny * (ym - py)
        states.append(st)
    return states


def test_alpha_ignores_the_hand_force_magnitude(noisy_run):
    # Same signs, ten times the F/T reading: the passive constraint's stick-mode signs (hence
    # Fc) are unchanged, and the law must give the same α tick for tick.
    states = _states(noisy_run)
    plain = make_controller(noisy_run.scenario, "indirect_robust")
    scaled = make_controller(noisy_run.scenario, "indirect_robust")
    a = [plain.alpha(st) for st in states]
    b = []
    for st in states:
        st.fh_x, st.fh_y = 10.0 * st.fh_x, 10.0 * st.fh_y
        b.append(scaled.alpha(st))
    assert a == b
    # Replaying the recorded states reproduces the run's α (the replay is the law).
    assert np.array_equal(np.array(a), noisy_run.recording["alpha"])


@pytest.mark.parametrize("path", PLAIN_WALLS)
def test_goal_criteria_hold_on_shipped_plain_wall_seed0(path):
    # Issue 10 §3 per run, against no control on the same scenario and seed (4 s each).
    ours = _run(path).metrics
    none = _run(path, controller="none").metrics
    assert ours["contact_count"] <= 2
    assert ours["passivity_min_J"] >= 0.0
    assert ours["stick_fraction"][1] < 0.2
    assert ours["tangential_distance_m"] >= 0.9 * none["tangential_distance_m"]
    assert ours["steady_penetration_m"] <= none["max_penetration_m"]
    assert ours["max_penetration_m"] <= 1.1 * none["max_penetration_m"] + 1e-4
    # Not the probe's failure: the handle is not sinking to the hand's reference depth.
    assert ours["steady_penetration_m"] < 0.5 * ph.load_scenario(SCENARIO_DIR / path).operator.depth_m


# --- rate estimators -------------------------------------------------------------------------

DT = 1e-3
QUANTUM = 2 * math.pi / 40000


def _quantize(y):
    return round(y / QUANTUM) * QUANTUM


def _track(est, signal, n):
    return np.array([est.update(_quantize(signal(k * DT))) for k in range(n)])


def test_filtered_difference_matches_the_runner_filter():
    from passive_haptic.device import sensors

    beta = sensors.filter_gain(50.0, DT)
    est = velocity.FilteredDifference(DT, 50.0)
    ys = [_quantize(0.3 * k * DT) for k in range(50)]
    w, prev = 0.0, ys[0]
    est.update(ys[0])
    for y in ys[1:]:
        w += beta * ((y - prev) / DT - w)
        prev = y
        assert est.update(y) == w


@pytest.mark.parametrize("rate", [0.02, 0.3, 3.0])
def test_foaw_ramp_has_small_bias_and_low_noise(rate):
    # 0.02 rad/s is one count per ~8 ticks (the long-window side: plain differencing jumps
    # between 0 and 157 rad/s·count); 3 rad/s is ~19 counts per tick (short windows).
    est = velocity.FOAW(DT, band=QUANTUM, max_window=16)
    out = _track(est, lambda t: rate * t, 400)[50:]
    assert abs(out.mean() - rate) < 0.1 * rate + 1e-3
    # Raw backward difference would have a spread of ~QUANTUM/DT = 0.16 rad/s.
    assert out.std() < 0.3 * QUANTUM / DT


def test_foaw_window_is_long_when_slow_and_short_when_fast():
    slow = velocity.FOAW(DT, band=QUANTUM, max_window=16)
    _track(slow, lambda t: 0.02 * t, 100)
    fast = velocity.FOAW(DT, band=QUANTUM, max_window=16)
    _track(fast, lambda t: 0.5 * math.sin(2 * math.pi * 20 * t), 100)
    assert slow.window == 16
    assert fast.window < 16


def test_foaw_follows_a_sine_with_little_lag():
    f, amp = 2.0, 0.05  # peak rate 0.63 rad/s
    est = velocity.FOAW(DT, band=QUANTUM, max_window=16)
    out = _track(est, lambda t: amp * math.sin(2 * math.pi * f * t), 1000)
    t = np.arange(1000) * DT
    true = amp * 2 * math.pi * f * np.cos(2 * math.pi * f * t)
    err = out[100:] - true[100:]
    assert np.sqrt(np.mean(err**2)) < 0.1 * amp * 2 * math.pi * f


def test_levant_converges_on_a_quantized_ramp():
    est = velocity.Levant(DT, accel_bound=50.0)
    out = _track(est, lambda t: 0.4 * t, 2000)
    assert abs(out[1000:].mean() - 0.4) < 0.02


def test_make_rejects_an_unknown_estimator():
    with pytest.raises(ValueError, match="unknown velocity estimator"):
        velocity.make("kalman", DT)

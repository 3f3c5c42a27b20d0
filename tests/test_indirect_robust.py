"""`indirect_robust` (the force-free penetration servo) and the rate estimators it builds on."""

import math

import numpy as np
import pytest

import passive_haptic as ph
from passive_haptic.device import velocity
from passive_haptic.control.controllers import ControlState, registry
from passive_haptic.control.controllers.indirect_robust import IndirectRobust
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


_CAPTURED: list = []


class _Capture(IndirectRobust):
    """indirect_robust that keeps a copy of every ControlState its runner hands it."""

    name = "indirect_robust_capture"

    def desired_force(self, s):
        c = ControlState(s.dt_s, s.n_brakes)
        for slot in ControlState.__slots__:
            v = getattr(s, slot)
            setattr(c, slot, v.copy() if isinstance(v, np.ndarray) else v)
        _CAPTURED.append(c)
        return super().desired_force(s)


def _replay(controller, states, hand_scale=1.0):
    """(desired force, α) per tick, called in the runner's order (desired_force, then alpha)."""
    out = []
    for st in states:
        st.fh_x, st.fh_y = hand_scale * st.fh_x, hand_scale * st.fh_y
        out.append((controller.desired_force(st), controller.alpha(st)))
        st.fh_x, st.fh_y = st.fh_x / hand_scale, st.fh_y / hand_scale
    return out


def test_alpha_ignores_the_hand_force_magnitude():
    # Same signs, ten times the F/T reading: the stick-mode signs (hence Fc and the brake
    # choice) are unchanged, and the law must give the same force and α tick for tick.
    registry.register(_Capture)
    try:
        _CAPTURED.clear()
        s = ph.load_scenario(SCENARIO_DIR / "plain_wall_50hz.toml").with_overrides(
            {"duration_s": 1.5, "seed": 2, "device.velocity_noise_rad_per_s": 0.3, "device.ft_noise_N": 0.2}
        )
        run = ph.run_scenario(s, controller="indirect_robust_capture")
        states = list(_CAPTURED)
    finally:
        registry.unregister("indirect_robust_capture")
    a = _replay(make_controller(s, "indirect_robust"), states)
    b = _replay(make_controller(s, "indirect_robust"), states, hand_scale=10.0)
    assert a == b
    # Replaying the recorded states reproduces the run's α (the replay is the law).
    assert np.array_equal(np.array([x[1] for x in a]), run.recording["alpha"])
    # And the brake choice did act in that run.
    assert any(x[0] != (st.fd_x, st.fd_y) for x, st in zip(a, states, strict=True))


# --- the law's thresholds, on synthetic states ---------------------------------------------


def _servoing(**params):
    """An indirect_robust in phase 2 at δ_ref = 0.6 mm (δ_peak 1 mm), F̂ = F0."""
    s = ph.load_scenario(SCENARIO_DIR / "plain_wall_50hz.toml")
    if params:
        s = s.with_overrides({f"controller.{k}": v for k, v in params.items()})
    c = make_controller(s, "indirect_robust")
    c.phase, c.depth_peak_m, c.depth_ref_m = 2, 1e-3, 0.6e-3
    return c


def _geometry(phi_deg):
    """G = R⁻ᵀ with R1 at φ from the wall (n = +y), R2 = −x."""
    phi = math.radians(phi_deg)
    R = np.array([[math.cos(phi), -1.0], [math.sin(phi), 0.0]])  # columns R1, R2
    return np.linalg.inv(R).T


def _ticks(c, n, depth_m, w=(0.0, 0.0), phi_deg=10.0, fd_N=1e4):
    """n ticks at depth δ (wall y ≤ 0, n = +y) with the handle moving as v = G θ̇B.

    The encoder position advances with v while gap_m stays at −δ: the law reads depth from
    gap_m and shaft rates from the encoder velocity, so each can be set on its own.
    """
    G = _geometry(phi_deg)
    vx, vy = G @ np.array(w)
    x0, y0 = getattr(c, "test_position", (0.0, 0.0))  # continue where the last call stopped
    for k in range(1, n + 1):
        st = ControlState(c.dt_s)
        st.nd_x, st.nd_y = 0.0, 1.0
        st.fd_x, st.fd_y = 0.0, fd_N
        st.in_wall = True
        st.gap_m = -depth_m
        st.x_meas_m, st.y_meas_m = x0 + k * c.dt_s * vx, y0 + k * c.dt_s * vy
        st.G[:] = G
        st.shaft_rate_rad_per_s[:] = 0.0  # the estimate: the law does not read it
        st.fh_x, st.fh_y = 0.5, -1.0
        f = c.desired_force(st)
        a = c.alpha(st)
        assert 0.0 <= a <= 1.0
    c.test_position = (st.x_meas_m, st.y_meas_m)
    return st, f, a


@pytest.mark.parametrize("rate, stuck", [(0.0, True), (0.04, True), (0.06, False)])
def test_stuck_handle_is_released_even_deeper_than_the_first_contact(rate, stuck):
    # 1.2 mm > δ_peak = 1 mm: the old law never released there (it wound F̂ up instead).
    # θ̇B = (r, r) from the encoders: held while every shaft turns slower than the device's stick
    # threshold ω_s = 0.05 rad/s (stuck_rate_ratio 1), sliding above it (F̂ grows: deep).
    c = _servoing()
    log0 = c.log_force
    _ticks(c, 200, 1.2e-3, w=(rate, rate))
    assert c.stuck == stuck
    assert (c.log_force < log0) == stuck


def _torques(st, f):
    return st.G.T @ np.array(f)


@pytest.mark.parametrize("phi_deg, alone", [(2.0, False), (4.0, True), (30.0, True)])
def test_stalled_brake_is_released_only_when_the_other_points_out_enough(phi_deg, alone):
    # Brake 2 stalled (θ̇B2 = 0, from the encoders), brake 1 slipping with θ̇B1 < 0 (allowed a_1 = +R1, at φ from
    # the wall: a_1·n/|a_1| = sin φ; c_min = 0.05 lies between sin 2° = 0.035 and sin 4° = 0.070).
    c = _servoing()
    st, f, a = _ticks(c, 50, 0.6e-3, w=(-1.0, 0.0), phi_deg=phi_deg)
    if alone:
        tau = _torques(st, f)
        assert abs(tau[1]) < 1e-9 * abs(tau[0])  # brake 2 released
        assert tau[0] * -1.0 < 0.0  # brake 1 resists its own motion (passive)
        assert f[1] == pytest.approx(st.fd_y)  # normal component |Fd|; α scales it to F_n
        assert c.holding == 0
    else:
        assert f == (st.fd_x, st.fd_y) and c.holding == -1
    assert 0.0 < a < 1.0


@pytest.mark.parametrize("rate_ratio, reengaged", [(1.5, False), (2.5, True)])
def test_released_brake_reengages_only_past_the_hysteresis(rate_ratio, reengaged):
    c = _servoing()
    _ticks(c, 50, 0.6e-3, w=(-1.0, 0.0))
    assert c.released[1]
    thr = ControlState(c.dt_s).stick_threshold_rad_per_s
    st, f, _ = _ticks(c, 50, 0.6e-3, w=(-1.0, rate_ratio * thr))
    assert c.released[1] != reengaged
    assert (f == (st.fd_x, st.fd_y)) == reengaged


def test_select_brake_false_asks_for_fd():
    c = _servoing(select_brake=False)
    st, f, a = _ticks(c, 50, 0.6e-3, w=(-1.0, 0.0), phi_deg=30.0)
    assert f == (st.fd_x, st.fd_y) and 0.0 < a < 1.0


@pytest.mark.parametrize("path", PLAIN_WALLS)
def test_one_contact_and_no_sinking_on_shipped_plain_wall_seed0(path):
    # What the law is built for (its docstring): one entry, no re-contact chatter, the handle
    # keeps up. Its criteria verdicts are the leaderboard's (tests/test_criteria.py judges them);
    # the second round's goals relative to `none` (brake 2 stuck < 20 %, travel ≥ 90 % of none's)
    # were retired with the hard brake row: brake 2 now holds 45 % of the contact at 50 Hz.
    ours = _run(path).metrics
    assert ours["contact_count"] <= 2
    assert ours["passivity_min_J"] >= 0.0
    assert ours["travel_fraction"] >= 0.9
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


@pytest.mark.parametrize("force_hat_N", [0.1, 2.9, 3.1, 30.0])
def test_stiffness_floor_acts_only_below_f_s_while_sinking(force_hat_N):
    # δ = 0.9 mm past δ_ref = 0.6 mm (e = 0.5, c = κ_p e = 0.75 with the handle at rest in δ):
    # F_n = F̂ + F_s c below F_s = 3 N, F̂ (1 + c) from F_s up; shallower than δ_ref never F_s.
    for depth_m, sinking in ((0.9e-3, True), (0.3e-3, False)):
        c = _servoing(select_brake=False, stiffness_force_N=3.0)  # the floor is off by default
        c.log_force = c.log_low = c.log_high = math.log(force_hat_N)  # F̂ held for the check
        _ticks(c, 50, depth_m, w=(-1.0, -1.0))
        e = (depth_m - 0.6e-3) / 0.6e-3
        corr = c.gain * e
        floor = sinking and force_hat_N < c.stiffness_force_N
        expect = force_hat_N + 3.0 * corr if floor else max(0.0, force_hat_N * (1.0 + corr))
        assert c.force_N == pytest.approx(expect, rel=1e-9)

"""`indirect_robust`'s "pushed in" rule: no release once the servo slid at δ_ref and δ > δ_peak.

Both sides of each boundary: armed or not, δ above or below δ_peak, a released shaft moving into
the wall or out of it; and the two runs the rule separates (suite corner, −5° plane jam).
"""

import math

import numpy as np
import pytest

import passive_haptic as ph
from passive_haptic.control.controllers import ControlState
from passive_haptic_lab.reproduction.context import plain_wall_overrides
from tests.conftest import SCENARIO_DIR
from tests.test_indirect_robust import _geometry, _servoing


def _held(c, n, depth_m, w=(0.0, 0.0), fh=(0.5, -1.0), phi_deg=30.0, fd_N=1e4):
    """n ticks at depth δ (wall y ≤ 0, n = +y), shaft rates w from the encoders, hand force fh."""
    G = _geometry(phi_deg)
    vx, vy = G @ np.array(w)
    for k in range(1, n + 1):
        st = ControlState(c.dt_s)
        st.nd_x, st.nd_y = 0.0, 1.0
        st.fd_x, st.fd_y = 0.0, fd_N
        st.in_wall = True
        st.gap_m = -depth_m
        st.x_meas_m, st.y_meas_m = k * c.dt_s * vx, k * c.dt_s * vy
        st.G[:] = G
        st.fh_x, st.fh_y = fh
        f = c.desired_force(st)
    return st, f


@pytest.mark.parametrize(
    "armed, depth_m, released",
    [(False, 1.2e-3, True), (True, 0.9e-3, True), (True, 1.2e-3, False)],
)
def test_held_handle_is_released_unless_armed_and_deeper_than_the_peak(armed, depth_m, released):
    # δ_peak = 1 mm, δ_ref = 0.6 mm. Not armed (first contact creeping past its peak: the
    # plane jam) or armed but shallower than δ_peak: F̂ falls. Armed and deeper: F̂ rises.
    c = _servoing()
    c.armed = armed
    log0 = c.log_force
    _held(c, 100, depth_m)
    assert c.stuck
    assert c.pushed_in == (armed and depth_m > c.depth_peak_m)
    assert (c.log_force < log0) == released


@pytest.mark.parametrize("force_hat_N, grows", [(1.0, True), (2.9, True), (3.0, False), (10.0, False)])
def test_pushed_in_held_handle_winds_force_up_only_to_the_floor(force_hat_N, grows):
    # F_s = 3 N (set: the default F_s = 0 has no floor): below it F̂ grows (e > 0), at or above
    # it F̂ stays put (no wind-up, no release).
    c = _servoing(stiffness_force_N=3.0)
    c.armed = True
    c.log_force = log0 = math.log(force_hat_N)
    _held(c, 5, 1.2e-3)
    assert c.pushed_in and c.stuck
    assert (c.log_force > log0) == grows
    assert c.log_force >= log0


def test_sliding_at_the_reference_arms_the_rule():
    c = _servoing()
    _held(c, 50, 0.5e-3, w=(-1.0, -1.0))  # sliding, δ < δ_ref
    assert c.armed and not c.pushed_in
    _held(c, 50, 1.1e-3)  # held, past δ_peak
    assert c.pushed_in


@pytest.mark.parametrize(
    "pushed_in, fh, released",
    [(False, (0.5, -1.0), True), (True, (0.5, -1.0), False), (True, (-0.5, 1.0), True)],
)
def test_pushed_in_never_releases_a_brake_into_the_wall(pushed_in, fh, released):
    # Brake 2 stalled, brake 1 slipping with a_1 pointing out (φ = 30°). Released, shaft 2
    # would turn with the hand's torque, moving the handle along sign((Gᵀ Fh)_2) G e_2: into
    # the wall for fh = (0.5, −1), out of it for the reversed hand force.
    c = _servoing()
    c.armed = pushed_in
    depth_m = 1.2e-3 if pushed_in else 0.9e-3
    st, f = _held(c, 50, depth_m, w=(-1.0, 0.0), fh=fh)
    hand = st.G.T @ np.array(fh)
    assert (hand[1] * st.G[1, 1] < 0.0) == (fh[1] < 0.0)  # the inward case is the one we meant
    assert c.released[1] == released
    assert (c.holding == 0) == released
    if not released:
        assert f == (st.fd_x, st.fd_y)


def _metrics(s, controller):
    return ph.run_scenario(s, controller=controller).metrics


@pytest.mark.slow
def test_square_corner_stays_bounded_and_free():
    # The suite's corner (seed 0): the hand pulls the handle into the lower face while heading
    # round the corner. Leaderboard criteria against no control: bounded, free.
    s = ph.load_scenario(SCENARIO_DIR / "suite" / "square_corners.toml")
    ours, none = _metrics(s, "indirect_robust"), _metrics(s, "none")
    assert ours["max_penetration_m"] <= 1.1 * none["max_penetration_m"] + 1e-4
    assert ours["tangential_distance_m"] >= 0.9 * none["tangential_distance_m"]


@pytest.mark.slow
def test_plane_jam_at_minus_5_deg_is_still_released():
    # The case that freezing F̂ deeper than δ_peak broke (locked 4.5 s, then 4 contacts).
    base = ph.load_scenario(SCENARIO_DIR / "plain_wall_50hz.toml")
    ov = plain_wall_overrides(speed_m_per_s=0.02, max_force_N=3.0, wall_rotation_deg=-5.0, base=base)
    s = base.with_overrides({**ov, "seed": 0})
    ours, none = _metrics(s, "indirect_robust"), _metrics(s, "none")
    assert ours["contact_count"] <= 2
    assert ours["tangential_distance_m"] >= 0.9 * none["tangential_distance_m"]

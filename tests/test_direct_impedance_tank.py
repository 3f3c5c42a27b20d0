"""`direct_impedance`'s energy tank: the bound on both sides, the observer it keeps ≥ 0, the anchor,
and the damping threshold below which cancelling the hand force is active (1-DOF cases)."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from passive_haptic.control.controllers.energy_tank import EnergyTank
from tests.test_direct_impedance import DREF, KS, _controller, _state

DT = 1e-3


@pytest.mark.parametrize(
    "level, fc_n, v_n, expected",
    [
        (1e-3, 1e4, -0.01, 1.0),  # moving in: the command can only fill the tank
        (1e-3, -5.0, 0.01, 1.0),  # nothing displayable outward: no drain
        (1e-3, 1e4, 0.0, 1.0),  # at rest
        (1.0, 1e4, 0.01, 1.0),  # room (1 J) above the drain at α = 1 (0.1 J)
        (0.05 + 1e-4, 1e4, 0.01, 0.5),  # room 0.05 J, drain 0.1 J: half
        (1e-4, 1e4, 0.01, 0.0),  # at the reserve
        (-1e-3, 1e4, 0.01, 0.0),  # below it
    ],
)
def test_tank_bound_on_both_sides_of_the_reserve(level, fc_n, v_n, expected):
    tank = EnergyTank(DT, reserve_J=1e-4)
    tank.level_J = level
    assert tank.alpha_max(fc_n, v_n) == pytest.approx(expected)


def test_tank_books_last_ticks_force_over_this_ticks_displacement():
    tank = EnergyTank(DT, reserve_J=0.0)
    tank.commit(alpha=0.5, fc_n_N=4.0)  # f = −2 N
    assert tank.observe(-1e-3) == pytest.approx(2e-3)  # 1 mm in under 2 N outward: +2 mJ
    assert tank.observe(5e-4) == pytest.approx(1e-3)  # 0.5 mm out: −1 mJ


def _run(ctrl, depths, fh_n=-2.0, fc_n=1e4):
    """Drive the controller along a prescribed 1-DOF path; v̂ is the exact next step (a perfect
    prediction). Returns the observer W(k) = Σ f(k−1) Δx_n(k) and the α's."""
    w, f_prev, ws, alphas = 0.0, 0.0, [], []
    for k in range(len(depths) - 1):
        v_n = -(depths[k + 1] - depths[k]) / DT  # outward = shallower
        s = _state(v_n, depths[k], fh_n, fc_n)
        if k:
            w += f_prev * (-(depths[k] - depths[k - 1]))
        a = ctrl.alpha(s)
        f_prev = -a * fc_n
        ws.append(w)
        alphas.append(a)
    return np.array(ws), np.array(alphas)


@settings(max_examples=40, deadline=None)
@given(st.lists(st.floats(-2e-5, 2e-5), min_size=20, max_size=200))
def test_observer_never_negative_with_the_tank_when_the_prediction_is_exact(steps):
    depths = np.clip(1e-3 + np.cumsum([0.0] + steps), 1e-4, None)
    ws, alphas = _run(_controller(tank=True, reserve=0.0), depths)
    assert ws.min() >= -1e-12
    assert np.all((alphas >= 0.0) & (alphas <= 1.0))


def test_without_the_tank_the_same_return_is_active():
    # In 1 mm with the hand cancelled, then back out 1.5 mm: the law alone pushes out with energy
    # it never absorbed; the tank stops at the booked energy.
    depths = np.r_[np.linspace(5e-4, 1.5e-3, 50), np.linspace(1.5e-3, 0.0, 150)]
    ws_off, _ = _run(_controller(tank=False), depths)
    ws_on, a_on = _run(_controller(tank=True, reserve=0.0), depths)
    assert ws_off.min() < -1e-4
    assert ws_on.min() >= -1e-12
    assert a_on[-1] == 0.0  # the tank is empty by then: nothing displayed on the way out


def test_tank_bound_leaves_the_impedance_alone_while_the_handle_moves_in():
    # (With the anchor on, the spring's rest depth still follows the tank; here it is off.)
    ctrl_on, ctrl_off = _controller(tank=True, anchor=False), _controller(tank=False)
    for depth in np.linspace(5e-4, 1.5e-3, 20):
        s = _state(-0.01, depth, -2.0, 1e4)
        assert ctrl_on.alpha(s) == pytest.approx(ctrl_off.alpha(s))


@pytest.mark.parametrize("room", [0.0, 1e-6, 1e-4, 1.0])
def test_anchor_is_where_the_tank_can_pay_the_return(room):
    ctrl = _controller(tank=True, reserve=1e-4)
    ctrl.tank.level_J = 1e-4 + room
    depth, push = 3e-3, 2.0
    s = _state(0.0, depth, -push, 1e4)
    anchor = ctrl.anchor_depth_m(s, depth)
    assert DREF <= anchor <= depth
    x = depth - anchor
    if anchor > DREF:  # the cost of the return equals what is in the tank
        assert push * x + 0.5 * KS * x * x == pytest.approx(room, rel=1e-9, abs=1e-15)
    else:  # enough for the whole way back to δ_ref
        assert push * x + 0.5 * KS * x * x <= room
    assert (anchor == depth) == (room == 0.0)


def _cycle_energy(b, b_hand, k_hand=300.0, amp=2e-4, freq_hz=5.0, depth0=1e-3):
    """Observer energy of one normal ripple under the pure law (no tank, α unclipped), the hand a
    spring-damper pushing in, its force read exactly by the F/T sensor."""
    ctrl = _controller(b=b, tank=False)
    n = int(round(1.0 / freq_hz / DT))
    t = np.arange(n + 1) * DT
    depth = depth0 + amp * np.sin(2 * math.pi * freq_hz * t)
    rate = np.gradient(depth, DT)
    w, f_prev = 0.0, 0.0
    for k in range(n + 1):
        v_n = -rate[k]
        fh_n = -(k_hand * (5e-3 - depth[k])) - b_hand * v_n  # hand pushes in, damps motion
        s = _state(v_n, depth[k], fh_n, 1e4)
        if k:
            w += f_prev * v_n * DT
        a = ctrl.alpha(s)
        f_prev = -a * 1e4
    return w


@pytest.mark.parametrize("b, sign", [(10.0, -1), (30.0, 1), (60.0, 1)])
def test_cancelling_the_hand_is_active_unless_b_exceeds_the_hands_damping(b, sign):
    # Over a closed ripple the spring terms cancel and W ≈ (b − b_h) ∮ v² dt: the law displays
    # −Fh·n, i.e. it undoes the hand's own damping b_h = 20 N·s/m.
    w = _cycle_energy(b, b_hand=20.0)
    assert math.copysign(1.0, w) == sign


def _cycle_energy_cancel(b, b_hand, cancel):
    """As `_cycle_energy`, with the law cancelling either the raw F/T reading or its low-passed push."""
    ctrl = _controller(b=b, tank=False, cancel=cancel)
    n = int(round(1.0 / 5.0 / DT))
    t = np.arange(n + 1) * DT
    depth = 1e-3 + 2e-4 * np.sin(2 * math.pi * 5.0 * t)
    rate = np.gradient(depth, DT)
    w, f_prev = 0.0, 0.0
    for k in range(n + 1):
        v_n = -rate[k]
        fh_n = -(300.0 * (5e-3 - depth[k])) - b_hand * v_n
        s = _state(v_n, depth[k], fh_n, 1e4)
        if k:
            w += f_prev * v_n * DT
        f_prev = -ctrl.alpha(s) * 1e4
    return w


def test_cancelling_the_filtered_push_leaves_the_hands_damping_to_the_hand():
    # b = 10 N·s/m below the hand's 20: cancelling the raw reading is active over a ripple, the
    # low-passed push (the default) is not: the hand's damping force is no longer undone.
    assert _cycle_energy_cancel(10.0, 20.0, "raw") < 0.0
    assert _cycle_energy_cancel(10.0, 20.0, "filtered") > 0.0

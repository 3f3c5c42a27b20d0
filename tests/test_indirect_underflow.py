"""Eq. 24 where v·fc1·Wc underflows to 0.0: the limit K/(v fc1 Wc) → +∞ gives α = 1, not a
ZeroDivisionError (found by `passive-haptic map disc_convex`: k = 1e4 N/m, 50 Hz, every seed).
Both sides of the boundary: a product that stays positive scales α as before."""

import passive_haptic as ph
from passive_haptic.control.controllers import ControlState
from passive_haptic.sim import setup


def _indirect(W_J):
    scenario = ph.load_scenario("disc_convex").with_overrides({"controller.kind": "indirect"})
    ctrl = setup.make_controller(scenario)
    ctrl.reset()
    ctrl.W_J, ctrl.alpha_prev, ctrl.fc1_prev_N = W_J, 1.0, 0.0
    return ctrl


def _state(v_n, fc_n):
    s = ControlState(1e-3)
    s.nd_x, s.nd_y = 0.0, -1.0
    s.v_x, s.v_y = 0.0, -v_n  # v = v·n_d
    s.fc_x, s.fc_y = 0.0, fc_n  # fc1 = −Fc·n_d = fc_n
    return s


def test_an_underflowing_denominator_gives_alpha_one():
    ctrl = _indirect(W_J=-1e-200)
    power = 1e-160 * -1e-160  # v fc1 < 0 and tiny
    assert power == 0.0 or power * -1e-200 == 0.0
    alpha = ctrl.alpha(_state(1e-160, -1e-160))
    assert alpha == 1.0


def test_a_finite_denominator_still_scales_alpha():
    ctrl = _indirect(W_J=-1.0)
    v, fc1 = 0.01, -1e4  # v fc1 = −100 W; Wc ≈ −1 J: K / 100 < 1 for the shipped K
    alpha = ctrl.alpha(_state(v, fc1))
    assert 0.0 <= alpha < 1.0

"""`direct_impedance`: the law's invariants, its promised impedance, and CI guards."""

from types import SimpleNamespace

import numpy as np
import pytest

import passive_haptic as ph
from passive_haptic.control.controllers import ControlState, DeviceFacts
from passive_haptic.control.controllers.direct_impedance import DirectImpedance
from tests.conftest import SCENARIO_DIR

B, KS, DREF = 20.0, 300.0, 5e-4


def _controller(b=B, ks=KS, dref=DREF, tank=False, reserve=1e-4, anchor=True, cancel="raw"):
    """The impedance law alone on explicit constants: the F/T reading cancelled as it is, no
    control-rate wall and no full-brake first contact (these unit tests call only alpha()), and
    brakes that never saturate (1e9 N·m), so α Fc is what the brakes display."""
    p = SimpleNamespace(
        local_contact=False,
        first_contact_brake=False,
        cancel_hand_force=cancel,
        push_filter_ratio=11.0,
        reference_depth_counts=8.0,
        stiffness_ratio=1.0,
        damping_time_ratio=5.0,
        normal_damping_N_s_per_m=b,
        normal_stiffness_N_per_m=ks,
        reference_depth_m=dref,
        impedance_energy_tank=tank,
        tank_reserve_counts=1.0,
        tank_reserve_J=reserve,
        tank_anchor=anchor,
    )
    ctrl = DirectImpedance(p, 1e-3, 0.02)
    ctrl.bind(DeviceFacts(brake_max_torque_N_m=1e9))
    return ctrl


def _state(v_n, depth, fh_n, fc_n, fh_t=0.0, n=(0.0, -1.0)):
    """A 1-DOF contact along the outward normal n (tangent t = (−n_y, n_x))."""
    s = ControlState(1e-3)
    nx, ny = n
    tx, ty = -ny, nx
    s.nd_x, s.nd_y = nx, ny
    s.in_wall = True
    s.fd_x, s.fd_y = 1e4 * nx, 1e4 * ny
    s.fc_x, s.fc_y = fc_n * nx, fc_n * ny
    s.v_x, s.v_y = v_n * nx, v_n * ny
    s.fh_x, s.fh_y = fh_n * nx + fh_t * tx, fh_n * ny + fh_t * ty
    s.gap_m = -depth
    s.x_meas_m, s.y_meas_m = -depth * nx, -depth * ny  # surface through the origin
    return s


@pytest.mark.parametrize(
    "v_n, depth, n",
    [
        (0.0, DREF, (0.0, -1.0)),
        (-0.01, 1e-3, (0.0, -1.0)),
        (0.004, 2e-4, (0.6, -0.8)),
        (0.0, 2e-3, (-0.8, 0.6)),
    ],
)
def test_normal_resultant_is_the_promised_impedance_when_alpha_is_unclipped(v_n, depth, n):
    ctrl = _controller()
    s = _state(v_n, depth, fh_n=-2.0, fc_n=1e4, fh_t=1.5, n=n)
    alpha = ctrl.alpha(s)
    assert 0.0 < alpha < 1.0
    resultant_n = (s.fh_x + alpha * s.fc_x) * n[0] + (s.fh_y + alpha * s.fc_y) * n[1]
    assert resultant_n == pytest.approx(-B * v_n + KS * (depth - DREF), abs=1e-9)


def test_spring_pushes_out_when_deeper_than_the_reference():
    ctrl = _controller(b=0.0)
    deep = ctrl.alpha(_state(0.0, 2 * DREF, -2.0, 1e4))
    shallow = ctrl.alpha(_state(0.0, 0.5 * DREF, -2.0, 1e4))
    assert deep > shallow  # deeper: more outward force (a positive stiffness)


@pytest.mark.parametrize("fh_n, v_n", [(5.0, 0.0), (-1e6, 0.0), (-2.0, 10.0), (-2.0, -10.0)])
def test_alpha_stays_in_unit_interval(fh_n, v_n):
    a = _controller().alpha(_state(v_n, 1e-3, fh_n, 1e4))
    assert 0.0 <= a <= 1.0


def test_alpha_is_held_when_nothing_is_displayable_and_one_outside_the_wall():
    ctrl = _controller()
    a = ctrl.alpha(_state(0.0, 1e-3, -2.0, 1e4))
    assert ctrl.alpha(_state(0.0, 1e-3, -2.0, 0.0)) == a
    s = _state(0.0, -1e-3, -2.0, 0.0)
    s.in_wall = False
    assert ctrl.alpha(s) == 1.0


def _none_and_impedance(name):
    base = ph.load_scenario(SCENARIO_DIR / f"{name}.toml").with_overrides({"seed": 0})
    return (
        ph.run_scenario(base, controller="none").metrics,
        ph.run_scenario(base, controller="direct_impedance"),
    )


@pytest.mark.slow
@pytest.mark.parametrize("name", ["plain_wall_50hz", "plain_wall_20hz"])
def test_goal_criteria_on_shipped_plain_wall_seed_0(name):
    ref, run = _none_and_impedance(name)
    m = run.metrics
    assert run.scenario.duration_s <= 4.0
    assert m["contact_count"] <= 2
    assert m["brake_energy_J"] <= 0.0
    assert m["stick_fraction"][1] < 0.2
    assert m["tangential_distance_m"] >= 0.9 * ref["tangential_distance_m"]
    assert m["steady_penetration_m"] <= ref["max_penetration_m"]
    assert m["max_penetration_m"] <= 1.1 * ref["max_penetration_m"] + 1e-4
    # Passivity ≥ 0 at both rates since the energy tank (before it: −1.8 mJ at 20 Hz, where the
    # spring returned the handle from the 2.4 mm first contact to δ_ref with energy never absorbed).
    assert m["passivity_min_J"] >= 0.0
    alpha = run.recording["alpha"]
    assert np.all((alpha >= 0.0) & (alpha <= 1.0))

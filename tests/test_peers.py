"""`sdof` and `band`: the peers' rules on hand-built states, and physics invariants in a run."""

import numpy as np
import pytest

import passive_haptic as ph
from passive_haptic.control.controllers import ControlState, registry
from passive_haptic.control.controllers.band import Band, normal_brake
from passive_haptic.control.controllers.sdof import SDOF, brake_torques, handle_force, line_alignment
from tests.conftest import SCENARIO_DIR


def _state(G=((0.3, 0.05), (0.1, 0.25)), gap=-2e-4, fd=(0.0, -2e3), fh=(0.5, 2.0), w=(0.0, 0.0)):
    s = ControlState(1e-3)
    s.G[:] = G
    s.nd_x, s.nd_y = 0.0, -1.0
    s.gap_m = gap
    s.fd_x, s.fd_y = fd
    s.in_wall = fd != (0.0, 0.0)
    s.fh_x, s.fh_y = fh
    s.shaft_rate_rad_per_s[:] = w
    return s


def _params(**kw):
    from types import SimpleNamespace

    return SimpleNamespace(**({"sdof_band_width_m": 1e-3, "lock_torque_N_m": 1.0, "band_depth_m": 1e-3} | kw))


def test_sdof_locks_the_brake_whose_free_line_is_most_tangent_with_the_lock_torque():
    s = _state()
    ctrl = SDOF(_params(), 1e-3, 0.02)
    fx, fy = ctrl.desired_force(s)
    t = brake_torques(s, fx, fy)
    i = ctrl.locked
    j = 1 - i
    assert line_alignment(s, j) <= line_alignment(s, i)
    assert abs(t[i]) == pytest.approx(1.0)
    # stick mode: the lock opposes the hand's torque on that shaft (passive constraint)
    assert t[i] * brake_torques(s, s.fh_x, s.fh_y)[i] < 0.0


def test_sdof_acts_only_within_the_band():
    ctrl = SDOF(_params(), 1e-3, 0.02)
    s = _state(gap=2e-3, fd=(0.0, 0.0))
    assert ctrl.desired_force(s) == (0.0, 0.0)
    assert ctrl.locked == -1


def test_band_uses_one_brake_with_the_normal_component_of_fd():
    s = _state(gap=-5e-4)
    fx, fy = Band(_params(), 1e-3, 0.02).desired_force(s)
    t = brake_torques(s, fx, fy)
    i = normal_brake(s)
    assert abs(t[1 - i]) < 1e-9 * abs(t[i])
    assert fx * s.fd_x + fy * s.fd_y == pytest.approx(s.fd_x**2 + s.fd_y**2)


def test_band_renders_fd_deeper_than_the_band():
    s = _state(gap=-3e-3)
    assert Band(_params(), 1e-3, 0.02).desired_force(s) == (s.fd_x, s.fd_y)


def test_handle_force_inverts_brake_torques():
    s = _state()
    assert brake_torques(s, *handle_force(s, 0.3, -0.7)) == pytest.approx((0.3, -0.7))


@pytest.mark.parametrize("kind", ["sdof", "band"])
def test_peer_run_keeps_alpha_in_unit_interval_and_brake_energy_nonpositive(kind):
    assert kind in registry.BUILTIN
    s = ph.load_scenario(SCENARIO_DIR / "plain_wall_50hz.toml").with_overrides({"duration_s": 1.5})
    r = ph.run_scenario(s, controller=kind)
    alpha = r.recording["alpha"]
    assert np.all((alpha >= 0.0) & (alpha <= 1.0))
    assert r.metrics["brake_energy_J"] <= 0.0
    assert r.metrics["max_penetration_m"] < 5e-3

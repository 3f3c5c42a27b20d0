"""The extensions' shared helpers: the wall at the control rate, the handle's encoder count, and
the device facts a controller is built with."""

import math

import pytest

import passive_haptic as ph
from passive_haptic.control.controllers import ControlState, DeviceFacts
from passive_haptic.control.controllers.local_contact import normal_count_m, wall_at_control_rate
from passive_haptic.sim.setup import make_controller


def _state(gap_m, in_wall, fd=(0.0, 0.0)):
    s = ControlState(1e-3)
    s.gap_m, s.in_wall = gap_m, in_wall
    s.fd_x, s.fd_y = fd
    s.nd_x, s.nd_y = 0.0, -1.0
    return s


@pytest.mark.parametrize(
    "gap_m, in_wall, expected",
    [
        (-1e-4, False, (0.0, -1e7 * 1e-4, True)),  # encoders inside, VE sample still outside
        (-1e-4, True, (0.0, -5.0, True)),  # both inside: the VE's held Fd
        (1e-4, True, (0.0, 0.0, False)),  # the handle left, the VE still holds a sample inside
        (0.0, False, (0.0, 0.0, False)),  # on the surface: outside
    ],
)
def test_the_wall_is_where_the_encoders_put_it(gap_m, in_wall, expected):
    fx, fy, inside = wall_at_control_rate(_state(gap_m, in_wall, fd=(0.0, -5.0)), 1e7)
    assert (fx, fy, inside) == pytest.approx(expected)


def test_one_count_along_the_normal_is_the_largest_brake_column():
    s = _state(-1e-4, True)
    s.G[:] = [[0.1, 0.3], [-0.2, 0.05]]  # n = (0, −1): |n·G e_i| = 0.2, 0.05
    assert normal_count_m(s, 1e-4) == pytest.approx(0.2 * 1e-4)


def test_a_run_builds_its_controller_with_its_device_and_wall():
    s = ph.load_scenario("plain_wall_20hz").with_overrides(
        {
            "device.encoder_counts_per_rev": 5000,
            "device.brake_max_torque_N_m": 0.5,
            "device.ft_noise_N": 0.2,
            "wall.stiffness_N_per_m": 3e5,
        }
    )
    facts = make_controller(s, "direct_impedance").device
    assert facts == DeviceFacts.of(s)
    assert facts.encoder_quantum_rad == pytest.approx(2 * math.pi / 5000)
    assert facts.brake_max_torque_N_m == 0.5 and facts.ft_noise_N == 0.2
    assert facts.wall_stiffness_N_per_m == 3e5 and facts.wall_update_period_s == pytest.approx(0.05)
    assert facts.brake_time_constant_s == pytest.approx(0.02 / math.log(9.0))

"""The m-brake passive FME (passive_haptic/force_approximation.py): today's 2-brake results exactly, both
sides of each boundary, and the cone's properties with P-TER's four brakes."""

import math

import numpy as np
import pytest

from passive_haptic.control import force_approximation
from passive_haptic.device import arm_2r


ARM_C = np.array([[4.0, 0.0], [4.0, 4.0]])
PTER_C = 4.0 * np.array([[1.0, 0.0], [0.0, 1.0], [1.0, -1.0], [1.0, 1.0]])
THRESHOLD = 0.1


def _fast(Fd, J, C, w, Fh, thr=THRESHOLD):
    R = force_approximation.reference_forces(J, C)
    share = [tuple(p) for p in force_approximation.share_matrix(C)]
    tq = J.T @ np.asarray(Fh, float)
    m = len(C)
    tau, ax, ay = [0.0] * m, [0.0] * m, [0.0] * m
    region, fx, fy = force_approximation.constrain(
        float(Fd[0]),
        float(Fd[1]),
        list(R[:, 0]),
        list(R[:, 1]),
        [float(x) for x in w],
        share,
        tq[0],
        tq[1],
        thr,
        tau,
        ax,
        ay,
    )
    return region, np.array([fx, fy]), np.array(tau)


def _today(Fd, J, C, w, Fh, thr=THRESHOLD):
    G = J @ np.linalg.inv(C)
    region, fc, _ = force_approximation.approximate_two(Fd, G, w, Fh, thr)
    return region, fc, G.T @ fc


def _same(a, b):
    assert a[0] == b[0]
    np.testing.assert_allclose(a[1], b[1], rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(a[2], b[2], rtol=1e-9, atol=1e-12)


def _random_case(rng):
    q = rng.uniform(-math.pi, math.pi, 2)
    J = arm_2r.jacobian(q, 0.23, 0.16)
    if abs(np.linalg.det(J)) < 1e-3:
        J = arm_2r.jacobian((0.8, -1.2), 0.23, 0.16)
    C = ARM_C if rng.random() < 0.5 else np.diag(rng.uniform(0.5, 5.0, 2)) @ rng.normal(size=(2, 2))
    return J, C, rng.normal(size=2), 0.3 * rng.normal(size=2), rng.normal(size=2)


@pytest.mark.slow
def test_two_brakes_give_todays_results_on_random_samples():
    rng = np.random.default_rng(12)
    for _ in range(5000):
        J, C, Fd, w, Fh = _random_case(rng)
        if abs(np.linalg.det(C)) < 1e-2:
            continue
        want = _today(Fd, J, C, w, Fh)
        region, fc, tau, _ = force_approximation.approximate(Fd, J, C, w, Fh, THRESHOLD)
        _same((region, fc, tau), want)
        _same(_fast(Fd, J, C, w, Fh), want)


def _boundary_setup():
    J = arm_2r.jacobian((1.0, -1.2), 0.23, 0.16)
    R = force_approximation.reference_forces(J, ARM_C)
    return J, R


@pytest.mark.parametrize("eps", [1e-6, -1e-6], ids=["inside", "outside"])
def test_force_just_inside_and_just_outside_the_cone(eps):
    """Both brakes slipping with rates that allow R1− and R2+: Fd on the R2+ edge of the cone,
    rotated by ±eps toward/away from R1−. Inside: region I (both brakes); outside: region II on
    R2+ alone. Both match today's module."""
    J, R = _boundary_setup()
    w = np.array([0.5, -0.5])  # s = (−1, +1)
    a, b = -R[0], R[1]
    edge = b / np.linalg.norm(b)
    toward = 1.0 if force_approximation._cross(edge, a) > 0 else -1.0
    ang = toward * eps
    Fd = np.array([[math.cos(ang), -math.sin(ang)], [math.sin(ang), math.cos(ang)]]) @ edge * 2.0
    got = force_approximation.approximate(Fd, J, ARM_C, w, np.zeros(2), THRESHOLD)
    _same(got[:3], _today(Fd, J, ARM_C, w, np.zeros(2)))
    _same(_fast(Fd, J, ARM_C, w, np.zeros(2)), got[:3])
    if eps > 0:
        assert got[0] == force_approximation.REGION_I and np.count_nonzero(got[2]) == 2
    else:
        assert got[0] == force_approximation.REGION_II and np.count_nonzero(got[2]) == 1 and got[2][1] > 0


@pytest.mark.parametrize("rate", [THRESHOLD * (1 + 1e-9), THRESHOLD * (1 - 1e-9)], ids=["slip", "stick"])
def test_shaft_rate_just_above_and_below_the_stick_threshold(rate):
    """Brake 1's rate asks for one sign, the hand's torque on its shaft for the other: just above
    the threshold the rate decides, just below the hand does; same as today on both sides."""
    J, R = _boundary_setup()
    Fh = -2.0 * R[0] / np.linalg.norm(R[0]) ** 2  # τh_1 < 0 → stick allows +; rate > 0 → slip allows −
    w = np.array([rate, -0.5])
    Fd = R[0] + R[1]  # needs τ1 = +1, τ2 = +1
    got = force_approximation.approximate(Fd, J, ARM_C, w, Fh, THRESHOLD)
    _same(got[:3], _today(Fd, J, ARM_C, w, Fh))
    _same(_fast(Fd, J, ARM_C, w, Fh), got[:3])
    tau_h = force_approximation.hand_shaft_torques(J, ARM_C, Fh)
    assert tau_h[0] < 0
    if rate > THRESHOLD:
        assert got[3][0] == -1.0 and got[0] == force_approximation.REGION_II
    else:
        assert got[3][0] == 1.0 and got[0] == force_approximation.REGION_I


def test_hand_share_is_the_unique_balance_for_two_brakes_and_in_range_of_C_for_four():
    J = arm_2r.jacobian((0.9, -1.0), 0.23, 0.16)
    Fh = np.array([0.7, -1.3])
    np.testing.assert_allclose(
        force_approximation.hand_shaft_torques(J, ARM_C, Fh), (J @ np.linalg.inv(ARM_C)).T @ Fh, rtol=1e-12
    )
    tau = force_approximation.hand_shaft_torques(J, PTER_C, Fh)
    np.testing.assert_allclose(PTER_C.T @ tau, J.T @ Fh, rtol=1e-12)  # balances the hand
    coef, *_ = np.linalg.lstsq(PTER_C, tau, rcond=None)
    np.testing.assert_allclose(PTER_C @ coef, tau, atol=1e-12)  # lies in range(C)


def test_reference_forces_make_the_handle_force_of_one_brake():
    J = arm_2r.jacobian((0.9, -1.0), 0.23, 0.16)
    R = force_approximation.reference_forces(J, PTER_C)
    for i in range(4):
        np.testing.assert_allclose(J.T @ R[i], PTER_C[i], atol=1e-12)  # Jᵀ F = Cᵀ e_i


@pytest.mark.slow
def test_four_brakes_exact_display_sums_to_fd_with_least_total_torque():
    rng = np.random.default_rng(3)
    n_exact = 0
    for _ in range(2000):
        q = rng.uniform(-math.pi, math.pi, 2)
        J = arm_2r.jacobian(q, 0.23, 0.16)
        if abs(np.linalg.det(J)) < 1e-3:
            continue
        Fd, w, Fh = rng.normal(size=2), 0.3 * rng.normal(size=4), rng.normal(size=2)
        region, fc, tau, signs = force_approximation.approximate(Fd, J, PTER_C, w, Fh, THRESHOLD)
        R = force_approximation.reference_forces(J, PTER_C)
        _same(_fast(Fd, J, PTER_C, w, Fh), (region, fc, tau))
        np.testing.assert_allclose(R.T @ tau, fc, atol=1e-9)  # the torques make Fc
        assert np.all(tau * signs >= -1e-12) and np.all(tau[signs == 0] == 0)  # passive signs
        if region == force_approximation.REGION_I:
            n_exact += 1
            np.testing.assert_allclose(fc, Fd)
            assert np.count_nonzero(tau) <= 2
            # no other pair of allowed brakes does it with less total torque
            rays = R * signs[:, None]
            idx = [i for i in range(4) if signs[i]]
            for i in idx:
                for j in idx:
                    if i < j and abs(force_approximation._cross(rays[i], rays[j])) > 1e-9:
                        x = np.linalg.solve(np.column_stack([rays[i], rays[j]]), Fd)
                        if np.all(x >= 0):
                            assert np.abs(tau).sum() <= x.sum() + 1e-9
        elif region == force_approximation.REGION_II:
            assert fc @ Fd == pytest.approx(Fd @ Fd)  # today's scaling
            assert np.count_nonzero(tau) == 1
    assert n_exact > 200


@pytest.mark.slow
def test_more_brakes_never_shrink_the_exact_region():
    """P-TER's first two brakes are the 2-brake device (C = k I): whenever those two display Fd
    exactly, the four do too."""
    rng = np.random.default_rng(5)
    for _ in range(2000):
        J = arm_2r.jacobian(rng.uniform(-3, 3, 2), 0.23, 0.16)
        if abs(np.linalg.det(J)) < 1e-3:
            continue
        Fd, w, Fh = rng.normal(size=2), 0.3 * rng.normal(size=4), rng.normal(size=2)
        two = force_approximation.approximate(Fd, J, PTER_C[:2], w[:2], Fh, THRESHOLD)
        four = force_approximation.approximate(Fd, J, PTER_C, w, Fh, THRESHOLD)
        if two[0] == force_approximation.REGION_I and np.all(np.abs(w[:2]) > THRESHOLD):
            assert four[0] == force_approximation.REGION_I

"""The passive FME and the passive constraint on the paper's Fig. 3 case, and the scalar fast path."""

import math

import numpy as np
import pytest


def cross2(a, b):
    """z of the 2-D cross product."""
    return a[0] * b[1] - a[1] * b[0]


from passive_haptic.control import force_approximation
from passive_haptic.device import arm_2r

# Fig. 3: brakes on the joints (C = I, so G = J), θ1 = 45°, θ2 = 90°, l1 = l2, the handle moving -y.
L = 0.2
Q = np.radians([45.0, 90.0])
G = arm_2r.jacobian(Q, L, L)
V = np.array([0.0, -0.05])
QDOT = np.linalg.solve(G, V)  # θ̇1 < 0, θ̇2 > 0 as the paper says
R = force_approximation.reference_forces_two(G)
THRESHOLD = 1e-3


def test_fig3_joint_rates_have_the_papers_signs():
    assert QDOT[0] < 0 < QDOT[1]


def test_force_in_passive_region_one_is_displayed_exactly():
    Fd1 = 0.6 * R["R1+"] + 0.3 * R["R2-"]  # inside passive FME 2 (τ1 > 0, τ2 < 0)
    region, Fc, mask = force_approximation.approximate_two(Fd1, G, QDOT, np.zeros(2), THRESHOLD)
    assert region == force_approximation.REGION_I and mask.all()
    np.testing.assert_array_equal(Fc, Fd1)


def test_force_in_passive_region_two_is_approximated_by_r2_minus():
    Fd2 = 0.5 * R["R2-"] + 0.2 * R["R1-"]  # needs τ1 < 0, which would push along θ̇1 < 0
    assert np.dot(Fd2, V) < 0  # passive (F·v < 0) but not displayable exactly
    region, Fc, mask = force_approximation.approximate_two(Fd2, G, QDOT, np.zeros(2), THRESHOLD)
    assert region == force_approximation.REGION_II
    assert mask.tolist() == [False, True]
    assert abs(cross2(Fc, R["R2-"])) < 1e-12 * np.linalg.norm(Fc) * np.linalg.norm(R["R2-"])
    assert np.dot(Fc, R["R2-"]) > 0
    # Scaled so its component along Fd equals |Fd| (paper §4.1).
    assert math.isclose(np.dot(Fc, Fd2) / np.linalg.norm(Fd2), np.linalg.norm(Fd2), rel_tol=1e-12)


def test_force_with_positive_power_is_not_displayed():
    Fd3 = np.array([0.1, -1.0])  # F·v > 0: along the motion
    assert np.dot(Fd3, V) > 0
    region, Fc, mask = force_approximation.approximate_two(Fd3, G, QDOT, np.zeros(2), THRESHOLD)
    assert region == force_approximation.REGION_ACTIVE and not mask.any()
    np.testing.assert_array_equal(Fc, [0.0, 0.0])


def test_stick_mode_uses_the_hand_torque_sign():
    """At rest the brake can only oppose the hand's torque on its shaft (Eq. 1b)."""
    Fd = 0.6 * R["R1+"] + 0.3 * R["R2-"]
    tau_d = G.T @ Fd
    opposing_hand = np.linalg.solve(G.T, -tau_d)  # hand torques opposite to τd on both shafts
    region, _, _ = force_approximation.approximate_two(Fd, G, np.zeros(2), opposing_hand, THRESHOLD)
    assert region == force_approximation.REGION_I
    region, _, _ = force_approximation.approximate_two(Fd, G, np.zeros(2), -opposing_hand, THRESHOLD)
    assert region == force_approximation.REGION_ACTIVE


def test_realizability_changes_sign_exactly_at_the_stick_threshold():
    """Both sides of the slip/stick boundary: just above the threshold the shaft rate decides,
    at or below it the hand torque does."""
    tau_d, hand = np.array([1.0]), np.array([1.0])  # hand torque along τd: not realizable in stick
    assert force_approximation.realizable(tau_d, np.array([-THRESHOLD * 1.0001]), hand, THRESHOLD)[0]
    assert not force_approximation.realizable(tau_d, np.array([-THRESHOLD]), hand, THRESHOLD)[0]


@pytest.mark.slow
@pytest.mark.parametrize("coupling", [np.eye(2), np.array([[4.0, 0.0], [4.0, 4.0]])])
def test_scalar_fast_path_agrees_with_the_numpy_reference(coupling):
    rng = np.random.default_rng(7)
    for _ in range(2000):
        q = rng.uniform([0.2, -2.8], [2.8, -0.2])
        Gm = force_approximation.force_map(q, 0.23, 0.16, coupling)
        Fd = rng.normal(size=2) * rng.choice([1.0, 1e4])
        w = rng.normal(size=2) * rng.choice([1e-3, 1.0])
        hand = rng.normal(size=2)
        region, Fc, _ = force_approximation.approximate_two(Fd, Gm, w, hand, 0.05)
        r2, fcx, fcy, t1, t2 = force_approximation.constrain_two(
            Fd[0], Fd[1], *Gm.ravel(), w[0], w[1], hand[0], hand[1], 0.05
        )
        assert r2 == region
        np.testing.assert_allclose([fcx, fcy], Fc, rtol=1e-9, atol=1e-9 * np.abs(Fd).max())
        np.testing.assert_allclose([t1, t2], Gm.T @ Fc, rtol=1e-9, atol=1e-9 * np.abs(Fd).max())


def test_fme_is_the_unit_torque_ellipse():
    for angle in np.linspace(0, 2 * np.pi, 13):
        tau = np.array([math.cos(angle), math.sin(angle)])
        F = np.linalg.solve(G.T, tau)
        assert math.isclose(np.linalg.norm(G.T @ F), 1.0, rel_tol=1e-12)


def test_region_ii_at_a_singular_pose_releases_instead_of_dividing_by_zero():
    # q2 = 0: the arm stretched, G singular (both columns parallel). Brake 1 realizable, brake 2
    # not: region II would need R = G^-T tau, which does not exist.
    J = arm_2r.jacobian((0.5, 0.0), 0.23, 0.16)
    g11, g12, g21, g22 = (float(v) for v in J.ravel())
    assert g11 * g22 - g12 * g21 == 0.0
    fd = (0.0, -1.0)
    t1, t2 = g11 * fd[0] + g21 * fd[1], g12 * fd[0] + g22 * fd[1]
    w1, w2 = -t1, t2  # brake 1 resists its shaft, brake 2 would push along its motion
    region, fcx, fcy, tau1, tau2 = force_approximation.constrain_two(
        *fd, g11, g12, g21, g22, w1, w2, 0.0, 0.0, 0.01
    )
    assert region == force_approximation.REGION_ACTIVE and (fcx, fcy, tau1, tau2) == (0.0, 0.0, 0.0, 0.0)

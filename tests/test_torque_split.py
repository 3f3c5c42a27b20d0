"""The m-brake FME's torque split with the brake torque limit in mind
(passive_haptic/control/force_approximation.py, module docstring "The torque split").

Both sides: a command that the limit-aware split displays exactly, every brake within τ̄,
where the plain pseudo-inverse W⁺ Fd asks one brake for more than τ̄ (clipped, it displays
another force); a command beyond the limit zonogon τ̄ Z that no split can display within τ̄
(checked against an independent LP solver); and m = 2, where the limit changes nothing."""

import math

import numpy as np
import pytest
from scipy.optimize import linprog

from passive_haptic.control import force_approximation
from passive_haptic.device import arm_2r

PTER_C = 4.0 * np.array([[1.0, 0.0], [0.0, 1.0], [1.0, -1.0], [1.0, 1.0]])
ARM_C = np.array([[4.0, 0.0], [4.0, 4.0]])
THRESHOLD = 0.1
J = arm_2r.jacobian((0.9, -1.0), 0.23, 0.16)
SLIP_ALL_POSITIVE = np.full(4, -1.0)  # every shaft slips backwards: every brake may push +
FD_UP_N = np.array([0.0, 10.0])
LIMIT_N_M = 0.35


def _fast(Fd, C, w, Fh, tau_max):
    R = force_approximation.reference_forces(J, C)
    share = [tuple(p) for p in force_approximation.share_matrix(C)]
    tq = J.T @ np.asarray(Fh, float)
    m = len(C)
    tau, ax, ay = [0.0] * m, [0.0] * m, [0.0] * m
    region, fx, fy = force_approximation.constrain(
        float(Fd[0]), float(Fd[1]), list(R[:, 0]), list(R[:, 1]), [float(x) for x in w], share,
        tq[0], tq[1], THRESHOLD, tau, ax, ay, tau_max=tau_max,
    )  # fmt: skip
    return region, np.array([fx, fy]), np.array(tau)


def _lp_least_peak(Fd, rays):
    """min t s.t. Σ x_i a_i = Fd, 0 ≤ x_i ≤ t, by scipy's HiGHS (independent of the module)."""
    m = len(rays)
    c = np.r_[np.zeros(m), 1.0]
    A_eq = np.c_[rays.T, np.zeros(2)]
    A_ub = np.c_[np.eye(m), -np.ones(m)]
    res = linprog(c, A_ub=A_ub, b_ub=np.zeros(m), A_eq=A_eq, b_eq=Fd, bounds=[(0, None)] * (m + 1))
    return res.fun if res.status == 0 else math.inf


def test_limit_aware_split_displays_exactly_where_the_pseudo_inverse_saturates():
    R = force_approximation.reference_forces(J, PTER_C)
    W = R.T
    pinv = np.linalg.pinv(W) @ FD_UP_N
    assert np.all(pinv > 0)  # the pseudo-inverse's signs are all allowed here: only the limit bites
    assert pinv.max() > LIMIT_N_M  # ... and it asks one brake for more than the limit
    clipped = np.minimum(pinv, LIMIT_N_M)
    assert np.linalg.norm(W @ clipped - FD_UP_N) > 0.1  # clipped, it displays another force
    got = force_approximation.approximate(
        FD_UP_N, J, PTER_C, SLIP_ALL_POSITIVE, np.zeros(2), THRESHOLD, torque_limit_N_m=LIMIT_N_M
    )
    assert got.region == force_approximation.REGION_I
    np.testing.assert_allclose(W @ got.torque, FD_UP_N, atol=1e-9)  # exact display
    assert np.all(got.torque >= 0) and got.torque.max() <= LIMIT_N_M  # passive signs, within τ̄
    # the least-total-torque split (no limit given) would exceed τ̄ too
    plain = force_approximation.approximate(FD_UP_N, J, PTER_C, SLIP_ALL_POSITIVE, np.zeros(2), THRESHOLD)
    assert plain.torque.max() > LIMIT_N_M
    # the fast path chooses the same split
    region, fc, tau = _fast(FD_UP_N, PTER_C, SLIP_ALL_POSITIVE, np.zeros(2), LIMIT_N_M)
    assert region == force_approximation.REGION_I
    np.testing.assert_allclose(fc, FD_UP_N)
    np.testing.assert_allclose(tau, got.torque, rtol=1e-12, atol=1e-15)


def test_a_command_beyond_the_limit_zonogon_has_no_split_within_the_limit():
    """Just outside τ̄ Z (the LP's least peak above τ̄) no split keeps within τ̄: the least-total
    split is kept (the brake stage clips); just inside, the least-peak split displays it."""
    R = force_approximation.reference_forces(J, PTER_C)
    t_star = _lp_least_peak(FD_UP_N, R)
    outside = FD_UP_N * (LIMIT_N_M / t_star) * 1.01
    got = force_approximation.approximate(
        outside, J, PTER_C, SLIP_ALL_POSITIVE, np.zeros(2), THRESHOLD, torque_limit_N_m=LIMIT_N_M
    )
    plain = force_approximation.approximate(outside, J, PTER_C, SLIP_ALL_POSITIVE, np.zeros(2), THRESHOLD)
    assert got.region == force_approximation.REGION_I  # still exact at α = 1 ...
    assert got.torque.max() > LIMIT_N_M  # ... but over the limit
    np.testing.assert_array_equal(got.torque, plain.torque)  # the least-total split, unchanged
    inside = FD_UP_N * (LIMIT_N_M / t_star) * 0.99
    got = force_approximation.approximate(
        inside, J, PTER_C, SLIP_ALL_POSITIVE, np.zeros(2), THRESHOLD, torque_limit_N_m=LIMIT_N_M
    )
    assert got.torque.max() <= LIMIT_N_M
    assert got.torque.max() == pytest.approx(0.99 * LIMIT_N_M, rel=1e-9)  # the least peak there
    np.testing.assert_allclose(R.T @ got.torque, inside, atol=1e-9)


@pytest.mark.parametrize("limit_N_m", [0.05, 0.2, 1.0])
def test_least_peak_split_is_the_lp_optimum_on_random_commands(limit_N_m):
    """Random poses, rates and directions, |Fd| scaled so that the least-total split asks up to
    3× the limit: within the limit nothing changes; beyond it the least-peak split (the LP's
    optimum, by scipy) wherever that is within the limit, the least-total split elsewhere."""
    rng = np.random.default_rng(7)
    counts = {"unchanged": 0, "least_peak": 0, "beyond": 0}
    for _ in range(400):
        q = rng.uniform(-math.pi, math.pi, 2)
        Jr = arm_2r.jacobian(q, 0.23, 0.16)
        if abs(np.linalg.det(Jr)) < 1e-3:
            continue
        Fd, w, Fh = rng.normal(size=2), 0.3 * rng.normal(size=4), rng.normal(size=2)
        unit = force_approximation.approximate(Fd, Jr, PTER_C, w, Fh, THRESHOLD)
        if unit.region == force_approximation.REGION_I:
            Fd = Fd * limit_N_m * rng.uniform(0.5, 3.0) / np.abs(unit.torque).max()
        plain = force_approximation.approximate(Fd, Jr, PTER_C, w, Fh, THRESHOLD)
        got = force_approximation.approximate(Fd, Jr, PTER_C, w, Fh, THRESHOLD, torque_limit_N_m=limit_N_m)
        assert got.region == plain.region
        np.testing.assert_allclose(got.force, plain.force)
        R = force_approximation.reference_forces(Jr, PTER_C)
        np.testing.assert_allclose(R.T @ got.torque, got.force, atol=1e-9)
        assert np.all(got.torque * got.signs >= -1e-12) and np.all(got.torque[got.signs == 0] == 0)
        if plain.region != force_approximation.REGION_I or np.abs(plain.torque).max() <= limit_N_m:
            np.testing.assert_array_equal(got.torque, plain.torque)  # within the limit: unchanged
            counts["unchanged"] += 1
            continue
        rays = R * got.signs[:, None]
        t_star = _lp_least_peak(Fd, rays[got.signs != 0])
        if t_star > limit_N_m * (1 + 1e-9):  # no split within the limit: the least-total kept
            np.testing.assert_array_equal(got.torque, plain.torque)
            counts["beyond"] += 1
            continue
        counts["least_peak"] += 1
        assert np.abs(got.torque).max() == pytest.approx(t_star, rel=1e-7)
        assert np.abs(got.torque).max() <= limit_N_m * (1 + 1e-12)
    assert min(counts.values()) > 20, counts  # every side of the rule is exercised


def test_two_brakes_have_one_split_and_the_limit_changes_nothing():
    rng = np.random.default_rng(11)
    for _ in range(300):
        Fd, w, Fh = 10.0 * rng.normal(size=2), 0.3 * rng.normal(size=2), rng.normal(size=2)
        plain = force_approximation.approximate(Fd, J, ARM_C, w, Fh, THRESHOLD)
        got = force_approximation.approximate(Fd, J, ARM_C, w, Fh, THRESHOLD, torque_limit_N_m=1e-3)
        assert got.region == plain.region
        np.testing.assert_array_equal(got.force, plain.force)
        np.testing.assert_array_equal(got.torque, plain.torque)
        G = J @ np.linalg.inv(ARM_C)
        region, fc, _ = force_approximation.approximate_two(Fd, G, w, Fh, THRESHOLD)  # the paper's form
        assert region == got.region
        np.testing.assert_array_equal(fc, got.force)


def _random_rays(rng, m):
    """m signed rays, some of them parallel or antiparallel to another or zero (the cases the
    enumeration skips), and a command inside or outside their cone."""
    rays = rng.normal(size=(m, 2))
    for i in range(m):
        pick = rng.uniform()
        if pick < 0.1:
            rays[i] = rays[(i + 1) % m] * rng.choice([-2.0, 0.5])
        elif pick < 0.15:
            rays[i] = 0.0
    return rays


@pytest.mark.parametrize("m", [3, 4, 5])
def test_least_peak_split_is_the_reference_enumeration_bit_for_bit(m):
    """The hot path's enumeration (subset sums once) against the plain one, on random rays."""
    from passive_haptic.control import torque_split

    rng = np.random.default_rng(m)
    found = 0
    for _ in range(600):
        rays = _random_rays(rng, m)
        idx = [i for i in range(m) if rng.uniform() < 0.9]
        if len(idx) < 3:
            continue
        Fd = rays[idx].T @ rng.uniform(0.0, 1.0, len(idx)) if rng.uniform() < 0.8 else rng.normal(size=2)
        args = (float(Fd[0]), float(Fd[1]), rays[:, 0].tolist(), rays[:, 1].tolist(), idx)
        got = torque_split.least_peak_split(*args)
        want = torque_split.least_peak_split_reference(*args)
        assert repr(got) == repr(want)  # floats compared exactly, -0.0 apart from 0.0
        found += got[1] is not None
    assert found > 200


@pytest.mark.parametrize("m", [3, 4])
def test_peak_lower_bound_is_below_the_lp_optimum_and_the_skip_changes_no_split(m, monkeypatch):
    """Both sides of the skip: the bound never exceeds t* (scipy's LP), and exact_split with the
    skip returns bit for bit what it returns with the skip disabled, with the limit τ̄ = 1.1 t*
    (the least-peak split found and kept where the least-total one exceeds τ̄), 0.98 t* (just
    beyond: enumerated, rejected) and t*/30 (far beyond: skipped), each outcome counted."""
    from passive_haptic.control import torque_split

    rng = np.random.default_rng(40 + m)
    margin_shipped = torque_split.PEAK_BOUND_MARGIN
    sides = {"least_peak_kept": 0, "enumerated_beyond": 0, "skipped": 0}

    def split(Fd, rays, nr, tau_max, margin):
        monkeypatch.setattr(torque_split, "PEAK_BOUND_MARGIN", margin)
        tau = [0.0] * m
        ok = torque_split.exact_split(
            float(Fd[0]), float(Fd[1]), rays[:, 0].tolist(), rays[:, 1].tolist(), list(range(m)), nr, tau,
            rays[:, 0].tolist(), rays[:, 1].tolist(), tau_max,
        )  # fmt: skip
        return ok, tau

    for _ in range(300):
        rays = rng.normal(size=(m, 2))
        Fd = rays.T @ rng.uniform(0.1, 1.0, m)
        t0 = _lp_least_peak(Fd, rays)
        nr = np.linalg.norm(rays, axis=1).tolist()
        bound = torque_split.peak_lower_bound(Fd[0], Fd[1], rays[:, 0], rays[:, 1], range(m), np.hypot(*Fd))
        assert bound <= t0 * (1 + 1e-9)
        least_total = max(abs(x) for x in split(Fd, rays, nr, math.inf, math.inf)[1])
        for factor in (1.1, 0.98, 1 / 30):
            tau_max = factor * t0
            with_skip = split(Fd, rays, nr, tau_max, margin_shipped)
            assert repr(with_skip) == repr(split(Fd, rays, nr, tau_max, math.inf))  # -0.0 ≠ 0.0 too
            if least_total <= tau_max:
                continue  # the least-total split is within the limit: nothing to choose
            if bound > tau_max * (1 + margin_shipped):
                sides["skipped"] += 1
            elif max(abs(x) for x in with_skip[1]) <= tau_max * (1 + 1e-12):
                sides["least_peak_kept"] += 1
                assert max(abs(x) for x in with_skip[1]) == pytest.approx(t0, rel=1e-7)
            else:
                sides["enumerated_beyond"] += 1
                assert factor < 1
    assert min(sides.values()) > 20, sides

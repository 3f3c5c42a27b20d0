"""`sdof` on m brakes (P-TER's four) and the mechanism it uses, `ControlState.brake_enabled`:
the FME over the enabled subset (disabled brakes exactly 0, two enabled = the 2-brake FME of
their G_ij), the lock/partner choice on constructed states, and the physics of the runs."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

import passive_haptic as ph
from passive_haptic.control import force_approximation
from passive_haptic.control.controllers import Controller, ControlState, registry
from passive_haptic.control.controllers.sdof import (
    SDOF,
    choose_lock_and_partner,
    lock_line_alignments,
    m_brake_force,
)
from tests.test_five_bar_runs import ENGAGEMENT_BOUND_J

PTER_C = 4.0 * np.array([[1.0, 0.0], [0.0, 1.0], [1.0, -1.0], [1.0, 1.0]])
THRESHOLD = 0.1


def _state(J, C, n=(0.0, -1.0), fd=(0.0, 2e3), fh=(0.5, -2.0), w=None, gap=-2e-4):
    C = np.asarray(C, float)
    s = ControlState(1e-3, len(C))
    s.coupling[:] = C
    s.G[:] = np.asarray(J, float) @ np.linalg.pinv(C)
    s.nd_x, s.nd_y = n
    s.fd_x, s.fd_y = fd
    s.fh_x, s.fh_y = fh
    s.gap_m = gap
    s.in_wall = fd != (0.0, 0.0)
    s.stick_threshold_rad_per_s = THRESHOLD
    if w is not None:
        s.shaft_rate_rad_per_s[:] = w
    return s


def _params():
    return SimpleNamespace(sdof_band_width_m=1e-3, lock_torque_N_m=1.0)


def _fast(Fd, J, C, w, Fh, enabled):
    """constrain_m over an enabled subset, as sim/core.py calls it."""
    R = force_approximation.reference_forces(J, C)
    share = force_approximation.subset_share_matrix(C, enabled).tolist()
    tq = np.asarray(J, float).T @ np.asarray(Fh, float)
    m = len(C)
    tau, ax, ay = [0.0] * m, [0.0] * m, [0.0] * m
    region, fx, fy = force_approximation.constrain(
        float(Fd[0]),
        float(Fd[1]),
        list(R[:, 0]),
        list(R[:, 1]),
        [float(x) for x in w],
        share,
        float(tq[0]),
        float(tq[1]),
        THRESHOLD,
        tau,
        ax,
        ay,
        list(enabled),
    )
    return region, np.array([fx, fy]), np.array(tau)


def test_control_state_enables_every_brake_by_default():
    assert ControlState(1e-3, 4).brake_enabled.tolist() == [True] * 4
    assert ControlState(1e-3).brake_enabled.tolist() == [True, True]


def test_lock_brake_is_the_one_whose_sdof_line_is_most_tangent_on_both_sides():
    """J = I, P-TER's rows: locking brake k leaves the line c_k⊥: brake 1 → vertical, brake 2 →
    horizontal, brakes 3, 4 → the diagonals. A horizontal wall locks brake 2, a vertical one
    brake 1; tilting the wall normal past 22.5° hands the lock to a diagonal brake."""
    J = np.eye(2)
    assert choose_lock_and_partner(_state(J, PTER_C, n=(0.0, -1.0)))[0] == 1
    assert choose_lock_and_partner(_state(J, PTER_C, n=(-1.0, 0.0)))[0] == 0
    for deg, want in ((22.0, 1), (23.0, 2)):  # d_3 = (1, 1)/√2 is 45° from horizontal
        a = math.radians(deg)
        s = _state(J, PTER_C, n=(math.sin(a), -math.cos(a)))
        assert choose_lock_and_partner(s)[0] == want


def test_lock_choice_minimises_the_line_alignment_on_random_poses():
    rng = np.random.default_rng(5)
    for _ in range(200):
        J = rng.normal(size=(2, 2)) + 2.0 * np.eye(2)
        a = rng.uniform(0.0, 2.0 * math.pi)
        s = _state(J, PTER_C, n=(math.cos(a), math.sin(a)))
        i, j = choose_lock_and_partner(s)
        lines = [J @ np.array([-c[1], c[0]]) for c in PTER_C]
        align = [abs(d @ (s.nd_x, s.nd_y)) / np.linalg.norm(d) for d in lines]
        assert align[i] == pytest.approx(min(align), abs=1e-12)
        assert np.allclose(lock_line_alignments(s), align, atol=1e-12)
        R = force_approximation.reference_forces(J, PTER_C)
        cos = [abs(r @ (s.nd_x, s.nd_y)) / np.linalg.norm(r) for r in R]
        assert j != i and cos[j] == pytest.approx(max(c for k, c in enumerate(cos) if k != i))


def test_m_brake_force_locks_i_renders_the_wall_share_on_j():
    """F = t_i R_i + t_j R_j with |t_i| the lock torque (sign against the hand in stick) and
    t_j = (G_ijᵀ Fd)_j; its component along the SDOF line equals Fd's."""
    rng = np.random.default_rng(8)
    for _ in range(100):
        J = rng.normal(size=(2, 2)) + 2.0 * np.eye(2)
        s = _state(J, PTER_C, fd=tuple(rng.normal(size=2) * 1e3), fh=tuple(rng.normal(size=2)))
        i, j = choose_lock_and_partner(s)
        F = np.array(m_brake_force(s, i, j, 0.7))
        Gij = J @ np.linalg.inv(PTER_C[[i, j]])
        t = Gij.T @ F
        th = Gij.T @ np.array([s.fh_x, s.fh_y])
        assert abs(t[0]) == pytest.approx(0.7) and t[0] * th[0] < 0.0
        assert t[1] == pytest.approx((Gij.T @ np.array([s.fd_x, s.fd_y]))[1])
        d = J @ np.array([-PTER_C[i, 1], PTER_C[i, 0]])
        assert F @ d == pytest.approx(np.array([s.fd_x, s.fd_y]) @ d, rel=1e-9, abs=1e-9)


def test_m_brake_force_on_two_brakes_agrees_with_the_two_brake_rule():
    rng = np.random.default_rng(3)
    for _ in range(100):
        C = rng.normal(size=(2, 2)) + 3.0 * np.eye(2)
        J = rng.normal(size=(2, 2)) + 2.0 * np.eye(2)
        w = rng.normal(size=2) * 0.2
        s = _state(J, C, fd=tuple(rng.normal(size=2) * 1e3), fh=tuple(rng.normal(size=2)), w=w)
        ctrl = SDOF(_params(), 1e-3, 0.02)
        two = ctrl.desired_force(s)
        i = ctrl.locked
        assert np.allclose(m_brake_force(s, i, 1 - i, 1.0), two, rtol=1e-9, atol=1e-9)


def test_sdof_enables_only_lock_and_partner_in_the_band_and_every_brake_outside():
    s = _state(np.eye(2), PTER_C)
    ctrl = SDOF(_params(), 1e-3, 0.02)
    ctrl.desired_force(s)
    assert s.brake_enabled.tolist() == [False, True, True, False]  # lock 2, partner 3
    assert (ctrl.locked, ctrl.partner) == (1, 2)
    s.gap_m = 2e-3
    assert ctrl.desired_force(s) == (s.fd_x, s.fd_y)
    assert s.brake_enabled.all() and ctrl.locked == -1


@pytest.mark.parametrize("seed", range(20))
def test_fme_over_an_enabled_subset_gives_disabled_brakes_exactly_zero(seed):
    """Both sides: the enabled brakes carry the display (some torque ≠ 0), the disabled exactly 0;
    numpy reference and fast path agree."""
    rng = np.random.default_rng(seed)
    J = rng.normal(size=(2, 2)) + 2.0 * np.eye(2)
    Fd, w, Fh = rng.normal(size=2), 0.3 * rng.normal(size=2 * 2), rng.normal(size=2)
    enabled = [True, True, True, True]
    while all(enabled) or not any(enabled):
        enabled = list(rng.random(4) < 0.5)
    region, fc, tau, _ = force_approximation.approximate(Fd, J, PTER_C, w, Fh, THRESHOLD, enabled)
    fast = _fast(Fd, J, PTER_C, w, Fh, enabled)
    assert fast[0] == region
    np.testing.assert_allclose(fast[1], fc, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(fast[2], tau, rtol=1e-9, atol=1e-12)
    off = ~np.asarray(enabled)
    assert np.all(tau[off] == 0.0) and np.all(fast[2][off] == 0.0)
    if region != force_approximation.REGION_ACTIVE:
        assert np.any(tau[~off] != 0.0)


@pytest.mark.parametrize("pair", [(0, 1), (0, 2), (1, 3), (2, 3)])
def test_two_enabled_brakes_are_the_two_brake_fme_of_their_columns(pair):
    rng = np.random.default_rng(sum(pair))
    enabled = [k in pair for k in range(4)]
    Cij = PTER_C[list(pair)]
    for _ in range(300):
        J = rng.normal(size=(2, 2)) + 2.0 * np.eye(2)
        Fd, Fh = rng.normal(size=2), rng.normal(size=2)
        w = 0.3 * rng.normal(size=4)
        w[list(pair)] = PTER_C[list(pair)] @ (0.1 * rng.normal(size=2))
        region, fc, tau, _ = force_approximation.approximate(Fd, J, PTER_C, w, Fh, THRESHOLD, enabled)
        Gij = J @ np.linalg.inv(Cij)
        r2, fc2, _ = force_approximation.approximate_two(Fd, Gij, w[list(pair)], Fh, THRESHOLD)
        np.testing.assert_allclose(fc, fc2, rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(tau[list(pair)], Gij.T @ fc2, rtol=1e-9, atol=1e-9)
        assert region == r2


class _NoBrake1(Controller):
    """Test controller: renders Fd with brake 1 disabled on every tick."""

    name = "test_no_brake1"

    def desired_force(self, s):
        s.brake_enabled[0] = False
        return s.fd_x, s.fd_y


@pytest.mark.slow
def test_a_disabled_brake_gets_exactly_zero_command_in_a_run_and_torque_when_enabled():
    s = ph.load_scenario("five_bar_pter_plain_wall").with_overrides({"duration_s": 2.0})
    ph.register(_NoBrake1)
    try:
        off = ph.run_scenario(s, controller="test_no_brake1").recording
    finally:
        registry.unregister(_NoBrake1.name)
    on = ph.run_scenario(s, controller="none").recording
    assert np.all(off["brake_command_N_m"][:, 0] == 0.0)
    assert np.all(off["brake_torque_N_m"][:, 0] == 0.0)
    assert off["brake_command_N_m"][:, 1:].max() > 0.1
    assert on["brake_command_N_m"][:, 0].max() > 0.1


@pytest.fixture(scope="module")
def pter_sdof():
    return ph.run_scenario(ph.load_scenario("five_bar_pter_plain_wall"), controller="sdof")


@pytest.mark.slow
def test_sdof_on_four_brakes_keeps_brake_energy_nonpositive_per_tick(pter_sdof):
    """Completed runs raise on any MuJoCo warning (sim/core.py), so completing is the no-warning
    check; the per-tick bound is the five-bar's measured engagement bound."""
    r = pter_sdof
    assert r.completed
    energy = r.recording["brake_energy_J"]
    assert np.all(energy <= 0.0)
    assert np.diff(energy).max() <= ENGAGEMENT_BOUND_J
    assert r.metrics["brake_energy_J"] < 0.0


@pytest.mark.slow
def test_sdof_on_four_brakes_uses_at_most_two_brakes_and_keeps_alpha_one(pter_sdof):
    rec = pter_sdof.recording
    used = rec["brake_command_N_m"] > 0.0
    assert used.sum(axis=1).max() == 2
    assert np.all(rec["alpha"] == 1.0)


@pytest.mark.slow
def test_sdof_on_four_brakes_same_seed_same_trace(pter_sdof):
    b = ph.run_scenario(ph.load_scenario("five_bar_pter_plain_wall"), controller="sdof").recording
    a = pter_sdof.recording
    assert np.array_equal(a.table[: a.n], b.table[: b.n])


class _TwoOnly(Controller):
    name = "test_two_only"
    supported_brakes = (2,)


def test_a_controller_declaring_two_brakes_is_still_refused_on_four_naming_it():
    ph.register(_TwoOnly)
    try:
        with pytest.raises(ph.ScenarioError, match="controller 'test_two_only' supports only 2-brake"):
            ph.run_scenario(ph.load_scenario("five_bar_pter_plain_wall"), controller="test_two_only")
    finally:
        registry.unregister(_TwoOnly.name)

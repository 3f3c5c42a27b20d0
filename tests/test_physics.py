"""Physics invariants over every shipped scenario and every built-in controller (one battery,
as dm_control's suite tests do), and the stuck-brake creep bound."""

import math

import mujoco
import numpy as np
import pytest

import passive_haptic as ph
from passive_haptic.analysis import metric_registry
from passive_haptic.control.controllers import BUILTIN

from passive_haptic.device.model import DeviceGeometry, build_physics
from passive_haptic.sim.runner import initial_joint_angles
from tests.conftest import SHIPPED, minimal_document, slow_except

# The arm's scenarios. The five-bar's (model five_bar/…) run the same battery, with the bounds
# measured for that device, in tests/test_five_bar_runs.py.
ARM_SCENARIOS = [p for p in SHIPPED if "five_bar/" not in p.read_text(encoding="utf-8")]
CASES = [(path, kind) for path in ARM_SCENARIOS for kind in BUILTIN]
IDS = [f"{p.stem}-{k}" for p, k in CASES]
# The quick loop (`-m "not slow"`) runs the battery on one case; CI on every case.
QUICK = {"plain_wall_50hz-indirect"}
BATTERY = slow_except(CASES, QUICK, ids=IDS)

# The bound on the brake work of one tick (J), for every shipped scenario and law.
BRAKE_WORK_PER_TICK_J = 1e-10
# Halving the physics timestep (0.25 ms → 0.125 ms, benchmarks/timestep_convergence.py) may move:
# - first_contact_penetration_m: 2 % (single contact: every law meets the first contact at α = 1;
#   measured 1.43 % at 50 Hz, 0.44 % at 20 Hz);
# - tangential_distance_m: 2 mm of ~115 mm travelled (< 2 %).
# Chattering runs are compared as distributions over seeds (test_chattering_runs_...).
FIRST_CONTACT_TOL = 0.02
DISTANCE_TOL_M = 2e-3


@pytest.fixture(scope="module")
def runs():
    cache = {}

    def get(path, kind, **overrides):
        key = (path, kind, tuple(sorted(overrides.items())))
        if key not in cache:
            scenario = ph.load_scenario(path)
            if overrides:
                scenario = scenario.with_overrides(overrides)
            cache[key] = ph.run_scenario(scenario, controller=kind)
        return cache[key]

    return get


@pytest.mark.parametrize("path,kind", BATTERY)
def test_brakes_never_produce_energy(runs, path, kind):
    result = runs(path, kind)
    energy = result.recording["brake_energy_J"]
    assert result.metrics["brake_energy_J"] <= 0.0
    assert np.all(energy <= 0.0), "the brakes' net work must never be positive"
    # Per tick, the constraint force of a step times the velocity at its end reads up to
    # +2.1e-11 J with the hard friction row (tdpc on the plain walls turned +8°, 73 ticks; a
    # stuck brake holding against the hand while it creeps ~1e-8 rad/s: the sign of that creep
    # is the solver's residual): a discretization of the power measurement, not energy the brakes
    # return (the net work above never goes positive). Bounded at BRAKE_WORK_PER_TICK_J.
    assert np.all(np.diff(energy) <= BRAKE_WORK_PER_TICK_J), "brake power must be ≤ 0 at every tick"


@pytest.mark.parametrize("path,kind", BATTERY)
def test_run_completes_with_finite_signals_and_no_mujoco_warning(runs, path, kind):
    result = runs(path, kind)
    assert result.completed
    assert result.recording.n == result.scenario.n_ticks
    table = result.recording.table
    assert np.isfinite(table).all()
    assert all(w.number == 0 for w in result.physics.data.ptr.warning)
    for name, value in result.metrics.items():
        if isinstance(value, float) and name not in metric_registry.MAY_BE_NAN:
            assert math.isfinite(value), name


@pytest.mark.parametrize("path,kind", BATTERY)
def test_same_seed_same_trace(runs, path, kind):
    first = runs(path, kind)
    again = ph.run_scenario(ph.load_scenario(path), controller=kind)
    np.testing.assert_array_equal(first.recording.table, again.recording.table)
    drop = ("wall_time_s",)
    assert {k: v for k, v in first.metrics.items() if k not in drop} == {
        k: v for k, v in again.metrics.items() if k not in drop
    }


# Runs whose stick-slip events make one seed's numbers move with the step (the ±8° walls:
# re-contact peaks are discrete events; near −2.5° the wall normal lines up with R2 and the handle
# is close to the jam boundary). They are compared as distributions over seeds below.
CHATTERING = ("plain_wall_m8_50hz", "plain_wall_m8_20hz", "plain_wall_p8_50hz", "plain_wall_p8_20hz")
# On the −8° walls the seed (sensor noise) changes the stick decisions and so the run; on the +8°
# walls it changes nothing (the same run for seeds 0–5, measured), so their distribution is a
# point and they are compared by the chatter's rate and depth instead of its event count (none
# on plain_wall_p8_50hz: 35, 29, 34, 34 entries at 2, 1, 1/2, 1/4 × dt; chatter RMS 17.8–18.0 mm/s).
SEEDED = ("plain_wall_m8_50hz", "plain_wall_m8_20hz")
SEEDS = range(6)
# Anticipating laws act before the VE reports contact (sdof, band read the gap at the control
# rate), so their "first contact" is a touch of a few µm, not the VE hold and the brake lag.
# The extensions place the wall by the gap at the control rate too since their re-tune
# (controllers/local_contact.py): their first contact is a 0.18-0.25 mm stop at full brake, where
# 2 % is 4-5 µm, under one encoder count (6.3 µm); measured 10-11 µm between dt and dt/2.
ANTICIPATING = ("sdof", "band", "direct_impedance", "indirect_robust")


# The re-tuned indirect_robust's first contact moves with the step by more than 2 % on these
# (seed 0): its control-rate wall fires a full brake whose onset tick the step moves. On the −8°
# walls the seed moves it as much (0.80–0.96 mm at dt, 0.80–0.97 mm at dt/2, seeds 0–5), so they
# are compared as distributions below; on the pull-out it is not converged: 0.923–0.955 mm at
# dt, 0.976–0.986 mm at dt/2 (3 %), named here as open, strict so a fix shows up.
SEED_COMPARED = {("plain_wall_m8_50hz", "indirect_robust"), ("plain_wall_m8_20hz", "indirect_robust")}
NOT_CONVERGED = {("pullout_50hz", "indirect_robust"), ("pullout_20hz", "indirect_robust")}
FIRST_CONTACT_CASES = [
    pytest.param(
        p,
        k,
        id=f"{p.stem}-{k}",
        marks=pytest.mark.xfail(
            strict=True,
            reason="open: indirect_robust's first contact on the pull-out moves 3 % on halving dt",
        ),
    )
    if (p.stem, k) in NOT_CONVERGED
    else pytest.param(p, k, id=f"{p.stem}-{k}")
    for p, k in CASES
    if (p.stem, k) not in SEED_COMPARED
]


@pytest.mark.parametrize("path,kind", slow_except(FIRST_CONTACT_CASES, QUICK))
def test_halving_the_timestep_keeps_the_first_contact(runs, path, kind):
    coarse = runs(path, kind)
    fine = runs(path, kind, **{"device.timestep_s": coarse.scenario.device.timestep_s / 2})
    assert fine.scenario.substeps == 2 * coarse.scenario.substeps
    a, b = coarse.metrics["first_contact_penetration_m"], fine.metrics["first_contact_penetration_m"]
    if kind not in ANTICIPATING:
        assert abs(a - b) <= FIRST_CONTACT_TOL * b, (a, b)
    else:
        assert abs(a - b) <= 2e-5, (a, b)  # a touch of tens of µm: within 20 µm
    if path.stem not in CHATTERING:
        assert (
            abs(fine.metrics["tangential_distance_m"] - coarse.metrics["tangential_distance_m"])
            < DISTANCE_TOL_M
        )


def _rank_sum_p(a: list[float], b: list[float]) -> float:
    """Exact two-sided permutation p-value of the Mann–Whitney rank-sum statistic (ties: mid-ranks)."""
    import itertools

    pooled = np.array(a + b)
    order = np.argsort(pooled, kind="stable")
    ranks = np.empty(len(pooled))
    ranks[order] = np.arange(1, len(pooled) + 1)
    for value in np.unique(pooled):  # mid-ranks for ties
        tied = pooled == value
        ranks[tied] = ranks[tied].mean()
    observed = ranks[: len(a)].sum()
    expected = len(a) * (len(pooled) + 1) / 2
    sums = [ranks[list(idx)].sum() for idx in itertools.combinations(range(len(pooled)), len(a))]
    extreme = sum(abs(s - expected) >= abs(observed - expected) - 1e-12 for s in sums)
    return extreme / len(sums)


@pytest.mark.slow
@pytest.mark.parametrize("name", SEEDED)
def test_chattering_runs_keep_their_distribution_over_seeds(name):
    """`none` on the ±8° walls over seeds 0–5: the entries and the max penetration at dt and dt/2
    are not told apart by an exact rank-sum test at the 5 % level, and the medians agree
    (entries within 1, max penetration within 0.2 mm)."""
    base = ph.load_scenario(name)
    samples = {}
    for scale in (1.0, 0.5):
        runs_ = [
            ph.run_scenario(
                base.with_overrides({"seed": seed, "device.timestep_s": base.device.timestep_s * scale}),
                controller="none",
            ).metrics
            for seed in SEEDS
        ]
        samples[scale] = (
            [float(m["contact_count"]) for m in runs_],
            [float(m["max_penetration_m"]) for m in runs_],
        )
    (entries_a, depth_a), (entries_b, depth_b) = samples[1.0], samples[0.5]
    assert _rank_sum_p(entries_a, entries_b) > 0.05
    assert _rank_sum_p(depth_a, depth_b) > 0.05
    assert abs(np.median(entries_a) - np.median(entries_b)) <= 1
    assert abs(np.median(depth_a) - np.median(depth_b)) <= 2e-4


@pytest.mark.slow
@pytest.mark.parametrize("name", [n for n in CHATTERING if n not in SEEDED])
def test_unseeded_chattering_runs_keep_their_rate_and_depth(runs, name):
    path = next(p for p in ARM_SCENARIOS if p.stem == name)
    coarse = runs(path, "none")
    fine = runs(path, "none", **{"device.timestep_s": coarse.scenario.device.timestep_s / 2})
    a, b = coarse.metrics, fine.metrics
    assert abs(a["chatter_rms_m_per_s"] - b["chatter_rms_m_per_s"]) <= 0.05 * b["chatter_rms_m_per_s"]
    assert abs(a["max_penetration_m"] - b["max_penetration_m"]) <= 2e-4
    assert abs(a["tangential_distance_m"] - b["tangential_distance_m"]) < DISTANCE_TOL_M


@pytest.mark.slow
@pytest.mark.parametrize("name,kind", sorted(SEED_COMPARED))
def test_seed_dependent_first_contacts_keep_their_distribution(name, kind):
    base = ph.load_scenario(name)
    samples = [
        [
            ph.run_scenario(
                base.with_overrides({"seed": seed, "device.timestep_s": base.device.timestep_s * scale}),
                controller=kind,
            ).metrics["first_contact_penetration_m"]
            for seed in SEEDS
        ]
        for scale in (1.0, 0.5)
    ]
    assert _rank_sum_p(*samples) > 0.05
    assert abs(np.median(samples[0]) - np.median(samples[1])) <= FIRST_CONTACT_TOL * 5 * np.median(samples[1])


def test_rank_sum_test_tells_shifted_samples_apart():
    """The test above can fail: two clearly different samples give p < 0.05."""
    assert _rank_sum_p([1, 2, 3, 4, 5, 6], [11, 12, 13, 14, 15, 16]) < 0.05
    assert _rank_sum_p([1, 2, 3, 4, 5, 6], [1, 2, 3, 4, 5, 6]) > 0.5


def _creep_m_per_s(
    noslip_iterations: int, push_N: float = 3.0, torque_N_m: float = 1.0, row: str = "hard"
) -> float:
    """Both brakes held at `torque_N_m` against a constant hand push; mean handle speed."""
    doc = minimal_document(
        device={
            "noslip_iterations": noslip_iterations,
            "brake_max_torque_N_m": torque_N_m,
            "brake_friction_row": row,
        }
    )
    scenario = ph.scenario_from_dict(doc)
    physics = build_physics(scenario)
    m, d = physics.model.ptr, physics.data.ptr
    q = initial_joint_angles(scenario, DeviceGeometry.from_model(m))
    d.qpos[:] = q
    m.tendon_frictionloss[:] = torque_N_m
    mujoco.mj_forward(m, d)
    site = m.site("handle").id
    start = d.site_xpos[site].copy()
    jacp = np.zeros((3, 2))
    steps = int(1.0 / m.opt.timestep)
    for direction in ((0.0, 1.0),):
        force = push_N * np.array([*direction, 0.0])
        for _ in range(steps):
            mujoco.mj_jacSite(m, d, jacp, None, site)
            d.qfrc_applied[:] = jacp.T @ force
            mujoco.mj_step(m, d)
    return float(np.linalg.norm(d.site_xpos[site] - start)) / (steps * m.opt.timestep)


def test_a_stuck_brake_holds():
    """Both brakes at their 1 N·m limit against the operator's largest force (3 N): creep below
    10 µm/s with the model's noslip iterations."""
    assert _creep_m_per_s(noslip_iterations=10) < 10e-6


def test_without_noslip_the_soft_row_creeps():
    """The other side of the boundary (SPEC §2 trap): MuJoCo's default (soft) friction row alone,
    without noslip, lets a 'locked' brake creep by millimetres per second."""
    assert _creep_m_per_s(noslip_iterations=0, row="soft") > 1e-3


def test_both_brakes_stuck_make_the_device_rigid_in_every_direction():
    """Known limit (SPEC §4): with both brakes holding, a passive device resists every direction
    up to its torque limits, so it cannot render a frictionless wall then."""
    for direction in ((1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.7, -0.7)):
        doc = minimal_document(
            operator={
                "kind": "profile",
                "start_m": [0.08, 0.2],
                "times_s": [0.0, 1.0],
                "force_N": [list(direction), list(direction)],
                "damping_N_s_per_m": 0.0,
            }
        )
        scenario = ph.scenario_from_dict(doc)
        physics = build_physics(scenario)
        m, d = physics.model.ptr, physics.data.ptr
        d.qpos[:] = initial_joint_angles(scenario, DeviceGeometry.from_model(m))
        m.tendon_frictionloss[:] = 1.0
        mujoco.mj_forward(m, d)
        start = d.site_xpos[m.site("handle").id].copy()
        jacp = np.zeros((3, 2))
        for _ in range(1000):
            mujoco.mj_jacSite(m, d, jacp, None, m.site("handle").id)
            d.qfrc_applied[:] = jacp.T @ np.array([*direction, 0.0])
            mujoco.mj_step(m, d)
        assert np.linalg.norm(d.site_xpos[m.site("handle").id] - start) < 1e-6

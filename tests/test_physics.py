"""Physics invariants over every shipped scenario and every built-in controller (one battery,
as dm_control's suite tests do), and the stuck-brake creep bound."""

import math

import mujoco
import numpy as np
import pytest

import passive_haptic as ph
from passive_haptic.control.controllers import BUILTIN

from passive_haptic.device.model import DeviceGeometry, build_physics
from passive_haptic.sim.runner import initial_joint_angles
from tests.conftest import SHIPPED, minimal_document

# The arm's scenarios. The five-bar's (model five_bar/…) run the same battery, with the bounds
# measured for that device, in tests/test_five_bar_runs.py.
ARM_SCENARIOS = [p for p in SHIPPED if "five_bar/" not in p.read_text(encoding="utf-8")]
CASES = [(path, kind) for path in ARM_SCENARIOS for kind in BUILTIN]
IDS = [f"{p.stem}-{k}" for p, k in CASES]

# Halving the physics timestep (0.5 ms → 0.25 ms) may move these metrics by at most:
# - max_penetration_m: 0.2 mm. The peak is set by the brake lag and the VE hold at each
#   (re-)contact; stick-slip transitions are discrete events, so the tick at which a brake
#   unsticks, and with it a re-contact's peak, shifts with the step. 0.2 mm is ~15% of the
#   ~1.3 mm peaks at 50 Hz and below what the paper's Fig. 8 resolves. Measured worst case over
#   the shipped scenarios: 0.16 mm (tdpc, plain wall 50 Hz).
# - tangential_distance_m: 2 mm of ~115 mm travelled (<2%); measured worst case 1.3 mm
#   (indirect, plain wall 20 Hz). Both measured with `passive-haptic sweep SCENARIO
#   --grid device.timestep_s=0.0005,0.00025 --controllers none,tdpc,direct,indirect`.
PENETRATION_TOL_M = 2e-4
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


@pytest.mark.parametrize("path,kind", CASES, ids=IDS)
def test_brakes_never_produce_energy(runs, path, kind):
    result = runs(path, kind)
    energy = result.recording["brake_energy_J"]
    assert result.metrics["brake_energy_J"] <= 0.0
    assert np.all(energy <= 0.0), "the brakes' net work must never be positive"
    # Measured: with both brakes held stuck near their torque limit while one creeps (~1e-8 to
    # 3e-7 rad/s) the constraint force of a step times the velocity at its end reads up to
    # +2.3e-12 J per tick (`sdof` on pullout_20hz, 29 ticks, independent of noslip iterations
    # 10..100) and +2.7e-12 J (none, tdpc, indirect on the plain walls turned −8°, 34–41 ticks,
    # both brakes stuck, brake 1 at 1 N·m): a discretization of the power measurement, not
    # energy the brakes return (the net work above never goes positive). Bounded at 1e-11 J
    # per tick for every controller.
    assert np.all(np.diff(energy) <= 1e-11), "brake power must be ≤ 0 at every tick"


@pytest.mark.parametrize("path,kind", CASES, ids=IDS)
def test_run_completes_with_finite_signals_and_no_mujoco_warning(runs, path, kind):
    result = runs(path, kind)
    assert result.completed
    assert result.recording.n == result.scenario.n_ticks
    table = result.recording.table
    assert np.isfinite(table).all()
    assert all(w.number == 0 for w in result.physics.data.ptr.warning)
    for name, value in result.metrics.items():
        if isinstance(value, float) and name not in (
            "approx_angle_deg_min",
            "approx_angle_deg_max",
            "alpha_mean",
        ):
            assert math.isfinite(value), name


@pytest.mark.parametrize("path,kind", CASES, ids=IDS)
def test_same_seed_same_trace(runs, path, kind):
    first = runs(path, kind)
    again = ph.run_scenario(ph.load_scenario(path), controller=kind)
    np.testing.assert_array_equal(first.recording.table, again.recording.table)
    drop = ("wall_time_s",)
    assert {k: v for k, v in first.metrics.items() if k not in drop} == {
        k: v for k, v in again.metrics.items() if k not in drop
    }


# Open (measured, issue 10): on the plain walls turned ±8° the chattering runs are not converged
# in the timestep: re-contact peaks move 0.08–0.54 mm when it is halved (plain_wall_m8_*: none,
# indirect, band 0.2–0.54 mm; plain_wall_p8_20hz: none/band 2.2 mm of travel, tdpc 0.21 mm), and
# tdpc on plain_wall_m8_20hz jams at one step and not at the other (106 mm of travel). Near
# −2.5° the wall normal lines up with R2 and the handle is close to the jam boundary, so a
# stick-slip event that shifts by one step changes the answer. Strict: a fix shows up here.
NOT_TIMESTEP_CONVERGED = {
    ("plain_wall_m8_20hz", "none"),
    ("plain_wall_m8_20hz", "tdpc"),
    ("plain_wall_m8_20hz", "indirect"),
    ("plain_wall_m8_20hz", "band"),
    ("plain_wall_m8_50hz", "none"),
    ("plain_wall_m8_50hz", "indirect"),
    ("plain_wall_p8_20hz", "none"),
    ("plain_wall_p8_20hz", "tdpc"),
    ("plain_wall_p8_20hz", "band"),
}
TIMESTEP_CASES = [
    pytest.param(
        p,
        k,
        id=f"{p.stem}-{k}",
        marks=pytest.mark.xfail(
            strict=True, reason="open: not timestep-converged near the jam boundary (issue 10)"
        ),
    )
    if (p.stem, k) in NOT_TIMESTEP_CONVERGED
    else pytest.param(p, k, id=f"{p.stem}-{k}")
    for p, k in CASES
]


@pytest.mark.parametrize("path,kind", TIMESTEP_CASES)
def test_halving_the_timestep_does_not_change_the_answer(runs, path, kind):
    coarse = runs(path, kind)
    fine = runs(path, kind, **{"device.timestep_s": coarse.scenario.device.timestep_s / 2})
    assert fine.scenario.substeps == 2 * coarse.scenario.substeps
    assert abs(fine.metrics["max_penetration_m"] - coarse.metrics["max_penetration_m"]) < PENETRATION_TOL_M
    assert (
        abs(fine.metrics["tangential_distance_m"] - coarse.metrics["tangential_distance_m"]) < DISTANCE_TOL_M
    )


def _creep_m_per_s(noslip_iterations: int, push_N: float = 3.0, torque_N_m: float = 1.0) -> float:
    """Both brakes held at `torque_N_m` against a constant hand push; mean handle speed."""
    doc = minimal_document(
        device={"noslip_iterations": noslip_iterations, "brake_max_torque_N_m": torque_N_m}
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


def test_without_noslip_the_brakes_creep():
    """The other side of the boundary (SPEC §2 trap): MuJoCo's regularized friction alone lets a
    'locked' brake creep by millimetres per second."""
    assert _creep_m_per_s(noslip_iterations=0) > 1e-3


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

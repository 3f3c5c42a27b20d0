"""`passive_haptic.Simulation`: a run stepped by hand equals `run_scenario`, and a restored
snapshot continues bit for bit (physics, brake lag, sensors and filters, estimators, the
virtual environment's hold, the controller, the observers, the operator)."""

import numpy as np
import pytest

import passive_haptic as ph
from tests.conftest import slow_except

CASES = [
    ("plain_wall_50hz", "direct", {}),
    ("plain_wall_50hz", "indirect_robust", {"device.velocity_estimator": "foaw"}),
    ("plain_wall_20hz", "indirect", {"device.ft_noise_N": 0.2, "device.velocity_noise_rad_per_s": 0.02}),
    ("five_bar_pter_plain_wall", "sdof", {}),
    ("scenarios/suite/replay_hand.toml", "direct_impedance", {}),
]


def _scenario(name, overrides):
    return ph.load_scenario(name).with_overrides({"duration_s": 1.2, **overrides})


@pytest.mark.parametrize(
    "name,kind,overrides",
    slow_except(
        CASES,
        {"plain_wall_50hz-direct", "plain_wall_20hz-indirect"},
        ids=[f"{c[0].split('/')[-1]}-{c[1]}" for c in CASES],
    ),
)
def test_a_restored_snapshot_continues_bit_for_bit(name, kind, overrides):
    scenario = _scenario(name, overrides)
    whole = ph.run_scenario(scenario, controller=kind)
    sim = ph.Simulation(scenario, controller=kind)
    sim.step(317)  # mid-contact, between virtual-environment samples
    saved = sim.snapshot()
    sim.step(400)
    first = sim.recording.table[317:717].copy()
    sim.restore(saved)
    assert sim.tick == 317 and sim.t_s == pytest.approx(0.317)
    while not sim.done:
        sim.step(100)
    result = sim.result()
    np.testing.assert_array_equal(result.recording.table, whole.recording.table)
    np.testing.assert_array_equal(first, whole.recording.table[317:717])
    drop = {"wall_time_s"}
    assert {k: v for k, v in result.metrics.items() if k not in drop} == {
        k: v for k, v in whole.metrics.items() if k not in drop
    }


@pytest.mark.slow
def test_a_snapshot_restores_into_a_run_that_went_elsewhere():
    """Restore after the run went on past the end: the rows from the snapshot on are rewritten."""
    scenario = _scenario("plain_wall_50hz", {})
    sim = ph.Simulation(scenario, controller="none")
    sim.step(100)
    saved = sim.snapshot()
    sim.step(10_000)
    assert sim.done and sim.result().completed
    sim.restore(saved)
    assert not sim.done and sim.result().recording.n == 100
    sim.step(10_000)
    np.testing.assert_array_equal(
        sim.recording.table, ph.run_scenario(scenario, controller="none").recording.table
    )


def test_step_by_step_exposes_named_physics():
    sim = ph.Simulation(ph.load_scenario("plain_wall_50hz"), controller="direct")
    q0 = sim.physics.named.data.qpos["j1"].copy()
    assert sim.step(5) == 5 and sim.tick == 5
    assert sim.physics.named.data.qpos["j1"] != q0
    partial = sim.result()
    assert not partial.completed and partial.recording.n == 5


def test_reading_the_named_physics_changes_nothing_in_the_run():
    """The named Physics is built on first use over the run's own data (dm_control runs
    mj_forward on it): mid-run the run continues bit for bit, and a finished run's data, which
    `RunResult` keeps and pickles, is the same whether or not `physics` was read."""
    import pickle

    scenario = ph.load_scenario("five_bar_pter_plain_wall").with_overrides({"duration_s": 0.3})
    plain = ph.run_scenario(scenario, controller="direct")
    sim = ph.Simulation(scenario, controller="direct")
    sim.step(120)  # through the first contact at ~0.08 s
    assert sim.physics.data.ptr is sim.data and sim.physics.model.ptr is sim.data.model
    sim.step(10**6)
    np.testing.assert_array_equal(sim.recording.table, plain.recording.table)
    kept = pickle.dumps(plain.data)
    assert plain.physics.named.data.qpos.shape[0] == plain.data.model.nq
    assert pickle.dumps(plain.data) == kept

"""`device.velocity_estimator`: the fast loop and the reference loop use the same estimator (bit
for bit), the default is today's inline filtered difference, and each estimator is what the
loop actually uses (its recorded estimate equals the estimator fed the recorded encoders)."""

import numpy as np
import pytest

import passive_haptic as ph
from passive_haptic.device import kinematics, sensors, velocity
from passive_haptic.errors import ScenarioError
from passive_haptic.config import schema
from passive_haptic.sim import setup as sim_setup
from passive_haptic.sim.reference import run_reference
from tests.conftest import SCENARIO_DIR
from tests.test_fastpath import first_difference

ESTIMATORS = [k for k in velocity.ESTIMATORS]


def _scenario(estimator: str, **extra):
    return ph.load_scenario(SCENARIO_DIR / "plain_wall_50hz.toml").with_overrides(
        {"duration_s": 0.8, "device.velocity_estimator": estimator, **extra}
    )


def test_schema_choices_are_the_device_estimators():
    key = next(k for k in schema.DEVICE if k.name == "velocity_estimator")
    assert tuple(key.choices) == velocity.ESTIMATORS
    assert key.default == "filtered_difference"


def test_default_uses_no_estimator_object():
    assert sim_setup.rate_estimators(_scenario("filtered_difference")) is None
    kinds = [type(e).__name__ for e in sim_setup.rate_estimators(_scenario("foaw"))]
    assert kinds == ["FOAW", "FOAW"]


@pytest.mark.parametrize("kind", ["direct", pytest.param("indirect_robust", marks=pytest.mark.slow)])
@pytest.mark.parametrize(
    "estimator",
    [e if e == "filtered_difference" else pytest.param(e, marks=pytest.mark.slow) for e in ESTIMATORS],
)
def test_fast_loop_equals_reference_for_each_estimator(estimator, kind):
    scenario = _scenario(estimator, **{"device.velocity_noise_rad_per_s": 0.05, "seed": 2})
    fast = ph.run_scenario(scenario, controller=kind)
    ref = run_reference(scenario, controller=kind)
    a, b = fast.recording.table[: fast.recording.n], ref.table[: ref.n]
    assert first_difference(a, b) is None


def test_explicit_default_is_bit_for_bit_the_implicit_one():
    base = ph.load_scenario(SCENARIO_DIR / "plain_wall_50hz.toml").with_overrides({"duration_s": 0.8})
    a = ph.run_scenario(base, controller="direct").recording.table
    b = ph.run_scenario(_scenario("filtered_difference"), controller="direct").recording.table
    assert first_difference(a, b) is None


@pytest.mark.parametrize("estimator", ["foaw", "levant"])
def test_recorded_estimate_is_the_estimator_of_the_recorded_encoders(estimator):
    """Without velocity noise the recorded shaft-rate estimate is the estimator applied to the
    quantized shaft angles C q (recomputed here from the recorded true joint angles)."""
    scenario = _scenario(estimator)
    r = ph.run_scenario(scenario, controller="none")
    sim = ph.Simulation(scenario, controller="none")  # the run's start, before any tick
    C = sim._core.kin.coupling
    quantum = sim._core._quantum
    q0 = np.asarray([sim.physics.named.data.qpos[j][0] for j in ("j1", "j2")])
    enc = np.round((r.recording["q_rad"] @ C.T) / quantum) * quantum
    start = np.round((C @ q0) / quantum) * quantum
    for i, est in enumerate(sim_setup.rate_estimators(scenario)):
        est.update(float(start[i]))
        expected = np.array([est.update(float(v)) for v in enc[:, i]])
        np.testing.assert_allclose(r.recording["shaft_rate_est_rad_per_s"][:, i], expected, rtol=0, atol=1e-9)


@pytest.mark.slow
def test_estimators_differ_from_the_default():
    a = ph.run_scenario(_scenario("filtered_difference"), controller="none").recording
    for estimator in ("foaw", "levant"):
        b = ph.run_scenario(_scenario(estimator), controller="none").recording
        assert not np.array_equal(a["shaft_rate_est_rad_per_s"], b["shaft_rate_est_rad_per_s"])


def test_unknown_estimator_names_the_key():
    with pytest.raises(ScenarioError, match="velocity_estimator"):
        _scenario("kalman")


@pytest.mark.parametrize("estimator", ["foaw", "levant"])
def test_the_m_brake_loop_uses_the_chosen_estimator_on_every_brake(estimator):
    """The five-bar with four brakes (sim/core.py): the recorded estimate of every brake is
    the estimator applied to that brake's quantized shaft angle (C q from the recorded base-joint
    angles), primed with the start, as in the arm's loops."""
    scenario = ph.load_scenario("five_bar_pter_plain_wall").with_overrides(
        {"device.velocity_estimator": estimator, "device.velocity_noise_rad_per_s": 0.0, "duration_s": 0.5}
    )
    r = ph.run_scenario(scenario, controller="none")
    rec = r.recording
    C = kinematics.for_model(r.physics.model.ptr).coupling
    assert C.shape == (4, 2)
    quantum = sensors.quantum_rad(scenario.device.encoder_counts_per_rev)
    enc = np.round((rec["q_rad"][: rec.n] @ C.T) / quantum) * quantum
    for i, est in enumerate(sim_setup.rate_estimators(scenario, 4)):
        est.update(float(enc[0, i]))
        expected = np.array([est.update(float(v)) for v in enc[:, i]])
        np.testing.assert_allclose(rec["shaft_rate_est_rad_per_s"][: rec.n, i], expected, rtol=0, atol=1e-9)

"""The suite tasks as dm_env environments: the dm_env contract (EnvironmentTestMixin on two
tasks), a battery over every suite task, and the policy that reproduces a built-in controller
giving the runner's recorded table bit for bit."""

import numpy as np
import pytest
from absl.testing import absltest
from dm_env import test_utils

import passive_haptic as ph
from passive_haptic import environments
from passive_haptic.errors import ScenarioError
from passive_haptic.environments import BrakeEnv, ControllerPolicy
from tests.conftest import slow_except

SHORT = {"duration_s": 0.03}  # 30 ticks: the mixin's episodes end


class _Mixin(test_utils.EnvironmentTestMixin):
    task = ""

    def make_object_under_test(self):
        return environments.load(self.task, seed=1, overrides=SHORT)

    def make_action_sequence(self):
        rng = np.random.default_rng(0)
        m = self.make_object_under_test().action_spec().shape[0]
        for _ in range(70):  # more than two episodes
            yield rng.uniform(0.0, 1.0, size=m)


class PlaneEnvContractTest(_Mixin, absltest.TestCase):
    task = "plane_50hz"


class DiscEnvContractTest(_Mixin, absltest.TestCase):
    task = "disc_convex"


class ReplayEnvContractTest(_Mixin, absltest.TestCase):
    task = "replay_hand"


@pytest.mark.slow  # its long action sequence runs ~1 s; the arm's classes keep the quick loop
class FiveBarEnvContractTest(_Mixin, absltest.TestCase):
    task = "suite_five_bar/plane_50hz"


@pytest.mark.slow
class FiveBarPterEnvContractTest(_Mixin, absltest.TestCase):
    task = "suite_five_bar_pter/square_corners"


def test_tasks_are_the_suite_and_all_tasks_every_shipped_scenario():
    assert len(environments.TASKS) >= 8 and "disc_convex" in environments.TASKS
    assert set(environments.TASKS) < set(environments.ALL_TASKS)
    assert "plain_wall_50hz" in environments.ALL_TASKS


def test_load_takes_a_path_as_well_as_a_name():
    path = ph.load_scenario("channel").source
    assert environments.load(path).scenario.name == environments.load("channel").scenario.name


def test_action_spec_is_alpha_per_brake_from_the_physics():
    env = environments.load("plane_50hz", overrides=SHORT)
    spec = env.action_spec()
    env.reset()
    assert spec.shape == (int(env._core.physics.model.ptr.ntendon),) == (2,)
    assert environments.load("suite_five_bar_pter/plane_50hz", overrides=SHORT).action_spec().shape == (4,)
    assert np.all(spec.minimum == 0.0) and np.all(spec.maximum == 1.0)


@pytest.mark.parametrize("bad", [[1.01, 0.5], [-0.01, 0.5], [np.nan, 0.5], [0.5]])
def test_an_action_outside_the_spec_is_refused(bad):
    env = environments.load("plane_50hz", overrides=SHORT)
    env.reset()
    with pytest.raises(ValueError, match="action"):
        env.step(np.array(bad))


def test_bad_task_and_bad_override_name_the_problem():
    with pytest.raises(ScenarioError, match="no shipped scenario"):
        environments.load("disc_convx")
    with pytest.raises(ScenarioError, match="radius_m"):
        environments.load("disc_convex", overrides={"wall.radius_m": -1.0})
    with pytest.raises(ScenarioError, match="seed"):
        environments.load("disc_convex", seed=1.5)


def _rollout(env, policy):
    ts = env.reset()
    observations, rewards = [ts.observation], []
    while not ts.last():
        ts = env.step(policy(ts.observation))
        observations.append(ts.observation)
        rewards.append(ts.reward)
    return observations, np.array(rewards)


@pytest.mark.parametrize("task", slow_except(environments.TASKS, {"plane_50hz"}, ids=environments.TASKS))
def test_every_suite_task_is_finite_and_deterministic_per_seed(task):
    overrides = {"duration_s": 0.4, "device.ft_noise_N": 0.1}
    rng_policy = lambda seed: lambda obs, r=np.random.default_rng(seed): r.uniform(0, 1, 2)  # noqa: E731
    a_obs, a_rew = _rollout(environments.load(task, seed=4, overrides=overrides), rng_policy(0))
    b_obs, b_rew = _rollout(environments.load(task, seed=4, overrides=overrides), rng_policy(0))
    assert len(a_obs) == 401
    for obs in a_obs:
        for name, value in obs.items():
            assert np.all(np.isfinite(value)), (name, value)
    assert np.all(a_rew <= 0.0) and np.all(np.isfinite(a_rew))
    assert np.array_equal(a_rew, b_rew)
    assert all(np.array_equal(a[k], b[k]) for a, b in zip(a_obs, b_obs) for k in a)
    # another seed draws other F/T noise: the first F/T reading already differs
    env_c = environments.load(task, seed=5, overrides=overrides)
    assert not np.array_equal(
        env_c.reset().observation["ft_force_N"],
        environments.load(task, seed=4, overrides=overrides).reset().observation["ft_force_N"],
    )


REPRODUCIBLE = ("none", "direct", "indirect", "direct_impedance", "indirect_robust")


# indirect_robust's brake choice and both extensions' wall at the control rate reshape Fd (no α
# policy can reproduce them): without them, the laws are α policies like the others.
ALPHA_ONLY = {
    "indirect_robust": {"controller.select_brake": False, "controller.local_contact": False},
    "direct_impedance": {"controller.local_contact": False},
}


def _same_as_runner(task, controller, overrides=None):
    if controller in ALPHA_ONLY:
        overrides = {**(overrides or {}), **ALPHA_ONLY[controller]}
    env = environments.load(task, seed=2, overrides=overrides)
    policy = ControllerPolicy(controller, env.scenario)
    _rollout(env, policy)
    result = ph.run_scenario(env.scenario, controller=controller)
    assert env.recording.n == result.recording.n == env.scenario.n_ticks
    return env.recording.table, result.recording.table


@pytest.mark.slow
@pytest.mark.parametrize("controller", REPRODUCIBLE)
@pytest.mark.parametrize("task", ["plane_50hz", "square_corners"])
def test_a_policy_reproducing_a_controller_gives_the_runners_table_bit_for_bit(task, controller):
    ours, runner = _same_as_runner(task, controller, {"device.ft_noise_N": 0.1})
    assert np.array_equal(ours, runner)


@pytest.mark.parametrize(
    "task", slow_except(environments.TASKS, {"plane_50hz", "replay_hand"}, ids=environments.TASKS)
)
def test_direct_as_a_policy_matches_the_runner_on_every_task(task):
    ours, runner = _same_as_runner(task, "direct", {"duration_s": 0.6})
    assert np.array_equal(ours, runner)


@pytest.mark.slow
def test_unequal_alphas_scale_each_brake_alone():
    env = environments.load("plane_50hz", overrides={"duration_s": 1.0})
    ts = env.reset()
    while not ts.last():
        ts = env.step(np.array([0.0, 0.5]))
    rec = env.recording
    cmd = rec["brake_command_N_m"]
    # on the plain wall brake 2 does the work (SPEC §2): at α = (0, 0.5) brake 1 never acts and
    # brake 2 gets half of what the passive constraint offers it
    assert np.all(cmd[:, 0] == 0.0) and cmd[:, 1].max() > 0.0
    assert np.all(rec["alpha"] == 0.25)  # the recorded α is the brakes' mean


def test_a_law_that_reshapes_the_desired_force_is_refused_as_a_policy():
    scenario = ph.load_scenario("plane_50hz")
    with pytest.raises(ScenarioError, match="tdpc"):
        ControllerPolicy("tdpc", scenario)
    with pytest.raises(ScenarioError, match="indirect_robust"):
        ControllerPolicy("indirect_robust", scenario)  # its brake choice is on by default
    with pytest.raises(ScenarioError, match="direct_impedance"):
        ControllerPolicy("direct_impedance", scenario)  # its control-rate wall is on by default


def test_ticks_per_step_holds_the_action_and_sums_the_reward():
    one = environments.load("plane_50hz", overrides={"duration_s": 0.2})
    five = BrakeEnv(one.scenario, ticks_per_step=5)
    _, r1 = _rollout(one, lambda obs: np.ones(2))
    _, r5 = _rollout(five, lambda obs: np.ones(2))
    assert len(r5) == 40
    assert np.allclose(r5, r1.reshape(40, 5).sum(axis=1), rtol=1e-12, atol=0.0)
    with pytest.raises(ValueError, match="ticks_per_step"):
        BrakeEnv(one.scenario, ticks_per_step=0)


@pytest.mark.slow
def test_reward_prefers_a_shallow_passive_follower_to_no_control():
    env = environments.load("plane_50hz", overrides={"duration_s": 2.0, **ALPHA_ONLY["indirect_robust"]})
    _, none = _rollout(env, ControllerPolicy("none", env.scenario))
    _, robust = _rollout(env, ControllerPolicy("indirect_robust", env.scenario))
    assert robust.sum() > none.sum()


@pytest.mark.slow
@pytest.mark.parametrize("task", ["suite_five_bar/plane_50hz", "suite_five_bar_pter/plane_50hz"])
@pytest.mark.parametrize("controller", ["none", "direct", "indirect"])
def test_a_policy_reproduces_the_runner_on_the_five_bars_bit_for_bit(task, controller):
    """The five-bars run the same tick: a controller as a policy gives the runner's table."""
    env = environments.load(task, overrides={"duration_s": 0.5})
    policy = ControllerPolicy(controller, env.scenario)
    policy.reset()
    step = env.reset()
    while not step.last():
        step = env.step(policy(step.observation))
    run = ph.run_scenario(env.scenario, controller=controller).recording
    np.testing.assert_array_equal(env.recording.table[: run.n], run.table[: run.n])
    assert task in environments.ALL_TASKS and task in environments.FIVE_BAR_TASKS

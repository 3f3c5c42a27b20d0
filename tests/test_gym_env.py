"""The suite tasks as Gymnasium environments (the `gym` extra): every shipped task registered on
both devices and passing Gymnasium's own checker, seeded resets reproducible and equal to the
dm_env's episode, truncation at the scenario's end, actions outside the box rejected."""

import importlib
import sys
import warnings

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium")

from gymnasium.utils.env_checker import check_env

from passive_haptic import environments
from passive_haptic.environments import gym as ph_gym

SHORT = {"duration_s": 0.02}  # 20 ticks: the checker's steps never reach the end
# One arm plane, the replayed hand, the five-bar and P-TER's five-bar: the quick loop's cases;
# CI checks every id.
QUICK = {
    "passive_haptic/plane_50hz-v0",
    "passive_haptic/replay_hand-v0",
    "passive_haptic/five_bar_disc_convex-v0",
    "passive_haptic/five_bar_pter_square_corners-v0",
}


def _make(env_id="passive_haptic/plane_50hz-v0", **kwargs):
    kwargs.setdefault("overrides", SHORT)
    return gymnasium.make(env_id, **kwargs)


def _rollout(env, seed, n_steps, action_seed=0):
    """Observations (stacked per key), rewards and flags of n_steps fixed random actions."""
    rng = np.random.default_rng(action_seed)
    obs, _ = env.reset(seed=seed)
    frames, rewards, flags = [obs], [], []
    for _ in range(n_steps):
        obs, reward, terminated, truncated, _ = env.step(rng.uniform(0.0, 1.0, env.action_space.shape))
        frames.append(obs)
        rewards.append(reward)
        flags.append((terminated, truncated))
    return {k: np.stack([f[k] for f in frames]) for k in frames[0]}, np.array(rewards), flags


def test_every_shipped_task_on_both_devices_has_an_id():
    ids = set(gymnasium.registry)
    for task in environments.ALL_TASKS:
        assert ph_gym.gym_id(task) in ids and ph_gym.TASK_OF_ID[ph_gym.gym_id(task)] == task
    assert set(environments.TASKS) | set(environments.FIVE_BAR_TASKS) <= set(ph_gym.TASK_OF_ID.values())
    assert len(ph_gym.TASK_OF_ID) == len(environments.ALL_TASKS)  # no two tasks share an id
    assert ph_gym.gym_id("suite_five_bar/channel") == "passive_haptic/five_bar_channel-v0"
    assert ph_gym.gym_id("suite_five_bar_pter/channel") == "passive_haptic/five_bar_pter_channel-v0"
    assert ph_gym.gym_id("plain_wall_50hz") == "passive_haptic/plain_wall_50hz-v0"


def test_a_task_in_an_unmapped_folder_has_no_id():
    with pytest.raises(ValueError, match="no Gymnasium name for the task 'elsewhere/x'"):
        ph_gym.gym_id("elsewhere/x")


def test_registering_twice_changes_nothing_and_module_prefixed_ids_work():
    before = dict(gymnasium.registry)
    ph_gym.register()
    assert dict(gymnasium.registry) == before
    env = gymnasium.make("passive_haptic.environments.gym:passive_haptic/plane_50hz-v0", overrides=SHORT)
    assert env.unwrapped.dm_env.scenario.name == environments.load("plane_50hz").scenario.name


@pytest.mark.parametrize(
    "env_id",
    [
        pytest.param(i, marks=() if i in QUICK else pytest.mark.slow)
        for i in sorted(ph_gym.gym_id(t) for t in environments.ALL_TASKS)
    ],
)
def test_every_task_passes_gymnasiums_env_checker(env_id):
    env = _make(env_id, render_mode="rgb_array")
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # "observations not equal although similar" etc. fail
        # The honest ±∞ bounds of unbounded observations (forces, angles) are only advice.
        warnings.filterwarnings("ignore", message=r".*Box observation space (minimum|maximum) value is")
        check_env(env.unwrapped)
    env.close()


def test_spaces_come_from_the_dm_env_specs():
    env = _make("passive_haptic/five_bar_pter_plane_50hz-v0").unwrapped
    spec = env.dm_env.action_spec()
    assert env.action_space.shape == spec.shape == (4,) and env.action_space.dtype == np.float64
    assert np.array_equal(env.action_space.low, spec.minimum)
    assert np.array_equal(env.action_space.high, spec.maximum)
    obs_spec = env.dm_env.observation_spec()
    assert set(env.observation_space.spaces) == set(obs_spec)
    for key, box in env.observation_space.spaces.items():
        assert box.shape == obs_spec[key].shape and box.dtype == obs_spec[key].dtype, key
    assert env.observation_space["penetration_m"].low == 0.0
    assert env.observation_space["time_s"].high == pytest.approx(SHORT["duration_s"])


def test_the_same_seed_gives_the_same_trajectory_and_another_seed_another():
    env = _make(overrides={"duration_s": 0.05})
    obs_a, rew_a, _ = _rollout(env, seed=5, n_steps=40)
    obs_b, rew_b, _ = _rollout(env, seed=5, n_steps=40)
    obs_c, _, _ = _rollout(env, seed=6, n_steps=40)
    assert all(np.array_equal(obs_a[k], obs_b[k]) for k in obs_a) and np.array_equal(rew_a, rew_b)
    assert not np.array_equal(obs_a["ft_force_N"], obs_c["ft_force_N"])  # the noise is the seed's


def test_an_episode_is_the_dm_env_episode_of_the_same_seed():
    """The wrapper adds no tick of its own: bit for bit the dm_env's observations and rewards."""
    task, n = "suite_five_bar/square_corners", 30
    env = gymnasium.make(ph_gym.gym_id(task), overrides={"duration_s": 0.05})
    obs, rewards, _ = _rollout(env, seed=2, n_steps=n)
    dm = environments.load(task, seed=2, overrides={"duration_s": 0.05})
    rng = np.random.default_rng(0)
    ts = dm.reset()
    dm_obs, dm_rewards = [ts.observation], []
    for _ in range(n):
        ts = dm.step(rng.uniform(0.0, 1.0, dm.action_spec().shape))
        dm_obs.append(ts.observation)
        dm_rewards.append(ts.reward)
    for key in obs:
        assert np.array_equal(obs[key], np.stack([o[key] for o in dm_obs])), key
    assert np.array_equal(rewards, np.array(dm_rewards))


def test_an_unseeded_reset_is_the_files_seed_first_then_a_drawn_one():
    env = _make()
    first, _ = env.reset()
    assert env.unwrapped.dm_env.scenario.seed == environments.load("plane_50hz").scenario.seed
    same_as_file, _ = env.reset(seed=environments.load("plane_50hz").scenario.seed)
    assert all(np.array_equal(first[k], same_as_file[k]) for k in first)
    env.reset(seed=11)
    env.reset()
    drawn = env.unwrapped.dm_env.scenario.seed
    env.reset(seed=11)
    env.reset()
    assert env.unwrapped.dm_env.scenario.seed == drawn != 11  # reproducible after a seeded reset


def test_the_last_step_truncates_and_nothing_terminates():
    env = _make(overrides={"duration_s": 0.01}, ticks_per_step=3)  # 10 ticks: 4 steps, the last 1 tick
    _, _, flags = _rollout(env, seed=0, n_steps=4)
    assert flags == [(False, False)] * 3 + [(False, True)]
    with pytest.raises(RuntimeError, match="after the episode ended: call reset"):
        env.unwrapped.step(np.ones(2))


def test_a_step_before_reset_raises():
    with pytest.raises(RuntimeError, match="before reset"):
        ph_gym.BrakeGymEnv("plane_50hz", overrides=SHORT).step(np.ones(2))


@pytest.mark.parametrize(
    "action,message",
    [
        ([1.5, 0.0], r"α must be finite and in \[0, 1\], got \[1.5, 0.0\]"),
        ([-0.1, 0.5], r"α must be finite and in \[0, 1\]"),
        ([np.nan, 0.5], r"α must be finite"),
        ([0.5, 0.5, 0.5], r"expected 2 values of α"),
    ],
)
def test_an_action_outside_the_space_is_rejected_and_the_episode_does_not_advance(action, message):
    env = _make().unwrapped
    obs, _ = env.reset(seed=0)
    with pytest.raises(ValueError, match=message):
        env.step(np.array(action))
    after, *_ = env.step(np.array([0.5, 0.5]))
    assert after["time_s"] == pytest.approx(obs["time_s"] + 1e-3)  # the rejected step ran no tick


def test_clip_action_wrapper_is_the_documented_way_to_clip():
    clipped = gymnasium.wrappers.ClipAction(_make())
    clipped.reset(seed=0)
    obs_clipped, *_ = clipped.step(np.array([1.5, -3.0]))
    raw = _make()
    raw.reset(seed=0)
    obs_raw, *_ = raw.step(np.array([1.0, 0.0]))
    assert all(np.array_equal(obs_clipped[k], obs_raw[k]) for k in obs_raw)


def test_render_modes():
    assert _make().unwrapped.render() is None
    env = _make("passive_haptic/five_bar_disc_convex-v0", render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (ph_gym.RENDER_SIZE_PX, ph_gym.RENDER_SIZE_PX, 3) and frame.dtype == np.uint8
    red = (frame[..., 0] > 200) & (frame[..., 1] < 60) & (frame[..., 2] < 60)
    inside = np.all(frame == (200, 200, 200), axis=-1)
    assert red.sum() > 10 and inside.sum() > 100  # the handle and the disc's inside are drawn
    with pytest.raises(
        ValueError, match=r"render_mode: expected None or one of \['rgb_array'\], got 'depth'"
    ):
        ph_gym.BrakeGymEnv("plane_50hz", render_mode="depth")


class _UnseededEnv(ph_gym.BrakeGymEnv):
    """A broken wrapper: reset ignores its seed (the noise of a fresh seed every episode)."""

    def reset(self, *, seed=None, options=None):
        gymnasium.Env.reset(self, seed=seed)
        self.dm_env.scenario = self._scenario.with_overrides(
            {"seed": int(np.random.default_rng().integers(2**31))}
        )
        self._running = True
        ts = self.dm_env.reset()
        return ts.observation, self._info(ts.observation)


def test_the_checker_catches_a_reset_that_ignores_its_seed():
    env = _UnseededEnv("plane_50hz", overrides=SHORT)
    env.spec = gymnasium.spec("passive_haptic/plane_50hz-v0")  # deterministic, as registered
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        with pytest.raises(AssertionError, match="non-deterministic"):
            check_env(env, skip_render_check=True)


def test_without_the_extra_the_import_names_the_missing_package(monkeypatch):
    monkeypatch.setitem(sys.modules, "gymnasium", None)  # as if not installed
    monkeypatch.delitem(sys.modules, "passive_haptic.environments.gym")
    with pytest.raises(ModuleNotFoundError, match=r"needs gymnasium .*pip install 'passive_haptic\[gym\]'"):
        importlib.import_module("passive_haptic.environments.gym")

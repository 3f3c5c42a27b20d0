r"""The suite tasks as Gymnasium environments, beside the dm_env ones (the optional `gym` extra).

    pip install "passive_haptic[gym]"

    import gymnasium
    import passive_haptic.environments.gym  # registers every task (gymnasium has no plugin discovery)
    env = gymnasium.make("passive_haptic/disc_convex-v0")
    obs, info = env.reset(seed=3)
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())

or without the import line, `gymnasium.make("passive_haptic.environments.gym:passive_haptic/disc_convex-v0")`
(gymnasium imports the module before it looks the id up). Gymnasium ≥ 1.0 discovers no
third-party environments by entry point (the 0.26 plugin hook is gone), so registering on import
is the mechanism it documents; `gymnasium.register_envs(passive_haptic.environments.gym)` keeps
linters from calling the import unused.

Ids: `passive_haptic/NAME-v0` for every shipped scenario `passive_haptic.environments.load`
accepts by name (`environments.ALL_TASKS`), the arm's suite (`environments.TASKS`) and the
five-bars' (`environments.FIVE_BAR_TASKS`) included; a folder's slash becomes part of the name,
`suite_five_bar/channel` → `five_bar_channel`, `suite_five_bar_pter/channel` →
`five_bar_pter_channel` (`gym_id(task)`, and `TASK_OF_ID` the other way).

The environment is the dm_env one (`passive_haptic.environments.env.BrakeEnv`: the same tick, the same
observation and reward), with Gymnasium's conventions:

- action_space: `Box(0, 1, (m,), float64)`, one α per brake, from `BrakeEnv.action_spec()`.
  An action outside the box (or not finite, or of the wrong shape) is **rejected** with a
  `ValueError` naming the values, as the dm_env does; nothing is clipped silently. Wrap with
  `gymnasium.wrappers.ClipAction` for an agent that may step outside.
- observation_space: a `Dict` of `Box`es, one per key of `BrakeEnv.observation_spec()` (same
  names, shapes and float64), bounded where the quantity is by definition (penetration ≥ 0,
  |n_d| ≤ 1, in_wall ∈ [0, 1], 0 ≤ time_s ≤ duration_s) and unbounded otherwise. Wrap with
  `gymnasium.wrappers.FlattenObservation` for one vector.
- reset(seed=s): the episode of `environments.load(task, seed=s)` (s seeds the sensor noise, the
  only randomness of a run), so the same seed gives the same trajectory bit for bit. reset()
  without a seed: the scenario file's own seed on the first episode (the runner's run), then a
  seed drawn from `self.np_random` for each later one (so episodes differ, reproducibly after a
  seeded reset).
- terminated is always False (a run has no terminal state); truncated is True on the step that
  reaches the scenario's `duration_s` (the dm_env's truncation); a step after that, or before any
  reset, raises. A diverging run raises `SimulationError`, as in the runner.
- info: `{"time_s": t}`, the time of the tick the next action applies to.
- render_mode: None, or "rgb_array": a top view (`RENDER_SIZE_PX` square, uint8 RGB) drawn with
  numpy, no OpenGL (works with `MUJOCO_GL=disabled`): the wall's inside grey, its surface dark,
  the device's links (each body to its parent) blue, the handle red.
"""

from __future__ import annotations

import pathlib
from typing import Any, Mapping

import numpy as np

try:
    import gymnasium
    from gymnasium import spaces
except ModuleNotFoundError as err:  # the optional extra is not installed
    raise ModuleNotFoundError(
        f"passive_haptic.environments.gym needs gymnasium ({err}): pip install 'passive_haptic[gym]'"
    ) from err

from passive_haptic import environments
from passive_haptic.environments import load as _load_dm

__all__ = ["BrakeGymEnv", "TASK_OF_ID", "gym_id", "register"]

NAMESPACE = "passive_haptic"
RENDER_SIZE_PX = 256
_FOLDER_PREFIXES = {"suite_five_bar/": "five_bar_", "suite_five_bar_pter/": "five_bar_pter_"}


def gym_id(task: str) -> str:
    """The Gymnasium id of a shipped task name, e.g. `suite_five_bar/channel` →
    `passive_haptic/five_bar_channel-v0` (a name may not hold a slash)."""
    name = task
    for folder, prefix in _FOLDER_PREFIXES.items():
        if task.startswith(folder):
            name = prefix + task[len(folder) :]
    if "/" in name:
        raise ValueError(f"no Gymnasium name for the task {task!r} (a folder this module does not map)")
    return f"{NAMESPACE}/{name}-v0"


def _task_of_id() -> dict[str, str]:
    ids: dict[str, str] = {}
    for task in environments.ALL_TASKS:
        env_id = gym_id(task)
        if env_id in ids:
            raise RuntimeError(f"tasks {ids[env_id]!r} and {task!r} map to one id {env_id!r}")
        ids[env_id] = task
    return ids


TASK_OF_ID: dict[str, str] = _task_of_id()


def _box(spec: Any, low: float = -np.inf, high: float = np.inf) -> spaces.Box:
    """A Box of a dm_env spec's shape and dtype; a `BoundedArray`'s bounds, else [low, high]."""
    lo = getattr(spec, "minimum", low)
    hi = getattr(spec, "maximum", high)
    shape = tuple(spec.shape)
    return spaces.Box(
        low=np.broadcast_to(np.asarray(lo, dtype=spec.dtype), shape).copy(),
        high=np.broadcast_to(np.asarray(hi, dtype=spec.dtype), shape).copy(),
        shape=shape,
        dtype=spec.dtype,
    )


class BrakeGymEnv(gymnasium.Env):
    """A suite task as a `gymnasium.Env` over the dm_env `BrakeEnv` (module docstring).

    Args:
      task: a shipped task name (`environments.ALL_TASKS`) or a scenario file, as
        `environments.load`.
      render_mode: None or "rgb_array".
      overrides: dotted scenario keys (`Scenario.with_overrides`), e.g. `{"duration_s": 0.1}`.
      ticks_per_step: control ticks per step, the action held over them (default 1 = 1 ms).
      **reward: the reward's constants (`BrakeEnv`).

    Raises:
      ScenarioError: no such task or file, or an invalid override.
      ValueError: an unknown render mode.
    """

    metadata: dict[str, Any] = {"render_modes": ["rgb_array"], "render_fps": None}

    def __init__(
        self,
        task: str | pathlib.Path,
        render_mode: str | None = None,
        overrides: Mapping[str, Any] | None = None,
        ticks_per_step: int = 1,
        **reward: Any,
    ):
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"render_mode: expected None or one of {self.metadata['render_modes']}, got {render_mode!r}"
            )
        self.render_mode = render_mode
        self.dm_env = _load_dm(task, overrides=overrides, ticks_per_step=ticks_per_step, **reward)
        self._scenario = self.dm_env.scenario  # the seed of reset(seed=...) goes on top of it
        steps_per_s = self._scenario.n_ticks / self._scenario.duration_s / self.dm_env.ticks_per_step
        self.metadata = {**self.metadata, "render_fps": steps_per_s}  # one frame per step
        self.action_space = _box(self.dm_env.action_spec())
        self.observation_space = spaces.Dict(
            {k: _box(s, *self._bounds(k)) for k, s in self.dm_env.observation_spec().items()}
        )
        self._episodes = 0
        self._running = False
        self._view: tuple[np.ndarray, float, float, float] | None = None

    def _bounds(self, key: str) -> tuple[float, float]:
        """The bounds a key has by definition (module docstring); ±∞ for the rest."""
        return {
            "penetration_m": (0.0, np.inf),
            "desired_force_normal": (-1.0, 1.0),
            "in_wall": (0.0, 1.0),
            "time_s": (0.0, float(self._scenario.duration_s)),
        }.get(key, (-np.inf, np.inf))

    # --- episode -----------------------------------------------------------------------------
    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        """Starts an episode: `seed` seeds the sensor noise (module docstring); `options` unused."""
        super().reset(seed=seed)
        if seed is not None:
            episode_seed = int(seed)
        elif self._episodes == 0:
            episode_seed = int(self._scenario.seed)
        else:
            episode_seed = int(self.np_random.integers(2**31))
        self.dm_env.scenario = self._scenario.with_overrides({"seed": episode_seed})
        timestep = self.dm_env.reset()
        self._episodes += 1
        self._running = True
        self._view = None
        return timestep.observation, self._info(timestep.observation)

    def step(self, action: Any) -> tuple[dict[str, np.ndarray], float, bool, bool, dict[str, Any]]:
        """One step of α held over `ticks_per_step` ticks; truncated at the scenario's end.

        Raises:
          ValueError: an action outside [0, 1]^m, not finite, or of the wrong shape.
          RuntimeError: a step before reset() or after the episode's last step.
        """
        if not self._running:
            raise RuntimeError("step() before reset() or after the episode ended: call reset() first")
        timestep = self.dm_env.step(action)  # validates α: finite, shape (m,), within [0, 1]
        truncated = bool(timestep.last())
        self._running = not truncated
        return (
            timestep.observation,
            float(timestep.reward),
            False,
            truncated,
            self._info(timestep.observation),
        )

    @staticmethod
    def _info(obs: dict[str, np.ndarray]) -> dict[str, Any]:
        return {"time_s": float(obs["time_s"])}

    def close(self) -> None:
        self.dm_env.close()
        self._running = False

    # --- rendering ---------------------------------------------------------------------------
    def render(self) -> np.ndarray | None:
        """The scene from above as an (H, W, 3) uint8 image ("rgb_array"), or None."""
        if self.render_mode is None:
            return None
        core = self.dm_env._core  # the episode's tick (BrakeEnv keeps it between steps)
        if core is None:
            raise RuntimeError("render() before reset(): there is no scene yet")
        m, d = core.model, core.data
        bodies = np.asarray(d.xpos[1:, :2], dtype=float)
        parents = np.asarray(d.xpos[np.asarray(m.body_parentid[1:])][:, :2], dtype=float)
        handle = np.asarray(d.site_xpos[m.site("handle").id][:2], dtype=float)
        if self._view is None:
            self._view = self._background(core.wall, np.vstack([bodies, handle]))
        image, x0, y0, px_per_m = self._view
        frame = image.copy()
        for a, b in zip(parents, bodies):
            _segment(frame, a, b, x0, y0, px_per_m, (40, 90, 200))
        _disc(frame, handle, 4, x0, y0, px_per_m, (220, 30, 30))
        return frame

    def _background(self, wall: Any, points: np.ndarray) -> tuple[np.ndarray, float, float, float]:
        """The static part (wall inside and surface) over a square around the device, and the
        window: lower-left corner (x0, y0) in m and the scale in px/m."""
        lo, hi = points.min(axis=0), points.max(axis=0)
        side_m = 1.4 * float(max(hi - lo)) + 0.02
        centre = 0.5 * (lo + hi)
        x0, y0 = centre - 0.5 * side_m
        n = RENDER_SIZE_PX
        px_per_m = n / side_m
        centres = (np.arange(n) + 0.5) / px_per_m
        gx, gy = np.meshgrid(x0 + centres, y0 + centres[::-1])  # row 0 is the top
        gap = np.asarray(wall.signed_gap(np.column_stack([gx.ravel(), gy.ravel()])), dtype=float)
        gap = gap.reshape(n, n)
        image = np.full((n, n, 3), 255, dtype=np.uint8)
        image[gap < 0.0] = (200, 200, 200)
        image[np.abs(gap) < 1.0 / px_per_m] = (60, 60, 60)
        return image, float(x0), float(y0), px_per_m


def _pixel(p: np.ndarray, x0: float, y0: float, px_per_m: float, n: int) -> tuple[int, int]:
    """(row, column) of a point in m; may fall outside the image."""
    return int(n - 1 - np.floor((p[1] - y0) * px_per_m)), int(np.floor((p[0] - x0) * px_per_m))


def _segment(frame, a, b, x0, y0, px_per_m, colour) -> None:
    n = frame.shape[0]
    steps = max(2, int(np.hypot(*(b - a)) * px_per_m * 2))
    for s in np.linspace(0.0, 1.0, steps):
        r, c = _pixel(a + s * (b - a), x0, y0, px_per_m, n)
        frame[max(r - 1, 0) : max(r + 2, 0), max(c - 1, 0) : max(c + 2, 0)] = colour


def _disc(frame, p, radius_px, x0, y0, px_per_m, colour) -> None:
    n = frame.shape[0]
    r, c = _pixel(p, x0, y0, px_per_m, n)
    rows, cols = np.ogrid[:n, :n]
    frame[(rows - r) ** 2 + (cols - c) ** 2 <= radius_px**2] = colour


def register() -> None:
    """Registers `passive_haptic/NAME-v0` for every shipped task (idempotent; run on import)."""
    for env_id, task in TASK_OF_ID.items():
        if env_id not in gymnasium.registry:
            gymnasium.register(id=env_id, entry_point=f"{__name__}:BrakeGymEnv", kwargs={"task": task})


register()

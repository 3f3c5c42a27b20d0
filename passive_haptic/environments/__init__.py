"""Suite tasks as `dm_env` (and, with the `gym` extra, Gymnasium) environments.

`load(task, seed=...)` gives a suite task as a `dm_env.Environment`, the way
`dm_control.suite.load` gives its tasks; `TASKS` are the arm suite's task names,
`FIVE_BAR_TASKS` the five-bars' copies (`suite_five_bar/…`, `suite_five_bar_pter/…`),
`ALL_TASKS` every shipped scenario `load` accepts by name, on every device.

    from passive_haptic import environments
    env = environments.load("disc_convex", seed=3)
    ts = env.reset()
    while not ts.last():
        ts = env.step(np.ones(env.action_spec().shape))   # α = 1: the `none` controller

The environments drive the same control tick as `run_scenario` (`passive_haptic.sim.core`).
"""

from __future__ import annotations

import pathlib
from typing import Any, Mapping

from passive_haptic import resources
from passive_haptic.errors import ScenarioError
from passive_haptic.sim import resolution as loader
from passive_haptic.environments.env import BrakeEnv
from passive_haptic.environments.policies import ControllerPolicy, control_state

__all__ = [
    "ALL_TASKS",
    "FIVE_BAR_TASKS",
    "TASKS",
    "BrakeEnv",
    "ControllerPolicy",
    "control_state",
    "load",
    "suite_tasks",
]

TASKS = tuple(sorted(p.stem for p in (resources.scenarios_dir() / "suite").glob("*.toml")))
FIVE_BAR_TASKS = tuple(
    sorted(
        f"{folder}/{p.stem}"
        for folder in ("suite_five_bar", "suite_five_bar_pter")
        for p in (resources.scenarios_dir() / folder).glob("*.toml")
    )
)
ALL_TASKS = tuple(sorted(resources.shipped_scenarios()))


def suite_tasks() -> tuple[str, ...]:
    """The bare names of the shipped suite's tasks (`scenarios/suite/*.toml`), sorted."""
    return tuple(sorted(p.stem for p in (resources.scenarios_dir() / "suite").glob("*.toml")))


def load(
    task: str | pathlib.Path,
    seed: int | None = None,
    overrides: Mapping[str, Any] | None = None,
    ticks_per_step: int = 1,
    **reward: Any,
) -> BrakeEnv:
    """A suite task (bare name, any shipped scenario's name, or a scenario file) as an env.

    Args:
      task: e.g. "disc_convex", or a path to a scenario TOML file.
      seed: the scenario's seed (sensor noise); default: the file's.
      overrides: dotted keys as `Scenario.with_overrides` (validated like a file).
      ticks_per_step: control ticks per step (the action is held over them).
      **reward: the reward's constants (`BrakeEnv`): penetration_scale_m, entry_cost,
        energy_scale_J, drag_cost.

    Raises:
      ScenarioError: no such task or file, or an invalid override.
    """
    scenario = loader.load(task)
    values = dict(overrides or {})
    if seed is not None:
        if isinstance(seed, bool) or int(seed) != seed:
            raise ScenarioError(f"seed: expected a whole number, got {seed!r}")
        values["seed"] = int(seed)
    if values:
        scenario = scenario.with_overrides(values)
    return BrakeEnv(scenario, ticks_per_step, **reward)

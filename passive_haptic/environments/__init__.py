"""Virtual environments: what the handle touches (walls) and who holds it (scripted operators).

`load(task, seed=...)` gives a suite task as a `dm_env.Environment` (like
`dm_control.suite.load`); `TASKS` are the suite's task names, `ALL_TASKS` every shipped scenario
`load` accepts by name (those on the coupled tendon arm: the environment drives that device).
"""

import tomllib as _tomllib

from passive_haptic import resources as _resources

TASKS = tuple(sorted(p.stem for p in (_resources.scenarios_dir() / "suite").glob("*.toml")))


def _on_the_arm(path) -> bool:
    with path.open("rb") as f:
        model = _tomllib.load(f).get("device", {}).get("model", "coupled_tendon_arm/")
    return str(model).startswith("coupled_tendon_arm/")


ALL_TASKS = tuple(sorted(name for name, path in _resources.shipped_scenarios().items() if _on_the_arm(path)))


def load(task, seed=None, overrides=None, ticks_per_step=1, **reward):
    """A suite task (bare name or scenario file) as a `dm_env.Environment`.

    See `passive_haptic.suite_env.load` (arguments) and `passive_haptic.suite_env.env`
    (action, observation, reward).
    """
    # Upward on purpose (tests/test_packaging.py ALLOWED_UPWARD): the env runs the control
    # tick, which lives above this layer.
    from passive_haptic.suite_env import load as _load

    return _load(task, seed=seed, overrides=overrides, ticks_per_step=ticks_per_step, **reward)

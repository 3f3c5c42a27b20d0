"""Virtual environments: what the handle touches (walls) and who holds it (scripted operators).

`load(task, seed=...)` gives a suite task as a `dm_env.Environment` (like
`dm_control.suite.load`); `TASKS` are the arm suite's task names, `FIVE_BAR_TASKS` the five-bars'
copies (`suite_five_bar/…`, `suite_five_bar_pter/…`), `ALL_TASKS` every shipped scenario `load`
accepts by name, on every device.
"""

from passive_haptic import resources as _resources

TASKS = tuple(sorted(p.stem for p in (_resources.scenarios_dir() / "suite").glob("*.toml")))
FIVE_BAR_TASKS = tuple(
    sorted(
        f"{folder}/{p.stem}"
        for folder in ("suite_five_bar", "suite_five_bar_pter")
        for p in (_resources.scenarios_dir() / folder).glob("*.toml")
    )
)
ALL_TASKS = tuple(sorted(_resources.shipped_scenarios()))


def load(task, seed=None, overrides=None, ticks_per_step=1, **reward):
    """A suite task (bare name or scenario file) as a `dm_env.Environment`.

    See `passive_haptic.suite_env.load` (arguments) and `passive_haptic.suite_env.env`
    (action, observation, reward).
    """
    # Upward on purpose (tests/test_import_layers.py ALLOWED_UPWARD): the env runs the control
    # tick, which lives above this layer.
    from passive_haptic.suite_env import load as _load

    return _load(task, seed=seed, overrides=overrides, ticks_per_step=ticks_per_step, **reward)

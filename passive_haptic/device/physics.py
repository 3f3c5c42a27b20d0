"""`passive_haptic.build_physics`: a scenario's device as the dm_control `Physics` a run uses
(exported by the top-level package; `device.model.build_physics` does the work)."""

from __future__ import annotations

import os
import pathlib
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from passive_haptic.device.model import Physics
    from passive_haptic.config import Scenario


def build_physics(scenario: "Scenario | str | os.PathLike") -> "Physics":
    """The dm_control `Physics` of a scenario's device, exactly as a run compiles it.

    The model is the scenario's MJCF scene with its [device] keys applied, compiled the way
    `run_scenario` compiles it: the same timestep (`device.timestep_s`), the same brake
    tendons (`brake1` … `brakeM`) with their friction rows (solref/solimp) as the run sets
    them, the same solver options. Each call returns a fresh copy with its own model and data,
    so it can be stepped, edited and inspected freely. A run then puts the handle at
    `operator.start_m` and sets the brake torques (`tendon_frictionloss`) every tick; this
    `Physics` is the compiled device before that, at the model's initial state.

    Args:
      scenario: a validated `Scenario`, or a scenario file's path or a shipped scenario's name
        (loaded with `load_scenario`).

    Returns:
      a `passive_haptic.device.model.Physics` (a `dm_control.mjcf.Physics`), with named access
      to every quantity of the model and data.

    Raises:
      ScenarioError: the scenario does not load or validate, or its device does not compile.

    Example:
      >>> import passive_haptic as ph
      >>> physics = ph.build_physics("plain_wall_50hz")
      >>> physics.named.data.qpos['j1'] = 0.3   # joint angles by name, rad
      >>> physics.forward()
      >>> handle_xy = physics.named.data.site_xpos['handle'][:2]
      >>> solref = physics.named.model.tendon_solref_fri['brake1']
      >>> physics.model.opt.timestep == ph.load_scenario("plain_wall_50hz").device.timestep_s
      True
    """
    if isinstance(scenario, (str, os.PathLike)):
        from passive_haptic.config import load

        scenario = load(pathlib.Path(scenario))
    from passive_haptic.device import model

    return model.build_physics(scenario)


__all__ = ["build_physics"]

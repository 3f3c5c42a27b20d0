"""passive_haptic: a MuJoCo testbed for brake-driven (passive) haptic devices.

import passive_haptic as ph
scenario = ph.load_scenario("scenarios/plain_wall_50hz.toml")
result = ph.run_scenario(scenario, controller="direct")
result.metrics["max_penetration_m"], result.recording["alpha"]
physics = ph.build_physics(scenario)   # the dm_control Physics as the run compiles it
"""

import os

os.environ.setdefault("MUJOCO_GL", "disabled")  # headless: no renderer is used

from passive_haptic.errors import ScenarioError, SimulationError  # noqa: E402
from passive_haptic.config import Scenario  # noqa: E402
from passive_haptic.sim.resolution import from_dict as scenario_from_dict, load as load_scenario  # noqa: E402
from passive_haptic.sim.runner import RunResult, run_scenario  # noqa: E402
from passive_haptic.sim.simulation import Simulation  # noqa: E402
from passive_haptic.control.controllers import Controller, ControlState, register  # noqa: E402
from passive_haptic.analysis.criteria import judge  # noqa: E402
from passive_haptic.device.physics import build_physics  # noqa: E402
from passive_haptic.version import __version__  # noqa: E402

__all__ = [
    "__version__",
    "Controller",
    "ControlState",
    "RunResult",
    "Scenario",
    "ScenarioError",
    "Simulation",
    "SimulationError",
    "build_physics",
    "load_scenario",
    "judge",
    "register",
    "run_scenario",
    "scenario_from_dict",
]

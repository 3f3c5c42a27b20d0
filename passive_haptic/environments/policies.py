"""Policies for `BrakeEnv` built from the observation alone: a built-in controller as an agent.

`control_state(obs, dt)` fills a `ControlState` (what a controller reads) from one observation;
`ControllerPolicy("direct", scenario)` calls that controller's `alpha()` on it every step and
returns α for every brake, which reproduces the runner's run with that controller bit for bit
(controllers whose `desired_force` is the default; see `passive_haptic.environments.env`).
"""

from __future__ import annotations

import numpy as np

from passive_haptic.control.controllers import Controller, ControlState
from passive_haptic.errors import ScenarioError
from passive_haptic.config import Scenario
from passive_haptic.sim import setup


def control_state(
    obs: dict, dt_s: float, stick_threshold_rad_per_s: float, state: ControlState | None = None, coupling=None
) -> ControlState:
    """The controller's view of the tick an observation describes (m brakes from the
    observation's shaft rates; `coupling` C, if given, is copied into the state)."""
    n_brakes = len(obs["shaft_rates_rad_per_s"])
    s = state if state is not None else ControlState(dt_s, n_brakes)
    if coupling is not None:
        s.coupling[:] = coupling
    s.t_s = float(obs["time_s"])
    s.fd_x, s.fd_y = (float(v) for v in obs["desired_force_N"])
    s.in_wall = bool(obs["in_wall"] > 0.5)
    s.nd_x, s.nd_y = (float(v) for v in obs["desired_force_normal"])
    s.v_x, s.v_y = (float(v) for v in obs["handle_vel_m_per_s"])
    s.fh_x, s.fh_y = (float(v) for v in obs["ft_force_N"])
    s.shaft_rate_rad_per_s[:] = obs["shaft_rates_rad_per_s"]
    s.stick_threshold_rad_per_s = stick_threshold_rad_per_s
    s.G[:] = obs["force_map"]
    s.gap_m = float(obs["gap_m"])
    s.x_meas_m, s.y_meas_m = (float(v) for v in obs["handle_pos_m"])
    s.fc_x, s.fc_y = (float(v) for v in obs["control_force_N"])
    s.region = int(obs["region"])
    return s


class ControllerPolicy:
    """A controller as a policy: α_i = controller.alpha(state from obs) for every brake.

    Args:
      controller: a registered controller name, or a `Controller` instance.
      scenario: the env's scenario (its [controller] table parametrizes the controller).

    Raises:
      ScenarioError: an unknown controller, or one that reshapes Fd (`desired_force`), which
        an α policy cannot reproduce.
    """

    def __init__(self, controller: str | Controller, scenario: Scenario):
        if isinstance(controller, str):
            controller = setup.make_controller(scenario, controller)
        # A controller may declare that this instance never reshapes Fd (indirect_robust with
        # select_brake = false); its desired_force is then called for its state only.
        if getattr(controller, "privileged", False):
            raise ScenarioError(
                f"controller '{controller.name}' is a privileged reference that plans its brake "
                "commands on the run's own tick (sim/oracle.py), not an α policy"
            )
        own = type(controller).desired_force is not Controller.desired_force
        if getattr(controller, "reshapes_desired_force", own):
            raise ScenarioError(
                f"controller '{controller.name}' reshapes the desired force "
                "before the passive constraint; an α policy cannot reproduce it"
            )
        self.controller = controller
        self.dt_s = scenario.control_period_s
        self.threshold = scenario.device.stick_threshold_rad_per_s
        self._state: ControlState | None = None

    def reset(self) -> None:
        self.controller.reset()

    def __call__(self, obs: dict) -> np.ndarray:
        n_brakes = len(obs["shaft_rates_rad_per_s"])
        if self._state is None or self._state.n_brakes != n_brakes:
            self._state = ControlState(self.dt_s, n_brakes)
        s = control_state(obs, self.dt_s, self.threshold, self._state)
        self.controller.desired_force(s)  # the runner's order (Fd itself here: checked above)
        a = float(self.controller.alpha(s))
        return np.full(n_brakes, a)

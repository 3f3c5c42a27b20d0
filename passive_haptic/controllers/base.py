"""The controller interface and the α rate limiter shared by the proposed controllers.

A controller runs once per control tick, in two places of the pipeline (SPEC §5):

    Fd (held VE force) → desired_force() → passive constraint, region II scaling → Fc
                       → alpha() → Fc' = α Fc → brake torque magnitudes |Gᵀ Fc'|, clipped.

It reads a `ControlState` that the runner updates in place every tick (no allocation), and
returns plain floats. A fifth controller subclasses `Controller`, sets `name`, overrides one or
both hooks, and is registered (see `passive_haptic.controllers.registry`).
"""

from __future__ import annotations

from types import SimpleNamespace


class ControlState:
    """What a controller may read at control tick k (all SI, measured unless noted).

    Attributes:
      t_s: time of the tick.
      dt_s: control period Δt.
      fd_x, fd_y: desired force Fd from the virtual environment (zero-order hold).
      nd_x, nd_y: unit vector n_d of Fd (the wall normal n while Fd = 0).
      v_x, v_y: estimated handle velocity G θ̇B.
      fh_x, fh_y: hand force from the F/T sensor (noisy).
      fc_x, fc_y: Fc, after the passive constraint and region II scaling (set before alpha()).
      region: region code of Fc (`passive_haptic.fme.REGION_*`).
      w1, w2: estimated brake shaft rates, rad/s.
      in_wall: the held VE sample was inside the wall (Fd ≠ 0).
      x_meas_m, y_meas_m: this tick's handle position from the quantized encoders.
      depth_meas_m: this tick's penetration −n·(x_meas − p0) from the quantized encoders
        (signed: negative outside the wall), updated every control tick, not held.
    """

    __slots__ = ("t_s", "dt_s", "fd_x", "fd_y", "nd_x", "nd_y", "v_x", "v_y", "fh_x", "fh_y",
                 "fc_x", "fc_y", "region", "w1", "w2", "in_wall", "x_meas_m", "y_meas_m",
                 "depth_meas_m")

    def __init__(self, dt_s: float):
        self.dt_s = dt_s
        self.t_s = 0.0
        self.fd_x = self.fd_y = self.v_x = self.v_y = self.fh_x = self.fh_y = 0.0
        self.fc_x = self.fc_y = self.w1 = self.w2 = 0.0
        self.x_meas_m = self.y_meas_m = self.depth_meas_m = 0.0
        self.nd_x, self.nd_y = 0.0, -1.0
        self.region = 0
        self.in_wall = False


class Controller:
    """Base class: passive constraint and force approximation only (α = 1).

    Args:
      params: the scenario's [controller] section (attribute access).
      dt_s: control period.
      brake_response_s: the brake's response time (for the rate limit read per response).

    Class attributes:
      name: the name scenario files use.
      PARAMETERS: extra `passive_haptic.schema.Key`s this controller accepts in [controller].
    """

    name = "base"
    PARAMETERS: tuple = ()

    def __init__(self, params: SimpleNamespace, dt_s: float, brake_response_s: float):
        self.params = params
        self.dt_s = dt_s
        self.brake_response_s = brake_response_s
        self.reset()

    def reset(self) -> None:
        """Clears internal state before a run."""

    def desired_force(self, s: ControlState) -> tuple[float, float]:
        """The force to display, before the passive constraint. Default: Fd itself."""
        return s.fd_x, s.fd_y

    def alpha(self, s: ControlState) -> float:
        """The scale factor α applied to Fc. Default: 1."""
        return 1.0


class AlphaLimiter:
    """|α(k) − α(k−1)| ≤ limit, in the reading the scenario chooses (SPEC §5 open questions).

    alpha_rate_limit is per control tick (`control_tick`) or per brake response time
    (`brake_response`, i.e. limit · Δt / t_response per tick); `symmetric` limits both
    directions, `increase_only` lets α fall at once. `alpha_reset = immediate` makes the
    "else 1" branches jump to 1 instead of rising through the limit.
    """

    def __init__(self, params: SimpleNamespace, dt_s: float, brake_response_s: float):
        step = params.alpha_rate_limit
        if params.alpha_rate_limit_period == "brake_response":
            step *= dt_s / brake_response_s
        self.step = step
        self.symmetric = params.alpha_rate_limit_mode == "symmetric"
        self.immediate_reset = params.alpha_reset == "immediate"
        self.value = 1.0

    def __call__(self, target: float, reset: bool = False) -> float:
        previous = self.value
        if reset and self.immediate_reset:
            self.value = target
        elif target > previous + self.step:
            self.value = previous + self.step
        elif self.symmetric and target < previous - self.step:
            self.value = previous - self.step
        else:
            self.value = target
        return self.value

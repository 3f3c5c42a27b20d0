"""The controller interface and the α rate limiter shared by the proposed controllers.

A controller runs once per control tick, in two places of the pipeline (SPEC §5):

    Fd (held VE force) → desired_force() → passive constraint, region II scaling → Fc
                       → alpha() → Fc' = α Fc → brake torque magnitudes |Gᵀ Fc'|, clipped.

It reads a `ControlState` that the runner updates in place every tick (no allocation), and
returns plain floats. A fifth controller subclasses `Controller`, sets `name`, overrides one or
both hooks, and is registered (see `passive_haptic.control.controllers.registry`).
"""

from __future__ import annotations

import dataclasses
import math
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from passive_haptic.config import Scenario


@dataclasses.dataclass(frozen=True)
class DeviceFacts:
    """What a deployed controller knows of its own device and virtual environment by design (the
    datasheet and the VE's settings, not measurements), bound by the runner before a run
    (`Controller.bind`, from the scenario: `DeviceFacts.of`). The defaults are the scenario
    schema's defaults (a controller built by hand, outside a run, sees those).

    Attributes:
      brake_max_torque_N_m: each brake's torque limit.
      brake_time_constant_s: the brake lag's time constant (its response time as the scenario
        reads it, `device.brake_response_reading`).
      encoder_quantum_rad: one encoder count on a brake shaft.
      ft_noise_N: the F/T sensor's noise (standard deviation per axis).
      wall_stiffness_N_per_m: the virtual environment's stiffness k.
      wall_update_period_s: the virtual environment's update period (its zero-order hold).
    """

    brake_max_torque_N_m: float = 1.0
    brake_time_constant_s: float = 0.02 / math.log(9.0)
    encoder_quantum_rad: float = 2.0 * math.pi / 40000
    ft_noise_N: float = 0.05
    wall_stiffness_N_per_m: float = 1.0e7
    wall_update_period_s: float = 0.02

    @classmethod
    def of(cls, scenario: Scenario) -> "DeviceFacts":
        """The facts of a scenario's device and wall."""
        from passive_haptic.device import brakes, sensors

        dev, wall = scenario.device, scenario.wall
        return cls(
            brake_max_torque_N_m=dev.brake_max_torque_N_m,
            brake_time_constant_s=brakes.time_constant_s(
                dev.brake_response_time_s, dev.brake_response_reading
            ),
            encoder_quantum_rad=sensors.quantum_rad(dev.encoder_counts_per_rev),
            ft_noise_N=dev.ft_noise_N,
            wall_stiffness_N_per_m=wall.stiffness_N_per_m,
            wall_update_period_s=1.0 / wall.update_rate_hz,
        )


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
      region: region code of Fc (`passive_haptic.control.force_approximation.REGION_*`).
      n_brakes: m, the device's number of brakes.
      shaft_rate_rad_per_s: (m,) numpy array, estimated brake shaft rates θ̇B, rad/s.
      G: (2, m) numpy array, G = J C⁺ at the measured joint angles (v = G θ̇B; for m = 2,
        C⁺ = C⁻¹ and τB = Gᵀ F). C⁺ = (CᵀC)⁻¹Cᵀ; exact for shaft rates in range(C), which
        is every rate the device can have.
      coupling: (m, 2) numpy array, C (θB = C q), constant over a run (set once by the runner).
      in_wall: the held VE sample was inside the wall (Fd ≠ 0).
      gap_m: signed distance of the measured handle position outside the wall surface,
        n·(x_meas − p0), at the control rate (< 0 inside; the VE itself samples it at its own
        rate). Peers that act in a band near the surface read it.
      stick_threshold_rad_per_s: the device's stick threshold (the passive constraint's).
      x_meas_m, y_meas_m: this tick's handle position from the quantized encoders.
      brake_enabled: (m,) numpy bool array, the brakes the passive FME may use this tick
        (`desired_force` may write it). All True when a run starts; the runner never writes it
        again: the setting is *kept* from tick to tick until the controller changes it (a
        controller that disables brakes re-enables them itself). The m-brake runner
        (`sim/core.py`, every device) honours it: the FME runs over the enabled subset only (a disabled
        brake has no allowed sign, its torque and command are exactly 0, and the stuck
        brakes' share of the hand torque is taken over the enabled ones), so with exactly two
        enabled brakes i, j it is the 2-brake FME of G_ij = J [c_i; c_j]⁻¹. Every device runs
        the same tick, so the arm honours it too (before the third round's one tick, the arm's
        own loop ignored it).

    The arrays are filled every tick, for every controller (`reads_device_arrays` is kept for
    plugins that declared it; the tick no longer reads it).
    """

    __slots__ = (
        "t_s",
        "dt_s",
        "fd_x",
        "fd_y",
        "nd_x",
        "nd_y",
        "v_x",
        "v_y",
        "fh_x",
        "fh_y",
        "fc_x",
        "fc_y",
        "region",
        "n_brakes",
        "shaft_rate_rad_per_s",
        "in_wall",
        "G",
        "coupling",
        "gap_m",
        "stick_threshold_rad_per_s",
        "x_meas_m",
        "y_meas_m",
        "brake_enabled",
    )

    def __init__(self, dt_s: float, n_brakes: int = 2):
        self.dt_s = dt_s
        self.t_s = 0.0
        self.fd_x = self.fd_y = self.v_x = self.v_y = self.fh_x = self.fh_y = 0.0
        self.fc_x = self.fc_y = 0.0
        self.n_brakes = n_brakes
        self.shaft_rate_rad_per_s = np.zeros(n_brakes)
        self.G = np.zeros((2, n_brakes))
        self.G[0, 0] = self.G[1, min(1, n_brakes - 1)] = 1.0
        self.coupling = np.zeros((n_brakes, 2))
        self.coupling[0, 0] = self.coupling[min(1, n_brakes - 1), 1] = 1.0
        self.x_meas_m = self.y_meas_m = 0.0
        self.brake_enabled = np.ones(n_brakes, dtype=bool)
        self.nd_x, self.nd_y = 0.0, -1.0
        self.region = 0
        self.in_wall = False
        self.gap_m = math.inf
        self.stick_threshold_rad_per_s = 0.05


def most_loaded_brake_torque(state: "ControlState") -> float:
    """max_i |(Gᵀ Fc)_i|: the torque the most loaded brake needs to display Fc (per unit α)."""
    g0, g1 = state.G.tolist()  # floats: the arithmetic of G's own float64s
    fx, fy = state.fc_x, state.fc_y
    worst = 0.0
    for a, b in zip(g0, g1):
        tq = abs(a * fx + b * fy)
        if tq > worst:
            worst = tq
    return worst


class Controller:
    """Base class: passive constraint and force approximation only (α = 1).

    Args:
      params: the scenario's [controller] section (a frozen dataclass; anything with the keys
        as attributes, e.g. a SimpleNamespace, will do).
      dt_s: control period.
      brake_response_s: the brake's response time (for the rate limit read per response).
      device: what the controller knows of its device and VE (`DeviceFacts`; default: the
        schema's defaults), as `self.device`.

    Class attributes:
      name: the name scenario files use.
      PARAMETERS: extra `passive_haptic.config.schema.Key`s this controller accepts in [controller].
      reads_device_arrays: the controller reads `ControlState.shaft_rate_rad_per_s` or `G`
        (the runner fills them only then).
      supported_brakes: the numbers of brakes m the controller handles (None: any); the
        runner refuses other devices at setup with a ScenarioError.
    """

    name = "base"
    PARAMETERS: tuple = ()
    reads_device_arrays = False
    supported_brakes: tuple[int, ...] | None = None

    def __init__(self, params: Any, dt_s: float, brake_response_s: float, device: DeviceFacts | None = None):
        self.params = params
        self.dt_s = dt_s
        self.brake_response_s = brake_response_s
        self.device = device if device is not None else DeviceFacts()
        self.reset()

    def bind(self, device: DeviceFacts) -> None:
        """Tells a controller built without them its device and virtual environment
        (`DeviceFacts`), then resets it. (The runners' `make_controller` passes them to the
        constructor instead, so `reset` runs once.)"""
        self.device = device
        self.reset()

    def reset(self) -> None:
        """Clears internal state before a run."""

    def desired_force(self, s: ControlState) -> tuple[float, float]:
        """The force to display, before the passive constraint. Default: Fd itself."""
        return s.fd_x, s.fd_y

    def alpha(self, s: ControlState) -> float:
        """The scale factor α applied to Fc. Default: 1."""
        return 1.0


ALPHA_FLOOR = 1e-7
"""Smallest α under `alpha_rate_limit_mode = relative`: a multiplicative limit cannot leave 0,
so targets below the floor are raised to it. Against the largest desired force the shipped
walls produce (k δ ≈ 1e7 N/m × 5 mm = 5e4 N) it leaves at most 5 mN, a tenth of the default
F/T noise, and it is three decades below the α the direct law uses in contact (≈ 1e-4)."""


class AlphaLimiter:
    """Limits the change of α per step, in the reading the scenario chooses (SPEC §5).

    `alpha_rate_limit` L is per control tick (`control_tick`) or per brake response time
    (`brake_response`, i.e. scaled by Δt / t_response per tick). `alpha_rate_limit_mode`:

      * `symmetric`:     |α(k) − α(k−1)| ≤ L (the paper's §5.2, read absolutely);
      * `increase_only`: α(k) − α(k−1) ≤ L, decreases act at once;
      * `relative`:      |ln α(k) − ln α(k−1)| ≤ ln(1 + L), i.e.
                         α(k−1) / (1 + L) ≤ α(k) ≤ α(k−1) (1 + L),
        so the limit means the same at α = 1e-4 as at α = 1 (L = 0.01: at most 1 % per tick).
        Targets are first raised to `ALPHA_FLOOR` (a ratio bound never reaches 0). With the
        brake-response period, ln(1 + L) is scaled by Δt / t_response.

    `alpha_reset = immediate` makes the "else 1" branches jump to 1 instead of going through
    the limit.
    """

    def __init__(self, params: Any, dt_s: float, brake_response_s: float):
        scale = 1.0
        if params.alpha_rate_limit_period == "brake_response":
            scale = dt_s / brake_response_s
        self.step = params.alpha_rate_limit * scale
        mode = params.alpha_rate_limit_mode
        self.relative = mode == "relative"
        self.symmetric = mode == "symmetric"
        # Largest |Δ ln α| per tick, and the matching ratio bound.
        self.log_step = math.log1p(params.alpha_rate_limit) * scale
        self.ratio = math.exp(self.log_step)
        self.immediate_reset = params.alpha_reset == "immediate"
        self.value = 1.0

    def __call__(self, target: float, reset: bool = False) -> float:
        previous = self.value
        if reset and self.immediate_reset:
            self.value = target
        elif self.relative:
            if target < ALPHA_FLOOR:
                target = ALPHA_FLOOR
            high, low = previous * self.ratio, previous / self.ratio
            self.value = high if target > high else low if target < low else target
        elif target > previous + self.step:
            self.value = previous + self.step
        elif self.symmetric and target < previous - self.step:
            self.value = previous - self.step
        else:
            self.value = target
        return self.value

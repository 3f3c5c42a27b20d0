"""What a run needs before its first tick, shared by the tick (`sim/core.py`) and the plain
reference loop (`sim/reference.py`), so the two differ only in the arithmetic of a tick (which
`tests/test_fastpath.py` compares bit for bit).

Order matters and is fixed here: the controller is made, the device compiled, the noise drawn
(F/T first, then velocity, from one generator seeded with the scenario's seed), and the device put
at the operator's start at rest with the brakes released.
"""

from __future__ import annotations

import inspect

import numpy as np

from passive_haptic.control.controllers import Controller, registry
from passive_haptic.control.controllers.base import DeviceFacts
from passive_haptic.device import arm_2r
from passive_haptic.device import brakes, sensors, velocity
from passive_haptic.device.model import DeviceGeometry
from passive_haptic.errors import ScenarioError
from passive_haptic.config import Scenario


def with_controller(scenario: Scenario, controller: str | None) -> Scenario:
    """`scenario` with `[controller] kind` set to `controller` (None: unchanged).

    A `path/to/file.py:ClassName` or `module:ClassName` reference is resolved here, before the
    override is validated (`registry.resolve`; scenario validation itself never imports code).

    Raises:
      ScenarioError: an unknown controller, or a reference that does not resolve (the message
        names the file or module and what went wrong).
    """
    if controller is None or controller == scenario.controller.kind:
        return scenario
    if registry.is_reference(controller):
        registry.resolve(controller)
    return scenario.with_overrides({"controller.kind": controller})


def make_controller(scenario: Scenario, kind: str | None = None) -> Controller:
    """The controller named by `kind` (default: the scenario's), built from its [controller];
    `kind` may be a `file.py:ClassName` or `module:ClassName` reference (resolved here)."""
    kind = kind or scenario.controller.kind
    try:
        cls = registry.resolve(kind)
    except KeyError:
        raise ScenarioError(
            f"unknown controller '{kind}' (known: {', '.join(registry.names())}){registry.UNKNOWN_HINT}"
        ) from None
    response = scenario.device.brake_response_time_s
    facts = DeviceFacts.of(scenario)
    if "device" in inspect.signature(cls.__init__).parameters:
        return cls(scenario.controller, scenario.control_period_s, response, device=facts)
    ctrl = cls(scenario.controller, scenario.control_period_s, response)  # an older signature
    ctrl.bind(facts)
    return ctrl


def check_brake_count(ctrl: Controller, n_brakes: int, source: str) -> None:
    """Refuses a controller on a device with a number of brakes it does not handle.

    Raises:
      ScenarioError: naming the controller and the device's brake count.
    """
    supported = type(ctrl).supported_brakes
    if supported is not None and n_brakes not in supported:
        counts = " or ".join(str(n) for n in supported)
        raise ScenarioError(
            f"{source}: controller '{type(ctrl).name}' supports only "
            f"{counts}-brake devices; this device has {n_brakes} brakes"
        )


def initial_joint_angles(scenario: Scenario, geometry: DeviceGeometry) -> np.ndarray:
    """Joint angles putting the handle at operator.start_m, elbow θ2 < 0."""
    return arm_2r.inverse(
        scenario.operator.start_m, geometry.base_m, geometry.link1_m, geometry.link2_m, elbow_sign=-1.0
    )


def sensor_noise(scenario: Scenario, n_brakes: int) -> tuple:
    """(F/T noise (n_ticks, 2) N, shaft-rate noise (n_ticks, m) rad/s), each None when its level
    is 0: drawn before the loop from the scenario's seed, F/T first (every loop draws them so)."""
    dev, n_ticks = scenario.device, scenario.n_ticks
    rng = np.random.default_rng(scenario.seed)
    ft = rng.normal(0.0, dev.ft_noise_N, size=(n_ticks, 2)) if dev.ft_noise_N > 0 else None
    vel = (
        rng.normal(0.0, dev.velocity_noise_rad_per_s, size=(n_ticks, n_brakes))
        if dev.velocity_noise_rad_per_s > 0
        else None
    )
    return ft, vel


def lag_gain(scenario: Scenario, timestep_s: float) -> float:
    """The brake lag's per-physics-step gain for the scenario's brake response reading."""
    dev = scenario.device
    return brakes.lag_gain(
        timestep_s, brakes.time_constant_s(dev.brake_response_time_s, dev.brake_response_reading)
    )


def rate_estimators(scenario: Scenario, n_brakes: int = 2) -> tuple | None:
    """`n_brakes` fresh shaft-rate estimators for `device.velocity_estimator`, or None for the
    default (inline) filtered difference."""
    dev = scenario.device
    if dev.velocity_estimator == "filtered_difference":
        return None
    quantum = sensors.quantum_rad(dev.encoder_counts_per_rev)
    return tuple(
        velocity.make(
            dev.velocity_estimator,
            scenario.control_period_s,
            band=dev.velocity_foaw_band_counts * quantum,
            max_window=dev.velocity_foaw_max_window,
            accel_bound=dev.velocity_levant_accel_bound_rad_per_s2,
        )
        for _ in range(n_brakes)
    )

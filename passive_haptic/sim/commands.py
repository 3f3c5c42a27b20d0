"""Brake commands given to the tick from outside the controller (`Core.end_tick(commands=...)`):
a privileged planner's (`oracle`, `sim/oracle.py`), or a test's."""

from __future__ import annotations

import math
from operator import mul


def given_commands(
    commands: list[float], shaft_rates: list[float], rx: list[float], ry: list[float], tau_max: float
) -> tuple[list[float], float, float, float]:
    """The tick's commands, command force and recorded α for given brake commands.

    Each command is clipped to [0, τ_max]. Brake i's torque opposes its estimated shaft rate,
    s_i = −sign(θ̇B_i) (0 on a shaft at rest), so the recorded command force is
    Σ_i s_i cmd_i R_i+ (the reference forces R_i+ = J⁻ᵀ c_iᵀ of the tick) and the recorded α is
    the mean command share Σ_i cmd_i / (m τ_max).

    Args:
      commands: one torque magnitude per brake, N·m.
      shaft_rates: the tick's estimated shaft rates θ̇B, rad/s.
      rx, ry: the tick's reference forces R_i+, N per N·m.
      tau_max: the brakes' torque limit, N·m.

    Returns:
      (cmd, command force x, y, α).

    Raises:
      ValueError: a number of commands other than the device's brakes, or a non-finite one
        (a NaN would silently release the brake).
    """
    m = len(shaft_rates)
    if len(commands) != m:
        raise ValueError(f"{len(commands)} brake commands for a device with {m} brakes")
    if not all(math.isfinite(v) for v in commands):
        raise ValueError(f"non-finite brake command in {commands}")
    cmd = [tau_max if v > tau_max else v if v > 0.0 else 0.0 for v in commands]
    signed = [-math.copysign(v, w) if w != 0.0 else 0.0 for v, w in zip(cmd, shaft_rates)]
    return cmd, sum(map(mul, signed, rx)), sum(map(mul, signed, ry)), sum(cmd) / (m * tau_max)

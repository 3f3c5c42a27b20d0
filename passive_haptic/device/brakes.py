r"""The brake: a controllable dry friction on its shaft (SPEC §2).

The torque magnitude τ follows the command u through a first-order lag and saturates:

    τ̇ = (min(u, τ_max) − τ) / T,   discretized exactly per physics step h:
    τ ← τ + (u − τ)(1 − e^(−h/T)).

The paper's "response time of the brake is about 20 ms" is not a time constant; the scenario's
`brake_response_reading` says how to read it:

    rise_10_90      T = t / ln 9   (10–90 % rise time; 20 ms → 9.1 ms)
    settling_2pct   T = t / ln 50  (2 % settling time; 20 ms → 5.1 ms)
    time_constant   T = t          (20 ms → 20 ms)

The simulator writes τ into the brake tendon's `frictionloss` before every physics step, so the
brake can only dissipate and stick/slip come from MuJoCo's friction constraint: no code decides
the sign of the brake torque.
"""

from __future__ import annotations

import math

READINGS = {"rise_10_90": math.log(9.0), "settling_2pct": math.log(50.0), "time_constant": 1.0}


def time_constant_s(response_time_s: float, reading: str) -> float:
    """The lag's time constant T for a response time read as `reading`."""
    return response_time_s / READINGS[reading]


def lag_gain(timestep_s: float, time_constant: float) -> float:
    """The exact per-step gain 1 − e^(−h/T) of the first-order lag."""
    return 1.0 - math.exp(-timestep_s / time_constant)

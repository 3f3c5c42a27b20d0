r"""Sensors (SPEC §3): quantized brake encoders, a filtered velocity estimate, a noisy F/T sensor.

Encoders measure brake shaft angles, quantized to `encoder_counts_per_rev`. Joint angles come
from C⁻¹. Shaft rates are the backward difference of the quantized angles through a first-order
low-pass, ω ← ω + β (Δθ/Δt − ω) with β = 1 − e^(−2π f_c Δt), plus optional Gaussian noise. The
F/T sensor reads the hand's force on the handle plus Gaussian noise per axis. All noise comes
from one `numpy.random.Generator` seeded by the scenario's `seed`, drawn in fixed order.
"""

from __future__ import annotations

import math


def quantum_rad(counts_per_rev: int) -> float:
    """One encoder count, rad."""
    return 2.0 * math.pi / counts_per_rev


def filter_gain(cutoff_hz: float, dt_s: float) -> float:
    """β of the discrete first-order low-pass."""
    return 1.0 - math.exp(-2.0 * math.pi * cutoff_hz * dt_s)

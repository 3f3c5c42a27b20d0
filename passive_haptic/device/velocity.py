r"""Rate estimators for quantized, sampled signals (encoder angles, the encoder penetration).

Each is a small class with a scalar per-tick API, `update(measured) -> rate`, sampled every
`dt_s`. The first call only stores the sample and returns 0.

* `FilteredDifference`: the runner's default (SPEC §3), the backward difference through a
  first-order low-pass, ω(k) = ω(k−1) + β ((y(k) − y(k−1))/Δt − ω(k−1)), β = 1 − e^(−2π f_c Δt).
  Same arithmetic as the runner's inline filter.
* `FOAW`: first-order adaptive windowing (Janabi-Sharifi, Hayward and Chen, IEEE TCST 8(6),
  2000, the "end-fit" variant). For the longest window n ≤ n_max such that the straight line
  through y(k−n) and y(k) passes within ±d of every sample between, the slope
  (y(k) − y(k−n)) / (n Δt) is the rate. d is the noise band (the quantum for a clean encoder:
  a quantized ramp never leaves ±quantum of the true line). Slow motion gets a long window
  (averaging the quantization away), fast motion a short one (little lag).
* `Levant`: Levant's first-order robust exact differentiator (Automatica 34(3), 1998),
  z0' = z1 − λ √|z0 − y| sign(z0 − y),  z1' = −μ sign(z0 − y), with λ = 1.5 √L, μ = 1.1 L for a
  bound L on |ÿ|, integrated by explicit Euler at Δt (the sampled form of Levant 1998, §4).
  Its error at the sampling rate scales as L Δt² for z0 and √(L ε) for z1 under a noise ε.
"""

from __future__ import annotations

import math
from collections import deque

ESTIMATORS = ("filtered_difference", "foaw", "levant")


class FilteredDifference:
    """Backward difference through a first-order low-pass (cut-off `cutoff_hz`)."""

    def __init__(self, dt_s: float, cutoff_hz: float):
        self.dt_s = dt_s
        self.beta = 1.0 - math.exp(-2.0 * math.pi * cutoff_hz * dt_s)
        self.rate = 0.0
        self.previous: float | None = None

    def update(self, measured: float) -> float:
        if self.previous is not None:
            self.rate += self.beta * ((measured - self.previous) / self.dt_s - self.rate)
        self.previous = measured
        return self.rate


class FOAW:
    """First-order adaptive windowing (end-fit): the longest line that fits within ±band.

    Args:
      dt_s: sampling period.
      band: the noise band d (for a noise-free encoder, one quantum).
      max_window: the longest window n_max, in samples.
    """

    def __init__(self, dt_s: float, band: float, max_window: int = 16):
        if band <= 0.0 or max_window < 1:
            raise ValueError("FOAW needs band > 0 and max_window ≥ 1")
        self.dt_s = dt_s
        self.band = band
        self.max_window = max_window
        self.samples: deque[float] = deque(maxlen=max_window + 1)
        self.window = 0  # the window used by the last update (samples), for inspection

    def update(self, measured: float) -> float:
        y = self.samples
        y.append(measured)
        last = len(y) - 1
        best = 0
        for n in range(1, last + 1):
            start = y[last - n]
            slope = (measured - start) / n
            fits = True
            for j in range(1, n):
                if abs(start + slope * j - y[last - n + j]) > self.band:
                    fits = False
                    break
            if not fits:
                break
            best = n
        self.window = best
        if best == 0:
            return 0.0
        return (measured - y[last - best]) / (best * self.dt_s)


class Levant:
    """Levant's first-order robust exact differentiator, explicit Euler at `dt_s`.

    Args:
      dt_s: sampling period.
      accel_bound: L, a bound on the signal's second derivative (units of y per s²).
    """

    def __init__(self, dt_s: float, accel_bound: float):
        if accel_bound <= 0.0:
            raise ValueError("Levant needs accel_bound > 0")
        self.dt_s = dt_s
        self.lam = 1.5 * math.sqrt(accel_bound)
        self.mu = 1.1 * accel_bound
        self.z0: float | None = None
        self.z1 = 0.0

    def update(self, measured: float) -> float:
        if self.z0 is None:
            self.z0 = measured
            return 0.0
        err = self.z0 - measured
        sign = 1.0 if err > 0.0 else -1.0 if err < 0.0 else 0.0
        dz0 = self.z1 - self.lam * math.sqrt(abs(err)) * sign
        self.z1 += -self.mu * sign * self.dt_s
        self.z0 += dz0 * self.dt_s
        return self.z1


def make(
    kind: str,
    dt_s: float,
    *,
    cutoff_hz: float = 50.0,
    band: float = 1e-4,
    max_window: int = 16,
    accel_bound: float = 1e3,
):
    """An estimator by name (`ESTIMATORS`)."""
    if kind == "filtered_difference":
        return FilteredDifference(dt_s, cutoff_hz)
    if kind == "foaw":
        return FOAW(dt_s, band, max_window)
    if kind == "levant":
        return Levant(dt_s, accel_bound)
    raise ValueError(f"unknown velocity estimator '{kind}' (known: {', '.join(ESTIMATORS)})")

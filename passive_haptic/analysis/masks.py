r"""The per-tick masks every number and figure shares: stuck, contact, settled, steady contact.

One definition each, used by `metrics` (stick_fraction, steady_penetration_m), `mechanisms`,
the trace's `device/brake{i}/stuck` series, the compare figure's stuck shading and the
reproduction's measurements:

  stuck           brake i holds: |θ̇B_i| ≤ the stick threshold while its (lagged, recorded)
                  torque exceeds STUCK_TORQUE_N_M. Both bounds are inclusive/exclusive as
                  written: |θ̇B| = threshold is stuck, τ = STUCK_TORQUE_N_M is not.
  contact         the true penetration δ > 0 (δ = 0 on the surface is not contact).
  settled         later than SETTLE_S after the first contact tick (all False without contact):
                  t > t_first + SETTLE_S.
  steady contact  contact and settled.

All take arrays (a recording's columns) and return bool arrays of the same leading length;
`*_of(rec, ...)` read the columns from a `Recording` (or anything that gives signals by name).
"""

from __future__ import annotations

from typing import Any, Protocol

import numpy as np

from passive_haptic.analysis.metric_registry import SETTLE_S  # noqa: F401 (the first contact's transient)

STUCK_TORQUE_N_M = 1e-3  # a brake with less torque than this is not holding anything


class Signals(Protocol):
    """A recording, or anything that gives signals by name (`rec["t_s"]`)."""

    def __getitem__(self, name: str) -> np.ndarray: ...


def below_stick_threshold(shaft_rate_rad_per_s: Any, stick_threshold_rad_per_s: float) -> np.ndarray:
    """Shaft slow enough to count as stuck if its brake holds: |θ̇B| ≤ stick_threshold_rad_per_s.

    The kinematic half of `stuck`, for paths with no brake torque (an ideal slide's shaft rates).
    """
    return np.abs(np.asarray(shaft_rate_rad_per_s, float)) <= stick_threshold_rad_per_s


def stuck(shaft_rate_rad_per_s: Any, brake_torque_N_m: Any, stick_threshold_rad_per_s: float) -> np.ndarray:
    """Brake holding: |θ̇B| ≤ stick_threshold_rad_per_s and τB > STUCK_TORQUE_N_M.

    Args:
      shaft_rate_rad_per_s: θ̇B, (n,) for one brake or (n, m) for m brakes.
      brake_torque_N_m: the brakes' actual torque magnitude, the same shape.
      stick_threshold_rad_per_s: the device's stick threshold (`device.stick_threshold_rad_per_s`).

    Returns:
      bool array of that shape.
    """
    torque = np.asarray(brake_torque_N_m, float)
    return below_stick_threshold(shaft_rate_rad_per_s, stick_threshold_rad_per_s) & (
        torque > STUCK_TORQUE_N_M
    )


def contact(penetration_m: Any) -> np.ndarray:
    """In contact: δ > 0."""
    return np.asarray(penetration_m, float) > 0.0


def settled(t_s: Any, penetration_m: Any, settle_s: float = SETTLE_S) -> np.ndarray:
    """t > t_first_contact + settle_s (all False when δ never exceeds 0)."""
    t = np.asarray(t_s, float)
    inside = np.flatnonzero(contact(penetration_m))
    return settled_after(t, float(t[inside[0]]) if len(inside) else None, settle_s)


def settled_after(t_s: Any, first_contact_t_s: float | None, settle_s: float = SETTLE_S) -> np.ndarray:
    """t > first_contact_t_s + settle_s, for a first contact known from elsewhere (a planner's
    rollout window that starts after it); all False when there was none."""
    t = np.asarray(t_s, float)
    if first_contact_t_s is None:
        return np.zeros(len(t), dtype=bool)
    return t > first_contact_t_s + settle_s


def steady_contact(t_s: Any, penetration_m: Any, settle_s: float = SETTLE_S) -> np.ndarray:
    """In contact and settled (see `settled`)."""
    return contact(penetration_m) & settled(t_s, penetration_m, settle_s)


def stuck_of(
    rec: Signals, stick_threshold_rad_per_s: float, first: int = 0, end: int | None = None
) -> np.ndarray:
    """(n, m) `stuck` of a recording's rows [first, end)."""
    return stuck(
        rec["shaft_rate_rad_per_s"][first:end], rec["brake_torque_N_m"][first:end], stick_threshold_rad_per_s
    )


def steady_contact_of(rec: Signals, settle_s: float = SETTLE_S) -> np.ndarray:
    """(n,) `steady_contact` of a recording."""
    return steady_contact(rec["t_s"], rec["penetration_m"], settle_s)


__all__ = [
    "SETTLE_S",
    "STUCK_TORQUE_N_M",
    "contact",
    "settled",
    "steady_contact",
    "steady_contact_of",
    "stuck",
    "stuck_of",
]

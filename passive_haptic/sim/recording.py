"""The recorded signals of a run: one preallocated float64 table, one row per control tick.

Every consumer (metrics, traces, plots, tests) reads these columns; nothing is recorded twice.
Forces are on the handle in the world x-y plane (N), positions in m, velocities in m/s, shaft
quantities in brake-shaft units (rad, rad/s, N·m). Row k holds the state sampled at the start of
tick k and the commands computed from it; `brake_torque_N_m` is the torque at the end of the
tick's physics steps and `brake_energy_J` the brake work accumulated up to then.
"""

from __future__ import annotations

import numpy as np

# (name, width): a width of 2 means x/y (or brake1/brake2) columns. The names in `BRAKE_SIGNALS`
# have one column per brake: 2 for the arm, m for an m-brake device (`layout`).
SIGNALS = (
    ("t_s", 1),
    ("q_rad", 2),  # true joint angles
    ("handle_pos_m", 2),  # true handle position
    ("handle_vel_m_per_s", 2),  # true handle velocity
    ("handle_pos_meas_m", 2),  # from quantized encoders
    ("handle_vel_est_m_per_s", 2),  # G θ̇B estimated
    ("shaft_rate_rad_per_s", 2),  # true brake shaft rates C q̇
    ("shaft_rate_est_rad_per_s", 2),  # estimated (filtered, noisy)
    ("desired_force_N", 2),  # Fd from the virtual environment (held)
    ("controller_desired_force_N", 2),  # after Controller.desired_force (tdpc's damper)
    ("control_force_N", 2),  # Fc after the passive constraint and region II scaling
    ("command_force_N", 2),  # Fc' = α Fc
    ("hand_force_N", 2),  # true hand force on the handle
    ("hand_force_meas_N", 2),  # F/T reading
    ("alpha", 1),
    ("region", 1),  # passive_haptic.control.force_approximation.REGION_*
    ("brake_command_N_m", 2),  # |Gᵀ Fc'| clipped to the brake limit
    ("brake_torque_N_m", 2),  # lagged torque (tendon frictionloss)
    ("penetration_m", 1),  # true penetration δ
    ("passivity_J", 1),  # the common observer of SPEC §5
    ("brake_energy_J", 1),  # Σ τ_brake · θ̇B dt, physical
    ("displayed_force_N", 2),  # the brakes' force at the handle, J⁻ᵀ Cᵀ τ_friction, tick mean
    ("passivity_displayed_J", 1),  # the SPEC §5 observer with displayed_force_N as its force
)


BRAKE_SIGNALS = frozenset(
    {"shaft_rate_rad_per_s", "shaft_rate_est_rad_per_s", "brake_command_N_m", "brake_torque_N_m"}
)


def layout(n_brakes: int = 2) -> tuple[dict, int]:
    """(columns, width) of the table for a device with `n_brakes` brakes.

    `columns[name]` is an int (width 1) or a slice; brake signals are `n_brakes` wide, the
    others as in `SIGNALS`. For 2 brakes this is the arm's fixed layout (`COLUMNS`, `WIDTH`).
    """
    if n_brakes in _LAYOUTS:
        return _LAYOUTS[n_brakes]
    if n_brakes < 1:
        raise ValueError(f"a device needs at least one brake, not {n_brakes}")
    columns, offset = {}, 0
    for name, width in SIGNALS:
        if name in BRAKE_SIGNALS:
            width = n_brakes
        columns[name] = slice(offset, offset + width) if width > 1 else offset
        offset += width
    _LAYOUTS[n_brakes] = (columns, offset)
    return columns, offset


_LAYOUTS: dict[int, tuple[dict, int]] = {}
COLUMNS, WIDTH = layout(2)


class Recording:
    """A run's signals. `rec["alpha"]` is a (n,) view; `rec["hand_force_N"]` an (n, 2) view.

    Attributes:
      table: the (n_ticks, width) array the control loop writes rows into.
      n: number of ticks actually recorded (less than the table's length if interrupted).
      n_brakes: brakes of the device (the width of the brake signals).
      columns: name → column (int) or columns (slice) of `table` (`layout(n_brakes)`).
    """

    def __init__(self, n_ticks: int, n_brakes: int = 2):
        self.n_brakes = n_brakes
        self.columns, width = layout(n_brakes)
        self.table = np.full((n_ticks, width), np.nan)
        self.n = 0

    def __getitem__(self, name: str) -> np.ndarray:
        return self.table[: self.n, self.columns[name]]

    def names(self) -> list[str]:
        return [name for name, _ in SIGNALS]

    def as_dict(self) -> dict[str, np.ndarray]:
        return {name: self[name].copy() for name in self.names()}

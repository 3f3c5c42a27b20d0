r"""`sdof`: a single-DOF brake controller after Swanson and Book (a peer the paper cites, §1).

Their paper is not at hand; this module states every choice made in its place. The idea (as the
seed paper reports it): near a constraint surface, lock one brake, so the handle can only move on
the "SDOF line" the other joint allows, and align that line with the surface.

With v = G θ̇B, locking brake i (θ̇B_i = 0) leaves v = G e_j θ̇B_j: the handle moves along column
j of G (j ≠ i). Choices:

* **Band**: the controller acts while the measured handle is within `sdof_band_width_m` (default
  1 mm) outside the surface, or inside the wall: gap_m = n·(x_meas − p0) ≤ w. 1 mm is the
  order of the uncontrolled first-contact penetration (1–2 mm), so the line is set up
  before or during the first impact, not after it.
* **Which brake**: the one whose free line is closest to the wall tangent, i.e. lock brake i
  that minimises |n · G e_j| / |G e_j| (j the other brake), chosen when the handle enters the
  band and kept until it leaves (no switching inside the band, which would itself chatter).
* **Lock torque**: `lock_torque_N_m` (default 1 N·m, the shipped brake's limit; commands are
  clipped to the device's limit anyway), of the sign the passive constraint accepts: against
  the shaft's rate in slip, against the hand's torque (Gᵀ Fh)_i in stick.
* **The wall**: the free brake j keeps the wall's share of the desired force, (Gᵀ Fd)_j, so
  the handle is still stopped by the wall along the line's inward component. The desired
  force is F = G⁻ᵀ (t_i e_i + t_j e_j); the passive constraint then releases whatever is not
  realizable, as for any law. α = 1.

Expected weakness: with two brakes only two SDOF lines exist and neither follows the wall as
the arm moves (the line turns with the configuration), so the handle drifts in or out, and a
locked brake resists any move off the line, including away from the wall.
"""

from __future__ import annotations

import math

from passive_haptic.control.controllers.base import Controller, ControlState
from passive_haptic.scenario.schema import Key


def g_floats(s: ControlState) -> tuple[float, float, float, float]:
    """(g11, g12, g21, g22) of the 2-brake G as floats (read once per tick, pass as `g`)."""
    (g11, g12), (g21, g22) = s.G.tolist()
    return g11, g12, g21, g22


def brake_torques(s: ControlState, fx: float, fy: float, g=None) -> tuple[float, float]:
    """τB = Gᵀ F for a handle force F (`g`: `g_floats(s)`, if already read)."""
    g11, g12, g21, g22 = g or g_floats(s)
    return g11 * fx + g21 * fy, g12 * fx + g22 * fy


def handle_force(s: ControlState, t1: float, t2: float, g=None) -> tuple[float, float]:
    """F = G⁻ᵀ τB (Cramer's rule on Gᵀ F = τB; `g`: `g_floats(s)`, if already read)."""
    g11, g12, g21, g22 = g or g_floats(s)
    det = g11 * g22 - g12 * g21
    return (g22 * t1 - g21 * t2) / det, (g11 * t2 - g12 * t1) / det


def lock_sign(s: ControlState, i: int, g=None) -> float:
    """The sign of a torque on brake i that the passive constraint accepts (Eq. 1)."""
    w = s.shaft_rate_rad_per_s.item(i)
    if abs(w) > s.stick_threshold_rad_per_s:
        return -1.0 if w > 0.0 else 1.0
    th = brake_torques(s, s.fh_x, s.fh_y, g)[i]
    return -1.0 if th > 0.0 else 1.0


def line_alignment(s: ControlState, j: int) -> float:
    """|n · G e_j| / |G e_j|: 0 when brake j's free line is tangent to the wall."""
    gx, gy = s.G.item(0, j), s.G.item(1, j)
    return abs(gx * s.nd_x + gy * s.nd_y) / math.hypot(gx, gy)


class SDOF(Controller):
    name = "sdof"
    reads_device_arrays = True
    supported_brakes = (2,)
    PARAMETERS = (
        Key("sdof_band_width_m", "float", 0.001,
            doc="sdof: distance outside the surface within which one brake is locked.",
            low=0.0, high=0.1),
        Key("lock_torque_N_m", "float", 1.0,
            doc="sdof: torque commanded on the locked brake (clipped to the brake limit).",
            low=0.0, high=1000.0, low_open=True),
    )

    def reset(self) -> None:
        self.band_m = self.params.sdof_band_width_m
        self.lock_torque = self.params.lock_torque_N_m
        self.locked = -1  # index of the locked brake, -1 outside the band

    def desired_force(self, s: ControlState) -> tuple[float, float]:
        if s.gap_m > self.band_m:
            self.locked = -1
            return s.fd_x, s.fd_y
        if self.locked < 0:  # entering the band: lock the brake whose free line is most tangent
            self.locked = 0 if line_alignment(s, 1) <= line_alignment(s, 0) else 1
        i = self.locked
        g = g_floats(s)
        wall = brake_torques(s, s.fd_x, s.fd_y, g)
        lock = lock_sign(s, i, g) * self.lock_torque
        t1, t2 = (lock, wall[1]) if i == 0 else (wall[0], lock)
        return handle_force(s, t1, t2, g)

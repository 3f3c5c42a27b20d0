r"""`sdof`: a single-DOF brake controller after Swanson and Book (a peer the paper cites, §1).

Their paper is not at hand; this module states every choice made in its place. The idea (as the
seed paper reports it): near a constraint surface, lock one brake, so the handle can only move on
the "SDOF line" the other joint allows, and align that line with the surface.

**Two brakes.** With v = G θ̇B, locking brake i (θ̇B_i = 0) leaves v = G e_j θ̇B_j: the handle
moves along column j of G (j ≠ i). Choices:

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

**m brakes** (any m ≥ 2; e.g. P-TER's four, θ̇B = C q̇ with rows c_k). Locking brake i alone
(c_i·q̇ = 0) leaves q̇ ∈ null(c_i) = span(c_i⊥), c_i⊥ = (−c_i2, c_i1): the handle moves on
the SDOF line d_i = J c_i⊥ (J = G C, the loop-closed Jacobian; for m = 2, d_i ∥ G e_j). With
m brakes there are m lines to choose from, which is the point of redundancy for this law.

* **Lock brake i** = argmin_k |n·d_k| / |d_k| (the line closest to the wall tangent; ties: the
  lowest index, as the 2-brake rule).
* **Partner j**, among the rest (rows not parallel to c_i): the one whose reference force
  R_k = J⁻ᵀ c_kᵀ is most normal to the wall, argmax_k |n·R_k| / |R_k|. Any partner gives the
  same force along the line (R_i·d_i = 0, so F·d_i = t_j R_j·d_i = Fd·d_i); the most normal
  R_j puts the least of the partner's torque into the wall's tangent, leaving the
  perpendicular load to the lock.
* Both are chosen on entering the band and kept inside it (the 2-brake rule); leaving the band
  re-enables every brake.
* **Force**: with G_ij = J [c_i; c_j]⁻¹ (the 2 × 2 G of the device made of brakes i, j),
  t_j = (G_ijᵀ Fd)_j, t_i = ± `lock_torque_N_m` (the passive constraint's sign: against
  θ̇B_i in slip, against (G_ijᵀ Fh)_i in stick), F = G_ijᵀ⁻¹ (t_i e_i + t_j e_j)
  = t_i R_i + t_j R_j.
* **Only {i, j} enabled**: the controller sets `ControlState.brake_enabled` to {i, j} (kept
  while in the band), so the m-brake runner's FME is the 2-brake FME of G_ij and the other
  brakes get exactly zero command. Without this, the m-brake FME's least-total-torque choice
  would display F with any pair of brakes, and the lock would not be a lock.
* For m = 2 the 2-brake code above runs unchanged (bit for bit with earlier runs);
  `m_brake_force` applied to a 2-brake state gives the same force to rounding (tested).

Expected weakness: with two brakes only two SDOF lines exist and neither follows the wall as
the arm moves (the line turns with the configuration), so the handle drifts in or out, and a
locked brake resists any move off the line, including away from the wall. More brakes give
more lines (P-TER: four), but the chosen line is kept while in the band, so it still turns
away from the tangent along a long slide; and the most tangent line may head into the wall in
the direction of travel, where the partner's wall share stops the handle on it (measured on
P-TER's plain wall: a jam at the start of the slide, docs/devices.md "`sdof` on m brakes").
"""

from __future__ import annotations

import math

from passive_haptic.control.controllers.base import Controller, ControlState
from passive_haptic.config.schema import Key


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


def jacobian(s: ControlState) -> tuple[float, float, float, float]:
    """(j11, j12, j21, j22) of J = G C (G = J C⁺, C⁺C = I), from the state's arrays."""
    G, C = s.G.tolist(), s.coupling.tolist()
    m = len(C)
    return (
        sum(G[0][k] * C[k][0] for k in range(m)),
        sum(G[0][k] * C[k][1] for k in range(m)),
        sum(G[1][k] * C[k][0] for k in range(m)),
        sum(G[1][k] * C[k][1] for k in range(m)),
    )


def lock_line_alignments(s: ControlState, jac=None) -> list[float]:
    """|n·d_i| / |d_i| per brake i, d_i = J c_i⊥ the SDOF line when brake i alone is locked."""
    j11, j12, j21, j22 = jac or jacobian(s)
    out = []
    for c1, c2 in s.coupling.tolist():
        dx, dy = j11 * -c2 + j12 * c1, j21 * -c2 + j22 * c1
        out.append(abs(dx * s.nd_x + dy * s.nd_y) / math.hypot(dx, dy))
    return out


def choose_lock_and_partner(s: ControlState, jac=None) -> tuple[int, int]:
    """(i, j): lock the brake whose SDOF line is most tangent to the wall; partner the one of
    the rest (rows not parallel to c_i) whose reference force J⁻ᵀ c_jᵀ is most normal."""
    jac = jac or jacobian(s)
    j11, j12, j21, j22 = jac
    align = lock_line_alignments(s, jac)
    i = min(range(len(align)), key=align.__getitem__)  # ties: the lowest index
    C = s.coupling.tolist()
    ci1, ci2 = C[i]
    det = j11 * j22 - j12 * j21
    best, best_cos = -1, -1.0
    for k, (c1, c2) in enumerate(C):
        if k == i or abs(ci1 * c2 - ci2 * c1) <= 1e-12 * math.hypot(ci1, ci2) * math.hypot(c1, c2):
            continue
        rx, ry = (j22 * c1 - j21 * c2) / det, (j11 * c2 - j12 * c1) / det
        cos = abs(rx * s.nd_x + ry * s.nd_y) / math.hypot(rx, ry)
        if cos > best_cos:
            best, best_cos = k, cos
    return i, best


def m_brake_force(s: ControlState, i: int, j: int, lock_torque: float) -> tuple[float, float]:
    """F = G_ij⁻ᵀ (t_i e_i + t_j e_j): brake i locked with `lock_torque` (the passive
    constraint's sign), brake j the wall's share (G_ijᵀ Fd)_j; G_ij = J [c_i; c_j]⁻¹."""
    j11, j12, j21, j22 = jacobian(s)
    C = s.coupling.tolist()
    (a1, a2), (b1, b2) = C[i], C[j]
    dc = a1 * b2 - a2 * b1  # [c_i; c_j]⁻¹ = [[b2, −a2], [−b1, a1]] / dc
    g11, g12 = (j11 * b2 - j12 * b1) / dc, (-j11 * a2 + j12 * a1) / dc
    g21, g22 = (j21 * b2 - j22 * b1) / dc, (-j21 * a2 + j22 * a1) / dc
    g = (g11, g12, g21, g22)
    t_wall = brake_torques(s, s.fd_x, s.fd_y, g)[1]
    w = s.shaft_rate_rad_per_s.item(i)
    if abs(w) > s.stick_threshold_rad_per_s:
        sign = -1.0 if w > 0.0 else 1.0
    else:
        sign = -1.0 if brake_torques(s, s.fh_x, s.fh_y, g)[0] > 0.0 else 1.0
    return handle_force(s, sign * lock_torque, t_wall, g)


class SDOF(Controller):
    name = "sdof"
    reads_device_arrays = True
    PARAMETERS = (
        Key(
            "sdof_band_width_m",
            "float",
            0.001,
            doc="sdof: distance outside the surface within which one brake is locked.",
            low=0.0,
            high=0.1,
        ),
        Key(
            "lock_torque_N_m",
            "float",
            1.0,
            doc="sdof: torque commanded on the locked brake (clipped to the brake limit).",
            low=0.0,
            high=1000.0,
            low_open=True,
        ),
    )

    def reset(self) -> None:
        self.band_m = self.params.sdof_band_width_m
        self.lock_torque = self.params.lock_torque_N_m
        self.locked = -1  # index of the locked brake, -1 outside the band
        self.partner = -1  # m > 2: the brake rendering the wall, -1 outside the band

    def desired_force(self, s: ControlState) -> tuple[float, float]:
        if s.n_brakes != 2:
            return self._m_brakes(s)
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

    def _m_brakes(self, s: ControlState) -> tuple[float, float]:
        """The m-brake law (module docstring): lock i, partner j, only {i, j} enabled."""
        if s.gap_m > self.band_m:
            if self.locked >= 0:
                s.brake_enabled[:] = True
                self.locked = self.partner = -1
            return s.fd_x, s.fd_y
        if self.locked < 0:
            self.locked, self.partner = choose_lock_and_partner(s)
            s.brake_enabled[:] = False
            s.brake_enabled[self.locked] = s.brake_enabled[self.partner] = True
        return m_brake_force(s, self.locked, self.partner, self.lock_torque)

r"""`direct_impedance`: an extension of the direct law (not the paper's method).

The paper's Eq. 13 asks for the α that makes the normal resultant on the handle vanish; Eq. 14
solves it, α = −(Fh·Fd)/(Fc·Fd), so α Fc·n = −Fh·n and the handle has neither stiffness nor
damping along the wall normal: it is held only neutrally, and any error in Fh (F/T noise, bias)
becomes a drift. This law puts the normal dynamics back: α is chosen so that the normal
resultant is a passive impedance.

Signs. n is the wall's outward unit normal (into free space); Fh is the hand's force on the
handle (F/T reading: pushing into the wall is Fh·n < 0); Fc is the force the brakes display on
the hand after the passive constraint (in the wall Fc·n > 0, outward). v_n = v·n is the estimated
normal velocity (> 0 leaving the wall) and δ = −n·(x_meas − p0) the penetration at the control
rate (> 0 inside). The handle's normal coordinate is −δ, so a spring toward the reference depth
δ_ref exerts −k_s(−δ − (−δ_ref)) = +k_s (δ − δ_ref) along n (deeper than δ_ref: pushed out).
The law asks for

    (Fh + α Fc)·n = −b v_n + k_s (δ − δ_ref),

i.e. the handle along n feels a damper b ≥ 0 and a spring k_s ≥ 0 about δ_ref — a passive
impedance (its power −b v_n² ≤ 0 plus the exchange with a spring's stored energy). Solving,

    α = (−b v_n + k_s (δ − δ_ref) − Fh·n) / (Fc·n),   clipped to [0, 1],

applied on every tick with Fd ≠ 0 (no α = 1 branch, no Eq. 14 switch); α is held when
Fc·n ≤ 0 (nothing displayable) and set to 1 outside the wall, where it has no effect (Fc = 0).
(The issue's form "−k_s(δ − δ_ref)" with δ a penetration would be a negative stiffness, which
is not passive: with δ measured inward the spring term is +k_s(δ − δ_ref).)

Why the terms, and the defaults (`[controller]` keys):

* `normal_damping_N_s_per_m` b = 20 N·s/m: the hand's own damping in the shipped operator
  model (20 N·s/m), i.e. the wall adds about as much damping as a relaxed arm has. It turns an
  F/T error e into a drift speed e/b rather than an acceleration e/m (e = 0.05 N: 2.5 mm/s).
* `normal_stiffness_N_per_m` k_s = 300 N/m: the hand's stiffness in the shipped operator
  (300 N/m). A constant F/T bias e then shifts the rest depth by e/k_s (0.05 N → 0.17 mm)
  instead of drifting without bound; with k_s = 0 a bias drifts the handle either out of the
  wall (re-entries) or in to the hand's reference depth (no wall at all).
* `reference_depth_m` δ_ref = 0.5 mm: the depth the spring holds. It must exceed the contact
  hysteresis (0.05 mm) plus the bias offset above and the encoder's position resolution
  (≈ 0.04 mm at the handle), so the handle does not cross the surface; and it should stay well
  inside the first-contact penetration without control (≈ 1–2 mm, set by the VE hold), so the
  wall is no softer than the uncontrolled one.

The α rate limit of §5.2 is not applied: the impedance itself removes the jumps it was meant to
smooth, and an absolute 0.01 per tick is ~100× the α in use (≈ 1e-4).

Where it fails, and why (measured, plain_wall_50hz turned −8°, seed 0: one contact, but max
penetration 2.58 mm against no control's 1.36 mm, brake 2 stuck 45 % of contact): near −2.5°
the wall normal lines up with R2 (R2 ⟂ G e1), so brake 1's free line G e1 is the wall tangent
and sliding along the wall barely turns shaft 2. At −8° the line is ~5° off the tangent: after
the first contact brake 2 holds (the hand's torque on shaft 2 is below its command) and the
handle follows brake 1's line, 1.2 mm further in and back out over 1.7 s, until brake 2 slips
again at δ ≈ δ_ref. While brake 2 is stuck its reaction, not α Fc, sets the normal force, and
the law's only lever along brake 1's line is brake 1's small share of Fc: the damping term
then raises α, which holds brake 2 harder. Capping a stuck brake's command below the hand's
torque on its shaft (tried: 0.9×) let the handle sink deeper (3.4 mm) and was dropped. Larger b
(100 N·s/m) or k_s (3000 N/m) change the −8° depth by < 0.2 mm; k_s = 0 (the prototype) sticks
less but sinks deeper everywhere (1.6–2.8 mm steady).

Limits: α Fc is what a slipping brake displays; a stuck brake gives its reaction instead (≤ its
command), so the impedance holds only while the brakes slip or the reaction matches. α ≤ 1
bounds the resisting force to Fc; α ≥ 0 means the law cannot pull the handle in.
"""

import math

from passive_haptic.control.controllers.base import Controller, ControlState
from passive_haptic.control.controllers.energy_tank import EnergyTank
from passive_haptic.scenario.schema import Key


class DirectImpedance(Controller):
    name = "direct_impedance"
    PARAMETERS = (
        Key(
            "normal_damping_N_s_per_m",
            "float",
            60.0,
            doc="direct_impedance: damping b of the normal resultant, (Fh + αFc)·n = "
            "−b v_n + k_s(δ − δ_ref).",
            low=0.0,
            high=1e5,
        ),
        Key(
            "normal_stiffness_N_per_m",
            "float",
            300.0,
            doc="direct_impedance: stiffness k_s about the reference depth.",
            low=0.0,
            high=1e7,
        ),
        Key(
            "reference_depth_m",
            "float",
            0.0005,
            doc="direct_impedance: depth δ_ref the spring holds (inside the surface).",
            low=0.0,
            high=0.1,
        ),
        Key(
            "impedance_energy_tank",
            "bool",
            True,
            doc="direct_impedance: bound α by the energy tank (the common passivity observer run "
            "on the estimated velocity; controllers/energy_tank.py) so that W stays ≥ the reserve.",
        ),
        Key(
            "tank_reserve_J",
            "float",
            1e-4,
            doc="direct_impedance: the tank's reserve W_r, the level its bound keeps the predicted "
            "observer above.",
            low=0.0,
            high=1.0,
        ),
        Key(
            "tank_anchor",
            "bool",
            True,
            doc="direct_impedance: move the spring's rest depth to the shallowest depth the tank "
            "can pay to return the handle to (never shallower than reference_depth_m).",
        ),
    )

    def reset(self) -> None:
        p = self.params
        self.b = p.normal_damping_N_s_per_m
        self.k_s = p.normal_stiffness_N_per_m
        self.depth_ref = p.reference_depth_m
        self.value = 1.0
        self.tank = EnergyTank(self.dt_s, p.tank_reserve_J) if p.impedance_energy_tank else None
        self.x_prev_m = self.y_prev_m = None
        self.anchor = p.tank_anchor

    def target_normal_force_N(self, s: ControlState) -> float:
        """The normal resultant the law asks for, −b v_n + k_s (δ − δ_ref), along n."""
        v_n = s.v_x * s.nd_x + s.v_y * s.nd_y
        depth = -s.gap_m
        return -self.b * v_n + self.k_s * (depth - self.anchor_depth_m(s, depth))

    def anchor_depth_m(self, s: ControlState, depth: float) -> float:
        """The spring's rest depth: δ_ref, or the shallowest depth the tank can pay to return to.

        Returning the handle by x against the hand's push F = max(−Fh·n, 0) under the spring
        costs the port F x + ½ k_s x² (the observer books it as negative work); with E = Ŵ − W_r
        in the tank, x = (√(F² + 2 k_s E) − F) / k_s, and the anchor is max(δ_ref, δ − x).
        """
        tank = self.tank
        if tank is None or not self.anchor or self.k_s <= 0.0:
            return self.depth_ref
        room = tank.level_J - tank.reserve_J
        if room <= 0.0:
            reach = 0.0
        else:
            push = -(s.fh_x * s.nd_x + s.fh_y * s.nd_y)
            push = push if push > 0.0 else 0.0
            reach = (math.sqrt(push * push + 2.0 * self.k_s * room) - push) / self.k_s
        a = depth - reach
        return a if a > self.depth_ref else self.depth_ref

    def alpha(self, s: ControlState) -> float:
        tank = self.tank
        fc_n = s.fc_x * s.nd_x + s.fc_y * s.nd_y
        if tank is None:
            return self._impedance_alpha(s, fc_n)
        v_n = s.v_x * s.nd_x + s.v_y * s.nd_y
        if self.x_prev_m is not None:
            step = (s.x_meas_m - self.x_prev_m) * s.nd_x + (s.y_meas_m - self.y_prev_m) * s.nd_y
            tank.observe(step)
        self.x_prev_m, self.y_prev_m = s.x_meas_m, s.y_meas_m
        a = self._impedance_alpha(s, fc_n)
        if fc_n > 0.0:
            cap = tank.alpha_max(fc_n, v_n)
            if a > cap:
                a = cap
        tank.commit(a, fc_n)
        return a

    def _impedance_alpha(self, s: ControlState, fc_n: float) -> float:
        """α of the impedance law alone (clipped to [0, 1]; held when Fc·n ≤ 0; 1 outside)."""
        if not s.in_wall:
            self.value = 1.0
            return 1.0
        if fc_n <= 0.0:  # nothing displayable along n: α has no effect, hold it
            return self.value
        fh_n = s.fh_x * s.nd_x + s.fh_y * s.nd_y
        a = (self.target_normal_force_N(s) - fh_n) / fc_n
        self.value = 0.0 if a < 0.0 else 1.0 if a > 1.0 else a
        return self.value

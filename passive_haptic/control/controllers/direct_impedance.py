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
By default δ_ref is replaced by the tank's anchor δ_a ≥ δ_ref and the result is capped by the
energy tank, α ≤ α_max (both below, "Passivity").
(The issue's form "−k_s(δ − δ_ref)" with δ a penetration would be a negative stiffness, which
is not passive: with δ measured inward the spring term is +k_s(δ − δ_ref).)

Why the terms, and the defaults (`[controller]` keys):

* `normal_damping_N_s_per_m` b = 60 N·s/m. The law displays −Fh·n, and the F/T reading holds
  the hand's own damping force −b_h v_n, so over a closed normal ripple the common observer
  books W ≈ (b − b_h) ∮ v_n² dt: the cancellation undoes the hand's damping, and only the excess
  b − b_h dissipates (tests/test_direct_impedance_tank.py checks the sign on both sides of
  b_h). With the earlier b = 20 N·s/m = b_h of the shipped operator the ripple was neutral and
  F/T noise, the one-tick delay and the estimator's lag tipped W below 0 (−2e-4 … −2e-3 J).
  b must exceed any hand damping the law meets; 60 = 3 b_h (a relaxed arm's normal damping is of
  the order of 10–30 N·s/m) leaves the margin, and turns an F/T error e into a drift speed e/b
  (0.05 N: 0.8 mm/s). (Measured on the tuning grid: b = 100 gives 103/120 against 104/120.)
* `normal_stiffness_N_per_m` k_s = 300 N/m: the hand's stiffness in the shipped operator
  (300 N/m). A constant F/T bias e then shifts the rest depth by e/k_s (0.05 N → 0.17 mm)
  instead of drifting without bound; with k_s = 0 a bias drifts the handle either out of the
  wall (re-entries) or in to the hand's reference depth (no wall at all). The spring acts on
  the control-rate depth (1 kHz encoders), so the discrete spring-damper is passive for
  b > k_s Δt / 2 (Colgate and Schenkel's condition for a zero-order-hold impedance;
  Δt = 1 ms: k_s < 2 b / Δt = 1.2e5 N/m), far above 300 N/m. The VE's 20–50 Hz hold does not
  enter: δ is read from the encoders every tick, only Fc (the direction and the scale that α
  divides out) is held.
* `reference_depth_m` δ_ref = 0.5 mm: the depth the spring holds. It must exceed the contact
  hysteresis (0.05 mm) plus the bias offset above and the encoder's position resolution
  (≈ 0.04 mm at the handle), so the handle does not cross the surface; and it should stay well
  inside the first-contact penetration without control (≈ 1–2 mm, set by the VE hold), so the
  wall is no softer than the uncontrolled one.

Passivity (`impedance_energy_tank`, `tank_reserve_J`, `tank_anchor`). Where the observer went
negative before the tank (measured, plain_wall_20hz seed 0 and depth 8 mm seed 4): not at a
VE hold step nor a brake release, but in the *return after the first contact*. The handle
overshoots to 2.4 mm (4.8 mm) while the VE still holds Fd = 0 or a small Fd, so the port absorbs
only ~1.5 mJ; the spring then pushes it back out to δ_ref against the hand's 1.4–3 N push, an
outward motion under an outward command that costs F·x + ½ k_s x² ≈ 3 mJ (8 mJ): W fell to
−1.8 mJ (−8.3 mJ) between 0.2 and 2 s. The rest was the neutral ripple (b = b_h, above). So:

1. `controllers/energy_tank.py` runs the observer inside the law on the measured displacement,
   Ŵ(k) = Ŵ(k−1) − α(k−1) Fc(k−1)·n_d · n_d·(x̂(k) − x̂(k−1)), and caps α while the handle moves
   out so that the predicted Ŵ(k+1) stays ≥ W_r (`tank_reserve_J` = 1e-4 J, about one encoder
   step × 3 N; its docstring has the bound and why v̂ Δt is not used for the booking).
2. The spring's rest depth moves to the shallowest depth the tank can pay to return to,
   δ_a = max(δ_ref, δ − x) with F x + ½ k_s x² = Ŵ − W_r (`anchor_depth_m`). Without it the
   spring keeps asking for k_s(δ − δ_ref) that the tank will not let it spend, α rises and
   brake 2 sticks (tuning grid: stuck < 0.2 on 64–68/120 runs without the anchor, 104 with it).

What was tried and dropped (tuning grid, 120 runs): booking f·max(Δx̂, v̂Δt) (conservative):
passive 120/120, but Ŵ then drains on velocity noise, the tank is empty on ~13 % of in-wall
ticks, α = 0 there and the handle sinks (steady penetration within bound on 48/120); the
estimated velocity for the booking: Ŵ drifts above W (the filtered v̂ lags), passive 35/120; a
stuck-brake line law (α so that the slipping brake alone renders the impedance along its free
line): it asks for α Fc·n many times the hand force, which the observer books (SPEC §5 uses the
command), so passive fell to 19 % and bounded to 11 % of the suite runs.

Where it fails, and why: on walls turned −4° and beyond (−2.5° is where the wall normal lines
up with R2, R2 ⟂ G e1, so brake 1's free line G e1 is the wall tangent): after the first
contact brake 2 holds (the hand's torque on shaft 2 is below its command) and the handle follows
brake 1's line a few degrees into the wall; while brake 2 is stuck its reaction, not α Fc, sets
the normal force, and the law's only lever along that line is brake 1's small share of Fc. The
same happens on the convex disc and at square_corners' corners with the roles of the brakes
swapped (disc_convex seed 0: brake 1 stuck from 1.7 s, the handle follows brake 2's line from
0.5 to 6.5 mm while α Fc·n exceeds the hand's push). See benchmarks/direct_impedance_robustness.txt
and docs/direct_impedance.md for the grid.

The α rate limit of §5.2 is not applied: the impedance itself removes the jumps it was meant to
smooth, and an absolute 0.01 per tick is ~100× the α in use (≈ 1e-4).

Limits: α Fc is what a slipping brake displays; a stuck brake gives its reaction instead (≤ its
command), so the impedance holds only while the brakes slip or the reaction matches. α ≤ 1
bounds the resisting force to Fc; α ≥ 0 means the law cannot pull the handle in. The tank only
lowers α: it cannot make the wall softer on the way in, only stop the handle being pushed out.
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
        self.x_prev_m: float | None = None
        self.y_prev_m: float | None = None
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
        if self.x_prev_m is not None and self.y_prev_m is not None:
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

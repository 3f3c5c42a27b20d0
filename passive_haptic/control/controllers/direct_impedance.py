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
With F̄ the hand's normal push (below), the law asks for

    (−F̄ n + α Fc)·n = −b v_n + k_s (δ − δ_a),     δ_a ≥ δ_ref (the tank's anchor, below),

i.e. the handle along n feels a damper b ≥ 0 and a spring k_s ≥ 0 — a passive impedance (its
power −b v_n² ≤ 0 plus the exchange with a spring's stored energy). Solving,

    α = (−b v_n + k_s (δ − δ_a) + F̄) / (Fc·n),   clipped to [0, 1],

applied on every tick in contact (no α = 1 branch, no Eq. 14 switch, no rate limit: the
impedance removes the jumps the paper's 0.01 per tick was meant to smooth); α is held when
Fc·n ≤ 0 (nothing displayable) and set to 1 outside the wall, where it has no effect (Fc = 0).
(The issue's form "−k_s(δ − δ_ref)" with δ a penetration would be a negative stiffness.)

Re-tuned for the hard brake row and the absolute criteria (issue 16 item 5; search, sets and
numbers: passive_haptic_lab/experiments/retune_extensions.py and .txt, passive_haptic_lab/tuning_sets.py). Every constant is
derived at run time from the device and the VE (`Controller.device`, `DeviceFacts`) or from the
measured hand force; the `[controller]` keys are the dimensionless factors, chosen by a search
on the tuning set only (28 runs). Shipped device: one encoder count of the handle along n is
h = 6.3 µm on the arm, 4.3–5.0 µm on the five-bar, 2.7–2.9 µm with P-TER's brakes
(`local_contact.normal_count_m`); the brake time constant T_b = 20 ms / ln 9 = 9.1 ms.

* **The wall at the control rate** (`local_contact`, on): the law places the wall by the
  measured gap at 1 kHz instead of the VE's held sample (controllers/local_contact.py). Off, the
  first contact goes 1.93 mm deep on suite/plane_20hz (the VE sees the handle up to 50 ms late),
  against the 1 mm surface band (0.22 mm on); tuning set all 21 → 16 of 28 without it.
* **First contact at full brake** (`first_contact_brake`, on): α = 1 from the first entry until
  v̂_n ≥ 0. Moving in, a brake's work only fills the tank, so the stiffest passive stop costs
  nothing; the soft impedance alone lets a fast hand (10 N·s/m, 0.24 m/s) sink 1.15 mm at
  first contact, 0.84 mm with it (tuning set: 19 of 28 without it).
* **The push it cancels** (`cancel_hand_force` = `filtered`): F̄ is the normal F/T push
  max(−Fh·n, 0) through a first-order low-pass of time constant `push_filter_ratio` × T_b
  (11 × 9.1 ms = 0.1 s). Cancelling the raw reading (`raw`, the law before) also cancels the
  hand's own damping force −b_h v_n, so over a closed normal ripple the observer books
  W ≈ (b − b_h) ∮ v_n² dt: the law is active unless b exceeds a hand damping it cannot know
  (tests/test_direct_impedance_tank.py, both sides of b_h). The filter passes the push and
  leaves the hand's damping to the hand. Tuning set: `raw` ties (21 of 28) — its hands have
  b_h ≤ 40 N·s/m below the law's b — and the tie keeps `filtered` for that reason.
* **δ_ref = `reference_depth_counts` × h** (8 counts: 50 µm on the arm): the depth the spring
  holds, in the encoder's own resolution, so it is resolved and above the contact hysteresis
  whatever the device; deeper costs the surface band (a 2 mm press has a 0.4 mm band). Tuning
  set: 4 counts 18, 8 21, 16 and 32 21 of 28.
* **k_s = `stiffness_ratio` × σ_F / δ_ref** (ratio 1: 0.05 N / 50 µm = 1000 N/m on the arm):
  the spring that an F/T error of σ_F (`device.ft_noise_N`, the sensor's noise) moves by
  δ_ref, i.e. that keeps the handle in the wall against an error of the sensor's size. (The
  law before used k_s = 300 N/m, the shipped hand's stiffness.) Stiffer chatters: ratio 2 18,
  ratio 4 2 of 28. This ties k_s to the sensor's noise, which the held-out set shows is the
  wrong dependence (a 0.2 N sensor gets k_s = 4000 N/m and chatters; "where it fails" below).
* **b = `damping_time_ratio` × k_s × T_b** (5: 45 N·s/m on the arm): the impedance's time
  constant b / k_s in brake time constants, so the damper never asks the brake to follow
  faster than its lag. (The law before used b = 60 N·s/m, 3 × the shipped hand's damping.)
  Tuning set: 1 → 20, 2.5 → 21, 5 → 21, 10 → 19, 20 → 2 of 28.
* On stability: Colgate and Schenkel's condition b_phys > K T / 2 + |B| bounds a sampled
  virtual spring K and damper B by the device's *physical* damping b_phys; it is not a
  condition on the law's own damper b, and the law's port needs none (a brake only dissipates:
  `brake_energy_J` ≤ 0, tested). (Corrected: this docstring said the law was passive for
  b > k_s Δt / 2 by that condition.) What bounds k_s and b here is the brake's lag, as measured
  above.

Passivity (`impedance_energy_tank`, `tank_reserve_counts`, `tank_anchor`). The judged observer
is the displayed one (`passivity_displayed_min_J` ≥ −F s, analysis/criteria.py). Where the
observer went negative before the tank (soft row, measured on plain_wall_20hz seed 0 and a
depth 8 mm seed 4): in the *return after the first contact*: the handle overshot while the VE
still held a small Fd, the port absorbed little, and the spring pushed it back to δ_ref against
the hand's push, an outward motion under an outward command (W −1.8 mJ, −8.3 mJ). So:

1. `controllers/energy_tank.py` runs the observer inside the law on the measured displacement,
   Ŵ(k) = Ŵ(k−1) − α'(k−1) Fc(k−1)·n_d · n_d·(x̂(k) − x̂(k−1)), and caps α while the handle
   moves out so that the predicted Ŵ(k+1) stays ≥ W_r. It books α' = min(α, α_sat), α_sat =
   τ_max / max_i |(Gᵀ Fc)_i| the α at which the most loaded brake reaches its torque limit:
   beyond it the brakes display nothing more, so the full-brake first contact books what they
   can hold (≈ 25 N on the arm), not the VE's 1e4 N. The reserve W_r = `tank_reserve_counts`
   × h × F̄ is the booking's error bound (one encoder step of the measured push; 9.3 µJ on
   the arm; the law before used 1e-4 J = "3 N × 0.04 mm", the shipped hand's force bound and a
   count six times too large). 0, 1 and 4 counts tie on the tuning set (21 of 28).
2. The spring's rest depth moves to the shallowest depth the tank can pay to return to,
   δ_a = max(δ_ref, δ − x) with F x + ½ k_s x² = Ŵ − W_r (`anchor_depth_m`). Without it the
   spring keeps asking for force the tank will not let it spend (earlier grid: brake 2 stuck
   longer).

The tank *can* make the wall softer (corrected: this docstring said it "cannot make the wall
softer on the way in"). The anchor is the tank's doing: where the tank cannot pay the return,
the handle rests deeper than δ_ref. Measured with a 5000 counts/rev encoder (seed 0): the law
before reached 4.12 mm with the tank and 0.93 mm without on plain_wall_50hz (4.24 / 2.11 mm at
20 Hz); the issue measured 4.1 / 1.26 mm. After the re-tune both give 0.42 mm (= 8 counts of
that encoder): the full-brake first contact leaves the tank enough to pay every return.

Where it still fails (held-out set, 65 runs never tuned on: all 17 → 34; per run in
passive_haptic_lab/experiments/retune_extensions.txt):
* *on_surface* and *smooth* on the curved and cornered tasks of both devices (disc, hole,
  channel, square corners): a stuck brake with the handle on the other brake's free line into
  the surface; while one brake holds, its reaction, not α Fc, sets the normal force, and a
  scalar α has no lever along that line (disc_convex seed 0 before: brake 1 stuck from 1.7 s,
  0.5 → 6.5 mm). The re-tune does not change this mechanism; square_corners still sinks to
  about 8 mm.
* *smooth* and *on_surface* on the five-bar with P-TER's four brakes (chatter 6–10 mm/s, the
  handle sinking 2–4 mm on planes and the friction wall): its count is the finest
  (h = 2.9 µm), so δ_ref = 23 µm and k_s = 2200 N/m, stiffer than the arm's, in the chattering
  range; a 4-brake device also sinks with brake 3 stuck (α Fc·n above the hand's push).
* *smooth* and *passive* with a noisier F/T sensor (0.2 N and a 0.05 N bias): k_s ∝ σ_F
  becomes 4000 N/m, which chatters (8 mm/s, W −6 mJ) where the law before passed.
* *on_surface* with a fast, lightly damped or stiff hand at first contact (5 N·s/m: 1.9 mm;
  800 N/m: 1.2 mm), and *smooth* where the task itself stalls (replay_hand: 0.32 of the steady
  contact below a fifth of the reference speed, also under `none`).

The earlier grids (soft row, relative criteria): docs/findings/direct_impedance.md. What was tried and
dropped then: booking the tank with v̂ (it drifts above W: the filtered estimate lags); booking
with max(Δx̂, v̂Δt) (the tank empties on velocity noise and the handle sinks); a stuck-brake line
law (α so that the slipping brake alone renders the impedance along its free line: it asks for
α Fc·n many times the hand force, and the suite's passive share fell to 19 %).

Limits: α Fc is what a slipping brake displays; a stuck brake gives its reaction instead (≤ its
command), so the impedance holds only while the brakes slip or the reaction matches. α ≤ 1
bounds the resisting force to Fc; α ≥ 0 means the law cannot pull the handle in.
"""

import math

from passive_haptic.control.controllers.base import Controller, ControlState, most_loaded_brake_torque
from passive_haptic.control.controllers.energy_tank import EnergyTank
from passive_haptic.control.controllers.local_contact import normal_count_m, wall_at_control_rate
from passive_haptic.config.schema import Key


class DirectImpedance(Controller):
    name = "direct_impedance"
    reads_device_arrays = True  # G: the handle's encoder count along n, the brakes' torque limit
    PARAMETERS = (
        Key(
            "local_contact",
            "bool",
            True,
            doc="direct_impedance: place the wall by the measured gap at the control rate "
            "(controllers/local_contact.py) instead of the VE's held sample.",
        ),
        Key(
            "first_contact_brake",
            "bool",
            True,
            doc="direct_impedance: α = 1 from the first entry until the handle stops moving in "
            "(the stiffest passive stop; moving in, the tank only fills).",
        ),
        Key(
            "cancel_hand_force",
            "str",
            "filtered",
            doc="direct_impedance: the hand force the law cancels: `filtered` (the measured normal "
            "push through a first-order low-pass, so the hand's own damping is not cancelled) "
            "or `raw` (the F/T reading itself, the law before).",
            choices=("filtered", "raw"),
        ),
        Key(
            "push_filter_ratio",
            "float",
            11.0,
            doc="direct_impedance: time constant of the push low-pass, in brake time constants.",
            low=0.0,
            high=1e4,
            low_open=True,
        ),
        Key(
            "reference_depth_counts",
            "float",
            8.0,
            doc="direct_impedance: δ_ref, the depth the spring holds, in encoder counts of the "
            "handle along n (max_i q |n·G e_i|).",
            low=0.0,
            high=1e4,
        ),
        Key(
            "stiffness_ratio",
            "float",
            1.0,
            doc="direct_impedance: k_s = ratio × σ_F / δ_ref (σ_F: device.ft_noise_N), the spring "
            "that an F/T error of ratio × σ_F moves by δ_ref.",
            low=0.0,
            high=1e4,
        ),
        Key(
            "damping_time_ratio",
            "float",
            5.0,
            doc="direct_impedance: b = ratio × k_s × the brake's time constant (the impedance's "
            "time constant b / k_s in brake time constants).",
            low=0.0,
            high=1e4,
        ),
        Key(
            "normal_damping_N_s_per_m",
            "float",
            0.0,
            doc="direct_impedance: an explicit damping b of the normal resultant, (Fh + αFc)·n = "
            "−b v_n + k_s(δ − δ_ref) (0: derived, damping_time_ratio).",
            low=0.0,
            high=1e5,
        ),
        Key(
            "normal_stiffness_N_per_m",
            "float",
            0.0,
            doc="direct_impedance: an explicit stiffness k_s (0: derived, stiffness_ratio).",
            low=0.0,
            high=1e7,
        ),
        Key(
            "reference_depth_m",
            "float",
            0.0,
            doc="direct_impedance: an explicit depth δ_ref (0: derived, reference_depth_counts).",
            low=0.0,
            high=0.1,
        ),
        Key(
            "impedance_energy_tank",
            "bool",
            True,
            doc="direct_impedance: bound α by the energy tank (the common passivity observer run "
            "on the measured displacement; controllers/energy_tank.py) so that it stays ≥ the "
            "reserve.",
        ),
        Key(
            "tank_reserve_counts",
            "float",
            1.0,
            doc="direct_impedance: the tank's reserve W_r = counts × the handle's normal encoder "
            "count × the filtered push (the booking's error bound).",
            low=0.0,
            high=1e4,
        ),
        Key(
            "tank_reserve_J",
            "float",
            -1.0,
            doc="direct_impedance: an explicit reserve W_r (−1: derived, tank_reserve_counts).",
            low=-1.0,
            high=1.0,
        ),
        Key(
            "tank_anchor",
            "bool",
            True,
            doc="direct_impedance: move the spring's rest depth to the shallowest depth the tank "
            "can pay to return the handle to (never shallower than δ_ref).",
        ),
    )

    def reset(self) -> None:
        p = self.params
        dev = self.device
        self.local = p.local_contact
        self.first_brake = p.first_contact_brake
        self.cancel_filtered = p.cancel_hand_force == "filtered"
        self.push_gain = 1.0 - math.exp(-self.dt_s / (p.push_filter_ratio * dev.brake_time_constant_s))
        self.depth_counts = p.reference_depth_counts
        self.k_ratio = p.stiffness_ratio
        self.b_ratio = p.damping_time_ratio
        self.b_fixed = p.normal_damping_N_s_per_m
        self.k_fixed = p.normal_stiffness_N_per_m
        self.depth_fixed = p.reference_depth_m
        self.reserve_counts = p.tank_reserve_counts
        self.reserve_fixed = p.tank_reserve_J
        self.anchor = p.tank_anchor
        self.quantum = dev.encoder_quantum_rad
        self.k_wall = dev.wall_stiffness_N_per_m
        # The constants in force (set every tick by `_constants`; explicit ones from the start).
        self.b = self.b_fixed
        self.k_s = self.k_fixed
        self.depth_ref = self.depth_fixed
        self.push_N = -1.0  # the filtered normal push (−1: not measured yet)
        self.value = 1.0
        reserve = self.reserve_fixed if self.reserve_fixed >= 0.0 else 0.0
        self.tank = EnergyTank(self.dt_s, reserve) if p.impedance_energy_tank else None
        self.x_prev_m: float | None = None
        self.y_prev_m: float | None = None
        self.contact = False
        self.stopping = 0  # first contact: 0 before, 1 moving in (α = 1), 2 over

    @property
    def reshapes_desired_force(self) -> bool:
        """Whether the law may ask for other than Fd (an α-only policy cannot reproduce it): only
        with the wall at the control rate."""
        return self.local

    def desired_force(self, s: ControlState) -> tuple[float, float]:
        """Fd, with the wall placed by the measured gap when `local_contact` (else the VE's)."""
        if not self.local:
            self.contact = s.in_wall
            return s.fd_x, s.fd_y
        fx, fy, self.contact = wall_at_control_rate(s, self.k_wall)
        return fx, fy

    def _constants(self, s: ControlState) -> None:
        """This tick's δ_ref, k_s, b and W_r from the device and the measured push."""
        push = -(s.fh_x * s.nd_x + s.fh_y * s.nd_y)
        push = push if push > 0.0 else 0.0
        if self.push_N < 0.0:
            self.push_N = push
        else:
            self.push_N += self.push_gain * (push - self.push_N)
        count = normal_count_m(s, self.quantum)
        depth_ref = self.depth_fixed if self.depth_fixed > 0.0 else self.depth_counts * count
        self.depth_ref = depth_ref
        if self.k_fixed > 0.0:
            self.k_s = self.k_fixed
        else:
            self.k_s = self.k_ratio * self.device.ft_noise_N / depth_ref if depth_ref > 0.0 else 0.0
        if self.b_fixed > 0.0:
            self.b = self.b_fixed
        else:
            self.b = self.b_ratio * self.k_s * self.device.brake_time_constant_s
        if self.tank is not None and self.reserve_fixed < 0.0:
            self.tank.reserve_J = self.reserve_counts * count * self.push_N

    def target_normal_force_N(self, s: ControlState) -> float:
        """The normal resultant the law asks for, −b v_n + k_s (δ − δ_a), along n."""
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
        if not self.local:
            self.contact = s.in_wall
        self._constants(s)
        tank = self.tank
        fc_n = s.fc_x * s.nd_x + s.fc_y * s.nd_y
        v_n = s.v_x * s.nd_x + s.v_y * s.nd_y
        if tank is not None:
            if self.x_prev_m is not None and self.y_prev_m is not None:
                step = (s.x_meas_m - self.x_prev_m) * s.nd_x + (s.y_meas_m - self.y_prev_m) * s.nd_y
                tank.observe(step)
            self.x_prev_m, self.y_prev_m = s.x_meas_m, s.y_meas_m
        a = self._impedance_alpha(s, fc_n)
        if self.first_brake and self.contact and self.stopping < 2:
            # The first entry: full brake while the handle moves in (v̂_n < 0), then the law.
            self.stopping = 1 if v_n < 0.0 else 2
            if self.stopping == 1:
                a = 1.0
        if tank is None:
            return a
        if fc_n > 0.0:
            cap = tank.alpha_max(fc_n, v_n)
            if a > cap:
                a = cap
        # Book what the brakes can display: α beyond their torque limit adds nothing.
        saturation = self._saturation_alpha(s)
        tank.commit(a if a < saturation else saturation, fc_n)
        return a

    def _saturation_alpha(self, s: ControlState) -> float:
        """The α at which the most loaded brake reaches its torque limit, τ_max / max_i |(GᵀFc)_i|."""
        worst = most_loaded_brake_torque(s)
        return self.device.brake_max_torque_N_m / worst if worst > 0.0 else 1.0

    def _impedance_alpha(self, s: ControlState, fc_n: float) -> float:
        """α of the impedance law alone (clipped to [0, 1]; held when Fc·n ≤ 0; 1 outside)."""
        if not self.contact:
            self.value = 1.0
            return 1.0
        if fc_n <= 0.0:  # nothing displayable along n: α has no effect, hold it
            return self.value
        if self.cancel_filtered:
            fh_n = -self.push_N
        else:
            fh_n = s.fh_x * s.nd_x + s.fh_y * s.nd_y
        a = (self.target_normal_force_N(s) - fh_n) / fc_n
        self.value = 0.0 if a < 0.0 else 1.0 if a > 1.0 else a
        return self.value

r"""`indirect_robust`: a force-free penetration servo through α (an *extension*, not the paper's).

The paper's §6 leaves open "a robust design of the indirect method on the noise". Like `indirect`
this law uses no F/T magnitude: the only hand-force information it gets is the stick-mode sign
of the hand torques, through the passive constraint that makes Fc. Unlike `indirect` (Eq. 24) it
does not read the noisy velocity estimate G θ̇B (`ControlState.v_x`, `shaft_rate_rad_per_s`)
either. It reads the penetration the quantized encoders give every control tick,
δ(k) = −n·(x_meas(k) − p0) (`-ControlState.gap_m`), and its rate δ̇ from a filtered backward
difference of δ; the handle velocity v from the same filter on the encoder position
(x_meas, y_meas), and from v, with G and C (`ControlState.G`, `coupling`), the shaft rates
θ̇B = C (G C)⁻¹ v (= G⁻¹ v for two brakes) that its stuck test and brake choice need. (Corrected:
this docstring said encoder quantization at the handle is about 0.3 µm; one count of the handle
along n is 6.3 µm on the arm at 40000 counts/rev, 4.3–5.0 µm on the five-bar, 2.7–2.9 µm with
P-TER's brakes, `local_contact.normal_count_m`.) `device.velocity_noise_rad_per_s` is added to
the shaft-rate estimate, which this law never reads: it reaches the law only through the passive
constraint (Eq. 1 reads the estimate for slip and stick), i.e. through Fc.

What it knows about how hard the hand pushes: the depth. A brake can only resist motion, but a
slipping brake 2 that makes more normal force than the hand pushes with moves the handle out,
one that makes less lets it sink. So hold δ at a reference depth, and the normal force that
holds it *is* the hand's normal push, learned without a force sensor.

The law, along the wall normal n (δ inward positive):

    phase 1 (first contact):  α = 1 until the handle stops sinking (δ̇ ≤ 0 after δ > 0, or no
                              deeper sample for q / ω_s, the time a shaft at the stick
                              threshold takes to turn one count: 3.1 ms at 40000 counts/rev),
                              then δ_ref = ρ · δ_peak (δ_peak the first contact's deepest
                              sample), F̂ = F0.
    phase 2 (servo):          e = (δ − δ_ref) / δ_ref,   ė = δ̇ / δ_ref,
                              ln F̂(k) = ln F̂(k−1) + Δt · e / T_i        (multiplicative integral)
                              c = κ_p e + T_d ė                         (P and D, relative)
                              F_n(k) = F̂ + F_s c          if c > 0 and F̂ < F_s,
                                       F̂ · max(0, 1 + c)  otherwise
                              α(k)   = min(1, F_n / |Fd|)
                              (a handle held still, every |θ̇B_i| ≤ ω_s: ln F̂ driven by e = −1
                              instead, at any depth: the anti-jam release below, unless pushed in)
    pushed in:                armed (once δ ≤ δ_ref while not held: the servo has held its
                              reference while sliding) and δ > δ_peak. Then a held handle keeps
                              e in the integral (no release) while F̂ < F_s, and F̂ stays put
                              above it; the brake choice never releases a brake into the wall.

    phase 2, brake choice:    allowed sign of brake i (Eq. 1, the stick-mode sign the passive
                              constraint uses): s_i = −sign(θ̇B_i) slipping, −sign((Gᵀ Fh)_i)
                              stuck; allowed force direction a_i = s_i R_i, R_i = G⁻ᵀ e_i.
                              If brake j is stalled (|θ̇B_j| ≤ ω_s, the stick threshold; once
                              released it stays so until |θ̇B_j| > ρ_r ω_s) and the other
                              brake's a_i points outward by a_i·n ≥ c_min |a_i| (and, pushed
                              in, the released shaft's motion m_j = sign((GᵀFh)_j) G e_j
                              does not point into the wall, m_j·n ≥ 0), the law asks
                              for F = |Fd| a_i / (a_i·n) (brake i alone, Gᵀ F has a zero j-th
                              entry, normal component |Fd|); otherwise for Fd. Either way
                              α = min(1, F_n / |Fd|) makes the normal component F_n.

Fc' = α Fc then has the normal component α|Fd| = F_n (region I and II scaling both keep
Fc·n̂_d = |Fd|), so F_n is the normal force the law asks the brakes for. Every gain is relative
to F̂ and δ_ref, so none is in newtons or metres; the loop's stiffness κ_p F̂ / δ_ref still
grows with the push and with a shallower δ_ref, which is why the gains below are small. The
integral runs on ln F̂ so F̂ stays positive and adapts by the same factor per error at any force
level. F̂ is bounded to [F0 · 1e−3, F0 · 1e3], so a long stall cannot wind it up.

Re-tuned for the hard brake row and the absolute criteria (issue 16 item 5; search, sets and
numbers: passive_haptic_lab/experiments/retune_extensions.py and .txt, passive_haptic_lab/tuning_sets.py). Every constant is
derived at run time from the device (`Controller.device`, `DeviceFacts`: brake torque limit and
time constant T_b = 9.1 ms, encoder count, stick threshold ω_s) or from the law's own
measurements; the `[controller]` keys are dimensionless factors, chosen by a coordinate search
on the tuning set only (28 runs; all criteria 1 → 20 of 28):

* **The wall at the control rate** (`local_contact`, on: controllers/local_contact.py): the
  servo starts when the encoders put the handle inside, not when the VE's 20–50 Hz sample does.
  First contact on suite/plane_20hz 1.93 → 0.22 mm. At the chosen gains, off: 16 of 28.
* ρ = `depth_ratio` 0.9 (was 0.6): δ_ref = 0.9 δ_peak (0.2 mm on the arm's plane). 0.4 → 3,
  0.6 → 18, 0.8 → 19 of 28: a shallow δ_ref makes the relative stiffness κ_p F̂ / δ_ref large.
* κ_p = `depth_gain` 0.5 (was 1.5): 1.0 → 5, 1.5 → 0 of 28 (chatter; on the hard brake row the
  old gain oscillated at 4–6 Hz with a growing amplitude on the plain wall, W −6.8 mJ).
* T_d = `derivative_time_ratio` × T_b = 0.5 × 9.1 ms = 4.6 ms (was 10 ms): 0 → 3, 1.1 → 19,
  2.2 → 6 of 28.
* T_i = `integral_time_ratio` × T_b = 5.5 × 9.1 ms = 50 ms (as before; 2.7 → 20, 11 → 19).
* The δ̇ and v filters' cut-off = `rate_filter_ratio` / (2π T_b) = 3 × 17.5 Hz = 52 Hz (was
  30 Hz): the filter's lag stays well inside the brake's. 1.7 → 18 of 28.
* **F0** (`initial_force_N` = 0, derived): the normal force the brakes display at their torque
  limit when the first contact stops, τ_max Fc·n / max_i |(Gᵀ Fc)_i| (25 N on the arm, 31 N on
  the five-bar, 57 N with P-TER's brakes): the brake first holds, and the anti-jam release
  lowers F̂ e-fold per T_i until the handle slides (ln(25 / 1.5) T_i ≈ 0.14 s). The law before
  started at 3 N, the shipped hand's force bound.
* **F_s** (`stiffness_force_N`) = 0: no stiffness floor. The floor was 3 N, the shipped hand's
  bound, which a law may not know; no device quantity plays its role (F_s = F0 ≈ 25 N on the
  arm chatters: all 0 of 28 at the chosen gains), so it is off, and with it the pushed-in rule's growth (a held,
  pushed-in F̂ stays put). F_s > 0 is the law with the floor, as before.
* **The stuck test** (`stuck_rate_ratio` 1): held = every brake shaft's encoder rate below the
  device's stick threshold, the passive constraint's own definition of stuck (was: encoder
  speed below 2 mm/s, a tenth of the shipped operator's slowest slide). 0.5 → 19, 2 → 20 of 28.

The optimum is narrow: single steps from it fall steeply (above), and the same search with two
more candidate values ends elsewhere (ρ 0.4, κ_p 0.35, T_d 1.1 T_b, filter 10 bandwidths: 21 of
28; docs/findings/beyond.md), so these gains are a point on a knife edge of the tuning set, not a
margin.

Anti-jam release (a handle the brakes hold still): the integral is driven as if the handle were
at the surface (e = −1), so F̂ falls by e per T_i, *at any depth*. An earlier version released
only while δ ≤ δ_peak; the first contact creeps a few µm past its recorded peak (brake lag),
which disabled the release for good, and F̂ then wound up to 1000 F0 with both brakes stuck
0.2–1.5 s (wall turned −8°, 50 Hz, soft row). The release lowers F̂ only, and the proportional
term 1 + κ_p e still raises F_n with depth. At the surface (e = −1) F_n = (1 − κ_p) F̂ = F̂ / 2:
a handle drifting out meets half the learned push, less than the hand's, so the hand brings it
back. (Corrected: the old gain κ_p ≥ 1 released the brake before the surface, which this
docstring gave as the reason the law never throws the handle out; with κ_p = 0.5 it holds
only while F̂ < 2 × the push, and F̂ starts at F0.)

Why the brake choice: on a wall turned toward the arm (−5° … −12°) the slide needs brake 2's
shaft nearly still or reversing (docs/findings/tilted_walls.md); with Fd both brakes are asked for torque,
the stalled brake 2 then holds, the handle moves on brake 1's free line into the wall, and the
servo answers with more force (re-entries, and at −12° an active Fc: passivity −3.6 J). Releasing
the stalled brake when the other one alone can push outward removes that hold; c_min = 0.05
bounds the force brake i alone is asked for, |F| = F_n |a_i| / (a_i·n) ≤ 20 F_n, when a_i is
almost tangential (drag along the slide), and below it the law falls back to Fd (the stalled
brake may then hold: that is the only passive way left to resist sinking). The hysteresis
ρ_r = 2 stops a shaft hovering at the threshold from switching the brake every tick. Like the
stick-mode signs themselves, the choice reads only signs of Fh, never its magnitude (scaling Fh
leaves α and Fc unchanged). The stall test uses the encoder shaft rates, not the estimate: with
0.1–0.3 rad/s of velocity noise against ω_s = 0.05 rad/s the estimate made the choice random
(brake 2 stuck 0.21–0.29 of contact on plain_wall_50hz, seeds 0–5, against 0.13–0.19 with
encoder rates; soft row). With more than two brakes (`sim/core.py`) or `select_brake = false` the
law asks for Fd, as before.

Why "pushed in" (suite `square_corners`, soft row): at the corner the hand, heading round it,
pulls the handle normal into the face it slid on (≈ 3 N along −n, VE normal unchanged). Held
still between creeps, without force magnitudes this looked like a jam: the release kept F̂ near
the hand's push and the choice released brake 1, whose shaft the hand then turned along G e_1,
a line with an inward component on which brake 2 does no work (−x, +y: max depth 6.1–6.6 mm,
slide reversed). A plane jam (−5°, 50 Hz) is the first contact itself, creeping past its
recorded peak while held, before the servo ever slid at δ_ref; in the corner the handle had slid
27 mm at δ_ref and then went deeper than δ_peak. So both rules act only once armed and past
δ_peak. Either rule alone did not keep the corner (no release only, 6.1–6.5 mm; no inward
release at any depth only, 2.8 mm; both, 1.18–1.19 mm; none 1.44 mm). On the hard row the
corner holds the surface (0.6 mm) but stalls at it (0.87 of the steady contact) and does not
get round (travel 0.18): *smooth* and *free* fail, before the re-tune and after.
See docs/findings/indirect_robust_robustness.md and docs/findings/indirect_robust_corner.md.

Why δ_ref = ρ δ_peak: the first contact's depth is set by the approach speed and the brake's lag
(and, without the control-rate wall, the VE's hold), the same for every law that starts at
α = 1, including no control; ρ < 1 keeps the servoed depth below it, with no depth constant
tuned to one scenario.

Passivity. The judged observer is the displayed one (`passivity_displayed_min_J` ≥ −F s,
analysis/criteria.py). The servo moves energy in and out as δ oscillates about δ_ref: outward
motion under the brakes' outward force is booked negative. Measured as the largest fall of an
observer after a peak (seed 0; passive_haptic_lab/experiments/retune_extensions.txt): before the re-tune 19.5 mJ of
the command observer W (98 mJ at 20 Hz) and 7.1 mJ of the displayed one on plain_wall_50hz;
after, 9.6 mJ and 0.36 mJ. (Corrected: this docstring said the servo moves "≈ 1e-4 J per
excursion", far inside the first contact's store; the issue measured 26 mJ. The command
observer's store from the first contact, ½ k δ_peak² at the VE's 1e7 N/m, is no cover for the
displayed observer, which books only what the brakes hold.)

Where it still fails (held-out set, 65 runs never tuned on: all criteria 2 → 24; per run in
passive_haptic_lab/experiments/retune_extensions.txt):
* every run on the five-bar with P-TER's four brakes (chatter 15–44 mm/s, 2–9 entries,
  displayed W down to −24 mJ, out of the surface by up to 8 mm): the servo's α scales a
  4-brake Fc whose brakes stick and slip in turn; the brake choice is 2-brake only.
* *smooth* and *free* on the convex disc and the square corners (both devices: stalls of
  0.8–0.9 of the steady contact); the hole (3 entries, 1.1 mm) and the channel (the arm's
  stalls 0.22 and travels 0.75; the five-bar's goes 1.0 mm deep).
* *smooth* (chatter, re-entries) with hands unlike the tuning set's: a 800 N/m hand on the
  friction wall (2.75 mm at first contact, 10 mm/s), a 1.5 N bound (7 mm/s, W −2 mJ), a 10 mm
  press (5.7 mm/s, travel 0.79), the five-bar at 0.06 m/s (14 entries); and 3 entries on
  several five-bar planes; the replayed hand (18–20 entries, 10.6 mm/s).

Keys ([controller]): `depth_ratio` (ρ), `initial_force_N` (F0; 0: derived),
`integral_time_ratio` (T_i / T_b), `depth_gain` (κ_p), `derivative_time_ratio` (T_d / T_b),
`stuck_rate_ratio` (held below this × ω_s), `rate_filter_ratio` (cut-off × 2π T_b),
`stiffness_force_N` (F_s), `select_brake`, `min_normal_share` (c_min), `reengage_rate_ratio`
(ρ_r), `local_contact`. The law before the re-tune (fe035a4) had `integral_time_s`,
`derivative_time_s`, `stuck_speed_m_per_s`, `depth_rate_filter_hz` and
`encoder_rate_filter_hz` in their place.
"""

from __future__ import annotations

import math

from passive_haptic.control.controllers.base import Controller, ControlState, most_loaded_brake_torque
from passive_haptic.control.controllers.local_contact import wall_at_control_rate
from passive_haptic.config.schema import Key
from passive_haptic.device.velocity import FilteredDifference

PARAMETERS = (
    Key(
        "depth_ratio",
        "float",
        0.9,
        doc="indirect_robust: δ_ref = ratio × the first contact's deepest penetration "
        "(below 1 keeps the servoed depth shallower than the first contact's).",
        low=0.0,
        high=1.0,
        low_open=True,
    ),
    Key(
        "initial_force_N",
        "float",
        0.0,
        doc="indirect_robust: F̂ when the servo starts (0: derived, the normal force the brakes "
        "display at their torque limit when the first contact stops, so the brake first holds "
        "and the anti-jam release lowers F̂ until the handle slides).",
        low=0.0,
        high=1e3,
    ),
    Key(
        "integral_time_ratio",
        "float",
        5.5,
        doc="indirect_robust: T_i of the multiplicative integral on ln F̂, in brake time "
        "constants (device.brake_response_time_s as its reading gives it).",
        low=0.0,
        high=1e4,
        low_open=True,
    ),
    Key(
        "depth_gain",
        "float",
        0.5,
        doc="indirect_robust: κ_p, relative normal stiffness (F_n = F̂ (1 + κ_p e + …)); ≥ 1 "
        "releases the brake before the handle reaches the surface, below 1 leaves (1 − κ_p) F̂ "
        "there.",
        low=0.0,
        high=1e3,
    ),
    Key(
        "derivative_time_ratio",
        "float",
        0.5,
        doc="indirect_robust: T_d, relative normal damping on δ̇ / δ_ref, in brake time constants.",
        low=0.0,
        high=1e4,
    ),
    Key(
        "stuck_rate_ratio",
        "float",
        1.0,
        doc="indirect_robust: the handle is held by the brakes while every brake shaft's encoder "
        "rate is below this × the device's stick threshold; F̂ then falls as if at the surface "
        "(anti-jam).",
        low=0.0,
        high=100.0,
    ),
    Key(
        "rate_filter_ratio",
        "float",
        3.0,
        doc="indirect_robust: cut-off of the first-order low-passes on the backward differences "
        "of the encoder penetration δ (δ̇) and handle position (v, θ̇B), in brake bandwidths "
        "1 / (2π T_brake).",
        low=0.0,
        high=1e4,
        low_open=True,
    ),
    Key(
        "stiffness_force_N",
        "float",
        0.0,
        doc="indirect_robust: F_s, the least force scale of the P and D terms while they push "
        "out (F_n = F̂ + F_s (κ_p e + T_d ė) while F̂ < F_s), and the most a held, pushed-in "
        "F̂ grows to; 0 (default): no floor, and a held pushed-in F̂ stays put.",
        low=0.0,
        high=1e3,
    ),
    Key(
        "select_brake",
        "bool",
        True,
        doc="indirect_robust: release a stalled brake while the other brake's allowed force "
        "alone points out of the wall (false: always ask for Fd, the law before the choice).",
    ),
    Key(
        "min_normal_share",
        "float",
        0.05,
        doc="indirect_robust: a brake may hold the wall alone only while its allowed force "
        "points at least this far along the outward normal (cosine); the force it is asked "
        "for is then at most 1/this × |Fd|·α.",
        low=0.0,
        high=1.0,
        low_open=True,
    ),
    Key(
        "reengage_rate_ratio",
        "float",
        2.0,
        doc="indirect_robust: a released stalled brake re-engages once its shaft turns faster "
        "than this × the stick threshold (hysteresis against switching every tick).",
        low=1.0,
        high=100.0,
    ),
    Key(
        "local_contact",
        "bool",
        True,
        doc="indirect_robust: place the wall by the measured gap at the control rate "
        "(controllers/local_contact.py) instead of the VE's held sample.",
    ),
)

FORCE_SPAN = 1e3  # F̂ stays within [F0 / FORCE_SPAN, F0 · FORCE_SPAN]


class IndirectRobust(Controller):
    """The force-free penetration servo; see the module docstring for the law."""

    name = "indirect_robust"
    PARAMETERS = PARAMETERS
    reads_device_arrays = True  # G (and C): shaft rates from the encoder velocity, reference forces

    def reset(self) -> None:
        p = self.params
        dev = self.device
        tau = dev.brake_time_constant_s
        self.ratio = p.depth_ratio
        self.force0_fixed = p.initial_force_N
        self.force0_N = p.initial_force_N if p.initial_force_N > 0.0 else 1.0
        self.integral_time_s = p.integral_time_ratio * tau
        self.gain = p.depth_gain
        self.derivative_time_s = p.derivative_time_ratio * tau
        cutoff = p.rate_filter_ratio / (2.0 * math.pi * tau)
        self.rate = FilteredDifference(self.dt_s, cutoff)
        self.rate_x = FilteredDifference(self.dt_s, cutoff)
        self.rate_y = FilteredDifference(self.dt_s, cutoff)
        self._G_rows: list = [[1.0, 0.0], [0.0, 1.0]]  # this tick's G as floats (`_shaft_rates`)
        self.stuck_ratio = p.stuck_rate_ratio
        self.stuck = False
        self.phase = 0  # 0: before contact, 1: first contact at α = 1, 2: servo
        self.depth_peak_m = 0.0
        self.tick = self.peak_tick = 0
        self.depth_ref_m = 0.0
        self._set_force(self.force0_N)
        self.value = 1.0
        self.stiffness_force_N = p.stiffness_force_N
        self.select = p.select_brake
        self.min_share = p.min_normal_share
        self.reengage = p.reengage_rate_ratio
        self.local = p.local_contact
        self.k_wall = dev.wall_stiffness_N_per_m
        self.vel_x = self.vel_y = 0.0
        self.released = [False, False]
        self.holding = -1  # the brake holding the wall alone (-1: none)
        self.armed = False  # the servo has held δ ≤ δ_ref while the handle slid
        self.pushed_in = False  # armed and deeper than δ_peak: the hand pushes it in
        self.contact = False
        self.fd_x = self.fd_y = 0.0
        self.saturated_force_N = 0.0

    def _set_force(self, force_N: float) -> None:
        self.force0_N = force_N
        self.log_force = math.log(force_N)
        self.log_low = self.log_force - math.log(FORCE_SPAN)
        self.log_high = self.log_force + math.log(FORCE_SPAN)
        self.force_N = force_N

    @property
    def reshapes_desired_force(self) -> bool:
        """Whether the law may ask for other than Fd (an α-only policy cannot reproduce it): the
        brake choice, or the wall at the control rate."""
        return self.select or self.local

    def _wall(self, s: ControlState) -> None:
        if self.local:
            self.fd_x, self.fd_y, self.contact = wall_at_control_rate(s, self.k_wall)
        else:
            self.fd_x, self.fd_y, self.contact = s.fd_x, s.fd_y, s.in_wall

    def _shaft_rates(self, s: ControlState) -> list[float]:
        """θ̇B from the encoder handle velocity: θ̇B = C J⁻¹ v with J = G C."""
        G, C = s.G, s.coupling
        m = s.n_brakes  # G is (2, m)
        if m == 2:
            rows = self._G_rows = G.tolist()  # floats: the arithmetic of G's own float64s
            (g11, g12), (g21, g22) = rows
            det = g11 * g22 - g12 * g21
            if det == 0.0:
                return [math.inf, math.inf]
            vx, vy = self.vel_x, self.vel_y
            return [(g22 * vx - g12 * vy) / det, (-g21 * vx + g11 * vy) / det]
        # m > 2: J = G C (G = J C⁺, C⁺ C = I), q̇ = J⁻¹ v by Cramer's rule, θ̇B = C q̇, in floats
        # (a 2 × 2 solve through numpy cost more than the rest of the law's tick). A singular J
        # gives infinite rates, as for m = 2 (np.linalg.solve used to stop the run there).
        g1, g2 = G.tolist()
        c = C.tolist()
        j11 = j12 = j21 = j22 = 0.0
        for a, b, (c1, c2) in zip(g1, g2, c):
            j11 += a * c1
            j12 += a * c2
            j21 += b * c1
            j22 += b * c2
        det = j11 * j22 - j12 * j21
        if det == 0.0:
            return [math.inf] * m
        vx, vy = self.vel_x, self.vel_y
        qd1, qd2 = (j22 * vx - j12 * vy) / det, (j11 * vy - j21 * vx) / det
        return [c1 * qd1 + c2 * qd2 for c1, c2 in c]

    def desired_force(self, s: ControlState) -> tuple[float, float]:
        """Runs the servo (α for this tick) and returns the force to constrain (the brake choice)."""
        self.value = self.servo_alpha(s)
        fdx, fdy = self.fd_x, self.fd_y
        if not self.select or self.phase < 2 or not self.contact or s.n_brakes != 2:
            self.released = [False, False]
            self.holding = -1
            return fdx, fdy
        G = self._G_rows  # this tick's G as floats (`_shaft_rates`, run by the servo above)
        (g11, g12), (g21, g22) = G
        det = g11 * g22 - g12 * g21
        if det == 0.0:
            return fdx, fdy
        # columns of G^-T: R1 = (g22, -g12)/det, R2 = (-g21, g11)/det
        R = ((g22 / det, -g12 / det), (-g21 / det, g11 / det))
        # Shaft rates from the encoder handle velocity, θ̇B = G⁻¹ v (not the noisy estimate).
        w = self.shaft_rates
        thr = s.stick_threshold_rad_per_s
        hand = (g11 * s.fh_x + g21 * s.fh_y, g12 * s.fh_x + g22 * s.fh_y)  # Gᵀ Fh (signs only)
        signs = []
        for i in range(2):
            wi = w[i]
            ref = wi if abs(wi) > thr else hand[i]
            signs.append(-1.0 if ref >= 0.0 else 1.0)
            if self.released[i] and abs(wi) > self.reengage * thr:
                self.released[i] = False
        nx, ny = s.nd_x, s.nd_y
        fd = math.hypot(fdx, fdy)
        for j in range(2):
            i = 1 - j
            if not (abs(w[j]) <= thr or self.released[j]):
                continue
            ax, ay = signs[i] * R[i][0], signs[i] * R[i][1]
            an = ax * nx + ay * ny
            # Released, shaft j turns the way the hand's torque on it points, moving the handle
            # along sign((Gᵀ Fh)_j) G e_j, a line on which brake i does no work. While the hand
            # pushes the handle in (past δ_peak), do not release into the wall.
            inward = hand[j] * (G[0][j] * nx + G[1][j] * ny) < 0.0
            if self.pushed_in and inward and not self.released[j]:
                continue
            if an >= self.min_share * math.hypot(ax, ay):
                self.released[j] = True
                self.holding = i
                return fd * ax / an, fd * ay / an
            self.released[j] = False
        self.holding = -1
        return fdx, fdy

    def alpha(self, s: ControlState) -> float:
        """α of this tick, computed by `desired_force` (the runners call it first)."""
        if self.phase == 1:
            # The normal force the brakes can display along Fc at their torque limit.
            worst = most_loaded_brake_torque(s)
            fc_n = s.fc_x * s.nd_x + s.fc_y * s.nd_y
            if worst > 0.0 and fc_n > 0.0:
                self.saturated_force_N = self.device.brake_max_torque_N_m * fc_n / worst
        return self.value

    def servo_alpha(self, s: ControlState) -> float:
        """The depth servo: α = min(1, F_n / |Fd|), updating its state (one call per tick; it
        places the wall first, so a subclass may call it alone)."""
        self._wall(s)
        depth = -s.gap_m
        depth_rate = self.rate.update(depth)
        self.vel_x = self.rate_x.update(s.x_meas_m)
        self.vel_y = self.rate_y.update(s.y_meas_m)
        self.shaft_rates = self._shaft_rates(s)
        threshold = s.stick_threshold_rad_per_s
        limit = self.stuck_ratio * threshold
        rates = self.shaft_rates
        if len(rates) == 2:
            stuck = abs(rates[0]) <= limit and abs(rates[1]) <= limit
        else:
            stuck = all(abs(w) <= limit for w in rates)
        if self.phase == 0:
            if depth > 0.0 and self.contact:
                self.phase = 1
            else:
                return 1.0
        if self.phase == 1:
            if depth > self.depth_peak_m:
                self.depth_peak_m = depth
                self.peak_tick = self.tick
            # The handle has stopped sinking: δ̇ ≤ 0, or no new deepest sample for one count at
            # the stick threshold (a handle held by both brakes sits still, and the filtered δ̇
            # only decays to 0).
            # A shaft at the stick threshold turns one encoder count in q / ω_s.
            hold_s = self.device.encoder_quantum_rad / threshold if threshold > 0.0 else 0.0
            still = (self.tick - self.peak_tick) * self.dt_s >= hold_s
            self.tick += 1
            if (depth_rate > 0.0 and not still) or self.depth_peak_m <= 0.0:
                return 1.0
            self.phase = 2
            self.depth_ref_m = self.ratio * self.depth_peak_m
            if self.force0_fixed <= 0.0 and self.saturated_force_N > 0.0:
                self._set_force(self.saturated_force_N)
        ref = self.depth_ref_m
        e = (depth - ref) / ref
        # A handle held still by the brakes cannot be pushed back out by more force (a brake
        # only resists): with it stuck, the integral runs as if the handle were at the surface
        # (e = −1), so F̂ falls until a brake slips and the hand slides the handle on.
        self.stuck = stuck
        if not self.stuck and depth <= ref:
            self.armed = True
        # Once the servo has held δ_ref with the handle sliding, deeper than the first contact's
        # peak is the hand pushing harder than the wall at α = 1 let it (module docstring).
        self.pushed_in = self.armed and depth > self.depth_peak_m
        if self.stuck:
            if not self.pushed_in:
                drive = -1.0
            elif math.exp(self.log_force) < self.stiffness_force_N:  # F̂ before this update
                drive = e
            else:
                drive = 0.0
        elif e * depth_rate < 0.0:
            drive = 0.0
        else:
            drive = e
        log_force = self.log_force + self.dt_s * drive / self.integral_time_s
        # min(log_high, max(log_low, ·)) as comparisons (the same float, a NaN included)
        log_force = log_force if log_force > self.log_low else self.log_low
        self.log_force = log_force if log_force < self.log_high else self.log_high
        force_hat = math.exp(self.log_force)
        corr = self.gain * e + self.derivative_time_s * depth_rate / ref
        if corr > 0.0 and force_hat < self.stiffness_force_N:
            # sinking resisted at least with the stiffness of F_s (F̂ may have collapsed)
            force = force_hat + self.stiffness_force_N * corr
        else:
            shape = 1.0 + corr
            force = force_hat * shape if shape > 0.0 else 0.0
        self.force_N = force
        fd = math.hypot(self.fd_x, self.fd_y)
        if fd <= 0.0:
            return self.value  # no displayable force: α has no effect, hold it
        self.value = force / fd if force < fd else 1.0
        return self.value

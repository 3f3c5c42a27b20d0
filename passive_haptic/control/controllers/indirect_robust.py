r"""`indirect_robust`: a force-free penetration servo through α (an *extension*, not the paper's).

The paper's §6 leaves open "a robust design of the indirect method on the noise". Like `indirect`
this law uses no F/T magnitude: the only hand-force information it gets is the stick-mode sign
of the hand torques, through the passive constraint that makes Fc. Unlike `indirect` (Eq. 24) it
does not read the noisy velocity estimate G θ̇B either. It reads the penetration the quantized
encoders give every control tick, δ(k) = −n·(x_meas(k) − p0) (`-ControlState.gap_m`),
and its rate δ̇ from a `passive_haptic.velocity` estimator run on δ; the handle velocity v from
the same filtered difference on the encoder position (x_meas, y_meas), and from it the shaft
rates θ̇B = G⁻¹ v its brake choice needs. Encoder quantization at the handle is about 0.3 µm, so
these carry almost no noise; `device.velocity_noise_rad_per_s` is added to the shaft-rate
estimate, which this law never reads (the passive constraint, Eq. 1, still does).

What it knows about how hard the hand pushes: the depth. A brake can only resist motion, but a
slipping brake 2 that makes more normal force than the hand pushes with moves the handle out,
one that makes less lets it sink. So hold δ at a reference depth, and the normal force that
holds it *is* the hand's normal push, learned without a force sensor.

The law, along the wall normal n (δ inward positive):

    phase 1 (first contact):  α = 1 until the handle stops sinking (δ̇ ≤ 0 after δ > 0), then
                              δ_ref = ρ · δ_peak (δ_peak the first contact's deepest sample),
                              F̂ = F0.
    phase 2 (servo):          e = (δ − δ_ref) / δ_ref,   ė = δ̇ / δ_ref,
                              ln F̂(k) = ln F̂(k−1) + Δt · e / T_i        (multiplicative integral)
                              c = κ_p e + T_d ė                         (P and D, relative)
                              F_n(k) = F̂ + F_s c          if c > 0 and F̂ < F_s,
                                       F̂ · max(0, 1 + c)  otherwise
                              α(k)   = min(1, F_n / |Fd|)
                              (a handle held still, |v| < v_s: ln F̂ driven by e = −1 instead,
                              at any depth: the anti-jam release below, unless pushed in)
    pushed in:                armed (once δ ≤ δ_ref with |v| ≥ v_s: the servo has held its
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
to F̂, so none is in newtons: the loop behaves the same for a 1 N and a 4 N push. The integral
runs on ln F̂ so F̂ stays positive and adapts by the same factor per error at any force level.
The one force in newtons is the floor F_s (`stiffness_force_N`, 3 N, the paper's bound on the
hand's push): while the handle sinks past δ_ref (c > 0) the P and D terms act at least with
F_s, so after a long release has taken F̂ far below the hand's push (measured: 0.15 N against
a 2 N push, −5°) the wall still resists with stiffness κ_p F_s / δ_ref (≈ 6 N/mm at
δ_ref = 0.7 mm) instead of κ_p F̂ / δ_ref. F_s = 0 is the law without the floor, bit for bit.
With κ_p ≥ 1 the commanded force reaches 0 before the handle reaches the surface (e = −1), so a
handle drifting out is released, and the hand pushes it back in: the law never throws it out.
F̂ is bounded to [F0 · 1e−3, F0 · 1e3] (`force_span`), so a long stall cannot wind it up.

Anti-jam release (a handle the brakes hold still, encoder speed < `stuck_speed_m_per_s`): the
integral is driven as if the handle were at the surface (e = −1), so F̂ falls by e per T_i, *at
any depth*. An earlier version released only while δ ≤ δ_peak; the first contact creeps a few µm
past its recorded peak (brake lag), which disabled the release for good, and F̂ then wound up to
1000 F0 with both brakes stuck 0.2–1.5 s (wall turned −8°, 50 Hz). The release cannot let the
wall go: it lowers F̂ only, and the proportional term 1 + κ_p e still raises F_n with depth.

Why the brake choice: on a wall turned toward the arm (−5° … −12°) the slide needs brake 2's
shaft nearly still or reversing (docs/tilted_walls.md); with Fd both brakes are asked for torque,
the stalled brake 2 then holds, the handle moves on brake 1's free line into the wall, and the
servo answers with more force (re-entries, and at −12° an active Fc: passivity −3.6 J). Releasing
the stalled brake when the other one alone can push outward removes that hold; c_min = 0.05
bounds the force brake i alone is asked for, |F| = F_n |a_i| / (a_i·n) ≤ 20 F_n, when a_i is
almost tangential (drag along the slide), and below it the law falls back to Fd (the stalled
brake may then hold: that is the only passive way left to resist sinking). The hysteresis ρ_r = 2 stops a shaft hovering at the
threshold from switching the brake every tick. Like the stick-mode signs themselves, the choice
reads only signs of Fh, never its magnitude (scaling Fh leaves α and Fc unchanged). The stall
test uses the encoder shaft rates G⁻¹ v, not the estimate: with 0.1–0.3 rad/s of velocity noise
against ω_s = 0.05 rad/s the estimate made the choice random (brake 2 stuck 0.21–0.29 of
contact on plain_wall_50hz, seeds 0–5, against 0.13–0.19 with encoder rates). With more than
two brakes (`sim/core.py`) or `select_brake = false` the law asks for Fd, as before.

Why "pushed in" (suite `square_corners`): at the corner the hand, heading round it, pulls the
handle normal into the face it slid on (≈ 3 N along −n, VE normal unchanged). Held still between
creeps, without force magnitudes this looked like a jam: the release kept F̂ near the hand's push
and the choice released brake 1, whose shaft the hand then turned along G e_1, a line with an
inward component on which brake 2 does no work (−x, +y: max depth 6.1–6.6 mm, slide reversed).
The two cases differ in what came before: a plane jam (−5°, 50 Hz) is the first contact itself,
creeping 0.1–0.15 mm past its recorded peak while held, before the servo ever slid at δ_ref; in
the corner the handle had slid 27 mm at δ_ref and then went deeper than δ_peak, the depth the
wall at α = 1 stopped the hand at. So both rules act only once armed and past δ_peak: no number
beyond the law's own δ_ref, δ_peak and F_s (F̂ grows, held, only up to the bound on the hand's
push: uncapped, it wound up and threw the five-bar's corner out, 9–11 entries, W down to −46 J;
capped, 1 entry, W ≥ 0, arm corner unchanged). Either rule alone does not keep the corner (measured: no
release only, 6.1–6.5 mm; no inward release at any depth only, 2.8 mm; both, 1.18–1.19 mm;
none 1.44 mm).
See docs/indirect_robust_robustness.md.

Why δ_ref = ρ δ_peak: the first contact's depth is set by the virtual environment's hold and
the brake's lag (claim 5), the same for every law that starts at α = 1, including no control;
ρ < 1 keeps the servoed depth below what no control reaches, so the wall stays a wall
(issue 10 §3), with no depth constant tuned to one scenario.

Passivity (the common observer along n_d): W gains α|Fd|·δ̇ Δt while sinking. The first contact
at α = 1 stores ≈ ½ k δ_peak² (several J at k = 1e7 N/m); afterwards |F_n| is of the order of
the hand's push (≈ 1 N) and δ moves by fractions of a millimetre, so the energy the servo moves
in and out (≈ 1e-4 J per excursion) stays far inside that store.

Keys ([controller]): `depth_ratio` (ρ), `initial_force_N` (F0), `integral_time_s` (T_i),
`depth_gain` (κ_p), `derivative_time_s` (T_d), `stuck_speed_m_per_s` (v_s),
`depth_rate_filter_hz` (cut-off of the δ̇ estimate), `stiffness_force_N` (F_s),
`encoder_rate_filter_hz` (cut-off of the v estimate), `select_brake`, `min_normal_share`
(c_min), `reengage_rate_ratio` (ρ_r). Defaults and why: see PARAMETERS.
"""

from __future__ import annotations

import math

from passive_haptic.control.controllers.base import Controller, ControlState
from passive_haptic.scenario.schema import Key
from passive_haptic.device.velocity import FilteredDifference

PARAMETERS = (
    Key(
        "depth_ratio",
        "float",
        0.6,
        doc="indirect_robust: δ_ref = ratio × the first contact's deepest penetration "
        "(below 1 keeps the servoed depth shallower than no control's).",
        low=0.0,
        high=1.0,
        low_open=True,
    ),
    Key(
        "initial_force_N",
        "float",
        3.0,
        doc="indirect_robust: F̂ when the servo starts: a bound on the hand's normal push (the "
        "paper's 'under about 3 N'), so the brake first holds, and the anti-jam release "
        "lowers F̂ (e-fold per integral_time_s) until the handle slides.",
        low=0.0,
        high=1e3,
        low_open=True,
    ),
    Key(
        "integral_time_s",
        "float",
        0.05,
        doc="indirect_robust: T_i of the multiplicative integral on ln F̂.",
        low=0.0,
        high=100.0,
        low_open=True,
    ),
    Key(
        "depth_gain",
        "float",
        1.5,
        doc="indirect_robust: κ_p, relative normal stiffness (F_n = F̂ (1 + κ_p e + …)); ≥ 1 "
        "releases the brake before the handle reaches the surface.",
        low=0.0,
        high=1e3,
    ),
    Key(
        "derivative_time_s",
        "float",
        0.01,
        doc="indirect_robust: T_d, relative normal damping on δ̇ / δ_ref.",
        low=0.0,
        high=10.0,
    ),
    Key(
        "stuck_speed_m_per_s",
        "float",
        0.002,
        doc="indirect_robust: a handle slower than this (encoder positions, filtered) is held "
        "by the brakes; F̂ then falls as if at the surface (anti-jam). The slide moves at "
        "20–40 mm/s; 2 mm/s is a tenth of the slowest.",
        low=0.0,
        high=10.0,
    ),
    Key(
        "depth_rate_filter_hz",
        "float",
        30.0,
        doc="indirect_robust: cut-off of the first-order low-pass on the backward difference "
        "of the encoder penetration δ (the δ̇ the law damps with).",
        low=0.0,
        high=1e5,
        low_open=True,
    ),
    Key(
        "stiffness_force_N",
        "float",
        3.0,
        doc="indirect_robust: F_s, the least force scale of the P and D terms while they push "
        "out (F_n = F̂ + max(F̂, F_s)(κ_p e + T_d ė) for a positive correction), so a handle "
        "whose F̂ a long stall released is still held against sinking. The paper's bound on "
        "the hand's push (3 N); 0: the terms scale with F̂ alone (the law before).",
        low=0.0,
        high=1e3,
    ),
    Key(
        "encoder_rate_filter_hz",
        "float",
        30.0,
        doc="indirect_robust: cut-off of the first-order low-pass on the backward difference "
        "of the encoder handle position (the handle speed of the stuck test, and the shaft "
        "rates G⁻¹ v of the brake choice).",
        low=0.0,
        high=1e5,
        low_open=True,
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
)

# A handle sinking at 0.06 mm/s or more reaches a new encoder count (≈ 0.3 µm of δ) within this;
# slower than that, the first contact is over.
PEAK_HOLD_S = 0.005
FORCE_SPAN = 1e3  # F̂ stays within [F0 / FORCE_SPAN, F0 · FORCE_SPAN]


class IndirectRobust(Controller):
    """The force-free penetration servo; see the module docstring for the law."""

    name = "indirect_robust"
    PARAMETERS = PARAMETERS
    reads_device_arrays = True  # the brake choice reads θ̇B and G

    def reset(self) -> None:
        p = self.params
        self.ratio = p.depth_ratio
        self.force0_N = p.initial_force_N
        self.integral_time_s = p.integral_time_s
        self.gain = p.depth_gain
        self.derivative_time_s = p.derivative_time_s
        self.rate = FilteredDifference(self.dt_s, p.depth_rate_filter_hz)
        self.rate_x = FilteredDifference(self.dt_s, p.encoder_rate_filter_hz)
        self.rate_y = FilteredDifference(self.dt_s, p.encoder_rate_filter_hz)
        self.stuck_speed = p.stuck_speed_m_per_s
        self.stuck = False
        self.phase = 0  # 0: before contact, 1: first contact at α = 1, 2: servo
        self.depth_peak_m = 0.0
        self.tick = self.peak_tick = 0
        self.depth_ref_m = 0.0
        self.log_force = math.log(self.force0_N)
        self.log_low = self.log_force - math.log(FORCE_SPAN)
        self.log_high = self.log_force + math.log(FORCE_SPAN)
        self.force_N = self.force0_N
        self.value = 1.0
        self.stiffness_force_N = p.stiffness_force_N
        self.select = p.select_brake
        self.min_share = p.min_normal_share
        self.reengage = p.reengage_rate_ratio
        self.vel_x = self.vel_y = 0.0
        self.released = [False, False]
        self.holding = -1  # the brake holding the wall alone (-1: none)
        self.armed = False  # the servo has held δ ≤ δ_ref while the handle slid
        self.pushed_in = False  # armed and deeper than δ_peak: the hand pushes it in

    @property
    def reshapes_desired_force(self) -> bool:
        """Whether the law may ask for other than Fd (an α-only policy cannot reproduce it)."""
        return self.select

    def desired_force(self, s: ControlState) -> tuple[float, float]:
        """Runs the servo (α for this tick) and returns the force to constrain (the brake choice)."""
        self.value = self.servo_alpha(s)
        fdx, fdy = s.fd_x, s.fd_y
        if not self.select or self.phase < 2 or not s.in_wall or s.G.shape != (2, 2):
            self.released = [False, False]
            self.holding = -1
            return fdx, fdy
        G = s.G
        g11, g12, g21, g22 = G[0, 0], G[0, 1], G[1, 0], G[1, 1]
        det = g11 * g22 - g12 * g21
        if det == 0.0:
            return fdx, fdy
        # columns of G^-T: R1 = (g22, -g12)/det, R2 = (-g21, g11)/det
        R = ((g22 / det, -g12 / det), (-g21 / det, g11 / det))
        # Shaft rates from the encoder handle velocity, θ̇B = G⁻¹ v (not the noisy estimate).
        vx, vy = self.vel_x, self.vel_y
        w = ((g22 * vx - g12 * vy) / det, (-g21 * vx + g11 * vy) / det)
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
            inward = hand[j] * (G[0, j] * nx + G[1, j] * ny) < 0.0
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
        return self.value

    def servo_alpha(self, s: ControlState) -> float:
        """The depth servo: α = min(1, F_n / |Fd|), updating its state (one call per tick)."""
        depth = -s.gap_m
        depth_rate = self.rate.update(depth)
        self.vel_x = self.rate_x.update(s.x_meas_m)
        self.vel_y = self.rate_y.update(s.y_meas_m)
        speed = math.hypot(self.vel_x, self.vel_y)
        if self.phase == 0:
            if depth > 0.0 and s.in_wall:
                self.phase = 1
            else:
                return 1.0
        if self.phase == 1:
            if depth > self.depth_peak_m:
                self.depth_peak_m = depth
                self.peak_tick = self.tick
            # The handle has stopped sinking: δ̇ ≤ 0, or no new deepest sample for PEAK_HOLD_S
            # (a handle held by both brakes sits still, and the filtered δ̇ only decays to 0).
            still = (self.tick - self.peak_tick) * self.dt_s >= PEAK_HOLD_S
            self.tick += 1
            if (depth_rate > 0.0 and not still) or self.depth_peak_m <= 0.0:
                return 1.0
            self.phase = 2
            self.depth_ref_m = self.ratio * self.depth_peak_m
        ref = self.depth_ref_m
        e = (depth - ref) / ref
        # A handle held still by the brakes cannot be pushed back out by more force (a brake
        # only resists): with it stuck, the integral runs as if the handle were at the surface
        # (e = −1), so F̂ falls until a brake slips and the hand slides the handle on.
        self.stuck = speed < self.stuck_speed
        if not self.stuck and depth <= ref:
            self.armed = True
        # Once the servo has held δ_ref with the handle sliding, deeper than the first contact's
        # peak is the hand pushing harder than the wall at α = 1 let it (module docstring).
        self.pushed_in = self.armed and depth > self.depth_peak_m
        # Conditional integration: while δ already moves toward δ_ref (e · δ̇ < 0) the error is
        # being corrected, and more force would only wind up (a stuck brake 2 moves the
        # handle out at its own pace; more torque does not speed that up, it keeps it stuck).
        # At any depth (module docstring: the first contact creeps past its recorded peak).
        force_hat_N = math.exp(self.log_force)
        if self.stuck:
            # Pushed in, held still is the hand pressing, not a jam: no release; F̂ still
            # grows (e > 0) up to F_s, the bound on the hand's push, and no further (winding
            # it past that threw the five-bar's corner out: 9-11 entries, W down to -46 J).
            if not self.pushed_in:
                drive = -1.0
            elif force_hat_N < self.stiffness_force_N:
                drive = e
            else:
                drive = 0.0
        elif e * depth_rate < 0.0:
            drive = 0.0
        else:
            drive = e
        log_force = self.log_force + self.dt_s * drive / self.integral_time_s
        self.log_force = min(self.log_high, max(self.log_low, log_force))
        force_hat = math.exp(self.log_force)
        corr = self.gain * e + self.derivative_time_s * depth_rate / ref
        if corr > 0.0 and force_hat < self.stiffness_force_N:
            # sinking resisted at least with the stiffness of F_s (F̂ may have collapsed)
            force = force_hat + self.stiffness_force_N * corr
        else:
            shape = 1.0 + corr
            force = force_hat * shape if shape > 0.0 else 0.0
        self.force_N = force
        fd = math.hypot(s.fd_x, s.fd_y)
        if fd <= 0.0:
            return self.value  # no displayable force: α has no effect, hold it
        self.value = force / fd if force < fd else 1.0
        return self.value

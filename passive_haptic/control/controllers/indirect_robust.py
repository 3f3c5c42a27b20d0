r"""`indirect_robust`: a force-free penetration servo through α (an *extension*, not the paper's).

The paper's §6 leaves open "a robust design of the indirect method on the noise". Like `indirect`
this law uses no F/T magnitude: the only hand-force information it gets is the stick-mode sign
of the hand torques, through the passive constraint that makes Fc. Unlike `indirect` (Eq. 24) it
does not read the noisy velocity estimate G θ̇B either. It reads the penetration the quantized
encoders give every control tick, δ(k) = −n·(x_meas(k) − p0) (`-ControlState.gap_m`),
and its rate δ̇ from a `passive_haptic.velocity` estimator run on δ. Encoder quantization at the
handle is about 0.3 µm, so δ carries almost no noise; `device.velocity_noise_rad_per_s` is added
to the shaft-rate estimate, which this law never reads.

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
                              F_n(k) = F̂(k) · max(0, 1 + κ_p e + T_d ė)  (P and D, scaled by F̂)
                              α(k)   = min(1, F_n / |Fd|)

Fc' = α Fc then has the normal component α|Fd| = F_n (region I and II scaling both keep
Fc·n̂_d = |Fd|), so F_n is the normal force the law asks the brakes for. Every gain is relative
to F̂, so none is in newtons: the loop behaves the same for a 1 N and a 4 N push. The integral
runs on ln F̂ so F̂ stays positive and adapts by the same factor per error at any force level.
With κ_p ≥ 1 the commanded force reaches 0 before the handle reaches the surface (e = −1), so a
handle drifting out is released, and the hand pushes it back in: the law never throws it out.
F̂ is bounded to [F0 · 1e−3, F0 · 1e3] (`force_span`), so a long stall cannot wind it up.

Why δ_ref = ρ δ_peak: the first contact's depth is set by the virtual environment's hold and
the brake's lag (claim 5), the same for every law that starts at α = 1, including no control;
ρ < 1 keeps the servoed depth below what no control reaches, so the wall stays a wall
(issue 10 §3), with no depth constant tuned to one scenario.

Passivity (the common observer along n_d): W gains α|Fd|·δ̇ Δt while sinking. The first contact
at α = 1 stores ≈ ½ k δ_peak² (several J at k = 1e7 N/m); afterwards |F_n| is of the order of
the hand's push (≈ 1 N) and δ moves by fractions of a millimetre, so the energy the servo moves
in and out (≈ 1e-4 J per excursion) stays far inside that store.

Keys ([controller]): `depth_ratio` (ρ), `initial_force_N` (F0), `integral_time_s` (T_i),
`depth_gain` (κ_p), `derivative_time_s` (T_d), `depth_rate_filter_hz` (cut-off of the δ̇
estimate). Defaults and why: see PARAMETERS.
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
)

# A handle sinking at 0.06 mm/s or more reaches a new encoder count (≈ 0.3 µm of δ) within this;
# slower than that, the first contact is over.
PEAK_HOLD_S = 0.005
RELEASE_DEPTH_RATIO = 1.0  # release a stuck handle only while no deeper than the first contact
FORCE_SPAN = 1e3  # F̂ stays within [F0 / FORCE_SPAN, F0 · FORCE_SPAN]


class IndirectRobust(Controller):
    """The force-free penetration servo; see the module docstring for the law."""

    name = "indirect_robust"
    PARAMETERS = PARAMETERS
    release_depth_ratio = RELEASE_DEPTH_RATIO  # a subclass may release deeper (brake_select)

    def reset(self) -> None:
        p = self.params
        self.ratio = p.depth_ratio
        self.force0_N = p.initial_force_N
        self.integral_time_s = p.integral_time_s
        self.gain = p.depth_gain
        self.derivative_time_s = p.derivative_time_s
        self.rate = FilteredDifference(self.dt_s, p.depth_rate_filter_hz)
        self.rate_x = FilteredDifference(self.dt_s, p.depth_rate_filter_hz)
        self.rate_y = FilteredDifference(self.dt_s, p.depth_rate_filter_hz)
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

    def alpha(self, s: ControlState) -> float:
        depth = -s.gap_m
        depth_rate = self.rate.update(depth)
        speed = math.hypot(self.rate_x.update(s.x_meas_m), self.rate_y.update(s.y_meas_m))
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
        # Conditional integration: while δ already moves toward δ_ref (e · δ̇ < 0) the error is
        # being corrected, and more force would only wind up (a stuck brake 2 moves the
        # handle out at its own pace; more torque does not speed that up, it keeps it stuck).
        # Deeper than the first contact, a stuck handle is held (no release): the wall must
        # stay a wall, even at the cost of a jam.
        if self.stuck and depth <= self.release_depth_ratio * self.depth_peak_m:
            drive = -1.0
        elif e * depth_rate < 0.0:
            drive = 0.0
        else:
            drive = e
        log_force = self.log_force + self.dt_s * drive / self.integral_time_s
        self.log_force = min(self.log_high, max(self.log_low, log_force))
        force_hat = math.exp(self.log_force)
        shape = 1.0 + self.gain * e + self.derivative_time_s * depth_rate / ref
        force = force_hat * shape if shape > 0.0 else 0.0
        self.force_N = force
        fd = math.hypot(s.fd_x, s.fd_y)
        if fd <= 0.0:
            return self.value  # no displayable force: α has no effect, hold it
        self.value = force / fd if force < fd else 1.0
        return self.value

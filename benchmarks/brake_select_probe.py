r"""Probe `brake_select`: indirect_robust's depth servo with the brake chosen per tick.

A research probe for issue 10's tilted walls, not a built-in controller: it is registered only
by the benchmarks that import this module (`register()`), and it does not meet the goals on the
walls turned toward −8° either (docs/findings/tilted_walls.md: a bound given no control's first contact,
not a proof that no passive law can).

The law, per control tick in contact (phase 2 of `indirect_robust`, whose servo gives the normal
force F_n ≥ 0 the brakes should make, from the encoder depth alone):

  * allowed sign of brake i (Eq. 1): s_i = −sign(θ̇B_i) slipping, −sign((Gᵀ Fh)_i) stuck;
    its allowed force direction a_i = s_i R_i, R_i = G⁻ᵀ e_i;
  * brake j *stalled* (|θ̇B_j| ≤ the stick threshold; once released it stays released until
    |θ̇B_j| > `reengage_rate_ratio` × threshold): if the other brake's a_i points outward by at
    least `min_normal_share` (a_i·n ≥ c_min |a_i|), display F = F_n a_i / (a_i·n), i.e. brake i
    alone with normal component F_n (Gᵀ F has a zero j-th entry, so brake j is released);
  * otherwise F = F_n n, which the passive constraint and region-II scaling turn into what
    `indirect_robust` displays (its Fc·n = F_n).

And, unlike `indirect_robust`, a handle held still by the brakes is released (F̂ falls) at any
depth (`release_depth_ratio = inf`): the first contact's creep of a few µm past the recorded peak
otherwise disables the release and winds F̂ up to 1000 F0 (measured: −8°, 50 Hz, seed 0: both
brakes stuck 0.2–1.5 s).

α = 1 (the magnitude is in the shaped force). Brake energy ≤ 0 holds by construction (brakes).
"""

from __future__ import annotations

import math

from passive_haptic.control.controllers import register
from passive_haptic.control.controllers.base import ControlState
from passive_haptic.control.controllers.indirect_robust import PARAMETERS as SERVO_PARAMETERS
from passive_haptic.control.controllers.indirect_robust import IndirectRobust
from passive_haptic.scenario.schema import Key

# indirect_robust now carries min_normal_share and reengage_rate_ratio itself (its brake choice
# is this probe's); the probes keep their own docs for them.
_OWN = ("min_normal_share", "reengage_rate_ratio")
SERVO_PARAMETERS = tuple(k for k in SERVO_PARAMETERS if k.name not in _OWN)

PARAMETERS = SERVO_PARAMETERS + (
    Key(
        "min_normal_share",
        "float",
        0.05,
        doc="brake_select: a brake may hold the wall alone only while its allowed force points "
        "at least this far along the outward normal (cosine).",
        low=0.0,
        high=1.0,
        low_open=True,
    ),
    Key(
        "reengage_rate_ratio",
        "float",
        2.0,
        doc="brake_select: a released stalled brake re-engages once its shaft turns faster "
        "than this × the stick threshold.",
        low=1.0,
        high=100.0,
    ),
)


class BrakeSelect(IndirectRobust):
    """See the module docstring."""

    name = "brake_select"
    PARAMETERS = PARAMETERS
    reads_device_arrays = True

    def reset(self) -> None:
        super().reset()
        self.min_share = self.params.min_normal_share
        self.reengage = self.params.reengage_rate_ratio
        self.released = [False, False]
        self.holding = -1

    def desired_force(self, s: ControlState) -> tuple[float, float]:
        a = IndirectRobust.servo_alpha(self, s)
        fdx, fdy = s.fd_x, s.fd_y
        if self.phase < 2 or not s.in_wall:
            self.released = [False, False]
            self.holding = -1
            return fdx, fdy
        fd = math.hypot(fdx, fdy)
        f_n = a * fd
        nx, ny = s.nd_x, s.nd_y
        G = s.G
        g11, g12, g21, g22 = G[0, 0], G[0, 1], G[1, 0], G[1, 1]
        det = g11 * g22 - g12 * g21
        # columns of G^-T: R1 = ( g22, -g12)/det, R2 = (-g21, g11)/det
        R = ((g22 / det, -g12 / det), (-g21 / det, g11 / det))
        w = s.shaft_rate_rad_per_s
        thr = s.stick_threshold_rad_per_s
        th = (g11 * s.fh_x + g21 * s.fh_y, g12 * s.fh_x + g22 * s.fh_y)
        signs = []
        for i in range(2):
            wi = w[i]
            ref = wi if abs(wi) > thr else th[i]
            signs.append(-1.0 if ref >= 0.0 else 1.0)
            if self.released[i] and abs(wi) > self.reengage * thr:
                self.released[i] = False
        holding = -1
        for j in range(2):
            i = 1 - j
            stalled = abs(w[j]) <= thr or self.released[j]
            if not stalled:
                continue
            ax, ay = signs[i] * R[i][0], signs[i] * R[i][1]
            an = ax * nx + ay * ny
            if an >= self.min_share * math.hypot(ax, ay):
                holding = i
                self.released[j] = True
                self.holding = i
                return f_n * ax / an, f_n * ay / an
            self.released[j] = False
        self.holding = holding
        return f_n * nx, f_n * ny

    def alpha(self, s: ControlState) -> float:
        return 1.0


register(BrakeSelect)


HOLD_PARAMETERS = SERVO_PARAMETERS + (
    Key(
        "hold_margin",
        "float",
        0.8,
        doc="brake_hold: brake i takes the wall alone once the hand's normal push is below "
        "this × r_i × its tangential push (r_i = a_i·n / −a_i·t̂); it gives it back above "
        "r_i × that push (hysteresis).",
        low=0.0,
        high=1.0,
        low_open=True,
    ),
    Key(
        "reengage_rate_ratio",
        "float",
        2.0,
        doc="brake_hold: a released stalled brake re-engages once its shaft turns faster "
        "than this × the stick threshold.",
        low=1.0,
        high=100.0,
    ),
    Key(
        "hand_filter_hz",
        "float",
        10.0,
        doc="brake_hold: cut-off of the first-order low-pass on the F/T force the hold test "
        "reads (F/T noise would flip the test tick to tick).",
        low=0.0,
        high=1e5,
        low_open=True,
    ),
)


class BrakeHold(IndirectRobust):
    r"""Probe `brake_hold`: hold still while no single brake can hold the wall, then hand it over.

    Phase 2 of `indirect_robust` gives F_n (depth servo). Per tick in contact, with n the wall
    normal, Fh the F/T hand force, t̂ the unit tangent along Fh's tangential part, a_i = s_i R_i
    brake i's allowed force (Eq. 1 signs) and r_i = a_i·n / (−a_i·t̂) (∞ if a_i·t̂ ≥ 0, 0 if
    a_i·n ≤ 0):

    * *single i* (brake j released, F = min(F_n, r_i F_t) a_i / (a_i·n)): entered when brake j
      is stalled (|θ̇B_j| ≤ ω_s) and the hand's push F_p = −Fh·n < m r_i F_t (brake i alone can
      balance F_p without stalling the slide: F_p/(a_i·n) of brake i costs F_p/r_i ≤ F_t of
      drag); left when F_p > r_i F_t or |θ̇B_j| > `reengage_rate_ratio` ω_s;
    * *hold* (F = Fd, both brakes at their limit, servo frozen): brake j stalled, no single
      brake can hold, and the motion along brake i's free line sinks (v_n = (G e_i·n) θ̇B_i < 0):
      a stuck brake j would otherwise let the handle slide into the wall;
    * otherwise F = F_n n (what `indirect_robust` displays).

    Uses F/T magnitudes (like `direct_impedance`), for the hold test only.
    """

    name = "brake_hold"
    PARAMETERS = HOLD_PARAMETERS
    reads_device_arrays = True

    def reset(self) -> None:
        super().reset()
        self.margin = self.params.hold_margin
        self.reengage = self.params.reengage_rate_ratio
        self.mode = "servo"
        self.single = -1
        self.hand_gain = 1.0 - math.exp(-2.0 * math.pi * self.params.hand_filter_hz * self.dt_s)
        self.fh = None

    def desired_force(self, s: ControlState) -> tuple[float, float]:
        saved = self.log_force
        a = IndirectRobust.servo_alpha(self, s)
        fdx, fdy = s.fd_x, s.fd_y
        if self.phase < 2 or not s.in_wall:
            self.mode, self.single = "servo", -1
            return fdx, fdy
        f_n = a * math.hypot(fdx, fdy)
        nx, ny = s.nd_x, s.nd_y
        G = s.G
        g11, g12, g21, g22 = G[0, 0], G[0, 1], G[1, 0], G[1, 1]
        det = g11 * g22 - g12 * g21
        R = ((g22 / det, -g12 / det), (-g21 / det, g11 / det))
        w = s.shaft_rate_rad_per_s
        thr = s.stick_threshold_rad_per_s
        if self.fh is None:
            self.fh = [s.fh_x, s.fh_y]
        else:
            self.fh[0] += self.hand_gain * (s.fh_x - self.fh[0])
            self.fh[1] += self.hand_gain * (s.fh_y - self.fh[1])
        fhx, fhy = self.fh
        push = -(fhx * nx + fhy * ny)
        ftx, fty = fhx + push * nx, fhy + push * ny
        f_t = math.hypot(ftx, fty)
        tx, ty = (ftx / f_t, fty / f_t) if f_t > 0.0 else (-ny, nx)
        # The brake the slide along t̂ needs least (shaft rate R_j·t̂ per unit speed) is the one
        # that stalls; the other, i, turns with the slide and resists it with a_i.
        rate_t = (R[0][0] * tx + R[0][1] * ty, R[1][0] * tx + R[1][1] * ty)
        j = 0 if abs(rate_t[0]) < abs(rate_t[1]) else 1
        i = 1 - j
        sign = -1.0 if rate_t[i] >= 0.0 else 1.0
        ax, ay = sign * R[i][0], sign * R[i][1]
        an, at = ax * nx + ay * ny, ax * tx + ay * ty
        ratio = 0.0 if an <= 0.0 else math.inf if at >= 0.0 else an / -at
        stalled = abs(w[j]) <= thr
        if self.single >= 0 and (self.single != i or push > ratio * f_t or abs(w[j]) > self.reengage * thr):
            self.single = -1
        if self.single < 0 and stalled and push < self.margin * ratio * f_t:
            self.single = i
        if self.single >= 0:
            self.mode = "single"
            cap = self.margin * ratio * f_t  # drag ≤ margin × the hand's tangential push
            f = f_n if f_n < cap else cap
            return f * ax / an, f * ay / an
        if stalled:
            # brake j held: the handle moves on brake i's free line G e_i, with the slide
            gn, gt = G[0, i] * nx + G[1, i] * ny, G[0, i] * tx + G[1, i] * ty
            if gn * (1.0 if gt >= 0.0 else -1.0) < 0.0:  # it sinks: hold still instead
                self.mode = "hold"
                self.log_force = saved  # the servo does not learn while the brakes hold
                return fdx, fdy
        self.mode = "servo"
        return f_n * nx, f_n * ny

    def alpha(self, s: ControlState) -> float:
        return 1.0


register(BrakeHold)

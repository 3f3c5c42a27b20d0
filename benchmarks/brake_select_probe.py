r"""Probe `brake_select`: indirect_robust's depth servo with the brake chosen per tick.

A research probe for issue 10's tilted walls, not a built-in controller: it is registered only
by the benchmarks that import this module (`register()`), and it does not meet the goals on the
walls turned toward −8° either (docs/tilted_walls.md says why: no passive law can there).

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

PARAMETERS = SERVO_PARAMETERS + (
    Key("min_normal_share", "float", 0.05,
        doc="brake_select: a brake may hold the wall alone only while its allowed force points "
            "at least this far along the outward normal (cosine).", low=0.0, high=1.0,
            low_open=True),
    Key("reengage_rate_ratio", "float", 2.0,
        doc="brake_select: a released stalled brake re-engages once its shaft turns faster "
            "than this × the stick threshold.", low=1.0, high=100.0),
)


class BrakeSelect(IndirectRobust):
    """See the module docstring."""

    name = "brake_select"
    PARAMETERS = PARAMETERS
    reads_device_arrays = True
    release_depth_ratio = math.inf

    def reset(self) -> None:
        super().reset()
        self.min_share = self.params.min_normal_share
        self.reengage = self.params.reengage_rate_ratio
        self.released = [False, False]
        self.holding = -1

    def desired_force(self, s: ControlState) -> tuple[float, float]:
        a = IndirectRobust.alpha(self, s)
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

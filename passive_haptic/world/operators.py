r"""Scripted operators: the hand (SPEC §6). The operator never sees the controller.

The hand is an arm-like impedance: a spring-damper toward a moving reference r(t),

    Fh = sat(K_h (r − x) − B_h ẋ, max_force_N)       (magnitude bounded),

except `profile`, which plays a piecewise-linear force F(t) (minus the same damping B_h ẋ).

* `slide`: r runs along the wall at `speed_m_per_s` in `direction` (projected onto the wall),
  `depth_m` beyond the surface, so the hand keeps pressing while it slides (the paper's task).
* `pullout`: r sits `depth_m` beyond the surface for `press_duration_s`, then withdraws along the
  normal at `withdraw_speed_m_per_s` until `withdraw_distance_m` outside (the paper's §3).
* `profile`: F(t) through `times_s` / `force_N`, held after the last breakpoint.

Each operator is called once per control tick with the true handle state; the force is held
over the physics substeps (a 1 kHz zero-order hold, far above a hand's bandwidth).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from passive_haptic.config.sections import OperatorSection, WallSection


class Operator:
    def __init__(self, op: OperatorSection, wall: WallSection):
        self.max_force = op.max_force_N
        self.damping = op.damping_N_s_per_m
        nx, ny = wall.normal
        px, py = wall.point_m
        sx, sy = op.start_m
        gap = (sx - px) * nx + (sy - py) * ny  # > 0: start is outside
        # Surface point under the start, and the reference `depth_m` beyond it.
        self.surface = (sx - gap * nx, sy - gap * ny)
        self.normal = (nx, ny)

    def _saturate(self, fx: float, fy: float) -> tuple[float, float]:
        mag = math.hypot(fx, fy)
        if mag > self.max_force:
            s = self.max_force / mag
            return fx * s, fy * s
        return fx, fy


class Impedance(Operator):
    """Spring-damper toward `reference(t)`, magnitude bounded."""

    def reference(self, t: float) -> tuple[float, float]:
        raise NotImplementedError

    def force(self, t, x, y, vx, vy):
        rx, ry = self.reference(t)
        return self._saturate(self.k * (rx - x) - self.damping * vx, self.k * (ry - y) - self.damping * vy)


class Slide(Impedance):
    def __init__(self, op: OperatorSection, wall: WallSection):
        super().__init__(op, wall)
        nx, ny = self.normal
        tx, ty = -ny, nx  # a wall tangent
        dx, dy = op.direction
        along = dx * tx + dy * ty
        sign = 1.0 if along > 0 else -1.0
        self.tangent = (sign * tx, sign * ty)
        self.speed = op.speed_m_per_s
        self.k = op.stiffness_N_per_m
        self.r0 = (self.surface[0] - op.depth_m * nx, self.surface[1] - op.depth_m * ny)

    def reference(self, t: float) -> tuple[float, float]:
        d = self.speed * t
        return self.r0[0] + d * self.tangent[0], self.r0[1] + d * self.tangent[1]


class Pullout(Impedance):
    def __init__(self, op: OperatorSection, wall: WallSection):
        super().__init__(op, wall)
        self.k = op.stiffness_N_per_m
        self.depth = op.depth_m
        self.press = op.press_duration_s
        self.speed = op.withdraw_speed_m_per_s
        self.out = op.withdraw_distance_m

    def reference(self, t: float) -> tuple[float, float]:
        # Signed distance of the reference outside the surface along n.
        s = -self.depth + max(0.0, t - self.press) * self.speed
        s = min(s, self.out)
        return self.surface[0] + s * self.normal[0], self.surface[1] + s * self.normal[1]


class Profile(Operator):
    def __init__(self, op: OperatorSection, wall: WallSection):
        super().__init__(op, wall)
        self.times = op.times_s
        self.forces = op.force_N
        self._i = 0

    def profile(self, t: float) -> tuple[float, float]:
        times, forces = self.times, self.forces
        if t <= times[0]:
            return forces[0]
        if t >= times[-1]:
            return forces[-1]
        i = self._i if times[self._i] <= t else 0
        while times[i + 1] < t:
            i += 1
        self._i = i
        w = (t - times[i]) / (times[i + 1] - times[i])
        (ax, ay), (bx, by) = forces[i], forces[i + 1]
        return ax + w * (bx - ax), ay + w * (by - ay)

    def force(self, t, x, y, vx, vy):
        fx, fy = self.profile(t)
        return self._saturate(fx - self.damping * vx, fy - self.damping * vy)


KINDS = {"slide": Slide, "pullout": Pullout, "profile": Profile}

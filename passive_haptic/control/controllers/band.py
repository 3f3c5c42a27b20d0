r"""`band`: one brake near the surface, after Sakaguchi et al. (a peer the paper cites, §1).

Their paper is not at hand; this module states every choice made in its place. The idea (as
the seed paper reports it): inside a small band near the wall surface only one brake is active,
as in the SDOF controller; deeper, the device renders the wall normally.

Choices:

* **Band**: 0 < δ ≤ `band_depth_m` (default 1 mm), δ = −n·(x_meas − p0) the penetration at the
  control rate, while the held VE sample is in the wall (Fd ≠ 0). 1 mm is the order of the
  uncontrolled first-contact penetration at 50 Hz (1–2 mm): the sliding contact lives in the
  band, the deep first impact is rendered with both brakes.
* **Which brake**: the one whose reference force R_i = G⁻ᵀ e_i is most nearly normal to the
  wall, max |R_i·n| / |R_i|, re-chosen every tick (it changes slowly with the configuration).
  One brake alone can only push along ±R_i; the most normal one pushes least along the wall.
* **Force**: Fd's region II approximation by that brake alone, F = R_i |Fd|² / (R_i·Fd) (the
  component along Fd kept equal to |Fd|, the paper's §4.1 scaling), handed to the passive
  constraint, which releases the brake when the torque is not realizable (then nothing is
  displayed, as in the active region). α = 1.
* Deeper than the band, and outside the wall: Fd itself (the `none` pipeline).
* **m brakes** (e.g. the five-bar with P-TER's four): the same rule over the m reference
  forces R_i = J⁻ᵀ c_iᵀ, J = G C (`reference_forces`); for m = 2 they are the G⁻ᵀ e_i above
  (tested), and the 2-brake code path is kept as it was.

Expected weakness (the seed paper's remark): while one brake is active, motion that this brake
resists is blocked in every direction that turns its shaft, including toward free space.

Measured (seeds 0–5, the same on every seed): on the plain wall (`plain_wall_50hz`,
`plain_wall_20hz`) the passive constraint already releases brake 1 on every tick inside the band
under `none` (brake 1 is commanded on 0 of 2299 in-band ticks at 50 Hz, 0 of 1995 at 20 Hz), so
`band` gives the same run as `none` to 2e-14 N·m of brake torque: the same contacts (21, 18)
and metrics. On the suite's wall turned +8° brake 1 is commanded on 4 of 2085 in-band ticks:
the runs differ there (by up to 0.31 N·m) but not in contacts (22). It differs where both brakes
would act in the band: `hole_concave` 17 → 11–12 contacts, the −8° wall 9–11 → 11–13.
"""

from __future__ import annotations

import math

from passive_haptic.control.controllers.base import Controller, ControlState
from passive_haptic.control.controllers.sdof import g_floats, handle_force
from passive_haptic.config.schema import Key


def normal_brake(s: ControlState, g=None) -> int:
    """Index of the brake whose reference force G⁻ᵀ e_i is most nearly along the wall normal."""
    best, best_cos = 0, -1.0
    g = g or g_floats(s)
    for i in range(2):
        rx, ry = handle_force(s, 1.0, 0.0, g) if i == 0 else handle_force(s, 0.0, 1.0, g)
        c = abs(rx * s.nd_x + ry * s.nd_y) / math.hypot(rx, ry)
        if c > best_cos:
            best, best_cos = i, c
    return best


class Band(Controller):
    name = "band"
    reads_device_arrays = True
    PARAMETERS = (
        Key(
            "band_depth_m",
            "float",
            0.001,
            doc="band: depth inside the surface within which only one brake is active.",
            low=0.0,
            high=0.1,
        ),
    )

    def reset(self) -> None:
        self.band_m = self.params.band_depth_m

    def desired_force(self, s: ControlState) -> tuple[float, float]:
        if not s.in_wall or -s.gap_m > self.band_m:
            return s.fd_x, s.fd_y
        if s.n_brakes != 2:
            return self._one_of_m(s)
        g = g_floats(s)
        i = normal_brake(s, g)
        rx, ry = handle_force(s, 1.0, 0.0, g) if i == 0 else handle_force(s, 0.0, 1.0, g)
        along = rx * s.fd_x + ry * s.fd_y
        if along == 0.0:
            return s.fd_x, s.fd_y
        scale = (s.fd_x * s.fd_x + s.fd_y * s.fd_y) / along  # sign makes R·F > 0
        return rx * scale, ry * scale

    def _one_of_m(self, s: ControlState) -> tuple[float, float]:
        """The same rule over m brakes: R_i = J⁻ᵀ c_iᵀ with J = G C, the most normal one."""
        best, best_cos, rx, ry = -1, -1.0, 0.0, 0.0
        for x, y in reference_forces(s):
            c = abs(x * s.nd_x + y * s.nd_y) / math.hypot(x, y)
            if c > best_cos:
                best, best_cos, rx, ry = 0, c, x, y
        along = rx * s.fd_x + ry * s.fd_y
        if best < 0 or along == 0.0:
            return s.fd_x, s.fd_y
        scale = (s.fd_x * s.fd_x + s.fd_y * s.fd_y) / along
        return rx * scale, ry * scale


def reference_forces(s: ControlState) -> list[tuple[float, float]]:
    """R_i+ = J⁻ᵀ c_iᵀ for every brake, with J = G C (G C = J C⁺ C = J)."""
    G, C = s.G.tolist(), s.coupling.tolist()
    m = len(C)
    j11 = sum(G[0][k] * C[k][0] for k in range(m))
    j12 = sum(G[0][k] * C[k][1] for k in range(m))
    j21 = sum(G[1][k] * C[k][0] for k in range(m))
    j22 = sum(G[1][k] * C[k][1] for k in range(m))
    det = j11 * j22 - j12 * j21
    return [((j22 * c1 - j21 * c2) / det, (j11 * c2 - j12 * c1) / det) for c1, c2 in C]

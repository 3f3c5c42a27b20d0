"""Depth vs time, δ_peak, and when the pushed-in rule is armed/active: suite square_corners seed 0
and the −5° 50 Hz plane (0.02, 0.03 m/s, 3 N, seed 0). python -m passive_haptic_lab.experiments.indirect_robust_corner_trace
"""

import math
import passive_haptic as ph
from passive_haptic.control.controllers import indirect_robust as IR
from passive_haptic_lab.reproduction.context import plain_wall_overrides

LOG = []
orig = IR.IndirectRobust.desired_force


def wrapped(self, s):
    f = orig(self, s)
    LOG.append(
        (
            len(LOG) * self.dt_s,
            -s.gap_m * 1e3,
            self.depth_peak_m * 1e3,
            int(self.stuck),
            int(self.armed),
            int(self.pushed_in),
            math.exp(self.log_force),
        )
    )
    return f


IR.IndirectRobust.desired_force = wrapped


def show(name, s):
    LOG.clear()
    m = ph.run_scenario(s, controller="indirect_robust").metrics
    peak = LOG[-1][2]
    arm_t = next((r[0] for r in LOG if r[4]), None)
    pre = [r for r in LOG if not r[4] and r[1] > peak and r[3]]
    push = [r for r in LOG if r[5]]
    print(
        f"{name}: δ_peak {peak:.3f} mm, armed at t={arm_t}, held deeper than δ_peak before arming: {len(pre)} ticks, "
        f"max depth then {max((r[1] for r in pre), default=float('nan')):.3f} mm; pushed-in ticks {len(push)}"
        + (f" (t {push[0][0]:.2f}-{push[-1][0]:.2f} s)" if push else "")
        + f"; max {m['max_penetration_m'] * 1e3:.2f} mm, contacts {m['contact_count']}"
    )
    print("   t, depth mm (every 0.25 s):", " ".join(f"{r[0]:.2f}:{r[1]:.2f}" for r in LOG[::250]))


show("square_corners seed 0", ph.load_scenario("scenarios/suite/square_corners.toml"))
base = ph.load_scenario("scenarios/plain_wall_50hz.toml")
for v in (0.02, 0.03):
    ov = plain_wall_overrides(speed_m_per_s=v, max_force_N=3.0, wall_rotation_deg=-5.0, base=base)
    ov["seed"] = 0
    show(f"plane -5° 50 Hz {v} m/s 3 N seed 0", base.with_overrides(ov))

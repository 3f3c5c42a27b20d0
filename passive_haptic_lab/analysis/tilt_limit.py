r"""A quasi-static bound on the sinking in the reverse zone of walls turned down, *given* the
first contact and issue 10's (since retired) criteria.

What this is, and what it is not (corrected in the third round): an earlier version of this
docstring and of docs/findings/tilted_walls.md called it a proof that "no passive law can meet issue 10's
goals" on the plain wall turned toward −8°. It is not. It is a lower bound on the sinking that
follows *from the first contact it is given* (time, place along the slide and settled depth,
which the callers take from a `none` run) under a 20 % stuck budget, compared with the margin
no control leaves; both inputs move with the noise seed and the timestep, so its verdict does
too (`passive_haptic_lab/experiments/tilt_bound.py` prints it over seeds 0–5 and two timesteps: at −8°, 50 Hz it
excludes the goals on some seeds only). A law that makes a different first contact is outside
its premises. Whether a passive law can meet the goals there was answered by search: the
privileged `oracle` meets every criterion of the leaderboard on the plain wall turned down
(−12°, −8°, −4°) on every seed run (docs/limit.md, "The tilted walls, answered by search",
which also shows where it misses: +12°, one seed's first contact).

The model. On a wall turned by γ < 0 (about −2.5°, claim 3) the slide starts where brake 2's
shaft must turn *backward* to follow the wall: on an ideal slide θ̇B2* ≤ 0 for s ∈ [0, s0] (the
*reverse zone*, `analysis.slide_geometry`). There, with R_i = G⁻ᵀ e_i (brake i's force per unit
torque, θ̇B_i = R_i·v):

* brake 2 slipping backward can only push *in* (its allowed force −sign(θ̇B2) R2 has
  R2·n < 0 there), so it can push out only while stuck, or while the handle sinks fast enough to
  turn shaft 2 forward past the stick threshold ω_s: v_sink ≥ v_min = ω_s / (−R2·n);
* brake 1 alone pushes out with the normal share c1 = a1·n / |a1| of its force a1 (allowed sign)
  and retards the slide with the rest, so it holds the hand's normal push F_n only while
  F_n ≤ r · F_t, r = c1 / √(1 − c1²), F_t the hand's tangential force (else the handle stalls,
  brake 1 sticks, and the handle is free along G e2 ⟂ R1, which points into the wall);
* a stuck brake 2 with the handle sliding moves it along G e1, into the wall (θ̇B2* < 0).

So inside the reverse zone, as long as the hand's normal-to-tangential push exceeds r, every tick
is either brake-2-stuck or sinking at ≥ v_min. The scripted `slide` hand is a spring k toward a
reference r0 + u t t̂ at depth d and a damper b on the handle's *absolute* velocity
(`world/operators.py`: F = k (r − x) − b ẋ), force bounded. A handle stalled at the
contact point (s_c, δ_c) — the most lag, so the largest tangential force and the smallest normal
share the hand can have; the damper adds nothing to a handle at rest — sees

    F_n / F_t = k (d − δ_c) / (k (u t − s_c)),   ≤ r  from  t* = ((d − δ_c)/r + s_c)/u.

(The version before the third round had a −b u/k term in t*, as if the damper acted on the
velocity relative to the reference; that made t* 0.067 s early for the shipped hand and the
bound weaker than its premises give.)

With a stuck-time budget B = 0.2 × contact time, the sinking is at least
v_min × max(0, (t* − t_c) − B) (t_c the contact time), or, if the handle slides through the zone
with brake 2 stuck instead, the depth G e1 loses over it, ∫ −θ̇B2*/(u (−R2·n)) ds: `hold_bound`
returns the smaller. It ignores inertia, the brake lag and noise, and uses the easiest hold in
the zone.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from passive_haptic_lab.analysis.slide_geometry import ideal_slide
from passive_haptic.control import force_approximation
from passive_haptic.device import arm_2r
from passive_haptic.device.model import DeviceGeometry, build_physics

if TYPE_CHECKING:
    from passive_haptic.config import Scenario

STUCK_BUDGET = 0.2  # issue 10 §3: brake 2 stuck less than 20 % of contact


def reverse_zone(
    scenario: Scenario, depth_m: float = 0.0005, path_m: float = 0.115, samples: int = 400
) -> dict:
    """The start of the slide where brake 2's shaft turns backward (θ̇B2* ≤ 0) on an ideal slide.

    Returns:
      {"s0_m": zone length (0 when the slide starts forward), "c1_max": brake 1's largest
      normal share in the zone (the easiest hold: a lower bound stays one), "v_min_m_per_s": the smallest sinking that turns shaft 2 past
      the stick threshold, "sink_along_free_line_m": the depth a slide with shaft 2 held loses
      over the zone}. NaN entries when the zone is empty.
    """
    slide = ideal_slide(scenario, depth_m, path_m, samples)
    s, rates = slide["s_m"], slide["shaft_rate_rad_per_s"]
    geometry = DeviceGeometry.from_model(build_physics(scenario).model.ptr)
    n = np.asarray(scenario.wall.normal, float)
    t = np.asarray(scenario.operator.direction, float)
    start = np.asarray(scenario.operator.start_m, float)
    surface = start - ((start - np.asarray(scenario.wall.point_m)) @ n + depth_m) * n
    forward = rates[:, 1] > 0.0
    k0 = int(np.argmax(forward)) if forward.any() else len(s)
    if k0 == 0:
        return {"s0_m": 0.0, "c1_max": math.nan, "v_min_m_per_s": math.nan, "sink_along_free_line_m": 0.0}
    c1, v_min = [], []
    for i in range(k0):
        x = surface + s[i] * t
        q = arm_2r.inverse(x, geometry.base_m, geometry.link1_m, geometry.link2_m, elbow_sign=-1.0)
        G = force_approximation.force_map(q, geometry.link1_m, geometry.link2_m, geometry.coupling)
        R = np.linalg.inv(G).T
        a1 = -np.sign(rates[i, 0]) * R[:, 0]
        c1.append(float(a1 @ n / np.linalg.norm(a1)))
        v_min.append(scenario.device.stick_threshold_rad_per_s / float(-(R[:, 1] @ n)))
    speed = scenario.operator.speed_m_per_s
    ds = s[1] - s[0]
    sink = float(
        np.sum(-rates[:k0, 1] * np.asarray(v_min) / scenario.device.stick_threshold_rad_per_s) * ds / speed
    )
    return {
        "s0_m": float(s[k0 - 1]),
        "c1_max": max(c1),
        "v_min_m_per_s": min(v_min),
        "sink_along_free_line_m": sink,
    }


def hold_bound(
    scenario: Scenario,
    contact_time_s: float,
    contact_s_m: float,
    contact_depth_m: float,
    depth_m: float = 0.0005,
) -> dict:
    """Lower bound on the extra sinking in the reverse zone under the stuck budget, given the
    first contact (module docstring: a bound given its inputs, not an impossibility result).

    Args:
      scenario: a plane-wall `slide` scenario.
      contact_time_s, contact_s_m, contact_depth_m: when, how far along the slide and how deep
        the first contact settles (from a run that starts at α = 1, e.g. `none`).
      depth_m: depth of the ideal slide used for the kinematics.

    Returns:
      reverse_zone's entries and {"ratio_max": r, "t_star_s", "forced_s": t* − t_c,
      "budget_s", "sink_min_m"}.
    """
    zone = reverse_zone(scenario, depth_m)
    op = scenario.operator
    out = dict(zone)
    if zone["s0_m"] <= 0.0 or not zone["c1_max"] > 0.0:
        out |= {
            "ratio_max": math.nan,
            "t_star_s": math.nan,
            "forced_s": 0.0,
            "budget_s": math.nan,
            "sink_min_m": 0.0 if zone["s0_m"] <= 0.0 else math.inf,
        }
        return out
    c1 = zone["c1_max"]
    r = c1 / math.sqrt(1.0 - c1 * c1)
    u = op.speed_m_per_s
    # the hand's damper acts on the handle's absolute velocity: nothing on a stalled handle
    t_star = ((op.depth_m - contact_depth_m) / r + contact_s_m) / u
    forced = max(0.0, t_star - contact_time_s)
    budget = STUCK_BUDGET * (scenario.duration_s - contact_time_s)
    sink = min(zone["v_min_m_per_s"] * max(0.0, forced - budget), zone["sink_along_free_line_m"])
    out |= {"ratio_max": r, "t_star_s": t_star, "forced_s": forced, "budget_s": budget, "sink_min_m": sink}
    return out

r"""Which brake a slide along a plane wall needs, from the kinematics alone (no simulation run).

For a plane wall with outward normal n and slide direction t (the scenario's operator), the
handle that follows the wall at depth δ moves with v = u t (u the slide speed). The brake shaft
rates that motion needs are θ̇B = C q̇ = C J(q)⁻¹ v (J the handle Jacobian, C the coupling).
Where |θ̇B2| stays below the stick threshold, brake 2 counts as stuck by the `stick_fraction`
definition even on a perfect slide: the wall tangent is then (nearly) brake 1's free line, the
line the handle can move along with shaft 2 still. That happens near the wall orientation at
which the wall normal lines up with R2 (≈ −2.5° for the shipped device, claim 3).

`ideal_slide(scenario, depth_m)` samples the slide from the operator's start surface point over
`path_m`; `stick_share(...)` is the share of that path with |θ̇B2| below the threshold.
"""

from __future__ import annotations

import numpy as np
from typing import TYPE_CHECKING

from passive_haptic.analysis import masks
from passive_haptic.device import arm_2r
from passive_haptic.device.model import DeviceGeometry, build_physics

if TYPE_CHECKING:
    from passive_haptic.config import Scenario


def ideal_slide(
    scenario: Scenario, depth_m: float = 0.0005, path_m: float = 0.115, samples: int = 200
) -> dict:
    """Shaft rates along an ideal slide at `depth_m` inside a plane wall.

    Returns:
      {"s_m": (samples,) distance along the slide, "shaft_rate_rad_per_s": (samples, 2)}.
    """
    geometry = DeviceGeometry.from_model(build_physics(scenario).model.ptr)
    wall, op = scenario.wall, scenario.operator
    n = np.asarray(wall.normal, dtype=float)
    t = np.asarray(op.direction, dtype=float)
    start = np.asarray(op.start_m, dtype=float)
    gap = (start - np.asarray(wall.point_m)) @ n
    surface = start - (gap + depth_m) * n
    C = geometry.coupling
    s = np.linspace(0.0, path_m, samples)
    rates = np.empty((samples, 2))
    for i, si in enumerate(s):
        x = surface + si * t
        q = arm_2r.inverse(x, geometry.base_m, geometry.link1_m, geometry.link2_m, elbow_sign=-1.0)
        J = arm_2r.jacobian(q, geometry.link1_m, geometry.link2_m)
        rates[i] = C @ np.linalg.solve(J, op.speed_m_per_s * t)
    return {"s_m": s, "shaft_rate_rad_per_s": rates}


def stick_share(scenario: Scenario, brake: int = 1, depth_m: float = 0.0005, path_m: float = 0.115) -> float:
    """Share of the ideal slide on which brake `brake` (0-based) turns slower than the stick
    threshold (it would count as stuck on a perfect slide)."""
    rates = ideal_slide(scenario, depth_m, path_m)["shaft_rate_rad_per_s"][:, brake]
    return float(np.mean(masks.below_stick_threshold(rates, scenario.device.stick_threshold_rad_per_s)))

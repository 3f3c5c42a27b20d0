"""The clamp test: how far a handle slides once every brake is clamped at its limit.

A property of the device as MuJoCo makes it (the brakes' friction row, SPEC §2): a handle pushed
until it moves at the first contact's approach speed, then every brake's frictionloss set to its
torque limit. `tests/test_brake_row.py` bounds it; the report's instrument section shows it on
both rows.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import mujoco
import numpy as np

from passive_haptic.device import kinematics
from passive_haptic.device.model import brake_tendon_ids, build_physics

if TYPE_CHECKING:
    from passive_haptic.config import Scenario

CLAMP_SPEED_M_PER_S = 0.09  # the plain wall's first-contact approach speed
CLAMP_WINDOW_S = 0.02


def clamped_slide(scenario: Scenario, row: str = "hard", timestep_scale: float = 1.0) -> dict:
    """A handle pushed until it moves at 90 mm/s, then every brake clamped at its limit.

    Args:
      scenario: a scenario (its device and timestep).
      row: the brake friction row.
      timestep_scale: the physics timestep as a multiple of the scenario's.

    Returns:
      {"slide_m": distance slid from the clamp over CLAMP_WINDOW_S, "speed_after_1ms_m_per_s"}.
    """
    scenario = scenario.with_overrides(
        {"device.brake_friction_row": row, "device.timestep_s": scenario.device.timestep_s * timestep_scale}
    )
    physics = build_physics(scenario)
    m, d = physics.model.ptr, physics.data.ptr
    d.qpos[:] = kinematics.for_model(m).qpos_at(scenario.operator.start_m)
    m.tendon_frictionloss[:] = 0.0
    mujoco.mj_forward(m, d)
    site = m.site("handle").id
    jac = np.zeros((3, m.nv))
    h = m.opt.timestep

    def speed() -> float:
        mujoco.mj_jacSite(m, d, jac, None, site)
        return float(np.linalg.norm(jac[:2] @ d.qvel))

    push = np.array([0.0, 3.0, 0.0])
    for _ in range(int(1.0 / h)):
        if speed() >= CLAMP_SPEED_M_PER_S:
            break
        mujoco.mj_jacSite(m, d, jac, None, site)
        d.qfrc_applied[:] = jac.T @ push
        mujoco.mj_step(m, d)
    d.qvel[:] *= CLAMP_SPEED_M_PER_S / speed()
    d.qfrc_applied[:] = 0.0
    m.tendon_frictionloss[brake_tendon_ids(m)] = scenario.device.brake_max_torque_N_m
    start = d.site_xpos[site][:2].copy()
    after_1ms = math.nan
    for k in range(int(CLAMP_WINDOW_S / h)):
        mujoco.mj_step(m, d)
        if (k + 1) * h >= 1e-3 and math.isnan(after_1ms):
            after_1ms = speed()
    return {
        "slide_m": float(np.linalg.norm(d.site_xpos[site][:2] - start)),
        "speed_after_1ms_m_per_s": after_1ms,
    }

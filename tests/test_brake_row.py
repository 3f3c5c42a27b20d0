"""The brake as MuJoCo's friction row makes it (SPEC §2 traps): a clamped brake stops its shaft
like a brake, on every device, at the shipped timestep and at half of it; MuJoCo's default row
(`brake_friction_row = "soft"`) does not: the other side of the boundary."""

import mujoco
import numpy as np
import pytest

import passive_haptic as ph
from passive_haptic.device import kinematics
from passive_haptic import build_physics
from passive_haptic.device.model import HARD_ROW_TIMESTEPS, brake_tendon_ids

DEVICES = ("plain_wall_50hz", "five_bar_plain_wall", "five_bar_pter_plain_wall")
APPROACH_M_PER_S = 0.09  # the first contact's approach speed on the plain wall
STOP_WITHIN_M = 50e-6


def _clamped_slide_m(name: str, timestep_scale: float = 1.0, row: str = "hard") -> tuple[float, float]:
    """A handle pushed toward the wall until it moves at 90 mm/s, then every brake clamped at its
    limit: (distance slid from the clamp to rest or 20 ms, speed 1 ms after the clamp)."""
    scenario = ph.load_scenario(name)
    scenario = scenario.with_overrides(
        {
            "device.timestep_s": scenario.device.timestep_s * timestep_scale,
            "device.brake_friction_row": row,
        }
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
        if speed() >= APPROACH_M_PER_S:
            break
        mujoco.mj_jacSite(m, d, jac, None, site)
        d.qfrc_applied[:] = jac.T @ push
        mujoco.mj_step(m, d)
    assert speed() >= APPROACH_M_PER_S
    d.qvel[:] *= APPROACH_M_PER_S / speed()  # exactly 90 mm/s (a velocity along the chain scales)
    d.qfrc_applied[:] = 0.0
    m.tendon_frictionloss[brake_tendon_ids(m)] = scenario.device.brake_max_torque_N_m
    start = d.site_xpos[site][:2].copy()
    after_1ms = None
    for k in range(int(0.02 / h)):
        mujoco.mj_step(m, d)
        if (k + 1) * h >= 1e-3 and after_1ms is None:
            after_1ms = speed()
    return float(np.linalg.norm(d.site_xpos[site][:2] - start)), float(after_1ms)


@pytest.mark.parametrize("scale", [1.0, 0.5], ids=["dt", "dt/2"])
@pytest.mark.parametrize("name", DEVICES)
def test_a_clamped_brake_stops_the_handle_within_50_um(name, scale):
    slide, speed_after_1ms = _clamped_slide_m(name, scale)
    assert slide < STOP_WITHIN_M, f"slid {slide * 1e6:.1f} µm"
    assert speed_after_1ms < 1e-4


@pytest.mark.parametrize("name", DEVICES)
def test_mujocos_default_row_lets_a_clamped_brake_slide(name):
    """The trap the hard row removes: the default friction row (0.02 s) slows a clamped shaft
    like a 10 ms damper (measured on the arm: 0.71 mm and still ~80 mm/s after 1 ms)."""
    slide, speed_after_1ms = _clamped_slide_m(name, row="soft")
    assert slide > 0.3e-3
    assert speed_after_1ms > 0.5 * APPROACH_M_PER_S


def test_hard_row_is_set_for_the_timestep():
    scenario = ph.load_scenario("plain_wall_50hz")
    for scale in (1.0, 0.5):
        s = scenario.with_overrides({"device.timestep_s": scenario.device.timestep_s * scale})
        m = build_physics(s).model.ptr
        for tid in brake_tendon_ids(m):
            assert m.tendon_solref_fri[tid][0] == pytest.approx(HARD_ROW_TIMESTEPS * m.opt.timestep)
            assert m.tendon_solimp_fri[tid][0] == pytest.approx(0.9999)

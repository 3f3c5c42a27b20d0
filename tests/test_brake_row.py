"""The brake as MuJoCo's friction row makes it (SPEC §2 traps): a clamped brake stops its shaft
like a brake, on every device, at the shipped timestep and at half of it; MuJoCo's default row
(`brake_friction_row = "soft"`) does not: the other side of the boundary."""

import pytest

import passive_haptic as ph
from passive_haptic import build_physics
from passive_haptic.device.clamp import clamped_slide
from passive_haptic.device.model import HARD_ROW_TIMESTEPS, brake_tendon_ids

DEVICES = ("plain_wall_50hz", "five_bar_plain_wall", "five_bar_pter_plain_wall")
APPROACH_M_PER_S = 0.09  # the first contact's approach speed on the plain wall
STOP_WITHIN_M = 50e-6


def _clamped_slide_m(name: str, timestep_scale: float = 1.0, row: str = "hard") -> tuple[float, float]:
    """(distance slid after the clamp, speed 1 ms after it): `device.clamp.clamped_slide`."""
    out = clamped_slide(ph.load_scenario(name), row, timestep_scale)
    return out["slide_m"], out["speed_after_1ms_m_per_s"]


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

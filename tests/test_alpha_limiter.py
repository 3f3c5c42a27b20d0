"""`alpha_rate_limit_mode = relative`: |Δ ln α| ≤ ln(1 + L), α ≥ ALPHA_FLOOR."""

import math
from types import SimpleNamespace

import pytest

from passive_haptic.control.controllers.base import ALPHA_FLOOR, AlphaLimiter


def _limiter(limit=0.01, mode="relative", period="control_tick", reset="rate_limited"):
    p = SimpleNamespace(
        alpha_rate_limit=limit, alpha_rate_limit_period=period, alpha_rate_limit_mode=mode, alpha_reset=reset
    )
    return AlphaLimiter(p, 1e-3, 0.02)


@pytest.mark.parametrize("start", [1.0, 1e-4])
def test_relative_step_just_inside_the_bound_passes_unchanged(start):
    lim = _limiter()
    lim.value = start
    inside_up, inside_down = start * 1.01 * (1 - 1e-9), start / 1.01 * (1 + 1e-9)
    assert lim(inside_up) == inside_up
    lim.value = start
    assert lim(inside_down) == inside_down


@pytest.mark.parametrize("start", [1.0, 1e-4])
def test_relative_step_just_outside_the_bound_is_clipped_to_the_ratio(start):
    lim = _limiter()
    lim.value = start
    assert lim(start * 1.02) == pytest.approx(start * 1.01, rel=1e-12)
    lim.value = start
    assert lim(start / 1.02) == pytest.approx(start / 1.01, rel=1e-12)
    assert abs(math.log(lim.value / start)) <= math.log1p(0.01) * (1 + 1e-12)


def test_relative_limit_never_reaches_zero_and_stops_at_the_floor():
    lim = _limiter(limit=1.0)  # ratio 2 per tick
    for _ in range(200):
        value = lim(0.0)
    assert value == ALPHA_FLOOR > 0.0


def test_relative_limit_per_brake_response_scales_the_log_step():
    lim = _limiter(period="brake_response")  # Δt / t_response = 1/20
    lim.value = 0.5
    assert math.log(lim(1.0) / 0.5) == pytest.approx(math.log1p(0.01) / 20, rel=1e-12)


def test_symmetric_mode_is_unchanged_absolute():
    lim = _limiter(mode="symmetric")
    lim.value = 1e-4
    assert lim(1.0) == pytest.approx(1e-4 + 0.01)

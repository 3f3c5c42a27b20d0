"""`metrics.contact_entries` (the event search) against `contact_entries_reference` (the plain
tick-by-tick loop): equal on random sequences, on the hand-made cases of the hysteresis, and on
recorded runs."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import passive_haptic as ph
from passive_haptic.analysis.metrics import contact_entries, contact_entries_reference
from passive_haptic.analysis.metric_registry import CONTACT_HYSTERESIS_M as BAND
from passive_haptic.world import walls
from tests.conftest import SCENARIO_DIR

# Values on both sides of the band and on it, so ties (> band is strict) are drawn often; NaN
# (never beyond the band, in either implementation).
LEVELS = [-2 * BAND, -BAND, 0.0, 0.5 * BAND, BAND, 1.5 * BAND, 3 * BAND, float("nan")]


def _both(pen, gap):
    fast, plain = contact_entries(pen, gap), contact_entries_reference(pen, gap)
    assert fast.dtype == plain.dtype
    assert fast.tolist() == plain.tolist()
    return fast.tolist()


@settings(max_examples=300, deadline=None)
@given(
    st.lists(st.tuples(st.sampled_from(LEVELS), st.sampled_from(LEVELS)), max_size=60),
)
def test_the_event_search_equals_the_tick_loop_on_random_sequences(pairs):
    # Penetration and gap drawn independently: ticks where both exceed the band are drawn too
    # (entering wins when armed, re-arming when not).
    pen = np.array([p if p != p else max(p, 0.0) for p, _ in pairs])
    gap = np.array([g for _, g in pairs])
    _both(pen, gap)
    _both(pen, None)
    # Without a gap the re-arming reads −δ: a signed "penetration" (< 0 outside) re-arms too.
    _both(np.array([p for p, _ in pairs]), None)


def test_hysteresis_cases():
    b = BAND
    # In, out beyond the band, in again: two entries.
    assert _both(np.array([0, 2 * b, 0, 0, 2 * b]), np.array([b * 2, -2 * b, 2 * b, 2 * b, -2 * b])) == [1, 4]
    # Chatter that never leaves by more than the band: one entry (adversarial: must not count two).
    assert _both(np.array([0, 2 * b, 0, 2 * b]), np.array([2 * b, -2 * b, 0.5 * b, -2 * b])) == [1]
    # Exactly on the band is not beyond it (strict >).
    assert _both(np.array([b, b]), np.array([-b, -b])) == []
    # A tick that both re-arms and exceeds: re-arms only, so the entry is the next tick.
    assert _both(np.array([2 * b, 2 * b, 2 * b]), np.array([-2 * b, 2 * b, -2 * b])) == [0, 2]
    assert _both(np.array([]), np.array([])) == []
    # Many entries (chattering beyond the band every other tick): the search still equals the loop.
    chatter = np.tile([2 * b, 0.0], 2000)
    assert len(_both(chatter, np.tile([-2 * b, 2 * b], 2000))) == 2000


@pytest.mark.parametrize(
    "pen, gap",
    [
        (np.zeros((3, 2)), None),  # 2-D
        (np.zeros(4), np.zeros(3)),  # a gap of another length
        (np.float64(0.0), None),  # 0-d
    ],
)
def test_inputs_the_tick_loop_cannot_read_are_refused(pen, gap):
    with pytest.raises(ValueError, match="1-D and of one length"):
        contact_entries(pen, gap)


@pytest.mark.parametrize("path, kind", [("plain_wall_50hz.toml", "none"), ("pullout_50hz.toml", "direct")])
def test_the_event_search_equals_the_tick_loop_on_a_recorded_run(path, kind):
    result = ph.run_scenario(ph.load_scenario(SCENARIO_DIR / path).with_overrides({"duration_s": 2.0}), kind)
    rec = result.recording
    pen = rec["penetration_m"]
    gap = walls.make_wall(result.scenario.wall).signed_gap(rec["handle_pos_m"])  # as `compute`
    assert len(_both(pen, gap)) >= 1
    assert len(_both(pen, gap)) == result.metrics["contact_count"]

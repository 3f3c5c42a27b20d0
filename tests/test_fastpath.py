"""The fast tick (`sim/core.py`, what `run_scenario` and `Simulation` run) against the plain
reference (`passive_haptic.sim.reference`): the recorded tables must be equal bit for bit, for
every built-in controller and a few scenarios on the arm and both five-bars, as MuJoCo's rollout
tests compare `rollout` with a Python loop of `mj_step`."""

import numpy as np
import pytest

import passive_haptic as ph
from passive_haptic.control.controllers import BUILTIN
from passive_haptic.sim.recording import SIGNALS
from passive_haptic.sim.reference import run_reference
from tests.conftest import SCENARIO_DIR

# Short runs that still reach the wall (and, for pull-out, leave it again), so the in-wall
# branches of the passive constraint and of every controller are compared too.
SCENARIOS = {
    "plain_wall_50hz": ("plain_wall_50hz.toml", {"duration_s": 1.0}),
    "pullout_50hz": ("pullout_50hz.toml", {"duration_s": 1.3}),
    # Noise on both sensors, another VE rate and brake reading.
    "plain_wall_20hz_noisy": (
        "plain_wall_20hz.toml",
        {
            "duration_s": 0.8,
            "device.velocity_noise_rad_per_s": 0.02,
            "device.ft_noise_N": 0.2,
            "device.brake_response_reading": "time_constant",
            "seed": 3,
        },
    ),
    # Longer than one block of pre-drawn noise (runner._NOISE_BLOCK_TICKS), noise on both sensors.
    "plain_wall_50hz_long_noisy": (
        "plain_wall_50hz.toml",
        {"duration_s": 4.5, "device.velocity_noise_rad_per_s": 0.01, "seed": 5},
    ),
    # The closed chain (friction rows read one by one) with two and four brakes.
    "five_bar": ("five_bar_plain_wall.toml", {"duration_s": 0.6}),
    "five_bar_pter_noisy": (
        "five_bar_pter_plain_wall.toml",
        {"duration_s": 0.6, "device.velocity_noise_rad_per_s": 0.02, "seed": 2},
    ),
}


def _scenario(name):
    path, overrides = SCENARIOS[name]
    return ph.load_scenario(SCENARIO_DIR / path).with_overrides(overrides)


def first_difference(a: np.ndarray, b: np.ndarray):
    """(tick, signal name) of the first bitwise difference, or None if a and b are identical."""
    if a.shape != b.shape:
        return ("shape", f"{a.shape} vs {b.shape}")
    differs = a.view(np.uint64) != b.view(np.uint64)
    if not differs.any():
        return None
    tick, column = np.argwhere(differs)[0]
    names = [name for name, width in SIGNALS for _ in range(width)]
    return int(tick), names[column]


# Every law on every case is CI's (each pair runs the fast loop and the plain reference); the quick
# loop runs two laws (one α law, one with its own brake choice) on the short cases.
QUICK_LAWS = ("direct", "indirect_robust")


@pytest.mark.parametrize(
    "kind", [k if k in QUICK_LAWS else pytest.param(k, marks=pytest.mark.slow) for k in BUILTIN]
)
@pytest.mark.parametrize(
    "name", [pytest.param(n, marks=pytest.mark.slow) if n.endswith("_long_noisy") else n for n in SCENARIOS]
)
def test_fast_loop_equals_reference_bit_for_bit(name, kind):
    scenario = _scenario(name)
    fast = ph.run_scenario(scenario, controller=kind)
    ref = run_reference(scenario, controller=kind)
    assert fast.completed
    assert fast.recording.n == ref.n == scenario.n_ticks
    a, b = fast.recording.table[: fast.recording.n], ref.table[: ref.n]
    assert not np.isnan(a).any(), "the fast loop left rows or columns unwritten"
    diff = first_difference(a, b)
    assert diff is None, f"first difference at (tick, signal) {diff}"
    # The run did reach the wall (or, for `sdof`, which locks a brake 1 mm before the surface
    # and may stop there, its band), so the comparison covered the controller's active code.
    assert (fast.recording["desired_force_N"] != 0.0).any() or (
        fast.recording["controller_desired_force_N"] != 0.0
    ).any()


def test_comparison_detects_a_one_ulp_change():
    scenario = _scenario("plain_wall_50hz").with_overrides({"duration_s": 0.2})
    table = run_reference(scenario, controller="none").table
    changed = table.copy()
    changed[100, 3] = np.nextafter(changed[100, 3], np.inf)
    assert first_difference(table, table.copy()) is None
    assert first_difference(table, changed) == (100, "handle_pos_m")


def test_reference_depends_on_the_noise_seed():
    # The comparison is not between two constant tables: the noise stream shows in both.
    base = _scenario("plain_wall_20hz_noisy").with_overrides({"duration_s": 0.2})
    a = run_reference(base, controller="direct").table
    b = run_reference(base.with_overrides({"seed": 4}), controller="direct").table
    assert first_difference(a, b) is not None


def test_chunks_see_finished_rows():
    # Rows are packed into the table's buffer as the loop goes: what a chunk callback (live
    # trace) reads must already be the final values.
    scenario = _scenario("plain_wall_50hz").with_overrides({"duration_s": 0.6})
    seen, ranges = [], []

    def on_chunk(rec, first, end):
        ranges.append((first, end))
        seen.append(rec.table[first:end].copy())

    result = ph.run_scenario(scenario, controller="indirect", on_chunk=on_chunk, chunk_ticks=128)
    assert ranges[0][0] == 0 and ranges[-1][1] == scenario.n_ticks
    assert all(a[1] == b[0] for a, b in zip(ranges, ranges[1:]))
    assert first_difference(np.concatenate(seen), result.recording.table) is None

"""CI guard rails on penetration depth and passivity sign for the plain-wall task, per controller.

These assert what the simulated physics shows (measured with `passive-haptic compare` /
`passive-haptic run`); the claim-by-claim comparison with the paper lives in
docs/reproduction.md. A change to the device, the brakes or a controller that moves these
numbers across the bounds fails CI.
"""

import pytest

import passive_haptic as ph
from passive_haptic.control.controllers import BUILTIN
from tests.conftest import SCENARIO_DIR, slow_except


class _LazyMetrics(dict):
    """metrics[rate, kind]: the plain wall at `rate` Hz under `kind`, run on first use (a
    quick-loop selection runs only the cases it reads)."""

    def __missing__(self, key):
        rate, kind = key
        scenario = ph.load_scenario(SCENARIO_DIR / f"plain_wall_{rate}hz.toml")
        self[key] = ph.run_scenario(scenario, controller=kind).metrics
        return self[key]


@pytest.fixture(scope="module")
def metrics():
    return _LazyMetrics()


@pytest.mark.parametrize("kind", slow_except(BUILTIN, {"none"}, ids=list(BUILTIN)))
def test_penetration_stays_millimetric(metrics, kind):
    # The first contact dominates. The VE hold (20 ms at 50 Hz, 50 ms at 20 Hz) lets the handle
    # in before the first in-wall sample; after it the 1 N·m brake stops the 3 N hand within a
    # few ms, so the brake lag matters little (docs/reproduction.md, claim 5). Measured:
    # 1.2–1.45 mm at 50 Hz, 2.3–2.9 mm at 20 Hz.
    assert metrics[50, kind]["max_penetration_m"] < 2.0e-3
    assert metrics[20, kind]["max_penetration_m"] < 3.5e-3


def test_slower_virtual_environment_penetrates_deeper(metrics):
    # The zero-order hold is a delay: 50 ms at 20 Hz instead of 20 ms at 50 Hz.
    assert metrics[20, "none"]["max_penetration_m"] > 1.5 * metrics[50, "none"]["max_penetration_m"]


@pytest.mark.parametrize("rate", (50, 20))
def test_uncontrolled_wall_is_active_along_the_normal(metrics, rate):
    # Force approximation with brake 2 stuck drives the handle out of the wall at the
    # approximation angle while the held Fd still pushes outward: the observer goes negative.
    assert metrics[rate, "none"]["passivity_min_J"] < -1.0


@pytest.mark.parametrize("rate", (50, 20))
def test_direct_scaling_removes_the_booked_activity_not_the_displayed(metrics, rate):
    # α ≈ |Fh·n| / |Fd| ~ 1e-4 shrinks the *command* to the hand's push, so the paper's observer
    # (which books the command before the torque limit) loses most of the uncontrolled run's
    # activity: measured −26 J against −80 J (50 Hz), −37 J against −122 J (20 Hz). On the force
    # the brakes actually display the activity stays: −28 against −31 mJ, −23 against −32 mJ
    # (third round, hard brake row): the command above the torque limit was never displayed.
    direct, none = metrics[rate, "direct"], metrics[rate, "none"]
    assert direct["passivity_min_J"] > 0.4 * none["passivity_min_J"]
    assert direct["passivity_displayed_min_J"] < 0.5 * none["passivity_displayed_min_J"] < 0.0


@pytest.mark.slow
def test_pullout_displays_no_active_energy_for_every_controller():
    # Pressing straight in and withdrawing along the normal involves no force approximation:
    # the desired force during withdrawal is in the active region and every brake is released,
    # so the force actually displayed returns nothing. The paper's observer books the stuck
    # press's command (~1e4 N) as the handle starts out: −0.68 J under none (measured).
    scenario = ph.load_scenario(SCENARIO_DIR / "pullout_50hz.toml")
    booked = {}
    for kind in BUILTIN:
        m = ph.run_scenario(scenario, controller=kind).metrics
        assert m["passivity_displayed_min_J"] >= 0.0, kind
        booked[kind] = m["passivity_min_J"]
    assert booked["none"] < -0.1

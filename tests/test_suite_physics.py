"""The physics battery over the suites of both devices: every suite task (the arm's, the
five-bar's with two brakes and P-TER's with four) × every built-in controller keeps the brakes'
net work ≤ 0 at every tick, the work of any one tick ≤ 1e-10 J, and raises no MuJoCo warning.

With MuJoCo's default friction row the per-tick work reached +1.6e-7 J (square_corners,
docs/findings/brake-work.md); with the hard row (`[device] brake_friction_row = "hard"`, set for the
timestep) the largest measured is 7.3e-11 J (P-TER square_corners, tdpc): a stuck brake's
creep of ~1e-8 rad/s whose sign is the solver's residual, not energy the brakes return."""

import numpy as np
import pytest

import passive_haptic as ph
from passive_haptic import resources
from passive_haptic.control.controllers import BUILTIN

BRAKE_WORK_PER_TICK_J = 1e-10
TASKS = sorted(
    p
    for folder in ("suite", "suite_five_bar", "suite_five_bar_pter")
    for p in (resources.scenarios_dir() / folder).glob("*.toml")
)


@pytest.mark.slow
@pytest.mark.parametrize("controller", BUILTIN)
@pytest.mark.parametrize("task", TASKS, ids=[f"{p.parent.name}/{p.stem}" for p in TASKS])
def test_brake_work_and_warnings_over_every_task_and_controller(task, controller):
    result = ph.run_scenario(ph.load_scenario(task), controller=controller)
    assert result.completed
    energy = result.recording["brake_energy_J"]
    assert np.all(energy <= 0.0), "the brakes' net work must never be positive"
    assert all(w.number == 0 for w in result.physics.data.ptr.warning), "MuJoCo warning"
    per_tick = np.diff(np.concatenate([[0.0], energy]))
    assert per_tick.max() <= BRAKE_WORK_PER_TICK_J, f"positive brake work {per_tick.max():.3g} J in one tick"

"""The physics battery over the suite: every suite task × every built-in controller keeps the
brakes' net work ≤ 0 at every tick and raises no MuJoCo warning; the per-tick brake work is
≤ 1e-12 J except on the four tasks where it is an open finding (docs/brake-work.md), where it
is bounded by what was measured, so a regression still fails."""

import numpy as np
import pytest

import passive_haptic as ph
from passive_haptic import environments
from passive_haptic.control.controllers import BUILTIN

# Measured per-tick maximum of positive brake work (J) over all built-in controllers, seed 0:
# square_corners 1.6e-7, replay_hand 4.0e-8, disc_convex 3.4e-10, hole_concave 7.0e-11
# (docs/brake-work.md: MuJoCo's regularized friction on a decelerating shaft and a stuck brake's
# creep). The bound is about 6x the largest.
OPEN = {"disc_convex", "hole_concave", "replay_hand", "square_corners"}
OPEN_BOUND_J = 1e-6
DISCRETIZATION_J = 1e-12
# channel × indirect_robust: the pushed-in rule (docs/indirect_robust_corner.md) holds the handle
# still for the last 1.2 s, a stuck brake's creep: 1.09e-11 J in the last tick, rising linearly
# (measured, seed 0). Bound ~10x that, for that pair only; every other pair keeps 1e-12 J.
CREEP_BOUND_J = {("channel", "indirect_robust"): 1e-10}


@pytest.mark.parametrize("controller", BUILTIN)
@pytest.mark.parametrize("task", environments.TASKS)
def test_brake_work_and_warnings_over_every_task_and_controller(task, controller):
    result = ph.run_scenario(ph.load_scenario(task), controller=controller)
    assert result.completed
    energy = result.recording["brake_energy_J"]
    assert np.all(energy <= 0.0), "the brakes' net work must never be positive"
    assert all(w.number == 0 for w in result.physics.data.ptr.warning), "MuJoCo warning"
    per_tick = np.diff(np.concatenate([[0.0], energy]))
    bound = OPEN_BOUND_J if task in OPEN else CREEP_BOUND_J.get((task, controller), DISCRETIZATION_J)
    assert per_tick.max() <= bound, f"positive brake work {per_tick.max():.3g} J in one tick"

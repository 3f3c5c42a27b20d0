r"""`oracle`: privileged reference, not a deployable law.

It knows what no device knows: the true state of the run, the operator's model (the scripted hand
of the scenario, with its future), the wall and the sensor noise to come. At every `replan` tick
it chooses the brake commands by model-predictive search (predictive sampling, as MuJoCo MPC's
planner does it, Howell et al. 2022): a nominal sequence of brake torques over a horizon longer
than the brake's lag is perturbed into candidates, each candidate is rolled out on a copy of the
run with the same tick (`passive_haptic.sim.core.Core`, restored from the run's snapshot), scored
by the leaderboard's criteria as a cost, and the best is kept; its first ticks are applied, then
the search starts again from the new state (receding horizon).

What it may command is what the brakes can do, brake by brake: release (0), full (τ_max), or a
level ℓ times the torque the passive FME gives that brake for the force balancing the hand at
the surface (computed each tick from the true state inside the rollout, so a plan is a feedback
law, not a fixed torque sequence). The cost (the leaderboard's criteria with stated weights), the
candidate set and the defaults are documented in `passive_haptic.sim.oracle` (the planner, which
lives in the sim layer because it runs the tick).

Parameters ([controller] keys, all optional):

* `oracle_horizon_ticks` H (default 30 = 30 ms at 1 kHz, 1.5 × the brake's 20 ms response);
* `oracle_replan_ticks` R (default 4): ticks between searches (the best plan's first R ticks run);
* `oracle_samples` N (default 10): random candidates per search, beside the nominal and the
  structured ones (every brake released, every brake full, each brake alone released / full);
* `oracle_knots` K (default 3): knots per brake of the piecewise-linear command sequence;
* `oracle_noise_share` σ (default 0.3): the perturbations' standard deviation of the levels ℓ
  (half of the samples use σ, half σ/10);
* `oracle_seed` (default 0): seeds the sampler with the scenario's seed and the tick (same seed, same run).

It is labelled "privileged reference" in `passive-haptic list`, on the board and in the report,
and is kept out of `BUILTIN` (the deployable laws): it bounds what the device allows, it is not a
law a device could run.
"""

from __future__ import annotations

from passive_haptic.control.controllers.base import Controller
from passive_haptic.errors import ScenarioError
from passive_haptic.config.schema import Key

PARAMETERS = (
    Key(
        "oracle_horizon_ticks",
        "int",
        30,
        doc="oracle: the search horizon H in control ticks (longer than the brake's lag).",
        low=1,
        high=2000,
    ),
    Key(
        "oracle_replan_ticks",
        "int",
        4,
        doc="oracle: ticks between searches (the best plan's first ticks are applied).",
        low=1,
        high=2000,
    ),
    Key(
        "oracle_samples",
        "int",
        10,
        doc="oracle: random candidates per search (beside the nominal and the structured ones).",
        low=0,
        high=10000,
    ),
    Key(
        "oracle_knots",
        "int",
        3,
        doc="oracle: knots per brake of the piecewise-linear command sequence.",
        low=1,
        high=100,
    ),
    Key(
        "oracle_noise_share",
        "float",
        0.3,
        doc="oracle: perturbation standard deviation of the levels (x the balancing torques).",
        low=0.0,
        high=10.0,
    ),
    Key("oracle_seed", "int", 0, doc="oracle: added to the scenario's seed for the sampler.", low=0),
)


class Oracle(Controller):
    """Privileged reference, not a deployable law: model-predictive search over the brake
    commands with the true state, the operator's model and the wall (`passive_haptic.sim.oracle`).

    The run's tick asks its planner for the commands (`Core`, for a controller with
    `privileged = True`); `desired_force` and `alpha` are the base class's and are not used.
    The search state (the nominal plan, the sampler, the contact history) lives on the instance,
    so a `Simulation` snapshot of an oracle run restores it too.
    """

    name = "oracle"
    privileged = True
    PARAMETERS = PARAMETERS

    def reset(self) -> None:
        p = self.params
        self.horizon_ticks = int(getattr(p, "oracle_horizon_ticks", 30))
        self.replan_ticks = int(getattr(p, "oracle_replan_ticks", 4))
        self.samples = int(getattr(p, "oracle_samples", 10))
        self.knots = int(getattr(p, "oracle_knots", 3))
        self.noise_share = float(getattr(p, "oracle_noise_share", 0.3))
        self.seed = int(getattr(p, "oracle_seed", 0))
        if self.replan_ticks > self.horizon_ticks:
            raise ScenarioError(
                f"'controller.oracle_replan_ticks' ({self.replan_ticks}) must not exceed "
                f"'controller.oracle_horizon_ticks' ({self.horizon_ticks}): a plan is applied "
                "for at most its horizon"
            )
        self.plan = None  # (K, m) knots of the nominal command sequence, N·m
        self.plan_age = 0  # ticks of the current plan already applied
        self.history = None  # the contact history the cost needs (`sim.oracle.History`)

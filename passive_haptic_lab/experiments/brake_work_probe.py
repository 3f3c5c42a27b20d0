"""Probe: where a suite task's brake work turns positive, per physics step (docs/findings/brake-work.md).

    python -m passive_haptic_lab.experiments.brake_work_probe TASK [--controller none]
                                          [--solreffriction S] [--solimpfriction D]

Runs TASK through `passive_haptic.environments.load` with the policy of a built-in controller
(the runner's run, bit for bit), wraps `mujoco.mj_step` to record, per physics step, the brake
work qfrc_constraint·qvel·h, each brake's friction-row force (efc_force) and the shaft rates
C q̇ after the step, and prints the worst step with its neighbours. --solreffriction /
--solimpfriction override the brakes' friction-row time constant / impedance at run time (the
shipped model is not changed) to test a remedy.
"""

from __future__ import annotations

import argparse

import mujoco
import numpy as np

from passive_haptic import environments
from passive_haptic.environments import ControllerPolicy
from passive_haptic.environments import env as env_module


class _SteppingMujoco:
    """Stands in for the `mujoco` module inside the env: the same, with a logging mj_step."""

    def __init__(self, log):
        self._log = log
        self.coupling = None  # C (m × n), set once the env is built

    def __getattr__(self, name):
        return getattr(mujoco, name)

    def mj_step(self, m, d):
        mujoco.mj_step(m, d)
        rows = {
            int(d.efc_id[i]): float(d.efc_force[i])
            for i in range(d.nefc)
            if d.efc_type[i] == mujoco.mjtConstraint.mjCNSTR_FRICTION_TENDON
        }
        rates = self.coupling @ d.qvel[: self.coupling.shape[1]]
        work = float(d.qfrc_constraint @ d.qvel) * m.opt.timestep
        self._log.append((work, rates, rows, m.tendon_frictionloss.copy()))


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("task")
    parser.add_argument("--controller", default="none")
    parser.add_argument("--solreffriction", type=float, help="friction-row time constant, s")
    parser.add_argument("--solimpfriction", type=float, help="friction-row impedance d0 = dwidth")
    args = parser.parse_args(argv)
    log: list = []
    stepping = _SteppingMujoco(log)
    env_module.mujoco = stepping
    try:
        env = environments.load(args.task)
        policy = ControllerPolicy(args.controller, env.scenario)
        ts = env.reset()
        stepping.coupling = np.array(env._C)
        model = env._model
        if args.solreffriction is not None:
            model.tendon_solref_fri[:, 0] = args.solreffriction
        if args.solimpfriction is not None:
            model.tendon_solimp_fri[:, :2] = args.solimpfriction
        while not ts.last():
            ts = env.step(policy(ts.observation))
    finally:
        env_module.mujoco = mujoco
    work = np.array([row[0] for row in log])
    energy = env.recording["brake_energy_J"]
    per_tick = np.diff(np.concatenate([[0.0], energy]))
    print(
        f"{args.task} / {args.controller}: net brake work {energy[-1]:.4g} J; "
        f"{int((work > 0).sum())} of {len(work)} physics steps positive "
        f"(max {work.max():.3g} J, sum {work[work > 0].sum():.3g} J); "
        f"{int((per_tick > 1e-12).sum())} ticks above 1e-12 J (max {per_tick.max():.3g} J)"
    )
    worst = int(np.argmax(work))
    substeps = env.scenario.substeps
    print(
        f"worst physics step {worst} (tick {worst // substeps}, "
        f"t = {worst // substeps * env.scenario.control_period_s:.3f} s):"
    )
    for j in range(max(0, worst - 3), min(len(log), worst + 3)):
        w, rates, rows, loss = log[j]
        forces = ", ".join(f"brake{i + 1} {f:+.4g}" for i, f in sorted(rows.items())) or "-"
        print(
            f"  step {j}: work {w:+.3g} J; shaft rates after ({rates[0]:+.4g}, {rates[1]:+.4g}) "
            f"rad/s; row forces [{forces}] N·m; brake torques ({loss[0]:.4g}, {loss[1]:.4g}) N·m"
        )


if __name__ == "__main__":
    main()

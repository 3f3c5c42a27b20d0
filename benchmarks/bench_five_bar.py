"""Benchmark: the one tick (sim/core.py) on the five-bar against its own bare stepping.

    python -m benchmarks bench_five_bar -- [--repeats 3] [--controllers none,direct]

For each shipped five-bar scenario (two brakes, four brakes), interleaved over `--repeats`
rounds (medians reported): the bare physics, `mujoco.mj_step(model, data, nstep=...)` over the
scenario's simulated time from its start pose with every brake at a fixed frictionloss and no
hand force, and per controller the run's control loop (`wall_time_s`). Prints the real-time
factor and the ratio to the bare stepping. Nothing asserts a time: the five-bar's target (issue
17: the control loop ≤ 3× its bare stepping, with two and with four brakes) is printed as met or
not.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

os.environ.setdefault("MUJOCO_GL", "disabled")

import mujoco  # noqa: E402

import passive_haptic as ph  # noqa: E402
from passive_haptic.device import kinematics  # noqa: E402
from passive_haptic.device.model import build_model  # noqa: E402

SCENES = ("five_bar_plain_wall", "five_bar_pter_plain_wall")
TARGET_RATIO = 3.0  # issue 17: the five-bar's loop ≤ 3× its bare stepping


def bare_s(scenario, friction_N_m: float = 0.5) -> float:
    """Wall time of mj_step(nstep=...) over the scenario's simulated time from its start pose."""
    m, d = build_model(scenario)  # what a run steps (no named Physics: a run builds none either)
    d.qpos[:] = kinematics.for_model(m).qpos_at(scenario.operator.start_m)
    d.qvel[:] = 0.0
    m.tendon_frictionloss[:] = friction_N_m
    mujoco.mj_forward(m, d)
    started = time.perf_counter()
    mujoco.mj_step(m, d, nstep=scenario.n_ticks * scenario.substeps)
    return time.perf_counter() - started


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--controllers", default="none,direct,indirect,indirect_robust")
    args = parser.parse_args(argv)
    kinds = [c for c in args.controllers.split(",") if c]
    for name in SCENES:
        scenario = ph.load_scenario(name)
        bare, loops = [], {c: [] for c in kinds}
        for _ in range(args.repeats):
            bare.append(bare_s(scenario))
            for c in kinds:
                loops[c].append(ph.run_scenario(scenario, controller=c).metrics["wall_time_s"])
        sim = scenario.n_ticks * scenario.control_period_s
        b = statistics.median(bare)
        print(f"{name}: {sim:g} s simulated, medians of {args.repeats}")
        print(f"  {'bare mj_step(nstep)':<28} {b * 1e3:8.1f} ms  {sim / b:6.0f}× real time")
        worst = 0.0
        for c in kinds:
            t = statistics.median(loops[c])
            worst = max(worst, t / b)
            print(
                f"  {c + ': control loop':<28} {t * 1e3:8.1f} ms  {sim / t:6.0f}× real time  "
                f"{t / b:5.2f}× bare"
            )
        print(
            f"  worst ratio to its own bare stepping {worst:.2f}× (target ≤ "
            f"{TARGET_RATIO:g}× {'met' if worst <= TARGET_RATIO else 'NOT met'})"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

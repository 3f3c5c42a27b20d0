"""Benchmark: the whole task suite on N workers, against bare MuJoCo stepping of the same runs.

    python -m benchmarks bench_suite -- [--workers 2] [--seeds 0-5] [--repeats 1]

Runs `passive-haptic suite`'s tasks (every task file of `scenarios/suite`, every built-in law,
`--seeds`) through `passive_haptic.suite.sweep.run_sweep` as the command runs them, its process
pool's start-up included, and times it. In the same run it times the bare physics of the same
runs: per task, `mujoco.mj_step(model, data, nstep=...)` over the task's simulated time from its
start pose with every brake at a fixed frictionloss and no hand force (the median of three per task,
times the laws × seeds run on it, divided by the workers: what the suite would cost if the tick
were MuJoCo alone and the workers split it evenly), and the same bare stepping run as the suite
runs, one bare run per suite run through a process pool of the same workers (wall time, pool
start-up included): two busy workers on a shared machine are not twice one, so this is the
fairer baseline. Prints the suite, both baselines, the ratios, the seconds the runs' control
loops took (their `wall_time_s`, summed over the runs), and the issue 17 target (the whole
suite ≤ 30 s on 2 workers) as met or not. On a shared machine the ratio says more than the
seconds: a slow machine slows both.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time
from concurrent.futures import ProcessPoolExecutor

os.environ.setdefault("MUJOCO_GL", "disabled")

from benchmarks.bench_five_bar import bare_s  # noqa: E402
from passive_haptic import resources  # noqa: E402
from passive_haptic.cli.check import scenario_files  # noqa: E402
from passive_haptic.cli.suite import build_tasks, parse_controllers, parse_seeds  # noqa: E402
from passive_haptic.sim import resolution  # noqa: E402
from passive_haptic.suite import sweep  # noqa: E402

TARGET_S = 30.0  # issue 17: the whole suite (≥ 9 tasks × 8 laws × 6 seeds) on 2 workers


def bare_pool_s(scenarios, per_task: int, workers: int) -> float:
    """Wall time of `per_task` bare runs of every scenario (`bare_s`) through a process pool
    of `workers`, the pool's start-up included: the suite's bare stepping, run as it runs."""
    started = time.perf_counter()
    with ProcessPoolExecutor(max_workers=workers) as pool:
        list(pool.map(bare_s, [s for s in scenarios for _ in range(per_task)]))
    return time.perf_counter() - started


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--seeds", default="0-5")
    parser.add_argument("--repeats", type=int, default=1)
    args = parser.parse_args(argv)
    scenarios = [resolution.load(p) for p in scenario_files([resources.scenarios_dir() / "suite"])]
    controllers = parse_controllers(None)
    seeds = parse_seeds(args.seeds)
    tasks = build_tasks(scenarios, controllers, seeds)
    per_task = len(controllers) * len(seeds)
    print(
        f"suite: {len(scenarios)} tasks × {len(controllers)} laws × {len(seeds)} seeds = "
        f"{len(tasks)} runs on {args.workers} workers, {args.repeats} round(s)"
    )
    walls, bare_cpus, bare_pools, loops = [], [], [], []
    for _ in range(args.repeats):
        bare_cpus.append(sum(statistics.median([bare_s(s) for _ in range(3)]) for s in scenarios) * per_task)
        bare_pools.append(bare_pool_s(scenarios, per_task, args.workers))
        started = time.perf_counter()
        rows = sweep.run_sweep(tasks, workers=args.workers)
        walls.append(time.perf_counter() - started)
        failed = [r for r in rows if r["error"]]
        if failed:
            print(f"  {len(failed)} runs failed, first: {failed[0]['error']}")
        loops.append(sum(float(r.get("wall_time_s", 0.0)) for r in rows))
    wall, bare_cpu, loop = statistics.median(walls), statistics.median(bare_cpus), statistics.median(loops)
    bare_pool = statistics.median(bare_pools)
    bare = bare_cpu / args.workers
    print(
        f"  bare mj_step of the same runs   {bare_cpu:7.1f} CPU-s, ÷ {args.workers} workers = {bare:6.1f} s"
    )
    print(f"  the same bare runs on {args.workers} workers  {bare_pool:6.1f} s (a pool, as the suite runs)")
    print(f"  the runs' control loops, summed  {loop:6.1f} s ({loop / bare_cpu:.2f}× their bare stepping)")
    print(
        f"  the suite, pool start-up included {wall:5.1f} s  {wall / bare:5.2f}× bare ÷ workers, "
        f"{wall / bare_pool:.2f}× bare on {args.workers} workers"
    )
    if args.repeats > 1:
        rounds = ", ".join(
            f"{w:.1f} s ({w / (b / args.workers):.2f}×, {w / p:.2f}×)"
            for w, b, p in zip(walls, bare_cpus, bare_pools)
        )
        print(f"  rounds (suite, ratio to bare ÷ workers, to bare on the workers): {rounds}")
    met = "met" if wall <= TARGET_S else "NOT met"
    print(f"  target: the suite ≤ {TARGET_S:g} s on 2 workers {met} ({wall:.1f} s on {args.workers})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

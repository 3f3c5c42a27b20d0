"""Sweep throughput: N worker processes against 1, on this machine, in one run.

    python -m benchmarks sweep_scaling -- [--workers 2] [--seeds 2] [--repeats 3]
                                       [--json benchmarks/sweep_scaling.json]

The sweep is plain_wall_50hz (full duration) over every built-in controller × VE rates 20 and
50 Hz × `--seeds` seeds, run through `passive_haptic.suite.sweep.run_sweep` exactly as
`passive-haptic sweep` runs it: `--workers 1` in this process, more workers in a process pool
(its start-up included in the time). Rounds alternate 1 and N workers. Prints the throughput
(runs/s) of each and the ratio (the issue asks ≥ 1.7× on 2 cores), from the medians and from
the best rounds (on a shared machine another process can take a core for a whole round: the
best round shows what the machine gives when it is free, the median what it gave this time).
It also prints each mode's median per-run loop time: if it rises with N workers, the workers
did not get a core each. And it checks that both give the same rows except `wall_time_s`.
"""

from __future__ import annotations

import argparse
import math
import os
import pathlib
import statistics
import sys
import time

os.environ.setdefault("MUJOCO_GL", "disabled")

from passive_haptic.sim import resolution as scenario_mod  # noqa: E402
from passive_haptic.suite import sweep  # noqa: E402
from passive_haptic.control.controllers import BUILTIN  # noqa: E402
from passive_haptic.output.files import write_json  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parent.parent
MIN_RATIO = 1.7


def _same(a: dict, b: dict) -> bool:
    for key in set(a) | set(b):
        if key == "wall_time_s":
            continue
        x, y = a.get(key), b.get(key)
        if not (
            x == y or (isinstance(x, float) and isinstance(y, float) and math.isnan(x) and math.isnan(y))
        ):
            return False
    return True


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--scenario", default=str(ROOT / "scenarios" / "plain_wall_50hz.toml"))
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--seeds", type=int, default=2)
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--json", default=str(ROOT / "benchmarks" / "sweep_scaling.json"))
    args = p.parse_args(argv)

    base = scenario_mod.load(args.scenario)
    grid = {"wall.update_rate_hz": [20, 50], "seed": list(range(args.seeds))}
    tasks = sweep.expand(base, grid, list(BUILTIN))
    sweep.run_sweep(tasks[:1], workers=1)  # warm-up
    times = {1: [], args.workers: []}
    per_run = {1: [], args.workers: []}
    rows = {}
    for _ in range(args.repeats):
        for workers in (1, args.workers):
            started = time.perf_counter()
            rows[workers] = sweep.run_sweep(tasks, workers=workers)
            times[workers].append(time.perf_counter() - started)
            per_run[workers].append(statistics.median(r["wall_time_s"] for r in rows[workers]))
    serial, parallel = statistics.median(times[1]), statistics.median(times[args.workers])
    same = all(_same(a, b) for a, b in zip(rows[1], rows[args.workers]))
    failed = sum(1 for r in rows[1] if r["error"])
    ratio = serial / parallel
    best_ratio = min(times[1]) / min(times[args.workers])
    loop_1, loop_n = statistics.median(per_run[1]), statistics.median(per_run[args.workers])
    print(
        f"{base.name}: {len(tasks)} runs of {base.duration_s:g} s, medians of {args.repeats}, "
        f"{os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.2f}"
    )
    print(
        f"  1 worker : median {serial:.2f} s ({len(tasks) / serial:.1f} runs/s), best "
        f"{min(times[1]):.2f} s; per-run loop {1e3 * loop_1:.1f} ms"
    )
    print(
        f"  {args.workers} workers: median {parallel:.2f} s ({len(tasks) / parallel:.1f} runs/s), "
        f"best {min(times[args.workers]):.2f} s; per-run loop {1e3 * loop_n:.1f} ms"
    )
    verdict = {True: "met", False: "NOT met"}
    print(
        f"  throughput ratio: medians {ratio:.2f}×, best rounds {best_ratio:.2f}× (goal ≥ "
        f"{MIN_RATIO}× on 2 cores: {verdict[ratio >= MIN_RATIO]} / "
        f"{verdict[best_ratio >= MIN_RATIO]})"
    )
    if loop_n > 1.3 * loop_1:
        print(
            f"  note: each run took {loop_n / loop_1:.1f}× longer with {args.workers} workers: "
            "the workers shared cores with other processes"
        )
    print(f"  rows identical except wall_time_s: {same}; failed runs: {failed}")
    if args.json:
        write_json(
            args.json,
            {
                "scenario": base.name,
                "runs": len(tasks),
                "repeats": args.repeats,
                "workers": args.workers,
                "cpus": os.cpu_count(),
                "load_average": os.getloadavg(),
                "serial_s": serial,
                "parallel_s": parallel,
                "serial_all_s": times[1],
                "parallel_all_s": times[args.workers],
                "runs_per_s_serial": len(tasks) / serial,
                "runs_per_s_parallel": len(tasks) / parallel,
                "ratio": ratio,
                "ratio_best_rounds": best_ratio,
                "per_run_loop_s": {"1": loop_1, str(args.workers): loop_n},
                "rows_identical": same,
                "failed": failed,
            },
        )
        print(f"wrote {os.path.relpath(args.json, ROOT)}")
    return 0 if same and not failed else 1


if __name__ == "__main__":
    sys.exit(main())

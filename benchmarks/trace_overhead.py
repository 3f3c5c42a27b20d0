"""How much a Rerun trace adds to a run's wall time (budget: 25 %), measured in one process.

    python -m benchmarks trace_overhead -- [--scenario FILE] [--controller KIND] [--reps N]
                                        [--duration S] [--no-cli]

In-process: the median wall time of `run_scenario` (model compile + 1 kHz loop + metrics)
against `trace.run_traced(..., rrd_path=...)` (the same run, then the trace written and closed),
alternating, after one warm-up of each; the first traced call of a fresh process is reported
too (it pays Rerun's one-time set-up; its import is timed separately), and the trace alone
(`trace.write_trace` of a finished run, the part `run_traced` adds). End to end (unless
--no-cli): the median time of the `passive-haptic run` command with and without `--rrd`, which
includes importing rerun (only done when a trace is asked for). Prints the ratios; exits 0
whatever they are (a benchmark, not a test).
"""

from __future__ import annotations

import argparse
import os
import pathlib
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parent.parent
DEFAULT_SCENARIO = ROOT / "scenarios" / "plain_wall_50hz.toml"


def _timed(fn):
    started = time.perf_counter()
    out = fn()
    return time.perf_counter() - started, out


def in_process(scenario_path, controller, reps, folder, duration_s=None):
    started = time.perf_counter()
    from passive_haptic.sim import resolution as scenario_mod
    from passive_haptic.sim.runner import run_scenario

    base_import = time.perf_counter() - started
    from passive_haptic.output import trace

    started = time.perf_counter()
    import rerun  # noqa: F401  (trace imports it lazily, on the first trace)
    import rerun.blueprint  # noqa: F401

    rerun_import = time.perf_counter() - started

    scenario = scenario_mod.load(scenario_path)
    if duration_s is not None:
        scenario = scenario.with_overrides({"duration_s": duration_s})
    rrd = pathlib.Path(folder) / "bench.rrd"
    first_plain, _ = _timed(lambda: run_scenario(scenario, controller))  # rerun imported above
    first_traced, _ = _timed(lambda: trace.run_traced(scenario, controller, rrd_path=rrd))
    plain, traced, alone = [], [], []
    for _ in range(reps):
        seconds, result = _timed(lambda: run_scenario(scenario, controller))
        plain.append(seconds)
        traced.append(_timed(lambda: trace.run_traced(scenario, controller, rrd_path=rrd))[0])
        alone.append(_timed(lambda: trace.write_trace(rrd, result))[0])
    return {
        "import_passive_haptic_s": base_import,
        "import_rerun_s": rerun_import,
        "first_plain_s": first_plain,
        "first_traced_s": first_traced,
        "plain_s": statistics.median(plain),
        "traced_s": statistics.median(traced),
        "trace_alone_s": statistics.median(alone),
        "file_bytes": rrd.stat().st_size,
        "sim_time_s": scenario.duration_s,
    }


def end_to_end(scenario_path, controller, reps, folder):
    exe = [sys.executable, "-m", "passive_haptic.cli", "run", str(scenario_path)]
    if controller:
        exe += ["--controller", controller]
    env = dict(os.environ, MUJOCO_GL="disabled")

    def run(extra):
        started = time.perf_counter()
        subprocess.run(exe + extra, check=True, capture_output=True, env=env)
        return time.perf_counter() - started

    run([])  # warm the file cache
    plain, traced = [], []
    for i in range(reps):
        plain.append(run([]))
        traced.append(run(["--rrd", str(pathlib.Path(folder) / f"cli{i}.rrd")]))
    return statistics.median(plain), statistics.median(traced)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--scenario", default=str(DEFAULT_SCENARIO))
    parser.add_argument("--controller", default="direct")
    parser.add_argument(
        "--reps", type=int, default=15, help="repetitions (medians; the machine is shared, so not fewer)"
    )
    parser.add_argument(
        "--duration",
        type=float,
        metavar="S",
        help="override duration_s in process (the command timing keeps the file's)",
    )
    parser.add_argument("--no-cli", action="store_true", help="skip the end-to-end command timing")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as folder:
        r = in_process(args.scenario, args.controller, args.reps, folder, args.duration)
        ratio = r["traced_s"] / r["plain_s"]
        first = r["first_traced_s"] / r["first_plain_s"]
        print(
            f"scenario {pathlib.Path(args.scenario).name}, controller {args.controller}, "
            f"{r['sim_time_s']:g} s simulated, {args.reps} repetitions (medians)"
        )
        print(
            f"  import passive_haptic {r['import_passive_haptic_s'] * 1e3:.0f} ms, "
            f"import rerun (only with a trace) {r['import_rerun_s'] * 1e3:.0f} ms"
        )
        print(
            f"  in process: run {r['plain_s'] * 1e3:.1f} ms, run + trace "
            f"{r['traced_s'] * 1e3:.1f} ms: ratio {ratio:.3f} "
            f"(trace adds {100 * (ratio - 1):.1f} %, budget 25 %)"
        )
        print(
            f"  trace alone (write_trace after the run): {r['trace_alone_s'] * 1e3:.1f} ms "
            f"= {100 * r['trace_alone_s'] / r['plain_s']:.1f} % of the run"
        )
        print(
            f"  first call of the process: run {r['first_plain_s'] * 1e3:.1f} ms, run + trace "
            f"{r['first_traced_s'] * 1e3:.1f} ms: ratio {first:.3f}"
        )
        print(
            f"  trace file {r['file_bytes'] / 1e6:.2f} MB; load average "
            + " ".join(f"{x:.2f}" for x in os.getloadavg())
        )
        if not args.no_cli:
            plain, traced = end_to_end(args.scenario, args.controller, max(3, args.reps // 2), folder)
            print(
                f"  end to end `passive-haptic run`: {plain:.3f} s, with --rrd {traced:.3f} s: "
                f"ratio {traced / plain:.3f} (includes importing rerun)"
            )
    return 0


if __name__ == "__main__":
    sys.exit(main())

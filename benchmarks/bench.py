"""Benchmark: the testbed against bare MuJoCo on the same model, in one run, on this machine.

    python -m benchmarks bench -- [--scenario scenarios/plain_wall_50hz.toml] [--repeats 7]
                               [--json benchmarks/results.json]

Measures, interleaved over `--repeats` rounds (medians reported, so a noisy neighbour on a
shared machine hurts one round, not the result):

* bare physics: the scenario's own compiled model and timestep, stepped by
  `mujoco.mj_step(model, data, nstep=...)` for the scenario's simulated time from its start pose,
  with both brakes at a fixed `frictionloss` (`--bare-friction-N-m`) and no hand force;
* per controller, the full testbed run (`run_scenario`): the control loop alone (the run's
  own `wall_time_s`) and the whole call (model compile, loop, metrics);
* per controller, the same run with the `.rrd` trace written (`passive_haptic.output.trace.run_traced`),
  skipped with a note if the trace module is not available;
* a breakdown of one run per controller: time inside `mj_step` during the run (the physics the
  run really does, contacts and slipping brakes included) versus the Python around it;
* cost against simulated time: whole runs of `--growth-controller` at `--growth-durations`,
  fitted as fixed cost + cost per simulated second (least squares on the medians).

Prints, for each, the real-time factor (simulated time / wall time) and the ratio to the bare
physics of the same simulated time, and writes everything as JSON. Nothing here asserts a time:
the targets (loop ≤ 4× bare physics, goal 3×; ≥ 50× real time) are printed as met or not.
"""

from __future__ import annotations

import argparse
import os
import pathlib
import platform
import statistics
import sys
import tempfile
import time

os.environ.setdefault("MUJOCO_GL", "disabled")

import mujoco  # noqa: E402

import passive_haptic as ph  # noqa: E402
from passive_haptic.control.controllers import BUILTIN  # noqa: E402
from passive_haptic.device.model import DeviceGeometry, build_model, build_physics  # noqa: E402
from passive_haptic.output.files import write_json  # noqa: E402
from passive_haptic.sim.runner import initial_joint_angles, run_scenario  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parent.parent
TARGET_RATIO, LIMIT_RATIO, MIN_REAL_TIME_FACTOR = 3.0, 4.0, 50.0
# Issue 17: the arm's control loop ≤ 2.5× bare for these laws at the shipped timestep.
ISSUE17_RATIO, ISSUE17_LAWS = 2.5, ("none", "direct", "indirect_robust")


def bare_physics_s(scenario, friction_N_m: float) -> float:
    """Wall time of mj_step(nstep=...) over the scenario's simulated time, model compiled as
    the testbed compiles it, from the start pose, both brakes at a fixed friction."""
    physics = build_physics(scenario)
    m, d = physics.model.ptr, physics.data.ptr
    geometry = DeviceGeometry.from_model(m)
    nstep = scenario.n_ticks * scenario.substeps
    d.qpos[:] = initial_joint_angles(scenario, geometry)
    d.qvel[:] = 0.0
    m.tendon_frictionloss[:] = friction_N_m
    mujoco.mj_forward(m, d)
    started = time.perf_counter()
    mujoco.mj_step(m, d, nstep=nstep)
    return time.perf_counter() - started


def full_run_s(scenario, controller: str) -> tuple[float, float]:
    """(loop wall time as the run reports it, wall time of the whole run_scenario call)."""
    started = time.perf_counter()
    result = run_scenario(scenario, controller=controller)
    return result.metrics["wall_time_s"], time.perf_counter() - started


def traced_run_s(trace, scenario, controller: str, folder: str) -> float:
    """Wall time of a run that also writes its .rrd trace."""
    path = pathlib.Path(folder) / f"{controller}.rrd"
    started = time.perf_counter()
    trace.run_traced(scenario, controller, rrd_path=path)
    elapsed = time.perf_counter() - started
    path.unlink(missing_ok=True)
    return elapsed


def breakdown(scenario, controller: str) -> dict:
    """One run with mj_step wrapped in a timer: physics inside the run vs the rest of the loop.

    The wrapper adds two perf_counter calls per step, so the loop runs a little slower here
    than in the timed rounds; the split, not the total, is the point.
    """
    original = mujoco.mj_step
    spent = [0.0, 0]
    clock = time.perf_counter

    def timed_step(m, d, *args, **kwargs):
        started = clock()
        original(m, d, *args, **kwargs)
        spent[0] += clock() - started
        spent[1] += 1

    mujoco.mj_step = timed_step
    try:
        result = run_scenario(scenario, controller=controller)
    finally:
        mujoco.mj_step = original
    loop = result.metrics["wall_time_s"]
    return {
        "loop_s": loop,
        "mj_step_s": spent[0],
        "mj_steps": spent[1],
        "mj_step_us": 1e6 * spent[0] / max(spent[1], 1),
        "python_s": loop - spent[0],
        "python_share": (loop - spent[0]) / loop,
        "python_us_per_tick": 1e6 * (loop - spent[0]) / scenario.n_ticks,
    }


def growth(scenario, controller: str, durations, repeats: int) -> dict:
    """Whole-run wall time at several simulated durations: fixed + per-second cost."""
    walls = []
    for duration in durations:
        point = scenario.with_overrides({"duration_s": duration})
        walls.append(median([full_run_s(point, controller)[1] for _ in range(repeats)]))
    n = len(durations)
    mean_d, mean_w = sum(durations) / n, sum(walls) / n
    slope = sum((d - mean_d) * (w - mean_w) for d, w in zip(durations, walls)) / sum(
        (d - mean_d) ** 2 for d in durations
    )
    return {
        "controller": controller,
        "durations_s": list(durations),
        "wall_time_s": walls,
        "fixed_s": mean_w - slope * mean_d,
        "per_sim_second_s": slope,
    }


def profile(scenario, controller: str, top: int) -> None:
    """Prints cProfile's top functions (own time) for one whole run: where the time goes."""
    import cProfile
    import pstats

    profiler = cProfile.Profile()
    profiler.enable()
    run_scenario(scenario, controller=controller)
    profiler.disable()
    print(f"cProfile of one whole {controller} run (own time; the profiler inflates Python calls):")
    pstats.Stats(profiler, stream=sys.stdout).sort_stats("tottime").print_stats(top)


def median(values):
    return statistics.median(values) if values else None


def _load_trace():
    try:
        from passive_haptic.output import trace
    except Exception as err:  # not written yet, or rerun missing
        return None, f"trace skipped: passive_haptic.output.trace not importable ({err})"
    if not hasattr(trace, "run_traced"):
        return None, "trace skipped: passive_haptic.output.trace has no run_traced()"
    return trace, ""


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--scenario", default=str(ROOT / "scenarios" / "plain_wall_50hz.toml"))
    p.add_argument("--controllers", default=",".join(BUILTIN))
    p.add_argument("--repeats", type=int, default=7)
    p.add_argument("--trace-repeats", type=int, default=3)
    p.add_argument("--bare-friction-N-m", type=float, default=0.5)
    p.add_argument("--no-trace", action="store_true", help="skip the traced runs")
    p.add_argument(
        "--profile",
        type=int,
        default=0,
        metavar="N",
        help="also print cProfile's top N functions of one run per controller",
    )
    p.add_argument("--growth-controller", default="direct")
    p.add_argument(
        "--growth-durations",
        default="1,4,16",
        help="simulated durations for the cost-vs-time fit, s (empty: skip)",
    )
    p.add_argument("--json", default=str(ROOT / "benchmarks" / "results.json"))
    args = p.parse_args(argv)

    scenario = ph.load_scenario(args.scenario)  # validated and resolved (the model's timestep)
    controllers = [c.strip() for c in args.controllers.split(",") if c.strip()]
    sim_s = scenario.n_ticks * scenario.control_period_s
    trace, trace_note = (None, "trace skipped: --no-trace") if args.no_trace else _load_trace()
    if trace_note:
        print(trace_note)

    # Warm-up (imports, first compile, caches), then interleaved rounds.
    run_scenario(scenario.with_overrides({"duration_s": 0.1}), controller=controllers[0])
    bare, build, loop, whole, traced = (
        [],
        [],
        {c: [] for c in controllers},
        {c: [] for c in controllers},
        {c: [] for c in controllers},
    )
    with tempfile.TemporaryDirectory() as folder:
        for r in range(args.repeats):
            bare.append(bare_physics_s(scenario, args.bare_friction_N_m))
            started = time.perf_counter()
            build_model(scenario)  # what a run builds (its named Physics only on demand)
            build.append(time.perf_counter() - started)
            for c in controllers:
                loop_s, whole_s = full_run_s(scenario, c)
                loop[c].append(loop_s)
                whole[c].append(whole_s)
            # Traced runs after the untraced ones: the Rerun SDK encodes and writes on background
            # threads after `save()` returns, which slowed whichever run came next (tdpc, after
            # none's trace, measured 4.1× bare instead of 2.6×).
            for c in controllers:
                if trace is not None and r < args.trace_repeats:
                    traced[c].append(traced_run_s(trace, scenario, c, folder))
    split = {c: breakdown(scenario, c) for c in controllers}
    durations = [float(v) for v in args.growth_durations.split(",") if v.strip()]
    grow = growth(scenario, args.growth_controller, durations, 3) if len(durations) > 1 else None

    bare_s = median(bare)
    result = {
        "scenario": scenario.name,
        "scenario_file": os.path.relpath(args.scenario, ROOT),  # no machine paths in outputs
        "sim_time_s": sim_s,
        "timestep_s": scenario.device.timestep_s,
        "substeps_per_tick": scenario.substeps,
        "noslip_iterations": scenario.device.noslip_iterations,
        "repeats": args.repeats,
        "machine": {
            "platform": platform.platform(),
            "python": platform.python_version(),
            "mujoco": mujoco.__version__,
            "cpus": os.cpu_count(),
            "load_average": os.getloadavg(),
        },
        "bare_physics": {
            "wall_time_s": bare_s,
            "real_time_factor": sim_s / bare_s,
            "us_per_step": 1e6 * bare_s / (scenario.n_ticks * scenario.substeps),
            "friction_N_m": args.bare_friction_N_m,
            "all_s": bare,
        },
        "model_build_s": median(build),
        "trace": trace_note or "written with passive_haptic.output.trace.run_traced",
        "controllers": {},
    }
    header = (
        f"{scenario.name}: {sim_s:g} s simulated, timestep {scenario.device.timestep_s:g} s "
        f"({scenario.substeps} steps/tick), medians of {args.repeats}"
    )
    print(header + f", load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} CPUs")
    print(f"{'':28s}{'wall [ms]':>11s}{'× real time':>13s}{'÷ bare':>9s}{'best ÷ best':>13s}")
    print(f"{'bare mj_step(nstep)':28s}{1e3 * bare_s:11.2f}{sim_s / bare_s:13.0f}{1.0:9.2f}{1.0:13.2f}")
    print(f"{'model build (compile)':28s}{1e3 * median(build):11.2f}")
    for c in controllers:
        entry = {}
        for label, values in (("loop", loop[c]), ("run", whole[c]), ("traced", traced[c])):
            if not values:
                continue
            wall = median(values)
            best = min(values) / min(bare)  # the rounds least disturbed by other processes
            entry[label] = {
                "wall_time_s": wall,
                "real_time_factor": sim_s / wall,
                "ratio_to_bare": wall / bare_s,
                "ratio_best_to_best_bare": best,
                "all_s": values,
            }
            name = {
                "loop": f"{c}: control loop",
                "run": f"{c}: run_scenario (all)",
                "traced": f"{c}: run + .rrd trace",
            }[label]
            print(f"{name:28s}{1e3 * wall:11.2f}{sim_s / wall:13.0f}{wall / bare_s:9.2f}{best:13.2f}")
        entry["breakdown"] = split[c]
        result["controllers"][c] = entry
    print("breakdown of one run (mj_step timed inside the loop):")
    for c, b in split.items():
        print(
            f"  {c:9s} mj_step {b['mj_step_us']:.2f} µs/step ({1e3 * b['mj_step_s']:.1f} ms), "
            f"Python {b['python_us_per_tick']:.2f} µs/tick ({100 * b['python_share']:.0f}% "
            "of the loop)"
        )
    if grow:
        result["growth"] = grow
        points = ", ".join(
            f"{d:g} s → {1e3 * w:.0f} ms" for d, w in zip(grow["durations_s"], grow["wall_time_s"])
        )
        print(
            f"cost vs simulated time ({grow['controller']}, whole run): {points}; fit "
            f"{1e3 * grow['fixed_s']:.0f} ms + {1e3 * grow['per_sim_second_s']:.1f} ms per "
            f"simulated s ({1 / grow['per_sim_second_s']:.0f}× real time for long runs)"
        )
    worst_loop = max(result["controllers"][c]["loop"]["ratio_to_bare"] for c in controllers)
    worst_run = max(result["controllers"][c]["run"]["ratio_to_bare"] for c in controllers)
    slowest_rtf = min(result["controllers"][c]["run"]["real_time_factor"] for c in controllers)
    result["targets"] = {
        "loop_ratio_worst": worst_loop,
        "run_ratio_worst": worst_run,
        "loop_within_limit_4x": worst_loop <= LIMIT_RATIO,
        "loop_within_target_3x": worst_loop <= TARGET_RATIO,
        "run_within_limit_4x": worst_run <= LIMIT_RATIO,
        "run_real_time_factor_min": slowest_rtf,
        "real_time_factor_at_least_50": slowest_rtf >= MIN_REAL_TIME_FACTOR,
        "loop_ratio_worst_best_rounds": max(
            result["controllers"][c]["loop"]["ratio_best_to_best_bare"] for c in controllers
        ),
        "run_ratio_worst_best_rounds": max(
            result["controllers"][c]["run"]["ratio_best_to_best_bare"] for c in controllers
        ),
        "run_real_time_factor_min_best_rounds": min(
            sim_s / min(result["controllers"][c]["run"]["all_s"]) for c in controllers
        ),
    }
    yes = {True: "met", False: "NOT met"}
    print(
        f"targets: control loop ≤ {LIMIT_RATIO:g}× bare {yes[worst_loop <= LIMIT_RATIO]} "
        f"(worst {worst_loop:.2f}×; goal {TARGET_RATIO:g}× {yes[worst_loop <= TARGET_RATIO]}); "
        f"whole run_scenario ≤ {LIMIT_RATIO:g}× {yes[worst_run <= LIMIT_RATIO]} "
        f"(worst {worst_run:.2f}×); ≥ {MIN_REAL_TIME_FACTOR:g}× real time "
        f"{yes[slowest_rtf >= MIN_REAL_TIME_FACTOR]} (slowest {slowest_rtf:.0f}×)"
    )
    timed = [c for c in ISSUE17_LAWS if c in controllers]
    if timed:
        ratios = {c: result["controllers"][c]["loop"]["ratio_to_bare"] for c in timed}
        shown = ", ".join(f"{c} {r:.2f}×" for c, r in ratios.items())
        met = yes[max(ratios.values()) <= ISSUE17_RATIO]
        print(f"issue 17: control loop ≤ {ISSUE17_RATIO:g}× bare for {', '.join(timed)} {met} ({shown})")
    t = result["targets"]
    print(
        f"  on the best rounds (least disturbed): control loop worst "
        f"{t['loop_ratio_worst_best_rounds']:.2f}×, whole run worst "
        f"{t['run_ratio_worst_best_rounds']:.2f}×, slowest whole run "
        f"{t['run_real_time_factor_min_best_rounds']:.0f}× real time"
    )
    for c in controllers if args.profile else ():
        profile(scenario, c, args.profile)
    if args.json:
        write_json(args.json, result)
        print(f"wrote {os.path.relpath(args.json, ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

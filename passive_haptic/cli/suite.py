"""`passive-haptic suite [DIR] [--controllers a,b] [--seeds 0-5] [--workers N]
[--scheduler ADDR] --out results.csv [--plot board.png]`.

Runs every task (scenario file in DIR, default the shipped `scenarios/suite`) × controller × seed
through the sweep machinery (`passive_haptic.suite.sweep`: processes or Dask, a progress bar on
stderr). Every run is judged on its own by the criteria (`passive_haptic.judge`). Writes one CSV row
per run (`run, task, seed, controller`, metrics, the provenance columns `package_version,
git_commit, mujoco_version, scenario_sha256, overrides` (`output.provenance`), `error`;
atomically) and prints the leaderboard
(`passive_haptic.suite.leaderboard`). Exit 0 when every run succeeded, 1 when any failed,
2 for bad input (unknown controller, bad --seeds, a folder without tasks), 130 when interrupted.
"""

from __future__ import annotations

import pathlib
import re
import sys

from passive_haptic import resources
from passive_haptic.cli import overrides
from passive_haptic.cli.check import scenario_files
from passive_haptic.cli.sweep import add_parallel_arguments
from passive_haptic.errors import ScenarioError
from passive_haptic.output.files import atomic_path, check_target
from passive_haptic.sim import resolution as scenario_mod
from passive_haptic.suite import leaderboard, limit, sweep

DEFAULT_SEEDS = "0-5"


def add_parser(sub) -> None:
    p = sub.add_parser(
        "suite",
        help="run the task suite × controllers × seeds and print the leaderboard",
        description="Every task in DIR × controller × seed, in parallel; one CSV "
        "row per run and a leaderboard (smooth/passive/bounded/free).",
    )
    p.add_argument(
        "dir",
        nargs="?",
        default=None,
        metavar="DIR",
        help="folder of task scenario files (default: the shipped scenarios/suite)",
    )
    p.add_argument(
        "--controllers",
        metavar="A,B",
        help="comma-separated controllers, each a name or FILE.py:Class or module:Class "
        "(default: every registered law; the privileged reference `oracle` only when named: it "
        "becomes the board's top row and the limit table)",
    )
    p.add_argument(
        "--seeds",
        default=DEFAULT_SEEDS,
        metavar="SPEC",
        help=f"seeds: ranges and lists, e.g. 0-5 or 0,3,7-9 (default {DEFAULT_SEEDS})",
    )
    add_parallel_arguments(p)
    p.add_argument("--out", required=True, metavar="FILE.csv", help="the results table")
    p.add_argument("--plot", metavar="FILE.png", help="also write the leaderboard bar figure")
    p.add_argument(
        "--limit-plot",
        metavar="FILE.png",
        help="with the oracle among --controllers: per task, the laws' surface error and chatter "
        "against the oracle's",
    )
    overrides.add_set_argument(p)
    p.set_defaults(func=main)


def parse_seeds(spec: str) -> list[int]:
    """`0-5` → [0..5]; `0,3,7-9` → [0, 3, 7, 8, 9] (order kept, duplicates dropped).

    Raises:
      ScenarioError: anything else (negative numbers, a reversed range, empty parts).
    """
    seeds: list[int] = []
    for part in spec.split(","):
        part = part.strip()
        m = re.fullmatch(r"(\d+)(?:-(\d+))?", part)
        if not m:
            raise ScenarioError(
                f"--seeds '{spec}': expected non-negative integers and ranges like 0-5 or 0,3,7-9"
            )
        lo, hi = int(m[1]), int(m[2] if m[2] is not None else m[1])
        if hi < lo:
            raise ScenarioError(f"--seeds '{spec}': range {part} is reversed")
        seeds += [s for s in range(lo, hi + 1) if s not in seeds]
    return seeds


def parse_controllers(text: str | None) -> list[str]:
    """The controllers to run (every registered one but the privileged references by default),
    in the order asked."""
    from passive_haptic.control.controllers import registry

    if text is None:
        names = [n for n in registry.names() if n not in registry.PRIVILEGED]
    else:
        names = [c.strip() for c in text.split(",")]
        if not all(names):
            raise ScenarioError(f"--controllers '{text}': empty controller name")
        for name in names:  # before the tasks: a law's own keys then validate
            registry.require(name, "--controllers")
    return list(dict.fromkeys(names))


def build_tasks(scenarios, controllers, seeds) -> list[sweep.Task]:
    """Every task × seed × controller as sweep tasks, numbered across tasks, with a `task`
    parameter (the scenario name) ahead of `seed`."""
    tasks: list[sweep.Task] = []
    for scenario in scenarios:
        for t in sweep.expand(scenario, {"seed": seeds}, controllers):
            tasks.append(
                sweep.Task(len(tasks), {"task": scenario.name, **t.params}, t.controller, t.scenario)
            )
    return tasks


def main(args) -> int:
    out = pathlib.Path(args.out)
    check_target(out, suffix=".csv", option="--out")
    if args.plot:
        check_target(pathlib.Path(args.plot), suffix=".png", option="--plot")
    limit_plot = getattr(args, "limit_plot", None)
    if limit_plot:
        check_target(pathlib.Path(limit_plot), suffix=".png", option="--limit-plot")
    if args.workers is not None and args.workers < 1:
        raise ScenarioError(f"--workers must be ≥ 1, got {args.workers}")
    workers = args.workers or sweep.default_workers()
    folder = pathlib.Path(args.dir) if args.dir else resources.scenarios_dir() / "suite"
    if not folder.is_dir():
        raise ScenarioError(f"{folder}: no such folder (the suite is a folder of task files)")
    seeds = parse_seeds(args.seeds)
    controllers = parse_controllers(args.controllers)
    if limit_plot and limit.REFERENCE not in controllers:
        raise ScenarioError(f"--limit-plot needs the {limit.REFERENCE} among --controllers")
    sets = overrides.parse_sets(args.set)
    scenarios = [
        overrides.apply(scenario_mod.load(p), sets) for p in scenario_files([folder])
    ]  # validate all first
    names = [s.name for s in scenarios]
    if len(set(names)) != len(names):
        raise ScenarioError(f"{folder}: two task files share a scenario name")
    tasks = build_tasks(scenarios, controllers, seeds)
    where = f"Dask scheduler {args.scheduler}" if args.scheduler else f"{workers} worker(s)"
    print(
        f"suite {folder}: {len(scenarios)} tasks × {len(controllers)} controllers × "
        f"{len(seeds)} seeds = {len(tasks)} runs on {where}",
        file=sys.stderr,
    )
    rows, interrupted, elapsed = sweep.run_with_progress(tasks, workers, args.scheduler)
    sweep.write_csv(out, rows, ["task", "seed"])
    board = leaderboard.leaderboard(rows, {s.name: s for s in scenarios})
    print(leaderboard.format_board(board))
    by_name = {s.name: s for s in scenarios}
    if limit.REFERENCE in controllers:
        print()
        print(limit.format_limit(limit.limit_table(rows, by_name)))
    if limit_plot:
        with atomic_path(limit_plot) as tmp:
            limit.limit_figure(rows, by_name).savefig(tmp, dpi=100, format="png")
    if args.plot:
        from passive_haptic.suite.leaderboard_figure import board_figure

        fig = board_figure(board, title=f"suite: {len(scenarios)} tasks, seeds {args.seeds}")
        with atomic_path(args.plot) as tmp:
            fig.savefig(tmp, dpi=100, format="png")
    failed = [r for r in rows if r["error"]]
    print(
        f"{len(rows)} runs in {elapsed:.1f} s, {len(failed)} failed: {out}"
        + (f", {args.plot}" if args.plot else "")
        + (f", {limit_plot}" if limit_plot else ""),
        file=sys.stderr,
    )
    for row in failed[:10]:
        print(f"  {row['task']} seed {row['seed']} ({row['controller']}): {row['error']}", file=sys.stderr)
    if interrupted:
        print(f"interrupted: {len(rows)} of {len(tasks)} runs written", file=sys.stderr)
        return 130
    return 1 if failed else 0

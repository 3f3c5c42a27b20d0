"""`passive-haptic sweep SCENARIO --grid KEY=V1,V2,... [--grid ...] [--controllers a,b]
[--workers N] [--scheduler ADDRESS] --out FILE.csv`.

Runs the cartesian product of the grid values (any scenario key, dotted) times the controllers,
in parallel processes (or on a Dask cluster with --scheduler), with a progress bar on stderr.
Writes one CSV row per run (parameters, metrics, the provenance columns of
`output.provenance`, `error`) and a summary plot FILE.png next to it.
Exit 0 when every run succeeded, 1 when any failed (its row says why), 2 for bad input,
130 when interrupted (the CSV then holds the runs that finished).
"""

from __future__ import annotations

import pathlib
import sys

from passive_haptic.control.controllers import registry
from passive_haptic.sim import resolution as scenario_mod
from passive_haptic.suite import sweep
from passive_haptic.errors import ScenarioError
from passive_haptic.output.files import check_target


def add_parallel_arguments(p) -> None:
    """`--workers N` and `--scheduler ADDRESS` (sweep and suite run the same machinery)."""
    p.add_argument(
        "--workers",
        type=int,
        default=None,
        metavar="N",
        help="local worker processes (default: the CPUs available)",
    )
    p.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="run on a Dask distributed cluster instead, e.g. tcp://10.0.0.5:8786",
    )


def add_parser(sub) -> None:
    p = sub.add_parser(
        "sweep",
        help="run a grid of parameter values × controllers in parallel",
        description="Sweep scenario keys: the cartesian product of every --grid "
        "times the controllers, one CSV row per run.",
    )
    p.add_argument("scenario", help="scenario TOML file, or a shipped scenario's name (passive-haptic list)")
    p.add_argument(
        "--grid",
        action="append",
        required=True,
        metavar="KEY=V1,V2,...",
        help="a dotted scenario key and its values, e.g. wall.update_rate_hz=20,50 "
        "(repeatable; values are TOML: 50, 1e-2, true, [0.0,0.2], or a word)",
    )
    p.add_argument(
        "--controllers",
        metavar="A,B",
        help="comma-separated controllers, each a name or FILE.py:Class or module:Class "
        "(default: the scenario's [controller] kind)",
    )
    add_parallel_arguments(p)
    p.add_argument(
        "--out",
        required=True,
        metavar="FILE.csv",
        help="the results table (a summary plot FILE.png is written next to it)",
    )
    p.set_defaults(func=main)


def main(args) -> int:
    out = pathlib.Path(args.out)
    check_target(out, suffix=".csv", option="--out")
    plot = out.with_suffix(".png")
    if args.workers is not None and args.workers < 1:
        raise ScenarioError(f"--workers must be ≥ 1, got {args.workers}")
    workers = args.workers or sweep.default_workers()
    controllers = None
    if args.controllers is not None:
        controllers = [c.strip() for c in args.controllers.split(",")]
        if not all(controllers):
            raise ScenarioError(f"--controllers '{args.controllers}': empty controller name")
        for name in controllers:  # before the scenario: a law's own keys then validate
            registry.require(name, "--controllers")
    base = scenario_mod.load(args.scenario)
    grid = sweep.parse_grid(args.grid)
    tasks = sweep.expand(base, grid, controllers)
    where = f"Dask scheduler {args.scheduler}" if args.scheduler else f"{workers} worker(s)"
    print(f"{base.name}: {len(tasks)} runs on {where}", file=sys.stderr)
    rows, interrupted, elapsed = sweep.run_with_progress(tasks, workers, args.scheduler)
    sweep.write_csv(out, rows, list(grid))
    sweep.plot_summary(plot, rows, list(grid), base.name)
    failed = [r for r in rows if r["error"]]
    print(
        f"{len(rows)} runs in {elapsed:.1f} s ({len(rows) / elapsed if elapsed else 0:.2f} "
        f"runs/s), {len(failed)} failed: {out}, {plot}"
    )
    for row in failed[:10]:
        print(f"  run {row['run']} ({row['controller']}): {row['error']}", file=sys.stderr)
    if interrupted:
        print(f"interrupted: {len(rows)} of {len(tasks)} runs written", file=sys.stderr)
        return 130
    return 1 if failed else 0

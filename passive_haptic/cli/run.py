"""`passive-haptic run SCENARIO [--controller KIND] [--json FILE] [--rrd FILE] [--gif FILE]`."""

from __future__ import annotations

import sys
from typing import TYPE_CHECKING

from passive_haptic.cli import overrides
from passive_haptic.control.controllers import registry
from passive_haptic.analysis import run_warnings
from passive_haptic.analysis.run_warnings import jam_warning  # noqa: F401
from passive_haptic.output.files import atomic_path, check_target, write_json
from passive_haptic.output.progress import RunProgress, is_terminal
from passive_haptic.output.provenance import provenance
from passive_haptic.output.signals import check_signals_target, write_signals
from passive_haptic.sim.runner import run_scenario
from passive_haptic.analysis.criteria import judge
from passive_haptic.output.summary import criteria_line, table

if TYPE_CHECKING:
    from passive_haptic.config import Scenario


def add_parser(sub) -> None:
    p = sub.add_parser(
        "run",
        help="run one scenario headless and print its metrics",
        epilog="What each metric means, of which signal and time window: docs/metrics.md",
    )
    p.add_argument("scenario", help="scenario TOML file, or a shipped scenario's name (passive-haptic list)")
    p.add_argument(
        "--controller",
        metavar="KIND",
        help="override [controller] kind: a controller's name, or the class of a law you "
        "wrote as path/to/file.py:ClassName or module:ClassName (no packaging needed)",
    )
    p.add_argument(
        "--json",
        metavar="FILE",
        help="write the metrics as one JSON object, with the run's provenance (version, git "
        "commit, MuJoCo, scenario SHA-256, seed, overrides) under `provenance`",
    )
    p.add_argument("--rrd", metavar="FILE", help="write a Rerun trace of the run (open it with `rerun FILE`)")
    p.add_argument(
        "--connect",
        metavar="URL",
        nargs="?",
        const="",
        help="stream the trace live to a running Rerun viewer (default rerun+http://127.0.0.1:9876/proxy)",
    )
    p.add_argument(
        "--spawn", action="store_true", help="start a Rerun viewer and stream the trace to it live"
    )
    p.add_argument(
        "--signals",
        metavar="FILE.csv|FILE.parquet",
        help="write every recorded signal, one row per control tick, units in the "
        "column names, the provenance as leading `# key: value` lines (Parquet: file "
        "metadata; it needs pyarrow)",
    )
    p.add_argument(
        "--gif",
        metavar="FILE.gif",
        help="write an animation of the 2-D scene (the device's links, the handle path, the "
        "wall, the force arrows) for slides, 25 frames per simulated second",
    )
    overrides.add_set_argument(p)
    p.add_argument(
        "--progress",
        action="store_true",
        help="print the simulated share on stderr for any run, one line per update "
        "when stderr is not a terminal (logs; tests wait for it)",
    )
    p.set_defaults(func=main)


def main(args) -> int:
    if args.controller and registry.is_reference(args.controller):
        registry.require(args.controller)  # before the scenario: a law's own keys then validate
    scenario = overrides.load(args.scenario, args.set)
    if args.json:
        check_target(args.json)  # a bad output name fails before the run, exit 2
    if args.rrd:
        check_target(args.rrd)
    if args.signals:
        check_signals_target(args.signals)
    if getattr(args, "gif", None):
        check_target(args.gif, suffix=".gif", option="--gif")
    reach = run_warnings.reach_warning(scenario)
    if reach:
        print(f"passive-haptic: warning: {reach}", file=sys.stderr)
    progress = _progress(scenario, getattr(args, "progress", False))
    try:
        if args.rrd or args.connect is not None or args.spawn:
            result = _run_traced(scenario, args, progress)
        else:
            result = run_scenario(scenario, controller=args.controller, progress=progress)
    finally:
        if progress is not None:
            progress.close()
    metrics = dict(result.metrics)
    metrics = {"scenario": scenario.name, "controller": result.controller} | metrics
    print(
        f"{scenario.name}: controller {result.controller}, "
        f"{metrics['sim_time_s']:.3f} s simulated in {metrics['wall_time_s']:.3f} s"
    )
    print(table({result.controller: result.metrics}))
    verdict = judge(result)
    print(criteria_line(verdict) + " (docs/criteria.md)")
    metrics["criteria"] = verdict
    warning = None if reach else run_warnings.jam_warning(scenario, result.metrics)
    if warning:
        print(f"passive-haptic: warning: {warning}", file=sys.stderr)
    origin = provenance(scenario, controller=args.controller)
    if args.json:
        write_json(args.json, metrics | {"provenance": origin})
    if args.signals:
        write_signals(args.signals, result.recording, origin)
    if getattr(args, "gif", None) and result.recording.n:
        from passive_haptic.output.figures.scene import write_gif  # matplotlib only when asked

        frames = write_gif(result, args.gif)
        print(f"animation: {args.gif} ({frames} frames)")
    if not result.completed:
        print("interrupted: metrics cover the part that ran", file=sys.stderr)
        return 130
    return 0


PROGRESS_MIN_DURATION_S = 10.0


def _progress(scenario: Scenario, always: bool = False) -> RunProgress | None:
    """A tqdm bar of the simulated share on stderr for long runs on a terminal, or for any run
    with `always` (`--progress`; a line per update when stderr is not a terminal). None
    otherwise."""
    if not always and (scenario.duration_s < PROGRESS_MIN_DURATION_S or not is_terminal(sys.stderr)):
        return None
    return RunProgress(scenario.name, scenario.duration_s)


def _run_traced(scenario, args, progress=None):
    """The run with a Rerun trace; the file appears complete under its name or not at all."""
    from passive_haptic.output import trace  # imports rerun only when a trace is asked for

    live = {
        "connect_url": (args.connect or trace.DEFAULT_URL) if args.connect is not None else None,
        "spawn": args.spawn,
    }
    if not args.rrd:
        return trace.run_traced(scenario, args.controller, progress=progress, **live)
    with atomic_path(args.rrd) as tmp:
        result = trace.run_traced(scenario, args.controller, rrd_path=tmp, progress=progress, **live)
    print(f"trace: {args.rrd} (open it with `rerun {args.rrd}`)")
    return result

"""`passive-haptic compare SCENARIO --plot FILE.png [--rrd FILE] [--controllers A,B] [--dpi N]`.

Runs every built-in controller (or the ones named) on the same scenario, prints the metrics
table, and draws one figure with a column per controller and rows like the paper's Fig. 8
(`passive_haptic.output.figures.compare`). With --rrd, one Rerun file holds one recording per controller.
A run that fails (exit 1) leaves its column out; Ctrl-C (exit 130) keeps what ran. Figures and
traces are written atomically.
"""

from __future__ import annotations

import pathlib
import subprocess
import sys
import tempfile
import time

from passive_haptic.cli import overrides
from passive_haptic.control.controllers import BUILTIN, registry
from passive_haptic.errors import ScenarioError, SimulationError
from passive_haptic.output.files import atomic_path, check_target
from passive_haptic.output.progress import RunProgress, is_terminal
from passive_haptic.sim.runner import run_scenario
from passive_haptic.output.summary import table


def add_parser(sub) -> None:
    p = sub.add_parser(
        "compare",
        help="run every controller on one scenario; Fig. 8-like plot",
        description="Runs each controller on the same scenario, prints the "
        "metrics table and draws a Fig. 8-like comparison figure.",
    )
    p.add_argument("scenario", help="scenario TOML file, or a shipped scenario's name (passive-haptic list)")
    p.add_argument("--plot", required=True, metavar="FILE.png", help="the comparison figure")
    p.add_argument(
        "--rrd",
        metavar="FILE",
        help="also write a Rerun file with one recording per controller (open it with `rerun FILE`)",
    )
    p.add_argument(
        "--controllers",
        metavar="A,B",
        help=f"comma-separated controllers, each a name or FILE.py:Class or module:Class "
        f"(default: {','.join(BUILTIN)})",
    )
    p.add_argument("--dpi", type=int, default=100, help="figure resolution (default 100)")
    overrides.add_set_argument(p)
    p.set_defaults(func=main)


def _controllers(arg: str | None) -> list[str]:
    if arg is None:
        return list(BUILTIN)
    names = [c.strip() for c in arg.split(",")]
    for name in names:
        registry.require(name, "--controllers")  # a FILE.py:Class or module:Class resolves here
    return names


class _Progress:
    """Progress on stderr: a tqdm bar per run on a terminal, and one line per finished run."""

    def __init__(self, total: int, duration_s: float):
        self.total, self.duration_s = total, duration_s
        self.index, self.name = 0, ""
        self.bar: RunProgress | None = None

    def start(self, index: int, name: str) -> None:
        self.index, self.name, self.started = index, name, time.perf_counter()
        if is_terminal(sys.stderr):
            label = f"  [{index + 1}/{self.total}] {name}"
            self.bar = RunProgress(name, self.duration_s, desc=label, leave=False)

    def __call__(self, fraction: float) -> None:
        if self.bar is not None:
            self.bar(fraction)

    def done(self, status: str) -> None:
        if self.bar is not None:
            self.bar.close()
            self.bar = None
        line = (
            f"  [{self.index + 1}/{self.total}] {self.name:<10} {status} "
            f"({time.perf_counter() - self.started:.2f} s)"
        )
        print(line, file=sys.stderr, flush=True)


def main(args) -> int:
    plot = pathlib.Path(args.plot)
    check_target(plot, suffix=".png", option="--plot")
    if args.rrd:
        check_target(args.rrd)
    if args.dpi < 10 or args.dpi > 1000:
        raise ScenarioError(f"--dpi must be within 10..1000, got {args.dpi}")
    scenario = overrides.load(args.scenario, args.set)
    names = _controllers(args.controllers)
    from passive_haptic.output.figures import compare as plots  # matplotlib only when the command runs

    print(
        f"{scenario.name}: comparing {', '.join(names)} ({scenario.duration_s:g} s simulated each)",
        file=sys.stderr,
    )
    progress = _Progress(len(names), scenario.duration_s)
    results, failures, interrupted = {}, {}, False
    for index, name in enumerate(names):
        progress.start(index, name)
        try:
            result = run_scenario(scenario, controller=name, progress=progress)
        except SimulationError as err:
            failures[name] = str(err)
            progress.done(f"FAILED: {err}")
            continue
        except KeyboardInterrupt:
            interrupted = True
            progress.done("interrupted")
            break
        results[name] = result
        if not result.completed:
            interrupted = True
            progress.done("interrupted")
            break
        progress.done("done")
    if results:
        print(table({name: r.metrics for name, r in results.items()}))
        title = f"{scenario.name}: {scenario.description}" if scenario.description else scenario.name
        fig = plots.compare_figure(results, title=title)
        plots.save_figure(fig, plot, dpi=args.dpi)
        print(f"figure: {plot}")
        if args.rrd:
            write_traces(args.rrd, results)
            print(f"trace: {args.rrd} ({len(results)} recordings; open it with `rerun {args.rrd}`)")
    for name, message in failures.items():
        print(f"passive-haptic: run failed: {name}: {message}", file=sys.stderr)
    if interrupted:
        print(f"interrupted: {len(results)} of {len(names)} controllers written", file=sys.stderr)
        return 130
    return 1 if failures or not results else 0


def write_traces(path, results: dict) -> None:
    """One .rrd with one recording per run: each written alone, then merged (`rerun rrd merge`)."""
    from passive_haptic.output import trace

    with tempfile.TemporaryDirectory() as folder:
        parts = []
        for name, result in results.items():
            part = pathlib.Path(folder) / f"{name}.rrd"
            trace.write_trace(part, result)
            parts.append(str(part))
        with atomic_path(path) as tmp:
            done = subprocess.run(
                [sys.executable, "-m", "rerun_cli", "rrd", "merge", *parts, "-o", str(tmp)],
                capture_output=True,
                text=True,
            )
            if done.returncode != 0:
                raise SimulationError(f"rerun rrd merge failed: {done.stderr.strip()[-500:]}")
